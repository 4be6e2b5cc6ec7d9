//! Greedy rollouts on a roadmap with the learned planner's stepping rules, optionally with
//! top-k backtracking. Dijkstra-H and GNN-TE differ only in how they rank the edges.
//!
//! Rules (paper, §4 and Algorithm 3): from the current vertex at step `t` the candidates are its
//! edges, self-loop included; a self-loop (waiting one step) is allowed at most once in a row;
//! no step goes straight back to the previous vertex; no vertex is visited twice. Candidates are
//! tried best first, each checked as a motion starting at `t`; the first free one is taken.
//! Without backtracking, a vertex with no free candidate is a dead end. With backtracking
//! (top-k), a rollout that gets stuck returns to the previous vertex and continues with its next
//! free candidate; each vertex is left along at most `k` of its candidates (collisions do not
//! count), so the first descent is exactly the rollout without backtracking and backtracking
//! only adds successes.

use crate::plan::{Plan, PlanFailure, Waypoint};
use crate::planner::PlannerOutput;
use crate::problem::Problem;
use crate::roadmap::Edge;

/// Orders the edges out of a vertex, best first.
pub trait EdgeRanker {
    /// Indices into `edges` (the edges out of `at.vertex`, self-loop included, already filtered
    /// by the stepping rules), best first. Indices left out are not tried.
    fn rank(&mut self, problem: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize>;
}

/// How a rollout searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RolloutConfig {
    /// `Some(k)`: backtrack when stuck, leaving each vertex along at most `k` free candidates.
    pub backtrack_top_k: Option<usize>,
    /// Most motion checks (candidate attempts) before giving up.
    pub max_attempts: u64,
}

impl Default for RolloutConfig {
    fn default() -> Self {
        RolloutConfig {
            backtrack_top_k: None,
            max_attempts: 100_000,
        }
    }
}

struct Frame {
    at: Waypoint,
    /// Vertex before this one (ignoring waits).
    prev: Option<u32>,
    candidates: Vec<Edge>,
    next: usize,
    /// Candidates this frame has descended along.
    taken: usize,
}

/// Rolls out from the problem's start, ranking edges with `ranker`.
pub fn rollout(
    problem: &Problem,
    ranker: &mut dyn EdgeRanker,
    config: RolloutConfig,
) -> PlannerOutput {
    let roadmap = problem.roadmap();
    let checker = problem.checker();
    let start = Waypoint {
        vertex: problem.start(),
        time: problem.start_time(),
    };
    let fail = |result: PlanFailure, expanded: u64| PlannerOutput {
        result: Err(result),
        expanded_states: expanded,
    };
    match checker.is_free(roadmap.vertex(start.vertex), start.time) {
        Ok(true) => {}
        Ok(false) => return fail(PlanFailure::StartInCollision, 0),
        Err(e) => return fail(PlanFailure::Invalid(e.to_string()), 0),
    }
    let mut visited = vec![false; roadmap.len()];
    visited[start.vertex as usize] = true;
    let mut stack: Vec<Frame> = Vec::new();
    let mut expanded = 0u64;
    let mut attempts = 0u64;
    let push = |stack: &mut Vec<Frame>,
                at: Waypoint,
                prev: Option<u32>,
                waited: bool,
                visited: &[bool],
                ranker: &mut dyn EdgeRanker| {
        let allowed: Vec<Edge> = roadmap
            .neighbors(at.vertex)
            .iter()
            .copied()
            .filter(|e| {
                if e.to == at.vertex {
                    !waited
                } else {
                    Some(e.to) != prev && !visited[e.to as usize]
                }
            })
            .collect();
        let order = ranker.rank(problem, at, &allowed);
        let candidates = order
            .into_iter()
            .filter_map(|i| allowed.get(i).copied())
            .collect();
        stack.push(Frame {
            at,
            prev,
            candidates,
            next: 0,
            taken: 0,
        });
    };
    push(&mut stack, start, None, false, &visited, ranker);
    expanded += 1;
    loop {
        let Some(frame) = stack.last_mut() else {
            return fail(PlanFailure::NoPath, expanded);
        };
        if frame.at.vertex == problem.goal() {
            let waypoints = stack.iter().map(|f| f.at).collect();
            return PlannerOutput {
                result: Ok(Plan::new(waypoints)),
                expanded_states: expanded,
            };
        }
        let spent = config.backtrack_top_k.is_some_and(|k| frame.taken >= k);
        if frame.next >= frame.candidates.len() || spent {
            if config.backtrack_top_k.is_none() {
                let at = frame.at;
                return fail(
                    PlanFailure::DeadEnd {
                        vertex: at.vertex,
                        time: at.time,
                    },
                    expanded,
                );
            }
            stack.pop();
            continue;
        }
        if attempts >= config.max_attempts {
            return fail(PlanFailure::Budget(attempts), expanded);
        }
        let edge = frame.candidates[frame.next];
        frame.next += 1;
        attempts += 1;
        let at = frame.at;
        let q = roadmap.vertex(at.vertex);
        let check = if edge.to == at.vertex {
            checker.check_wait(q, at.time + 1, at.time + 1)
        } else {
            checker.check_motion(q, roadmap.vertex(edge.to), at.time)
        };
        match check {
            Ok(c) if c.is_free() => {
                let waited = edge.to == at.vertex;
                let prev = if waited { frame.prev } else { Some(at.vertex) };
                frame.taken += 1;
                let next = Waypoint {
                    vertex: edge.to,
                    time: at.time + edge.steps as usize,
                };
                visited[edge.to as usize] = true;
                push(&mut stack, next, prev, waited, &visited, ranker);
                expanded += 1;
            }
            Ok(_) => {}
            Err(e) => return fail(PlanFailure::Invalid(e.to_string()), expanded),
        }
    }
}
