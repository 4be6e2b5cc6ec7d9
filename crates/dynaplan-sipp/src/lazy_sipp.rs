//! Lazy SIPP: A* over (vertex, time) that checks nothing until a state is popped.
//!
//! Successors are generated optimistically: moving along an edge arrives `steps` later, as if
//! the edge and its target were free, and waiting one step arrives one step later, as if the
//! vertex stayed free. Only when a state is popped is the motion into it checked (the edge's
//! poses, or the single pose of a wait); a state that fails is dropped, and the later
//! departures that would replace it are already in the queue as successors of the waits before
//! it. The safe intervals SIPP computes up front are thereby never computed at all: the queue
//! discovers only the pieces of them the search needs.
//!
//! The pose at each (vertex, step) is remembered once checked, and is checked before the edge
//! into it, so an obstacle sitting on a vertex is found once for all the motions that end
//! there; of an edge only the interior poses are then checked (its start pose was checked when
//! its source state was popped).
//!
//! In the continuous-time model a wait is also certified between its two steps, and an edge's
//! interior check covers its intervals.
//!
//! Optimality: a state's cost is its time, and an edge is either free (cost as assumed) or
//! absent, so popping in `f = t + h` order and checking on pop is exact A* on the
//! time-expanded graph, the graph SIPP searches in compressed form — the arrival time equals
//! SIPP's. What this costs: the time-expanded graph has a state per (vertex, step) where SIPP
//! has one per safe interval, so where the search must wait out an obstacle it pops more
//! states than SIPP expands (each a motion check of its own), and in the worst case (a goal
//! behind a long blockade) it can check more than SIPP does. From `T − 1` on the world is
//! static, so arrivals at a vertex at or after `T − 1` are one state, and nobody waits there.
//!
//! The goal is reached when it is popped at a step its goal test accepts
//! ([`dynaplan_core::goal_window`], computed first): under the default hold-until-rest test an
//! earlier arrival there is a state like any other, and the heuristic is raised to the first
//! accepted step.

use dynaplan_core::{Plan, PlanFailure, Planner, PlannerOutput, Problem, Termination, Waypoint};

use crate::queue::{OpenList, SearchResult, into_output, step_heuristic};

/// Lazy SIPP (lazy A* on the time-expanded roadmap).
#[derive(Debug, Clone, Copy, Default)]
pub struct LazySipp;

struct Node {
    vertex: u32,
    time: usize,
    parent: Option<usize>,
}

impl Planner for LazySipp {
    fn name(&self) -> &str {
        "lazy-sipp"
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        into_output(search(problem, &Termination::NEVER))
    }

    fn plan_until(&self, problem: &Problem, until: &Termination) -> Option<PlannerOutput> {
        Some(into_output(search(problem, until)))
    }
}

/// The search, giving up when `until` is reached (its expansions and wall time).
fn search(problem: &Problem, until: &Termination) -> SearchResult {
    let clock = until.start();
    let roadmap = problem.roadmap();
    let checker = problem.checker();
    let last = problem.horizon().saturating_sub(1);
    let t0 = problem.start_time();
    let goal = match dynaplan_core::goal_window(problem) {
        Ok(w) => w,
        Err(failure) => return Ok((Err(failure), 0)),
    };
    let h = step_heuristic(roadmap, problem.goal());
    let Some(h0) = h[problem.start() as usize] else {
        return Ok((Err(PlanFailure::NoPath), 0));
    };
    // closed[(v, t)] for t < last, and closed_static[v] for t ≥ last
    let slots = last.saturating_sub(t0).max(1);
    let mut closed = vec![false; roadmap.len() * slots];
    let mut closed_static = vec![false; roadmap.len()];
    let mut is_closed = |v: u32, t: usize, set: bool| -> bool {
        let cell = if t >= last {
            &mut closed_static[v as usize]
        } else {
            &mut closed[v as usize * slots + (t - t0)]
        };
        let was = *cell;
        if set {
            *cell = true;
        }
        was
    };
    // what is known of each (vertex, step): 0 unknown, 1 free, 2 in collision; steps from
    // `last` on share one cell (the world is static there)
    let cols = last.saturating_sub(t0) + 1;
    let mut known = vec![0u8; roadmap.len() * cols];
    let mut point_free = |v: u32, t: usize| -> Result<bool, dynaplan_core::RobotError> {
        let cell = &mut known[v as usize * cols + (t.min(last) - t0.min(last))];
        if *cell == 0 {
            *cell = if checker.is_free(roadmap.vertex(v), t)? {
                1
            } else {
                2
            };
        }
        Ok(*cell == 1)
    };
    let mut nodes = vec![Node {
        vertex: problem.start(),
        time: t0,
        parent: None,
    }];
    let mut open = OpenList::default();
    open.push(t0, goal.heuristic(t0, h0), 0);
    let mut expanded = 0u64;
    while let Some(id) = open.pop() {
        let (v, t) = (nodes[id].vertex, nodes[id].time);
        if is_closed(v, t, false) {
            continue;
        }
        // a wall limit holds between expansions too: a pop found blocked is checked, not
        // expanded
        if clock.out_of_time() {
            return Ok((
                Err(clock.reached(0, expanded).unwrap_or(PlanFailure::NoPath)),
                expanded,
            ));
        }
        // the lazy check of the motion into this state
        // the end pose first (remembered, and shared by every motion into it), then the
        // interior of the edge; the start pose was checked when the parent was popped
        let free = point_free(v, t)?
            && match nodes[id].parent {
                None => true,
                Some(p) => {
                    let (pv, pt) = (nodes[p].vertex, nodes[p].time);
                    let qv = roadmap.vertex(v);
                    if pv == v {
                        // a wait: free between the two steps too (continuous model)
                        checker.is_free_between(qv, qv, pt)?
                    } else {
                        checker
                            .check_motion_interior(roadmap.vertex(pv), qv, pt)?
                            .is_free()
                    }
                }
            };
        if !free {
            if nodes[id].parent.is_none() {
                return Ok((Err(PlanFailure::StartInCollision), expanded));
            }
            continue;
        }
        is_closed(v, t, true);
        if v == problem.goal() && goal.accepts(t) {
            return Ok((Ok(reconstruct(&nodes, id)), expanded));
        }
        if let Some(stop) = clock.reached(0, expanded) {
            return Ok((Err(stop), expanded));
        }
        expanded += 1;
        for e in roadmap.neighbors(v) {
            if e.to == v {
                continue;
            }
            let Some(hu) = h[e.to as usize] else { continue };
            let arrival = t + e.steps as usize;
            if is_closed(e.to, arrival, false) || goal.too_late(arrival + hu) {
                continue;
            }
            nodes.push(Node {
                vertex: e.to,
                time: arrival,
                parent: Some(id),
            });
            open.push(arrival, goal.heuristic(arrival, hu), nodes.len() - 1);
        }
        let hv = h[v as usize].unwrap_or(0);
        if t < last && !is_closed(v, t + 1, false) && !goal.too_late(t + 1 + hv) {
            nodes.push(Node {
                vertex: v,
                time: t + 1,
                parent: Some(id),
            });
            open.push(t + 1, goal.heuristic(t + 1, hv), nodes.len() - 1);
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
            time: n.time,
        });
        match n.parent {
            Some(p) => id = p,
            None => break,
        }
    }
    rev.reverse();
    Plan::new(rev).compact()
}
