//! # dynaplan-train
//!
//! Training GNN-TE by imitation of SIPP (the paper's first stage; DAgger and hard-problem
//! mining build on the same pieces).
//!
//! * [`demonstration`]: SIPP's optimal plan of a problem as the learned planner's decisions
//!   (vertex, step, edge taken; waits become self-loop steps).
//! * [`trainer`]: behaviour cloning — summed cross-entropy over each path, Adam, gradients
//!   accumulated over several problems, a random number of message-passing loops per problem;
//!   one epoch at a time, deterministic for a seed, and resumable exactly from a checkpoint
//!   (weights, optimiser state and the epoch log).

pub mod demonstration;
pub mod trainer;

pub use demonstration::{Demonstration, demonstrations};
pub use trainer::{EpochLog, TrainConfig, TrainError, Trainer};
