//! `dynaplan plan`: plan one problem of a set with one planner.

use std::path::PathBuf;

use clap::Args;
use dynaplan_core::{Plan, PlanStats, run_planner, validate_plan};
use dynaplan_roadmap::ProblemSet;
use dynaplan_robot::ArmLibrary;
use serde::Serialize;

use super::{CmdResult, outln, planner_named, print_json};

/// Arguments of `dynaplan plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// Problem-set file.
    #[arg(long)]
    problems: PathBuf,
    /// Index of the problem in the set.
    #[arg(long, default_value_t = 0)]
    index: usize,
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
    #[command(flatten)]
    models: super::ModelArgs,
    #[command(flatten)]
    world: super::WorldArgs,
}

#[derive(Serialize)]
struct PlanReport {
    problem: usize,
    env: String,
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
    let set = ProblemSet::read(&a.problems)?;
    let mut spec = set.get(a.index)?.clone();
    a.world.apply(&mut spec);
    let planner = planner_named(&a.planner, &spec.env, &a.models)?;
    let instance = spec.instantiate(&ArmLibrary::new())?;
    let out = run_planner(planner.as_ref(), &instance.problem);
    let valid = match &out.result {
        Ok(plan) => validate_plan(&instance.problem, plan).map_err(|v| v.to_string()),
        Err(_) => Ok(()),
    };
    let report = PlanReport {
        problem: a.index,
        env: spec.env.clone(),
        planner: planner.name().to_string(),
        success: out.result.is_ok() && valid.is_ok(),
        failure: match (&out.result, &valid) {
            (Err(f), _) => Some(f.to_string()),
            (Ok(_), Err(v)) => Some(format!("invalid plan: {v}")),
            _ => None,
        },
        arrival_time: out.arrival_time(),
        sipp_arrival: spec.sipp_arrival,
        plan: out.result.as_ref().ok().cloned(),
        stats: out.stats,
        valid: valid.is_ok(),
        collides_between: match (&out.result, a.substeps) {
            (Ok(plan), Some(n)) if valid.is_ok() => Some(
                dynaplan_eval::first_collision_between(
                    &instance.world,
                    &instance.problem,
                    plan,
                    n,
                )?
                .is_some(),
            ),
            _ => None,
        },
    };
    if a.json {
        return print_json(&report);
    }
    outln!(
        "problem {} ({}), planner {}: {}",
        report.problem,
        report.env,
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
