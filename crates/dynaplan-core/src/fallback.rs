//! A planner that tries a fast, incomplete planner first and falls back to a complete one,
//! sharing every collision answer between them.

use std::sync::Arc;
use std::time::Instant;

use crate::cache::CheckCache;
use crate::plan::PlanFailure;
use crate::planner::{Planner, PlannerOutput};
use crate::problem::Problem;
use crate::termination::Termination;

/// Runs `first`; if it finds no plan, runs `then` on the same problem. Both see the problem
/// through one [`CheckCache`], so `then` pays only for the checks `first` did not make. With a
/// complete `then` the pair is complete. A configuration error of `first`
/// ([`PlanFailure::Invalid`]) is reported, not hidden by the fallback.
pub struct Fallback {
    name: String,
    first: Box<dyn Planner>,
    then: Box<dyn Planner>,
}

impl std::fmt::Debug for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fallback")
            .field("name", &self.name)
            .field("first", &self.first.name())
            .field("then", &self.then.name())
            .finish()
    }
}

impl Fallback {
    /// `first`, then `then`, reported as `name`.
    pub fn new(name: impl Into<String>, first: Box<dyn Planner>, then: Box<dyn Planner>) -> Self {
        Fallback {
            name: name.into(),
            first,
            then,
        }
    }
}

/// `problem` seen through a fresh [`CheckCache`], for planners that run several searches on it
/// and share their answers; the error is the output to return (the cache does not fit).
pub fn through_one_cache(problem: &Problem) -> Result<Problem, PlannerOutput> {
    let cache = Arc::new(CheckCache::new(problem.checker_arc().clone()));
    problem.with_checker(cache).map_err(|e| PlannerOutput {
        result: Err(PlanFailure::Invalid(e.to_string())),
        expanded_states: 0,
    })
}

impl Planner for Fallback {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        // without limits each stage plans as its own `plan` does
        self.run(problem, &Termination::NEVER)
    }

    /// Each stage under what the one before left of `until` (a stage that takes no limit runs
    /// to its end).
    fn plan_until(&self, problem: &Problem, until: &Termination) -> Option<PlannerOutput> {
        Some(self.run(problem, until))
    }
}

impl Fallback {
    /// `first`, then `then` where it finds nothing, within `until`.
    fn run(&self, problem: &Problem, until: &Termination) -> PlannerOutput {
        let started = Instant::now();
        let cached = match through_one_cache(problem) {
            Ok(p) => p,
            Err(out) => return out,
        };
        let first = self
            .first
            .plan_until(&cached, until)
            .unwrap_or_else(|| self.first.plan(&cached));
        if matches!(first.result, Ok(_) | Err(PlanFailure::Invalid(_))) {
            return first;
        }
        let left = Termination {
            attempts: until.attempts,
            expansions: until
                .expansions
                .map(|n| n.saturating_sub(first.expanded_states)),
            wall: until.wall.map(|w| w.saturating_sub(started.elapsed())),
        };
        let then = self
            .then
            .plan_until(&cached, &left)
            .unwrap_or_else(|| self.then.plan(&cached));
        PlannerOutput {
            result: then.result,
            expanded_states: first.expanded_states + then.expanded_states,
        }
    }
}
