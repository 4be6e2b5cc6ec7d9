//! Space-time shortcuts: a post-processor any planner can be wrapped in (`sipp+shortcut`,
//! `hybrid+shortcut`), that leaves the roadmap to arrive earlier.
//!
//! A plan on a roadmap is optimal at best *on that roadmap*: its path bends where the roadmap's
//! vertices lie, although a straight joint-space motion would often get there sooner. Each
//! round of [`Shortcut`] builds a small graph around the plan — its waypoints' configurations,
//! the poses it passes every [`ShortcutConfig::spacing`] steps along its motions, and points
//! on the straight line from the start to the goal at the same spacing — with an edge between
//! every two of them (straight motions at the speed limit) and a self-loop at each (a wait),
//! and searches it with lazy SIPP in the problem's own world, time model, goal test and
//! deadline (in continuous time the discrete relaxation first: its optimum bounds the
//! continuous one from below, so a discrete plan that also holds between the steps is the
//! continuous optimum, and no earlier discrete plan means none at all). The plan it had is a path of that graph (its motions are edges between its
//! waypoints' configurations, with the same durations), so the search arrives no later, and
//! what it returns is checked as every plan of SIPP is: every pose at its step and, in the
//! continuous model, every step interval certified. The rounds repeat around each better plan
//! until one brings no gain or [`ShortcutConfig::rounds`] are spent; the plan is valid after
//! every round (anytime).
//!
//! The plan returned carries a grown copy of the problem's roadmap ([`Plan::on_roadmap`]): the
//! problem's vertices and edges, the new configurations it passes appended, and the edges it
//! uses added, so the validator re-simulates it like any other plan.

use std::sync::Arc;

use dynaplan_core::cspace::{distance, interpolate_into, steps_for_distance};
use dynaplan_core::{
    Plan, PlanFailure, Planner, PlannerOutput, Problem, Roadmap, RoadmapError, TimeModel, Waypoint,
};

use crate::LazySipp;

/// How [`Shortcut`] builds and searches its graphs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortcutConfig {
    /// Steps between the poses of the plan (and of the straight start–goal line) that become
    /// vertices of the graph; smaller finds more shortcuts and costs more checks.
    pub spacing: usize,
    /// The longest straight motion of the graph, in steps at the speed limit: longer ones are
    /// seldom free among moving obstacles, and each costs a check per pose.
    pub span: usize,
    /// Most rounds (graph, search) after the wrapped planner's plan.
    pub rounds: usize,
}

impl Default for ShortcutConfig {
    /// A pose every 4 steps, motions of up to 12 steps, one round (measured in
    /// `benches/shortcuts.sh` and `cargo bench --bench shortcut`: under half a millisecond a
    /// problem on 2arms, 0.7 ms discrete and 1.6 ms continuous on kuka7); more rounds, a
    /// shorter spacing or a longer span arrive earlier at more checks.
    fn default() -> Self {
        ShortcutConfig {
            spacing: 4,
            span: 12,
            rounds: 1,
        }
    }
}

/// A planner whose plans are shortened by space-time shortcuts (module docs).
pub struct Shortcut {
    inner: Box<dyn Planner>,
    name: String,
    config: ShortcutConfig,
}

impl Shortcut {
    /// `inner`'s plans, shortened (named `INNER+shortcut`).
    pub fn new(inner: Box<dyn Planner>, config: ShortcutConfig) -> Shortcut {
        let name = format!("{}+shortcut", inner.name());
        Shortcut {
            inner,
            name,
            config,
        }
    }
}

impl Planner for Shortcut {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        // the goal window once, for the wrapped planner and every round (the same goal pose,
        // world and start step: the same walk back from the rest step)
        let known;
        let problem = match dynaplan_core::goal_window(problem) {
            Ok(window) if problem.goal_test() == dynaplan_core::GoalTest::HoldUntilRest => {
                known = problem.clone().with_goal_hold(window.earliest);
                &known
            }
            _ => problem,
        };
        let first = self.inner.plan(problem);
        let Ok(plan) = first.result else {
            return first;
        };
        match shorten(problem, plan, &self.config) {
            Ok(short) => PlannerOutput {
                result: Ok(short.plan),
                expanded_states: first.expanded_states + short.expanded_states,
            },
            Err(e) => PlannerOutput {
                result: Err(PlanFailure::Invalid(format!("shortcut: {e}"))),
                expanded_states: first.expanded_states,
            },
        }
    }
}

/// A plan after [`shorten`].
#[derive(Debug, Clone, PartialEq)]
pub struct Shortened {
    /// The plan: the one given where no round arrived earlier, else one on a grown copy of
    /// its roadmap.
    pub plan: Plan,
    /// States the rounds' searches expanded.
    pub expanded_states: u64,
    /// Rounds that arrived earlier than the round before.
    pub improving_rounds: usize,
}

/// `plan` (a valid plan of `problem`, from any planner) shortened by up to `config.rounds`
/// rounds (module docs); its checks are counted by the problem's checker. Fails only where a
/// configuration of the plan cannot be a roadmap vertex (not finite, say).
pub fn shorten(
    problem: &Problem,
    plan: Plan,
    config: &ShortcutConfig,
) -> Result<Shortened, RoadmapError> {
    let mut expanded = 0;
    let mut improving = 0;
    // the best plan so far, on the last round's graph (none yet: the plan as it came)
    let mut best: Option<(RoundGraph, Plan)> = None;
    let roadmap = plan.roadmap_in(problem);
    for _ in 0..config.rounds {
        let (better, n) = match &best {
            None => round(problem, roadmap, None, &plan, config)?,
            Some((graph, on_it)) => round(problem, &graph.roadmap, Some(graph), on_it, config)?,
        };
        expanded += n;
        match better {
            Some(b) => {
                best = Some(b);
                improving += 1;
            }
            None => break,
        }
    }
    let plan = match best {
        None => plan,
        Some((graph, on_it)) => lift(roadmap, &graph, &on_it)?,
    };
    Ok(Shortened {
        plan,
        expanded_states: expanded,
        improving_rounds: improving,
    })
}

/// The graph of one round: its roadmap, and for each of its vertices the vertex of the
/// roadmap the wrapped planner planned on that it stands for (`None`: a new configuration).
struct RoundGraph {
    roadmap: Roadmap,
    origin: Vec<Option<u32>>,
}

/// One round: the graph around `plan` (on `roadmap`: the wrapped planner's, or the graph
/// `before` of the round before) searched; the better plan on the new graph if it arrives
/// earlier, and the states the search expanded.
fn round(
    problem: &Problem,
    roadmap: &Roadmap,
    before: Option<&RoundGraph>,
    plan: &Plan,
    config: &ShortcutConfig,
) -> Result<(Option<(RoundGraph, Plan)>, u64), RoadmapError> {
    let Some(arrival) = plan.arrival_time() else {
        return Ok((None, 0));
    };
    // a plan at the straight line's duration cannot arrive earlier: no graph, no search
    let ws = &plan.waypoints;
    let (qs, qg) = (
        roadmap.vertex(ws[0].vertex),
        roadmap.vertex(ws[ws.len() - 1].vertex),
    );
    if arrival <= ws[0].time + steps_for_distance(distance(qs, qg), roadmap.speed()) {
        return Ok((None, 0));
    }
    let graph = round_graph(roadmap, before, plan, config)?;
    let Ok(mut sub) = problem.on_roadmap(Arc::new(graph.roadmap.clone()), 0, 1) else {
        return Ok((None, 0));
    };
    // the same goal pose, world and start step: the goal window's walk is known
    if let Some(earliest) = problem.goal_hold() {
        sub = sub.with_goal_hold(earliest);
    }
    let mut expanded = 0;
    // in continuous time the discrete search first (the steps only, far cheaper): the discrete
    // model is a relaxation of the continuous one, so its optimum is a lower bound, and a plan it
    // finds that also holds between the steps is the continuous optimum of the graph
    if sub.checker().time_model() == TimeModel::Continuous
        && let Some(discrete) = sub.checker().discrete_view()
        && let Ok(fast) = sub.with_checker(discrete)
    {
        let out = LazySipp.plan(&fast);
        expanded += out.expanded_states;
        match out.result {
            Ok(p) if p.arrival_time().is_some_and(|a| a < arrival) => {
                if holds_between_steps(&sub, &p) {
                    return Ok((Some((graph, p)), expanded));
                }
            }
            // nothing earlier in the relaxation: nothing earlier in continuous time
            _ => return Ok((None, expanded)),
        }
    }
    let out = LazySipp.plan(&sub);
    expanded += out.expanded_states;
    match out.result {
        Ok(p) if p.arrival_time().is_some_and(|a| a < arrival) => Ok((Some((graph, p)), expanded)),
        _ => Ok((None, expanded)),
    }
}

/// Whether `plan`, found by the discrete search of `problem`'s graph (every pose at its step
/// free), also holds in `problem`'s continuous time model: every step interval of its motions
/// and waits certified, and its arrival one the continuous goal test accepts. Counted.
fn holds_between_steps(problem: &Problem, plan: &Plan) -> bool {
    let Ok(window) = dynaplan_core::goal_window(problem) else {
        return false;
    };
    if !plan.arrival_time().is_some_and(|a| window.accepts(a)) {
        return false;
    }
    let checker = problem.checker();
    let roadmap = problem.roadmap();
    let (mut qa, mut qb) = (vec![0.0; roadmap.dof()], vec![0.0; roadmap.dof()]);
    let mut free = Vec::new();
    plan.waypoints.windows(2).all(|w| {
        let (from, to) = (roadmap.vertex(w[0].vertex), roadmap.vertex(w[1].vertex));
        let steps = w[1].time.saturating_sub(w[0].time);
        if w[0].vertex == w[1].vertex {
            // a wait: its intervals as one batch (the world shares their end bounds)
            let times: Vec<usize> = (w[0].time..w[1].time).collect();
            return checker.free_waiting(from, &times, &mut free).is_ok()
                && free.iter().all(|f| *f);
        }
        (0..steps).all(|k| {
            interpolate_into(from, to, k, steps, &mut qa);
            interpolate_into(from, to, k + 1, steps, &mut qb);
            checker
                .is_free_between(&qa, &qb, w[0].time + k)
                .unwrap_or(false)
        })
    })
}

/// The graph around `plan` (module docs): vertex 0 the start, 1 the goal, then the plan's
/// other waypoints, the poses along its motions and the points of the start–goal line.
fn round_graph(
    roadmap: &Roadmap,
    before: Option<&RoundGraph>,
    plan: &Plan,
    config: &ShortcutConfig,
) -> Result<RoundGraph, RoadmapError> {
    let dof = roadmap.dof();
    let speed = roadmap.speed();
    let spacing = config.spacing.max(1);
    // what a vertex of `roadmap` stands for in the wrapped planner's roadmap
    let origin_of = |v: u32| match before {
        Some(g) => g.origin[v as usize],
        None => Some(v),
    };
    let mut flat: Vec<f64> = Vec::new();
    // each vertex of the new graph: its vertex in `roadmap` (if any), and its origin
    let mut from: Vec<Option<u32>> = Vec::new();
    let mut add = |q: &[f64], v: Option<u32>, flat: &mut Vec<f64>| {
        if v.is_some() && from.contains(&v) {
            return;
        }
        flat.extend_from_slice(q);
        from.push(v);
    };
    let ws = &plan.waypoints;
    let (start, goal) = (ws[0].vertex, ws[ws.len() - 1].vertex);
    add(roadmap.vertex(start), Some(start), &mut flat);
    add(roadmap.vertex(goal), Some(goal), &mut flat);
    let mut q = vec![0.0; dof];
    for pair in ws.windows(2) {
        let (a, b) = (pair[0].vertex, pair[1].vertex);
        add(roadmap.vertex(a), Some(a), &mut flat);
        add(roadmap.vertex(b), Some(b), &mut flat);
        if a == b {
            continue;
        }
        let steps = pair[1].time.saturating_sub(pair[0].time);
        for k in (spacing..steps).step_by(spacing) {
            interpolate_into(roadmap.vertex(a), roadmap.vertex(b), k, steps, &mut q);
            add(&q, None, &mut flat);
        }
    }
    let (qs, qg) = (roadmap.vertex(start), roadmap.vertex(goal));
    let line = steps_for_distance(distance(qs, qg), speed);
    for k in (spacing..line).step_by(spacing) {
        interpolate_into(qs, qg, k, line, &mut q);
        add(&q, None, &mut flat);
    }
    // edges toward the goal: from each vertex to every one closer to the goal (in joint
    // space) within the span, its self-loop, and the plan's own motions (which may lead away
    // from the goal or be longer than the span), so that the plan is a path of the graph
    let n = from.len();
    let span = config.span as f64 * speed;
    let at = |i: usize| &flat[i * dof..(i + 1) * dof];
    let to_goal: Vec<f64> = (0..n).map(|i| distance(at(i), qg)).collect();
    let mut adjacency: Vec<Vec<u32>> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j == i || to_goal[j] < to_goal[i] && distance(at(i), at(j)) <= span)
                .map(|j| j as u32)
                .collect()
        })
        .collect();
    let index = |v: u32| from.iter().position(|f| *f == Some(v));
    for pair in ws.windows(2) {
        if let (Some(a), Some(b)) = (index(pair[0].vertex), index(pair[1].vertex)) {
            adjacency[a].push(b as u32);
        }
    }
    let origin = from.iter().map(|f| f.and_then(origin_of)).collect();
    Ok(RoundGraph {
        roadmap: Roadmap::new(dof, flat, &adjacency, speed)?,
        origin,
    })
}

/// `found` (a plan on a round's graph) as a plan on a grown copy of `roadmap` (the wrapped
/// planner's): new configurations appended, the edges it uses added both ways.
fn lift(roadmap: &Roadmap, graph: &RoundGraph, found: &Plan) -> Result<Plan, RoadmapError> {
    let dof = roadmap.dof();
    let mut extra: Vec<f64> = Vec::new();
    let mut index: Vec<Option<u32>> = graph.origin.clone();
    let mut waypoints = Vec::with_capacity(found.waypoints.len());
    for w in &found.waypoints {
        let v = w.vertex as usize;
        let id = match index[v] {
            Some(id) => id,
            None => {
                let id = (roadmap.len() + extra.len() / dof) as u32;
                extra.extend_from_slice(graph.roadmap.vertex(w.vertex));
                index[v] = Some(id);
                id
            }
        };
        waypoints.push(Waypoint {
            vertex: id,
            time: w.time,
        });
    }
    let first_new = roadmap.len() as u32;
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for pair in waypoints.windows(2) {
        let (a, b) = (pair[0].vertex, pair[1].vertex);
        if a != b {
            edges.push((a, b));
            edges.push((b, a));
        }
    }
    // a new configuration can be waited at, as every roadmap vertex can
    edges.extend((first_new..first_new + (extra.len() / dof) as u32).map(|v| (v, v)));
    Ok(Plan::on_roadmap(
        waypoints,
        Arc::new(roadmap.with_additions(&extra, &edges)?),
    ))
}
