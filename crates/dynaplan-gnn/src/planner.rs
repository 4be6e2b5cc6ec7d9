//! GNN-TE as a planner: encode once, then step greedily on the Stage 2 scores with the learned
//! planner's rules (`dynaplan_core::rollout`), optionally with top-k backtracking.

use std::sync::{Arc, Mutex};

use burn::tensor::Device;
use dynaplan_core::{
    Edge, EdgeRanker, Fallback, PlanFailure, Planner, PlannerOutput, Problem, RolloutConfig,
    Waypoint, rollout,
};

use crate::backend::ComputeBackend;
use crate::fused::{FusedEncoding, FusedGnnTe};
use crate::input::GraphInput;
use crate::model::{Encoding, GnnTe, GnnTeConfig, GraphTensors};

/// What computes the network's two stages.
#[derive(Debug)]
enum Engine {
    /// The burn module on a burn device (one plan at a time: burn modules are not `Sync`).
    Burn {
        model: Arc<Mutex<GnnTe>>,
        device: Device,
    },
    /// The fused CPU engine (plans run in parallel).
    Fused(Arc<FusedGnnTe>),
}

/// The learned planner.
#[derive(Debug)]
pub struct GnnTePlanner {
    engine: Engine,
    config: GnnTeConfig,
    /// `Some(k)`: backtrack, leaving each vertex along at most `k` edges (paper: 5).
    pub backtrack_top_k: Option<usize>,
    /// Most edge attempts before giving up.
    pub max_attempts: u64,
    /// A name for tables instead of `gnn-te` / `gnn-te-bt`.
    label: Option<String>,
}

impl GnnTePlanner {
    /// A planner that runs `model` with burn on `device`.
    pub fn new(model: GnnTe, config: GnnTeConfig, device: Device) -> GnnTePlanner {
        GnnTePlanner {
            engine: Engine::Burn {
                model: Arc::new(Mutex::new(model)),
                device,
            },
            config,
            backtrack_top_k: None,
            max_attempts: 10_000,
            label: None,
        }
    }

    /// A planner that runs `model`'s weights on the fused CPU engine.
    pub fn fused(model: &GnnTe, config: GnnTeConfig) -> GnnTePlanner {
        GnnTePlanner {
            engine: Engine::Fused(Arc::new(FusedGnnTe::new(model, &config))),
            config,
            backtrack_top_k: None,
            max_attempts: 10_000,
            label: None,
        }
    }

    /// A planner on `backend` (`model` lives on `backend.device()`).
    pub fn on_backend(model: GnnTe, config: GnnTeConfig, backend: ComputeBackend) -> GnnTePlanner {
        match backend {
            ComputeBackend::Fused => GnnTePlanner::fused(&model, config),
            other => GnnTePlanner::new(model, config, other.device()),
        }
    }

    /// The same model with top-k backtracking (`gnn-te-bt`).
    pub fn with_backtracking(mut self, k: usize) -> GnnTePlanner {
        self.backtrack_top_k = Some(k);
        self
    }

    /// The hybrid planner: this one under a budget of `budget` edge attempts, then `complete`
    /// from the start through the same check cache (complete when `complete` is).
    pub fn hybrid(mut self, budget: u64, complete: Box<dyn Planner>) -> Fallback {
        self.max_attempts = budget;
        Fallback::new("hybrid", Box::new(self), complete)
    }

    /// The same planner reported as `name` (e.g. `gnn-te-bc` for a model without DAgger).
    pub fn named(mut self, name: impl Into<String>) -> GnnTePlanner {
        self.label = Some(name.into());
        self
    }

    /// The network's configuration.
    pub fn config(&self) -> &GnnTeConfig {
        &self.config
    }
}

/// Stage 2 on one problem's Stage 1 output.
enum Scores<'a> {
    Burn {
        model: &'a GnnTe,
        config: &'a GnnTeConfig,
        encoding: Box<Encoding>,
    },
    Fused {
        model: &'a FusedGnnTe,
        encoding: FusedEncoding,
    },
}

impl Scores<'_> {
    /// The `K` slot scores of vertex `v` at step `t`.
    fn at(&self, v: usize, t: usize) -> Vec<f32> {
        match self {
            Scores::Burn {
                model,
                config,
                encoding,
            } => model
                .score(encoding, config, v, t)
                .into_data()
                .try_to_vec::<f32>()
                .unwrap_or_default(),
            Scores::Fused { model, encoding } => model.score(encoding, v, t),
        }
    }
}

struct ScoreRanker<'a> {
    scores: Scores<'a>,
    input: GraphInput,
    /// Every state the rollout ranked edges at, in order (when tracing).
    trace: Option<&'a mut Vec<Waypoint>>,
}

impl EdgeRanker for ScoreRanker<'_> {
    fn rank(&mut self, _problem: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        if let Some(trace) = self.trace.as_deref_mut() {
            trace.push(at);
        }
        let scores = self.scores.at(at.vertex as usize, at.time);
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
        if let Some(label) = &self.label {
            label
        } else if self.backtrack_top_k.is_some() {
            "gnn-te-bt"
        } else {
            "gnn-te"
        }
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        self.plan_traced(problem, None)
    }
}

impl GnnTePlanner {
    /// Plans `problem` and returns, besides the outcome, every state `(vertex, step)` the
    /// planner chose an edge at, in order: without backtracking, the path it walked up to its
    /// goal or dead end (what DAgger queries the expert at).
    pub fn trace(&self, problem: &Problem) -> (PlannerOutput, Vec<Waypoint>) {
        let mut states = Vec::new();
        let out = self.plan_traced(problem, Some(&mut states));
        (out, states)
    }

    /// [`Planner::plan`], recording the ranked states into `trace` when given.
    fn plan_traced(&self, problem: &Problem, trace: Option<&mut Vec<Waypoint>>) -> PlannerOutput {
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
        let config = RolloutConfig {
            backtrack_top_k: self.backtrack_top_k,
            max_attempts: self.max_attempts,
        };
        match &self.engine {
            Engine::Fused(model) => {
                let encoding = model.encode(&input, self.config.loops);
                let mut ranker = ScoreRanker {
                    scores: Scores::Fused { model, encoding },
                    input,
                    trace,
                };
                rollout(problem, &mut ranker, config)
            }
            Engine::Burn { model, device } => {
                let Ok(model) = model.lock() else {
                    return PlannerOutput {
                        result: Err(PlanFailure::Invalid("the model's lock is poisoned".into())),
                        expanded_states: 0,
                    };
                };
                let tensors =
                    GraphTensors::new(&input, self.config.width, self.config.te_base, device);
                let encoding = model.encode(&tensors, &self.config, self.config.loops);
                let mut ranker = ScoreRanker {
                    scores: Scores::Burn {
                        model: &model,
                        config: &self.config,
                        encoding: Box::new(encoding),
                    },
                    input,
                    trace,
                };
                rollout(problem, &mut ranker, config)
            }
        }
    }
}
