//! The imitation loss: cross-entropy of the expert's next edge among the current vertex's
//! edges, summed over the expert's path.

use burn::tensor::activation::log_softmax;
use burn::tensor::{Int, Tensor, TensorData};
use dynaplan_core::{Plan, Waypoint};

use crate::input::GraphInput;
use crate::model::{Encoding, GnnTe, GnnTeConfig};

/// One decision of an expert: at `vertex` at step `time` it took slot `slot`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Decision {
    /// Current vertex.
    pub vertex: usize,
    /// Current step.
    pub time: usize,
    /// Slot of the edge taken (the self-loop's slot for a wait).
    pub slot: usize,
    /// Slots the learned planner's stepping rules forbid in this state, left out of the loss's
    /// softmax (empty: every slot competes, as in plain behaviour cloning).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub masked: Vec<u16>,
}

/// The learned planner's stepping rules at one state of a rollout (those of
/// `dynaplan_core::rollout`): a self-loop (a wait) at most once in a row, no move back to the
/// previous vertex, no move to a vertex visited before.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRules {
    visited: Vec<bool>,
    prev: Option<u32>,
    waited: bool,
}

impl StepRules {
    /// The state at the start of a rollout from `start` on a roadmap of `vertices`.
    pub fn at_start(vertices: usize, start: u32) -> StepRules {
        let mut visited = vec![false; vertices];
        if let Some(v) = visited.get_mut(start as usize) {
            *v = true;
        }
        StepRules {
            visited,
            prev: None,
            waited: false,
        }
    }

    /// The state after a rollout without backtracking walked `states` (its first the start).
    pub fn after(vertices: usize, states: &[Waypoint]) -> StepRules {
        let mut rules = StepRules::at_start(vertices, states.first().map_or(0, |w| w.vertex));
        for w in states.windows(2) {
            rules.take(w[0].vertex, w[1].vertex);
        }
        rules
    }

    /// Whether the rules allow stepping from `from` to `to` (`to == from`: a wait).
    pub fn allows(&self, from: u32, to: u32) -> bool {
        if from == to {
            !self.waited
        } else {
            Some(to) != self.prev && !self.visited.get(to as usize).copied().unwrap_or(true)
        }
    }

    /// The state after stepping from `from` to `to`, allowed or not.
    pub fn take(&mut self, from: u32, to: u32) {
        self.waited = from == to;
        if !self.waited {
            self.prev = Some(from);
        }
        if let Some(v) = self.visited.get_mut(to as usize) {
            *v = true;
        }
    }

    /// The slots of `from` in `input` whose steps the rules forbid.
    fn forbidden(&self, input: &GraphInput, from: u32) -> Vec<u16> {
        let row = from as usize * input.slots;
        (0..input.slots)
            .filter(|&s| {
                input.valid[row + s] && !self.allows(from, input.neighbors[row + s] as u32)
            })
            .map(|s| s as u16)
            .collect()
    }
}

/// The expert's decisions along `plan` that the learned planner can make under its stepping
/// rules, starting in `rules`, each with the slots the rules forbid there masked out of the loss.
/// A decision the rules forbid — a second wait in a row (an n-step wait keeps its first), a
/// move to a vertex visited before — is left out, the rule state following the expert all the
/// same. `None` if the plan uses an edge the input does not have.
pub fn followable_decisions(
    input: &GraphInput,
    plan: &Plan,
    mut rules: StepRules,
) -> Option<Vec<Decision>> {
    let mut out = Vec::new();
    let mut step = |from: u32, to: u32, time: usize, rules: &mut StepRules| -> Option<()> {
        let slot = input.slot_of(from, to)?;
        if rules.allows(from, to) {
            out.push(Decision {
                vertex: from as usize,
                time,
                slot,
                masked: rules.forbidden(input, from),
            });
        }
        rules.take(from, to);
        Some(())
    };
    for w in plan.waypoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.vertex == b.vertex {
            for t in a.time..b.time {
                step(a.vertex, a.vertex, t, &mut rules)?;
            }
        } else {
            step(a.vertex, b.vertex, a.time, &mut rules)?;
        }
    }
    Some(out)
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
                    masked: Vec::new(),
                });
            }
        } else {
            out.push(Decision {
                vertex: a.vertex as usize,
                time: a.time,
                slot: input.slot_of(a.vertex, b.vertex)?,
                masked: Vec::new(),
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
        let mut scores = model.score(encoding, config, d.vertex, d.time); // [K]
        let k = scores.dims()[0];
        if !d.masked.is_empty() {
            let mut mask = vec![0.0f32; k];
            for &s in &d.masked {
                if let Some(m) = mask.get_mut(s as usize) {
                    *m = -1e9;
                }
            }
            scores = scores + Tensor::<1>::from_data(TensorData::new(mask, [k]), &device);
        }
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
