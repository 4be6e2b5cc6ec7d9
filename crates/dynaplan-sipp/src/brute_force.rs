//! Exhaustive breadth-first search over (vertex, time), for tests, and the same search under a
//! limit on waits in a row.
//!
//! Every state reachable at step `t` is expanded before any at `t + 1`, every motion checked
//! eagerly; the first step at which the goal is reached is the optimal arrival. Past `T − 1` the
//! world is static, so a vertex reached at or after `T − 1` is not expanded again, and the search
//! ends when no layer is left. Slow by design and independent of the safe-interval machinery:
//! the goal test (the goal pose held until the obstacles rest, by default) is checked pose by
//! pose at each arrival.
//!
//! [`WaitLimitedBruteForce`] adds to each state the waits taken in a row to reach it and allows
//! at most `max_waits` (a state reached with fewer waits in a row dominates the same vertex and
//! step reached with more). It is complete and optimal under that rule with revisits allowed, so
//! what it cannot solve no planner under the rule can — the learned planner and Dijkstra-H,
//! which also forbid revisits and immediate returns, included: an upper bound on their success.

use std::collections::BTreeMap;

use dynaplan_core::{Plan, PlanFailure, Planner, PlannerOutput, Problem, Waypoint};

use crate::queue::{SearchResult, into_output};

/// Brute-force time-expanded search (tests only: it checks every reachable state).
#[derive(Debug, Clone, Copy, Default)]
pub struct BruteForce;

impl Planner for BruteForce {
    fn name(&self) -> &str {
        "brute-force"
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        into_output(search(problem, usize::MAX))
    }
}

/// Brute-force time-expanded search with at most `max_waits` one-step waits in a row: the
/// earliest arrival under that rule (revisits allowed), or none if no plan under the rule
/// exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WaitLimitedBruteForce {
    /// Most one-step waits in a row (the paper's learned planner: 1).
    pub max_waits: usize,
}

impl Planner for WaitLimitedBruteForce {
    fn name(&self) -> &str {
        "brute-force-waits"
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        into_output(search(problem, self.max_waits))
    }
}

fn search(problem: &Problem, max_waits: usize) -> SearchResult {
    let roadmap = problem.roadmap();
    let checker = problem.checker();
    let last = problem.horizon().saturating_sub(1);
    let t0 = problem.start_time();
    let n = roadmap.len();
    // what can be known before the search, as every planner reports it (the search below
    // still tests the goal on its own)
    if let Err(failure) = dynaplan_core::goal_window(problem) {
        return Ok((Err(failure), 0));
    }
    if !checker.is_free(roadmap.vertex(problem.start()), t0)? {
        return Ok((Err(PlanFailure::StartInCollision), 0));
    }
    // pending[t] = vertex → (waits in a row on arrival, parent waypoint)
    let mut pending: BTreeMap<usize, BTreeMap<u32, (usize, Waypoint)>> = BTreeMap::new();
    let mut parent_of: BTreeMap<(u32, usize), Waypoint> = BTreeMap::new();
    pending.entry(t0).or_default();
    let mut reached_static = vec![false; n];
    let mut frontier: Vec<(u32, usize)> = vec![(problem.start(), 0)];
    let mut t = t0;
    let mut expanded = 0u64;
    // whether the goal test accepts arriving at the goal at step `t`: checked here pose by
    // pose, independently of `goal_window`
    let qg = roadmap.vertex(problem.goal());
    let accepts = |t: usize| -> Result<bool, dynaplan_core::RobotError> {
        if problem.deadline().is_some_and(|d| t > d) {
            return Ok(false);
        }
        if problem.goal_test() == dynaplan_core::GoalTest::HoldUntilRest {
            for s in t + 1..=dynaplan_core::rest_step(problem) {
                if !checker.is_free_between(qg, qg, s - 1)? || !checker.is_free(qg, s)? {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    };
    loop {
        if problem.deadline().is_some_and(|d| t > d) {
            return Ok((Err(PlanFailure::NoPath), expanded));
        }
        if frontier.iter().any(|&(v, _)| v == problem.goal()) && accepts(t)? {
            let mut rev = vec![Waypoint {
                vertex: problem.goal(),
                time: t,
            }];
            while let Some(p) =
                parent_of.get(&(rev.last().unwrap().vertex, rev.last().unwrap().time))
            {
                rev.push(*p);
            }
            rev.reverse();
            return Ok((Ok(Plan::new(rev).compact()), expanded));
        }
        for &(v, waits) in &frontier {
            expanded += 1;
            if t >= last {
                reached_static[v as usize] = true;
            }
            let here = Waypoint { vertex: v, time: t };
            let qv = roadmap.vertex(v);
            // whether `u` is in layer `l` with at most `w` waits in a row (any, without a limit)
            let known = |l: &BTreeMap<u32, (usize, Waypoint)>, u: u32, w: usize| {
                l.get(&u)
                    .is_some_and(|&(had, _)| had <= w || max_waits == usize::MAX)
            };
            // wait one step (pointless once static: the state is already known)
            if t < last
                && waits < max_waits
                && !pending
                    .get(&(t + 1))
                    .is_some_and(|l| known(l, v, waits + 1))
                && checker.is_free(qv, t + 1)?
                && checker.is_free_between(qv, qv, t)?
            {
                let layer = pending.entry(t + 1).or_default();
                layer.insert(v, (waits + 1, here));
            }
            for e in roadmap.neighbors(v) {
                if e.to == v {
                    continue;
                }
                let arrival = t + e.steps as usize;
                if pending.get(&arrival).is_some_and(|l| known(l, e.to, 0)) {
                    continue;
                }
                if checker.check_motion(qv, roadmap.vertex(e.to), t)?.is_free() {
                    pending.entry(arrival).or_default().insert(e.to, (0, here));
                }
            }
        }
        pending.remove(&t);
        // next layer
        let Some((&next_t, _)) = pending.iter().next() else {
            return Ok((Err(PlanFailure::NoPath), expanded));
        };
        let layer = pending.get(&next_t).cloned().unwrap_or_default();
        frontier = layer
            .iter()
            .filter(|(v, _)| !(next_t >= last && reached_static[**v as usize]))
            .map(|(v, &(waits, _))| (*v, waits))
            .collect();
        for (v, (_, p)) in layer {
            parent_of.entry((v, next_t)).or_insert(p);
        }
        t = next_t;
    }
}
