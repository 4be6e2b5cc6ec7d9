//! The command line as users and scripts see it: JSON shapes on stdout, one error line on
//! stderr and a non-zero exit status.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn fixtures() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

fn dynaplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynaplan"))
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = dynaplan(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn fails_with_one_line(args: &[&str], needle: &str) {
    let out = dynaplan(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(needle), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn envs_json() {
    let v = json(&["envs", "--json"]);
    let envs = v.as_array().unwrap();
    assert_eq!(envs.len(), 6);
    let kuka3 = envs.iter().find(|e| e["name"] == "kuka3arms").unwrap();
    assert_eq!(kuka3["dof"], 7);
    assert_eq!(kuka3["obstacle_arms"], 2);
    assert_eq!(kuka3["token_size"], 42);
}

#[test]
fn robot_inspect_json() {
    let urdf = fixtures().join("robots/planar_2dof/planar_2dof.urdf");
    let v = json(&[
        "robot",
        "inspect",
        urdf.to_str().unwrap(),
        "--q",
        "1.5707963267948966,0",
        "--json",
    ]);
    assert_eq!(v["name"], "planar_2dof");
    assert_eq!(v["dof"], 2);
    assert_eq!(v["joints"][0]["name"], "joint1");
    assert_eq!(v["joints"][0]["type"], "revolute");
    // the URDF says 3.14, not π
    assert_eq!(v["joints"][1]["upper"].as_f64(), "3.14".parse::<f64>().ok());
    let tip = &v["links"][3];
    assert_eq!(tip["name"], "tip");
    let p: Vec<f64> = tip["position"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (p[1] + 1.5).abs() < 1e-9 && (p[2] - 0.2).abs() < 1e-9,
        "{p:?}"
    );
    assert_eq!(tip["quaternion_xyzw"].as_array().unwrap().len(), 4);
    // default q is zeros; negative values parse
    let v = json(&["robot", "inspect", urdf.to_str().unwrap(), "--json"]);
    assert_eq!(v["links"][3]["position"][2], 1.7);
}

#[test]
fn robot_inspect_with_frozen_joints_and_packages() {
    let urdf = fixtures().join("robots/iiwa_description/urdf/iiwa7_mesh.urdf");
    let pkg = format!(
        "iiwa_description={}",
        fixtures().join("robots/iiwa_description").display()
    );
    let v = json(&[
        "robot",
        "inspect",
        urdf.to_str().unwrap(),
        "--package",
        &pkg,
        "--freeze",
        "iiwa_joint_6=0",
        "--freeze",
        "iiwa_joint_7=0",
        "--q",
        "0,-0.5,0,1,0",
        "--json",
    ]);
    assert_eq!(v["dof"], 5);
    assert_eq!(v["links"].as_array().unwrap().len(), 8);
}

#[test]
fn robot_distance_json() {
    let urdf = fixtures().join("robots/iiwa_description/urdf/iiwa7.urdf");
    let u = urdf.to_str().unwrap();
    let q = "0,0,0,0,0,0,0";
    // two upright iiwas 1 m apart: the widest parts are the base capsules (r = 0.1)
    let v = json(&[
        "robot",
        "distance",
        u,
        "--base-a",
        "0 0 0 0 0 0 1",
        "--q-a",
        q,
        "--base-b",
        "1 0 0 0 0 0 1",
        "--q-b",
        q,
        "--json",
    ]);
    assert!((v["distance"].as_f64().unwrap() - 0.8).abs() < 1e-6, "{v}");
    assert_eq!(v["in_collision"], false);
    let v = json(&[
        "robot",
        "distance",
        u,
        "--base-a",
        "0 0 0 0 0 0 1",
        "--q-a",
        q,
        "--base-b",
        "0.1 0 0 0 0 0 1",
        "--q-b",
        q,
        "--json",
    ]);
    assert_eq!(v["distance"], 0.0);
    assert_eq!(v["in_collision"], true);
}

#[test]
fn robot_distance_of_many_pairs() {
    let dir = scratch("pairs");
    let pairs = dir.join("pairs.json");
    let q = [0.0; 7];
    let body = serde_json::json!([
        {"base_a": [0, 0, 0, 0, 0, 0, 1], "q_a": q, "base_b": [1, 0, 0, 0, 0, 0, 1], "q_b": q},
        {"base_a": [0, 0, 0, 0, 0, 0, 1], "q_a": q, "base_b": [0.1, 0, 0, 0, 0, 0, 1], "q_b": q},
    ]);
    std::fs::write(&pairs, body.to_string()).unwrap();
    let urdf = fixtures().join("robots/kuka_iiwa/model.urdf");
    let u = urdf.to_str().unwrap();
    let v = json(&[
        "robot",
        "distance",
        u,
        "--pairs",
        pairs.to_str().unwrap(),
        "--json",
    ]);
    let r = v.as_array().unwrap();
    assert_eq!(r.len(), 2);
    assert_eq!(
        (r[0]["in_collision"].clone(), r[1]["in_collision"].clone()),
        (false.into(), true.into())
    );
    // a wrong entry names itself
    std::fs::write(&pairs, r#"[{"base_a": [0, 0, 0, 0, 0, 0, 1], "q_a": [0], "base_b": [1, 0, 0, 0, 0, 0, 1], "q_b": [0]}]"#).unwrap();
    fails_with_one_line(
        &["robot", "distance", u, "--pairs", pairs.to_str().unwrap()],
        "entry 0",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn robot_ik_reaches_a_point_and_says_when_it_cannot() {
    let urdf = fixtures().join("robots/kuka_iiwa/model.urdf");
    let u = urdf.to_str().unwrap();
    let v = json(&["robot", "ik", u, "--target", "0.3,0.2,0.5", "--json"]);
    assert_eq!(v["converged"], true);
    assert!(v["error"].as_f64().unwrap() <= 1e-4);
    // the reference's pybullet solver stops after 20 steps, short of the target
    let p = json(&[
        "robot",
        "ik",
        u,
        "--target",
        "0.3,0.2,0.5",
        "--pybullet",
        "--json",
    ]);
    assert_eq!(p["iterations"], 20);
    assert_eq!(p["converged"], false);
    let far = json(&["robot", "ik", u, "--target", "0,0,3", "--json"]);
    assert_eq!(far["converged"], false);
    fails_with_one_line(&["robot", "ik", u, "--target", "1,2"], "3 numbers");
    fails_with_one_line(
        &["robot", "ik", u, "--target", "1,2,3", "--link", "nowhere"],
        "nowhere",
    );
}

#[test]
fn generate_picks_the_generator() {
    let dir = scratch("generators");
    let mut sets = Vec::new();
    for generator in ["workspace-ik", "uniform"] {
        let set = dir.join(format!("{generator}.dps"));
        let o = dynaplan(&[
            "generate",
            "--env",
            "kuka7",
            "--count",
            "2",
            "--seed",
            "3",
            "--vertices",
            "60",
            "--k",
            "8",
            "--quiet",
            "--generator",
            generator,
            "--out",
            set.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let p = json(&[
            "export",
            "--problems",
            set.to_str().unwrap(),
            "--index",
            "0",
            "--json",
        ]);
        sets.push(p["roadmap"]["vertices"][0].clone());
    }
    // the two generators draw different starts from the same seed
    assert_ne!(sets[0], sets[1]);
    fails_with_one_line(
        &[
            "generate",
            "--env",
            "kuka7",
            "--count",
            "1",
            "--generator",
            "magic",
            "--out",
            dir.join("x.dps").to_str().unwrap(),
        ],
        "unknown generator",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scene_check_json() {
    let scene = fixtures().join("scenes/2arms_crossing.toml");
    let v = json(&["scene", "check", scene.to_str().unwrap(), "--json"]);
    let checks = v["checks"].as_array().unwrap();
    assert_eq!(checks[0]["name"], "upright");
    assert_eq!(checks[0]["first_collision_time"], Value::Null);
    assert!(checks[1]["first_collision_time"].as_u64().is_some());
    assert!(v["counts"]["collision_checks"].as_u64().unwrap() > 0);
}

#[test]
fn demo_runs() {
    let dir = scratch("demo");
    let out = dynaplan(&["demo", "--out-dir", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("planar_2dof") && text.contains("collision checks"),
        "{text}"
    );
    // the learned planners run with the shipped models
    for name in ["gnn-te ", "gnn-te-bt ", "hybrid "] {
        assert!(text.contains(&format!("  {name}")), "{name}: {text}");
    }
    assert!(!text.contains("skipped"), "{text}");
    // hybrid is complete: it solves both demo problems
    let hybrid: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with("hybrid"))
        .collect();
    assert_eq!(hybrid.len(), 2, "{text}");
    assert!(hybrid.iter().all(|l| l.contains("(valid)")), "{text}");
    // and it draws the 2arms plan
    let svg = std::fs::read_to_string(dir.join("demo.svg")).unwrap();
    let html = std::fs::read_to_string(dir.join("demo.html")).unwrap();
    assert!(svg.starts_with("<svg") && html.starts_with("<!DOCTYPE html>"));
    assert!(text.contains("demo.html"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_one_line_and_nonzero() {
    let urdf = fixtures().join("robots/planar_2dof/planar_2dof.urdf");
    let u = urdf.to_str().unwrap();
    fails_with_one_line(
        &["robot", "inspect", u, "--q", "0,0,0", "--json"],
        "3 values but the arm has 2",
    );
    fails_with_one_line(
        &["robot", "inspect", u, "--q", "0,nan", "--json"],
        "not a number",
    );
    fails_with_one_line(
        &["robot", "inspect", "/no/such.urdf", "--json"],
        "/no/such.urdf",
    );
    fails_with_one_line(
        &[
            "robot",
            "distance",
            u,
            "--base-a",
            "0 0 0",
            "--q-a",
            "0,0",
            "--base-b",
            "0 0 0 0 0 0 1",
            "--q-b",
            "0,0",
        ],
        "expected 7",
    );
    let dir = std::env::temp_dir().join(format!("dynaplan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.urdf");
    std::fs::write(&broken, "<robot name='x'><link name='a'>").unwrap();
    fails_with_one_line(
        &["robot", "inspect", broken.to_str().unwrap()],
        "malformed URDF",
    );
    let mesh = dir.join("mesh.urdf");
    std::fs::write(&mesh, r#"<robot name="m"><link name="l"><collision><geometry><mesh filename="gone.stl"/></geometry></collision></link></robot>"#).unwrap();
    fails_with_one_line(&["robot", "inspect", mesh.to_str().unwrap()], "gone.stl");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, "[world]\nhorizon = 'x'\n").unwrap();
    fails_with_one_line(&["scene", "check", scene.to_str().unwrap()], "scene.toml");
    // a preset asking for a geometry its robot files do not have: kuka7's rule (convex hulls)
    // on the fitted capsules
    let kuka7 = std::fs::read_to_string(fixtures().join("envs/kuka7.toml")).unwrap();
    let capsules = fixtures().join("robots/kuka_iiwa/model_capsules.urdf");
    let preset = dir.join("kuka7-wrong.toml");
    std::fs::write(
        &preset,
        kuka7.replace("../robots/kuka_iiwa/model.urdf", capsules.to_str().unwrap()),
    )
    .unwrap();
    let out = dir.join("never.dps");
    let args = [
        "generate",
        "--env",
        preset.to_str().unwrap(),
        "--count",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    fails_with_one_line(&args, "lbr_iiwa_link_0");
    fails_with_one_line(&args, "convex-hulls");
    assert!(!out.exists());
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynaplan-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn generate_small(out: &std::path::Path, extra: &[&str]) {
    generate_sized(out, ["4", "7", "150", "15"], extra);
}

/// `dynaplan generate` of 2arms problems: `[count, seed, vertices, k]`, then `extra`.
fn generate_sized(out: &std::path::Path, [count, seed, vertices, k]: [&str; 4], extra: &[&str]) {
    let mut args = vec![
        "generate",
        "--env",
        "2arms",
        "--count",
        count,
        "--seed",
        seed,
        "--vertices",
        vertices,
        "--k",
        k,
        "--quiet",
        "--out",
    ];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    let o = dynaplan(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn generate_plan_eval_export_import() {
    let dir = scratch("pipeline");
    let set = dir.join("set.dps");
    generate_small(&set, &[]);
    let s = set.to_str().unwrap();

    // SIPP solves every problem of a set, at the arrival time stored with it
    for i in 0..4 {
        let v = json(&[
            "plan",
            "--problems",
            s,
            "--index",
            &i.to_string(),
            "--planner",
            "sipp",
            "--json",
        ]);
        assert_eq!(v["success"], true);
        assert_eq!(v["valid"], true);
        assert_eq!(v["arrival_time"], v["sipp_arrival"]);
        assert!(v["stats"]["collision_checks"].as_u64().unwrap() > 0);
        let lazy = json(&[
            "plan",
            "--problems",
            s,
            "--index",
            &i.to_string(),
            "--planner",
            "lazy-sipp",
            "--json",
        ]);
        assert_eq!(lazy["arrival_time"], v["arrival_time"]);
    }

    let eval_args = [
        "eval",
        "--problems",
        s,
        "--planners",
        "sipp,lazy-sipp,dijkstra-h",
        "--groups",
        "2",
        "--quiet",
        "--json",
    ];
    let e = json(&eval_args);
    assert_eq!(e["env"], "2arms");
    assert_eq!(e["problems"], 4);
    let sipp = &e["planners"]["sipp"];
    assert_eq!(sipp["success_rate"], 1.0);
    assert_eq!(sipp["path_time_ratio"], 1.0);
    assert_eq!(e["planners"]["lazy-sipp"]["path_time_ratio"], 1.0);
    let dh = &e["planners"]["dijkstra-h"];
    assert!(dh["success_rate"].as_f64().unwrap() <= 1.0);
    for key in [
        "success_rate_std",
        "collision_checks",
        "edge_checks",
        "paper_checks",
        "decisions",
        "wall_ms",
    ] {
        assert!(sipp.get(key).is_some(), "{key}");
    }
    // the paper's unit counts at least one per edge attempt
    assert!(dh["paper_checks"].as_f64().unwrap() >= dh["edge_checks"].as_f64().unwrap());
    // the same set evaluates to the same counts
    let again = json(&eval_args);
    for p in ["sipp", "lazy-sipp", "dijkstra-h"] {
        assert_eq!(
            e["planners"][p]["collision_checks"],
            again["planners"][p]["collision_checks"]
        );
    }
    // the table names every planner
    let table = dynaplan(&["eval", "--problems", s, "--quiet"]);
    let text = String::from_utf8_lossy(&table.stdout);
    for p in ["sipp", "lazy-sipp", "dijkstra-h", "dijkstra-h-bt"] {
        assert!(text.contains(p), "{text}");
    }

    // export → import gives the same problem
    let j = dir.join("p1.json");
    let o = dynaplan(&[
        "export",
        "--problems",
        s,
        "--index",
        "1",
        "--json",
        "--out",
        j.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exported: Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert!(exported["roadmap"]["edges"].is_array());
    assert_eq!(exported["world"]["horizon"], 40);
    let back = dir.join("back.dps");
    let o = dynaplan(&[
        "import",
        j.to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = json(&["plan", "--problems", s, "--index", "1", "--json"]);
    let b = json(&[
        "plan",
        "--problems",
        back.to_str().unwrap(),
        "--index",
        "0",
        "--json",
    ]);
    assert_eq!(a["plan"], b["plan"]);
    assert_eq!(
        a["stats"]["collision_checks"],
        b["stats"]["collision_checks"]
    );
    // what import refuses: a forged optimum, a vertex outside the joint limits, a negative
    // connection radius, a horizon beyond the limit
    let forged = dir.join("forged.json");
    let import_fails = |edit: &dyn Fn(&mut Value), needle: &str| {
        let mut v = exported.clone();
        edit(&mut v);
        std::fs::write(&forged, v.to_string()).unwrap();
        let out = dir.join("forged.dps");
        fails_with_one_line(
            &[
                "import",
                forged.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            needle,
        );
        assert!(!out.exists());
    };
    let arrival = exported["sipp_arrival"].as_u64().unwrap();
    import_fails(
        &|v| v["sipp_arrival"] = (arrival + 5).into(),
        &format!(
            "sipp_arrival is {}, but SIPP arrives at step {arrival}",
            arrival + 5
        ),
    );
    import_fails(
        &|v| v["roadmap"]["vertices"][0][0] = 100.0.into(),
        "configuration value 0 (100) is outside the limits [0, 3.14] of joint `joint1`",
    );
    import_fails(
        &|v| {
            v["roadmap"].as_object_mut().unwrap().remove("edges");
            v["roadmap"]["connection"] = serde_json::json!({"kind": "r_disc", "radius": -1.0});
        },
        "radius -1 must be a positive number",
    );
    import_fails(
        &|v| v["world"]["horizon"] = 1_000_000_000_000u64.into(),
        "limit of 10000 steps",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn generation_resumes_and_hard_sets_defeat_dijkstra_h() {
    let dir = scratch("resume");
    let full = dir.join("full.dps");
    generate_small(&full, &[]);
    // a set cut in the middle of a record resumes to the same file
    let cut = dir.join("cut.dps");
    let bytes = std::fs::read(&full).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    generate_small(&cut, &[]);
    assert_eq!(std::fs::read(&cut).unwrap(), bytes);
    // other settings are refused unless forced
    let o = dynaplan(&[
        "generate",
        "--env",
        "2arms",
        "--count",
        "4",
        "--seed",
        "8",
        "--vertices",
        "150",
        "--k",
        "15",
        "--quiet",
        "--out",
        cut.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));

    let hard = dir.join("hard.dps");
    let mut args = vec![
        "generate",
        "--env",
        "2arms",
        "--count",
        "2",
        "--seed",
        "1",
        "--hard",
        "--quiet",
        "--vertices",
        "300",
        "--k",
        "20",
        "--out",
    ];
    args.push(hard.to_str().unwrap());
    let o = dynaplan(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = json(&[
        "eval",
        "--problems",
        hard.to_str().unwrap(),
        "--planners",
        "sipp,dijkstra-h",
        "--quiet",
        "--json",
    ]);
    assert_eq!(e["planners"]["sipp"]["success_rate"], 1.0);
    assert_eq!(e["planners"]["dijkstra-h"]["success_rate"], 0.0);
    assert_eq!(e["planners"]["dijkstra-h"]["path_time_ratio"], Value::Null);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn planning_input_errors_are_one_line() {
    let dir = scratch("errors");
    let set = dir.join("set.dps");
    generate_small(&set, &[]);
    let s = set.to_str().unwrap();
    fails_with_one_line(
        &["plan", "--problems", s, "--index", "99"],
        "does not exist",
    );
    fails_with_one_line(
        &["plan", "--problems", s, "--planner", "rrt"],
        "unknown planner",
    );
    fails_with_one_line(
        &["eval", "--problems", s, "--planners", "sipp,astar"],
        "unknown planner",
    );
    fails_with_one_line(
        &[
            "generate",
            "--env",
            "mars",
            "--out",
            dir.join("x.dps").to_str().unwrap(),
        ],
        "mars",
    );
    let missing = dir.join("missing.dps");
    fails_with_one_line(
        &["plan", "--problems", missing.to_str().unwrap()],
        "missing.dps",
    );
    // a corrupt record
    let mut bytes = std::fs::read(&set).unwrap();
    let n = bytes.len();
    bytes[n - 20] ^= 0x21;
    let bad = dir.join("bad.dps");
    std::fs::write(&bad, &bytes).unwrap();
    fails_with_one_line(
        &["eval", "--problems", bad.to_str().unwrap(), "--quiet"],
        "corrupt",
    );
    // not a problem set
    let json_file = dir.join("x.dps");
    std::fs::write(&json_file, "{}").unwrap();
    fails_with_one_line(
        &["plan", "--problems", json_file.to_str().unwrap()],
        "not a dynaplan problem-set file",
    );
    // an import of a malformed problem
    let p = dir.join("p.json");
    std::fs::write(&p, "{\"env\": \"x\"}").unwrap();
    fails_with_one_line(
        &[
            "import",
            p.to_str().unwrap(),
            "--out",
            dir.join("o.dps").to_str().unwrap(),
        ],
        "p.json",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn train_writes_a_checkpoint_resumes_and_plans_with_it() {
    let dir = scratch("train");
    let set = dir.join("train.dps");
    generate_small(&set, &[]);
    let (s, out) = (set.to_str().unwrap(), dir.join("model"));
    let o = out.to_str().unwrap();
    let base = [
        "train",
        "--env",
        "2arms",
        "--train",
        s,
        "--val",
        s,
        "--out",
        o,
        "--quiet",
        "--accumulation",
        "2",
        "--max-loops",
        "2",
        "--lr",
        "0.003",
    ];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let r = dynaplan(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout).into_owned()
    };
    let first = run(&["--epochs", "2"]);
    assert!(first.contains("epoch 2: loss"), "{first}");
    assert!(first.contains("validation success"), "{first}");
    let resumed = run(&["--epochs", "3", "--resume"]);
    assert!(
        resumed.contains("epochs 3..=3") && resumed.contains("epoch 3: loss"),
        "{resumed}"
    );
    let csv = std::fs::read_to_string(dir.join("model.log.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "header and three epochs: {csv}");
    assert!(csv.lines().nth(3).unwrap().starts_with("3,"));
    // the extended run is the fresh run of the extended schedule: the same loss every epoch
    let fresh = dir.join("fresh");
    let mut args = base.to_vec();
    let at = args.iter().position(|a| *a == o).unwrap();
    args[at] = fresh.to_str().unwrap();
    args.extend_from_slice(&["--epochs", "3"]);
    let r = dynaplan(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let losses = |csv: &str| -> Vec<String> {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').take(4).collect::<Vec<_>>().join(","))
            .collect()
    };
    let fresh_csv = std::fs::read_to_string(dir.join("fresh.log.csv")).unwrap();
    assert_eq!(losses(&csv), losses(&fresh_csv));
    // a resumed run under another training option is refused, and the run is kept
    let mut other_lr = base.to_vec();
    let at = other_lr.iter().position(|a| *a == "0.003").unwrap();
    other_lr[at] = "0.002";
    other_lr.extend_from_slice(&["--epochs", "4", "--resume"]);
    fails_with_one_line(&other_lr, "a resumed run keeps the options it began with");
    let mut fewer = base.to_vec();
    fewer.extend_from_slice(&["--epochs", "2", "--resume"]);
    fails_with_one_line(&fewer, "--epochs may only grow");
    assert_eq!(
        std::fs::read_to_string(dir.join("model.log.csv")).unwrap(),
        csv
    );
    // the checkpoint is what --model takes
    let v = json(&[
        "plan",
        "--problems",
        s,
        "--index",
        "0",
        "--planner",
        "gnn-te-bt",
        "--model",
        o,
        "--json",
    ]);
    assert!(v["success"].is_boolean());
    // hybrid: complete, whatever the (barely trained) model does
    for index in ["0", "1", "2"] {
        let v = json(&[
            "plan",
            "--problems",
            s,
            "--index",
            index,
            "--planner",
            "hybrid",
            "--budget",
            "5",
            "--model",
            o,
            "--json",
        ]);
        assert_eq!(v["success"], true, "{v}");
        assert_eq!(v["planner"], "hybrid", "{v}");
    }
    // another environment's sets are refused in one line
    let other = dir.join("other");
    fails_with_one_line(
        &[
            "train",
            "--env",
            "kuka7",
            "--train",
            s,
            "--epochs",
            "1",
            "--out",
            other.to_str().unwrap(),
        ],
        "not `kuka7`",
    );
    // several sets train together, in the order given: here roadmaps of two sizes
    let larger = dir.join("larger.dps");
    let l = larger.to_str().unwrap();
    generate_sized(&larger, ["3", "8", "250", "25"], &[]);
    let mixed = dir.join("mixed");
    let both = format!("{s},{l}");
    let train_on = |sets: &str| {
        dynaplan(&[
            "train",
            "--env",
            "2arms",
            "--train",
            sets,
            "--epochs",
            "1",
            "--max-loops",
            "2",
            "--quiet",
            "--out",
            mixed.to_str().unwrap(),
        ])
    };
    let r = train_on(&both);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let said = String::from_utf8_lossy(&r.stdout);
    assert!(said.contains("demonstrations of 7 problems"), "{said}");
    std::fs::remove_file(mixed.with_extension("json")).unwrap();
    std::fs::remove_file(mixed.with_extension("train.json")).unwrap();
    let gone = dir.join("gone.dps");
    let r = train_on(&format!("{s},{}", gone.display()));
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("gone.dps") && err.trim().lines().count() == 1,
        "{err}"
    );
    // a trained model is not replaced without --resume
    let before = std::fs::read(dir.join("model.bpk")).unwrap();
    let mut again = base.to_vec();
    again.extend_from_slice(&["--epochs", "1"]);
    fails_with_one_line(&again, "a model is there already");
    assert_eq!(std::fs::read(dir.join("model.bpk")).unwrap(), before);
    // DAgger: cloning, then rounds that relabel and mine, resumable like the epochs
    let dagger = dir.join("dagger");
    let d = dagger.to_str().unwrap();
    let with_out = |extra: &[&str]| {
        let mut args = base.to_vec();
        let at = args.iter().position(|a| *a == o).unwrap();
        args[at] = d;
        args.extend_from_slice(extra);
        let r = dynaplan(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout).into_owned()
    };
    let schedule = ["--epochs", "1", "--round-epochs", "1", "--mine", s];
    let one = with_out(&[&schedule[..], &["--dagger-rounds", "1"]].concat());
    assert!(one.contains("DAgger round 1: the model solved"), "{one}");
    assert!(one.contains("epoch 2: loss"), "{one}");
    assert!(
        dir.join("dagger-bc.json").exists(),
        "the behaviour-cloning model is kept"
    );
    let mut changed = base.to_vec();
    let at = changed.iter().position(|a| *a == o).unwrap();
    changed[at] = d;
    changed.extend_from_slice(&["--epochs", "1", "--round-epochs", "2", "--mine", s]);
    changed.extend_from_slice(&["--dagger-rounds", "2", "--resume"]);
    fails_with_one_line(&changed, "--round-epochs 1, not 2");
    let two = with_out(&[&schedule[..], &["--dagger-rounds", "2", "--resume"]].concat());
    assert!(
        two.contains("DAgger round 2:")
            && two.contains("epoch 3: loss")
            && !two.contains("round 1:"),
        "{two}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shards_merge_into_the_whole_set_and_the_whole_evaluation() {
    let dir = scratch("shards");
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let generate = |out: &str, extra: &[&str]| {
        let mut args = vec![
            "generate",
            "--env",
            "2arms",
            "--count",
            "7",
            "--seed",
            "9",
            "--vertices",
            "100",
            "--k",
            "10",
            "--quiet",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        let o = dynaplan(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let full = path("full.dps");
    generate(&full, &[]);
    let shards: Vec<String> = (0..3).map(|i| path(&format!("s{i}.dps"))).collect();
    for (i, s) in shards.iter().enumerate().rev() {
        generate(s, &["--shard", &format!("{i}/3")]);
    }
    let merged = path("merged.dps");
    let o = dynaplan(&[
        "merge", &shards[2], &shards[0], &shards[1], "--out", &merged,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(&full).unwrap(),
        std::fs::read(&merged).unwrap(),
        "the merged shards are the set one job makes"
    );
    fails_with_one_line(
        &["merge", &shards[0], &shards[1], "--out", &path("x.dps")],
        "shard 2/3 is missing",
    );
    fails_with_one_line(
        &[
            "generate",
            "--env",
            "2arms",
            "--shard",
            "3/3",
            "--out",
            &path("y.dps"),
        ],
        "not of the form I/N",
    );
    // evaluation: two slices of the whole set merge into the whole evaluation
    let planners = "sipp,dijkstra-h";
    let whole = json(&[
        "eval",
        "--problems",
        &full,
        "--planners",
        planners,
        "--json",
        "--quiet",
    ]);
    let logs: Vec<String> = (0..2).map(|i| path(&format!("r{i}.json"))).collect();
    for (i, log) in logs.iter().enumerate() {
        json(&[
            "eval",
            "--problems",
            &full,
            "--planners",
            planners,
            "--shard",
            &format!("{i}/2"),
            "--runs",
            log,
            "--json",
            "--quiet",
        ]);
    }
    let merged = json(&["merge", &logs[1], &logs[0], "--json"]);
    assert_eq!(merged["problems"], whole["problems"]);
    for p in ["sipp", "dijkstra-h"] {
        for k in [
            "success_rate",
            "success_rate_std",
            "collision_checks",
            "edge_checks",
            "path_time_ratio",
        ] {
            assert_eq!(merged["planners"][p][k], whole["planners"][p][k], "{p} {k}");
        }
    }
    fails_with_one_line(&["merge", &logs[0]], "problems 3..7 are missing");
    // one planner of the merged log reports as an evaluation of that planner alone
    let alone = json(&[
        "eval",
        "--problems",
        &full,
        "--planners",
        "dijkstra-h",
        "--json",
        "--quiet",
    ]);
    let selected = json(&[
        "merge",
        &logs[0],
        &logs[1],
        "--planners",
        "dijkstra-h",
        "--json",
    ]);
    assert_eq!(selected["order"], alone["order"]);
    assert_ne!(
        selected["planners"]["dijkstra-h"]["collision_checks"],
        whole["planners"]["sipp"]["collision_checks"],
        "the selected runs are Dijkstra-H's, not SIPP's"
    );
    for k in ["success_rate", "collision_checks", "path_time_ratio"] {
        assert_eq!(
            selected["planners"]["dijkstra-h"][k], alone["planners"]["dijkstra-h"][k],
            "{k}"
        );
    }
    fails_with_one_line(
        &["merge", &logs[0], &logs[1], "--planners", "gnn-te"],
        "the run log has no planner `gnn-te`",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_draws_a_plan_and_refuses_a_missing_one() {
    let dir = scratch("render");
    let set = dir.join("set.dps");
    generate_small(&set, &[]);
    let (s, out) = (set.to_str().unwrap(), dir.join("plan.svg"));
    let o = dynaplan(&[
        "render",
        "--problems",
        s,
        "--index",
        "1",
        "--planner",
        "lazy-sipp",
        "--snapshots",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg"), "{svg}");
    assert_eq!(
        svg.matches(r#"class="snapshot""#).count(),
        3,
        "one view: planar arms"
    );
    fails_with_one_line(
        &[
            "render",
            "--problems",
            s,
            "--index",
            "9",
            "--out",
            out.to_str().unwrap(),
        ],
        "does not exist",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn continuous_time_is_the_default_and_its_plans_are_free_between_steps() {
    let dir = scratch("continuous");
    let set = dir.join("set.dps");
    generate_small(&set, &[]);
    let s = set.to_str().unwrap();
    let j = dir.join("p0.json");
    let o = dynaplan(&[
        "export",
        "--problems",
        s,
        "--index",
        "0",
        "--json",
        "--out",
        j.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exported: Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(exported["world"]["time_model"], "continuous");

    // every planner's plans, checked at 100 instants per step by the independent sampled check
    let e = json(&[
        "eval",
        "--problems",
        s,
        "--planners",
        "sipp,lazy-sipp,dijkstra-h,gnn-te,hybrid",
        "--substeps",
        "100",
        "--quiet",
        "--json",
    ]);
    for p in ["sipp", "lazy-sipp", "dijkstra-h", "gnn-te", "hybrid"] {
        let summary = &e["planners"][p];
        assert_eq!(summary["collide_between"], 0, "{p}: {summary}");
        assert_eq!(summary["invalid_plans"], 0, "{p}");
    }
    let sipp = &e["planners"]["sipp"];
    assert_eq!(sipp["success_rate"], 1.0);
    assert!(sipp["interval_checks"].as_f64().unwrap() > 0.0);

    // the paper's model stays selectable: no interval checks, the same problems still solved
    let d = json(&[
        "eval",
        "--problems",
        s,
        "--planners",
        "sipp",
        "--time-model",
        "discrete",
        "--quiet",
        "--json",
    ]);
    assert_eq!(d["planners"]["sipp"]["success_rate"], 1.0);
    assert_eq!(d["planners"]["sipp"]["interval_checks"], 0.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_cut_set_is_refused_unless_its_readable_part_is_asked_for() {
    let dir = scratch("cut-set");
    let set = dir.join("set.dps");
    generate_small(&set, &[]);
    let bytes = std::fs::read(&set).unwrap();
    let cut = dir.join("cut.dps");
    std::fs::write(&cut, &bytes[..bytes.len() - 50]).unwrap();
    let c = cut.to_str().unwrap();
    fails_with_one_line(
        &["eval", "--problems", c, "--planners", "sipp", "--quiet"],
        "3 problems before it are readable",
    );
    fails_with_one_line(&["plan", "--problems", c, "--index", "0"], "cut off");
    let e = dynaplan(&[
        "eval",
        "--problems",
        c,
        "--planners",
        "sipp",
        "--quiet",
        "--json",
        "--allow-truncated",
    ]);
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    let v: Value = serde_json::from_slice(&e.stdout).unwrap();
    assert_eq!(v["problems"], 3);
    assert!(String::from_utf8_lossy(&e.stderr).contains("3 whole problems"));
    // a damaged length field in the first record: an error even with --allow-truncated
    let header_len = u32::from_le_bytes(bytes[22..26].try_into().unwrap()) as usize;
    let mut bad = bytes.clone();
    bad[22 + 8 + header_len + 3] ^= 0x40;
    let damaged = dir.join("damaged.dps");
    std::fs::write(&damaged, &bad).unwrap();
    fails_with_one_line(
        &[
            "eval",
            "--problems",
            damaged.to_str().unwrap(),
            "--allow-truncated",
            "--quiet",
        ],
        "length is damaged",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn outputs_never_overwrite_inputs() {
    let dir = scratch("overwrite");
    let set = dir.join("set.dps");
    generate_small(&set, &[]);
    let s = set.to_str().unwrap();
    let before = std::fs::read(&set).unwrap();
    // the same file by another path, and through a hard link
    let alias = format!(
        "{}/../{}/set.dps",
        dir.display(),
        dir.file_name().unwrap().to_str().unwrap()
    );
    let link = dir.join("link.dps");
    std::fs::hard_link(&set, &link).unwrap();
    let l = link.to_str().unwrap();
    for args in [
        vec![
            "export",
            "--problems",
            s,
            "--index",
            "0",
            "--json",
            "--out",
            s,
        ],
        vec![
            "export",
            "--problems",
            s,
            "--index",
            "0",
            "--json",
            "--out",
            &alias,
        ],
        vec![
            "eval",
            "--problems",
            s,
            "--planners",
            "sipp",
            "--quiet",
            "--runs",
            l,
        ],
        vec![
            "eval",
            "--problems",
            s,
            "--planners",
            "sipp",
            "--quiet",
            "--ompl-log",
            s,
        ],
        vec![
            "eval",
            "--problems",
            s,
            "--planners",
            "sipp",
            "--quiet",
            "--plot",
            s,
        ],
        vec!["render", "--problems", s, "--index", "0", "--out", s],
        vec!["merge", s, l, "--out", s],
    ] {
        fails_with_one_line(&args, "refusing to overwrite it");
        assert_eq!(std::fs::read(&set).unwrap(), before, "{args:?}");
    }
    // import onto its own JSON
    let j = dir.join("p.json");
    let o = dynaplan(&[
        "export",
        "--problems",
        s,
        "--index",
        "0",
        "--json",
        "--out",
        j.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read(&j).unwrap();
    fails_with_one_line(
        &["import", j.to_str().unwrap(), "--out", j.to_str().unwrap()],
        "refusing to overwrite it",
    );
    assert_eq!(std::fs::read(&j).unwrap(), text);
    // an output that cannot be written is found before the work, and named
    let nowhere = dir.join("no-such-dir").join("runs.json");
    let n = nowhere.to_str().unwrap();
    for args in [
        vec![
            "eval",
            "--problems",
            s,
            "--planners",
            "sipp",
            "--quiet",
            "--runs",
            n,
        ],
        vec!["render", "--problems", s, "--index", "0", "--out", n],
        vec![
            "export",
            "--problems",
            s,
            "--index",
            "0",
            "--json",
            "--out",
            n,
        ],
    ] {
        fails_with_one_line(&args, &format!("{n}: cannot write here"));
    }
    // outputs go through a temporary file: none is left behind
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn careless_options_are_refused_and_empty_shards_merge() {
    let dir = scratch("careless");
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // `generate` of three small 2arms problems into `out`, with `extra` options
    fn generate_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut args = vec![
            "generate",
            "--env",
            "2arms",
            "--count",
            "3",
            "--seed",
            "1",
            "--vertices",
            "60",
            "--quiet",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        args
    }
    let generate = |out: &str, extra: &[&str]| dynaplan(&generate_args(out, extra));
    let (set, x) = (path("set.dps"), path("x.dps"));
    assert!(generate(&set, &["--k", "8"]).status.success());
    let refused = |extra: &[&str], needle: &str| {
        fails_with_one_line(&generate_args(&x, extra), needle);
    };
    refused(&["--k", "8", "--radius", "1"], "give one");
    refused(&["--radius", "0"], "radius 0 must be a positive number");
    refused(&["--radius", "NaN"], "must be a positive number");
    refused(
        &["--waypoints", "1000000000"],
        "more than the limit of 10000",
    );
    fails_with_one_line(
        &["eval", "--problems", &set, "--groups", "0"],
        "--groups must be at least 1",
    );
    fails_with_one_line(
        &[
            "robot",
            "inspect",
            dynaplan_scenario::fixtures::fixture("robots/kuka_iiwa/model.urdf")
                .to_str()
                .unwrap(),
            "--freeze",
            "lbr_iiwa_joint_7=0",
            "--freeze",
            "lbr_iiwa_joint_7=1",
        ],
        "more than once",
    );
    // an argument of 100,000 characters is not echoed whole
    let long = "x".repeat(100_000);
    let out = dynaplan(&["plan", "--problems", &set, "--planner", &long]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.len() < 2_000 && err.contains("characters left out"),
        "{}",
        err.len()
    );
    // more shards than problems: the empty ones evaluate to empty run logs that merge
    let mut logs = Vec::new();
    for i in 0..5 {
        let (shard, log) = (path(&format!("s{i}.dps")), path(&format!("s{i}.json")));
        let spec = format!("{i}/5");
        assert!(
            generate(&shard, &["--k", "8", "--shard", &spec])
                .status
                .success()
        );
        let r = dynaplan(&[
            "eval",
            "--problems",
            &shard,
            "--planners",
            "sipp",
            "--runs",
            &log,
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        logs.push(log);
    }
    let mut merge = vec!["merge", "--json"];
    merge.extend(logs.iter().map(String::as_str));
    let merged = json(&merge);
    let whole = json(&["eval", "--problems", &set, "--planners", "sipp", "--json"]);
    assert_eq!(merged["problems"], 3);
    assert_eq!(merged["problems"], whole["problems"]);
    std::fs::remove_dir_all(&dir).ok();
}
