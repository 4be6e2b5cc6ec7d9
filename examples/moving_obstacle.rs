//! Build a world by hand: a planar ego arm and an obstacle arm that sweeps through its plane, then
//! ask when a configuration is free, check a motion, and read the counters.
//!
//! Run: `cargo run --release --example moving_obstacle`

use std::sync::Arc;

use dynaplan::robot::fixtures::fixture;
use dynaplan::robot::spec::straight_line;
use dynaplan::robot::{ObstacleArm, UrdfOptions, WorldBuilder, load_arm};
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
    Ok(())
}
