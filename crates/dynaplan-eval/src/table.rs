//! A plain-text table of an [`EvalReport`].

use crate::metrics::EvalReport;

fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{:.1}%", 100.0 * v))
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The report as an aligned text table, planners in the order given.
pub fn render(report: &EvalReport) -> String {
    let header = [
        "planner",
        "success",
        "± std",
        "time ratio",
        "coll. checks",
        "(own succ.)",
        "edge checks",
        "paper unit",
        "decisions",
        "expanded",
        "between",
        "wall ms",
        "wall ms (median, all)",
    ];
    let mut rows: Vec<Vec<String>> = vec![header.iter().map(|s| s.to_string()).collect()];
    for name in &report.order {
        let s = &report.planners[name];
        rows.push(vec![
            name.clone(),
            pct(Some(s.success_rate)),
            pct(s.success_rate_std),
            pct(s.path_time_ratio),
            num(s.collision_checks, 1),
            num(s.collision_checks_own, 1),
            num(s.edge_checks, 1),
            num(s.paper_checks, 1),
            num(s.decisions, 1),
            num(s.expanded_states, 1),
            s.collide_between.map_or("-".into(), |n| n.to_string()),
            num(s.wall_ms, 3),
            num(s.wall_ms_median, 3),
        ]);
    }
    let widths: Vec<usize> = (0..header.len())
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = format!(
        "{}: {} problems, {} solved by every planner (checks, expansions and mean wall time are over those; \"own succ.\": over the planner's own successes)\n",
        report.env, report.problems, report.common_successes
    );
    for (i, r) in rows.iter().enumerate() {
        let line: Vec<String> = r
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (cell, w))| {
                if c == 0 {
                    format!("{cell:<w$}")
                } else {
                    format!("{cell:>w$}")
                }
            })
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
        if i == 0 {
            out.push_str(&"-".repeat(widths.iter().sum::<usize>() + 2 * (widths.len() - 1)));
            out.push('\n');
        }
    }
    for name in &report.order {
        let s = &report.planners[name];
        if s.invalid_plans > 0 {
            out.push_str(&format!(
                "warning: {name} returned {} invalid plans\n",
                s.invalid_plans
            ));
        }
    }
    out
}
