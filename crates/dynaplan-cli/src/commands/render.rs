//! `dynaplan render`: a picture of one planner's plan of one problem, as SVG snapshots.

use std::path::PathBuf;

use clap::Args;
use dynaplan_core::run_planner;
use dynaplan_roadmap::ProblemSet;
use dynaplan_robot::ArmLibrary;
use dynaplan_viz::{RenderOptions, render_svg};

use super::{CmdResult, outln, planner_named};

/// Arguments of `dynaplan render`.
#[derive(Args)]
pub struct RenderArgs {
    /// Problem-set file.
    #[arg(long)]
    problems: PathBuf,
    /// Index of the problem in the set.
    #[arg(long, default_value_t = 0)]
    index: usize,
    /// Planner whose plan is drawn (any name `dynaplan plan` takes).
    #[arg(long, default_value = "sipp")]
    planner: String,
    /// Snapshots at evenly spaced steps from the start to the arrival.
    #[arg(long, default_value_t = 6)]
    snapshots: usize,
    /// Where the SVG goes.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    models: super::ModelArgs,
}

/// Runs `dynaplan render`.
pub fn run(a: RenderArgs) -> CmdResult {
    let set = ProblemSet::read(&a.problems)?;
    let spec = set.get(a.index)?;
    let planner = planner_named(&a.planner, &set.header.env, &a.models)?;
    let instance = spec.instantiate(&ArmLibrary::new())?;
    let out = run_planner(planner.as_ref(), &instance.problem);
    let plan = out.result.map_err(|f| {
        format!(
            "{} finds no plan for problem {} ({f}); nothing to draw",
            planner.name(),
            a.index
        )
    })?;
    let options = RenderOptions {
        snapshots: a.snapshots,
        title: format!(
            "{} problem {} — {}: arrival at step {}, {} collision checks",
            set.header.env,
            a.index,
            planner.name(),
            plan.arrival_time().unwrap_or(0),
            out.stats.collision_checks
        ),
        ..RenderOptions::default()
    };
    let svg = render_svg(&instance.world, instance.problem.roadmap(), &plan, &options)?;
    std::fs::write(&a.out, svg)?;
    outln!("wrote {}", a.out.display());
    Ok(())
}
