//! `dynaplan plan`: plan one problem of a set, or a scene, with one planner; optionally write
//! the plan as a joint trajectory in seconds.
//!
//! With `--followable` the plan is made a trajectory a controller can follow (the joints'
//! velocity, acceleration and jerk limits kept, Ruckig's jerk-limited profiles), certified
//! against the obstacles in continuous time and repaired where the smoothing runs into one
//! (`dynaplan_trajectory::followable`); `--trajectory` then writes it sampled at `--rate` Hz
//! with positions, velocities and accelerations.
//!
//! Exit status: 0 with a valid plan, [`EXIT_NO_PLAN`] (2) when the planner found none,
//! [`EXIT_INVALID_PLAN`] (3) when its plan failed the validator, [`EXIT_NOT_FOLLOWABLE`] (4)
//! when `--followable` found no safe timing, 1 for any other error. The
//! report (text or `--json`) is printed on stdout either way, and the failure's one line on
//! stderr.

use std::path::PathBuf;

use clap::Args;
use dynaplan_core::{JointTrajectory, Plan, PlanStats, run_planner, validate_plan};
use serde::Serialize;

use super::source::{SourceArgs, planner_for};
use super::{CmdResult, outln, print_json};

/// Arguments of `dynaplan plan`.
#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// The planner (`--help` lists them all).
    #[arg(long, default_value = "sipp", long_help = super::planner_help())]
    planner: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also check the plan between the steps at this many instants per step (an independent
    /// sampled check; reports `collides_between`).
    #[arg(long, value_name = "N")]
    substeps: Option<usize>,
    /// Write the plan as a joint trajectory in seconds (positions and velocities per step,
    /// within the URDF velocity limits): CSV for a `.csv` file, JSON otherwise.
    #[arg(long, value_name = "FILE")]
    trajectory: Option<PathBuf>,
    /// Seconds per step of the trajectory (default: the scene's, or the shortest step the
    /// velocity limits allow at the world's speed).
    #[arg(long, value_name = "SECONDS")]
    step_seconds: Option<f64>,
    /// Make the plan a followable trajectory: jerk-limited, certified in continuous time,
    /// repaired where the smoothing runs into an obstacle (`--trajectory` writes it).
    #[arg(long)]
    followable: bool,
    /// Acceleration limits with `--followable` (one for every joint, or one per joint, comma
    /// separated; default: the Panda's datasheet, else 5 × the velocity limit per second).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "LIMITS",
        allow_negative_numbers = true
    )]
    acceleration: Option<Vec<f64>>,
    /// Jerk limits with `--followable` (as `--acceleration`; default: the Panda's datasheet,
    /// else 10 × the acceleration limit per second).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "LIMITS",
        allow_negative_numbers = true
    )]
    jerk: Option<Vec<f64>>,
    /// Samples per second of the followable trajectory written by `--trajectory`.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    rate: f64,
    /// The latest step the robot may arrive at the goal (default: the scene's, or none).
    #[arg(long, value_name = "STEP")]
    deadline: Option<usize>,
    #[command(flatten)]
    models: super::ModelArgs,
    #[command(flatten)]
    world: super::WorldArgs,
}

/// The exit status of `dynaplan plan` when the planner found no plan.
pub const EXIT_NO_PLAN: i32 = 2;
/// The exit status of `dynaplan plan` when the planner's plan failed the validator.
pub const EXIT_INVALID_PLAN: i32 = 3;
/// The exit status of `dynaplan plan --followable` when no timing of the plan is both
/// followable and collision-free.
pub const EXIT_NOT_FOLLOWABLE: i32 = 4;

#[derive(Serialize)]
struct PlanReport {
    problem: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    env: Option<String>,
    planner: String,
    goal_test: dynaplan_core::GoalTest,
    #[serde(skip_serializing_if = "Option::is_none")]
    deadline: Option<usize>,
    success: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<FailureReport>,
    arrival_time: Option<usize>,
    sipp_arrival: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan: Option<PlanOut>,
    stats: PlanStats,
    /// Present only when a plan was made: whether the validator accepted it.
    #[serde(skip_serializing_if = "Option::is_none")]
    valid: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    collides_between: Option<bool>,
    /// With `--followable` and a valid plan: how it was made followable and what it cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    followable: Option<FollowableOut>,
}

/// The followable trajectory as reported.
#[derive(Serialize)]
struct FollowableOut {
    /// How it was timed (`plan`, `repaired`, `replanned`).
    schedule: dynaplan_trajectory::Schedule,
    /// The step it arrives at the goal.
    arrival_step: usize,
    /// Seconds from the start to the arrival.
    arrival_seconds: f64,
    /// Seconds the plan takes with instant velocity changes.
    plan_seconds: f64,
    /// `arrival_seconds / plan_seconds`: the cost of feasibility.
    arrival_ratio: f64,
    /// Seconds per step.
    step_seconds: f64,
}

/// Why there is no (valid) plan: a short name of the cause, its sentence, and its fields.
#[derive(Serialize)]
struct FailureReport {
    kind: String,
    message: String,
    cause: serde_json::Value,
}

/// A plan as printed: each waypoint with its configuration, so that it is usable without the
/// roadmap (the learned planner's retry plans on a grown copy the output does not carry).
#[derive(Serialize)]
struct PlanOut {
    /// Vertices of `grown_roadmap` when the planner grew the problem's roadmap.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    grown_roadmap: bool,
    waypoints: Vec<WaypointOut>,
}

#[derive(Serialize)]
struct WaypointOut {
    vertex: u32,
    time: usize,
    configuration: Vec<f64>,
}

impl PlanOut {
    fn of(plan: &Plan, problem: &dynaplan_core::Problem) -> PlanOut {
        let roadmap = plan.roadmap_in(problem);
        PlanOut {
            grown_roadmap: plan.roadmap.is_some(),
            waypoints: plan
                .waypoints
                .iter()
                .map(|w| WaypointOut {
                    vertex: w.vertex,
                    time: w.time,
                    configuration: roadmap.vertex(w.vertex).to_vec(),
                })
                .collect(),
        }
    }
}

/// A planning run that ended without a valid plan: the exit status and the line for stderr.
#[derive(Debug)]
pub struct PlanFailed {
    /// [`EXIT_NO_PLAN`] or [`EXIT_INVALID_PLAN`].
    pub code: i32,
    /// What went wrong, one line.
    pub message: String,
}

impl std::fmt::Display for PlanFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for PlanFailed {}

/// Runs `dynaplan plan`.
pub fn run(a: PlanArgs) -> CmdResult {
    if let Some(out) = &a.trajectory {
        super::output::check_output(out, &a.source.inputs())?;
    }
    let loaded = a.source.load(&a.world)?;
    let planner = planner_for(&a.planner, &loaded, &a.models)?;
    let problem = &loaded
        .problem
        .clone()
        .with_deadline(a.deadline.or(loaded.problem.deadline()));
    let out = run_planner(planner.as_ref(), problem);
    let valid = match &out.result {
        Ok(plan) => validate_plan(problem, plan),
        Err(_) => Ok(()),
    };
    let report = PlanReport {
        problem: loaded.label(),
        env: loaded.env().map(str::to_string),
        planner: planner.name().to_string(),
        goal_test: problem.goal_test(),
        deadline: problem.deadline(),
        success: out.result.is_ok() && valid.is_ok(),
        failure: match (&out.result, &valid) {
            (Err(f), _) => Some(FailureReport {
                kind: f.kind().to_string(),
                message: match f {
                    // say where
                    dynaplan_core::PlanFailure::StartInCollision => {
                        let q = problem.roadmap().vertex(problem.start());
                        let contacts = loaded.world.contacts(q, problem.start_time())?;
                        format!("{f}: {}", dynaplan_robot::describe_contacts(&contacts))
                    }
                    _ => f.to_string(),
                },
                cause: serde_json::to_value(f)?,
            }),
            (Ok(_), Err(v)) => Some(FailureReport {
                kind: "invalid_plan".to_string(),
                message: format!("invalid plan: {v}"),
                cause: serde_json::to_value(v)?,
            }),
            _ => None,
        },
        arrival_time: out.arrival_time(),
        sipp_arrival: loaded.sipp_arrival,
        plan: out.result.as_ref().ok().map(|p| PlanOut::of(p, problem)),
        stats: out.stats,
        valid: out.result.is_ok().then_some(valid.is_ok()),
        followable: None,
        collides_between: match (&out.result, a.substeps) {
            (Ok(plan), Some(n)) if valid.is_ok() => Some(
                dynaplan_eval::first_collision_between(&loaded.world, problem, plan, n)?.is_some(),
            ),
            _ => None,
        },
    };
    let mut report = report;
    let mut followable_failed = None;
    if let (true, Ok(plan), true) = (a.followable, &out.result, valid.is_ok()) {
        match make_followable(&a, &loaded, problem, plan)? {
            Ok((timing, limits)) => {
                let r = &timing.report;
                let dt = timing.trajectory.step_seconds;
                report.followable = Some(FollowableOut {
                    schedule: r.schedule,
                    arrival_step: r.arrival,
                    arrival_seconds: timing.trajectory.arrival_seconds(),
                    plan_seconds: (r.plan_arrival - r.start_step) as f64 * dt,
                    arrival_ratio: r.arrival_ratio(),
                    step_seconds: dt,
                });
                if let Some(path) = &a.trajectory {
                    let sampled = timing.trajectory.sampled(1.0 / a.rate);
                    timing.trajectory.check_limits(&sampled.samples, &limits)?;
                    let text = if path.extension().is_some_and(|e| e == "csv") {
                        sampled.to_csv()
                    } else {
                        serde_json::to_string_pretty(&sampled)?
                    };
                    super::output::write_file(path, text)?;
                    if !a.json {
                        outln!(
                            "wrote {} ({} samples at {} Hz, {:.3} s)",
                            path.display(),
                            sampled.samples.len(),
                            a.rate,
                            sampled.duration_seconds,
                        );
                    }
                }
            }
            Err(e) => {
                report.success = false;
                report.failure = Some(FailureReport {
                    kind: "not_followable".to_string(),
                    message: e.to_string(),
                    cause: serde_json::Value::String(e.to_string()),
                });
                followable_failed = Some(e);
            }
        }
    } else if let (Some(path), Ok(plan), true) = (&a.trajectory, &out.result, valid.is_ok()) {
        let dofs = loaded.world.ego().chain().dofs();
        let trajectory = JointTrajectory::from_plan(
            plan,
            plan.roadmap_in(problem),
            dofs,
            a.step_seconds.or(loaded.step_seconds),
        )?;
        trajectory.check_limits(dofs)?;
        let text = if path.extension().is_some_and(|e| e == "csv") {
            trajectory.to_csv()
        } else {
            serde_json::to_string_pretty(&trajectory)?
        };
        super::output::write_file(path, text)?;
        if !a.json {
            outln!(
                "wrote {} ({} samples, {:.3} s at {:.4} s per step)",
                path.display(),
                trajectory.samples.len(),
                trajectory.duration(),
                trajectory.step_seconds
            );
        }
    }
    let failed = report.failure.as_ref().map(|f| PlanFailed {
        code: if followable_failed.is_some() {
            EXIT_NOT_FOLLOWABLE
        } else if out.result.is_ok() {
            EXIT_INVALID_PLAN
        } else {
            EXIT_NO_PLAN
        },
        message: format!(
            "{}, planner {}: {}",
            report.problem, report.planner, f.message
        ),
    });
    if a.json {
        print_json(&report)?;
        return failed.map_or(Ok(()), |f| Err(f.into()));
    }
    outln!(
        "{}, planner {}: {}",
        report.problem,
        report.planner,
        match &report.failure {
            None => "solved".to_string(),
            Some(f) => format!("failed: {}", f.message),
        }
    );
    if let Some(plan) = &report.plan {
        outln!(
            "  arrival at step {} (SIPP's optimum: {}), {} waypoints",
            report.arrival_time.unwrap_or(0),
            report
                .sipp_arrival
                .map_or("unknown".into(), |t| t.to_string()),
            plan.waypoints.len()
        );
        let path: Vec<String> = plan
            .waypoints
            .iter()
            .map(|w| format!("{}@{}", w.vertex, w.time))
            .collect();
        outln!("  path: {}", path.join(" → "));
    }
    if let Some(f) = &report.followable {
        outln!(
            "  followable: arrival at step {}, {:.3} s ({:.3} × the plan's {:.3} s), {}",
            f.arrival_step,
            f.arrival_seconds,
            f.arrival_ratio,
            f.plan_seconds,
            f.schedule.describe()
        );
    }
    outln!(
        "  {} collision checks, {} edge checks, {} expanded states, {:.3} ms",
        report.stats.collision_checks,
        report.stats.edge_checks,
        report.stats.expanded_states,
        report.stats.wall_ms
    );
    failed.map_or(Ok(()), |f| Err(f.into()))
}

/// The followable trajectory of `plan` (`--followable`) with the limits it keeps; `Err` inside
/// for a plan with no safe timing, outside for bad settings.
fn make_followable(
    a: &PlanArgs,
    loaded: &dynaplan_scenario::Case,
    problem: &dynaplan_core::Problem,
    plan: &Plan,
) -> Result<
    Result<
        (
            dynaplan_trajectory::Timing,
            dynaplan_trajectory::DynamicLimits,
        ),
        String,
    >,
    Box<dyn std::error::Error>,
> {
    use dynaplan_trajectory::{TimingConfig, TimingError, followable};
    if !(a.rate.is_finite() && a.rate > 0.0) {
        return Err(format!(
            "--rate {} must be a positive number of samples per second",
            a.rate
        )
        .into());
    }
    let config = TimingConfig::for_world(
        &loaded.world,
        a.step_seconds.or(loaded.step_seconds),
        (a.acceleration.as_deref(), a.jerk.as_deref()),
        problem.goal_test(),
    )?;
    let limits = config.limits.clone();
    match followable(
        plan,
        problem,
        &loaded.world,
        &config,
        Some(&dynaplan_sipp::Sipp),
    ) {
        Ok(t) => Ok(Ok((t, limits))),
        Err(e @ TimingError::NoSafeTiming(_)) => Ok(Err(e.to_string())),
        Err(e) => Err(e.into()),
    }
}
