//! GNN-TE as a planner: encode once, then step greedily on the Stage 2 scores with the learned
//! planner's rules (`dynaplan_core::rollout`), optionally with top-k backtracking.

use std::sync::{Arc, Mutex};

use burn::tensor::Device;
use dynaplan_core::{
    Edge, EdgeRanker, PlanFailure, Planner, PlannerOutput, Problem, RolloutConfig, Waypoint,
    rollout,
};

use crate::input::GraphInput;
use crate::model::{Encoding, GnnTe, GnnTeConfig, GraphTensors};

/// The learned planner.
#[derive(Debug)]
pub struct GnnTePlanner {
    model: Arc<Mutex<GnnTe>>,
    config: GnnTeConfig,
    device: Device,
    /// `Some(k)`: backtrack, leaving each vertex along at most `k` edges (paper: 5).
    pub backtrack_top_k: Option<usize>,
    /// Most edge attempts before giving up.
    pub max_attempts: u64,
}

impl GnnTePlanner {
    /// A planner around a trained model.
    pub fn new(model: GnnTe, config: GnnTeConfig, device: Device) -> GnnTePlanner {
        GnnTePlanner {
            model: Arc::new(Mutex::new(model)),
            config,
            device,
            backtrack_top_k: None,
            max_attempts: 10_000,
        }
    }

    /// The same model with top-k backtracking (`gnn-te-bt`).
    pub fn with_backtracking(mut self, k: usize) -> GnnTePlanner {
        self.backtrack_top_k = Some(k);
        self
    }

    /// The network's configuration.
    pub fn config(&self) -> &GnnTeConfig {
        &self.config
    }
}

struct ScoreRanker<'a> {
    model: &'a GnnTe,
    config: &'a GnnTeConfig,
    encoding: Encoding,
    input: GraphInput,
}

impl EdgeRanker for ScoreRanker<'_> {
    fn rank(&mut self, _problem: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        let scores: Vec<f32> = self
            .model
            .score(&self.encoding, self.config, at.vertex as usize, at.time)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default();
        let mut order: Vec<(f32, usize)> = edges
            .iter()
            .enumerate()
            .filter_map(|(i, e)| {
                let slot = self.input.slot_of(at.vertex, e.to)?;
                Some((*scores.get(slot)?, i))
            })
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        order.into_iter().map(|(_, i)| i).collect()
    }
}

impl Planner for GnnTePlanner {
    fn name(&self) -> &str {
        if self.backtrack_top_k.is_some() {
            "gnn-te-bt"
        } else {
            "gnn-te"
        }
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        let input = GraphInput::from_problem(problem);
        if input.dof != self.config.dof || input.token_size != self.config.token_size {
            return PlannerOutput {
                result: Err(PlanFailure::Invalid(format!(
                    "the model was made for {} DoF and {}-value obstacle tokens, the problem has {} and {}",
                    self.config.dof, self.config.token_size, input.dof, input.token_size
                ))),
                expanded_states: 0,
            };
        }
        let Ok(model) = self.model.lock() else {
            return PlannerOutput {
                result: Err(PlanFailure::Invalid("the model's lock is poisoned".into())),
                expanded_states: 0,
            };
        };
        let tensors =
            GraphTensors::new(&input, self.config.width, self.config.te_base, &self.device);
        let encoding = model.encode(&tensors, &self.config, self.config.loops);
        let mut ranker = ScoreRanker {
            model: &model,
            config: &self.config,
            encoding,
            input,
        };
        rollout(
            problem,
            &mut ranker,
            RolloutConfig {
                backtrack_top_k: self.backtrack_top_k,
                max_attempts: self.max_attempts,
            },
        )
    }
}
