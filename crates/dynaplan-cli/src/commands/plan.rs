//! `dynaplan plan`: plan one problem of a set, or a scene, with one planner; optionally write
//! the plan as a joint trajectory in seconds.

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
    /// Planner: sipp, lazy-sipp, dijkstra-h, dijkstra-h-bt, brute-force, gnn-te, gnn-te-bt,
    /// gnn-te-bc (the model before DAgger), hybrid (GNN-TE w. BT, then lazy SIPP).
    #[arg(long, default_value = "sipp")]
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
    #[command(flatten)]
    models: super::ModelArgs,
    #[command(flatten)]
    world: super::WorldArgs,
}

#[derive(Serialize)]
struct PlanReport {
    problem: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    env: Option<String>,
    planner: String,
    success: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<String>,
    arrival_time: Option<usize>,
    sipp_arrival: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan: Option<Plan>,
    stats: PlanStats,
    valid: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    collides_between: Option<bool>,
}

/// Runs `dynaplan plan`.
pub fn run(a: PlanArgs) -> CmdResult {
    if let Some(out) = &a.trajectory {
        super::output::check_output(out, &a.source.inputs())?;
    }
    let loaded = a.source.load(&a.world)?;
    let planner = planner_for(&a.planner, &loaded, &a.models)?;
    let problem = &loaded.problem;
    let out = run_planner(planner.as_ref(), problem);
    let valid = match &out.result {
        Ok(plan) => validate_plan(problem, plan).map_err(|v| v.to_string()),
        Err(_) => Ok(()),
    };
    let report = PlanReport {
        problem: loaded.label.clone(),
        env: loaded.env.clone(),
        planner: planner.name().to_string(),
        success: out.result.is_ok() && valid.is_ok(),
        failure: match (&out.result, &valid) {
            (Err(f), _) => Some(f.to_string()),
            (Ok(_), Err(v)) => Some(format!("invalid plan: {v}")),
            _ => None,
        },
        arrival_time: out.arrival_time(),
        sipp_arrival: loaded.sipp_arrival,
        plan: out.result.as_ref().ok().cloned(),
        stats: out.stats,
        valid: valid.is_ok(),
        collides_between: match (&out.result, a.substeps) {
            (Ok(plan), Some(n)) if valid.is_ok() => Some(
                dynaplan_eval::first_collision_between(&loaded.world, problem, plan, n)?.is_some(),
            ),
            _ => None,
        },
    };
    if let (Some(path), Ok(plan), true) = (&a.trajectory, &out.result, valid.is_ok()) {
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
    if a.json {
        return print_json(&report);
    }
    outln!(
        "{}, planner {}: {}",
        report.problem,
        report.planner,
        match &report.failure {
            None => "solved".to_string(),
            Some(f) => format!("failed: {f}"),
        }
    );
    if let Some(plan) = &report.plan {
        outln!(
            "  arrival at step {} (SIPP's optimum: {}), {} waypoints",
            plan.arrival_time().unwrap_or(0),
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
    outln!(
        "  {} collision checks, {} edge checks, {} expanded states, {:.3} ms",
        report.stats.collision_checks,
        report.stats.edge_checks,
        report.stats.expanded_states,
        report.stats.wall_ms
    );
    Ok(())
}
