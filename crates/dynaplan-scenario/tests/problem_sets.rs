//! Generation is deterministic; problem-set files round-trip, resume after a cut, and reject
//! corrupt or foreign files with clear errors.

use std::sync::Arc;

use dynaplan_roadmap::Connection;
use dynaplan_scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, ProblemSet, ProblemSetError,
    ProblemSetWriter, ProblemSpec, SetHeader, TrajectoryShape, Verdict, problem_seed,
};

fn generator(env: &str, config: GeneratorConfig) -> ProblemGenerator {
    let lib = Arc::new(ArmLibrary::new());
    let env = Environment::load(env, &lib).unwrap();
    ProblemGenerator::new(env, config, lib).unwrap()
}

fn small() -> GeneratorConfig {
    GeneratorConfig {
        samples: 60,
        connection: Connection::Knn { k: 8 },
        ..GeneratorConfig::default()
    }
}

fn keep_all(_: &dynaplan_scenario::Instance) -> Verdict {
    Verdict::Keep { sipp_arrival: None }
}

fn header() -> SetHeader {
    SetHeader {
        env: "3arms".into(),
        set_seed: Some(3),
        hard: false,
        generator: Some(small()),
        preset: None,
        created_by: "test".into(),
        shard: None,
    }
}

fn specs(n: usize) -> Vec<ProblemSpec> {
    generator("3arms", small())
        .generate(3, 0..n, &keep_all, &|_| {})
        .unwrap()
}

#[test]
fn same_seed_same_problems_in_parallel_or_not() {
    let g = generator("3arms", small());
    let a = g.generate(3, 0..6, &keep_all, &|_| {}).unwrap();
    let b: Vec<ProblemSpec> = (0..6)
        .map(|i| g.generate_one(problem_seed(3, i), &keep_all).unwrap().0)
        .collect();
    assert_eq!(a, b);
    let c = g.generate(4, 0..6, &keep_all, &|_| {}).unwrap();
    assert_ne!(a, c);
}

#[test]
fn problems_match_the_presets_model() {
    let g = generator("kuka7", small());
    let (spec, instance) = g.generate_one(9, &keep_all).unwrap();
    let world = &instance.world;
    let r = instance.problem.roadmap();
    assert_eq!(r.len(), 62);
    // start and goal 39/19 apart, free at t = 0 and T − 1
    let d = dynaplan_core::cspace::distance(r.vertex(0), r.vertex(1));
    assert!((d - 39.0 / 19.0).abs() < 1e-9);
    assert!(world.is_free(r.vertex(0), 0).unwrap());
    assert!(world.is_free(r.vertex(1), 39).unwrap());
    // obstacle moves 1/19 per step along a straight line of 39/19
    let o = &world.obstacles()[0].trajectory;
    assert_eq!(o.len(), 40);
    for w in o.windows(2) {
        let step = dynaplan_core::cspace::distance(&w[0], &w[1]);
        assert!((step - 1.0 / 19.0).abs() < 1e-9);
    }
    // the preset draws 2–4; a cuboid that finds no free place is left out
    assert!(world.cuboids().len() <= 4);
    // edges symmetric, with self-loops, durations ceil(length · 19)
    assert!(r.is_symmetric());
    for v in 0..r.len() as u32 {
        assert!(r.edge(v, v).is_some());
        for e in r.neighbors(v) {
            if e.to != v {
                assert_eq!(e.steps as usize, world.steps_for_distance(e.length).max(1));
            }
        }
    }
    // the stored spec is portable
    let urdf = spec.world.ego.urdf.to_string_lossy().to_string();
    assert!(urdf.starts_with("@fixtures/"), "{urdf}");
}

#[test]
fn waypoint_trajectories_keep_speed() {
    let g = generator(
        "2arms",
        GeneratorConfig {
            trajectory: TrajectoryShape::Waypoints { segments: 3 },
            ..small()
        },
    );
    let (_, instance) = g.generate_one(5, &keep_all).unwrap();
    let o = &instance.world.obstacles()[0].trajectory;
    let total: f64 = o
        .windows(2)
        .map(|w| dynaplan_core::cspace::distance(&w[0], &w[1]))
        .sum();
    // a polyline resampled by arc length: no step longer than the speed
    for w in o.windows(2) {
        assert!(dynaplan_core::cspace::distance(&w[0], &w[1]) <= 1.0 / 19.0 + 1e-9);
    }
    assert!(total <= 39.0 / 19.0 + 1e-9);
}

#[test]
fn files_round_trip_and_resume_after_a_cut() {
    let dir = std::env::temp_dir().join(format!("dynaplan-sets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.dps");
    let problems = specs(3);
    let mut w = ProblemSetWriter::create(&path, &header()).unwrap();
    for p in &problems {
        w.write(p).unwrap();
    }
    drop(w);
    let set = ProblemSet::read(&path).unwrap();
    assert_eq!(set.header, header());
    assert_eq!(set.problems, problems);
    assert_eq!(set.truncated_bytes, 0);
    // every problem instantiates to the same roadmap as when generated
    let lib = ArmLibrary::new();
    let g = generator("3arms", small());
    for (i, p) in set.problems.iter().enumerate() {
        let a = p.instantiate(&lib).unwrap();
        let b = g.generate_one(problem_seed(3, i), &keep_all).unwrap().1;
        assert_eq!(a.problem.roadmap(), b.problem.roadmap());
    }
    // cut the last record in half: the first two survive, resuming drops the tail
    let len = std::fs::metadata(&path).unwrap().len();
    let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    f.set_len(len - 100).unwrap();
    drop(f);
    // reading it is an error that says what is readable; the readable part on request
    let e = ProblemSet::read(&path).unwrap_err();
    assert!(
        matches!(e, ProblemSetError::Truncated { readable: 2, .. }),
        "{e}"
    );
    assert!(
        e.to_string().contains("2 problems before it are readable"),
        "{e}"
    );
    let cut = ProblemSet::read_readable(&path).unwrap();
    assert_eq!(cut.len(), 2);
    assert!(cut.truncated_bytes > 0);
    let (mut w, before) = ProblemSetWriter::resume(&path).unwrap();
    assert_eq!(before.len(), 2);
    w.write(&problems[2]).unwrap();
    drop(w);
    let again = ProblemSet::read(&path).unwrap();
    assert_eq!(again.problems, problems);
    assert_eq!(again.truncated_bytes, 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn corrupt_and_foreign_files_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("dynaplan-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.dps");
    let mut w = ProblemSetWriter::create(&path, &header()).unwrap();
    w.write(&specs(1)[0]).unwrap();
    drop(w);
    let good = std::fs::read(&path).unwrap();

    // a flipped byte inside the record
    let mut bad = good.clone();
    let n = bad.len();
    bad[n - 10] ^= 0x55;
    std::fs::write(&path, &bad).unwrap();
    let e = ProblemSet::read(&path).unwrap_err();
    assert!(
        matches!(e, ProblemSetError::Corrupt { index: 0, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("checksum"), "{e}");

    // another version
    let mut v4 = good.clone();
    v4[18] = 4;
    std::fs::write(&path, &v4).unwrap();
    let e = ProblemSet::read(&path).unwrap_err();
    assert!(
        matches!(
            e,
            ProblemSetError::Version {
                found: 4,
                supported: 3,
                ..
            }
        ),
        "{e}"
    );

    // not a problem set at all
    std::fs::write(&path, b"{\"hello\": 1}").unwrap();
    let e = ProblemSet::read(&path).unwrap_err();
    assert!(
        e.to_string().contains("not a dynaplan problem-set file"),
        "{e}"
    );

    // missing
    let e = ProblemSet::read(&dir.join("absent.dps")).unwrap_err();
    assert!(matches!(e, ProblemSetError::Io { .. }), "{e}");

    // an index past the end
    std::fs::write(&path, &good).unwrap();
    let set = ProblemSet::read(&path).unwrap();
    assert!(matches!(
        set.get(7),
        Err(ProblemSetError::Index { index: 7, len: 1 })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_json_problem_round_trips_with_explicit_edges() {
    let lib = ArmLibrary::new();
    let spec = specs(1).remove(0);
    let explicit = spec.with_explicit_edges(&lib).unwrap();
    assert!(explicit.roadmap.edges.is_some());
    let text = serde_json::to_string(&explicit).unwrap();
    let back: ProblemSpec = serde_json::from_str(&text).unwrap();
    assert_eq!(back, explicit);
    let (a, b) = (
        spec.instantiate(&lib).unwrap(),
        back.instantiate(&lib).unwrap(),
    );
    assert_eq!(a.problem.roadmap(), b.problem.roadmap());
    // a wrong dimension or a bad edge is an error, not a panic
    let mut wrong = back.clone();
    wrong.roadmap.vertices[3].push(0.0);
    assert!(wrong.instantiate(&lib).is_err());
    let mut edge = back.clone();
    edge.roadmap.edges.as_mut().unwrap()[0].push(100_000);
    assert!(matches!(
        edge.instantiate(&lib),
        Err(ProblemSetError::Roadmap(_))
    ));
    let mut goal = back;
    goal.goal = 9999;
    assert!(matches!(
        goal.instantiate(&lib),
        Err(ProblemSetError::Problem(_))
    ));
}

/// A set file of `version` holding `records` (JSON bodies), framed as the writer frames them.
fn raw_set(version: u32, records: &[Vec<u8>]) -> Vec<u8> {
    let frame = |body: &[u8]| {
        let mut v = (body.len() as u32).to_le_bytes().to_vec();
        v.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
        v.extend_from_slice(body);
        v
    };
    let mut bytes = b"DYNAPLAN-PROBLEMS\n".to_vec();
    bytes.extend_from_slice(&version.to_le_bytes());
    bytes.extend(frame(&serde_json::to_vec(&header()).unwrap()));
    for r in records {
        bytes.extend(frame(r));
    }
    bytes
}

#[test]
fn a_version_1_world_without_a_time_model_stays_discrete() {
    let dir = std::env::temp_dir().join(format!("dynaplan-v1-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.dps");
    let spec = specs(1).remove(0);
    let mut value = serde_json::to_value(&spec).unwrap();
    value["world"].as_object_mut().unwrap().remove("time_model");
    let silent = serde_json::to_vec(&value).unwrap();
    value["world"]["time_model"] = "continuous".into();
    let explicit = serde_json::to_vec(&value).unwrap();
    for (version, body, model) in [
        (1, &silent, dynaplan_robot::TimeModel::Discrete),
        (1, &explicit, dynaplan_robot::TimeModel::Continuous),
        (2, &silent, dynaplan_robot::TimeModel::Continuous),
    ] {
        std::fs::write(&path, raw_set(version, std::slice::from_ref(body))).unwrap();
        let set = ProblemSet::read(&path).unwrap();
        assert_eq!(set.problems[0].world.time_model, model, "version {version}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_record_before_version_3_without_a_goal_test_tests_the_arrival_only() {
    use dynaplan_robot::GoalTest;
    let dir = std::env::temp_dir().join(format!("dynaplan-v2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.dps");
    let mut value = serde_json::to_value(specs(1).remove(0)).unwrap();
    value.as_object_mut().unwrap().remove("goal_test");
    let silent = serde_json::to_vec(&value).unwrap();
    value["goal_test"] = "hold-until-rest".into();
    let explicit = serde_json::to_vec(&value).unwrap();
    for (version, body, test) in [
        (1, &silent, GoalTest::Arrival),
        (2, &silent, GoalTest::Arrival),
        (2, &explicit, GoalTest::HoldUntilRest),
        (3, &silent, GoalTest::HoldUntilRest),
    ] {
        std::fs::write(&path, raw_set(version, std::slice::from_ref(body))).unwrap();
        let set = ProblemSet::read(&path).unwrap();
        assert_eq!(set.problems[0].goal_test, test, "version {version}");
        let instance = set.problems[0].instantiate(&ArmLibrary::new()).unwrap();
        assert_eq!(instance.problem.goal_test(), test, "version {version}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_damaged_length_field_is_not_taken_for_a_cut_tail() {
    let dir = std::env::temp_dir().join(format!("dynaplan-len-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.dps");
    let mut w = ProblemSetWriter::create(&path, &header()).unwrap();
    for p in specs(3) {
        w.write(&p).unwrap();
    }
    drop(w);
    let good = std::fs::read(&path).unwrap();
    // the first record starts after the magic, the version and the header frame
    let header_len = u32::from_le_bytes(good[22..26].try_into().unwrap()) as usize;
    let first = 22 + 8 + header_len;
    for bit in [20, 24, 30] {
        let mut bad = good.clone();
        bad[first + bit / 8] ^= 1 << (bit % 8);
        std::fs::write(&path, &bad).unwrap();
        for e in [
            ProblemSet::read(&path).unwrap_err(),
            ProblemSet::read_readable(&path).unwrap_err(),
        ] {
            assert!(
                matches!(e, ProblemSetError::Corrupt { index: 0, .. }),
                "bit {bit}: {e}"
            );
        }
        // nor does resuming generation cut the later problems off
        assert!(ProblemSetWriter::resume(&path).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), bad);
    }
    // the last record's length damaged: its body is still whole under its checksum
    let one = dir.join("one.dps");
    let mut w = ProblemSetWriter::create(&one, &header()).unwrap();
    w.write(&specs(1)[0]).unwrap();
    drop(w);
    let mut bad = std::fs::read(&one).unwrap();
    bad[first + 3] ^= 0x10;
    std::fs::write(&one, &bad).unwrap();
    let e = ProblemSet::read_readable(&one).unwrap_err();
    assert!(
        matches!(e, ProblemSetError::Corrupt { index: 0, .. }),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
