#![doc = include_str!("../README.md")]
//!
//! ## Crates
//!
//! * [`robot`]: URDF arms, forward kinematics, collision shapes and the counted world over time.
//! * [`core`]: the seams — roadmaps, problems, plans, the planner and checker traits, the
//!   plan validator, greedy rollouts.
//! * [`roadmap`]: sampling, k-NN graphs, problem generation, problem-set files.
//! * [`sipp`]: safe intervals, SIPP, lazy SIPP, Dijkstra-H, brute force.
//! * [`gnn`]: GNN-TE in burn: the network, its planner, checkpoints.
//! * [`eval`]: planners over problem sets, the paper's metrics, tables.

pub use dynaplan_core as core;
pub use dynaplan_eval as eval;
pub use dynaplan_gnn as gnn;
pub use dynaplan_roadmap as roadmap;
pub use dynaplan_robot as robot;
pub use dynaplan_sipp as sipp;
