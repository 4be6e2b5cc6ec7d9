//! `dynaplan scene check`: run the checks of a scene file.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use dynaplan_robot::ArmLibrary;
use dynaplan_robot::spec::{SceneFile, SceneReport};

use super::{CmdResult, outln, print_json};

/// The scene subcommands.
#[derive(Subcommand)]
pub enum SceneCommand {
    /// Build the scene's world and run its checks.
    Check(CheckArgs),
}

/// Arguments of `dynaplan scene check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The scene file (TOML or JSON).
    scene: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Loads a scene file, builds its world and runs its checks.
pub fn check_scene(path: &std::path::Path) -> Result<SceneReport, Box<dyn std::error::Error>> {
    let scene = SceneFile::load(path)?;
    let world = scene.world.build(&ArmLibrary::new())?;
    Ok(scene.run(&world)?)
}

/// Prints a scene report as a table.
pub fn print_report(report: &SceneReport) -> CmdResult {
    outln!("{}", report.description);
    outln!(
        "ego `{}` ({} DoF), {} obstacle arm(s), {} cuboid(s), horizon {} steps",
        report.ego,
        report.dof,
        report.obstacle_arms,
        report.cuboids,
        report.horizon
    );
    for c in &report.checks {
        let timeline: String = c.free.iter().map(|f| if *f { '.' } else { 'X' }).collect();
        let verdict = match c.first_collision_time {
            Some(t) => format!("collides at t = {t}"),
            None => "free".to_string(),
        };
        outln!(
            "  {:<24} {:<6} {:<20} min clearance {:.3} m  |{}|",
            c.name,
            c.kind,
            verdict,
            c.min_clearance,
            timeline
        );
    }
    outln!(
        "{} collision checks, {} edge checks",
        report.counts.collision_checks,
        report.counts.edge_checks
    );
    Ok(())
}

/// Runs a scene subcommand.
pub fn run(cmd: SceneCommand) -> CmdResult {
    match cmd {
        SceneCommand::Check(a) => {
            let report = check_scene(&a.scene)?;
            if a.json {
                print_json(&report)
            } else {
                print_report(&report)
            }
        }
    }
}
