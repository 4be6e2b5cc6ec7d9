//! # dynaplan-sipp
//!
//! Complete and greedy search on a roadmap among moving obstacles, all behind
//! [`dynaplan_core::Planner`]:
//!
//! * [`safe_intervals`]: the collision-free runs of steps of every vertex.
//! * [`Sipp`]: Safe Interval Path Planning, optimal and complete on the roadmap.
//! * [`LazySipp`]: the same optimum with checks deferred until a state is popped.
//! * [`DijkstraH`]: the paper's greedy baseline, with the reference's backtracking or ours.
//! * [`BruteForce`]: exhaustive time-expanded search, the reference in tests.
//! * [`planner_by_name`]: the planners above by their command-line names.

pub mod brute_force;
pub mod dijkstra_h;
pub mod lazy_sipp;
mod queue;
pub mod safe_intervals;
pub mod sipp;

pub use brute_force::BruteForce;
pub use dijkstra_h::{DijkstraH, StaticDistanceRanker};
pub use lazy_sipp::LazySipp;
pub use safe_intervals::{FOREVER, Interval, SafeIntervals};
pub use sipp::Sipp;

use dynaplan_core::Planner;

/// Names accepted by [`planner_by_name`].
pub const PLANNER_NAMES: &[&str] = &[
    "sipp",
    "lazy-sipp",
    "dijkstra-h",
    "dijkstra-h-bt",
    "dijkstra-h-dfs",
    "brute-force",
];

/// The planner called `name`, or `None` for an unknown name.
pub fn planner_by_name(name: &str) -> Option<Box<dyn Planner>> {
    Some(match name {
        "sipp" => Box::new(Sipp),
        "lazy-sipp" => Box::new(LazySipp),
        "dijkstra-h" => Box::new(DijkstraH::new()),
        "dijkstra-h-bt" => Box::new(DijkstraH::with_backtracking()),
        "dijkstra-h-dfs" => Box::new(DijkstraH::depth_first()),
        "brute-force" => Box::new(BruteForce),
        _ => return None,
    })
}
