//! `dynaplan plan` tells the truth: a failed plan exits non-zero with its typed cause and no
//! claim of validity; collisions say where; a plan printed as JSON stands without its roadmap.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

use serde_json::Value;

fn fixtures() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

fn safety(name: &str) -> String {
    fixtures()
        .join(format!("scenes/safety/{name}.toml"))
        .to_str()
        .unwrap()
        .to_string()
}

fn dynaplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynaplan"))
        .args(args)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynaplan-plan-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `dynaplan plan --json` of `args`: the exit code, the report and stderr.
fn plan_json(args: &[&str]) -> (i32, Value, String) {
    let mut all = vec!["plan", "--json"];
    all.extend_from_slice(args);
    let out = dynaplan(&all);
    let report = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    (
        out.status.code().unwrap(),
        report,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn an_unsolvable_problem_exits_non_zero_with_its_cause_and_no_claim_of_validity() {
    for planner in ["sipp", "lazy-sipp", "dijkstra-h"] {
        for (scene, kind) in [
            ("goal_blocked_for_good", "goal_blocked_for_good"),
            ("horizon_too_short", "deadline_unreachable"),
        ] {
            let (code, v, err) = plan_json(&["--scene", &safety(scene), "--planner", planner]);
            assert_eq!(code, 2, "{scene} {planner}: {err}");
            assert_eq!(v["success"], false, "{v}");
            assert!(v.get("valid").is_none(), "{v}");
            assert!(v.get("plan").is_none(), "{v}");
            assert_eq!(v["failure"]["kind"], kind, "{v}");
            assert_eq!(err.trim_end().lines().count(), 1, "{err}");
            assert!(
                err.contains("from step") || err.contains("deadline"),
                "{err}"
            );
        }
    }
    let (code, v, _) = plan_json(&["--scene", &safety("goal_blocked_for_good")]);
    assert_eq!(code, 2);
    assert!(
        v["failure"]["cause"]["goal_blocked_for_good"]["from"].is_u64(),
        "{v}"
    );
    // a text report fails the same way, and writes no trajectory
    let dir = scratch("failures");
    let traj = dir.join("never.csv");
    let out = dynaplan(&[
        "plan",
        "--scene",
        &safety("goal_blocked_for_good"),
        "--trajectory",
        traj.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!traj.exists());
    // the paper's goal test plans there (the ball comes to rest after the arrival)
    let (code, v, err) = plan_json(&[
        "--scene",
        &safety("goal_blocked_for_good"),
        "--goal-test",
        "arrival",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["valid"], true);
    assert_eq!(v["goal_test"], "arrival");
    // a deadline from the command line, beyond the scene's own
    let (code, v, _) = plan_json(&[
        "--scene",
        &safety("goal_hit_after_arrival"),
        "--deadline",
        "50",
    ]);
    assert_eq!(code, 2);
    assert_eq!(v["failure"]["kind"], "goal_free_after_deadline", "{v}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_goal_hit_after_the_arrival_is_planned_past_and_rules_per_obstacle_plan() {
    let (code, v, err) = plan_json(&["--scene", &safety("goal_hit_after_arrival")]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["valid"], true);
    assert_eq!(v["goal_test"], "hold-until-rest");
    assert!(v["arrival_time"].as_u64().unwrap() > 71, "{v}");
    for scene in ["flush_mounted", "obstacle_margin"] {
        let (code, v, err) = plan_json(&["--scene", &safety(scene), "--planner", "lazy-sipp"]);
        assert_eq!(code, 0, "{scene}: {err}");
        assert_eq!(v["valid"], true);
    }
}

#[test]
fn a_start_in_collision_names_the_link_and_the_obstacle() {
    // the flush-mounted scene without its allowed contact: the base plate is in the table
    let dir = scratch("bolted");
    let text = std::fs::read_to_string(safety("flush_mounted")).unwrap();
    let robots = fixtures().join("robots");
    let text = text
        .replace("../../robots", robots.to_str().unwrap())
        .replace(
            "[[world.allowed_contacts]]\nlink = \"base_link\"\nobstacle = \"table\"\n",
            "",
        );
    let scene = dir.join("bolted.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dynaplan(&["plan", "--scene", scene.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("start configuration")
            && err.contains("`base_link`")
            && err.contains("`table`"),
        "{err}"
    );
    let out = dynaplan(&["scene", "check", scene.to_str().unwrap(), "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["checks"][0]["contacts"][0]["link"], "base_link", "{v}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The plan of `report` validated from its printed configurations alone: a roadmap of its own
/// waypoints in the world of problem `index` of `set`.
fn validate_printed(set: &Path, index: usize, report: &Value) -> Result<(), String> {
    use dynaplan_core::{Plan, Problem, Roadmap, Waypoint, validate_plan};
    let problems = dynaplan_scenario::ProblemSet::read(set).unwrap();
    let spec = problems.get(index).unwrap();
    let instance = spec
        .instantiate(&dynaplan_scenario::ArmLibrary::new())
        .unwrap();
    let world = instance.world;
    let printed = report["plan"]["waypoints"].as_array().unwrap();
    // one vertex per configuration visited (a wait stays at its vertex), each joined to the next
    let mut flat: Vec<f64> = Vec::new();
    let mut waypoints = Vec::new();
    let mut last: Option<Vec<f64>> = None;
    for w in printed {
        let q: Vec<f64> = w["configuration"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        if last.as_ref() != Some(&q) {
            flat.extend_from_slice(&q);
            last = Some(q);
        }
        waypoints.push(Waypoint {
            vertex: (flat.len() / world.dof() - 1) as u32,
            time: w["time"].as_u64().unwrap() as usize,
        });
    }
    let n = flat.len() / world.dof();
    let edges: Vec<Vec<u32>> = (0..n as u32)
        .map(|v| {
            let mut e = vec![v];
            if v > 0 {
                e.push(v - 1);
            }
            if (v as usize) + 1 < n {
                e.push(v + 1);
            }
            e
        })
        .collect();
    let roadmap = Roadmap::new(world.dof(), flat, &edges, world.speed()).unwrap();
    let problem = Problem::in_world(Arc::new(roadmap), world, 0, (n - 1) as u32, spec.start_time)
        .unwrap()
        .with_goal_test(spec.goal_test);
    validate_plan(&problem, &Plan::new(waypoints)).map_err(|e| e.to_string())
}

#[test]
fn a_plan_on_a_grown_roadmap_is_usable_from_its_printed_configurations() {
    let dir = scratch("grown");
    let set = dir.join("hard.dps");
    let o = dynaplan(&[
        "generate",
        "--env",
        "2arms",
        "--count",
        "16",
        "--seed",
        "40",
        "--hard",
        "--vertices",
        "60",
        "--k",
        "8",
        "--quiet",
        "--out",
        set.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = set.to_str().unwrap();
    let mut grown = 0;
    for i in 0..16 {
        let (code, v, err) = plan_json(&[
            "--problems",
            s,
            "--index",
            &i.to_string(),
            "--planner",
            "gnn-te",
            "--plan-attempts",
            "4",
        ]);
        if code != 0 {
            assert_eq!(code, 2, "{err}");
            continue;
        }
        // every plan checks out from its configurations, grown or not
        assert_eq!(validate_printed(&set, i, &v), Ok(()), "problem {i}");
        if v["plan"]["grown_roadmap"] == true {
            grown += 1;
            let beyond = v["plan"]["waypoints"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w["vertex"].as_u64().unwrap() >= 62);
            assert!(
                beyond,
                "a grown plan uses a vertex the problem's roadmap lacks"
            );
        }
    }
    assert!(grown > 0, "no plan of the 16 was made on a grown roadmap");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_registered_planner_and_its_declared_options_are_in_the_help_of_every_command_that_takes_one()
 {
    let registry = dynaplan::planners();
    for command in ["plan", "eval", "render"] {
        let out = dynaplan(&[command, "--help"]);
        let help = String::from_utf8_lossy(&out.stdout);
        for name in registry.names() {
            assert!(
                help.contains(&format!("  {name}: ")),
                "`dynaplan {command} --help` does not list `{name}`"
            );
            // every option the planner declares is a flag of the command
            for param in registry.params(name) {
                assert!(
                    help.contains(&format!("{} ", param.flag()))
                        || help.contains(&format!("{}\n", param.flag())),
                    "`dynaplan {command} --help` lacks {} (declared by `{name}`)",
                    param.flag()
                );
            }
        }
    }
}
