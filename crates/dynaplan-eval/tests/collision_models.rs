//! The fitted capsules of the iiwa presets' fast variants against the convex hulls of
//! pybullet's kuka_iiwa meshes (the authors' collision model, which the presets collide): the
//! bar is 97% agreement on arm–arm placements.

use dynaplan_eval::agreement::model_agreement;
use dynaplan_robot::{UrdfOptions, load_arm};
use dynaplan_scenario::{ArmLibrary, Environment, fixtures::fixture};

/// The loader options of the iiwa presets: revolute joints over [−2π, 2π] (pybullet does not
/// enforce the URDF's limits, and the presets' configurations leave them).
fn as_in_the_presets() -> UrdfOptions {
    UrdfOptions {
        ignore_limits: true,
        ..UrdfOptions::default()
    }
}

#[test]
fn fitted_capsules_agree_with_pybullet_hulls() {
    let lib = ArmLibrary::new();
    let env = Environment::load("kuka7-capsules", &lib).unwrap();
    let hulls = load_arm(fixture("robots/kuka_iiwa/model.urdf"), &as_in_the_presets()).unwrap();
    // the fast variant's arm is the fitted-capsule model, the preset's pybullet's meshes
    assert!(env.ego().source().unwrap().ends_with("model_capsules.urdf"));
    let faithful = Environment::load("kuka7", &lib).unwrap();
    assert!(
        faithful
            .ego()
            .source()
            .unwrap()
            .ends_with("kuka_iiwa/model.urdf")
    );
    let a = model_agreement(&env, env.ego(), &hulls, 3000, 11).unwrap();
    assert_eq!(a.placements, 3000);
    // both kinds of answer occur, so the rate means something
    assert!(a.both_collide > 300 && a.both_free > 300, "{a:?}");
    assert!(a.rate() >= 0.97, "{a:?}");
}

#[test]
fn the_earlier_capsules_fall_short() {
    // the capsules of iiwa_description are thinner than the real links: the reason the presets
    // moved to fitted ones
    let env = Environment::load("kuka7", &ArmLibrary::new()).unwrap();
    let hulls = load_arm(fixture("robots/kuka_iiwa/model.urdf"), &as_in_the_presets()).unwrap();
    let old = load_arm(
        fixture("robots/iiwa_description/urdf/iiwa7.urdf"),
        &as_in_the_presets(),
    )
    .unwrap();
    let a = model_agreement(&env, &old, &hulls, 3000, 11).unwrap();
    assert!(a.rate() < 0.97 && a.only_b > a.only_a, "{a:?}");
}

#[test]
fn models_of_other_arms_are_rejected() {
    let env = Environment::load("kuka7", &ArmLibrary::new()).unwrap();
    let planar = load_arm(
        fixture("robots/planar_2dof/planar_2dof.urdf"),
        &as_in_the_presets(),
    )
    .unwrap();
    assert!(model_agreement(&env, &planar, &planar, 10, 1).is_err());
}
