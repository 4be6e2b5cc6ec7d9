//! Replanning when the obstacles do not keep to their predictions.
//!
//! Every planner here plans against trajectories of the obstacles known in advance. In a real
//! cell they are *predicted*, and the prediction is revised as the other arm (or the person)
//! moves. This crate executes a plan while the predictions are revised and replans from
//! wherever the robot is, and it simulates the truth that the predictions chase:
//!
//! - [`deviation`]: how an obstacle arm departs from its first prediction (its speed off by up
//!   to ±30%, a stop, a new goal part-way, a random walk) and what a planner would predict of it
//!   at each revision;
//! - [`truth`]: the [`Truth`] of a world, its true and predicted worlds;
//! - [`replanner`]: the [`Replanner`] and its step-by-step [`Session`]: revise, replan from
//!   mid-edge (the current configuration inserted into the roadmap), advance;
//! - [`refuge`]: where to go when the goal is out of reach as predicted;
//! - `memory` (private): what a session carries from one revision to the next where the
//!   revised world agrees with an earlier one from now on;
//! - [`execution`]: the independent sampled check of what the robot did against the truth;
//! - [`scenario`]: one problem against one truth — the replanner, the plan-once baseline and
//!   the omniscient SIPP side by side — and the [`Summary`] of many.

pub mod deviation;
pub mod execution;
mod memory;
pub mod refuge;
pub mod replanner;
pub mod scenario;
pub mod truth;

pub use deviation::{Deviation, DeviationKind};
pub use execution::first_collision;
pub use replanner::{ReplanConfig, ReplanError, Replanner, Revision, Session};
pub use scenario::{RunOutcome, ScenarioConfig, ScenarioOutcome, Summary, quantile, run_scenario};
pub use truth::Truth;
