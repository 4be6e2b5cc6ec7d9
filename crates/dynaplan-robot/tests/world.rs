//! The world over time: the fast collision path against parry alone, clearance, motions,
//! counting, obstacle tokens, holding the last pose, and self-collision.

use std::sync::Arc;

use dynaplan_robot::cspace::distance;
use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::{
    Arm, Cuboid, ObstacleArm, RobotError, UrdfOptions, World, WorldBuilder, load_arm,
};
use dynaplan_scenario::fixtures::fixture;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use proptest::prelude::*;

fn arm(rel: &str) -> Arc<Arm> {
    Arc::new(load_arm(fixture(rel), &UrdfOptions::default()).unwrap())
}

const PLANAR: &str = "robots/planar_2dof/planar_2dof.urdf";
const IIWA: &str = "robots/iiwa_description/urdf/iiwa7.urdf";
const IIWA_MESH: &str = "robots/iiwa_description/urdf/iiwa7_mesh.urdf";

fn pose(x: f64, y: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

/// A 2arms-like world: the obstacle sweeps through the ego's plane.
fn planar_world() -> World {
    let a = arm(PLANAR);
    WorldBuilder::new(Arc::clone(&a))
        .ego_base(pose(0.0, 0.0, std::f64::consts::FRAC_PI_2))
        .obstacle(ObstacleArm {
            arm: a,
            base: pose(1.2, 0.6, 0.0),
            trajectory: straight_line(&[0.0, 0.0], &[1.9, 0.78], 40),
        })
        .build()
        .unwrap()
}

/// A kuka7-like world with cuboids; `ego` and obstacle from `urdf`.
fn kuka_world(urdf: &str) -> World {
    let a = arm(urdf);
    WorldBuilder::new(Arc::clone(&a))
        .obstacle(ObstacleArm {
            arm: a,
            base: pose(0.52, 0.1, std::f64::consts::PI),
            trajectory: straight_line(&[0.0; 7], &[0.3, 0.7, 0.0, 0.3, 0.0, 0.5, 0.0], 40),
        })
        .cuboid(Cuboid::axis_aligned([-0.4, 0.4, 0.3], [0.15, 0.15, 0.15]))
        .cuboid(Cuboid {
            center: [0.0, -0.5, 0.5],
            half_extents: [0.1, 0.15, 0.1],
            rpy: [0.3, 0.0, 0.5],
            clearance: 0.0,
        })
        .cuboid(Cuboid::axis_aligned([0.3, 0.3, 1.0], [0.1, 0.1, 0.1]))
        .cuboid(Cuboid::axis_aligned([-0.2, -0.3, 1.1], [0.2, 0.1, 0.1]))
        .build()
        .unwrap()
}

fn limits(world: &World) -> Vec<std::ops::RangeInclusive<f64>> {
    world
        .ego()
        .chain()
        .dofs()
        .iter()
        .map(|d| d.lower..=d.upper)
        .collect()
}

/// Deterministic property tests: a fixed seed, no failure files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Whether `q` is near contact: within 2 mm of an obstacle, or within 5e-3 rad of a
/// configuration where the fast answer flips. Only there may the two answers legitimately
/// differ: parry's GJK intersection tests err by up to ≈ 1 mm near contact (see
/// `regression_parry_capsule_box_intersection_tolerance`), our closed forms do not.
fn near_boundary(w: &World, q: &[f64], t: usize) -> bool {
    if w.clearance(q, t).unwrap() < 2e-3 {
        return true;
    }
    let here = w.is_free(q, t).unwrap();
    (0..q.len()).any(|i| {
        [-5e-3, 5e-3].iter().any(|d| {
            let mut p = q.to_vec();
            p[i] += d;
            w.is_free(&p, t).unwrap() != here
        })
    })
}

fn assert_matches_parry(w: &World, q: &[f64], t: usize) -> Result<(), TestCaseError> {
    let fast = w.is_free(q, t).unwrap();
    let reference = w.is_free_reference(q, t).unwrap();
    prop_assert!(
        fast == reference || near_boundary(w, q, t),
        "fast {} parry {}",
        fast,
        reference
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(std::env::var("STRESS").map_or(400, |_| 20000)))]

    #[test]
    fn fast_path_matches_parry_planar(q in limits(&planar_world()), t in 0usize..45) {
        assert_matches_parry(&planar_world(), &q, t)?;
    }

    #[test]
    fn fast_path_matches_parry_kuka(q in limits(&kuka_world(IIWA)), t in 0usize..45) {
        assert_matches_parry(&kuka_world(IIWA), &q, t)?;
    }

    #[test]
    fn fast_path_matches_parry_meshes(q in limits(&kuka_world(IIWA)), t in 0usize..45) {
        assert_matches_parry(&kuka_world(IIWA_MESH), &q, t)?;
    }

    /// With capsules and boxes every distance is exact: in collision ⇔ clearance zero.
    #[test]
    fn in_collision_iff_zero_clearance(q in limits(&kuka_world(IIWA)), t in 0usize..40) {
        let w = kuka_world(IIWA);
        let free = w.is_free(&q, t).unwrap();
        let clearance = w.clearance(&q, t).unwrap();
        prop_assume!(clearance == 0.0 || clearance > 1e-5);
        prop_assert_eq!(free, clearance > 0.0, "clearance {}", clearance);
    }

    #[test]
    fn arm_distance_is_symmetric(qa in limits(&kuka_world(IIWA)), qb in limits(&kuka_world(IIWA))) {
        let a = arm(IIWA);
        let (ba, bb) = (pose(0.0, 0.0, 0.0), pose(0.6, 0.1, 2.5));
        let d1 = a.distance_to_arm(&ba, &qa, &a, &bb, &qb).unwrap();
        let d2 = a.distance_to_arm(&bb, &qb, &a, &ba, &qa).unwrap();
        prop_assert!((d1 - d2).abs() < 1e-6, "{} vs {}", d1, d2);
    }

    /// The counters count exactly what the documentation says, operation by operation (poses up
    /// to the first collision; one fewer when it is found between two steps).
    #[test]
    fn counters_count_exactly(ops in proptest::collection::vec((0u8..4, 0usize..40, 0.0f64..3.0, 0.0f64..3.0), 1..30)) {
        let w = planar_world();
        let (mut cc, mut ec) = (0u64, 0u64);
        for (kind, t, a, b) in ops {
            let q = [a, b];
            match kind {
                0 => { w.is_free(&q, t).unwrap(); cc += 1; }
                1 => { w.clearance(&q, t).unwrap(); cc += 1; }
                2 => {
                    let m = w.check_motion(&q, &[b, a], t).unwrap();
                    ec += 1;
                    cc += poses_checked(&m, m.steps + 1);
                }
                _ => {
                    let m = w.check_wait(&q, t, t + 3).unwrap();
                    ec += 1;
                    cc += poses_checked(&m, 4);
                }
            }
            // invalid input counts nothing
            prop_assert!(w.is_free(&[a], t).is_err());
        }
        let c = w.counts();
        prop_assert_eq!((c.collision_checks, c.edge_checks), (cc, ec));
    }
}

/// Poses a motion check of `all` poses checked: up to its first collision, which, when found in
/// the interval before pose `k`, leaves pose `k` unchecked.
fn poses_checked(m: &dynaplan_robot::MotionCheck, all: usize) -> u64 {
    match m.collision {
        None => all as u64,
        Some(k) if m.in_interval => k as u64,
        Some(k) => k as u64 + 1,
    }
}

#[test]
fn counters_are_exact_across_threads_and_forks() {
    let w = planar_world();
    std::thread::scope(|s| {
        for i in 0..4 {
            let w = &w;
            s.spawn(move || {
                for k in 0..1000 {
                    let q = [(k % 100) as f64 * 0.03, i as f64 * 0.5];
                    w.is_free(&q, k % 40).unwrap();
                }
            });
        }
    });
    assert_eq!(w.counts().collision_checks, 4000);
    let forked = w.fork();
    forked.is_free(&[0.0, 0.0], 0).unwrap();
    assert_eq!(forked.counts().collision_checks, 1);
    assert_eq!(w.counts().collision_checks, 4000);
    let clone = w.clone();
    clone.check_motion(&[0.0, 0.0], &[0.0, 0.0], 0).unwrap();
    assert_eq!(w.counts().edge_checks, 1, "clones share counters");
    assert_eq!(w.counters().reset().collision_checks, 4001);
    assert_eq!(w.counts().collision_checks, 0);
}

#[test]
fn motion_duration_and_first_collision() {
    let w = planar_world();
    assert_eq!(w.steps_for_distance(39.0 / 19.0), 39);
    assert_eq!(w.steps_for_distance(39.0 / 19.0 + 1e-6), 40);
    assert_eq!(w.steps_for_distance(0.0), 0);
    let a = [0.2, 0.2];
    let b = [1.4, 0.8];
    let steps = w.steps_for_distance(distance(&a, &b));
    assert_eq!(w.motion_steps(&a, &b).unwrap(), steps);
    // the motion stops at its first colliding pose, which is the first colliding interpolated
    // pose checked one by one
    let m = w.check_motion(&a, &b, 0).unwrap();
    let first = (0..=steps).find(|&k| {
        let s = k as f64 / steps as f64;
        let q = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
        !w.is_free(&q, k).unwrap()
    });
    assert_eq!(m.steps, steps);
    assert_eq!(m.collision, first);
    assert!(m.collision.is_some(), "the scene's swing collides");
    // the interior check skips both end poses: same first collision when it is inside, and
    // Δ − 1 checks for a free motion
    let inner = w.check_motion_interior(&a, &b, 0).unwrap();
    let first_inner = (1..steps).find(|&k| {
        let s = k as f64 / steps as f64;
        let q = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
        !w.is_free(&q, k).unwrap()
    });
    assert_eq!(inner.collision, first_inner);
    let (c, d) = ([0.1, 0.1], [0.3, 0.1]);
    let before = w.counts();
    let free = w.check_motion_interior(&c, &d, 30).unwrap();
    let n = w.steps_for_distance(distance(&c, &d));
    if free.is_free() {
        assert_eq!(w.counts().since(&before).collision_checks, n as u64 - 1);
    }
    assert_eq!(w.counts().since(&before).edge_checks, 1);
    // a wait is checked at every step of its interval
    let before = w.counts();
    let wait = w.check_wait(&[0.0, 0.0], 5, 9).unwrap();
    assert!(wait.is_free());
    assert_eq!(w.counts().since(&before).collision_checks, 5);
    // bad input
    assert!(matches!(
        w.check_motion(&a, &[f64::NAN, 0.0], 0),
        Err(RobotError::NonFinite { .. })
    ));
}

#[test]
fn obstacles_hold_their_last_pose() {
    let w = planar_world();
    assert_eq!(w.obstacle_tokens(39), w.obstacle_tokens(1000));
    assert_ne!(w.obstacle_tokens(0), w.obstacle_tokens(39));
    for q in [[1.0, 0.0], [0.6, 2.0], [0.3, 0.3], [1.2, 0.5]] {
        assert_eq!(w.is_free(&q, 39).unwrap(), w.is_free(&q, 500).unwrap());
    }
    assert_eq!(
        w.obstacle_configuration(0, 100).unwrap(),
        w.obstacle_configuration(0, 39).unwrap()
    );
}

#[test]
fn tokens_are_obstacle_link_origins() {
    let w = kuka_world(IIWA);
    assert_eq!(w.token_size(), 21);
    let o = &w.obstacles()[0];
    for t in [0usize, 17, 39] {
        let poses = o.arm.forward_kinematics(&o.trajectory[t], &o.base).unwrap();
        let expected: Vec<f32> = poses[1..]
            .iter()
            .flat_map(|p| {
                p.translation
                    .vector
                    .iter()
                    .map(|v| *v as f32)
                    .collect::<Vec<_>>()
            })
            .collect();
        let got = w.obstacle_tokens(t);
        assert_eq!(got.len(), expected.len());
        for (g, e) in got.iter().zip(&expected) {
            assert!((g - e).abs() < 1e-5, "{g} vs {e}");
        }
    }
}

#[test]
fn self_collision_is_optional_and_skips_adjacent_links() {
    let a = arm(PLANAR);
    let off = WorldBuilder::new(Arc::clone(&a)).build().unwrap();
    let on = WorldBuilder::new(a).self_collision(true).build().unwrap();
    assert!(!off.self_collision() && on.self_collision());
    // folded back: the tip ball lies on the first link
    let folded = [0.5, 3.1];
    assert!(off.is_free(&folded, 0).unwrap());
    assert!(!on.is_free(&folded, 0).unwrap());
    // straight: adjacent links touch at their joints but are not checked
    assert!(on.is_free(&[0.0, 0.0], 0).unwrap());
    assert!(on.is_free(&[1.0, 1.0], 0).unwrap());
}

#[test]
fn invalid_worlds_are_typed_errors() {
    let a = arm(PLANAR);
    let bad_speed = WorldBuilder::new(Arc::clone(&a)).speed(0.0).build();
    assert!(matches!(bad_speed, Err(RobotError::Spec { .. })));
    let empty = WorldBuilder::new(Arc::clone(&a))
        .obstacle(ObstacleArm {
            arm: Arc::clone(&a),
            base: pose(1.0, 1.0, 0.0),
            trajectory: vec![],
        })
        .build();
    assert!(matches!(empty, Err(RobotError::Spec { .. })));
    let wrong_dim = WorldBuilder::new(Arc::clone(&a))
        .obstacle(ObstacleArm {
            arm: Arc::clone(&a),
            base: pose(1.0, 1.0, 0.0),
            trajectory: vec![vec![0.0; 3]],
        })
        .build();
    assert!(matches!(wrong_dim, Err(RobotError::Spec { .. })));
    let bad_box = WorldBuilder::new(a)
        .cuboid(Cuboid::axis_aligned([0.0; 3], [0.1, -0.1, 0.1]))
        .build();
    assert!(matches!(bad_box, Err(RobotError::Spec { .. })));
}

/// The property tests above are only as good as their mix of outcomes: make sure random
/// configurations both collide and don't, in every test world.
#[test]
fn random_queries_cover_both_outcomes() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for w in [planar_world(), kuka_world(IIWA), kuka_world(IIWA_MESH)] {
        let dofs = w.ego().chain().dofs().to_vec();
        let mut colliding = 0;
        for _ in 0..400 {
            let q: Vec<f64> = dofs
                .iter()
                .map(|d| rng.random_range(d.lower..=d.upper))
                .collect();
            colliding += usize::from(!w.is_free(&q, rng.random_range(0..40)).unwrap());
        }
        assert!((8..392).contains(&colliding), "{colliding} of 400 collide");
    }
}

#[test]
fn the_papers_unit_counts_one_plus_half_radians_per_motion() {
    use dynaplan_robot::world::paper_check_units;
    assert_eq!(paper_check_units(0.0), 1);
    assert_eq!(paper_check_units(0.49), 1);
    assert_eq!(paper_check_units(0.5), 2);
    assert_eq!(paper_check_units(39.0 / 19.0), 5); // 2.05 rad
    let w = kuka_world(IIWA);
    let before = w.counts();
    let (a, b) = ([0.0; 7], [0.6, 0.6, 0.0, 0.6, 0.0, 0.0, 0.0]); // 1.04 rad: 3 units
    w.check_motion(&a, &b, 0).unwrap();
    w.check_motion_interior(&a, &b, 3).unwrap();
    w.check_wait(&a, 2, 6).unwrap(); // a wait: 1 unit
    let c = w.counts().since(&before);
    assert_eq!((c.edge_checks, c.paper_checks), (3, 3 + 3 + 1));
    // rejected input counts nothing
    assert!(w.check_motion(&a, &[0.0; 3], 0).is_err());
    assert_eq!(w.counts().since(&before).paper_checks, 7);
}

#[test]
fn sizes_and_extents_beyond_the_limits_are_refused_before_allocating() {
    let a = arm(PLANAR);
    let base = |b: WorldBuilder| b.ego_base(pose(0.0, 0.0, 0.0));
    let err = |w: Result<World, RobotError>| w.unwrap_err().to_string();
    let long = err(base(WorldBuilder::new(Arc::clone(&a)))
        .horizon(1_000_000_000_000)
        .build());
    assert!(long.contains("limit of 10000 steps"), "{long}");
    // a cuboid around the ego larger than f32 can hold is refused, not reported free
    let huge = err(base(WorldBuilder::new(Arc::clone(&a)))
        .cuboid(Cuboid::axis_aligned([0.0; 3], [1e39; 3]))
        .build());
    assert!(huge.contains("within 100 m"), "{huge}");
    // arms 1e20 m apart are refused, not reported in collision
    let far = err(base(WorldBuilder::new(Arc::clone(&a)))
        .obstacle(ObstacleArm {
            arm: Arc::clone(&a),
            base: pose(1e20, 0.0, 0.0),
            trajectory: vec![vec![0.0, 0.0]],
        })
        .build());
    assert!(far.contains("beyond the limit of 100 m"), "{far}");
    let steps = err(base(WorldBuilder::new(Arc::clone(&a)))
        .obstacle(ObstacleArm {
            arm: Arc::clone(&a),
            base: pose(1.0, 0.0, 0.0),
            trajectory: vec![vec![0.0, 0.0]; 10_001],
        })
        .build());
    assert!(steps.contains("more than the limit of 10000"), "{steps}");
    // a motion that would take more steps than the limit is an error, not a hang
    let slow = base(WorldBuilder::new(Arc::clone(&a)))
        .speed(1e-300)
        .build()
        .unwrap();
    let motion = slow.check_motion(&[0.0, 0.0], &[1.0, 0.0], 0).unwrap_err();
    assert!(
        motion.to_string().contains("limit of 10000 steps"),
        "{motion}"
    );
}
