//! Forward kinematics against hand-computed poses, and its invariants.

use std::f64::consts::FRAC_PI_2;

use dynaplan_robot::{Arm, UrdfOptions, load_arm};
use dynaplan_scenario::fixtures::fixture;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn planar() -> Arm {
    load_arm(
        fixture("robots/planar_2dof/planar_2dof.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap()
}

fn iiwa() -> Arm {
    load_arm(
        fixture("robots/iiwa_description/urdf/iiwa7.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap()
}

fn origins(arm: &Arm, q: &[f64], base: &Isometry3<f64>) -> Vec<Vector3<f64>> {
    arm.forward_kinematics(q, base)
        .unwrap()
        .iter()
        .map(|p| p.translation.vector)
        .collect()
}

fn assert_close(a: &Vector3<f64>, b: [f64; 3]) {
    assert!((a - Vector3::from(b)).norm() < 1e-9, "{a:?} != {b:?}");
}

#[test]
fn planar_arm_hand_computed() {
    let arm = planar();
    let id = Isometry3::identity();
    let o = origins(&arm, &[0.0, 0.0], &id);
    assert_close(&o[1], [0.0, 0.0, 0.2]);
    assert_close(&o[2], [0.0, 0.0, 0.95]);
    assert_close(&o[3], [0.0, 0.0, 1.7]);
    // a positive turn about x tips +z towards −y
    let o = origins(&arm, &[FRAC_PI_2, 0.0], &id);
    assert_close(&o[2], [0.0, -0.75, 0.2]);
    assert_close(&o[3], [0.0, -1.5, 0.2]);
    let o = origins(&arm, &[0.0, FRAC_PI_2], &id);
    assert_close(&o[3], [0.0, -0.75, 0.95]);
}

#[test]
fn iiwa_hand_computed() {
    let arm = iiwa();
    let id = Isometry3::identity();
    let o = origins(&arm, &[0.0; 7], &id);
    let z = [0.0, 0.1575, 0.36, 0.5645, 0.78, 0.9645, 1.18, 1.261];
    for (p, z) in o.iter().zip(z) {
        assert_close(p, [0.0, 0.0, z]);
    }
    // joint 2 at +90° lays the rest of the arm along +x
    let o = origins(&arm, &[0.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0], &id);
    assert_close(&o[3], [0.2045, 0.0, 0.36]);
    assert_close(&o[7], [0.901, 0.0, 0.36]);
    // joint 1 at +90° then joint 2 at +90°: along +y
    let o = origins(&arm, &[FRAC_PI_2, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0], &id);
    assert_close(&o[4], [0.0, 0.42, 0.36]);
}

#[test]
fn base_pose_is_applied_first() {
    let arm = iiwa();
    let base = Isometry3::from_parts(
        Translation3::new(0.5, -0.2, 0.1),
        UnitQuaternion::from_euler_angles(0.1, 0.2, 1.0),
    );
    let q = [0.3, -0.5, 0.2, 1.0, -0.4, 0.6, 0.1];
    let at_base = arm.forward_kinematics(&q, &base).unwrap();
    let at_id = arm.forward_kinematics(&q, &Isometry3::identity()).unwrap();
    for (a, b) in at_base.iter().zip(&at_id) {
        let expected = base * b;
        assert!((a.translation.vector - expected.translation.vector).norm() < 1e-12);
        assert!(a.rotation.angle_to(&expected.rotation) < 1e-12);
    }
}

#[test]
fn into_buffer_matches_allocating_version() {
    let arm = iiwa();
    let q = [0.3, -0.5, 0.2, 1.0, -0.4, 0.6, 0.1];
    let mut buf = vec![Isometry3::identity(); arm.chain().link_count()];
    arm.chain()
        .forward_kinematics_into(&q, &Isometry3::identity(), &mut buf)
        .unwrap();
    assert_eq!(
        buf,
        arm.forward_kinematics(&q, &Isometry3::identity()).unwrap()
    );
    let mut short = vec![Isometry3::identity(); 2];
    assert!(
        arm.chain()
            .forward_kinematics_into(&q, &Isometry3::identity(), &mut short)
            .is_err()
    );
}

fn within_limits(arm: &Arm) -> impl Strategy<Value = Vec<f64>> + use<> {
    let ranges: Vec<_> = arm
        .chain()
        .dofs()
        .iter()
        .map(|d| d.lower..=d.upper)
        .collect();
    ranges
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn fk_keeps_link_lengths(q in within_limits(&iiwa()), p in within_limits(&planar())) {
        for (arm, q) in [(iiwa(), q), (planar(), p)] {
            let zero = vec![0.0; arm.dof()];
            let a = origins(&arm, &q, &Isometry3::identity());
            let b = origins(&arm, &zero, &Isometry3::identity());
            for i in 1..a.len() {
                let la = (a[i] - a[i - 1]).norm();
                let lb = (b[i] - b[i - 1]).norm();
                prop_assert!((la - lb).abs() < 1e-9, "link {i}: {la} vs {lb}");
            }
        }
    }

    #[test]
    fn fk_rotations_stay_orthonormal(q in within_limits(&iiwa())) {
        for pose in iiwa().forward_kinematics(&q, &Isometry3::identity()).unwrap() {
            let m = pose.rotation.to_rotation_matrix().into_inner();
            prop_assert!((m.transpose() * m - nalgebra::Matrix3::identity()).norm() < 1e-9);
        }
    }
}
