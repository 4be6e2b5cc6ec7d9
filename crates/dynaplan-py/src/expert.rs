//! The expert's decisions for imitation: SIPP's optimal plan as one `(vertex, step, next)` label
//! per step, as `dynaplan train` labels it (per-step labels: an n-step wait is n waits).

use dynaplan_core::run_planner;
use dynaplan_gnn::{GraphInput, decisions};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use crate::errors::library;
use crate::problems::PyProblem;

/// `[m, 3]` int64: SIPP's decisions on `problem`, one row `(vertex, step, next_vertex)` per step
/// from the start to the goal (`next_vertex == vertex` for a wait). Raises `DynaplanError` when
/// SIPP finds no plan.
#[pyfunction]
pub fn expert_decisions<'py>(
    py: Python<'py>,
    problem: &PyProblem,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let loaded = problem.inner.clone();
    let rows = py
        .detach(|| -> Result<Vec<i64>, String> {
            let p = &loaded.problem;
            let plan = run_planner(&dynaplan::sipp::Sipp, p)
                .result
                .map_err(|e| format!("SIPP finds no plan to imitate: {e}"))?;
            let input = GraphInput::from_problem(p).map_err(|e| e.to_string())?;
            let labels = decisions(&input, &plan)
                .ok_or("SIPP's plan uses an edge missing from the network's input")?;
            Ok(labels
                .iter()
                .flat_map(|d| {
                    let next = input.neighbors[d.vertex * input.slots + d.slot];
                    [d.vertex as i64, d.time as i64, next]
                })
                .collect())
        })
        .map_err(library)?;
    Ok(Array2::from_shape_vec((rows.len() / 3, 3), rows)
        .expect("three values per decision")
        .into_pyarray(py))
}
