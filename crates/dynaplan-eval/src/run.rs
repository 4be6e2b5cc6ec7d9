//! Running planners over problems in parallel, validating every plan returned.

use std::sync::atomic::{AtomicUsize, Ordering};

use dynaplan_core::{
    PlanFailure, PlanOutcome, PlanStats, PlanViolation, Planner, Problem, run_planner,
    validate_plan,
};
use dynaplan_robot::World;
use dynaplan_scenario::Instance;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How one planner's attempt at one problem ended, as judged by the validator.
#[derive(Debug, Clone, PartialEq)]
pub enum RunResult {
    /// A plan that passed the validator.
    Solved {
        /// Steps from the start time to the arrival at the goal.
        duration: usize,
        /// The plan's decisions: moves plus waited steps (SIPP's are the expert's).
        decisions: usize,
        /// When checked at sub-steps: whether the ego collides between two steps.
        collides_between: Option<bool>,
    },
    /// No plan, and why.
    Failed(PlanFailure),
    /// A plan the validator rejected (a planner bug), and what is wrong with it.
    Rejected(PlanViolation),
}

/// One planner on one problem: how it ended and what it cost.
///
/// Run logs store it flat — `success`, `duration`, `decisions`, `stats`, `failure` (the
/// message), `invalid_plan`, `collides_between`, as scripts read them — with the typed cause of
/// a failure in `cause`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "RunRecord", try_from = "RunRecord")]
pub struct Run {
    /// How it ended.
    pub result: RunResult,
    /// What planning cost.
    pub stats: PlanStats,
}

impl Run {
    /// A valid plan of `duration` steps and `decisions` decisions that cost `stats`.
    pub fn solved(duration: usize, decisions: usize, stats: PlanStats) -> Run {
        Run {
            result: RunResult::Solved {
                duration,
                decisions,
                collides_between: None,
            },
            stats,
        }
    }

    /// No plan, because of `failure`, after spending `stats`.
    pub fn failed(failure: PlanFailure, stats: PlanStats) -> Run {
        Run {
            result: RunResult::Failed(failure),
            stats,
        }
    }

    /// Whether the planner returned a plan that passed the validator.
    pub fn success(&self) -> bool {
        matches!(self.result, RunResult::Solved { .. })
    }

    /// Steps from the start time to the arrival (for a success).
    pub fn duration(&self) -> Option<usize> {
        match self.result {
            RunResult::Solved { duration, .. } => Some(duration),
            _ => None,
        }
    }

    /// The paper's path time ratio of a success: its duration over the optimal one (steps from
    /// the start time; an optimum of 0 gives 1 for a plan of 0 steps, else infinity). `None`
    /// for a failure or an unknown optimum.
    pub fn path_time_ratio(&self, optimal: Option<usize>) -> Option<f64> {
        match (self.duration()?, optimal?) {
            (d, 0) => Some(if d == 0 { 1.0 } else { f64::INFINITY }),
            (d, o) => Some(d as f64 / o as f64),
        }
    }

    /// The plan's decisions (for a success): moves plus waited steps.
    pub fn decisions(&self) -> Option<usize> {
        match self.result {
            RunResult::Solved { decisions, .. } => Some(decisions),
            _ => None,
        }
    }

    /// For a success checked at sub-steps: whether the ego collides between two steps.
    pub fn collides_between(&self) -> Option<bool> {
        match self.result {
            RunResult::Solved {
                collides_between, ..
            } => collides_between,
            _ => None,
        }
    }

    /// Whether a plan was returned but failed validation (a planner bug).
    pub fn invalid_plan(&self) -> bool {
        matches!(self.result, RunResult::Rejected(_))
    }

    /// Why there is no plan, or why the plan returned was rejected, in words.
    pub fn failure(&self) -> Option<String> {
        match &self.result {
            RunResult::Solved { .. } => None,
            RunResult::Failed(f) => Some(f.to_string()),
            RunResult::Rejected(v) => Some(format!("invalid plan: {v}")),
        }
    }

    /// Judges an outcome on `problem`.
    pub fn judge(problem: &Problem, outcome: PlanOutcome) -> Run {
        let result = match &outcome.result {
            Ok(plan) => match validate_plan(problem, plan) {
                Ok(()) => RunResult::Solved {
                    duration: plan.duration(),
                    decisions: plan.decisions(),
                    collides_between: None,
                },
                Err(v) => RunResult::Rejected(v),
            },
            Err(f) => RunResult::Failed(f.clone()),
        };
        Run {
            result,
            stats: outcome.stats,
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
        if let (
            RunResult::Solved {
                collides_between, ..
            },
            Some(plan),
        ) = (&mut run.result, plan)
        {
            *collides_between = Some(
                crate::fine::first_collision_between(world, problem, &plan, substeps)
                    .map_or(true, |c| c.is_some()),
            );
        }
        run
    }
}

/// The typed cause of a failed run, as a run log stores it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Cause {
    /// The planner's failure.
    Failed(PlanFailure),
    /// The validator's objection to the plan returned.
    Rejected(PlanViolation),
}

/// A [`Run`] as run logs store it.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct RunRecord {
    success: bool,
    duration: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    decisions: Option<usize>,
    stats: PlanStats,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    failure: Option<String>,
    invalid_plan: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    collides_between: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cause: Option<Cause>,
}

impl From<Run> for RunRecord {
    fn from(run: Run) -> RunRecord {
        let (failure, invalid_plan) = (run.failure(), run.invalid_plan());
        let (success, duration, decisions) = (run.success(), run.duration(), run.decisions());
        let collides_between = run.collides_between();
        let cause = match run.result {
            RunResult::Solved { .. } => None,
            RunResult::Failed(f) => Some(Cause::Failed(f)),
            RunResult::Rejected(v) => Some(Cause::Rejected(v)),
        };
        RunRecord {
            success,
            duration,
            decisions,
            stats: run.stats,
            failure,
            invalid_plan,
            collides_between,
            cause,
        }
    }
}

impl TryFrom<RunRecord> for Run {
    type Error = String;
    fn try_from(r: RunRecord) -> Result<Run, String> {
        let result = match (r.success, r.duration, r.decisions, r.cause) {
            (true, Some(duration), Some(decisions), None) if !r.invalid_plan => RunResult::Solved {
                duration,
                decisions,
                collides_between: r.collides_between,
            },
            (false, None, None, Some(Cause::Failed(f))) if !r.invalid_plan => RunResult::Failed(f),
            (false, None, None, Some(Cause::Rejected(v))) if r.invalid_plan => {
                RunResult::Rejected(v)
            }
            (false, None, None, None) => {
                return Err(
                    "a failed run without its typed `cause` (a run log written before \
                     dynaplan recorded causes: evaluate again)"
                        .into(),
                );
            }
            _ => {
                return Err(
                    "a run whose `success`, `duration`, `decisions`, `invalid_plan` \
                     and `cause` contradict each other"
                        .into(),
                );
            }
        };
        Ok(Run {
            result,
            stats: r.stats,
        })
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
