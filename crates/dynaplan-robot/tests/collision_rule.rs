//! Collision rules: pairs of static shapes left untested (pybullet's contact test never pairs
//! two static bodies), a contact distance, and presets refusing arms without the geometry they
//! ask for.

use std::sync::Arc;

use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::{
    Arm, CollisionRule, Cuboid, ObstacleArm, RequiredGeometry, TimeModel, UrdfOptions,
    WorldBuilder, load_arm,
};
use dynaplan_scenario::{ArmLibrary, EnvPreset, Environment, fixtures::fixture};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn arm(rel: &str) -> Arc<Arm> {
    Arc::new(load_arm(fixture(rel), &UrdfOptions::default()).unwrap())
}

const CAPSULES: &str = "robots/kuka_iiwa/model_capsules.urdf";
const HULLS: &str = "robots/kuka_iiwa/model.urdf";

/// A cuboid through the iiwa's base link (link 0 spans about 0–0.16 m up), clear of link 2 and
/// above when the arm stands upright.
fn through_the_base() -> Cuboid {
    Cuboid::axis_aligned([0.0, 0.0, 0.05], [0.2, 0.2, 0.04])
}

#[test]
fn a_cuboid_through_the_base_is_no_collision_when_static_pairs_are_ignored() {
    for urdf in [CAPSULES, HULLS] {
        let a = arm(urdf);
        for model in [TimeModel::Discrete, TimeModel::Continuous] {
            let world = |ignore| {
                WorldBuilder::new(Arc::clone(&a))
                    .cuboid(through_the_base())
                    .time_model(model)
                    .horizon(2)
                    .ignore_static_pairs(ignore)
                    .build()
                    .unwrap()
            };
            let (every, ignoring) = (world(false), world(true));
            let upright = [0.0; 7];
            let bent = [0.0, 1.0, 0.0, -1.0, 0.0, 0.5, 0.0];
            for q in [upright, bent] {
                // every pair tested: the base touches the cuboid in every configuration
                assert!(!every.is_free(&q, 0).unwrap(), "{urdf}");
                assert!(!every.is_free_reference(&q, 0).unwrap(), "{urdf}");
                assert_eq!(every.clearance(&q, 0).unwrap(), 0.0, "{urdf}");
                // the base and the cuboid never move: their pair is not tested
                assert!(ignoring.is_free(&q, 0).unwrap(), "{urdf} {model:?}");
                assert!(ignoring.is_free_reference(&q, 0).unwrap(), "{urdf}");
                assert!(ignoring.clearance(&q, 0).unwrap() > 0.0, "{urdf}");
                assert!(ignoring.is_free_between(&upright, &q, 0).unwrap(), "{urdf}");
            }
            // a moving link still collides with the cuboid: folded down onto it
            let down = [0.0, 2.0, 0.0, -2.0, 0.0, 0.0, 0.0];
            assert!(!ignoring.is_free(&down, 0).unwrap(), "{urdf} {model:?}");
            assert!(!ignoring.is_free_reference(&down, 0).unwrap(), "{urdf}");
        }
    }
}

#[test]
fn two_bases_are_a_static_pair_but_an_arm_sweeping_into_a_base_is_not() {
    let a = arm(CAPSULES);
    // the obstacle 0.2 m away: the two bases overlap, no other links do; it moves its arm from
    // upright to folded over the ego at step 1
    let world = |ignore| {
        WorldBuilder::new(Arc::clone(&a))
            .obstacle(ObstacleArm {
                arm: Arc::clone(&a),
                base: Isometry3::from_parts(
                    Translation3::new(0.2, 0.0, 0.0),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI),
                ),
                trajectory: straight_line(&[0.0; 7], &[0.0, 1.6, 0.0, 1.6, 0.0, 0.0, 0.0], 2),
            })
            .time_model(TimeModel::Discrete)
            .ignore_static_pairs(ignore)
            .build()
            .unwrap()
    };
    let (every, ignoring) = (world(false), world(true));
    // the ego leaning away: only the bases could touch
    let away = [0.0, -1.2, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(!every.is_free(&away, 0).unwrap());
    assert!(ignoring.is_free(&away, 0).unwrap());
    // upright, the ego's links 1 and up meet the obstacle's folded arm at step 1
    assert!(!ignoring.is_free(&[0.0; 7], 1).unwrap());
}

#[test]
fn a_preset_asking_for_hulls_refuses_an_arm_of_capsules_by_name() {
    let mut preset = EnvPreset::load(&fixture("envs/kuka7.toml")).unwrap();
    preset.collision = CollisionRule {
        geometry: RequiredGeometry::ConvexHulls,
        ..CollisionRule::pybullet()
    };
    preset.ego.arm.urdf = fixture(CAPSULES);
    let err = Environment::from_preset(preset.clone(), &ArmLibrary::new()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("convex-hulls")
            && msg.contains("capsule")
            && msg.contains("lbr_iiwa_link_0")
            && msg.contains("model_capsules.urdf")
            && msg.contains("ego"),
        "{msg}"
    );
    // the fitted capsules are primitives; pybullet's meshes are not
    preset.collision.geometry = RequiredGeometry::Primitives;
    for o in &mut preset.obstacles {
        o.arm.urdf = fixture(CAPSULES);
    }
    Environment::from_preset(preset.clone(), &ArmLibrary::new()).unwrap();
    preset.obstacles[0].arm.urdf = fixture(HULLS);
    let msg = Environment::from_preset(preset, &ArmLibrary::new())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("obstacle 0") && msg.contains("convex-hull"),
        "{msg}"
    );
}

#[test]
fn a_contact_distance_counts_near_misses_as_contact() {
    let a = arm(CAPSULES);
    let free = [0.0; 7];
    let world = |contact_distance: f64| {
        // a cuboid just beside the upright arm
        let clear = WorldBuilder::new(Arc::clone(&a))
            .cuboid(Cuboid::axis_aligned([0.0, 0.0, 2.0], [0.1, 0.1, 0.1]))
            .build()
            .unwrap()
            .clearance(&free, 0)
            .unwrap();
        let rule = CollisionRule {
            contact_distance,
            ..CollisionRule::default()
        };
        // move the cuboid so that it is 3 mm from the arm
        let z = 2.0 - clear + 0.003;
        rule.apply(WorldBuilder::new(Arc::clone(&a)), 0.0)
            .cuboid(Cuboid::axis_aligned([0.0, 0.0, z], [0.1, 0.1, 0.1]))
            .build()
            .unwrap()
    };
    assert!(world(0.0).is_free(&free, 0).unwrap());
    assert!(!world(0.004).is_free(&free, 0).unwrap());
}
