//! The planner interface, and running a planner with fresh counters and a clock.

use std::time::Instant;

use crate::plan::{Plan, PlanFailure, PlanStats};
use crate::problem::Problem;

/// What a planner returns: a plan or a failure, and how many states it expanded.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerOutput {
    /// The plan, or why there is none.
    pub result: Result<Plan, PlanFailure>,
    /// Search states expanded.
    pub expanded_states: u64,
}

/// A motion planner over a roadmap among moving obstacles.
///
/// A planner sees the world only through [`Problem::checker`], so every collision check it
/// makes is counted.
pub trait Planner: Send + Sync {
    /// A short name for tables and the command line (`sipp`, `dijkstra-h`, …).
    fn name(&self) -> &str;
    /// Plans `problem`.
    fn plan(&self, problem: &Problem) -> PlannerOutput;
    /// Plans `problem` as [`plan`](Self::plan) does, but gives up when `until` is reached
    /// ([`crate::PlanFailure::Budget`] for attempts or expansions,
    /// [`crate::PlanFailure::OutOfTime`] for wall time): a cheap first try before something
    /// costlier. `None`: this planner takes no such limit (the default).
    fn plan_until(&self, problem: &Problem, until: &crate::Termination) -> Option<PlannerOutput> {
        let _ = (problem, until);
        None
    }
}

/// A plan (or failure) with what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// The plan, or why there is none.
    pub result: Result<Plan, PlanFailure>,
    /// Checks, expansions and wall time.
    pub stats: PlanStats,
}

impl PlanOutcome {
    /// Arrival time of the plan, if there is one.
    pub fn arrival_time(&self) -> Option<usize> {
        self.result.as_ref().ok().and_then(Plan::arrival_time)
    }
}

/// Runs `planner` on a fork of `problem` (fresh counters) and measures it.
pub fn run_planner(planner: &dyn Planner, problem: &Problem) -> PlanOutcome {
    let problem = problem.fork();
    let start = Instant::now();
    let out = planner.plan(&problem);
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    let counts = problem.checker().counts();
    PlanOutcome {
        result: out.result,
        stats: PlanStats {
            collision_checks: counts.collision_checks,
            edge_checks: counts.edge_checks,
            paper_checks: counts.paper_checks,
            interval_checks: counts.interval_checks,
            distance_queries: counts.distance_queries,
            expanded_states: out.expanded_states,
            wall_ms,
        },
    }
}
