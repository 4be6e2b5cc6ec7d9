//! Your own robot in your own moving world from a scene file: `dynaplan plan --scene` plans the
//! Panda workcell with SIPP and lazy SIPP, the trajectory it writes passes an independent check
//! (a Python script reading the URDF and the scene itself, and parry's distance to every
//! obstacle at and between the samples), the learned planners refuse clearly, and
//! `dynaplan render` draws it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dynaplan_scenario::{ArmLibrary, SceneFile};
use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn scene() -> PathBuf {
    root().join("fixtures/scenes/panda_workcell.toml")
}

fn dynaplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynaplan"))
        .args(args)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynaplan-scene-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn plan_json(planner: &str, trajectory: &Path) -> Value {
    let s = scene();
    let out = dynaplan(&[
        "plan",
        "--scene",
        s.to_str().unwrap(),
        "--planner",
        planner,
        "--json",
        "--trajectory",
        trajectory.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn python_check(trajectory: &Path) -> Output {
    Command::new("python3")
        .arg(root().join("benches/check_trajectory.py"))
        .arg(scene())
        .arg(trajectory)
        .output()
        .expect("python3 runs the independent trajectory check")
}

/// The CSV's samples: (step, positions).
fn samples(csv: &str) -> Vec<(usize, Vec<f64>)> {
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let joints = header
        .split(',')
        .filter(|c| c.starts_with("panda_joint") && !c.ends_with("_velocity"))
        .count();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0] as usize, v[2..2 + joints].to_vec())
        })
        .collect()
}

#[test]
fn the_panda_workcell_plans_and_its_trajectory_passes_an_independent_check() {
    let dir = scratch("plan");
    let (sipp_csv, lazy_csv, lazy_json) = (
        dir.join("sipp.csv"),
        dir.join("lazy.csv"),
        dir.join("lazy.json"),
    );
    let sipp = plan_json("sipp", &sipp_csv);
    let lazy = plan_json("lazy-sipp", &lazy_csv);
    for r in [&sipp, &lazy] {
        assert_eq!(r["success"], true, "{r}");
        assert_eq!(r["valid"], true);
    }
    // both are optimal on the roadmap
    assert_eq!(sipp["arrival_time"], lazy["arrival_time"]);
    // the plan has to wait or detour: the direct edge-by-edge route is blocked at first
    assert!(sipp["arrival_time"].as_u64().unwrap() > 40, "{sipp}");
    plan_json("lazy-sipp", &lazy_json);
    let traj: Value = serde_json::from_str(&std::fs::read_to_string(&lazy_json).unwrap()).unwrap();
    assert_eq!(traj["joint_names"].as_array().unwrap().len(), 7);

    // the independent script: limits, velocities, continuity, start and goal
    for csv in [&sipp_csv, &lazy_csv] {
        let out = python_check(csv);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // ... which does catch a broken file: a joint pushed past its velocity limit
    let text = std::fs::read_to_string(&sipp_csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    let last = cells.len() - 1;
    cells[last] = "9.0".into();
    lines[1] = cells.join(",");
    let broken = dir.join("broken.csv");
    std::fs::write(&broken, lines.join("\n") + "\n").unwrap();
    assert!(!python_check(&broken).status.success());

    // collisions: the distance to every obstacle (parry's distance queries, not the checks the
    // planner made) is positive at every sample and at 8 instants between samples, each instant
    // a world of its own with the obstacles placed where they are then. (Not parry's
    // intersection test: on this plan it reports the ego's hand touching the other Panda's
    // link7 between steps 43 and 44 where parry's distance says 5.3 mm and a separating plane
    // of the two hulls' vertices leaves at least 3.2 mm.)
    let file = SceneFile::load(&scene()).unwrap();
    let world = file.world.build(&ArmLibrary::new()).unwrap();
    let instant = |time: f64| world.frozen_at(time).unwrap();
    let s = samples(&text);
    let mut closest = f64::INFINITY;
    for (k, (step, q)) in s.iter().enumerate() {
        let d = instant(*step as f64).clearance(q, 0).unwrap();
        assert!(d > 0.0, "sample {k} touches an obstacle");
        closest = closest.min(d);
        if let Some((_, next)) = s.get(k + 1) {
            for i in 1..8 {
                let f = i as f64 / 8.0;
                let mid: Vec<f64> = q.iter().zip(next).map(|(a, b)| a + f * (b - a)).collect();
                let d = instant(*step as f64 + f).clearance(&mid, 0).unwrap();
                assert!(d > 0.0, "touches between samples {k} and {}", k + 1);
                closest = closest.min(d);
            }
        }
    }
    // the plan passes close by: the check is not vacuous
    assert!(closest < 0.02, "{closest}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn learned_planners_say_no_model_fits_the_scene_and_bad_scenes_are_one_line() {
    let s = scene();
    let s = s.to_str().unwrap();
    for planner in ["gnn-te", "hybrid"] {
        let out = dynaplan(&["plan", "--scene", s, "--planner", planner]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("no shipped model fits a scene"), "{err}");
    }
    let dir = scratch("bad");
    let text = std::fs::read_to_string(scene()).unwrap();
    let cases = [
        (
            "noplan",
            text[..text.find("[plan]").unwrap()].to_string(),
            "no [plan] section",
        ),
        (
            "outside",
            text.replace(
                "goal = [1.3, 0.5, 0.0, -1.5,",
                "goal = [1.3, 0.5, 0.0, 1.5,",
            ),
            "outside the limits",
        ),
        (
            "badshape",
            text.replace("size = [0.16, 0.16, 0.16]", "size = [0.16, -1, 0.16]"),
            "box size y",
        ),
    ];
    for (name, body, needle) in cases {
        // the copy sits beside the original so that its relative paths resolve
        let path = root().join(format!(
            "fixtures/scenes/.test-{}-{name}.toml",
            std::process::id()
        ));
        std::fs::write(&path, body).unwrap();
        let out = dynaplan(&["plan", "--scene", path.to_str().unwrap()]);
        std::fs::remove_file(&path).unwrap();
        assert!(!out.status.success(), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_draws_the_scene_with_its_moving_box() {
    let dir = scratch("render");
    let html = dir.join("workcell.html");
    let out = dynaplan(&[
        "render",
        "--scene",
        scene().to_str().unwrap(),
        "--planner",
        "lazy-sipp",
        "--html",
        html.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = std::fs::read_to_string(&html).unwrap();
    // the obstacle arm and the moving box are drawn; the static mesh is an outline
    assert!(page.contains(r#""obstacles":2"#), "{}", &page[..400]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_panda_inspects_as_a_tree_and_the_command_writes_its_allow_list() {
    let urdf = root().join("fixtures/robots/franka_panda/panda.urdf");
    let urdf = urdf.to_str().unwrap();
    let out = dynaplan(&["robot", "inspect", urdf, "--json"]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 8);
    let links = v["links"].as_array().unwrap();
    let parent = |name: &str| {
        links.iter().find(|l| l["name"] == name).unwrap()["parent"]
            .as_str()
            .map(String::from)
    };
    assert_eq!(parent("panda_leftfinger").as_deref(), Some("panda_hand"));
    assert_eq!(parent("panda_rightfinger").as_deref(), Some("panda_hand"));
    assert_eq!(parent("panda_link0"), None);
    assert_eq!(v["joints"][0]["max_velocity"], 2.175);
    // a configuration outside the limits is one line
    let out = dynaplan(&["robot", "inspect", urdf, "--q", "0,0,0,2.5,0,0,0,0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("panda_joint4"), "{err}");
    // the allow list the command writes is the shipped one
    let dir = scratch("srdf");
    let srdf = dir.join("panda.srdf");
    let out = dynaplan(&[
        "robot",
        "allowed-collisions",
        urdf,
        "--out",
        srdf.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&srdf).unwrap(),
        std::fs::read_to_string(root().join("fixtures/robots/franka_panda/panda.srdf")).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
