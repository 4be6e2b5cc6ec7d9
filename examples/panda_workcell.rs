//! Your own robot in your own moving world, in code: pybullet's Franka Panda (the whole URDF
//! tree, both fingers colliding, its shipped SRDF allow list for self-collision) plans around a
//! second Panda sweeping in front of it, a box carried across the workspace and a static mesh;
//! SIPP and lazy SIPP plan it on a roadmap built for the Panda, the plan becomes a trajectory in
//! seconds within the Panda's velocity limits, and an HTML page animates it.
//!
//! The same scene as a file: `fixtures/scenes/panda_workcell.toml`
//! (`dynaplan plan --scene fixtures/scenes/panda_workcell.toml --planner sipp`).
//!
//! Run: `cargo run --release --example panda_workcell -- [PAGE.html]`

use std::sync::Arc;

use dynaplan::core::{JointTrajectory, run_planner, validate_plan};
use dynaplan::roadmap::{Connection, RoadmapBuilder};
use dynaplan::robot::cspace::straight_line;
use dynaplan::robot::{
    AllowedCollisions, MeshMode, MovingShape, ObstacleArm, ShapeGeometry, UrdfOptions,
    WorldBuilder, load_arm,
};
use dynaplan::scenario::fixtures::fixture;
use dynaplan::sipp::{LazySipp, Sipp};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = fixture("robots/franka_panda/panda.urdf");
    // the ego plans its seven arm joints; the fingers are held half open
    let held = |opening: f64| UrdfOptions {
        frozen: [("panda_finger_joint1".to_string(), opening)].into(),
        ..UrdfOptions::default()
    };
    let ego = Arc::new(load_arm(&urdf, &held(0.02))?);
    let other = Arc::new(load_arm(&urdf, &held(0.0))?);
    println!(
        "{}: {} links, {} planning joints, velocity limits {:?} rad/s",
        ego.name(),
        ego.chain().link_count(),
        ego.dof(),
        ego.chain().velocity_limits()
    );
    let allowed = AllowedCollisions::load_srdf(fixture("robots/franka_panda/panda.srdf"))?;
    let spare_base = ShapeGeometry::load_mesh(
        fixture("robots/franka_panda/meshes/collision/link0.obj"),
        [1.0; 3],
        MeshMode::ConvexHull,
    )?;
    let world = Arc::new(
        WorldBuilder::new(ego)
            .allowed_collisions(allowed)
            // the second Panda, 1.1 m away and facing the ego, sweeps through the space between
            .obstacle(ObstacleArm {
                arm: other,
                base: Isometry3::from_parts(
                    Translation3::new(1.1, 0.0, 0.0),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI),
                ),
                trajectory: straight_line(
                    &[-1.2, 0.4, 0.0, -1.6, 0.0, 2.0, 0.8],
                    &[1.2, 0.4, 0.0, -1.6, 0.0, 2.0, 0.8],
                    60,
                ),
            })
            // a box carried across the workspace, turning as it goes
            .shape(MovingShape::through(
                "crossing box",
                ShapeGeometry::Box {
                    half_extents: Vector3::repeat(0.08),
                },
                [
                    (0, Isometry3::translation(0.45, -0.9, 0.45)),
                    (
                        50,
                        Isometry3::from_parts(
                            Translation3::new(0.45, 0.9, 0.45),
                            UnitQuaternion::from_euler_angles(0.0, 0.0, 1.5),
                        ),
                    ),
                ],
            ))
            .shape(MovingShape::fixed(
                "spare base",
                spare_base,
                Isometry3::translation(-0.45, 0.35, 0.0),
            ))
            .horizon(120)
            .speed(0.05)
            .build()?,
    );
    let start = [-1.2, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8];
    let goal = [1.3, 0.5, 0.0, -1.5, 0.0, 2.0, 0.8];
    let builder = RoadmapBuilder {
        samples: 500,
        connection: Connection::Knn { k: 15 },
        reject_static: true,
        seed: 1,
    };
    let problem = builder.problem(world.clone(), &start, &goal, 0)?;
    println!(
        "roadmap: {} vertices, {} edges (samples free of the static mesh and of self-collision)",
        problem.roadmap().len(),
        problem.roadmap().edge_count()
    );
    let sipp = run_planner(&Sipp, &problem);
    let lazy = run_planner(&LazySipp, &problem);
    for (name, out) in [("sipp", &sipp), ("lazy-sipp", &lazy)] {
        println!(
            "{name:>9}: arrival at step {:?}, {} collision checks, {:.2} ms",
            out.arrival_time(),
            out.stats.collision_checks,
            out.stats.wall_ms
        );
    }
    let plan = sipp
        .result
        .map_err(|f| format!("SIPP finds no plan: {f}"))?;
    validate_plan(&problem, &plan)?;
    assert_eq!(lazy.arrival_time(), plan.arrival_time(), "both are optimal");

    let dofs = world.ego().chain().dofs();
    let trajectory = JointTrajectory::from_plan(&plan, problem.roadmap(), dofs, None)?;
    trajectory.check_limits(dofs)?;
    println!(
        "trajectory: {} samples, {:.3} s at {:.4} s per step (joint 1's limit {} rad/s sets it)",
        trajectory.samples.len(),
        trajectory.duration(),
        trajectory.step_seconds,
        dofs[0].max_velocity.unwrap_or(f64::NAN)
    );
    if let Some(page) = std::env::args().nth(1) {
        let title = format!(
            "Panda workcell: SIPP arrives at step {}",
            plan.arrival_time().unwrap_or(0)
        );
        let html = dynaplan::viz::render_html(&world, problem.roadmap(), &plan, &title, 360.0)?;
        std::fs::write(&page, html)?;
        println!("wrote {page}");
    }
    Ok(())
}
