//! Safe Interval Path Planning (Phillips & Likhachev, 2011) on a roadmap, as in the paper.
//!
//! States are (vertex, safe interval) with the earliest arrival time in the interval. A state
//! is expanded by trying, for each edge and each safe interval of the edge's target, departures
//! from the earliest time on (waiting at the current vertex within its interval) until a
//! departure's motion is free; the first gives the earliest arrival in that target interval.
//! The search is A* with the static graph distance to the goal in steps as heuristic
//! (admissible and consistent, as every edge takes at least its own number of steps), and ends
//! when the goal is popped in a state its goal test accepts, so the arrival time is optimal on
//! the roadmap. Under [`GoalTest::HoldUntilRest`](dynaplan_core::GoalTest::HoldUntilRest) that
//! is the goal's last safe interval (the one reaching the obstacles' rest), and the heuristic is
//! raised to the step that interval begins at ([`dynaplan_core::GoalWindow::heuristic`], still
//! consistent); a goal occupied at rest fails before any safe interval is computed.
//!
//! Both end poses of a motion lie in safe intervals already, so only its interior poses are
//! checked. Departures later than `max(g, T − 1)` are never tried: from `T − 1` on the world is static,
//! so a later departure meets the same obstacles.

use dynaplan_core::{Plan, PlanFailure, Planner, PlannerOutput, Problem, Waypoint};

use crate::queue::{OpenList, SearchResult, into_output, step_heuristic};
use crate::safe_intervals::{FOREVER, SafeIntervals};

/// SIPP with precomputed safe intervals.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sipp;

struct Node {
    vertex: u32,
    interval: usize,
    arrival: usize,
    parent: Option<usize>,
    /// Departure time from the parent.
    departure: usize,
}

impl Planner for Sipp {
    fn name(&self) -> &str {
        "sipp"
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        into_output(search(problem))
    }
}

fn search(problem: &Problem) -> SearchResult {
    let roadmap = problem.roadmap();
    let checker = problem.checker();
    let horizon = problem.horizon();
    let last = horizon.saturating_sub(1);
    let t0 = problem.start_time();
    let goal = match dynaplan_core::goal_window(problem) {
        Ok(w) => w,
        Err(failure) => return Ok((Err(failure), 0)),
    };
    let safe = SafeIntervals::compute(roadmap, checker, t0)?;
    let Some(start_interval) = safe.find(problem.start(), t0) else {
        return Ok((Err(PlanFailure::StartInCollision), 0));
    };
    let h = step_heuristic(roadmap, problem.goal());
    let Some(h0) = h[problem.start() as usize] else {
        return Ok((Err(PlanFailure::NoPath), 0));
    };
    // best arrival per (vertex, interval)
    let mut base = Vec::with_capacity(roadmap.len() + 1);
    base.push(0usize);
    for v in 0..roadmap.len() as u32 {
        base.push(base[v as usize] + safe.of(v).len());
    }
    let mut best = vec![usize::MAX; base[roadmap.len()]];
    let mut closed = vec![false; best.len()];
    let mut nodes = vec![Node {
        vertex: problem.start(),
        interval: start_interval,
        arrival: t0,
        parent: None,
        departure: t0,
    }];
    best[base[problem.start() as usize] + start_interval] = t0;
    let mut open = OpenList::default();
    open.push(t0, goal.heuristic(t0, h0), 0);
    let mut expanded = 0u64;
    while let Some(id) = open.pop() {
        let (v, iv, g) = (nodes[id].vertex, nodes[id].interval, nodes[id].arrival);
        let key = base[v as usize] + iv;
        if closed[key] || best[key] != g {
            continue;
        }
        closed[key] = true;
        if goal.too_late(g.saturating_add(h[v as usize].unwrap_or(0))) {
            break; // every state left arrives after the deadline
        }
        if v == problem.goal() && goal.accepts(g) {
            return Ok((Ok(reconstruct(&nodes, id)), expanded));
        }
        expanded += 1;
        let end_v = safe.of(v)[iv].end;
        let latest = end_v.min(g.max(last));
        let qv = roadmap.vertex(v);
        for e in roadmap.neighbors(v) {
            if e.to == v {
                continue;
            }
            let Some(hu) = h[e.to as usize] else { continue };
            let d = e.steps as usize;
            for (ju, j) in safe.of(e.to).iter().enumerate() {
                let ukey = base[e.to as usize] + ju;
                if closed[ukey] {
                    continue;
                }
                let lo = g.max(j.start.saturating_sub(d));
                let hi = if j.end == FOREVER {
                    latest
                } else if j.end < d {
                    continue;
                } else {
                    latest.min(j.end - d)
                };
                if j.start > latest.saturating_add(d) {
                    break; // later intervals start later still
                }
                let mut dep = lo;
                while dep <= hi {
                    let arrival = dep + d;
                    if arrival >= best[ukey] || goal.too_late(arrival) {
                        break;
                    }
                    // both end poses lie in safe intervals: only the interior is unknown
                    let m = checker.check_motion_interior(qv, roadmap.vertex(e.to), dep)?;
                    if m.is_free() {
                        best[ukey] = arrival;
                        nodes.push(Node {
                            vertex: e.to,
                            interval: ju,
                            arrival,
                            parent: Some(id),
                            departure: dep,
                        });
                        open.push(arrival, goal.heuristic(arrival, hu), nodes.len() - 1);
                        break;
                    }
                    dep += 1;
                }
            }
        }
    }
    Ok((Err(PlanFailure::NoPath), expanded))
}

fn reconstruct(nodes: &[Node], mut id: usize) -> Plan {
    let mut rev = Vec::new();
    loop {
        let n = &nodes[id];
        rev.push(Waypoint {
            vertex: n.vertex,
            time: n.arrival,
        });
        let Some(p) = n.parent else { break };
        if n.departure > nodes[p].arrival {
            rev.push(Waypoint {
                vertex: nodes[p].vertex,
                time: n.departure,
            });
        }
        id = p;
    }
    rev.reverse();
    Plan::new(rev)
}
