//! # dynaplan-core
//!
//! The seams every planner, the evaluator and the command line meet at — small on purpose:
//!
//! * [`Roadmap`]: a graph over ego configurations with per-edge durations in steps.
//! * [`CollisionChecker`]: the only way a planner sees the world. Every query is counted;
//!   [`World`](dynaplan_robot::World) implements it, and wrappers (caches) can too.
//! * [`ObstacleObservations`]: what a learned planner reads of the obstacles (tokens per step),
//!   apart from the counted checks.
//! * [`Problem`]: a world, a roadmap, a start vertex, a goal vertex and a start time.
//! * [`Plan`]: vertices with arrival times, waits explicit; [`PlanStats`] its cost.
//! * [`Planner`]: plans a problem, or fails with a typed [`PlanFailure`]; [`run_planner`] runs
//!   one with fresh counters and a clock.
//! * [`mod@rollout`]: greedy stepping with the learned planner's rules and optional top-k
//!   backtracking (the reference's stack or our depth-first search), shared by Dijkstra-H and
//!   GNN-TE; an [`EdgeRanker`] orders the edges.
//! * [`validate_plan`]: re-simulates a plan independently of the planner that made it.
//! * [`RoadmapGrowth`]: how a problem's roadmap grows (more samples, edges rebuilt), for the
//!   learned planner's dead-end retry.
//! * [`CheckCache`]: a checker that remembers (and derives) answers; [`Fallback`]: a fast
//!   planner first, a complete one after it, sharing one cache.

pub mod cache;
pub mod checker;
pub mod fallback;
pub mod growth;
pub mod observations;
pub mod plan;
pub mod planner;
pub mod problem;
pub mod roadmap;
pub mod rollout;
pub mod validate;

pub use cache::CheckCache;
pub use checker::CollisionChecker;
pub use dynaplan_robot::{CheckCounts, MotionCheck, RobotError, TimeModel};
pub use fallback::Fallback;
pub use growth::RoadmapGrowth;
pub use observations::ObstacleObservations;
pub use plan::{Plan, PlanFailure, PlanStats, Waypoint};
pub use planner::{PlanOutcome, Planner, PlannerOutput, run_planner};
pub use problem::{Problem, ProblemError};
pub use roadmap::{Edge, EdgeMetric, Roadmap, RoadmapError};
pub use rollout::{Backtracking, EdgeRanker, RolloutConfig, rollout};
pub use validate::{PlanViolation, validate_plan};
