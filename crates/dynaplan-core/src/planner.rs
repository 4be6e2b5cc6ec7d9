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
    /// A search of `problem` that stops where a termination condition is reached and goes on
    /// from there when resumed ([`ResumableSearch`]); `None`: this planner's searches start
    /// over each time (the default).
    fn begin(&self, problem: &Problem) -> Option<Box<dyn ResumableSearch>> {
        let _ = problem;
        None
    }
}

/// A search that stops where a termination condition is reached and, resumed, goes on from
/// the states it had open: one search spread over several calls (a replanner's control steps,
/// say) that ends where one uninterrupted search would.
pub trait ResumableSearch: Send + Sync {
    /// Searches on until a plan, a proof that there is none, or `until` is reached (its
    /// expansions and wall time counted from this call): a [`PlanFailure::Budget`] or
    /// [`PlanFailure::OutOfTime`] result means the search can be resumed. `expanded_states`
    /// counts this call's expansions.
    fn resume(&mut self, until: &crate::Termination) -> PlannerOutput;
    /// The problem searched.
    fn problem(&self) -> &Problem;
    /// An independent copy: the same open states, going on on its own.
    fn boxed_clone(&self) -> Box<dyn ResumableSearch>;
    /// Whether the search has proved `(vertex, time)` reachable from its start (a state it
    /// reached by a motion found free) or, from the step the world rests on, `vertex` at a
    /// step with the same future; `false` where it does not know, the default. What lets a
    /// search that found no plan answer for the states it reached: none of them has one.
    fn reached(&self, vertex: u32, time: usize) -> bool {
        let _ = (vertex, time);
        false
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
