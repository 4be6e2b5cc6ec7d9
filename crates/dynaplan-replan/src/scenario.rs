//! One problem against one drawn truth: the replanner, the plan-once baseline and the
//! omniscient optimum side by side.
//!
//! - **replanning**: a [`Session`](crate::Session) starts on the first prediction and gets the world as predicted
//!   at every `every`-th step and at every revision event (a stop, a start again, a new goal);
//!   under [`GoalTest::HoldUntilRest`] it keeps being revised after it arrives, until the true
//!   obstacles rest (it leaves the goal if a revision shows the goal will be hit).
//! - **plan once**: the same planner's plan of the first prediction, followed blindly.
//! - **omniscient**: SIPP on the true trajectories, the best any planner could have done on
//!   the roadmap.
//!
//! Both executions are judged against the true obstacles by the independent sampled check
//! ([`first_collision`]): success is reaching the goal (and holding it, where the goal test
//! asks) without touching them.

use std::sync::Arc;
use std::time::Instant;

use dynaplan_core::{GoalTest, Planner, Problem};
use dynaplan_robot::World;
use dynaplan_sipp::Sipp;
use serde::{Deserialize, Serialize};

use crate::execution::first_collision;
use crate::replanner::{ReplanError, Replanner};
use crate::truth::Truth;

/// Settings of a scenario run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioConfig {
    /// A revision every this many steps.
    pub every: usize,
    /// Whether revision events (a stop, a start again, a new goal) bring a revision too.
    pub on_events: bool,
    /// Instants per step interval of the independent check.
    pub substeps: usize,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        ScenarioConfig {
            every: 5,
            on_events: true,
            substeps: 20,
        }
    }
}

/// How one execution went against the truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// Whether the robot ended at the goal.
    pub reached: bool,
    /// The step from which it stayed at the goal.
    pub arrival: Option<usize>,
    /// The first instant it touched a true obstacle (fractional step).
    pub collision: Option<f64>,
}

impl RunOutcome {
    /// Reached the goal without touching a true obstacle.
    pub fn success(&self) -> bool {
        self.reached && self.collision.is_none()
    }
}

/// One scenario's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioOutcome {
    /// SIPP's arrival on the true trajectories (`None`: no plan exists on the roadmap).
    pub omniscient_arrival: Option<usize>,
    /// Whether some motion on the roadmap keeps clear of the true obstacles throughout: the
    /// omniscient SIPP's plan, or else a way to a refuge on the true trajectories
    /// ([`crate::refuge::nearest_refuge`]). Where none does, no planner can avoid a collision.
    #[serde(default)]
    pub survivable: bool,
    /// The replanner's execution.
    pub replanning: RunOutcome,
    /// The plan-once baseline's execution.
    pub plan_once: RunOutcome,
    /// The wall time of the first plan (milliseconds).
    pub first_plan_ms: f64,
    /// Whether the first plan kept clear of the whole first prediction (its sets, where the
    /// predictions are sets): a start from which the robot can be kept safe.
    #[serde(default)]
    pub safe_start: bool,
    /// The wall time of each revision: the schedule checked, the replan where needed (ms).
    pub latencies_ms: Vec<f64>,
    /// The wall time of the revisions that replanned (ms).
    pub replan_latencies_ms: Vec<f64>,
    /// Revisions that replanned.
    pub replans: usize,
    /// Replans whose plan is the old path retimed ([`crate::ReplanConfig::retime`]).
    #[serde(default)]
    pub retimed: usize,
    /// Revisions after which no plan was found (the robot held where it was).
    pub unplanned: usize,
    /// The time to build each revised world (ms): the prediction's side, not the planner's.
    pub prediction_ms: Vec<f64>,
}

/// The outcome of executing `executed` (from `start`) against `world`, goal `goal`.
fn judge(
    executed: &[Vec<f64>],
    start: usize,
    goal: &[f64],
    world: &World,
    goal_test: GoalTest,
    substeps: usize,
) -> Result<RunOutcome, ReplanError> {
    let reached = executed.last().is_some_and(|q| q == goal);
    let arrival = reached.then(|| {
        let away = executed.iter().rposition(|q| q != goal);
        start + away.map_or(0, |i| i + 1)
    });
    let hold = match goal_test {
        GoalTest::HoldUntilRest => world.horizon().saturating_sub(1),
        GoalTest::Arrival => 0,
    };
    let collision = first_collision(executed, start, world, substeps, hold)?;
    Ok(RunOutcome {
        reached,
        arrival,
        collision,
    })
}

/// Runs `problem` (its world: the first prediction) against `truth` (module docs).
pub fn run_scenario(
    problem: &Problem,
    nominal: &Arc<World>,
    truth: &Truth,
    replanner: &Replanner,
    config: &ScenarioConfig,
) -> Result<ScenarioOutcome, ReplanError> {
    let true_world = truth.true_world()?;
    let goal_test = problem.goal_test();
    let (start, goal) = (problem.start_time(), problem.goal());
    let goal_q = problem.roadmap().vertex(goal).to_vec();
    // the omniscient optimum
    let omniscient = Problem::in_world(
        problem.roadmap_arc().clone(),
        Arc::new(true_world.fork()),
        problem.start(),
        goal,
        start,
    )
    .map_err(|e| ReplanError::Roadmap(e.to_string()))?
    .with_goal_test(goal_test);
    let omniscient_arrival = Sipp
        .plan(&omniscient)
        .result
        .ok()
        .and_then(|p| p.arrival_time());
    let survivable = omniscient_arrival.is_some()
        || crate::refuge::nearest_refuge(
            &true_world,
            problem.roadmap(),
            problem.start(),
            start,
            None,
            None,
        )?
        .is_some();
    // the first plan, made once: followed blindly by one copy, revised by the other
    // planned against the first prediction as the truth gives it (its margin, its sets), not
    // the bare nominal world: the first steps run before any revision
    let first = if truth.shapes_predictions() {
        Arc::new(truth.predicted_world(start)?)
    } else {
        nominal.clone()
    };
    let mut session = replanner.start(problem, first)?;
    let mut blind = session.clone();
    let until = |s: &crate::replanner::Session| s.schedule_end().max(true_world.horizon());
    while blind.step() < until(&blind) {
        blind.advance();
    }
    let plan_once = judge(
        blind.executed(),
        start,
        &goal_q,
        &true_world,
        goal_test,
        config.substeps,
    )?;
    // replanning
    let events = if config.on_events {
        truth.events()
    } else {
        Vec::new()
    };
    let rest = true_world.horizon().saturating_sub(1);
    let limit = start + 4 * true_world.horizon() + 100;
    let mut prediction_ms = Vec::new();
    loop {
        let t = session.step();
        if t > start
            && (t % config.every.max(1) == 0 || events.contains(&t) || session.unresolved())
        {
            let clock = Instant::now();
            let world = Arc::new(truth.predicted_world(t)?);
            prediction_ms.push(clock.elapsed().as_secs_f64() * 1e3);
            session.revise(t, world)?;
        }
        let done = session.arrived()
            && match goal_test {
                GoalTest::Arrival => true,
                GoalTest::HoldUntilRest => t >= rest,
            };
        if done || t >= limit {
            break;
        }
        session.advance();
    }
    let replanning = judge(
        session.executed(),
        start,
        &goal_q,
        &true_world,
        goal_test,
        config.substeps,
    )?;
    let revisions = session.revisions();
    Ok(ScenarioOutcome {
        omniscient_arrival,
        survivable,
        replanning,
        plan_once,
        first_plan_ms: session.first_plan().1,
        safe_start: session.first_plan_in_set(),
        latencies_ms: revisions.iter().map(|r| r.latency_ms).collect(),
        replan_latencies_ms: revisions
            .iter()
            .filter(|r| r.replanned)
            .map(|r| r.latency_ms)
            .collect(),
        replans: revisions.iter().filter(|r| r.replanned).count(),
        retimed: revisions.iter().filter(|r| r.retimed).count(),
        unplanned: revisions.iter().filter(|r| !r.plan_found).count(),
        prediction_ms,
    })
}

/// A set of scenarios summarised: the table's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenarios run.
    pub scenarios: usize,
    /// Those the omniscient SIPP solves.
    pub omniscient_solved: usize,
    /// Replanning: successes, and collisions with the true obstacles.
    pub replanning_success: usize,
    /// Replanning executions that touched a true obstacle.
    pub replanning_collisions: usize,
    /// Those among the problems the omniscient SIPP solves (the others may leave no escape to
    /// anyone who does not know the future: the start itself hit at once, say).
    pub replanning_collisions_solvable: usize,
    /// Scenarios in which some motion keeps clear of the true obstacles
    /// ([`ScenarioOutcome::survivable`]).
    pub survivable: usize,
    /// Replanning executions that touched a true obstacle among those.
    pub replanning_collisions_survivable: usize,
    /// Scenarios whose first plan kept clear of the whole first prediction
    /// ([`ScenarioOutcome::safe_start`]).
    pub safe_starts: usize,
    /// Replanning executions that touched a true obstacle among those.
    pub replanning_collisions_safe_start: usize,
    /// Replanning successes over the omniscient SIPP's.
    pub success_vs_omniscient: f64,
    /// Mean arrival over the omniscient SIPP's, where both arrive.
    pub arrival_vs_omniscient: f64,
    /// Plan once: successes.
    pub plan_once_success: usize,
    /// Plan-once executions that touched a true obstacle.
    pub plan_once_collisions: usize,
    /// Revisions, and those that replanned.
    pub revisions: usize,
    /// Revisions that replanned.
    pub replans: usize,
    /// Replans whose plan is the old path retimed.
    pub retimed: usize,
    /// Revision latency: median and 99th percentile (ms).
    pub latency_p50_ms: f64,
    /// The 99th percentile.
    pub latency_p99_ms: f64,
    /// Latency of the revisions that replanned: median and 99th percentile (ms).
    pub replan_p50_ms: f64,
    /// The 99th percentile.
    pub replan_p99_ms: f64,
    /// The median time to build a revised world (ms).
    pub prediction_p50_ms: f64,
}

/// The `p`-quantile (0..=1) of `values` (nearest rank), NaN when empty.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

impl Summary {
    /// The summary of `outcomes`.
    pub fn of(outcomes: &[ScenarioOutcome]) -> Summary {
        let omniscient_solved = outcomes
            .iter()
            .filter(|o| o.omniscient_arrival.is_some())
            .count();
        let replanning_success = outcomes.iter().filter(|o| o.replanning.success()).count();
        let ratios: Vec<f64> = outcomes
            .iter()
            .filter(|o| o.replanning.success())
            .filter_map(|o| {
                let best = o.omniscient_arrival? as f64;
                let got = o.replanning.arrival? as f64;
                Some(got.max(1.0) / best.max(1.0))
            })
            .collect();
        let all: Vec<f64> = outcomes
            .iter()
            .flat_map(|o| o.latencies_ms.clone())
            .collect();
        let replanned: Vec<f64> = outcomes
            .iter()
            .flat_map(|o| o.replan_latencies_ms.clone())
            .collect();
        let prediction: Vec<f64> = outcomes
            .iter()
            .flat_map(|o| o.prediction_ms.clone())
            .collect();
        Summary {
            scenarios: outcomes.len(),
            omniscient_solved,
            replanning_success,
            replanning_collisions: outcomes
                .iter()
                .filter(|o| o.replanning.collision.is_some())
                .count(),
            replanning_collisions_solvable: outcomes
                .iter()
                .filter(|o| o.replanning.collision.is_some() && o.omniscient_arrival.is_some())
                .count(),
            survivable: outcomes.iter().filter(|o| o.survivable).count(),
            replanning_collisions_survivable: outcomes
                .iter()
                .filter(|o| o.replanning.collision.is_some() && o.survivable)
                .count(),
            safe_starts: outcomes.iter().filter(|o| o.safe_start).count(),
            replanning_collisions_safe_start: outcomes
                .iter()
                .filter(|o| o.replanning.collision.is_some() && o.safe_start)
                .count(),
            success_vs_omniscient: replanning_success as f64 / omniscient_solved.max(1) as f64,
            arrival_vs_omniscient: ratios.iter().sum::<f64>() / ratios.len().max(1) as f64,
            plan_once_success: outcomes.iter().filter(|o| o.plan_once.success()).count(),
            plan_once_collisions: outcomes
                .iter()
                .filter(|o| o.plan_once.collision.is_some())
                .count(),
            revisions: all.len(),
            replans: outcomes.iter().map(|o| o.replans).sum(),
            retimed: outcomes.iter().map(|o| o.retimed).sum(),
            latency_p50_ms: quantile(&all, 0.5),
            latency_p99_ms: quantile(&all, 0.99),
            replan_p50_ms: quantile(&replanned, 0.5),
            replan_p99_ms: quantile(&replanned, 0.99),
            prediction_p50_ms: quantile(&prediction, 0.5),
        }
    }
}
