//! A third-party arm with a gripper, pybullet's Franka Panda: it loads as the whole tree with its
//! limits exactly as the URDF gives them, configurations outside them are refused, and the pose
//! of every link matches pybullet's at random configurations.

use dynaplan_robot::nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use dynaplan_robot::{RobotError, UrdfOptions, WorldBuilder, load_arm};
use dynaplan_scenario::fixtures::fixture;
use std::sync::Arc;

fn panda(options: &UrdfOptions) -> dynaplan_robot::Arm {
    load_arm(fixture("robots/franka_panda/panda.urdf"), options).unwrap()
}

#[test]
#[allow(clippy::approx_constant)] // -3.1416 is the URDF's own figure, not π
fn the_panda_loads_as_a_whole_tree_with_its_limits() {
    let arm = panda(&UrdfOptions::default());
    let chain = arm.chain();
    assert_eq!(chain.link_count(), 13);
    assert!(!chain.is_serial());
    // seven arm joints and the leading finger; the second finger mimics the first
    let names: Vec<&str> = chain.dofs().iter().map(|d| d.joint_name.as_str()).collect();
    assert_eq!(
        names,
        [
            "panda_joint1",
            "panda_joint2",
            "panda_joint3",
            "panda_joint4",
            "panda_joint5",
            "panda_joint6",
            "panda_joint7",
            "panda_finger_joint1"
        ]
    );
    let dofs = chain.dofs();
    // exactly as written: nothing cut to ±π
    assert_eq!((dofs[3].lower, dofs[3].upper), (-3.1416, 0.0));
    assert_eq!((dofs[5].lower, dofs[5].upper), (-0.0873, 3.8223));
    assert_eq!((dofs[7].lower, dofs[7].upper), (0.0, 0.04));
    // velocity limits loaded
    assert_eq!(dofs[0].max_velocity, Some(2.175));
    assert_eq!(dofs[6].max_velocity, Some(2.61));
    assert_eq!(dofs[7].max_velocity, Some(0.2));
    // every link with a collision element collides, both fingers included
    let with_shapes: Vec<&str> = chain
        .link_names()
        .iter()
        .zip(arm.link_shapes())
        .filter(|(_, s)| !s.is_empty())
        .map(|(n, _)| n.as_str())
        .collect();
    for link in [
        "panda_link0",
        "panda_hand",
        "panda_leftfinger",
        "panda_rightfinger",
    ] {
        assert!(with_shapes.contains(&link), "{link} has no shapes");
    }
    assert_eq!(with_shapes.len(), 11);
}

#[test]
fn configurations_outside_the_limits_are_refused() {
    let arm = Arc::new(panda(&UrdfOptions::default()));
    let mut q = vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0, 0.02];
    arm.chain().validate(&q).unwrap();
    q[3] = 2.5; // joint 4 lies in [−3.1416, 0]
    let err = arm.chain().validate(&q).unwrap_err();
    assert!(
        matches!(&err, RobotError::OutOfLimits { index: 3, joint, .. } if joint == "panda_joint4"),
        "{err}"
    );
    assert!(err.to_string().contains("panda_joint4"), "{err}");
    let world = WorldBuilder::new(arm.clone()).horizon(2).build().unwrap();
    assert!(world.is_free(&q, 0).is_err());
    assert!(world.validate(&q).is_err());
    // joint 6 up to 3.8223 is inside (it used to be cut to π)
    q[3] = -1.5;
    q[5] = 3.8;
    assert!(world.is_free(&q, 0).is_ok());
    // the finger's travel is metres
    q[7] = 0.05;
    assert!(world.validate(&q).is_err());
}

#[test]
fn a_chosen_subset_plans_and_the_rest_is_held() {
    let options = UrdfOptions {
        planning_joints: Some((1..=7).map(|i| format!("panda_joint{i}")).collect()),
        ..Default::default()
    };
    let arm = panda(&options);
    assert_eq!(arm.dof(), 7);
    // the fingers are held at the value in their limits nearest zero
    let poses = arm
        .forward_kinematics(
            &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
            &Isometry3::identity(),
        )
        .unwrap();
    let hand = arm.chain().link_index("panda_hand").unwrap();
    let left = arm.chain().link_index("panda_leftfinger").unwrap();
    let gap = (poses[left].translation.vector - poses[hand].translation.vector).norm();
    assert!((gap - 0.0584).abs() < 1e-9, "{gap}");
    let bad = UrdfOptions {
        planning_joints: Some(vec!["panda_finger_joint2".into()]),
        ..Default::default()
    };
    let err = load_arm(fixture("robots/franka_panda/panda.urdf"), &bad).unwrap_err();
    assert!(err.to_string().contains("mimic"), "{err}");
}

#[test]
fn every_link_pose_matches_pybullet() {
    #[derive(serde::Deserialize)]
    struct Reference {
        joints: Vec<String>,
        configurations: Vec<Vec<f64>>,
        links: std::collections::BTreeMap<String, Vec<[f64; 7]>>,
    }
    let text = std::fs::read_to_string(fixture("robots/franka_panda/pybullet_fk.json")).unwrap();
    let reference: Reference = serde_json::from_str(&text).unwrap();
    let arm = panda(&UrdfOptions::default());
    let chain = arm.chain();
    // our configuration: pybullet's values of our degrees of freedom (the mimic finger is set
    // equal to its leader there)
    let columns: Vec<usize> = chain
        .dofs()
        .iter()
        .map(|d| {
            reference
                .joints
                .iter()
                .position(|n| *n == d.joint_name)
                .unwrap()
        })
        .collect();
    assert_eq!(reference.links.len(), chain.link_count());
    let mut compared = 0;
    for (c, values) in reference.configurations.iter().enumerate() {
        let q: Vec<f64> = columns.iter().map(|&i| values[i]).collect();
        let poses = arm.forward_kinematics(&q, &Isometry3::identity()).unwrap();
        for (name, expected) in &reference.links {
            let link = chain.link_index(name).unwrap();
            let e = expected[c];
            let want = Isometry3::from_parts(
                Translation3::new(e[0], e[1], e[2]),
                UnitQuaternion::from_quaternion(Quaternion::new(e[6], e[3], e[4], e[5])),
            );
            let got = poses[link];
            let dp = (got.translation.vector - want.translation.vector).norm();
            let dr = got.rotation.angle_to(&want.rotation);
            assert!(
                dp < 1e-6 && dr < 1e-6,
                "{name} at configuration {c}: {dp} m, {dr} rad"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 40 * 13);
}
