#![doc = include_str!("../README.md")]
//!
//! ## Crates
//!
//! * [`robot`]: URDF arms, forward kinematics, collision shapes and the counted world over time.
//! * [`core`]: the seams — roadmaps, problems, plans, the planner and checker traits, the
//!   plan validator, greedy rollouts.
//! * [`roadmap`]: sampling, k-NN graphs, problem generation, problem-set files.
//! * [`sipp`]: safe intervals, SIPP, lazy SIPP, Dijkstra-H, brute force.
//! * [`gnn`]: GNN-TE in burn: the network, its planner, checkpoints (feature `gnn`).
//! * [`eval`]: planners over problem sets, the paper's metrics, tables.
//! * [`replan`]: replanning when the obstacles deviate from their predictions, against a
//!   simulated truth.
//! * [`trajectory`]: plans made followable (velocity, acceleration and jerk limits, Ruckig's
//!   profiles) and certified in continuous time.
//! * [`train`]: training GNN-TE by imitation of SIPP and DAgger (feature `train`).
//! * [`viz`]: pictures of plans (feature `viz`).
//! * [`planners`]: every planner of the enabled crates by name, in one registry.
//!
//! The features `gnn`, `train` and `viz` are on by default; without `gnn` (and `train`) the
//! facade pulls no burn.

pub use dynaplan_core as core;
pub use dynaplan_eval as eval;
#[cfg(feature = "gnn")]
pub use dynaplan_gnn as gnn;
pub use dynaplan_replan as replan;
pub use dynaplan_roadmap as roadmap;
pub use dynaplan_robot as robot;
pub use dynaplan_scenario as scenario;
pub use dynaplan_sipp as sipp;
#[cfg(feature = "train")]
pub use dynaplan_train as train;
pub use dynaplan_trajectory as trajectory;
#[cfg(feature = "viz")]
pub use dynaplan_viz as viz;

/// Every planner the enabled crates ship, by name: the complete ones (`dynaplan-sipp`), then,
/// with the `gnn` feature, the learned ones. Register your own on the result.
pub fn planners() -> core::PlannerRegistry {
    #[allow(unused_mut)]
    let mut registry = sipp::registry();
    #[cfg(feature = "gnn")]
    gnn::register(&mut registry);
    registry
}
