//! The continuous-time model: intervals that the discrete model lets through are caught,
//! certified intervals are free under a fine independent check, clearance, counting.

mod common;

use std::sync::Arc;

use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::{
    Arm, Cuboid, ObstacleArm, TimeModel, UrdfOptions, World, WorldBuilder, load_arm,
};
use dynaplan_scenario::fixtures::fixture;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn iiwa() -> Arc<Arm> {
    let options = UrdfOptions {
        ignore_limits: true,
        ..UrdfOptions::default()
    };
    Arc::new(load_arm(fixture("robots/kuka_iiwa/model_capsules.urdf"), &options).unwrap())
}

fn planar() -> Arc<Arm> {
    Arc::new(
        load_arm(
            fixture("robots/planar_2dof/planar_2dof.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    )
}

fn pose(x: f64, y: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

/// An iiwa 0.5 m away, its arm held horizontal and swung about its vertical axis from one side
/// of the ego to the other in one step: through the upright ego between the steps.
fn swing(model: TimeModel) -> World {
    let a = iiwa();
    let side = |j1: f64| vec![j1, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0];
    WorldBuilder::new(a.clone())
        .obstacle(ObstacleArm {
            arm: a,
            base: pose(0.5, 0.0, std::f64::consts::PI),
            trajectory: vec![side(1.4), side(-1.4)],
        })
        .horizon(4)
        .time_model(model)
        .build()
        .unwrap()
}

#[test]
fn an_obstacle_swinging_through_the_ego_between_two_steps_is_caught() {
    let upright = [0.0; 7];
    let discrete = swing(TimeModel::Discrete);
    let continuous = swing(TimeModel::Continuous);
    for w in [&discrete, &continuous] {
        // free at both steps
        assert!(w.is_free(&upright, 0).unwrap());
        assert!(w.is_free(&upright, 1).unwrap());
    }
    // the discrete model lets the wait through; the continuous one does not
    assert!(discrete.check_wait(&upright, 0, 1).unwrap().is_free());
    assert!(discrete.is_free_between(&upright, &upright, 0).unwrap());
    let m = continuous.check_wait(&upright, 0, 1).unwrap();
    assert_eq!((m.collision, m.in_interval), (Some(1), true));
    assert!(!continuous.is_free_between(&upright, &upright, 0).unwrap());
    // after the swing nothing moves: the interval is free
    assert!(continuous.is_free_between(&upright, &upright, 1).unwrap());
}

#[test]
fn the_discrete_model_counts_no_interval_checks() {
    let upright = [0.0; 7];
    let discrete = swing(TimeModel::Discrete);
    discrete.check_wait(&upright, 0, 3).unwrap();
    assert_eq!(discrete.counts().interval_checks, 0);
    let continuous = swing(TimeModel::Continuous);
    let before = continuous.counts();
    continuous.is_free_between(&upright, &upright, 0).unwrap();
    let c = continuous.counts().since(&before);
    assert_eq!(c.interval_checks, 1);
    assert!(
        c.distance_queries >= 1,
        "the swing reaches the narrow phase"
    );
    // configurations are validated first
    assert!(continuous.is_free_between(&[0.0; 3], &upright, 0).is_err());
    assert!(
        continuous
            .is_free_between(&upright, &[f64::NAN; 7], 0)
            .is_err()
    );
}

fn random_world(arm: Arc<Arm>, base: Isometry3<f64>, rng: &mut ChaCha8Rng) -> World {
    let dof = arm.dof();
    let mut q = || -> Vec<f64> { (0..dof).map(|_| rng.random_range(0.0..3.1)).collect() };
    let (a, b) = (q(), q());
    WorldBuilder::new(arm.clone())
        .ego_base(if dof == 2 {
            pose(0.0, 0.0, std::f64::consts::FRAC_PI_2)
        } else {
            Isometry3::identity()
        })
        .obstacle(ObstacleArm {
            arm,
            base,
            // fast: 1.5 rad in 6 steps, a quarter radian per step
            trajectory: straight_line(&a, &b, 6),
        })
        .cuboid(Cuboid::axis_aligned([0.3, -0.4, 0.3], [0.1, 0.1, 0.2]))
        .horizon(8)
        .time_model(TimeModel::Continuous)
        .build()
        .unwrap()
}

/// Every interval the model certifies is free at 100 sub-steps; most free ones are certified.
fn certified_means_free(arm: Arc<Arm>, base: Isometry3<f64>, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut tally = common::Tally::default();
    for _ in 0..30 {
        let w = random_world(arm.clone(), base, &mut rng);
        for _ in 0..20 {
            tally.add(common::interval_trial(&w, &mut rng));
        }
    }
    assert!(tally.free_at_ends > 100, "{tally:?}");
    assert!(tally.certified * 10 >= tally.free_at_ends * 8, "{tally:?}");
}

#[test]
fn certified_iiwa_intervals_are_free_at_100_substeps() {
    certified_means_free(iiwa(), pose(0.52, 0.1, std::f64::consts::PI), 1);
}

#[test]
fn certified_planar_intervals_are_free_at_100_substeps() {
    certified_means_free(planar(), pose(1.2, 0.6, 0.0), 2);
}

#[test]
fn a_clearance_is_kept_at_the_steps_and_between() {
    let a = iiwa();
    let build = |clearance: f64| {
        WorldBuilder::new(a.clone())
            .cuboid(Cuboid::axis_aligned([0.5, 0.0, 0.5], [0.1, 0.1, 0.1]))
            .time_model(TimeModel::Continuous)
            .clearance(clearance)
            .build()
            .unwrap()
    };
    let upright = [0.0; 7];
    // the upright iiwa is ≈ 0.29 m from the cube
    let d = build(0.0).clearance(&upright, 0).unwrap();
    assert!(d > 0.25 && d < 0.35, "{d}");
    assert!(build(d - 0.02).is_free(&upright, 0).unwrap());
    assert!(!build(d + 0.02).is_free(&upright, 0).unwrap());
    // leaning towards the cube from upright: free between the steps only without a margin
    let lean = [0.0, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0];
    let closest = build(0.0).clearance(&lean, 0).unwrap();
    assert!(closest < d);
    assert!(
        build(closest - 0.02)
            .is_free_between(&upright, &lean, 0)
            .unwrap()
    );
    assert!(
        !build(closest + 0.02)
            .is_free_between(&upright, &lean, 0)
            .unwrap()
    );
    assert!(WorldBuilder::new(a).clearance(-1.0).build().is_err());
}

/// Regression (issue 36, replanning latency): the planners' interior check certified each
/// interval of a motion before the pose after it, so a motion into an obstacle paid for
/// certifying every interval up to the pose that collides, most of them close to the obstacle.
/// The interior check now places every interior pose first: its verdict is the time-ordered
/// one's (every interior pose free and every interval certified), a colliding pose is reported
/// as the first one, and such a rejection asks no interval at all.
#[test]
fn regression_an_interior_check_rejects_at_a_colliding_pose_before_certifying_intervals() {
    let arm = iiwa();
    let mut rng = ChaCha8Rng::seed_from_u64(36);
    let (mut at_pose, mut agreed) = (0, 0);
    for _ in 0..20 {
        let w = random_world(arm.clone(), pose(0.52, 0.1, std::f64::consts::PI), &mut rng);
        for _ in 0..20 {
            let mut q = || -> Vec<f64> { (0..7).map(|_| rng.random_range(0.0..3.1)).collect() };
            let (a, b) = (q(), q());
            let t0 = rng.random_range(0..4);
            let steps = w.motion_steps(&a, &b).unwrap();
            let at = |k: usize| -> Vec<f64> {
                let s = k as f64 / steps as f64;
                a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect()
            };
            // the verdict asked in time order, pose by pose and interval by interval
            let first_pose = (1..steps).find(|&k| !w.is_free(&at(k), t0 + k).unwrap());
            let intervals_free =
                (1..=steps).all(|k| w.is_free_between(&at(k - 1), &at(k), t0 + k - 1).unwrap());
            let before = w.counts();
            let m = w.check_motion_interior(&a, &b, t0).unwrap();
            let asked = w.counts().since(&before);
            assert_eq!(m.steps, steps);
            assert_eq!(
                m.is_free(),
                first_pose.is_none() && intervals_free,
                "{a:?} → {b:?} at {t0}"
            );
            agreed += 1;
            if let Some(k) = first_pose {
                at_pose += 1;
                assert_eq!((m.collision, m.in_interval), (Some(k), false));
                assert_eq!(
                    asked.interval_checks, 0,
                    "intervals asked before a colliding pose"
                );
            }
        }
    }
    assert!(
        at_pose >= 10,
        "only {at_pose} of {agreed} motions collide at a pose"
    );
}
