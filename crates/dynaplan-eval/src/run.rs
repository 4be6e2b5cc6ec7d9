//! Running planners over problems in parallel, validating every plan returned.

use std::sync::atomic::{AtomicUsize, Ordering};

use dynaplan_core::{PlanOutcome, PlanStats, Planner, Problem, run_planner, validate_plan};
use dynaplan_roadmap::Instance;
use dynaplan_robot::World;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One planner on one problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// Whether the planner returned a plan that passed the validator.
    pub success: bool,
    /// Steps from the start time to the arrival at the goal (for a success).
    pub duration: Option<usize>,
    /// The plan's decisions: moves plus waited steps (for a success; SIPP's are the expert's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decisions: Option<usize>,
    /// What planning cost.
    pub stats: PlanStats,
    /// Why there is no plan, or why the plan returned was rejected.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Whether a plan was returned but failed validation (a planner bug).
    pub invalid_plan: bool,
    /// For a valid plan checked at sub-steps: whether the ego collides between two steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collides_between: Option<bool>,
}

impl Run {
    /// Judges an outcome on `problem`.
    pub fn judge(problem: &Problem, outcome: PlanOutcome) -> Run {
        match &outcome.result {
            Ok(plan) => match validate_plan(problem, plan) {
                Ok(()) => Run {
                    success: true,
                    duration: Some(plan.duration()),
                    decisions: Some(plan.decisions()),
                    stats: outcome.stats,
                    failure: None,
                    invalid_plan: false,
                    collides_between: None,
                },
                Err(v) => Run {
                    success: false,
                    duration: None,
                    decisions: None,
                    stats: outcome.stats,
                    failure: Some(format!("invalid plan: {v}")),
                    invalid_plan: true,
                    collides_between: None,
                },
            },
            Err(f) => Run {
                success: false,
                duration: None,
                decisions: None,
                stats: outcome.stats,
                failure: Some(f.to_string()),
                invalid_plan: false,
                collides_between: None,
            },
        }
    }

    /// [`Run::judge`], then a valid plan checked at `substeps` instants of every step interval
    /// in `world` ([`crate::fine`]).
    pub fn judge_between(
        problem: &Problem,
        outcome: PlanOutcome,
        world: &World,
        substeps: usize,
    ) -> Run {
        let plan = outcome.result.as_ref().ok().cloned();
        let mut run = Run::judge(problem, outcome);
        if run.success
            && let Some(plan) = plan
        {
            run.collides_between = Some(
                crate::fine::first_collision_between(world, problem, &plan, substeps)
                    .map_or(true, |c| c.is_some()),
            );
        }
        run
    }
}

/// Runs every planner on every problem (problems in parallel, planners one after another on
/// each, each with its own counters). `runs[p][i]` is planner `p` on problem `i`. `progress`
/// is called with the number of problems finished.
pub fn run_all(
    problems: &[Problem],
    planners: &[Box<dyn Planner>],
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Vec<Run>> {
    transpose(
        problems
            .par_iter()
            .map(|problem| {
                planners
                    .iter()
                    .map(|p| Run::judge(problem, run_planner(p.as_ref(), problem)))
                    .collect()
            })
            .inspect(counter(progress))
            .collect(),
        planners.len(),
    )
}

/// [`run_all`] on instances, every valid plan also checked between the steps at `substeps`
/// instants per step interval ([`Run::judge_between`]).
pub fn run_all_checked(
    instances: &[Instance],
    planners: &[Box<dyn Planner>],
    substeps: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Vec<Run>> {
    transpose(
        instances
            .par_iter()
            .map(|i| {
                planners
                    .iter()
                    .map(|p| {
                        let out = run_planner(p.as_ref(), &i.problem);
                        Run::judge_between(&i.problem, out, &i.world, substeps)
                    })
                    .collect()
            })
            .inspect(counter(progress))
            .collect(),
        planners.len(),
    )
}

/// A callback counting finished problems into `progress`.
fn counter(progress: &(dyn Fn(usize) + Sync)) -> impl Fn(&Vec<Run>) + Sync + '_ {
    let done = AtomicUsize::new(0);
    move |_| progress(done.fetch_add(1, Ordering::Relaxed) + 1)
}

/// `per_problem[i][p]` → `runs[p][i]`.
fn transpose(per_problem: Vec<Vec<Run>>, planners: usize) -> Vec<Vec<Run>> {
    (0..planners)
        .map(|p| per_problem.iter().map(|runs| runs[p].clone()).collect())
        .collect()
}
