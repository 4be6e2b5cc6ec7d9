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
//!   learned planner's rules, optionally with backtracking (the reference's or ours) and the
//!   reference's dead-end retry ([`Resample`]).
//! * [`fused`]: [`FusedGnnTe`], the same network run by hand-fused CPU kernels (inference).
//! * [`loss`]: the imitation loss on an expert's path.
//! * [`checkpoint`]: weights (burnpack) with a manifest of configuration and environment.
//! * [`backend`]: the fused engine (inference default), or burn's flex or ndarray; burn picks its
//!   backend by the device at run time.

pub mod attention;
pub mod backend;
pub mod checkpoint;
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
pub use fused::{FusedEncoding, FusedGnnTe};
pub use input::{GraphInput, GraphInputError};
pub use loss::{Decision, decisions, imitation_loss};
pub use model::{Ablation, Encoding, GnnTe, GnnTeConfig, GraphTensors, VARIANTS};
pub use planner::{GnnTePlanner, Resample};
pub use registry::{LEARNED_PLANNERS, MissingModel, register, shipped_model};
