//! Where to go when the goal is out of reach as predicted: the nearest **refuge**, a roadmap
//! vertex that stays free from the robot's arrival there until the obstacles rest.
//!
//! One search to any refuge instead of one search per candidate: a time-expanded search in
//! time order from the robot's vertex and step, each state `(vertex, step)` reached at most once,
//! actions *wait one step* and *run an edge* (the world's motion check, certified between the
//! steps in the continuous model), ending at the first state whose vertex is free from then on
//! until the rest step (checked by walking back from the rest step once per vertex reached).
//!
//! The motions are checked lazily: a state's successors are queued unchecked, each with the
//! state it would be reached from, and a motion is checked when its candidate is popped — in
//! time order, then vertex, then the order the states it comes from were reached, so the first
//! free one is the one an eager search (checking every motion out of a state as it is
//! expanded) would have kept: the same refuge by the same way, without checking the motions
//! that arrive after it is found.
//! After the rest step nothing moves, so any free state reached then is a refuge: the search
//! ends.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use dynaplan_core::{CollisionChecker, Plan, Roadmap, Waypoint};
use dynaplan_robot::RobotError;

/// The earliest plan from vertex `start` of `roadmap` at step `t0` to a refuge (module docs),
/// `None` when there is none, or `budget` states (if any) were expanded first, or the
/// `deadline` (if any) passed first. `world`: the world (or a cache in front of it, which a
/// search to the goal just before may have filled).
pub fn nearest_refuge(
    world: &dyn CollisionChecker,
    roadmap: &Roadmap,
    start: u32,
    t0: usize,
    budget: Option<u64>,
    deadline: Option<Instant>,
) -> Result<Option<Plan>, RobotError> {
    let rest = world.horizon().saturating_sub(1).max(t0);
    let n = roadmap.len();
    let slots = rest - t0 + 1;
    // the earliest step from which each vertex stays free until rest (`Some(None)`: occupied
    // at rest), computed when first needed
    let mut safe_from: Vec<Option<Option<usize>>> = vec![None; n];
    let mut safe = |v: u32| -> Result<Option<usize>, RobotError> {
        if let Some(s) = safe_from[v as usize] {
            return Ok(s);
        }
        let q = roadmap.vertex(v);
        let s = if world.is_free(q, rest)? {
            let mut t = rest;
            while t > t0 && world.is_free(q, t - 1)? && world.is_free_between(q, q, t - 1)? {
                t -= 1;
            }
            Some(t)
        } else {
            None
        };
        safe_from[v as usize] = Some(s);
        Ok(s)
    };
    let slot = |v: u32, t: usize| v as usize * slots + (t.min(rest) - t0);
    let mut parent: Vec<Option<(u32, usize)>> = vec![None; n * slots];
    let mut seen = vec![false; n * slots];
    // the candidate states, each with the state it would be reached from: `(step, vertex,
    // from step, from vertex)`, the start reached from itself
    let mut open = BinaryHeap::new();
    open.push(Reverse((t0, start, t0, start)));
    let mut expanded = 0u64;
    while let Some(Reverse((t, v, pt, pv))) = open.pop() {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            return Ok(None);
        }
        if seen[slot(v, t)] {
            continue;
        }
        // the motion into the state, checked now (the start is where the robot is)
        if t > t0 {
            let (from, q) = (roadmap.vertex(pv), roadmap.vertex(v));
            let free = if pv == v {
                world.is_free_between(q, q, pt)? && world.is_free(q, t)?
            } else {
                world.check_motion_interior(from, q, pt)?.is_free() && world.is_free(q, t)?
            };
            if !free {
                continue;
            }
            parent[slot(v, t)] = Some((pv, pt));
        }
        seen[slot(v, t)] = true;
        if safe(v)?.is_some_and(|s| s <= t) {
            return Ok(Some(rebuild(&parent, &slot, (v, t), t0, start)));
        }
        if t >= rest || budget.is_some_and(|b| expanded >= b) {
            // past rest nothing moves: a free state there would have been a refuge
            continue;
        }
        expanded += 1;
        if !seen[slot(v, t + 1)] {
            open.push(Reverse((t + 1, v, t, v)));
        }
        for e in roadmap.neighbors(v) {
            let arrival = t + e.steps as usize;
            if e.to == v || arrival > rest || seen[slot(e.to, arrival)] {
                continue;
            }
            open.push(Reverse((arrival, e.to, t, v)));
        }
    }
    Ok(None)
}

/// The plan the search's parents lead to, ending at `(v, t)`.
fn rebuild(
    parent: &[Option<(u32, usize)>],
    slot: &impl Fn(u32, usize) -> usize,
    (mut v, mut t): (u32, usize),
    t0: usize,
    start: u32,
) -> Plan {
    let mut rev = vec![Waypoint { vertex: v, time: t }];
    while (v, t) != (start, t0) {
        let Some((pv, pt)) = parent[slot(v, t)] else {
            break;
        };
        (v, t) = (pv, pt);
        rev.push(Waypoint { vertex: v, time: t });
    }
    rev.reverse();
    Plan::new(rev)
}
