//! When a planner gives up: one budget type for every planner, in the spirit of OMPL's
//! `PlannerTerminationCondition` — a limit on motion checks (a greedy planner's candidate
//! attempts), on expanded search states, on wall time, or any of them, whichever is met first.
//!
//! Attempts and expansions are deterministic (the same problem stops at the same point); a wall
//! time limit is not, and is off unless asked for.

use std::time::{Duration, Instant};

use crate::plan::PlanFailure;

/// Limits a planner stops at, whichever comes first (`None`: no limit of that kind).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Termination {
    /// Most motion checks (candidate edges tried) a greedy planner makes.
    pub attempts: Option<u64>,
    /// Most search states a planner expands.
    pub expansions: Option<u64>,
    /// Most wall time from the start of planning.
    pub wall: Option<Duration>,
}

impl Termination {
    /// No limit at all.
    pub const NEVER: Termination = Termination {
        attempts: None,
        expansions: None,
        wall: None,
    };

    /// A limit of `n` motion checks.
    pub const fn after_attempts(n: u64) -> Termination {
        Termination {
            attempts: Some(n),
            expansions: None,
            wall: None,
        }
    }

    /// A limit of `n` expanded states.
    pub const fn after_expansions(n: u64) -> Termination {
        Termination {
            attempts: None,
            expansions: Some(n),
            wall: None,
        }
    }

    /// The same limits and a wall-time limit of `wall` too.
    pub fn with_wall(self, wall: Duration) -> Termination {
        Termination {
            wall: Some(wall),
            ..self
        }
    }

    /// The limits from now on: what a planner asks while it searches.
    pub fn start(&self) -> TerminationClock {
        TerminationClock {
            limits: *self,
            deadline: self.wall.map(|w| Instant::now() + w),
        }
    }
}

/// [`Termination`] started: a planner asks it whether to stop.
#[derive(Debug, Clone, Copy)]
pub struct TerminationClock {
    limits: Termination,
    deadline: Option<Instant>,
}

impl TerminationClock {
    /// Why to stop now, having made `attempts` motion checks and expanded `expansions` states
    /// (`None`: go on). A spent attempt or expansion budget is [`PlanFailure::Budget`] with the
    /// count, the wall time [`PlanFailure::OutOfTime`].
    pub fn reached(&self, attempts: u64, expansions: u64) -> Option<PlanFailure> {
        if self.limits.attempts.is_some_and(|n| attempts >= n) {
            return Some(PlanFailure::Budget(attempts));
        }
        if self.limits.expansions.is_some_and(|n| expansions >= n) {
            return Some(PlanFailure::Budget(expansions));
        }
        match self.deadline {
            Some(d) if Instant::now() >= d => Some(PlanFailure::OutOfTime {
                ms: self.limits.wall.map_or(0, |w| w.as_millis() as u64),
            }),
            _ => None,
        }
    }

    /// Whether its wall time is spent (never without a wall limit): what a search asks between
    /// the steps its budgets do not count (a state popped and found blocked, say).
    pub fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// The limits this clock runs.
    pub fn limits(&self) -> &Termination {
        &self.limits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_limit_met_is_the_one_reported() {
        let clock = Termination::after_attempts(3).start();
        assert_eq!(clock.reached(2, 1_000_000), None);
        assert_eq!(clock.reached(3, 0), Some(PlanFailure::Budget(3)));
        let clock = Termination::after_expansions(5).start();
        assert_eq!(clock.reached(1_000_000, 4), None);
        assert_eq!(clock.reached(0, 5), Some(PlanFailure::Budget(5)));
    }

    #[test]
    fn a_spent_wall_time_is_out_of_time_and_never_is_never() {
        let clock = Termination::NEVER.with_wall(Duration::ZERO).start();
        assert_eq!(clock.reached(0, 0), Some(PlanFailure::OutOfTime { ms: 0 }));
        assert_eq!(Termination::NEVER.start().reached(u64::MAX, u64::MAX), None);
        let roomy = Termination::after_attempts(10).with_wall(Duration::from_secs(3600));
        assert_eq!(roomy.start().reached(1, 1), None);
        assert_eq!(roomy.start().limits().attempts, Some(10));
    }
}
