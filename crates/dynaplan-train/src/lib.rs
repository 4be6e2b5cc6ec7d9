//! # dynaplan-train
//!
//! Training GNN-TE by imitation of SIPP, then DAgger and hard-problem mining.
//!
//! * [`mod@demonstration`]: SIPP's optimal plan of a problem as the learned planner's decisions
//!   (vertex, step, edge taken; waits become self-loop steps).
//! * [`mod@trainer`]: behaviour cloning — summed cross-entropy over each path, Adam, gradients
//!   accumulated over several problems, a random number of message-passing loops per problem;
//!   one epoch at a time, deterministic for a seed, and resumable exactly from a checkpoint
//!   (weights, optimiser state, the epoch log and the DAgger rounds).
//! * [`mod@dagger`]: the training data ([`TrainingData`]) grows by DAgger rounds (SIPP labels the
//!   states the current model reaches) and hard-problem mining (pool problems it fails on).

pub mod dagger;
pub mod demonstration;
pub mod trainer;

pub use dagger::{DaggerConfig, Relabel, RoundLog, Step, TrainingData};
pub use demonstration::{Demonstration, demonstration, demonstrations};
pub use trainer::{EpochLog, Schedule, TrainConfig, TrainError, Trainer};
