//! # dynaplan-gnn
//!
//! GNN-TE (Zhang et al., NeurIPS 2022) in burn, as a [`dynaplan_core::Planner`].
//!
//! * [`input`]: a problem as arrays — vertex and edge features, a fixed-width neighbour table
//!   (the roadmap's degree padded and masked), the obstacle token sequence.
//! * [`temporal`]: the sinusoidal temporal encoding TE(t).
//! * [`attention`]: attention of vertices or edges over the obstacle sequence.
//! * [`model`]: the network — Stage 1 global encoder ([`GnnTe::encode`]), Stage 2 local edge
//!   scorer ([`GnnTe::score`]), the ablation switches.
//! * [`planner`]: [`GnnTePlanner`]: encode once, then greedy stepping on the scores with the
//!   learned planner's rules, optionally with backtracking (the reference's or ours) and a
//!   dead-end retry on a grown roadmap ([`Resample`]: ours; the paper plans once).
//! * [`fused`]: [`FusedGnnTe`], the same network run by hand-fused CPU kernels (inference);
//!   a network without node messages encodes each vertex when Stage 2 first reads it
//!   ([`OnDemandEncoding`]).
//! * [`loss`]: the imitation loss on an expert's path.
//! * [`checkpoint`]: weights (burnpack) with a manifest of configuration and environment.
//! * [`backend`]: the fused engine (inference default), or burn's flex or ndarray; burn picks its
//!   backend by the device at run time.
//! * [`mod@registry`]: the learned planners by name in a `PlannerRegistry`.
//!
//! ## Example
//!
//! Load the model shipped for 2Arms and plan a problem drawn as the paper draws them:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_core::{run_planner, validate_plan};
//! use dynaplan_gnn::{ComputeBackend, GnnTePlanner, load_checkpoint, shipped_model};
//! use dynaplan_scenario::{GeneratorConfig, ProblemGenerator, ArmLibrary, Environment};
//!
//! let device = ComputeBackend::Flex.device();
//! let (model, manifest) = load_checkpoint(&shipped_model("2arms"), Some("2arms"), &device)?;
//! let planner = GnnTePlanner::fused(&model, manifest.config); // the fused CPU engine
//!
//! let library = Arc::new(ArmLibrary::new());
//! let env = Environment::load("2arms", &library)?;
//! let generator = ProblemGenerator::new(env, GeneratorConfig::default(), library)?;
//! let accept = dynaplan_eval::acceptance(false); // SIPP solves it
//! let (spec, instance) = generator.generate_one(1, &accept)?;
//! let outcome = run_planner(&planner, &instance.problem);
//! let plan = outcome.result.as_ref().expect("GNN-TE solves this one");
//! validate_plan(&instance.problem, plan)?;
//! assert!(plan.arrival_time() >= spec.sipp_arrival); // SIPP's is the optimum
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod attention;
pub mod backend;
pub mod checkpoint;
pub mod cost_model;
pub mod fused;
pub mod input;
pub mod loss;
pub mod mlp;
pub mod model;
pub mod planner;
pub mod registry;
pub mod temporal;

pub use backend::{ComputeBackend, UnknownBackend};
pub use checkpoint::{
    CHECKPOINT_FORMAT, CheckpointError, Manifest, load_checkpoint, save_checkpoint,
};
pub use cost_model::{CostModel, CostModelPlanner, encode_multiply_adds};
pub use fused::{FusedEncoding, FusedGnnTe, OnDemandEncoding, OnDemandError};
pub use input::{GraphInput, GraphInputError, VertexSubset};
pub use loss::{Decision, StepRules, decisions, followable_decisions, imitation_loss};
pub use model::{
    Ablation, EXTRA_VARIANTS, Encoding, GnnTe, GnnTeConfig, GraphTensors, LocalInput, VARIANTS,
};
pub use planner::{Focus, FocusError, GnnTePlanner, LEARNED_ROLLOUT, Resample};
pub use registry::{
    FAST_SUFFIX, HYBRID_MAX_WAITS, LEARNED_PLANNERS, MissingModel, register, shipped_model,
};
