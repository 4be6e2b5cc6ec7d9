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
//! * [`GoalTest`]: when the goal counts as reached — held from the arrival until the obstacles
//!   rest (the default), or the paper's arrival only; [`goal_window`] what is known of it before
//!   a search (and the typed failures of a goal blocked for good or a deadline out of reach).
//! * [`Plan`]: vertices with arrival times, waits explicit; [`PlanStats`] its cost.
//! * [`Planner`]: plans a problem, or fails with a typed [`PlanFailure`]; [`run_planner`] runs
//!   one with fresh counters and a clock; [`Termination`]: when a planner gives up (attempts,
//!   expansions, wall time, whichever first).
//! * [`PlannerRegistry`]: planners by name, extensible; what the command line offers.
//! * [`mod@rollout`]: greedy stepping with the learned planner's rules and optional top-k
//!   backtracking (the reference's history stack or our depth-first search), shared by Dijkstra-H and
//!   GNN-TE; an [`EdgeRanker`] orders the edges.
//! * [`validate_plan`]: re-simulates a plan independently of the planner that made it.
//! * [`JointTrajectory`]: a plan as a trajectory in seconds, positions and velocities per step,
//!   within the joints' velocity limits.
//! * [`RoadmapGrowth`]: how a problem's roadmap grows (more samples, edges rebuilt), for the
//!   learned planner's dead-end retry.
//! * [`CheckCache`]: a checker that remembers (and derives) answers; [`Fallback`]: a fast
//!   planner first, a complete one after it, sharing one cache.
//!
//! ## Example
//!
//! A problem by hand — two configurations of the planar arm, upright and leaning away from an
//! obstacle arm that leans in — and two plans for it, checked by the validator:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_core::{Plan, Problem, Roadmap, Waypoint, validate_plan};
//! use dynaplan_robot::nalgebra::Isometry3;
//! use dynaplan_scenario::{fixtures::fixture};
//! use dynaplan_robot::cspace::straight_line;
//! use dynaplan_robot::{ObstacleArm, UrdfOptions, WorldBuilder, load_arm};
//!
//! let urdf = fixture("robots/planar_2dof/planar_2dof.urdf");
//! let arm = Arc::new(load_arm(urdf, &UrdfOptions::default())?);
//! let trajectory = straight_line(&[0.0, 0.0], &[1.0, 0.0], 20);
//! let base = Isometry3::translation(0.0, 1.0, 0.0);
//! let world = WorldBuilder::new(arm.clone())
//!     .obstacle(ObstacleArm { arm, base, trajectory })
//!     .build()?;
//! // vertex 0 upright, vertex 1 leaning away; each joined to both (a self-loop is a wait)
//! let vertices = vec![0.0, 0.0, 1.5, 0.0];
//! let roadmap = Roadmap::new(2, vertices, &[vec![0, 1], vec![0, 1]], world.speed())?;
//! let steps = roadmap.edge(0, 1).unwrap().steps as usize;
//! let problem = Problem::in_world(Arc::new(roadmap), Arc::new(world), 0, 1, 0)?;
//! let at = |vertex, time| Waypoint { vertex, time };
//! let leave = Plan::new(vec![at(0, 0), at(1, steps)]);
//! assert!(validate_plan(&problem, &leave).is_ok());
//! let linger = Plan::new(vec![at(0, 0), at(0, 19), at(1, 19 + steps)]);
//! assert!(validate_plan(&problem, &linger).is_err()); // the obstacle reaches the upright ego
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cache;
pub mod checker;
pub mod fallback;
pub mod goal;
pub mod growth;
pub mod observations;
pub mod plan;
pub mod planner;
pub mod problem;
pub mod registry;
pub mod roadmap;
pub mod rollout;
pub mod termination;
pub mod trajectory;
pub mod validate;

pub use dynaplan_robot::cspace;

pub use cache::CheckCache;
pub use checker::CollisionChecker;
pub use dynaplan_robot::{CheckCounts, GoalTest, MotionCheck, RobotError, TimeModel};
pub use fallback::{Fallback, through_one_cache};
pub use goal::{GoalWindow, goal_window, rest_step};
pub use growth::RoadmapGrowth;
pub use observations::ObstacleObservations;
pub use plan::{Plan, PlanFailure, PlanStats, Waypoint};
pub use planner::{PlanOutcome, Planner, PlannerOutput, ResumableSearch, run_planner};
pub use problem::{Problem, ProblemError};
pub use registry::{
    PlannerFactory, PlannerParam, PlannerRegistry, PlannerSettings, RegistryError, params,
};
pub use roadmap::{Edge, EdgeMetric, Roadmap, RoadmapError};
pub use rollout::{
    Backtracking, EdgeRanker, PAPER_MAX_WAITS, PAPER_PLAN_ATTEMPTS, RolloutConfig, rollout,
};
pub use termination::{Termination, TerminationClock};
pub use trajectory::{JointTrajectory, TrajectoryError, TrajectorySample, min_step_seconds};
pub use validate::{PlanViolation, validate_plan};
