//! Planners over a problem set, as `dynaplan eval` runs them, into one record per (problem,
//! planner): a list of dicts that `pandas.DataFrame(records)` takes as it is.

use std::path::PathBuf;

use dynaplan_core::{PlannerSettings, run_planner};
use dynaplan_eval::run::Run;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::library;
use crate::planning::{in_pool, put_stats};
use crate::problems::PyProblemSet;

/// One run, judged, with what its record reports besides.
struct Judged {
    problem: usize,
    planner: String,
    run: Run,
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

/// Every planner on every problem.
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
    in_pool(threads, || {
        loaded
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, l)| {
                made.iter().map(move |planner| Judged {
                    problem: i,
                    planner: planner.name().to_string(),
                    run: Run::judge(&l.problem, run_planner(planner.as_ref(), &l.problem)),
                    optimal: l.sipp_arrival,
                    start_time: l.problem.start_time(),
                })
            })
            .collect()
    })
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
    d.set_item("optimal", j.optimal)?;
    let ratio = match (duration, j.optimal) {
        (Some(n), Some(o)) if o > j.start_time => Some(n as f64 / (o - j.start_time) as f64),
        _ => None,
    };
    d.set_item("path_time_ratio", ratio)?;
    d.set_item("failure", j.run.failure())?;
    put_stats(&d, &j.run.stats)?;
    Ok(d)
}
