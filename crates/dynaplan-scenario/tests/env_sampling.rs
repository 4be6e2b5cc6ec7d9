//! An environment preset's draws: obstacle bases and cuboids follow the reference's laws and the
//! seed, and a preset file of one's own needs no Rust.

use dynaplan_robot::nalgebra;
use dynaplan_scenario::{
    ArmLibrary, Environment, env_sampling, fixtures::fixture, preset::preset_path,
};
use rand::SeedableRng;
use rand::rngs::StdRng;

#[test]
fn bases_follow_the_reference_laws_and_the_seed() {
    let lib = ArmLibrary::new();
    let two = Environment::load("2arms", &lib).unwrap();
    let kuka = Environment::load("kuka7", &lib).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..500 {
        let b = env_sampling::obstacle_base(&two, 0, &mut rng).unwrap();
        assert!(b.translation.y > 0.5);
        let b = env_sampling::obstacle_base(&kuka, 0, &mut rng).unwrap();
        let r = b.translation.vector.xy().norm();
        assert!((0.5..0.55).contains(&r), "{r}");
        assert!(b.translation.x >= -1e-12, "angle in [-pi/2, pi/2)");
        assert!(b.translation.y > 0.01, "redrawn until y > 0.01");
        // yaw = angle + pi/2: the base's x axis is the radial direction turned by +90 degrees
        let x_axis = b.rotation * nalgebra::Vector3::x();
        let radial = b.translation.vector.normalize();
        let turned = nalgebra::Vector3::new(-radial.y, radial.x, 0.0);
        assert!((x_axis - turned).norm() < 1e-9);
    }
    let draw = |seed| {
        let mut rng = StdRng::seed_from_u64(seed);
        (
            env_sampling::obstacle_base(&kuka, 0, &mut rng).unwrap(),
            env_sampling::cuboid(&kuka, &mut rng),
            env_sampling::cuboid_count(&kuka, &mut rng),
        )
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3).0, draw(4).0);
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..200 {
        let n = env_sampling::cuboid_count(&kuka, &mut rng);
        assert!((2..=4).contains(&n));
        let c = env_sampling::cuboid(&kuka, &mut rng);
        assert!(c.half_extents.iter().all(|h| (0.1..=0.2).contains(h)));
        assert!(c.center.iter().all(|x| (-0.5..=0.6).contains(x)));
    }
}

#[test]
fn a_seventh_environment_needs_no_rust() {
    let dir = std::env::temp_dir().join(format!("dynaplan-preset-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(preset_path("kuka7").unwrap())
        .unwrap()
        .replace("name = \"kuka7\"", "name = \"kuka7-far\"")
        .replace("radius = [0.5, 0.55]", "radius = [0.9, 1.0]")
        .replace("../robots/", &format!("{}/", fixture("robots").display()));
    let path = dir.join("kuka7-far.toml");
    std::fs::write(&path, text).unwrap();
    let env = Environment::load(path.to_str().unwrap(), &ArmLibrary::new()).unwrap();
    assert_eq!(env.name(), "kuka7-far");
    let mut rng = StdRng::seed_from_u64(0);
    let r = env_sampling::obstacle_base(&env, 0, &mut rng)
        .unwrap()
        .translation
        .vector
        .xy()
        .norm();
    assert!((0.9..1.0).contains(&r));
}
