//! The climbing support queries of convex hulls (`geometry::hull::ClimbingHull`, what GJK asks
//! of every iiwa and Panda link) against parry's own scan of every vertex, on the shipped
//! robots' hulls in many directions: the very same vertex, so that GJK and every answer built
//! on it are unchanged.

use dynaplan_robot::geometry::hull::ClimbingHull;
use dynaplan_robot::{ShapeGeometry, UrdfOptions, load_arm};
use dynaplan_scenario::fixtures::fixture;
use parry3d::math::Vector;
use parry3d::shape::SupportMap;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

#[test]
fn climbing_a_shipped_hull_finds_the_vertex_parrys_scan_finds() {
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let mut climbed = 0;
    for urdf in [
        "robots/kuka_iiwa/model.urdf",
        "robots/franka_panda/panda.urdf",
    ] {
        let arm = load_arm(fixture(urdf), &UrdfOptions::default()).unwrap();
        for shape in arm.link_shapes().iter().flatten() {
            let ShapeGeometry::Mesh { shape, .. } = &shape.geometry else {
                continue;
            };
            let Some(hull) = shape.as_convex_polyhedron() else {
                continue;
            };
            let Some(climb) = ClimbingHull::new(hull) else {
                continue;
            };
            climbed += 1;
            for i in 0..4000 {
                // random directions, and the axes and their sums where faces tie
                let dir = if i < 27 {
                    let c = |k: i32| (k - 1) as f32;
                    Vector::new(c(i % 3), c(i / 3 % 3), c(i / 9))
                } else {
                    Vector::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    )
                };
                assert_eq!(
                    climb.local_support_point(dir),
                    hull.local_support_point(dir),
                    "{urdf}: direction {dir:?}"
                );
            }
        }
    }
    assert!(climbed >= 10, "only {climbed} hulls large enough to climb");
}
