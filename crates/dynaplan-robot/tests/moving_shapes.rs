//! Rigid obstacles of any shape on pose keyframes, and static meshes: interpolation, the
//! discrete and continuous checks against them, certified intervals free under a fine sampled
//! check, and bad keyframes refused.

mod common;

use std::sync::Arc;

use dynaplan_robot::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use dynaplan_robot::{
    Arm, MeshMode, MovingShape, RobotError, ShapeGeometry, TimeModel, UrdfOptions, World,
    WorldBuilder, load_arm,
};
use dynaplan_scenario::fixtures::fixture;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn planar() -> Arc<Arm> {
    Arc::new(
        load_arm(
            fixture("robots/planar_2dof/planar_2dof.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    )
}

fn at(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

fn cube(half: f64) -> ShapeGeometry {
    ShapeGeometry::Box {
        half_extents: Vector3::repeat(half),
    }
}

#[test]
fn poses_between_keyframes_are_linear_and_slerped_and_held_outside() {
    let m = MovingShape::through(
        "box",
        cube(0.1),
        [(2, at(0.0, 0.0, 0.0, 0.0)), (6, at(4.0, 0.0, 0.0, 1.0))],
    );
    assert_eq!(m.pose_at(0.0), m.keyframes[0].pose);
    assert_eq!(m.pose_at(9.0), m.keyframes[1].pose);
    let mid = m.pose_at(4.0);
    assert!((mid.translation.vector - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
    assert!((mid.rotation.angle() - 0.5).abs() < 1e-12);
    let quarter = m.pose_at(3.0);
    assert!((quarter.translation.x - 1.0).abs() < 1e-12);
    assert!((quarter.rotation.angle() - 0.25).abs() < 1e-12);
    assert!(m.moves() && m.last_step() == 6);
    assert!(!MovingShape::fixed("still", cube(0.1), at(1.0, 0.0, 0.0, 0.0)).moves());
}

/// The planar arm stands along +z at the origin (its base turned as the 2arms preset turns it);
/// a cube crosses the x axis at the arm's height.
fn crossing(model: TimeModel, steps_to_cross: usize) -> World {
    WorldBuilder::new(planar())
        .ego_base(at(0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2))
        .shape(MovingShape::through(
            "crossing box",
            cube(0.1),
            [
                (0, at(-1.5, 0.0, 0.5, 0.0)),
                (steps_to_cross, at(1.5, 0.0, 0.5, 0.0)),
            ],
        ))
        .horizon(10)
        .time_model(model)
        .build()
        .unwrap()
}

#[test]
fn a_box_jumping_through_the_ego_between_two_steps_is_caught_in_continuous_time() {
    let upright = [0.0, 0.0];
    let discrete = crossing(TimeModel::Discrete, 1);
    let continuous = crossing(TimeModel::Continuous, 1);
    for w in [&discrete, &continuous] {
        assert!(w.is_free(&upright, 0).unwrap() && w.is_free(&upright, 1).unwrap());
    }
    assert!(discrete.check_wait(&upright, 0, 1).unwrap().is_free());
    assert!(!continuous.is_free_between(&upright, &upright, 0).unwrap());
    assert!(continuous.is_free_between(&upright, &upright, 1).unwrap());
    // slower, it is at the arm at a step: both models see it
    let slow = crossing(TimeModel::Discrete, 6);
    assert!(!slow.is_free(&upright, 3).unwrap());
    assert!(slow.is_free(&upright, 0).unwrap());
    // leaning far over, the arm lets it pass
    assert!(slow.is_free(&[1.5, 0.0], 3).unwrap());
    // the world frozen at a step has the box where it is then
    assert!(!slow.frozen_at(3.0).unwrap().is_free(&upright, 0).unwrap());
    assert!(slow.frozen_at(0.0).unwrap().is_free(&upright, 0).unwrap());
    assert!(slow.frozen_at(f64::NAN).is_err() && slow.frozen_at(-1.0).is_err());
    // the shape's position is part of the obstacle tokens
    assert_eq!(slow.token_size(), 3);
    assert!((slow.obstacle_tokens(3)[0] - 0.0).abs() < 1e-6);
    assert!((slow.obstacle_tokens(0)[0] + 1.5).abs() < 1e-6);
}

fn finger_mesh() -> ShapeGeometry {
    ShapeGeometry::load_mesh(
        fixture("robots/franka_panda/meshes/collision/finger.obj"),
        [4.0, 4.0, 4.0],
        MeshMode::ConvexHull,
    )
    .unwrap()
}

#[test]
fn a_static_mesh_is_an_obstacle() {
    let w = WorldBuilder::new(planar())
        .ego_base(at(0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2))
        .shape(MovingShape::fixed(
            "mesh",
            finger_mesh(),
            at(0.0, 0.0, 0.6, 0.0),
        ))
        .horizon(4)
        .build()
        .unwrap();
    assert!(!w.is_free(&[0.0, 0.0], 0).unwrap());
    assert!(w.is_free(&[1.5, 0.0], 2).unwrap());
    // static: nothing per step, no tokens
    assert_eq!(w.token_size(), 0);
    assert_eq!(w.shapes().len(), 1);
    let missing = ShapeGeometry::load_mesh("no/such.stl", [1.0; 3], MeshMode::ConvexHull);
    assert!(matches!(missing, Err(RobotError::Io { .. })));
}

#[test]
fn certified_intervals_among_moving_shapes_are_free_at_100_substeps() {
    let arm = planar();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let kinds = [
        cube(0.12),
        ShapeGeometry::Sphere { radius: 0.15 },
        ShapeGeometry::Capsule {
            radius: 0.06,
            half_length: 0.2,
        },
        ShapeGeometry::Cylinder {
            radius: 0.08,
            half_length: 0.15,
        },
        finger_mesh(),
    ];
    let mut tally = common::Tally::default();
    for world in 0..40 {
        let mut b = WorldBuilder::new(arm.clone())
            .ego_base(at(0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2))
            .horizon(8)
            .time_model(TimeModel::Continuous);
        for k in 0..2 {
            let geometry = kinds[(world + k) % kinds.len()].clone();
            let mut pose = || {
                Isometry3::from_parts(
                    Translation3::new(
                        rng.random_range(-1.2..1.2),
                        rng.random_range(-0.3..0.3),
                        rng.random_range(0.2..1.6),
                    ),
                    UnitQuaternion::from_euler_angles(
                        rng.random_range(-1.5..1.5),
                        rng.random_range(-1.5..1.5),
                        rng.random_range(-1.5..1.5),
                    ),
                )
            };
            let frames = [(0, pose()), (3, pose()), (7, pose())];
            b = b.shape(MovingShape::through(format!("s{k}"), geometry, frames));
        }
        let w = b.build().unwrap();
        for _ in 0..15 {
            tally.add(common::interval_trial(&w, &mut rng));
        }
    }
    assert!(tally.free_at_ends > 150, "{tally:?}");
    assert!(tally.certified * 10 >= tally.free_at_ends * 7, "{tally:?}");
    assert!(
        tally.rejected > 0,
        "the shapes never cross the arm between steps"
    );
}

#[test]
fn bad_keyframes_are_refused() {
    let build = |m: MovingShape| WorldBuilder::new(planar()).shape(m).build();
    let msg = |m: MovingShape| build(m).unwrap_err().to_string();
    let none = MovingShape {
        name: "empty".into(),
        geometry: cube(0.1),
        keyframes: vec![],
    };
    assert!(msg(none).contains("no keyframe"));
    let back = MovingShape::through(
        "back",
        cube(0.1),
        [(3, Isometry3::identity()), (3, Isometry3::identity())],
    );
    assert!(msg(back).contains("does not follow"));
    let nan = MovingShape::fixed("nan", cube(0.1), at(f64::NAN, 0.0, 0.0, 0.0));
    assert!(msg(nan).contains("not finite"));
    let far = MovingShape::fixed("far", cube(0.1), at(1e4, 0.0, 0.0, 0.0));
    assert!(msg(far).contains("limit"));
    let flip = MovingShape::through(
        "flip",
        cube(0.1),
        [
            (0, at(0.0, 0.0, 2.0, 0.0)),
            (4, at(0.0, 0.0, 2.0, std::f64::consts::PI)),
        ],
    );
    assert!(msg(flip).contains("half turn"));
    let late = MovingShape::through(
        "late",
        cube(0.1),
        [(0, Isometry3::identity()), (20_000, at(1.0, 0.0, 0.0, 0.0))],
    );
    assert!(msg(late).contains("limit"));
}
