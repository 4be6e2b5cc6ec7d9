//! Planners over a problem set, as `dynaplan eval` runs them, into one record per (problem,
//! planner): a list of dicts that `pandas.DataFrame(records)` takes as it is.

use std::path::PathBuf;

use dynaplan_core::PlannerSettings;
use dynaplan_eval::run::Run;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::library;
use crate::planning::{in_pool, put_stats};
use crate::problems::PyProblemSet;

/// One run, judged, with what its record reports besides.
struct Judged {
    problem: usize,
    planner: String,
    run: Run,
    /// SIPP's optimal duration (steps from the start time), when the set stores it.
    optimal: Option<usize>,
    start_time: usize,
}

/// Runs each planner of `planners` on each problem of `problems` (in parallel over problems,
/// on all cores or `threads`; the GIL is released) and judges every plan with the validator.
/// One record per run: `problem` (index), `seed` (the problem's own seed: it names the problem
/// across shards), `planner`, `success`, `arrival`, `duration`, `optimal` (SIPP's arrival when
/// the set stores it), `path_time_ratio`, `failure`, and the stats (`collision_checks`,
/// `edge_checks`, `paper_checks`, `interval_checks`, `distance_queries`, `expanded_states`,
/// `wall_ms`).
#[pyfunction]
#[pyo3(signature = (problems, planners, model=None, threads=None))]
pub fn evaluate<'py>(
    py: Python<'py>,
    problems: &PyProblemSet,
    planners: Vec<String>,
    model: Option<PathBuf>,
    threads: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let settings = PlannerSettings {
        model,
        ..PlannerSettings::for_env(problems.header.env.clone())
    };
    let judged = py
        .detach(|| run_all(problems, &planners, &settings, threads))
        .map_err(library)?;
    judged
        .into_iter()
        .map(|j| record(py, problems, j))
        .collect()
}

/// Every planner on every problem, by eval's own loop ([`dynaplan_eval::run::run_all`]),
/// problem by problem.
fn run_all(
    problems: &PyProblemSet,
    planners: &[String],
    settings: &PlannerSettings,
    threads: Option<usize>,
) -> Result<Vec<Judged>, String> {
    let registry = dynaplan::planners();
    let made = planners
        .iter()
        .map(|n| registry.make(n, settings).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let loaded = problems.load_all()?;
    let instances: Vec<_> = loaded.iter().map(|l| l.problem.clone()).collect();
    let runs = in_pool(threads, || {
        dynaplan_eval::run::run_all(&instances, &made, &|_| {})
    })?;
    let mut judged = Vec::with_capacity(loaded.len() * made.len());
    for (i, l) in loaded.iter().enumerate() {
        let start = l.problem.start_time();
        for (p, planner) in made.iter().enumerate() {
            judged.push(Judged {
                problem: i,
                planner: planner.name().to_string(),
                run: runs[p][i].clone(),
                optimal: l.sipp_arrival.map(|o| o.saturating_sub(start)),
                start_time: start,
            });
        }
    }
    Ok(judged)
}

/// The record of one run.
fn record<'py>(
    py: Python<'py>,
    problems: &PyProblemSet,
    j: Judged,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let duration = j.run.duration();
    d.set_item("problem", j.problem)?;
    d.set_item("seed", problems.specs[j.problem].seed)?;
    d.set_item("planner", j.planner)?;
    d.set_item("success", j.run.success())?;
    d.set_item("duration", duration)?;
    d.set_item("arrival", duration.map(|n| n + j.start_time))?;
    d.set_item("optimal", j.optimal.map(|o| o + j.start_time))?;
    d.set_item("path_time_ratio", j.run.path_time_ratio(j.optimal))?;
    d.set_item("failure", j.run.failure())?;
    put_stats(&d, &j.run.stats)?;
    Ok(d)
}
