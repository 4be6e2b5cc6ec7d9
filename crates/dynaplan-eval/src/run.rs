//! Running planners over problems in parallel, validating every plan returned.

use std::sync::atomic::{AtomicUsize, Ordering};

use dynaplan_core::{PlanOutcome, PlanStats, Planner, Problem, run_planner, validate_plan};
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
                },
                Err(v) => Run {
                    success: false,
                    duration: None,
                    decisions: None,
                    stats: outcome.stats,
                    failure: Some(format!("invalid plan: {v}")),
                    invalid_plan: true,
                },
            },
            Err(f) => Run {
                success: false,
                duration: None,
                decisions: None,
                stats: outcome.stats,
                failure: Some(f.to_string()),
                invalid_plan: false,
            },
        }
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
    let done = AtomicUsize::new(0);
    let per_problem: Vec<Vec<Run>> = problems
        .par_iter()
        .map(|problem| {
            let runs = planners
                .iter()
                .map(|p| Run::judge(problem, run_planner(p.as_ref(), problem)))
                .collect();
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            runs
        })
        .collect();
    (0..planners.len())
        .map(|p| per_problem.iter().map(|runs| runs[p].clone()).collect())
        .collect()
}
