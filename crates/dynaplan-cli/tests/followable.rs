//! `dynaplan plan --followable`: the plan made a jerk-limited trajectory, certified and written
//! in seconds (JSON or CSV with positions, velocities and accelerations); bad limits and rates
//! are refused in one line with a non-zero exit.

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

fn scene() -> String {
    root()
        .join("fixtures/scenes/panda_workcell.toml")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn the_workcell_plan_becomes_a_followable_trajectory_in_seconds() {
    let dir = std::env::temp_dir().join(format!("dynaplan-followable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json_path, csv_path) = (dir.join("t.json"), dir.join("t.csv"));
    let out = dynaplan(&[
        "plan",
        "--scene",
        &scene(),
        "--followable",
        "--json",
        "--rate",
        "250",
        "--trajectory",
        json_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = &report["followable"];
    let ratio = f["arrival_ratio"].as_f64().unwrap();
    assert!(ratio > 0.5 && ratio < 10.0, "{f}");
    let file: Value = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    let samples = file["samples"].as_array().unwrap();
    let duration = file["duration_seconds"].as_f64().unwrap();
    assert_eq!(samples.len(), (duration * 250.0).ceil() as usize + 1);
    for key in ["positions", "velocities", "accelerations"] {
        assert_eq!(samples[10][key].as_array().unwrap().len(), 7, "{key}");
    }
    // at rest at both ends
    for s in [&samples[0], samples.last().unwrap()] {
        assert!(s["velocities"].as_array().unwrap().iter().all(|v| v == 0.0));
    }
    let out = dynaplan(&[
        "plan",
        "--scene",
        &scene(),
        "--followable",
        "--trajectory",
        csv_path.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time,step,panda_joint1_pos"));
    assert!(header.ends_with("panda_joint7_acc"));
    assert_eq!(header.split(',').count(), 2 + 3 * 7);
    assert!(String::from_utf8_lossy(&out.stdout).contains("followable: arrival at step"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_limits_and_rates_are_refused_in_one_line() {
    for (args, says) in [
        (vec!["--jerk=-1"], "jerk limit -1"),
        (vec!["--acceleration=0"], "acceleration limit 0"),
        (vec!["--acceleration=NaN"], "acceleration limit NaN"),
        (vec!["--acceleration=1,2"], "2 values given for 7 joints"),
        (vec!["--rate=0"], "--rate 0"),
    ] {
        let scene = scene();
        let mut all = vec!["plan", "--scene", &scene, "--followable"];
        all.extend(args.iter().copied());
        let out = dynaplan(&all);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
