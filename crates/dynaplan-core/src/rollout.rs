//! Greedy rollouts on a roadmap with the learned planner's stepping rules, optionally with
//! backtracking. Dijkstra-H and GNN-TE differ only in how they rank the edges.
//!
//! Rules (the authors' `eval.py`; the paper's Algorithms 3–4 state none of them): from the
//! current vertex at step `t` the candidates are its edges, self-loop included; a self-loop
//! (waiting one step) is allowed at most once in a row ([`RolloutConfig::max_waits`] raises
//! that: ours, not the paper's); no step goes straight back to the previous vertex; a vertex
//! once left is never entered again, but for the goal: an arrival there that the goal test
//! refuses (the goal pose is hit before the obstacles rest) is not the end, and the rollout goes
//! on from it (and may come back). Candidates are tried best first, each checked as a motion
//! starting at `t`; the first free one is taken. Without backtracking, a vertex with no free
//! candidate is a dead end. Two ways to backtrack ([`Backtracking`]), both of which begin with
//! exactly the rollout without backtracking, so backtracking only adds successes:
//!
//! * **the reference's** ([`Backtracking::Stack`], the paper's "w. BT"; [`mod@history`]): one
//!   global history of untried single edges, the top one discarded at a dead end, then the
//!   others tried one by one, no vertex ranked twice, the previous vertex never restored;
//! * **depth-first** ([`Backtracking::DepthFirst`], ours): a rollout that gets stuck returns to
//!   the previous vertex, with the state it had there, and continues with its next free
//!   candidate; each vertex is left along at most `k` of its candidates (collisions do not
//!   count). It searches every candidate it keeps, so it solves more than the reference's.

pub mod history;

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

/// How a rollout recovers from a dead end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backtracking {
    /// It does not: a dead end is a failure.
    #[default]
    None,
    /// The reference's global history of untried edges ([`mod@history`]): `push` unchecked
    /// candidates after each one taken (the paper's top-5 is `push = 4`).
    Stack {
        /// Candidates pushed after the one taken.
        push: usize,
    },
    /// Depth-first search, each vertex left along at most `top_k` free candidates.
    DepthFirst {
        /// Most candidates a vertex is left along.
        top_k: usize,
    },
}

impl Backtracking {
    /// The reference's backtracking as the paper runs it ("w. BT": 4 candidates pushed after
    /// each one taken, the top 5).
    pub const PAPER: Backtracking = Backtracking::Stack { push: 4 };
    /// Our depth-first search over each vertex's top 5 free edges.
    pub const DEPTH_FIRST: Backtracking = Backtracking::DepthFirst { top_k: 5 };
}

impl std::fmt::Display for Backtracking {
    /// `none`, `history` (with `:N` unless N is the paper's 4) or `dfs` (`:K` unless 5).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Backtracking::None => write!(f, "none"),
            Backtracking::Stack { push: 4 } => write!(f, "history"),
            Backtracking::Stack { push } => write!(f, "history:{push}"),
            Backtracking::DepthFirst { top_k: 5 } => write!(f, "dfs"),
            Backtracking::DepthFirst { top_k } => write!(f, "dfs:{top_k}"),
        }
    }
}

impl std::str::FromStr for Backtracking {
    type Err = String;

    /// `none`; `history` (the reference's stack, 4 pushed: the paper's "w. BT") or `history:N`;
    /// `dfs` (depth-first over the top 5) or `dfs:K`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (kind, count) = match s.split_once(':') {
            Some((k, n)) => {
                let n: usize =
                    n.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                        format!("backtracking `{s}`: `{n}` is not a positive count")
                    })?;
                (k, Some(n))
            }
            None => (s, None),
        };
        match (kind, count) {
            ("none", None) => Ok(Backtracking::None),
            ("history", n) => Ok(Backtracking::Stack {
                push: n.unwrap_or(4),
            }),
            ("dfs", k) => Ok(Backtracking::DepthFirst {
                top_k: k.unwrap_or(5),
            }),
            _ => Err(format!(
                "unknown backtracking `{s}` (known: none, history, history:N, dfs, dfs:K)"
            )),
        }
    }
}

/// The paper's rule: at most one wait (self-loop) in a row.
pub const PAPER_MAX_WAITS: usize = 1;

/// The paper's protocol: a learned planner plans once, on the problem's roadmap (the authors'
/// evaluation never reaches its dead-end retry: `shared/reference/reference-facts.md`).
pub const PAPER_PLAN_ATTEMPTS: usize = 1;

/// How a rollout searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RolloutConfig {
    /// How a dead end is recovered from.
    pub backtracking: Backtracking,
    /// When to give up: most motion checks (candidate attempts), most steps taken, wall time.
    pub until: crate::Termination,
    /// Most self-loops (one-step waits) in a row: 1 is the paper's rule; more lets a rollout
    /// wait out an obstacle that blocks every edge for longer than a step.
    pub max_waits: usize,
}

impl Default for RolloutConfig {
    fn default() -> Self {
        RolloutConfig {
            backtracking: Backtracking::None,
            until: crate::Termination::after_attempts(100_000),
            max_waits: PAPER_MAX_WAITS,
        }
    }
}

struct Frame {
    at: Waypoint,
    /// Vertex before this one (ignoring waits).
    prev: Option<u32>,
    /// Self-loops taken in a row to reach this frame.
    waits: usize,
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
    let goal = match crate::goal_window(problem) {
        Ok(w) => w,
        Err(failure) => return fail(failure, 0),
    };
    match config.backtracking {
        Backtracking::Stack { push } => {
            history::history_rollout(problem, ranker, push, config, goal)
        }
        Backtracking::None => depth_first(problem, ranker, None, config, goal),
        Backtracking::DepthFirst { top_k } => {
            depth_first(problem, ranker, Some(top_k), config, goal)
        }
    }
}

/// The candidates out of `at` allowed by the stepping rules, `waits` self-loops having been
/// taken in a row of at most `max_waits`.
fn allowed_edges(
    problem: &Problem,
    at: Waypoint,
    prev: Option<u32>,
    (waits, max_waits): (usize, usize),
    visited: &[bool],
) -> Vec<Edge> {
    problem
        .roadmap()
        .neighbors(at.vertex)
        .iter()
        .copied()
        .filter(|e| {
            if e.to == at.vertex {
                waits < max_waits
            } else {
                Some(e.to) != prev && (!visited[e.to as usize] || e.to == problem.goal())
            }
        })
        .collect()
}

/// `allowed` in the ranker's order (indices it leaves out are dropped).
fn ranked(
    problem: &Problem,
    ranker: &mut dyn EdgeRanker,
    at: Waypoint,
    allowed: Vec<Edge>,
) -> Vec<Edge> {
    ranker
        .rank(problem, at, &allowed)
        .into_iter()
        .filter_map(|i| allowed.get(i).copied())
        .collect()
}

/// Checks moving along `edge` from `at` (a wait for a self-loop); a step arriving after the
/// deadline is refused unchecked.
fn try_edge(
    problem: &Problem,
    at: Waypoint,
    edge: Edge,
) -> Result<bool, dynaplan_robot::RobotError> {
    if problem
        .deadline()
        .is_some_and(|d| at.time + edge.steps as usize > d)
    {
        return Ok(false);
    }
    let roadmap = problem.roadmap();
    let checker = problem.checker();
    let q = roadmap.vertex(at.vertex);
    let check = if edge.to == at.vertex {
        // the wait's one new pose, and (continuous model) the time between
        let m = checker.check_wait(q, at.time + 1, at.time + 1)?;
        return Ok(m.is_free() && checker.is_free_between(q, q, at.time)?);
    } else {
        checker.check_motion(q, roadmap.vertex(edge.to), at.time)
    };
    check.map(|c| c.is_free())
}

fn fail(result: PlanFailure, expanded: u64) -> PlannerOutput {
    PlannerOutput {
        result: Err(result),
        expanded_states: expanded,
    }
}

/// The start state and the visited set holding it, after checking the start pose (`Err`: the
/// rollout ends there).
fn begin(problem: &Problem) -> Result<(Waypoint, Vec<bool>), PlannerOutput> {
    let start = Waypoint {
        vertex: problem.start(),
        time: problem.start_time(),
    };
    match problem
        .checker()
        .is_free(problem.roadmap().vertex(start.vertex), start.time)
    {
        Ok(true) => {}
        Ok(false) => return Err(fail(PlanFailure::StartInCollision, 0)),
        Err(e) => return Err(fail(PlanFailure::Invalid(e.to_string()), 0)),
    }
    let mut visited = vec![false; problem.roadmap().len()];
    visited[start.vertex as usize] = true;
    Ok((start, visited))
}

/// No backtracking (`top_k = None`), or depth-first backtracking.
fn depth_first(
    problem: &Problem,
    ranker: &mut dyn EdgeRanker,
    top_k: Option<usize>,
    config: RolloutConfig,
    goal: crate::GoalWindow,
) -> PlannerOutput {
    let (clock, max_waits) = (config.until.start(), config.max_waits);
    let (start, mut visited) = match begin(problem) {
        Ok(s) => s,
        Err(out) => return out,
    };
    let frame = |at: Waypoint, prev, waits, visited: &[bool], ranker: &mut dyn EdgeRanker| Frame {
        at,
        prev,
        waits,
        candidates: ranked(
            problem,
            ranker,
            at,
            allowed_edges(problem, at, prev, (waits, max_waits), visited),
        ),
        next: 0,
        taken: 0,
    };
    let mut stack: Vec<Frame> = vec![frame(start, None, 0, &visited, ranker)];
    let mut expanded = 1u64;
    let mut attempts = 0u64;
    loop {
        let Some(top) = stack.last_mut() else {
            return fail(PlanFailure::NoPath, expanded);
        };
        if top.at.vertex == problem.goal() && goal.accepts(top.at.time) {
            let waypoints = stack.iter().map(|f| f.at).collect();
            return PlannerOutput {
                result: Ok(Plan::new(waypoints)),
                expanded_states: expanded,
            };
        }
        let spent = top_k.is_some_and(|k| top.taken >= k);
        if top.next >= top.candidates.len() || spent {
            if top_k.is_none() {
                let at = top.at;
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
        if let Some(stop) = clock.reached(attempts, expanded) {
            return fail(stop, expanded);
        }
        let edge = top.candidates[top.next];
        top.next += 1;
        attempts += 1;
        let at = top.at;
        match try_edge(problem, at, edge) {
            Ok(true) => {
                let waited = edge.to == at.vertex;
                let prev = if waited { top.prev } else { Some(at.vertex) };
                let waits = if waited { top.waits + 1 } else { 0 };
                top.taken += 1;
                let next = Waypoint {
                    vertex: edge.to,
                    time: at.time + edge.steps as usize,
                };
                visited[edge.to as usize] = true;
                let f = frame(next, prev, waits, &visited, ranker);
                stack.push(f);
                expanded += 1;
            }
            Ok(false) => {}
            Err(e) => return fail(PlanFailure::Invalid(e.to_string()), expanded),
        }
    }
}
