//! A planner name's variant is an option (issue 33): `gnn-te-bt` is `gnn-te` with
//! `backtracking = history`, `gnn-te-dfs` with `dfs`, `gnn-te-bc` with `model_variant = bc`,
//! `dijkstra-h-bt` is `dijkstra-h` with `history`; an option given overrides what the name says.

mod common;

use common::{hard_problem, problem};
use dynaplan_core::{Backtracking, PlannerRegistry, PlannerSettings, run_planner};

fn registry() -> PlannerRegistry {
    let mut registry = dynaplan_sipp::registry();
    dynaplan_gnn::register(&mut registry);
    registry
}

fn with(backtracking: Option<&str>, variant: Option<&str>) -> PlannerSettings {
    PlannerSettings {
        backtracking: backtracking.map(|b| b.parse().unwrap()),
        model_variant: variant.map(str::to_string),
        ..PlannerSettings::for_env("2arms")
    }
}

#[test]
fn each_named_variant_is_its_base_planner_with_the_option() {
    let registry = registry();
    let plain = with(None, None);
    let pairs = [
        ("gnn-te-bt", "gnn-te", with(Some("history"), None)),
        ("gnn-te-dfs", "gnn-te", with(Some("dfs"), None)),
        ("gnn-te-bc", "gnn-te", with(None, Some("bc"))),
        ("gnn-te", "gnn-te-bt", with(Some("none"), None)),
        ("dijkstra-h-bt", "dijkstra-h", with(Some("history"), None)),
        ("dijkstra-h-dfs", "dijkstra-h", with(Some("dfs"), None)),
        ("dijkstra-h", "dijkstra-h-dfs", with(Some("none"), None)),
        ("hybrid", "hybrid", with(None, Some("fast"))),
    ];
    // hard problems: Dijkstra-H fails there, so backtracking has dead ends to recover from
    let mut problems: Vec<_> = (0..4)
        .map(|s| hard_problem("2arms", 150, 12, 40 + s))
        .collect();
    problems.push(problem("2arms", 150, 12, 7));
    let mut differ = 0;
    for (named, base, settings) in &pairs {
        let a = registry.make(named, &plain).unwrap();
        let b = registry.make(base, settings).unwrap();
        assert_eq!(a.name(), b.name(), "{named} against {base} with options");
        for p in &problems {
            let (x, y) = (run_planner(a.as_ref(), p), run_planner(b.as_ref(), p));
            assert_eq!(x.result, y.result, "{named} against {base} with options");
            assert_eq!(x.stats.edge_checks, y.stats.edge_checks, "{named}");
        }
        // the option changes the base planner's plans somewhere (else the test proves nothing)
        let base_plain = registry.make(base, &plain).unwrap();
        if problems
            .iter()
            .any(|p| run_planner(base_plain.as_ref(), p).stats != run_planner(b.as_ref(), p).stats)
        {
            differ += 1;
        }
    }
    assert!(
        differ >= 5,
        "only {differ} options changed their base planner"
    );
}

#[test]
fn backtracking_reads_and_writes_as_the_command_line_writes_it() {
    for (text, rule) in [
        ("none", Backtracking::None),
        ("history", Backtracking::PAPER),
        ("history:2", Backtracking::Stack { push: 2 }),
        ("dfs", Backtracking::DEPTH_FIRST),
        ("dfs:3", Backtracking::DepthFirst { top_k: 3 }),
    ] {
        assert_eq!(text.parse::<Backtracking>(), Ok(rule));
        assert_eq!(rule.to_string(), text);
    }
    for bad in ["", "stack", "dfs:0", "dfs:x", "none:3"] {
        assert!(bad.parse::<Backtracking>().is_err(), "{bad}");
    }
    let err = registry()
        .make("gnn-te", &with(None, Some("tiny")))
        .err()
        .expect("an unknown variant is refused")
        .to_string();
    assert!(err.contains("unknown model variant `tiny`"), "{err}");
}
