//! OMPL's benchmark log format, so that OMPL's `ompl_benchmark_statistics.py` turns an
//! evaluation into the SQLite database that Planner Arena plots.
//!
//! One log is one experiment (an environment's problem set); each planner is one block whose
//! runs are the problems, in order, with the properties `time REAL` (seconds), `solved
//! BOOLEAN`, `valid BOOLEAN`, `collision checks INTEGER`, `edge checks INTEGER`, `expanded
//! states INTEGER`, `arrival time REAL` (steps from the start; `nan` without a plan),
//! `path time ratio REAL` (against the optimum, `nan` where unknown) and `problem INTEGER` (the
//! problem's index in its set).

use std::io::{self, Write};

use crate::run::Run;

/// What the log's header says about the experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct OmplExperiment {
    /// Experiment name (spaces become `_`: the format takes one word).
    pub name: String,
    /// Machine the runs were made on (one word).
    pub host: String,
    /// When the evaluation started, as text.
    pub date: String,
    /// Free text describing the set-up (problem set, planners, settings).
    pub setup: String,
    /// Seed of the problem set.
    pub seed: u64,
    /// Wall time of the whole evaluation in seconds.
    pub total_seconds: f64,
    /// Index in its set of the first problem evaluated (non-zero for a shard).
    pub first_problem: usize,
}

/// One word for the format: whitespace becomes `_`, an empty word `unknown`.
fn word(s: &str) -> String {
    let w: String = s
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    if w.is_empty() { "unknown".into() } else { w }
}

/// A number as the format reads it (`nan` for none).
fn real(x: Option<f64>) -> String {
    x.filter(|v| v.is_finite())
        .map_or_else(|| "nan".into(), |v| format!("{v}"))
}

/// Writes the runs `runs[p][i]` of `planners[p]` on problem `i` as one OMPL experiment;
/// `optimal[i]` is the optimal arrival of problem `i` (for the path time ratio), if known.
pub fn write_ompl_log(
    out: &mut impl Write,
    experiment: &OmplExperiment,
    planners: &[String],
    runs: &[Vec<Run>],
    optimal: &[Option<usize>],
) -> io::Result<()> {
    let problems = runs.first().map_or(0, Vec::len);
    writeln!(out, "dynaplan version {}", word(env!("CARGO_PKG_VERSION")))?;
    writeln!(out, "Experiment {}", word(&experiment.name))?;
    writeln!(out, "Running on {}", word(&experiment.host))?;
    writeln!(out, "Starting at {}", experiment.date.trim())?;
    writeln!(out, "<<<|")?;
    for line in experiment.setup.lines() {
        // a line starting with the closing token would end the block early
        let line = line.strip_prefix("|>>>").unwrap_or(line);
        writeln!(out, "{line}")?;
    }
    writeln!(out, "|>>>")?;
    writeln!(out, "{} is the random seed", experiment.seed)?;
    writeln!(out, "0 seconds per run")?;
    writeln!(out, "0 MB per run")?;
    writeln!(out, "{problems} runs per planner")?;
    writeln!(
        out,
        "{} seconds spent to collect the data",
        real(Some(experiment.total_seconds))
    )?;
    writeln!(out, "0 enum types")?;
    writeln!(out, "{} planners", planners.len())?;
    for (name, planner_runs) in planners.iter().zip(runs) {
        writeln!(out, "{}", word(name))?;
        writeln!(out, "0 common properties")?;
        let properties = [
            "time REAL",
            "solved BOOLEAN",
            "valid BOOLEAN",
            "collision checks INTEGER",
            "edge checks INTEGER",
            "expanded states INTEGER",
            "arrival time REAL",
            "path time ratio REAL",
            "problem INTEGER",
        ];
        writeln!(out, "{} properties for each run", properties.len())?;
        for p in properties {
            writeln!(out, "{p}")?;
        }
        writeln!(out, "{} runs", planner_runs.len())?;
        for (i, r) in planner_runs.iter().enumerate() {
            let ratio = match (r.duration(), optimal.get(i).copied().flatten()) {
                (Some(d), Some(o)) if o > 0 => Some(d as f64 / o as f64),
                _ => None,
            };
            writeln!(
                out,
                "{}; {}; {}; {}; {}; {}; {}; {}; {}; ",
                real(Some(r.stats.wall_ms / 1e3)),
                u8::from(r.success()),
                u8::from(!r.invalid_plan()),
                r.stats.collision_checks,
                r.stats.edge_checks,
                r.stats.expanded_states,
                real(r.duration().map(|d| d as f64)),
                real(ratio),
                experiment.first_problem + i
            )?;
        }
        writeln!(out, ".")?;
    }
    Ok(())
}

/// `seconds` since the Unix epoch as `YYYY-MM-DD HH:MM:SS` (UTC).
pub fn utc_date(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64;
    let rem = seconds % 86_400;
    // civil date from days since 1970-01-01 (proleptic Gregorian)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynaplan_core::PlanStats;

    #[test]
    fn dates_are_civil_utc() {
        assert_eq!(utc_date(0), "1970-01-01 00:00:00");
        assert_eq!(utc_date(951_782_400), "2000-02-29 00:00:00");
        assert_eq!(utc_date(1_797_202_915), "2026-12-13 23:01:55");
    }

    #[test]
    fn the_log_has_one_block_per_planner_and_one_line_per_run() {
        let run = |success: bool, duration: Option<usize>| {
            let stats = PlanStats {
                collision_checks: 7,
                edge_checks: 2,
                paper_checks: 2,
                interval_checks: 0,
                distance_queries: 0,
                expanded_states: 3,
                wall_ms: 1.5,
            };
            match (success, duration) {
                (true, Some(d)) => Run::solved(d, d / 4, stats),
                _ => Run::failed(dynaplan_core::PlanFailure::NoPath, stats),
            }
        };
        let runs = vec![
            vec![run(true, Some(10)), run(true, Some(12))],
            vec![run(true, Some(11)), run(false, None)],
        ];
        let mut out = Vec::new();
        let experiment = OmplExperiment {
            name: "2arms random".into(),
            host: "".into(),
            date: utc_date(0),
            setup: "set.dps\n|>>> not an end".into(),
            seed: 1,
            total_seconds: 0.25,
            first_problem: 0,
        };
        write_ompl_log(
            &mut out,
            &experiment,
            &["sipp".into(), "gnn-te".into()],
            &runs,
            &[Some(10), Some(12)],
        )
        .unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("Experiment 2arms_random\n"));
        assert!(text.contains("Running on unknown\n"));
        assert_eq!(text.matches("|>>>").count(), 1, "{text}");
        assert!(text.contains("2 planners\nsipp\n0 common properties\n9 properties"));
        assert!(
            text.contains("0.0015; 1; 1; 7; 2; 3; 11; 1.1; 0; \n"),
            "{text}"
        );
        assert!(
            text.contains("0.0015; 0; 1; 7; 2; 3; nan; nan; 1; \n"),
            "{text}"
        );
        assert_eq!(text.matches("\n.\n").count(), 2);
    }
}
