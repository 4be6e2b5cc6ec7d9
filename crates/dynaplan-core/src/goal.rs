//! What reaching the goal means, and what can be known of it before any search.
//!
//! The robot stays at its goal after it arrives, so a plan is only safe if the goal pose stays
//! free from the arrival until the obstacles have come to rest: the *rest step*, the last step
//! of the world's horizon (from it on nothing moves, so a pose free there is free for good).
//! That is [`GoalTest::HoldUntilRest`], the default. The paper (and the authors' code) only
//! tests the arrival itself, [`GoalTest::Arrival`]; the paper's environment presets keep that
//! test for the paper's tables.
//!
//! [`goal_window`] scans the goal pose backwards from the rest step once, before a planner
//! searches: the earliest arrival that may stay ([`GoalWindow::earliest`]), or, when the goal
//! is occupied at rest, a typed failure naming the step from which it is occupied for good. With
//! a [`Problem::deadline`] it also compares the roadmap's shortest arrival at full speed with the
//! deadline. Both answers cost at most one check per step of the horizon — milliseconds, where a
//! complete search would exhaust the roadmap before giving up.

pub use dynaplan_robot::GoalTest;

use crate::plan::PlanFailure;
use crate::problem::Problem;
use crate::roadmap::EdgeMetric;

/// What a planner may accept as the goal reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GoalWindow {
    /// The earliest arrival at the goal vertex that the goal test accepts: every arrival at or
    /// after it (collision-free itself) stays free until rest, none before it does.
    pub earliest: usize,
    /// The latest arrival accepted (the problem's deadline), if any.
    pub deadline: Option<usize>,
}

impl GoalWindow {
    /// Whether arriving at the goal vertex at step `t` (collision-free) reaches the goal.
    pub fn accepts(&self, t: usize) -> bool {
        t >= self.earliest && self.deadline.is_none_or(|d| t <= d)
    }

    /// Whether an arrival anywhere at step `t` is too late for the deadline.
    pub fn too_late(&self, t: usize) -> bool {
        self.deadline.is_some_and(|d| t > d)
    }

    /// A lower bound on the cost of reaching the goal from a state at step `t` whose static
    /// distance to the goal is `h` steps: `max(h, earliest − t)`. Consistent whenever `h` is.
    pub fn heuristic(&self, t: usize, h: usize) -> usize {
        h.max(self.earliest.saturating_sub(t))
    }
}

/// The world's rest step for `problem`: the last step of its horizon, or the start time if that
/// is later. From it on the obstacles no longer move.
pub fn rest_step(problem: &Problem) -> usize {
    problem
        .horizon()
        .saturating_sub(1)
        .max(problem.start_time())
}

/// The goal window of `problem`, computed before any search: the earliest arrival its goal test
/// accepts, or the typed reason no plan can reach the goal. Under
/// [`GoalTest::HoldUntilRest`] it checks the goal pose backwards from the rest step (one
/// collision check per step, and the time between steps in the continuous model) until it meets
/// a collision; under [`GoalTest::Arrival`] it checks nothing. With a deadline it also bounds the
/// arrival from below by the roadmap's static shortest path at full speed.
pub fn goal_window(problem: &Problem) -> Result<GoalWindow, PlanFailure> {
    let t0 = problem.start_time();
    let deadline = problem.deadline();
    let earliest = match problem.goal_test() {
        GoalTest::Arrival => t0,
        GoalTest::HoldUntilRest if problem.goal_hold().is_some() => {
            problem.goal_hold().unwrap_or(t0)
        }
        GoalTest::HoldUntilRest => {
            let checker = problem.checker();
            let q = problem.roadmap().vertex(problem.goal());
            let rest = rest_step(problem);
            let invalid = |e: dynaplan_robot::RobotError| PlanFailure::Invalid(e.to_string());
            // walk back from rest while the goal pose is free (and free between the steps)
            let mut t = rest;
            if !checker.is_free(q, t).map_err(invalid)? {
                // occupied at rest: find where the occupation that lasts begins
                while t > t0 && !checker.is_free(q, t - 1).map_err(invalid)? {
                    t -= 1;
                }
                return Err(PlanFailure::GoalBlockedForGood { from: t });
            }
            while t > t0
                && checker.is_free(q, t - 1).map_err(invalid)?
                && checker.is_free_between(q, q, t - 1).map_err(invalid)?
            {
                t -= 1;
            }
            t
        }
    };
    if let Some(deadline) = deadline {
        if earliest > deadline {
            return Err(PlanFailure::GoalFreeAfterDeadline {
                free_from: earliest,
                deadline,
            });
        }
        let steps = problem
            .roadmap()
            .distances_to(problem.goal(), EdgeMetric::Steps)[problem.start() as usize];
        if !steps.is_finite() {
            return Err(PlanFailure::NoPath);
        }
        let steps = steps as usize;
        if t0 + steps > deadline {
            return Err(PlanFailure::DeadlineUnreachable {
                start_time: t0,
                steps,
                deadline,
            });
        }
    }
    Ok(GoalWindow { earliest, deadline })
}
