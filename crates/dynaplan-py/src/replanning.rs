//! Replanning from Python: a simulated truth of deviating obstacles (`Truth`), the step-by-step
//! loop of a replanner (`Replanner`: revise, advance), and whole scenarios beside the plan-once
//! and omniscient baselines (`replan_scenario`).

use std::sync::Arc;

use dynaplan_replan::{
    DeviationKind, ReplanConfig, Replanner, ScenarioConfig, Session, Truth, run_scenario,
};
use dynaplan_robot::{ObstacleArm, World};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::library;
use crate::planning::PyPlanner;
use crate::problems::PyProblem;

/// `[T, dof]` arrays of trajectories, one per arm.
fn arrays<'py>(
    py: Python<'py>,
    trajectories: &[Vec<Vec<f64>>],
) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
    trajectories
        .iter()
        .map(|t| {
            let dof = t.first().map_or(0, Vec::len);
            let flat: Vec<f64> = t.iter().flatten().copied().collect();
            Array2::from_shape_vec((t.len(), dof), flat)
                .map_err(library)
                .map(|a| a.into_pyarray(py))
        })
        .collect()
}

/// Rows of `[T, dof]` arrays as trajectories.
fn trajectories(arrays: &[PyReadonlyArray2<'_, f64>]) -> Vec<Vec<Vec<f64>>> {
    arrays
        .iter()
        .map(|a| {
            a.as_array()
                .rows()
                .into_iter()
                .map(|r| r.to_vec())
                .collect()
        })
        .collect()
}

/// The registry's planner `name` for `problem` (the learned ones with the shipped model of its
/// environment).
fn planner_for(name: &str, problem: &PyProblem) -> PyResult<Arc<dyn dynaplan_core::Planner>> {
    let settings = dynaplan_core::PlannerSettings {
        env: problem.inner.env().map(str::to_string),
        ..dynaplan_core::PlannerSettings::default()
    };
    Ok(Arc::from(
        dynaplan::planners()
            .make(name, &settings)
            .map_err(library)?,
    ))
}

/// The obstacles of a problem's world as they happen when they deviate from their first
/// prediction by `kind` (`speed`, `stop`, `new-goal`, `random-walk`), drawn from `seed`, and
/// what a planner would predict of them at each step.
#[pyclass(name = "Truth", module = "dynaplan._dynaplan", frozen)]
pub struct PyTruth {
    inner: Truth,
}

#[pymethods]
impl PyTruth {
    #[new]
    #[pyo3(signature = (problem, kind, seed=0, margin=0.0))]
    fn new(problem: &PyProblem, kind: &str, seed: u64, margin: f64) -> PyResult<PyTruth> {
        let kind: DeviationKind = kind.parse().map_err(library)?;
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(library(format!(
                "margin {margin} must be a non-negative number of metres"
            )));
        }
        Ok(PyTruth {
            inner: Truth::draw(&problem.inner.world, kind, seed).with_margin(margin),
        })
    }

    /// Every obstacle arm's true trajectory: a `[T, dof]` array per arm.
    fn true_trajectories<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        arrays(py, &self.inner.true_trajectories())
    }

    /// Every arm's trajectory as predicted at `step` (the truth up to it, then the best
    /// guess): a `[T, dof]` array per arm.
    fn predicted_trajectories<'py>(
        &self,
        py: Python<'py>,
        step: usize,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        arrays(py, &self.inner.predicted_trajectories(step))
    }

    /// How far off each arm's prediction made at `step` can be at each step (radians, every
    /// joint at most): a `[T]` array per arm whose prediction knows its error (a random
    /// walk's reachable box, grown for at most `lookahead` steps ahead, `None`: all the way),
    /// `None` for the others. What `Replanner.revise(..., spreads=...)` keeps clear of.
    #[pyo3(signature = (step, lookahead=None))]
    fn spreads<'py>(
        &self,
        py: Python<'py>,
        step: usize,
        lookahead: Option<usize>,
    ) -> Vec<Option<Bound<'py, numpy::PyArray1<f64>>>> {
        self.inner
            .spreads(step, lookahead)
            .into_iter()
            .map(|s| s.map(|s| s.into_pyarray(py)))
            .collect()
    }

    /// The steps at which a prediction changes without a scheduled revision (a stop, a start
    /// again, a new goal announced).
    fn events(&self) -> Vec<usize> {
        self.inner.events()
    }
}

/// A plan being executed while the obstacles' predictions are revised: `revise(step,
/// trajectories)` at the current step (the schedule is checked and the planner plans again from
/// where the robot is, mid-edge included, where it no longer holds), `advance()` one step.
#[pyclass(name = "Replanner", module = "dynaplan._dynaplan")]
pub struct PyReplanner {
    session: Session,
    world: Arc<World>,
}

#[pymethods]
impl PyReplanner {
    /// Starts executing `problem` with `planner` (a `Planner`, or a name; default
    /// `lazy-sipp`): plans it once. `deadline_ms` bounds each revision's wall time (its
    /// searches stop there; the robot keeps its old schedule while that is free, and
    /// `unresolved` asks for a revision at the next step; with `resume` a search cut short
    /// goes on at the next steps' revisions from where it stopped). `retime` first retimes a
    /// broken schedule's path (its waits searched again on the path alone) before planning
    /// anew. `remember` carries what a revision found (schedule steps found free, the
    /// searches' checks, searches that found no plan) to later revisions whose world agrees
    /// from then on: the same revisions, found sooner; off, for comparisons.
    #[new]
    #[pyo3(signature = (problem, planner=None, neighbours=10, deadline_ms=None, retime=true, resume=false, remember=true))]
    #[allow(clippy::too_many_arguments)] // one keyword argument per setting of `ReplanConfig`
    fn new(
        py: Python<'_>,
        problem: &PyProblem,
        planner: Option<Bound<'_, PyAny>>,
        neighbours: usize,
        deadline_ms: Option<f64>,
        retime: bool,
        resume: bool,
        remember: bool,
    ) -> PyResult<PyReplanner> {
        let deadline = match deadline_ms {
            None => None,
            Some(ms) if ms.is_finite() && ms > 0.0 => {
                Some(std::time::Duration::from_secs_f64(ms / 1e3))
            }
            Some(ms) => {
                return Err(library(format!(
                    "deadline_ms {ms} must be a positive number of milliseconds"
                )));
            }
        };
        let named = match &planner {
            None => Ok("lazy-sipp".to_string()),
            Some(p) => p.extract::<String>(),
        };
        let planner: Arc<dyn dynaplan_core::Planner> = match (named, planner) {
            (Ok(name), _) => planner_for(&name, problem)?,
            (Err(_), Some(p)) => p.cast::<PyPlanner>()?.get().planner(),
            (Err(e), None) => return Err(e),
        };
        let replanner = Replanner::new(
            planner,
            ReplanConfig {
                neighbours,
                deadline,
                retime,
                resume,
                remember,
                ..ReplanConfig::default()
            },
        );
        let loaded = problem.inner.clone();
        let session = py
            .detach(|| replanner.start(&loaded.problem, loaded.world.clone()))
            .map_err(library)?;
        Ok(PyReplanner {
            session,
            world: loaded.world.clone(),
        })
    }

    /// The robot's step.
    #[getter]
    fn step(&self) -> usize {
        self.session.step()
    }

    /// Whether the robot is at its goal with nothing left of its schedule.
    #[getter]
    fn arrived(&self) -> bool {
        self.session.arrived()
    }

    /// Whether the last revision ran out of its deadline before it found a plan: revise again
    /// at the next step.
    #[getter]
    fn unresolved(&self) -> bool {
        self.session.unresolved()
    }

    /// The robot's configuration.
    fn configuration<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.session.configuration().to_vec().into_pyarray(py)
    }

    /// `[S, dof]`: the configurations the robot has been at, one per step from the start.
    fn executed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ex = self.session.executed();
        let dof = ex.first().map_or(0, Vec::len);
        let flat: Vec<f64> = ex.iter().flatten().copied().collect();
        Ok(Array2::from_shape_vec((ex.len(), dof), flat)
            .map_err(library)?
            .into_pyarray(py))
    }

    /// Moves one step along the schedule: the new configuration.
    fn advance<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.session.advance().to_vec().into_pyarray(py)
    }

    /// The obstacle arms as predicted now (`step` must be the robot's step): a `[T, dof]` array
    /// per arm of the problem's world, plus any `alternatives` (`(arm, [T, dof])` pairs: other
    /// trajectories an arm may follow, kept clear of too), `margin` metres of clearance
    /// around them all, and `spreads` (one per arm of the world, each `None` or a `[T]` array:
    /// how far off its prediction can be at each step, radians on every joint; `Truth.spreads`
    /// gives them) kept clear of too. A dict of `still_valid`, `replanned`, `plan_found`,
    /// `retimed`, `latency_ms`. Raises `DynaplanError` for a revision in the past or a prediction of the
    /// wrong shape.
    #[pyo3(signature = (step, trajectories, alternatives=Vec::new(), margin=0.0, spreads=None))]
    fn revise<'py>(
        &mut self,
        py: Python<'py>,
        step: usize,
        trajectories: Vec<PyReadonlyArray2<'_, f64>>,
        alternatives: Vec<(usize, PyReadonlyArray2<'_, f64>)>,
        margin: f64,
        spreads: Option<Vec<Option<numpy::PyReadonlyArray1<'_, f64>>>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let own = self.world.obstacles();
        let spreads: Vec<(usize, Vec<f64>)> = match spreads {
            None => Vec::new(),
            Some(s) if s.len() != own.len() => {
                return Err(library(format!(
                    "{} spreads given for the world's {} obstacle arms",
                    s.len(),
                    own.len()
                )));
            }
            Some(s) => s
                .into_iter()
                .enumerate()
                .filter_map(|(i, x)| Some((i, x?.as_array().to_vec())))
                .collect(),
        };
        let main = self::trajectories(&trajectories);
        if main.len() != own.len() {
            return Err(library(format!(
                "{} trajectories given for the world's {} obstacle arms",
                main.len(),
                own.len()
            )));
        }
        let mut arms: Vec<ObstacleArm> = own
            .iter()
            .zip(main)
            .map(|(o, trajectory)| ObstacleArm {
                trajectory,
                ..o.clone()
            })
            .collect();
        for (arm, t) in &alternatives {
            let o = own.get(*arm).ok_or_else(|| {
                library(format!(
                    "alternative for arm {arm}: the world has {} arms",
                    own.len()
                ))
            })?;
            arms.push(ObstacleArm {
                trajectory: self::trajectories(std::slice::from_ref(t)).remove(0),
                ..o.clone()
            });
        }
        let base = self.world.clone();
        let session = &mut self.session;
        let r = py
            .detach(|| -> Result<_, String> {
                let world = base
                    .with_predicted_arms(arms, spreads, margin)
                    .map_err(|e| e.to_string())?;
                session
                    .revise(step, Arc::new(world))
                    .map_err(|e| e.to_string())
            })
            .map_err(library)?;
        let d = PyDict::new(py);
        d.set_item("still_valid", r.still_valid)?;
        d.set_item("replanned", r.replanned)?;
        d.set_item("plan_found", r.plan_found)?;
        d.set_item("retimed", r.retimed)?;
        d.set_item("latency_ms", r.latency_ms)?;
        Ok(d)
    }
}

/// One problem against a truth drawn for `kind` from `seed`: the replanner (a revision every
/// `every` steps and at the events, predictions with `margin` metres of clearance and, where
/// `spread` is given, kept clear of within their known error grown for that many steps ahead,
/// `"all"` for all the way), the
/// plan-once baseline and the omniscient SIPP, each judged against the true obstacles. A dict
/// of `omniscient_arrival`, `replanning` and `plan_once` (each `reached`, `arrival`,
/// `collision`), `latencies_ms`, `replans`, `retimed` (the replans that retimed the old path).
#[pyfunction]
#[pyo3(signature = (problem, kind, seed=0, planner="lazy-sipp".to_string(), every=5, margin=0.0, spread=None))]
#[allow(clippy::too_many_arguments)]
pub fn replan_scenario<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    kind: &str,
    seed: u64,
    planner: String,
    every: usize,
    margin: f64,
    spread: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind: DeviationKind = kind.parse().map_err(library)?;
    // `None`: no spread; `Some(None)`: all the way; `Some(Some(n))`: n steps ahead
    let spread: Option<Option<usize>> = match spread {
        None => None,
        Some(s) => match (s.extract::<String>(), s.extract::<usize>()) {
            (Ok(all), _) if all == "all" => Some(None),
            (_, Ok(n)) => Some(Some(n)),
            _ => {
                return Err(library(
                    "spread must be a number of steps or \"all\"".to_string(),
                ));
            }
        },
    };
    if every == 0 {
        return Err(library("every must be at least 1 step"));
    }
    let loaded = problem.inner.clone();
    let planner = planner_for(&planner, problem)?;
    let out = py
        .detach(|| {
            let mut truth = Truth::draw(&loaded.world, kind, seed).with_margin(margin);
            if let Some(lookahead) = spread {
                truth = truth.with_spread(lookahead);
            }
            let replanner = Replanner::new(planner, ReplanConfig::default());
            let config = ScenarioConfig {
                every,
                ..ScenarioConfig::default()
            };
            run_scenario(&loaded.problem, &loaded.world, &truth, &replanner, &config)
        })
        .map_err(library)?;
    let d = PyDict::new(py);
    d.set_item("omniscient_arrival", out.omniscient_arrival)?;
    for (key, run) in [
        ("replanning", &out.replanning),
        ("plan_once", &out.plan_once),
    ] {
        let r = PyDict::new(py);
        r.set_item("reached", run.reached)?;
        r.set_item("arrival", run.arrival)?;
        r.set_item("collision", run.collision)?;
        r.set_item("success", run.success())?;
        d.set_item(key, r)?;
    }
    d.set_item("latencies_ms", out.latencies_ms.clone())?;
    d.set_item("replans", out.replans)?;
    d.set_item("retimed", out.retimed)?;
    Ok(d)
}
