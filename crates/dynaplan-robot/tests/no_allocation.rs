//! The hot queries allocate nothing once warm: a collision check of a branching robot with
//! self-collision on (its link frames and shape boxes live in buffers reused per thread), and
//! a check among moving shapes. A counting allocator, counting only this test's thread.

use std::sync::Arc;

use dynaplan_testkit::{CountingAllocator, allocations_of};

use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::nalgebra::{Isometry3, Vector3};
use dynaplan_robot::{
    AllowedCollisions, MovingShape, ObstacleArm, ShapeGeometry, UrdfOptions, WorldBuilder, load_arm,
};
use dynaplan_scenario::fixtures::fixture;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn checks_of_a_branching_robot_with_self_collision_allocate_nothing() {
    let arm = Arc::new(
        load_arm(
            fixture("robots/franka_panda/panda.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    );
    let srdf = AllowedCollisions::load_srdf(fixture("robots/franka_panda/panda.srdf")).unwrap();
    let a = [-1.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.7, 0.02];
    let b = [1.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.7, 0.02];
    let world = WorldBuilder::new(arm.clone())
        .allowed_collisions(srdf)
        .obstacle(ObstacleArm {
            arm,
            base: Isometry3::translation(1.0, 0.0, 0.0),
            trajectory: straight_line(&a, &b, 20),
        })
        .shape(MovingShape::through(
            "box",
            ShapeGeometry::Box {
                half_extents: Vector3::repeat(0.1),
            },
            [
                (0, Isometry3::translation(0.5, -0.8, 0.4)),
                (19, Isometry3::translation(0.5, 0.8, 0.4)),
            ],
        ))
        .horizon(20)
        .build()
        .unwrap();
    let queries: Vec<([f64; 8], usize)> = (0..40)
        .map(|i| {
            let s = i as f64 / 40.0;
            (
                [
                    -1.5 + 3.0 * s,
                    0.5 - s,
                    0.2,
                    -2.0 + s,
                    0.3,
                    1.5 + s,
                    0.5,
                    0.03,
                ],
                i % 20,
            )
        })
        .collect();
    // warm: the per-thread buffers grow once
    let free = queries
        .iter()
        .filter(|(q, t)| world.is_free(q, *t).unwrap())
        .count();
    assert!(free > 0 && free < queries.len(), "{free}");
    let n = allocations_of(|| {
        for (q, t) in &queries {
            std::hint::black_box(world.is_free(q, *t).unwrap());
        }
    });
    assert_eq!(n, 0, "{n} allocations in {} checks", queries.len());
}
