//! `dynaplan plan --start --goal`: a problem between two configurations in the world of a scene
//! or of a set's problem, on a roadmap of its own; `sipp+shortcut` plans off the roadmap from
//! the command line; bad configurations are refused in one line.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn dynaplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynaplan"))
        .args(args)
        .output()
        .unwrap()
}

fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_scene_plans_between_configurations_of_its_own() {
    let scene = root().join("fixtures/scenes/panda_workcell.toml");
    let out = dynaplan(&[
        "plan",
        "--scene",
        scene.to_str().unwrap(),
        "--planner",
        "lazy-sipp",
        "--start=-1.2,-0.3,0.0,-2.2,0.0,1.9,0.8",
        "--goal=1.0,0.4,0.0,-1.6,0.0,2.0,0.8",
        "--samples",
        "200",
        "--k",
        "15",
        "--json",
    ]);
    let v = json(&out);
    assert_eq!(v["success"], true, "{v}");
    assert_eq!(v["valid"], true, "{v}");
    // not the scene's own goal: its [plan] section gave way
    let again = dynaplan(&[
        "plan",
        "--scene",
        scene.to_str().unwrap(),
        "--planner",
        "lazy-sipp",
        "--json",
    ]);
    assert_ne!(json(&again)["arrival_time"], v["arrival_time"]);
}

#[test]
fn a_sets_problem_plans_between_other_configurations_and_shortcuts_leave_the_roadmap() {
    let dir = std::env::temp_dir().join(format!("dynaplan-between-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let set = dir.join("set.dps");
    let made = dynaplan(&[
        "generate",
        "--env",
        "2arms",
        "--count",
        "1",
        "--seed",
        "4",
        "--vertices",
        "150",
        "--k",
        "15",
        "--out",
        set.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let between = |planner: &str| {
        json(&dynaplan(&[
            "plan",
            "--problems",
            set.to_str().unwrap(),
            "--planner",
            planner,
            "--start=0.4,0.5",
            "--goal=2.6,1.9",
            "--samples",
            "150",
            "--k",
            "15",
            "--json",
        ]))
    };
    let sipp = between("sipp");
    let short = between("sipp+shortcut");
    for v in [&sipp, &short] {
        assert_eq!(v["success"], true, "{v}");
        assert_eq!(v["valid"], true, "{v}");
    }
    assert!(short["arrival_time"].as_u64() <= sipp["arrival_time"].as_u64());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_configurations_are_refused_in_one_line() {
    let scene = root().join("fixtures/scenes/panda_workcell.toml");
    let s = scene.to_str().unwrap();
    let out = dynaplan(&[
        "plan",
        "--scene",
        s,
        "--start=0,0,0",
        "--goal=0,0,0,0,0,0,0",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the start configuration") && err.contains("3 values"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let out = dynaplan(&[
        "plan",
        "--scene",
        s,
        "--start=nan,0,0,-2,0,2,0",
        "--goal=0,0,0,-2,0,2,0",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("the start configuration"), "{err}");
    // a start without a goal
    let out = dynaplan(&["plan", "--scene", s, "--start=0,0,0,0,0,0,0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--goal"));
}
