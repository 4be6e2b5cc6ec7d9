//! # dynaplan-sipp
//!
//! Complete and greedy search on a roadmap among moving obstacles, all behind
//! [`dynaplan_core::Planner`]:
//!
//! * [`safe_intervals`]: the collision-free runs of steps of every vertex.
//! * [`Sipp`]: Safe Interval Path Planning, optimal and complete on the roadmap.
//! * [`LazySipp`]: the same optimum with checks deferred until a state is popped.
//! * [`DijkstraH`]: the paper's greedy baseline, with the reference's backtracking or ours.
//! * [`BruteForce`]: exhaustive time-expanded search, the reference in tests;
//!   [`WaitLimitedBruteForce`] the same under a limit on waits in a row (an upper bound on what
//!   the rollout planners can solve under it).
//! * [`Shortcut`]: space-time shortcuts off the roadmap for any planner's plans
//!   (`sipp+shortcut`).
//! * [`register`]: the planners above in a [`PlannerRegistry`] under their command-line names.
//!
//! The seams they plan through ([`Problem`], [`Roadmap`], [`run_planner`], [`validate_plan`], …)
//! are re-exported from `dynaplan-core`, so this crate and `dynaplan-robot` are all a program
//! needs to plan.
//!
//! ## Example
//!
//! A roadmap of four configurations of the planar arm beside an obstacle arm that leans in; SIPP
//! finds the earliest arrival and the validator re-simulates its plan:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_robot::nalgebra::Isometry3;
//! use dynaplan_scenario::{fixtures::fixture};
//! use dynaplan_robot::cspace::straight_line;
//! use dynaplan_robot::{ObstacleArm, UrdfOptions, WorldBuilder, load_arm};
//! use dynaplan_sipp::{EdgeMetric, Problem, Roadmap, Sipp, run_planner, validate_plan};
//!
//! let urdf = fixture("robots/planar_2dof/planar_2dof.urdf");
//! let arm = Arc::new(load_arm(urdf, &UrdfOptions::default())?);
//! let trajectory = straight_line(&[0.0, 0.0], &[1.0, 0.0], 20);
//! let base = Isometry3::translation(0.0, 1.0, 0.0);
//! let world = WorldBuilder::new(arm.clone())
//!     .obstacle(ObstacleArm { arm, base, trajectory })
//!     .build()?;
//! // a chain 0 – 1 – 2 – 3 leaning further away, each vertex with a self-loop (a wait)
//! let vertices = vec![0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 1.5, 0.0];
//! let edges = [vec![0, 1], vec![0, 1, 2], vec![1, 2, 3], vec![2, 3]];
//! let roadmap = Roadmap::new(2, vertices, &edges, world.speed())?;
//! let fastest = roadmap.distances_to(3, EdgeMetric::Steps)[0] as usize; // ignoring obstacles
//! let problem = Problem::in_world(Arc::new(roadmap), Arc::new(world), 0, 3, 0)?;
//! let outcome = run_planner(&Sipp, &problem);
//! let plan = outcome.result.as_ref().expect("the ego can lean away in time");
//! validate_plan(&problem, plan)?;
//! assert_eq!(plan.arrival_time(), Some(fastest));
//! assert!(outcome.stats.collision_checks > 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod brute_force;
pub mod dijkstra_h;
mod goal_basin;
pub mod lazy_sipp;
mod queue;
pub mod safe_intervals;
pub mod shortcut;
pub mod sipp;

pub use brute_force::{BruteForce, WaitLimitedBruteForce};
pub use dijkstra_h::{DijkstraH, StaticDistanceRanker};
pub use lazy_sipp::LazySipp;
pub use safe_intervals::{FOREVER, Interval, SafeIntervals};
pub use shortcut::{Shortcut, ShortcutConfig, Shortened, shorten};
pub use sipp::Sipp;

pub use dynaplan_core::{
    Backtracking, CollisionChecker, EdgeMetric, Plan, PlanFailure, PlanOutcome, PlanStats, Planner,
    PlannerRegistry, PlannerSettings, Problem, Roadmap, Waypoint, run_planner, validate_plan,
};

/// Registers the planners of this crate under their command-line names: `sipp`, `lazy-sipp`,
/// `dijkstra-h`, `dijkstra-h-bt`, `dijkstra-h-dfs`, `brute-force`, `brute-force-waits`, with the
/// options they read declared.
pub fn register(registry: &mut PlannerRegistry) -> &mut PlannerRegistry {
    registry
        .register(
            "sipp",
            "SIPP: optimal and complete on the roadmap",
            |_, _| Ok(Box::new(Sipp)),
        )
        .register(
            "lazy-sipp",
            "lazy SIPP: SIPP's optimum, every check deferred to the pop",
            |_, _| Ok(Box::new(LazySipp)),
        )
        .register(
            "dijkstra-h",
            "Dijkstra-H: greedy by static distance to the goal (the paper's baseline)",
            |_, s| dijkstra_h(s, Backtracking::None),
        )
        .register(
            "dijkstra-h-bt",
            "Dijkstra-H with the reference's backtracking stack (dijkstra-h, backtracking history)",
            |_, s| dijkstra_h(s, Backtracking::PAPER),
        )
        .register(
            "dijkstra-h-dfs",
            "Dijkstra-H with depth-first backtracking over the top 5 edges (backtracking dfs)",
            |_, s| dijkstra_h(s, Backtracking::DEPTH_FIRST),
        )
        .register(
            "brute-force",
            "breadth-first search over (vertex, step): the reference in tests",
            |_, _| Ok(Box::new(BruteForce)),
        )
        .register(
            "brute-force-waits",
            "breadth-first search over (vertex, step) with the rollouts' limit on waits in a row: \
             the most any planner under that rule can solve",
            |_, s| {
                Ok(Box::new(WaitLimitedBruteForce {
                    max_waits: s.waits_or(dynaplan_core::PAPER_MAX_WAITS),
                }))
            },
        );
    registry.register_post_processor(
        "shortcut",
        "space-time shortcuts: the plan's stretches replaced by straight motions off the roadmap \
         (with waits), searched by lazy SIPP, until none helps",
        |_, _, inner| Ok(Box::new(Shortcut::new(inner, ShortcutConfig::default()))),
    );
    declare(registry)
}

/// Dijkstra-H with the settings' waits and backtracking (`default`: the name's).
fn dijkstra_h(
    s: &dynaplan_core::PlannerSettings,
    default: Backtracking,
) -> Result<Box<dyn dynaplan_core::Planner>, Box<dyn std::error::Error + Send + Sync>> {
    Ok(Box::new(
        DijkstraH::with_rollout(dynaplan_core::RolloutConfig {
            backtracking: s.backtracking.unwrap_or(default),
            ..dynaplan_core::RolloutConfig::default()
        })
        .with_max_waits(s.waits_or(dynaplan_core::PAPER_MAX_WAITS)),
    ))
}

/// The rollout planners' options ([`dynaplan_core::params::MAX_WAITS`], and Dijkstra-H's
/// [`dynaplan_core::params::BACKTRACKING`]), declared.
fn declare(registry: &mut PlannerRegistry) -> &mut PlannerRegistry {
    use dynaplan_core::params::{BACKTRACKING, MAX_WAITS};
    for name in ["dijkstra-h", "dijkstra-h-bt", "dijkstra-h-dfs"] {
        registry.declare_params(name, &[MAX_WAITS, BACKTRACKING]);
    }
    registry.declare_params("brute-force-waits", &[MAX_WAITS])
}

/// A registry holding this crate's planners ([`register`]).
pub fn registry() -> PlannerRegistry {
    let mut registry = PlannerRegistry::new();
    register(&mut registry);
    registry
}
