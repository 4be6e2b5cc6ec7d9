//! `dynaplan replan`: a scene's problem against drawn truths, reported as JSON; bad settings
//! refused in one line with a non-zero exit.

use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn dynaplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynaplan"))
        .args(args)
        .output()
        .unwrap()
}

/// The JSON report of a `dynaplan` run that must succeed.
fn report_of(args: &[&str]) -> serde_json::Value {
    let out = dynaplan(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn scene() -> String {
    root()
        .join("fixtures/scenes/panda_workcell.toml")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn a_scene_replans_against_drawn_truths() {
    let report = report_of(&[
        "replan",
        "--scene",
        &scene(),
        "--truths",
        "2",
        "--deviations",
        "speed,stop",
        "--json",
        "--quiet",
    ]);
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for row in rows {
        assert_eq!(row["scenarios"], 2);
        assert!(row["latency_p50_ms"].is_number() || row["revisions"] == 0);
    }
}

#[test]
fn bad_settings_are_refused_in_one_line() {
    for (args, says) in [
        (vec!["--every", "0"], "--every must be at least 1"),
        (vec!["--margin=-1"], "--margin -1"),
        (vec!["--truths", "0"], "--truths must be at least 1"),
        (
            vec!["--deviations", "teleport"],
            "unknown deviation `teleport`",
        ),
    ] {
        let scene = scene();
        let mut all = vec!["replan", "--scene", &scene];
        all.extend(args.iter().copied());
        let out = dynaplan(&all);
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn sets_and_a_deadline_run_and_bad_ones_are_refused() {
    let scene = scene();
    let report = report_of(&[
        "replan",
        "--scene",
        &scene,
        "--truths",
        "1",
        "--deviations",
        "random-walk",
        "--spread",
        "1",
        "--deadline",
        "4",
        "--json",
        "--quiet",
    ]);
    assert_eq!(report["spread"], "1");
    assert!(report["rows"][0]["safe_starts"].is_number());
    for (args, says) in [
        (
            vec!["--spread", "soon"],
            "`soon` is neither a number of steps nor `all`",
        ),
        (
            vec!["--deadline", "0"],
            "--deadline 0 must be a positive number",
        ),
        (
            vec!["--deadline=-3"],
            "--deadline -3 must be a positive number",
        ),
    ] {
        let mut all = vec!["replan", "--scene", &scene];
        all.extend(args.iter().copied());
        let out = dynaplan(&all);
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
