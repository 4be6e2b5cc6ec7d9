//! Python bindings of dynaplan (the `dynaplan` Python package, built by maturin).
//!
//! The package wraps the library, it does not reimplement it: problem sets are the CLI's `.dps`
//! files, planners come from the same registry as `dynaplan plan --planner NAME`, plans are
//! judged by the same validator, and every error is the library's message raised as
//! [`DynaplanError`] (or [`InvalidPlanError`] for a plan the validator rejects). Planning and
//! generation release the GIL; the batch calls (`Planner.plan_many`, `evaluate`, `generate`)
//! run on all cores.
//!
//! A problem's vertices cross without a copy (a read-only NumPy view of the roadmap, kept alive
//! by the problem); the other arrays are built from the Rust data in one copy that the
//! interpreter owns afterwards. Nothing is copied back into Rust except what a call reads.

mod errors;
mod evaluate;
mod expert;
mod planning;
mod problems;
mod replanning;
mod training;
mod world;

use pyo3::prelude::*;

pub use errors::{DynaplanError, InvalidPlanError, NoSafeTimingError};

/// The extension module `dynaplan._dynaplan` (re-exported by the `dynaplan` package).
#[pymodule]
fn _dynaplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DynaplanError", py.get_type::<DynaplanError>())?;
    m.add("InvalidPlanError", py.get_type::<InvalidPlanError>())?;
    m.add("NoSafeTimingError", py.get_type::<NoSafeTimingError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<problems::PyProblem>()?;
    m.add_class::<problems::PyProblemSet>()?;
    m.add_class::<planning::PyPlanner>()?;
    m.add_class::<planning::PyPlan>()?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<replanning::PyTruth>()?;
    m.add_class::<replanning::PyReplanner>()?;
    m.add_function(wrap_pyfunction!(problems::environments, m)?)?;
    m.add_function(wrap_pyfunction!(problems::generate, m)?)?;
    m.add_function(wrap_pyfunction!(planning::planners, m)?)?;
    m.add_function(wrap_pyfunction!(planning::planner_params, m)?)?;
    m.add_function(wrap_pyfunction!(planning::plan, m)?)?;
    m.add_function(wrap_pyfunction!(planning::validate, m)?)?;
    m.add_function(wrap_pyfunction!(expert::expert_decisions, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(training::train, m)?)?;
    m.add_function(wrap_pyfunction!(replanning::replan_scenario, m)?)?;
    Ok(())
}
