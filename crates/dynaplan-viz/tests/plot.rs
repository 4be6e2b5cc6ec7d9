//! The overall-performance figure: one bar per planner, environment and metric that has a
//! value, and a clear error for nothing to plot.

use dynaplan_core::PlanStats;
use dynaplan_eval::{Run, summarise};
use dynaplan_viz::plot_reports;

fn run(success: bool, duration: Option<usize>, checks: u64) -> Run {
    let stats = PlanStats {
        collision_checks: checks,
        edge_checks: 1,
        paper_checks: 1,
        interval_checks: 0,
        distance_queries: 0,
        expanded_states: 1,
        wall_ms: 1.0,
    };
    match (success, duration) {
        (true, Some(d)) => Run::solved(d, d, stats),
        _ => Run::failed(dynaplan_core::PlanFailure::NoPath, stats),
    }
}

#[test]
fn every_value_is_a_bar() {
    let names = ["sipp".to_string(), "gnn-te".to_string()];
    let report = |env: &str| {
        let runs = vec![
            vec![run(true, Some(10), 40_000), run(true, Some(12), 41_000)],
            vec![run(true, Some(11), 30), run(false, None, 80)],
        ];
        summarise(env, &names, &runs, &[Some(10), Some(12)], 2, 0)
    };
    let svg = plot_reports(&[report("2arms"), report("kuka7")], "random").unwrap();
    assert!(svg.contains("<svg") && svg.contains("random"));
    for label in ["2arms", "kuka7", "sipp", "gnn-te", "success rate"] {
        assert!(svg.contains(label), "{label}");
    }
    // 2 environments × 2 planners × 3 metrics bars, plus the legend swatches and backgrounds
    let rects = svg.matches("<rect").count();
    assert!(rects >= 2 * 2 * 3 + 2, "{rects} rectangles");
    assert!(plot_reports(&[], "x").is_err());
}
