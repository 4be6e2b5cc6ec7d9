//! Planners over a problem set, as `dynaplan eval` runs them, into one record per (problem,
//! planner): a list of dicts that `pandas.DataFrame(records)` takes as it is.

use std::path::PathBuf;

use dynaplan_core::{PlannerSettings, run_planner};
use dynaplan_eval::run::Run;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::library;
use crate::planning::in_pool;
use crate::problems::PyProblemSet;

/// Runs each planner of `planners` on each problem of `problems` (in parallel over problems,
/// on all cores or `threads`; the GIL is released) and judges every plan with the validator.
/// One record per run: `problem` (index), `seed` (the problem's own seed: it names the problem
/// across shards), `planner`, `success`, `arrival`, `duration`,
/// `optimal` (SIPP's arrival when the set stores it), `path_time_ratio`, `failure`, and the
/// stats (`collision_checks`, `edge_checks`, `paper_checks`, `expanded_states`, `wall_ms`).
#[pyfunction]
#[pyo3(signature = (problems, planners, model=None, threads=None))]
pub fn evaluate<'py>(
    py: Python<'py>,
    problems: &PyProblemSet,
    planners: Vec<String>,
    model: Option<PathBuf>,
    threads: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let env = problems.header.env.clone();
    let runs = py
        .detach(
            || -> Result<Vec<(usize, String, Run, Option<usize>, usize)>, String> {
                let settings = PlannerSettings {
                    model,
                    ..PlannerSettings::for_env(env)
                };
                let registry = dynaplan::planners();
                let made = planners
                    .iter()
                    .map(|n| registry.make(n, &settings).map_err(|e| e.to_string()))
                    .collect::<Result<Vec<_>, _>>()?;
                let loaded = problems.load_all()?;
                in_pool(threads, || {
                    loaded
                        .par_iter()
                        .enumerate()
                        .flat_map_iter(|(i, l)| {
                            made.iter().map(move |planner| {
                                let outcome = run_planner(planner.as_ref(), &l.problem);
                                let run = Run::judge(&l.problem, outcome);
                                (
                                    i,
                                    planner.name().to_string(),
                                    run,
                                    l.optimal_arrival,
                                    l.problem.start_time(),
                                )
                            })
                        })
                        .collect()
                })
            },
        )
        .map_err(library)?;
    runs.into_iter()
        .map(|(i, name, run, optimal, t0)| {
            let d = PyDict::new(py);
            d.set_item("problem", i)?;
            d.set_item("seed", problems.specs[i].seed)?;
            d.set_item("planner", name)?;
            d.set_item("success", run.success())?;
            d.set_item("duration", run.duration())?;
            d.set_item("arrival", run.duration().map(|n| n + t0))?;
            d.set_item("optimal", optimal)?;
            let ratio = match (run.duration(), optimal) {
                (Some(n), Some(o)) if o > t0 => Some((n as f64) / ((o - t0) as f64)),
                _ => None,
            };
            d.set_item("path_time_ratio", ratio)?;
            d.set_item("failure", run.failure())?;
            let s = &run.stats;
            d.set_item("collision_checks", s.collision_checks)?;
            d.set_item("edge_checks", s.edge_checks)?;
            d.set_item("paper_checks", s.paper_checks)?;
            d.set_item("expanded_states", s.expanded_states)?;
            d.set_item("wall_ms", s.wall_ms)?;
            Ok(d)
        })
        .collect()
}
