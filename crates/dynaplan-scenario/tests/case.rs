//! `Case`, the problem the front doors load: from a set (with its stored optimum, lost when an
//! override changes the problem), from a scene's `[plan]`, and what reports call each.

use std::sync::Arc;

use dynaplan_roadmap::Connection;
use dynaplan_robot::{GoalTest, TimeModel};
use dynaplan_scenario::fixtures::fixture;
use dynaplan_scenario::{
    ArmLibrary, Case, CaseSource, Environment, GeneratorConfig, ProblemGenerator, ProblemSetWriter,
    SetHeader, Verdict, WorldOverrides, problem_seed,
};

fn small_set(path: &std::path::Path) {
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load("2arms", &library).unwrap();
    let config = GeneratorConfig {
        samples: 60,
        connection: Connection::Knn { k: 8 },
        time_model: Some(TimeModel::Discrete),
        ..GeneratorConfig::default()
    };
    let generator = ProblemGenerator::new(env, config.clone(), library).unwrap();
    let header = SetHeader {
        env: "2arms".into(),
        set_seed: Some(5),
        hard: false,
        generator: Some(config),
        preset: None,
        created_by: "test".into(),
        shard: None,
    };
    let mut w = ProblemSetWriter::create(path, &header).unwrap();
    for i in 0..2 {
        // an optimum stored with the problem, as generation records SIPP's
        let keep = |_: &dynaplan_scenario::Instance| Verdict::Keep {
            sipp_arrival: Some(30),
        };
        let (spec, _) = generator.generate_one(problem_seed(5, i), &keep).unwrap();
        w.write(&spec).unwrap();
    }
}

#[test]
fn a_case_from_a_set_keeps_its_optimum_until_an_override_changes_the_problem() {
    let dir = std::env::temp_dir().join(format!("dynaplan-case-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.dps");
    small_set(&path);
    let library = ArmLibrary::new();
    let plain = Case::from_set(&path, 1, &WorldOverrides::default(), &library).unwrap();
    assert_eq!(plain.sipp_arrival, Some(30));
    assert_eq!(plain.env(), Some("2arms"));
    assert_eq!(plain.label(), "problem 1 (2arms)");
    assert_eq!(
        plain.source,
        CaseSource::Preset {
            env: "2arms".into(),
            index: Some(1)
        }
    );
    assert_eq!(plain.world.time_model(), TimeModel::Discrete);
    // the same values as the file's change nothing
    let same = WorldOverrides {
        time_model: Some(TimeModel::Discrete),
        ..WorldOverrides::default()
    };
    assert_eq!(
        Case::from_set(&path, 1, &same, &library)
            .unwrap()
            .sipp_arrival,
        Some(30)
    );
    // another time model, clearance or goal test: another problem, whose optimum is unknown
    for changed in [
        WorldOverrides {
            time_model: Some(TimeModel::Continuous),
            ..WorldOverrides::default()
        },
        WorldOverrides {
            clearance: Some(0.02),
            ..WorldOverrides::default()
        },
        WorldOverrides {
            goal_test: Some(GoalTest::HoldUntilRest),
            ..WorldOverrides::default()
        },
    ] {
        let case = Case::from_set(&path, 1, &changed, &library).unwrap();
        assert_eq!(case.sipp_arrival, None, "{changed:?}");
    }
    // a problem past the end says how many there are
    let e = Case::from_set(&path, 7, &WorldOverrides::default(), &library)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("problem 7 does not exist: the set holds 2"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_case_from_a_scene_is_its_plan_and_a_scene_without_one_says_so() {
    let library = ArmLibrary::new();
    let path = fixture("scenes/panda_workcell.toml");
    let case = Case::from_scene(&path, &WorldOverrides::default(), &library).unwrap();
    assert_eq!(case.env(), None);
    assert_eq!(case.label(), format!("scene {}", path.display()));
    assert_eq!(case.sipp_arrival, None);
    assert_eq!((case.problem.start(), case.problem.goal()), (0, 1));
    assert_eq!(case.problem.goal_test(), GoalTest::HoldUntilRest);
    let arrival = WorldOverrides {
        goal_test: Some(GoalTest::Arrival),
        ..WorldOverrides::default()
    };
    let case = Case::from_scene(&path, &arrival, &library).unwrap();
    assert_eq!(case.problem.goal_test(), GoalTest::Arrival);
    // a scene of checks only
    let bare = fixture("scenes/2arms_crossing.toml");
    let e = Case::from_scene(&bare, &WorldOverrides::default(), &library)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no [plan] section"), "{e}");
}
