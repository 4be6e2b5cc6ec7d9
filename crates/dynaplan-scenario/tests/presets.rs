//! The six environment presets and scene files.

use dynaplan_robot::RobotError;
use dynaplan_scenario::{
    ArmLibrary, EnvPreset, Environment,
    fixtures::fixture,
    preset::known_environments,
    scene::{SceneFile, WorldSpec, read_data_file},
};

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
