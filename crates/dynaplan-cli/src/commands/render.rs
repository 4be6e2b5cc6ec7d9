//! `dynaplan render`: a picture of one planner's plan of one problem, as SVG snapshots and as
//! an animated page.

use std::path::PathBuf;

use clap::Args;
use dynaplan_core::run_planner;
use dynaplan_viz::{RenderOptions, render_html, render_svg};

use super::source::{SourceArgs, planner_for};
use super::{CmdResult, outln};

/// Arguments of `dynaplan render`.
#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// Planner whose plan is drawn (any name `dynaplan plan` takes; `--help` lists them).
    #[arg(long, default_value = "sipp", long_help = super::planner_help())]
    planner: String,
    /// Snapshots at evenly spaced steps from the start to the arrival.
    #[arg(long, default_value_t = 6)]
    snapshots: usize,
    /// Where the SVG snapshots go.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Where a self-contained page that animates the plan goes (play, pause, time slider).
    #[arg(long)]
    html: Option<PathBuf>,
    #[command(flatten)]
    models: super::ModelArgs,
    #[command(flatten)]
    world: super::WorldArgs,
}

/// Runs `dynaplan render`.
pub fn run(a: RenderArgs) -> CmdResult {
    for out in [&a.out, &a.html].into_iter().flatten() {
        super::output::check_output(out, &a.source.inputs())?;
    }
    if a.out.is_none() && a.html.is_none() {
        return Err("nothing to write: give --out plan.svg and/or --html plan.html".into());
    }
    let instance = a.source.load(&a.world)?;
    let planner = planner_for(&a.planner, &instance, &a.models)?;
    let out = run_planner(planner.as_ref(), &instance.problem);
    let plan = out.result.map_err(|f| {
        format!(
            "{} finds no plan for {} ({f}); nothing to draw",
            planner.name(),
            instance.label()
        )
    })?;
    let options = RenderOptions {
        snapshots: a.snapshots,
        title: format!(
            "{} — {}: arrival at step {}, {} collision checks",
            instance.label(),
            planner.name(),
            plan.arrival_time().unwrap_or(0),
            out.stats.collision_checks
        ),
        ..RenderOptions::default()
    };
    // a plan made after the learned planner's dead-end retry lives on its grown roadmap
    let roadmap = plan.roadmap_in(&instance.problem);
    if let Some(out) = &a.out {
        super::output::write_file(out, render_svg(&instance.world, roadmap, &plan, &options)?)?;
        outln!("wrote {}", out.display());
    }
    if let Some(html) = &a.html {
        let page = render_html(&instance.world, roadmap, &plan, &options.title, 360.0)?;
        super::output::write_file(html, page)?;
        outln!("wrote {}", html.display());
    }
    Ok(())
}
