//! Inverse kinematics: forward-kinematics round trips on the shipped arms, limits, unreachable
//! targets.

use std::collections::BTreeMap;

use dynaplan_robot::{
    Arm, IkConfig, RobotError, UrdfOptions, inverse_kinematics, load_arm, solve_position,
};
use dynaplan_scenario::fixtures::fixture;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn arm(path: &str, frozen: &[&str]) -> Arm {
    let options = UrdfOptions {
        frozen: frozen
            .iter()
            .map(|j| (j.to_string(), 0.0))
            .collect::<BTreeMap<_, _>>(),
        ..UrdfOptions::default()
    };
    load_arm(fixture(path), &options).unwrap()
}

fn iiwa() -> Arm {
    arm("robots/kuka_iiwa/model_capsules.urdf", &[])
}

fn within_limits(arm: &Arm, q: &[f64]) -> bool {
    arm.chain()
        .dofs()
        .iter()
        .zip(q)
        .all(|(d, v)| d.lower - 1e-12 <= *v && *v <= d.upper + 1e-12)
}

fn random_q(arm: &Arm, rng: &mut ChaCha8Rng) -> Vec<f64> {
    arm.chain()
        .dofs()
        .iter()
        .map(|d| rng.random_range(d.lower..d.upper))
        .collect()
}

/// Targets reached by FK from random configurations are reached again by IK from other random
/// seeds, within the limits.
fn round_trips(arm: &Arm, base: &Isometry3<f64>, link: usize, cases: usize, min_success: f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut reached = 0;
    for _ in 0..cases {
        let q = random_q(arm, &mut rng);
        let target = Point3::from(
            arm.forward_kinematics(&q, base).unwrap()[link]
                .translation
                .vector,
        );
        let seed = random_q(arm, &mut rng);
        let s = solve_position(
            arm.chain(),
            base,
            link,
            &target,
            &seed,
            &IkConfig::default(),
        )
        .unwrap();
        assert!(within_limits(arm, &s.q), "{:?} leaves the limits", s.q);
        let got = Point3::from(
            arm.forward_kinematics(&s.q, base).unwrap()[link]
                .translation
                .vector,
        );
        assert!(
            ((got - target).norm() - s.error).abs() < 1e-9,
            "reported error is wrong"
        );
        if s.converged {
            assert!((got - target).norm() <= 1e-4);
            reached += 1;
        }
    }
    let rate = reached as f64 / cases as f64;
    assert!(rate >= min_success, "reached {reached} of {cases} targets");
}

#[test]
fn iiwa_round_trips_from_random_seeds() {
    let a = iiwa();
    let link = a.chain().link_index("lbr_iiwa_link_7").unwrap();
    let base = Isometry3::from_parts(
        Translation3::new(0.5, 0.2, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.7),
    );
    round_trips(&a, &base, link, 200, 0.95);
}

#[test]
fn frozen_iiwa_round_trips() {
    // kuka4: joints 5-7 frozen; the wrist position depends on joints 1-4 only
    let a = arm(
        "robots/kuka_iiwa/model_capsules.urdf",
        &["lbr_iiwa_joint_5", "lbr_iiwa_joint_6", "lbr_iiwa_joint_7"],
    );
    assert_eq!(a.dof(), 4);
    round_trips(&a, &Isometry3::identity(), 7, 100, 0.9);
}

#[test]
fn planar_arm_round_trips() {
    let a = arm("robots/planar_2dof/planar_2dof.urdf", &[]);
    let tip = a.chain().link_count() - 1;
    round_trips(&a, &Isometry3::identity(), tip, 100, 0.9);
}

#[test]
fn iiwa_target_out_of_reach_is_unreachable() {
    let a = iiwa();
    let target = Point3::new(0.0, 0.0, 2.5); // the stretched iiwa reaches 1.31 m
    let err = inverse_kinematics(
        a.chain(),
        &Isometry3::identity(),
        7,
        &target,
        &[0.1; 7],
        &IkConfig::default(),
    )
    .unwrap_err();
    match err {
        RobotError::Unreachable { error, .. } => assert!(error > 1.0, "{error}"),
        other => panic!("{other}"),
    }
}

#[test]
fn limits_can_be_ignored() {
    // the planar arm's joints are limited to [0, 3.14]: a target at the mirror image needs
    // negative angles
    let a = arm("robots/planar_2dof/planar_2dof.urdf", &[]);
    let tip = a.chain().link_count() - 1;
    let q = [-1.0, -0.5];
    let target = Point3::from(
        a.chain()
            .forward_kinematics(&q, &Isometry3::identity())
            .unwrap()[tip]
            .translation
            .vector,
    );
    let limited = solve_position(
        a.chain(),
        &Isometry3::identity(),
        tip,
        &target,
        &[0.5, 0.5],
        &IkConfig::default(),
    )
    .unwrap();
    assert!(!limited.converged);
    assert!(within_limits(&a, &limited.q));
    let free = solve_position(
        a.chain(),
        &Isometry3::identity(),
        tip,
        &target,
        &[-0.5, -0.5],
        &IkConfig {
            respect_limits: false,
            ..IkConfig::default()
        },
    )
    .unwrap();
    assert!(free.converged, "{free:?}");
}

#[test]
fn pybullet_method_reproduces_pybullet() {
    // pybullet 3.2.7's calculateInverseKinematics(kuka_iiwa/model.urdf, 6, target) with its
    // defaults, from the joint states given (measured; benches/pybullet_check.py re-measures)
    let a = arm("robots/kuka_iiwa/model.urdf", &[]);
    let cases: [([f64; 3], [f64; 7], [f64; 7]); 2] = [
        (
            [0.3, 0.2, 0.5],
            [0.0; 7],
            [
                0.438587695,
                0.111947539,
                0.15976157,
                -2.039706729,
                0.004913208,
                0.455021829,
                0.0,
            ],
        ),
        (
            [0.4, -0.3, -1.0],
            [0.2, 0.5, -0.3, 1.0, 0.1, -0.2, 0.3],
            [
                -0.50412865,
                2.730415425,
                -0.399279236,
                6.09744219,
                0.14541403,
                -0.370759505,
                0.3,
            ],
        ),
    ];
    for (target, seed, expected) in cases {
        let s = solve_position(
            a.chain(),
            &Isometry3::identity(),
            7,
            &Point3::from(target),
            &seed,
            &dynaplan_robot::IkMethod::pybullet(),
        )
        .unwrap();
        for (got, want) in s.q.iter().zip(expected) {
            assert!((got - want).abs() < 1e-6, "{:?} != {expected:?}", s.q);
        }
        // 20 steps stop short of the first target (6.3 cm away), as pybullet's do
        assert_eq!(s.iterations, 20);
        assert!(!s.converged);
    }
}
