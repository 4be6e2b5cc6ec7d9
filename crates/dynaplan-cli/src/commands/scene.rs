//! `dynaplan scene check`: run the checks of a scene file.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use dynaplan_core::cspace::interpolate_into;
use dynaplan_robot::{CheckCounts, RobotError, World};
use dynaplan_scenario::{ArmLibrary, scene::SceneFile};
use serde::{Deserialize, Serialize};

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
    Ok(run_checks(&scene, &world)?)
}

/// What one scene check found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CheckReport {
    /// The check's name.
    pub name: String,
    /// `pose` (a configuration held over the horizon) or `motion`.
    pub kind: String,
    /// For a pose: whether it is free at each step `0..T`; for a motion: whether each pose
    /// checked was free (the last one is the collision, if any).
    pub free: Vec<bool>,
    /// The first time step in collision, if any.
    pub first_collision_time: Option<usize>,
    /// Smallest clearance (metres) over the checked steps.
    pub min_clearance: f64,
    /// For a motion: its duration in steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<usize>,
    /// At the first collision: each ego link in contact and what it touches.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contacts: Vec<dynaplan_robot::Contact>,
}

/// The result of running a scene file's checks.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SceneReport {
    /// The scene's description.
    pub description: String,
    /// The ego robot's name.
    pub ego: String,
    /// Its degrees of freedom.
    pub dof: usize,
    /// Number of obstacle arms.
    pub obstacle_arms: usize,
    /// Number of cuboids.
    pub cuboids: usize,
    /// Number of rigid shapes (static and moving).
    pub shapes: usize,
    /// Horizon in steps.
    pub horizon: usize,
    /// One report per check.
    pub checks: Vec<CheckReport>,
    /// Checks counted while running (clearance queries included).
    pub counts: CheckCounts,
}

/// Runs every check of `scene` on `world` (built from the scene's spec).
pub fn run_checks(scene: &SceneFile, world: &World) -> Result<SceneReport, RobotError> {
    let start = world.counts();
    let mut checks = Vec::with_capacity(scene.checks.len());
    for c in &scene.checks {
        let ctx = |e: RobotError| RobotError::spec(format!("check `{}`", c.name), e.to_string());
        let report = match &c.to {
            None => {
                let mut free = Vec::with_capacity(world.horizon());
                let mut min_clearance = f64::INFINITY;
                for t in 0..world.horizon() {
                    free.push(world.is_free(&c.q, t).map_err(ctx)?);
                    min_clearance = min_clearance.min(world.clearance(&c.q, t).map_err(ctx)?);
                }
                let first_collision_time = free.iter().position(|f| !f);
                CheckReport {
                    name: c.name.clone(),
                    kind: "pose".into(),
                    contacts: match first_collision_time {
                        Some(t) => world.contacts(&c.q, t).map_err(ctx)?,
                        None => Vec::new(),
                    },
                    first_collision_time,
                    free,
                    min_clearance,
                    steps: None,
                }
            }
            Some(to) => {
                let m = world.check_motion(&c.q, to, c.start_time).map_err(ctx)?;
                let checked = m.collision.map_or(m.steps + 1, |k| k + 1);
                let mut free = vec![true; checked];
                if m.collision.is_some() {
                    free[checked - 1] = false;
                }
                let mut min_clearance = f64::INFINITY;
                let mut q = c.q.clone();
                for k in 0..checked {
                    interpolate_into(&c.q, to, k, m.steps, &mut q);
                    min_clearance =
                        min_clearance.min(world.clearance(&q, c.start_time + k).map_err(ctx)?);
                }
                // q is the last pose checked: the collision's, if any
                let contacts = match m.collision {
                    Some(k) => world.contacts(&q, c.start_time + k).map_err(ctx)?,
                    None => Vec::new(),
                };
                CheckReport {
                    name: c.name.clone(),
                    kind: "motion".into(),
                    contacts,
                    free,
                    first_collision_time: m.collision.map(|k| c.start_time + k),
                    min_clearance,
                    steps: Some(m.steps),
                }
            }
        };
        checks.push(report);
    }
    Ok(SceneReport {
        description: scene.description.clone(),
        ego: world.ego().name().to_string(),
        dof: world.dof(),
        obstacle_arms: world.obstacles().len(),
        cuboids: world.cuboids().len(),
        shapes: world.shapes().len(),
        horizon: world.horizon(),
        checks,
        counts: world.counts().since(&start),
    })
}

/// Prints a scene report as a table.
pub fn print_report(report: &SceneReport) -> CmdResult {
    outln!("{}", report.description);
    outln!(
        "ego `{}` ({} DoF), {} obstacle arm(s), {} cuboid(s), {} shape(s), horizon {} steps",
        report.ego,
        report.dof,
        report.obstacle_arms,
        report.cuboids,
        report.shapes,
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
        if !c.contacts.is_empty() {
            outln!(
                "  {:<24} where: {}",
                "",
                dynaplan_robot::describe_contacts(&c.contacts)
            );
        }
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

#[cfg(test)]
mod tests {
    use dynaplan_scenario::fixtures::fixture;

    use super::*;

    #[test]
    fn shipped_scenes_show_both_outcomes() {
        for name in ["scenes/2arms_crossing.toml", "scenes/kuka7_cuboids.toml"] {
            let scene = SceneFile::load(&fixture(name)).unwrap();
            let report = check_scene(&fixture(name)).unwrap();
            assert_eq!(report.checks.len(), scene.checks.len());
            let collides = |c: &CheckReport| c.first_collision_time.is_some();
            assert!(report.checks.iter().any(|c| !collides(c)), "{name}");
            assert!(report.checks.iter().any(collides), "{name}");
            for c in &report.checks {
                assert_eq!(collides(c), c.min_clearance == 0.0, "{name}: {}", c.name);
            }
        }
    }
}
