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
//!
//! From `T − 1` on every check is asked at `T − 1` itself (the same answer in a world at rest,
//! and one entry of a check cache for every later step). And a search that keeps running into
//! the world at rest grows the **goal's basin at rest** beside it (`goal_basin`: the
//! vertices joined to the goal by motions free at rest, found backwards from the goal: the
//! goal's own edges at the first state at rest popped, until one of them is free
//! ([`SMALL_BASIN`]), then one motion check per state at rest popped, after [`BASIN_AFTER`] of
//! them are closed); once the basin is
//! known, states that cannot reach it are dropped — exactly those with no way to the goal, so
//! the plan found is the same, and a search with no plan because an obstacle rests around the
//! goal ends without closing every vertex the robot can reach at rest. The basin grows in
//! order of its vertices' steps to the goal at rest, so while it grows it also bounds the cost
//! of every state at rest from below (exact for a vertex in it, the basin's radius for one
//! outside) — a sharper heuristic than the roadmap's distance where an obstacle resting between
//! the robot and the goal makes the way round long. A state queued before its bound rose is
//! queued again at its bound before it is checked, so states still close in the order of a
//! consistent heuristic and the arrival is still SIPP's; a motion at rest the basin found free
//! is not asked again.
//!
//! A motion departing before rest and arriving after it that collides at a pose at or after the
//! rest step meets the same collision at every later departure (the same pose, later, in the
//! world at rest): the search remembers, per edge, the first departure that does, and drops
//! later departures along that edge without a check. Where an obstacle rests across an edge the
//! robot could take from a vertex where it waits before rest, that is one check instead of one
//! per step waited.
//!
//! The search is resumable ([`Planner::begin`]): stopped by a limit, it keeps its open list,
//! its nodes and what it knows of each (vertex, step), and a later call goes on from the state
//! it stopped at, so a search spread over many short calls ends with the plan and the
//! expansions of one uninterrupted search (`tests/resumable.rs`).

use std::collections::HashMap;

use dynaplan_core::{
    GoalWindow, Plan, PlanFailure, Planner, PlannerOutput, Problem, ResumableSearch, Termination,
    Waypoint,
};

use crate::goal_basin::GoalBasin;
use crate::queue::{OpenList, SearchResult, into_output, step_heuristic};

/// States at rest a search closes before it starts growing the goal's basin at rest
/// (the module docs; from then on one motion check of the basin per state at rest
/// popped): a search that finds the goal soon after rest pays nothing for it, and one that
/// finds it before rest nothing at all.
pub const BASIN_AFTER: u64 = 64;

/// A basin of at most this many vertices (the goal alone) is grown at the first state at rest
/// popped, check after check, until it completes or grows past it: a goal walled off at rest is
/// known after its own edges are tried, before the search closes states at rest that cannot
/// reach it.
pub const SMALL_BASIN: usize = 1;

/// Lazy SIPP (lazy A* on the time-expanded roadmap).
#[derive(Debug, Clone, Copy, Default)]
pub struct LazySipp;

#[derive(Debug, Clone)]
struct Node {
    vertex: u32,
    time: usize,
    parent: Option<usize>,
    /// The heuristic it was queued with (`f − g`): a state at rest queued before the basin
    /// grew is queued again when its bound has risen.
    h: usize,
}

impl Planner for LazySipp {
    fn name(&self) -> &str {
        "lazy-sipp"
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        search(problem, &Termination::NEVER)
    }

    fn plan_until(&self, problem: &Problem, until: &Termination) -> Option<PlannerOutput> {
        Some(search(problem, until))
    }

    fn begin(&self, problem: &Problem) -> Option<Box<dyn ResumableSearch>> {
        Some(match LazySearch::new(problem) {
            Ok(search) => Box::new(search),
            Err(out) => Box::new(Finished {
                problem: problem.clone(),
                out,
            }),
        })
    }
}

/// One search of `problem`, giving up when `until` is reached.
fn search(problem: &Problem, until: &Termination) -> PlannerOutput {
    match LazySearch::new(problem) {
        Ok(mut search) => search.resume(until),
        Err(out) => out,
    }
}

/// Where a search paused: a state popped and not yet checked (the wall time ran out), or one
/// checked free and not yet expanded (a limit reached).
#[derive(Debug, Clone, Copy)]
enum Pending {
    Pop(usize),
    Expand(usize),
}

/// Lazy SIPP's search state: the open list, the nodes, what is known of each (vertex, step).
/// Resumed ([`ResumableSearch::resume`]), it goes on from where its last limit stopped it.
#[derive(Clone)]
struct LazySearch {
    problem: Problem,
    goal: GoalWindow,
    h: Vec<Option<usize>>,
    /// The step from which the world is static (`T − 1`).
    last: usize,
    t0: usize,
    /// closed[(v, t)] for t < last, and closed_static[v] for t ≥ last
    slots: usize,
    closed: Vec<bool>,
    closed_static: Vec<bool>,
    /// what is known of each (vertex, step): 0 unknown, 1 free, 2 in collision; steps from
    /// `last` on share one cell (the world is static there)
    cols: usize,
    known: Vec<u8>,
    nodes: Vec<Node>,
    open: OpenList,
    pending: Option<Pending>,
    /// The result, once there is one (later calls return it again, expanding nothing).
    done: Option<Result<Plan, PlanFailure>>,
    /// The goal's basin at rest, grown as the search pops states at rest (`None` only while
    /// [`LazySearch::grow_basin`] holds it).
    basin: Option<GoalBasin>,
    /// States at rest closed so far.
    closed_at_rest: u64,
    /// For each edge found blocked at rest, the first departure step that meets that
    /// collision (its pose `k` at or after the rest step): later departures are blocked
    /// without a check.
    blocked_at_rest: HashMap<(u32, u32), usize>,
}

/// A search that ended before it began (no goal window, a start that cannot reach the goal).
#[derive(Clone)]
struct Finished {
    problem: Problem,
    out: PlannerOutput,
}

impl ResumableSearch for Finished {
    fn resume(&mut self, _until: &Termination) -> PlannerOutput {
        PlannerOutput {
            result: self.out.result.clone(),
            expanded_states: 0,
        }
    }

    fn problem(&self) -> &Problem {
        &self.problem
    }

    fn boxed_clone(&self) -> Box<dyn ResumableSearch> {
        Box::new(self.clone())
    }
}

impl ResumableSearch for LazySearch {
    fn resume(&mut self, until: &Termination) -> PlannerOutput {
        if let Some(result) = &self.done {
            return PlannerOutput {
                result: result.clone(),
                expanded_states: 0,
            };
        }
        let out = into_output(self.run(until));
        if !matches!(
            out.result,
            Err(PlanFailure::Budget(_) | PlanFailure::OutOfTime { .. })
        ) {
            self.done = Some(out.result.clone());
        }
        out
    }

    fn problem(&self) -> &Problem {
        &self.problem
    }

    fn boxed_clone(&self) -> Box<dyn ResumableSearch> {
        Box::new(self.clone())
    }

    /// The states closed (popped, and the motion into them found free); from the step the
    /// world rests on (`T − 1`), where every step of a vertex has the same future, the
    /// vertex closed at any of them.
    fn reached(&self, vertex: u32, time: usize) -> bool {
        let v = vertex as usize;
        v < self.problem.roadmap().len()
            && time >= self.t0
            && if time >= self.last {
                self.closed_static[v]
            } else {
                self.closed[v * self.slots + (time - self.t0)]
            }
    }
}

impl LazySearch {
    /// The search of `problem` before its first pop, or its output where it ends before
    /// that.
    fn new(problem: &Problem) -> Result<LazySearch, PlannerOutput> {
        let roadmap = problem.roadmap();
        let last = problem.horizon().saturating_sub(1);
        let t0 = problem.start_time();
        let fail = |failure| PlannerOutput {
            result: Err(failure),
            expanded_states: 0,
        };
        let goal = dynaplan_core::goal_window(problem).map_err(fail)?;
        let h = step_heuristic(roadmap, problem.goal());
        let Some(h0) = h[problem.start() as usize] else {
            return Err(fail(PlanFailure::NoPath));
        };
        let slots = last.saturating_sub(t0).max(1);
        let cols = last.saturating_sub(t0) + 1;
        let mut open = OpenList::default();
        let first = goal.heuristic(t0, h0);
        open.push(t0, first, 0);
        Ok(LazySearch {
            problem: problem.clone(),
            goal,
            h,
            last,
            t0,
            slots,
            closed: vec![false; roadmap.len() * slots],
            closed_static: vec![false; roadmap.len()],
            cols,
            known: vec![0u8; roadmap.len() * cols],
            nodes: vec![Node {
                vertex: problem.start(),
                time: t0,
                parent: None,
                h: first,
            }],
            open,
            pending: None,
            done: None,
            basin: Some(GoalBasin::new(roadmap, problem.goal())),
            closed_at_rest: 0,
            blocked_at_rest: HashMap::new(),
        })
    }

    /// Whether `(v, t)` is closed; closes it where `set`.
    fn is_closed(&mut self, v: u32, t: usize, set: bool) -> bool {
        let cell = if t >= self.last {
            &mut self.closed_static[v as usize]
        } else {
            &mut self.closed[v as usize * self.slots + (t - self.t0)]
        };
        let was = *cell;
        if set {
            *cell = true;
        }
        was
    }

    /// Whether the pose of `v` at `t` is free (checked once).
    fn point_free(&mut self, v: u32, t: usize) -> Result<bool, dynaplan_core::RobotError> {
        let i = v as usize * self.cols + (t.min(self.last) - self.t0.min(self.last));
        if self.known[i] == 0 {
            // from the step the world rests on every step is asked as that one (the same
            // answer, and a check cache hit for every later step)
            let free = self
                .problem
                .checker()
                .is_free(self.problem.roadmap().vertex(v), t.min(self.last))?;
            self.known[i] = if free { 1 } else { 2 };
        }
        Ok(self.known[i] == 1)
    }

    /// The lazy check of the motion into node `id`: the end pose first (remembered, and
    /// shared by every motion into it), then the interior of the edge; the start pose was
    /// checked when the parent was popped.
    fn motion_free(&mut self, id: usize) -> Result<bool, dynaplan_core::RobotError> {
        let (v, t) = (self.nodes[id].vertex, self.nodes[id].time);
        if !self.point_free(v, t)? {
            return Ok(false);
        }
        let Some(p) = self.nodes[id].parent else {
            return Ok(true);
        };
        let (pv, pt) = (self.nodes[p].vertex, self.nodes[p].time);
        let roadmap = self.problem.roadmap();
        let checker = self.problem.checker();
        let qv = roadmap.vertex(v);
        Ok(if pv == v {
            // a wait: free between the two steps too (continuous model)
            checker.is_free_between(qv, qv, pt)?
        } else if pt >= self.last && self.basin.as_ref().is_some_and(|b| b.joined_by(pv, v)) {
            // a motion at rest the basin found free (asked from its end: the same poses)
            true
        } else if self
            .blocked_at_rest
            .get(&(pv, v))
            .is_some_and(|&from| pt >= from)
        {
            // a departure late enough to meet a collision the edge has at rest
            false
        } else {
            let check = checker.check_motion_interior(roadmap.vertex(pv), qv, pt.min(self.last))?;
            if let Some(k) = check.collision {
                // a collision at a pose at or after the rest step (or in an interval from one)
                // is met by every departure that reaches that pose as late: the same pose in
                // the same world at rest
                let k = k - usize::from(check.in_interval);
                if pt.min(self.last) + k >= self.last {
                    let from = self.last.saturating_sub(k);
                    let known = self.blocked_at_rest.entry((pv, v)).or_insert(from);
                    *known = (*known).min(from);
                }
            }
            check.is_free()
        })
    }

    /// The heuristic of `(v, t)` (`None`: the goal is out of reach): the roadmap's steps to the
    /// goal, at rest raised to what the goal's basin knows of them (a lower bound, exact once
    /// `v` is in it: the module docs), and to the goal window's first step.
    fn heuristic(&self, v: u32, t: usize) -> Option<usize> {
        let mut h = self.h[v as usize]?;
        if t >= self.last
            && let Some(basin) = &self.basin
        {
            h = h.max(basin.steps_at_rest(v));
        }
        Some(self.goal.heuristic(t, h))
    }

    /// Whether `(v, t)` is known to have no way to the goal (the goal's basin at rest,
    /// once complete).
    fn outside_basin(&self, v: u32, t: usize) -> bool {
        self.basin
            .as_ref()
            .is_some_and(|b| b.excludes(v, t, self.last))
    }

    /// Grows the goal's basin at rest (called for each state at rest popped): while it has at
    /// most [`SMALL_BASIN`] vertices, until it completes or grows past that; after
    /// [`BASIN_AFTER`] states at rest are closed, by one motion check.
    fn grow_basin(&mut self) -> Result<(), dynaplan_core::RobotError> {
        let Some(mut basin) = self.basin.take() else {
            return Ok(());
        };
        let roadmap = self.problem.roadmap_arc().clone();
        let last = self.last;
        let mut grown = Ok(());
        if basin.len() <= SMALL_BASIN {
            while grown.is_ok() && !basin.is_complete() && basin.len() <= SMALL_BASIN {
                grown = basin.advance(&roadmap, |u, v| self.free_at_rest(&roadmap, u, v, last));
            }
        } else if self.closed_at_rest >= BASIN_AFTER {
            // (nothing once the basin is complete)
            grown = basin.advance(&roadmap, |u, v| self.free_at_rest(&roadmap, u, v, last));
        }
        self.basin = Some(basin);
        grown
    }

    /// Whether `u`'s pose and the motion from it to `v` are free in the world at rest (at
    /// `last`). Nothing moves there, so the motion is asked the other way, from `v` (a vertex
    /// of the basin) back to `u`: the same poses (up to the rounding of their interpolation),
    /// and the interior check certifies its intervals from the basin's end first, where a
    /// basin walled off has its obstacle (the other arm resting around the goal), so a blocked
    /// motion is found at its first intervals instead of its last.
    fn free_at_rest(
        &mut self,
        roadmap: &dynaplan_core::Roadmap,
        u: u32,
        v: u32,
        last: usize,
    ) -> Result<bool, dynaplan_core::RobotError> {
        Ok(self.point_free(u, last)?
            && self
                .problem
                .checker()
                .check_motion_interior(roadmap.vertex(v), roadmap.vertex(u), last)?
                .is_free())
    }

    /// Pushes the successors of node `id` (free, closed, not the goal).
    fn expand(&mut self, id: usize) {
        let (v, t) = (self.nodes[id].vertex, self.nodes[id].time);
        let roadmap = self.problem.roadmap_arc().clone();
        for e in roadmap.neighbors(v) {
            if e.to == v {
                continue;
            }
            let arrival = t + e.steps as usize;
            let Some(h) = self.heuristic(e.to, arrival) else {
                continue;
            };
            if self.is_closed(e.to, arrival, false)
                || self.goal.too_late(arrival + h)
                || self.outside_basin(e.to, arrival)
            {
                continue;
            }
            self.queue(e.to, arrival, id, h);
        }
        if t < self.last
            && !self.is_closed(v, t + 1, false)
            && !self.outside_basin(v, t + 1)
            && let Some(h) = self.heuristic(v, t + 1)
            && !self.goal.too_late(t + 1 + h)
        {
            self.queue(v, t + 1, id, h);
        }
    }

    /// Queues node `id` again where its heuristic has risen since it was queued; whether it
    /// was.
    fn requeue_if_risen(&mut self, id: usize) -> bool {
        let (v, t) = (self.nodes[id].vertex, self.nodes[id].time);
        match self.heuristic(v, t) {
            Some(h) if h > self.nodes[id].h => {
                self.nodes[id].h = h;
                self.open.push(t, h, id);
                true
            }
            _ => false,
        }
    }

    /// Queues the state `(vertex, time)` reached from node `parent`, with heuristic `h`.
    fn queue(&mut self, vertex: u32, time: usize, parent: usize, h: usize) {
        self.nodes.push(Node {
            vertex,
            time,
            parent: Some(parent),
            h,
        });
        self.open.push(time, h, self.nodes.len() - 1);
    }

    /// The search from where it stands, giving up when `until` is reached (its expansions
    /// and wall time, counted from this call).
    fn run(&mut self, until: &Termination) -> SearchResult {
        let clock = until.start();
        let mut expanded = 0u64;
        if let Some(Pending::Expand(id)) = self.pending {
            self.pending = None;
            expanded += 1;
            self.expand(id);
        }
        loop {
            let id = match self.pending.take() {
                Some(Pending::Pop(id)) => id,
                _ => match self.open.pop() {
                    Some(id) => id,
                    None => break,
                },
            };
            let (v, t) = (self.nodes[id].vertex, self.nodes[id].time);
            if self.is_closed(v, t, false) || self.outside_basin(v, t) {
                continue;
            }
            // a wall limit holds between expansions too: a pop found blocked is checked, not
            // expanded
            if clock.out_of_time() {
                self.pending = Some(Pending::Pop(id));
                return Ok((
                    Err(clock.reached(0, expanded).unwrap_or(PlanFailure::NoPath)),
                    expanded,
                ));
            }
            // the basin's bound may have risen since a state at rest was queued: it is queued
            // again at its bound now (nothing checked), so that states close in the order of
            // their bounds now; the basin grows once a state is up to date
            if t >= self.last {
                if self.requeue_if_risen(id) {
                    continue;
                }
                self.grow_basin()?;
                if self.requeue_if_risen(id) {
                    continue;
                }
            }
            if !self.motion_free(id)? {
                if self.nodes[id].parent.is_none() {
                    return Ok((Err(PlanFailure::StartInCollision), expanded));
                }
                continue;
            }
            self.is_closed(v, t, true);
            self.closed_at_rest += u64::from(t >= self.last);
            if v == self.problem.goal() && self.goal.accepts(t) {
                return Ok((Ok(reconstruct(&self.nodes, id)), expanded));
            }
            if let Some(stop) = clock.reached(0, expanded) {
                self.pending = Some(Pending::Expand(id));
                return Ok((Err(stop), expanded));
            }
            expanded += 1;
            self.expand(id);
        }
        Ok((Err(PlanFailure::NoPath), expanded))
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every departure the at-rest memo drops does collide: each edge it holds is blocked for
    /// every departure from the one it names up to the rest step (asked of the world itself),
    /// and the pose it names (`k = rest − from`), or the interval after it, is blocked at rest.
    #[test]
    fn departures_dropped_for_a_collision_at_rest_do_collide() {
        let (mut dropped, mut witnessed) = (0, 0);
        for (env, model) in [
            ("2arms", dynaplan_core::TimeModel::Continuous),
            ("2arms", dynaplan_core::TimeModel::Discrete),
            ("kuka7", dynaplan_core::TimeModel::Continuous),
        ] {
            let generator = dynaplan_testkit::generator_in(env, 150, 8, model);
            for seed in 0..12 {
                let problem = dynaplan_testkit::any_problem(&generator, seed).problem;
                let Ok(mut search) = LazySearch::new(&problem) else {
                    continue;
                };
                let _plan = search.run(&Termination::NEVER).unwrap();
                let (roadmap, checker) = (problem.roadmap(), problem.checker());
                for (&(u, v), &from) in &search.blocked_at_rest {
                    let (qu, qv) = (roadmap.vertex(u), roadmap.vertex(v));
                    for t in from..=search.last {
                        let check = checker.check_motion_interior(qu, qv, t).unwrap();
                        assert!(!check.is_free(), "{env} seed {seed}: {u} → {v} at {t}");
                        dropped += 1;
                    }
                    // the witness itself (unknown where the departure it names is 0)
                    if from > 0 {
                        let k = search.last - from;
                        let steps = checker.check_motion_interior(qu, qv, 0).unwrap().steps;
                        let (mut a, mut b) = (vec![0.0; qu.len()], vec![0.0; qu.len()]);
                        dynaplan_core::cspace::interpolate_into(qu, qv, k, steps, &mut a);
                        dynaplan_core::cspace::interpolate_into(qu, qv, k + 1, steps, &mut b);
                        let at_rest = search.last;
                        assert!(
                            !checker.is_free(&a, at_rest).unwrap()
                                || !checker.is_free_between(&a, &b, at_rest).unwrap(),
                            "{env} seed {seed}: {u} → {v}, pose {k} free at rest"
                        );
                        witnessed += 1;
                    }
                }
            }
        }
        assert!(
            dropped > 0 && witnessed > 0,
            "the memo held no edge ({witnessed} witnessed)"
        );
    }

    /// Regression: growing a basin already complete took it out of the search and dropped it,
    /// so the pruning stopped at the next state at rest popped inside the basin.
    #[test]
    fn regression_a_complete_basin_stays_with_the_search() {
        let generator =
            dynaplan_testkit::generator_in("2arms", 60, 6, dynaplan_core::TimeModel::Discrete);
        let problem = dynaplan_testkit::any_problem(&generator, 3).problem;
        let Ok(mut search) = LazySearch::new(&problem) else {
            panic!("the search begins");
        };
        search.closed_at_rest = BASIN_AFTER;
        let mut calls = 0;
        while !search.basin.as_ref().is_some_and(GoalBasin::is_complete) {
            search.grow_basin().unwrap();
            calls += 1;
            assert!(calls < 1_000_000, "the basin never completes");
        }
        search.grow_basin().unwrap();
        assert!(search.basin.as_ref().is_some_and(GoalBasin::is_complete));
    }
}
