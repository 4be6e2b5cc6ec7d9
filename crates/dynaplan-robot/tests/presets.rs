//! The six environment presets, their sampling laws, and scene files.

use dynaplan_robot::env::{known_environments, preset_path};
use dynaplan_robot::fixtures::fixture;
use dynaplan_robot::spec::{SceneFile, WorldSpec, read_data_file};
use dynaplan_robot::{ArmLibrary, EnvPreset, Environment, RobotError};
use rand::SeedableRng;
use rand::rngs::StdRng;

#[test]
fn the_six_paper_environments_ship() {
    let lib = ArmLibrary::new();
    let expected = [
        ("2arms", 2, 1, 9),
        ("3arms", 2, 2, 18),
        ("kuka3arms", 7, 2, 42),
        ("kuka4", 4, 1, 21),
        ("kuka5", 5, 1, 21),
        ("kuka7", 7, 1, 21),
    ];
    assert_eq!(
        known_environments(),
        expected.iter().map(|e| e.0.to_string()).collect::<Vec<_>>()
    );
    for (name, dof, obstacles, token) in expected {
        let env = Environment::load(name, &lib).unwrap();
        assert_eq!(
            (env.dof(), env.obstacle_arms().len(), env.token_size()),
            (dof, obstacles, token),
            "{name}"
        );
        let p = env.preset();
        assert_eq!(p.horizon, 40);
        assert!((p.speed - 1.0 / 19.0).abs() < 1e-15);
        assert!((p.trajectory_length - 39.0 / 19.0).abs() < 1e-15);
    }
}

#[test]
fn unknown_environment_lists_the_known_ones() {
    let err = Environment::load("4arms", &ArmLibrary::new()).unwrap_err();
    assert!(matches!(err, RobotError::UnknownEnvironment { .. }));
    assert!(
        err.to_string().contains("2arms") && err.to_string().contains("kuka7"),
        "{err}"
    );
}

#[test]
fn bases_follow_the_reference_laws_and_the_seed() {
    let lib = ArmLibrary::new();
    let two = Environment::load("2arms", &lib).unwrap();
    let kuka = Environment::load("kuka7", &lib).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..500 {
        let b = two.sample_obstacle_base(0, &mut rng).unwrap();
        assert!(b.translation.y > 0.5);
        let b = kuka.sample_obstacle_base(0, &mut rng).unwrap();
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
            kuka.sample_obstacle_base(0, &mut rng).unwrap(),
            kuka.sample_cuboid(&mut rng),
            kuka.sample_cuboid_count(&mut rng),
        )
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3).0, draw(4).0);
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..200 {
        let n = kuka.sample_cuboid_count(&mut rng);
        assert!((2..=4).contains(&n));
        let c = kuka.sample_cuboid(&mut rng);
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
    let r = env
        .sample_obstacle_base(0, &mut rng)
        .unwrap()
        .translation
        .vector
        .xy()
        .norm();
    assert!((0.9..1.0).contains(&r));
}

#[test]
fn corrupt_preset_and_scene_files_are_errors() {
    let dir = std::env::temp_dir().join(format!("dynaplan-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.toml");
    std::fs::write(&p, "name = \"x\"\nhorizon = \"forty\"\n").unwrap();
    let err = EnvPreset::load(&p).unwrap_err();
    assert!(
        matches!(err, RobotError::Spec { .. }) && err.to_string().contains("bad.toml"),
        "{err}"
    );
    std::fs::write(&p, "description = 'no world'\n").unwrap();
    assert!(SceneFile::load(&p).is_err());
    let j = dir.join("bad.json");
    std::fs::write(&j, "{\"ego\": ").unwrap();
    assert!(read_data_file::<WorldSpec>(&j).is_err());
}

#[test]
fn shipped_scenes_run() {
    for name in ["scenes/2arms_crossing.toml", "scenes/kuka7_cuboids.toml"] {
        let scene = SceneFile::load(&fixture(name)).unwrap();
        let world = scene.world.build(&ArmLibrary::new()).unwrap();
        let report = scene.run(&world).unwrap();
        assert_eq!(report.checks.len(), scene.checks.len());
        // each shipped scene shows both outcomes
        assert!(
            report
                .checks
                .iter()
                .any(|c| c.first_collision_time.is_none()),
            "{name}"
        );
        assert!(
            report
                .checks
                .iter()
                .any(|c| c.first_collision_time.is_some()),
            "{name}"
        );
        for c in &report.checks {
            assert_eq!(
                c.first_collision_time.is_some(),
                c.min_clearance == 0.0,
                "{name}: {}",
                c.name
            );
        }
    }
}

#[test]
fn world_specs_round_trip_through_json() {
    let scene = SceneFile::load(&fixture("scenes/kuka7_cuboids.toml")).unwrap();
    let json = serde_json::to_string(&scene.world).unwrap();
    let back: WorldSpec = serde_json::from_str(&json).unwrap();
    assert_eq!(back, scene.world);
    let lib = ArmLibrary::new();
    let (a, b) = (scene.world.build(&lib).unwrap(), back.build(&lib).unwrap());
    let q = [0.1, 0.2, 0.0, 0.3, 0.0, 0.1, 0.0];
    for t in 0..40 {
        assert_eq!(a.is_free(&q, t).unwrap(), b.is_free(&q, t).unwrap());
    }
    assert!(
        std::sync::Arc::ptr_eq(a.ego(), b.ego()),
        "the library loads each arm once"
    );
}
