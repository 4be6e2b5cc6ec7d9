//! GNN-TE as a planner: encode once, then step greedily on the Stage 2 scores with the learned
//! planner's rules (`dynaplan_core::rollout`), optionally with backtracking (the reference's
//! history stack, `gnn-te-bt`, or our depth-first search, `gnn-te-dfs`) and with a dead-end
//! retry ([`Resample`]: more samples, a new graph, a new encoding, a fresh start; ours — the
//! authors' code has the loop, but their evaluation never reaches it).

use std::sync::{Arc, Mutex};

use burn::tensor::Device;
use dynaplan_core::{
    Backtracking, Edge, EdgeRanker, Fallback, Plan, PlanFailure, Planner, PlannerOutput, Problem,
    RolloutConfig, Waypoint, rollout,
};

use crate::backend::ComputeBackend;
use crate::fused::{FusedEncoding, FusedGnnTe, OnDemandEncoding};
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

/// The dead-end retry (ours; the authors' code has it but their evaluation never runs it, so
/// the paper's protocol is one plan): when a plan ends at a dead end, grow the roadmap by
/// `samples` uniform samples (through the problem's [`dynaplan_core::RoadmapGrowth`]), encode
/// again and plan from the start, up to `attempts` plans in all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resample {
    /// Samples added per retry (the reference: 200).
    pub samples: usize,
    /// Plans in all, the first included (the authors' loop, were it reached: 2).
    pub attempts: usize,
    /// Seed of the added samples (mixed with the problem's start and goal).
    pub seed: u64,
}

impl Default for Resample {
    fn default() -> Self {
        Resample {
            samples: 200,
            attempts: 2,
            seed: 0,
        }
    }
}

/// The part of the roadmap the learned planner encodes: the vertices `v` on some path from start
/// to goal at most `stretch` times the static shortest one, `d(start, v) + d(v, goal) ≤ stretch ·
/// d(start, goal)` in steps (the ellipse of the static distances). Stage 1's cost falls with the
/// vertices and edges left out; a plan that needs a longer detour than the ellipse allows meets a
/// dead end (the hybrid planner's complete search then plans it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Focus {
    stretch: f64,
}

impl Focus {
    /// A focus of `stretch` (a number ≥ 1: 1 keeps only the static shortest paths).
    pub fn new(stretch: f64) -> Result<Focus, FocusError> {
        if stretch.is_finite() && stretch >= 1.0 {
            Ok(Focus { stretch })
        } else {
            Err(FocusError(stretch))
        }
    }

    /// The stretch.
    pub fn stretch(&self) -> f64 {
        self.stretch
    }

    /// Which of `problem`'s vertices lie in the focus (all of them when the roadmap is not
    /// symmetric, where distances from the start are not distances to it).
    pub fn keep(&self, problem: &Problem) -> Vec<bool> {
        let r = problem.roadmap();
        if !r.is_symmetric() {
            return vec![true; r.len()];
        }
        let to_goal = r.distances_to(problem.goal(), dynaplan_core::EdgeMetric::Steps);
        let from_start = r.distances_to(problem.start(), dynaplan_core::EdgeMetric::Steps);
        let bound = self.stretch * to_goal[problem.start() as usize] + 1e-9;
        from_start
            .iter()
            .zip(&to_goal)
            .map(|(a, b)| a + b <= bound)
            .collect()
    }
}

/// A focus stretch that is not a number of at least 1.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("a focus stretch must be a number of at least 1, not {0}")]
pub struct FocusError(pub f64);

/// How the learned planner's rollout searches by default: no backtracking, at most 10,000 edge
/// attempts per plan (a tenth of Dijkstra-H's: each attempt of the learned planner costs a
/// score, and a model that has not reached the goal in 10,000 attempts rarely will).
pub const LEARNED_ROLLOUT: RolloutConfig = RolloutConfig {
    backtracking: Backtracking::None,
    until: dynaplan_core::Termination::after_attempts(10_000),
    max_waits: dynaplan_core::PAPER_MAX_WAITS,
};

/// The learned planner.
#[derive(Debug)]
pub struct GnnTePlanner {
    engine: Engine,
    config: GnnTeConfig,
    /// How the rollout searches (backtracking, edge attempts per plan); [`LEARNED_ROLLOUT`]
    /// unless changed.
    pub rollout: RolloutConfig,
    /// The dead-end retry (off unless set).
    pub resample: Option<Resample>,
    /// The part of the roadmap Stage 1 encodes (the whole roadmap unless set).
    pub focus: Option<Focus>,
    /// Whether the fused engine encodes vertices as Stage 2 reads them where the network allows
    /// it ([`FusedGnnTe::encodes_per_vertex`]; on unless [`Self::with_whole_encode`]).
    on_demand: bool,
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
            rollout: LEARNED_ROLLOUT,
            resample: None,
            focus: None,
            on_demand: true,
            label: None,
        }
    }

    /// A planner that runs `model`'s weights on the fused CPU engine.
    pub fn fused(model: &GnnTe, config: GnnTeConfig) -> GnnTePlanner {
        GnnTePlanner {
            engine: Engine::Fused(Arc::new(FusedGnnTe::new(model, &config))),
            config,
            rollout: LEARNED_ROLLOUT,
            resample: None,
            focus: None,
            on_demand: true,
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

    /// The same model with the reference's backtracking, a global history, top-5 (`gnn-te-bt`).
    pub fn with_backtracking(mut self) -> GnnTePlanner {
        self.rollout.backtracking = Backtracking::Stack { push: 4 };
        self
    }

    /// The same model with our depth-first backtracking over the `k` best free edges of each
    /// vertex (`gnn-te-dfs`).
    pub fn with_depth_first(mut self, k: usize) -> GnnTePlanner {
        self.rollout.backtracking = Backtracking::DepthFirst { top_k: k };
        self
    }

    /// The same model with a dead-end retry (ours).
    pub fn with_resampling(mut self, resample: Resample) -> GnnTePlanner {
        self.resample = Some(resample);
        self
    }

    /// The hybrid planner: this one until `budget` (edge attempts, wall time), then `complete`
    /// from the start through the same check cache (complete when `complete` is).
    pub fn hybrid(
        mut self,
        budget: dynaplan_core::Termination,
        complete: Box<dyn Planner>,
    ) -> Fallback {
        self.rollout.until = budget;
        Fallback::new("hybrid", Box::new(self), complete)
    }

    /// The same model encoding with `loops` message-passing loops instead of its
    /// configuration's (fewer: a cheaper Stage 1; zero: no node messages); an error for more
    /// than the configuration allows.
    pub fn with_loops(mut self, loops: usize) -> Result<GnnTePlanner, String> {
        let mut config = self.config.clone();
        config.loops = loops;
        config.check()?;
        self.config = config;
        Ok(self)
    }

    /// The same model encoding only the part of each roadmap in `focus`.
    pub fn with_focus(mut self, focus: Focus) -> GnnTePlanner {
        self.focus = Some(focus);
        self
    }

    /// The same model encoding the whole roadmap before the first step even where the network
    /// could encode on demand (the same plans; for comparing the two).
    pub fn with_whole_encode(mut self) -> GnnTePlanner {
        self.on_demand = false;
        self
    }

    /// Whether plans encode vertices as Stage 2 reads them ([`FusedGnnTe::encode_on_demand`]):
    /// the fused engine, a network that is per vertex at the configured loops, no focus, and not
    /// [`Self::with_whole_encode`].
    pub fn encodes_on_demand(&self) -> bool {
        match &self.engine {
            Engine::Fused(model) => {
                self.on_demand
                    && self.focus.is_none()
                    && model.encodes_per_vertex(self.config.loops)
            }
            Engine::Burn { .. } => false,
        }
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

impl GnnTePlanner {
    /// An error unless `problem` has the model's DoF and obstacle token size.
    fn checked(&self, problem: &Problem) -> Result<(), PlanFailure> {
        let dof = problem.roadmap().dof();
        let tokens = problem.observations().map(|o| o.token_size());
        match tokens {
            Some(token_size) if dof == self.config.dof && token_size == self.config.token_size => {
                Ok(())
            }
            Some(token_size) => Err(PlanFailure::Invalid(format!(
                "the model was made for {} DoF and {}-value obstacle tokens, the problem has {} and {}",
                self.config.dof, self.config.token_size, dof, token_size
            ))),
            None => Err(PlanFailure::Invalid(
                crate::input::GraphInputError::NoObservations.to_string(),
            )),
        }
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
        encoding: Box<FusedEncoding>,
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

/// Ranks edges by the scores of a whole encode.
struct ScoreRanker<'a> {
    scores: Scores<'a>,
    input: GraphInput,
    /// Every state the rollout ranked edges at, in order (when tracing).
    trace: Option<&'a mut Vec<Waypoint>>,
}

impl EdgeRanker for ScoreRanker<'_> {
    fn rank(&mut self, _problem: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        record(&mut self.trace, at);
        let Some(row) = self.input.row_of(at.vertex) else {
            return Vec::new(); // outside the encoded part: nothing ranked, a dead end
        };
        let scores = self.scores.at(row, at.time);
        let input = &self.input;
        best_first(edges, |e| {
            scores.get(input.slot_of(at.vertex, e.to)?).copied()
        })
    }
}

/// Ranks edges by the scores of an encoding made on demand.
struct OnDemandRanker<'a> {
    model: &'a FusedGnnTe,
    encoding: OnDemandEncoding,
    /// Every state the rollout ranked edges at, in order (when tracing).
    trace: Option<&'a mut Vec<Waypoint>>,
}

impl EdgeRanker for OnDemandRanker<'_> {
    fn rank(&mut self, problem: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        record(&mut self.trace, at);
        // the scores of every edge of the vertex, in the roadmap's order (sorted by target)
        let scores = self
            .model
            .score_on_demand(&mut self.encoding, at.vertex, at.time);
        let all = problem.roadmap().neighbors(at.vertex);
        best_first(edges, |e| {
            let i = all.binary_search_by_key(&e.to, |a| a.to).ok()?;
            scores.get(i).copied()
        })
    }
}

/// Appends `at` to the trace, when tracing.
fn record(trace: &mut Option<&mut Vec<Waypoint>>, at: Waypoint) {
    if let Some(trace) = trace.as_deref_mut() {
        trace.push(at);
    }
}

/// Indices of `edges` by `score` (highest first, ties by index); edges without a score are
/// left out.
fn best_first(edges: &[Edge], score: impl Fn(&Edge) -> Option<f32>) -> Vec<usize> {
    let mut order: Vec<(f32, usize)> = edges
        .iter()
        .enumerate()
        .filter_map(|(i, e)| Some((score(e)?, i)))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    order.into_iter().map(|(_, i)| i).collect()
}

impl Planner for GnnTePlanner {
    fn name(&self) -> &str {
        if let Some(label) = &self.label {
            return label;
        }
        match self.rollout.backtracking {
            Backtracking::None => "gnn-te",
            Backtracking::Stack { .. } => "gnn-te-bt",
            Backtracking::DepthFirst { .. } => "gnn-te-dfs",
        }
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        let Some(resample) = self.resample else {
            return self.plan_traced(problem, None);
        };
        let mut current = problem.clone();
        let mut expanded = 0;
        let mut attempt = 1;
        loop {
            let mut out = self.plan_traced(&current, None);
            expanded += out.expanded_states;
            out.expanded_states = expanded;
            let dead_end = matches!(
                out.result,
                Err(PlanFailure::DeadEnd { .. } | PlanFailure::NoPath)
            );
            if attempt > 1
                && let Ok(plan) = &out.result
            {
                out.result = Ok(Plan::on_roadmap(
                    plan.waypoints.clone(),
                    current.roadmap_arc().clone(),
                ));
            }
            if !dead_end || attempt >= resample.attempts {
                return out;
            }
            let seed = resample.seed ^ problem_hash(problem) ^ attempt as u64;
            match current.grown(resample.samples, seed) {
                Some(Ok(grown)) => current = grown,
                // no way to grow the roadmap (or it failed): the dead end stands
                _ => return out,
            }
            attempt += 1;
        }
    }
}

/// A hash of the problem's start and goal configurations and size, to vary the retry's samples
/// from problem to problem.
fn problem_hash(problem: &Problem) -> u64 {
    let roadmap = problem.roadmap();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ roadmap.len() as u64;
    for v in [problem.start(), problem.goal()] {
        for x in roadmap.vertex(v) {
            h = (h ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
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
        if let (Engine::Fused(model), true) = (&self.engine, self.encodes_on_demand()) {
            let encoding = match self.checked(problem).and_then(|()| {
                model
                    .encode_on_demand(problem)
                    .map_err(|e| PlanFailure::Invalid(e.to_string()))
            }) {
                Ok(encoding) => encoding,
                Err(failure) => {
                    return PlannerOutput {
                        result: Err(failure),
                        expanded_states: 0,
                    };
                }
            };
            let mut ranker = OnDemandRanker {
                model,
                encoding,
                trace,
            };
            return rollout(problem, &mut ranker, self.rollout);
        }
        let keep = self.focus.map(|focus| focus.keep(problem));
        let edge_features = match &self.engine {
            Engine::Fused(model) => model.reads_edge_features(self.config.loops),
            _ => true,
        };
        let input = GraphInput::for_encode(problem, keep.as_deref(), edge_features);
        let input = match input {
            Ok(input) => input,
            Err(e) => {
                return PlannerOutput {
                    result: Err(PlanFailure::Invalid(e.to_string())),
                    expanded_states: 0,
                };
            }
        };
        if let Err(failure) = self.checked(problem) {
            return PlannerOutput {
                result: Err(failure),
                expanded_states: 0,
            };
        }
        let config = self.rollout;
        match &self.engine {
            Engine::Fused(model) => {
                let encoding = Box::new(model.encode(&input, self.config.loops));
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
