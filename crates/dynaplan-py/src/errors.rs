//! The package's exceptions: every library error becomes a [`DynaplanError`] carrying the
//! library's message.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyException;

create_exception!(
    _dynaplan,
    DynaplanError,
    PyException,
    "An error of the dynaplan library (bad input, a missing file, an unknown name), with its message."
);
create_exception!(
    _dynaplan,
    InvalidPlanError,
    DynaplanError,
    "A plan the validator rejects: it leaves the roadmap, collides, or misses the start or goal."
);

create_exception!(
    _dynaplan,
    NoSafeTimingError,
    DynaplanError,
    "A plan no timing makes both followable (velocity, acceleration and jerk limits) and collision-free."
);

/// `e` as a [`DynaplanError`] with its message.
pub fn library(e: impl std::fmt::Display) -> PyErr {
    DynaplanError::new_err(e.to_string())
}
