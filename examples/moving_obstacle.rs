//! Build a world by hand: a planar ego arm and an obstacle arm that sweeps through its plane;
//! ask when a configuration is free, check a motion, read the counters, then plan on a grid
//! roadmap of your own with SIPP.
//!
//! Run: `cargo run --release --example moving_obstacle`

use std::sync::Arc;

use dynaplan::core::{Planner, Problem, Roadmap, run_planner, validate_plan};
use dynaplan::roadmap::{Connection, connect};
use dynaplan::robot::cspace::straight_line;
use dynaplan::robot::{ObstacleArm, UrdfOptions, WorldBuilder, load_arm};
use dynaplan::scenario::fixtures::fixture;
use dynaplan::sipp::Sipp;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = Arc::new(load_arm(
        fixture("robots/planar_2dof/planar_2dof.urdf"),
        &UrdfOptions::default(),
    )?);
    let world = WorldBuilder::new(Arc::clone(&arm))
        // the ego turns about world y: it moves in the x-z plane
        .ego_base(Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        ))
        // the obstacle stands 1.2 m along x and 0.6 m aside, and leans into the ego's plane
        .obstacle(ObstacleArm {
            arm,
            base: Isometry3::translation(1.2, 0.6, 0.0),
            trajectory: straight_line(&[0.0, 0.0], &[1.9, 0.78], 40),
        })
        .horizon(40)
        .speed(1.0 / 19.0)
        .build()?;

    let reaching = [1.0, 0.0];
    let timeline: String = (0..world.horizon())
        .map(|t| {
            if world.is_free(&reaching, t).unwrap() {
                '.'
            } else {
                'X'
            }
        })
        .collect();
    println!("q = {reaching:?} over time: |{timeline}|");

    let motion = world.check_motion(&[0.2, 0.2], &[1.4, 0.8], 0)?;
    println!(
        "swing from (0.2, 0.2) to (1.4, 0.8) at t = 0: {} steps, {}",
        motion.steps,
        match motion.collision {
            Some(k) => format!("collides at t = {k}"),
            None => "free".to_string(),
        }
    );
    let c = world.counts();
    println!(
        "{} collision checks, {} edge checks",
        c.collision_checks, c.edge_checks
    );

    // a roadmap of our own: a 13 × 13 grid over [0, 1.6]², each vertex joined to its 8 nearest
    let n = 13;
    let vertices: Vec<f64> = (0..n * n)
        .flat_map(|i| [(i / n) as f64, (i % n) as f64].map(|x| 1.6 * x / (n - 1) as f64))
        .collect();
    let adjacency = connect(2, &vertices, Connection::Knn { k: 8 });
    let roadmap = Arc::new(Roadmap::new(2, vertices, &adjacency, world.speed())?);
    // from (0, 0) to (1.6, 1.6), starting at step 0; the problem owns the counted world
    let goal = (n * n - 1) as u32;
    let problem = Problem::in_world(roadmap, Arc::new(world.fork()), 0, goal, 0)?;
    let out = run_planner(&Sipp, &problem);
    match &out.result {
        Ok(plan) => {
            validate_plan(&problem, plan)?;
            let path: Vec<String> = plan
                .waypoints
                .iter()
                .map(|w| format!("{}@{}", w.vertex, w.time))
                .collect();
            println!(
                "{}: arrives at step {} via {} ({} collision checks)",
                Sipp.name(),
                plan.arrival_time().unwrap_or(0),
                path.join(" → "),
                out.stats.collision_checks
            );
        }
        Err(failure) => println!("{}: {failure}", Sipp.name()),
    }
    Ok(())
}
