//! The imitation loss: cross-entropy of the expert's next edge among the current vertex's
//! edges, summed over the expert's path.

use burn::tensor::activation::log_softmax;
use burn::tensor::{Int, Tensor, TensorData};
use dynaplan_core::Plan;

use crate::input::GraphInput;
use crate::model::{Encoding, GnnTe, GnnTeConfig};

/// One decision of an expert: at `vertex` at step `time` it took slot `slot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Decision {
    /// Current vertex.
    pub vertex: usize,
    /// Current step.
    pub time: usize,
    /// Slot of the edge taken (the self-loop's slot for a wait).
    pub slot: usize,
}

/// The expert's decisions along `plan`, one per step of the learned planner: a move along an
/// edge, or a wait of one step (a longer wait becomes several). `None` if the plan uses an edge
/// the input does not have.
pub fn decisions(input: &GraphInput, plan: &Plan) -> Option<Vec<Decision>> {
    let mut out = Vec::new();
    for w in plan.waypoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.vertex == b.vertex {
            let slot = input.slot_of(a.vertex, a.vertex)?;
            for t in a.time..b.time {
                out.push(Decision {
                    vertex: a.vertex as usize,
                    time: t,
                    slot,
                });
            }
        } else {
            out.push(Decision {
                vertex: a.vertex as usize,
                time: a.time,
                slot: input.slot_of(a.vertex, b.vertex)?,
            });
        }
    }
    Some(out)
}

/// Summed cross-entropy of `decisions` under the model's Stage 2 scores → a scalar `[1]`.
pub fn imitation_loss(
    model: &GnnTe,
    config: &GnnTeConfig,
    encoding: &Encoding,
    decisions: &[Decision],
) -> Tensor<1> {
    let device = encoding.y.device();
    let mut total: Option<Tensor<1>> = None;
    for d in decisions {
        let scores = model.score(encoding, config, d.vertex, d.time); // [K]
        let k = scores.dims()[0];
        let logp = log_softmax(scores.reshape([1, k]), 1);
        let target =
            Tensor::<1, Int>::from_data(TensorData::new(vec![d.slot as i64], [1]), &device);
        let term = logp.select(1, target).reshape([1]).neg();
        total = Some(match total {
            Some(t) => t + term,
            None => term,
        });
    }
    total.unwrap_or_else(|| Tensor::<1>::zeros([1], &device))
}
