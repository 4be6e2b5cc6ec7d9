//! Exhaustive breadth-first search over (vertex, time), for tests.
//!
//! Every state reachable at step `t` is expanded before any at `t + 1`, every motion checked
//! eagerly; the first step at which the goal is reached is the optimal arrival. Past `T − 1` the
//! world is static, so a vertex reached at or after `T − 1` is not expanded again, and the search
//! ends when no layer is left. Slow by design and independent of the safe-interval machinery.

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
        into_output(search(problem))
    }
}

fn search(problem: &Problem) -> SearchResult {
    let roadmap = problem.roadmap();
    let checker = problem.checker();
    let last = problem.horizon().saturating_sub(1);
    let t0 = problem.start_time();
    let n = roadmap.len();
    if !checker.is_free(roadmap.vertex(problem.start()), t0)? {
        return Ok((Err(PlanFailure::StartInCollision), 0));
    }
    // arrivals[t] = vertex → parent waypoint
    let mut pending: BTreeMap<usize, BTreeMap<u32, Waypoint>> = BTreeMap::new();
    let mut parent_of: BTreeMap<(u32, usize), Waypoint> = BTreeMap::new();
    pending.entry(t0).or_default();
    let mut reached_static = vec![false; n];
    let mut frontier: Vec<u32> = vec![problem.start()];
    let mut t = t0;
    let mut expanded = 0u64;
    loop {
        if frontier.contains(&problem.goal()) {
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
        for &v in &frontier {
            expanded += 1;
            if t >= last {
                reached_static[v as usize] = true;
            }
            let here = Waypoint { vertex: v, time: t };
            let qv = roadmap.vertex(v);
            // wait one step (pointless once static: the state is already known)
            if t < last && checker.is_free(qv, t + 1)? && checker.is_free_between(qv, qv, t)? {
                let layer = pending.entry(t + 1).or_default();
                layer.entry(v).or_insert(here);
            }
            for e in roadmap.neighbors(v) {
                if e.to == v {
                    continue;
                }
                let arrival = t + e.steps as usize;
                if pending.get(&arrival).is_some_and(|l| l.contains_key(&e.to)) {
                    continue;
                }
                if checker.check_motion(qv, roadmap.vertex(e.to), t)?.is_free() {
                    pending.entry(arrival).or_default().insert(e.to, here);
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
            .map(|(v, _)| *v)
            .collect();
        for (v, p) in layer {
            parent_of.entry((v, next_t)).or_insert(p);
        }
        t = next_t;
    }
}
