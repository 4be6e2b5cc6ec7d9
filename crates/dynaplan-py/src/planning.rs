//! Planners by name, plans with their stats and joint trajectories, and the validator for plans
//! made elsewhere (by a user's own network, say).

use std::path::PathBuf;
use std::sync::Arc;

use dynaplan_core::{
    JointTrajectory, Plan, PlanFailure, PlanOutcome, PlanStats, Planner, PlannerSettings, Waypoint,
    run_planner, validate_plan,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::{InvalidPlanError, NoSafeTimingError, library};
use crate::problems::{Loaded, PyProblem};

/// A planner made by name from dynaplan's registry (`planners()` lists the names), with the
/// settings of `dynaplan plan`: the learned ones load `model` (a checkpoint `NAME.json`) or the
/// shipped model of `env`.
#[pyclass(name = "Planner", module = "dynaplan._dynaplan", frozen)]
pub struct PyPlanner {
    planner: Arc<dyn Planner>,
}

impl PyPlanner {
    /// The planner itself.
    pub(crate) fn planner(&self) -> Arc<dyn Planner> {
        self.planner.clone()
    }

    /// The registry's planner `name` with `settings`.
    fn from_settings(
        py: Python<'_>,
        name: &str,
        settings: &PlannerSettings,
    ) -> PyResult<PyPlanner> {
        let planner = py
            .detach(|| dynaplan::planners().make(name, settings))
            .map_err(library)?;
        Ok(PyPlanner {
            planner: Arc::from(planner),
        })
    }
}

#[pymethods]
impl PyPlanner {
    #[new]
    #[pyo3(signature = (name, env=None, model=None, backend="fused".to_string(), budget=200, loops=None, focus=None, max_waits=None, plan_attempts=1, whole_encode=false, backtracking=None, model_variant=None))]
    #[allow(clippy::too_many_arguments)] // the registry's settings, one keyword argument each
    fn new(
        py: Python<'_>,
        name: String,
        env: Option<String>,
        model: Option<PathBuf>,
        backend: String,
        budget: u64,
        loops: Option<usize>,
        focus: Option<f64>,
        max_waits: Option<usize>,
        plan_attempts: usize,
        whole_encode: bool,
        backtracking: Option<String>,
        model_variant: Option<String>,
    ) -> PyResult<PyPlanner> {
        let backtracking = backtracking
            .map(|b| b.parse::<dynaplan_core::Backtracking>())
            .transpose()
            .map_err(library)?;
        let settings = PlannerSettings {
            env,
            model,
            backend,
            budget: dynaplan_core::Termination::after_attempts(budget),
            plan_attempts,
            loops,
            focus,
            whole_encode,
            max_waits,
            backtracking,
            model_variant,
        };
        PyPlanner::from_settings(py, &name, &settings)
    }

    /// The planner's name as tables print it.
    #[getter]
    fn name(&self) -> String {
        self.planner.name().to_string()
    }

    /// Plans `problem` (the GIL is released while it plans).
    fn plan(&self, py: Python<'_>, problem: &PyProblem) -> PyPlan {
        let loaded = problem.inner.clone();
        let planner = self.planner.clone();
        let outcome = py.detach(|| run_planner(planner.as_ref(), &loaded.problem));
        PyPlan::new(outcome, loaded)
    }

    /// Plans every problem of `problems` in parallel on all cores (or `threads`), in order.
    #[pyo3(signature = (problems, threads=None))]
    fn plan_many(
        &self,
        py: Python<'_>,
        problems: Vec<PyRef<'_, PyProblem>>,
        threads: Option<usize>,
    ) -> PyResult<Vec<PyPlan>> {
        let loaded: Vec<Arc<Loaded>> = problems.iter().map(|p| p.inner.clone()).collect();
        let planner = self.planner.clone();
        let outcomes = py
            .detach(|| {
                in_pool(threads, || {
                    loaded
                        .par_iter()
                        .map(|l| run_planner(planner.as_ref(), &l.problem))
                        .collect::<Vec<_>>()
                })
            })
            .map_err(library)?;
        Ok(outcomes
            .into_iter()
            .zip(loaded)
            .map(|(o, l)| PyPlan::new(o, l))
            .collect())
    }

    fn __repr__(&self) -> String {
        format!("Planner({:?})", self.planner.name())
    }
}

/// Writes `s` into `d` under the names of [`PlanStats`]'s fields.
pub(crate) fn put_stats(d: &Bound<'_, PyDict>, s: &PlanStats) -> PyResult<()> {
    put_counts(
        d,
        &dynaplan_robot::CheckCounts {
            collision_checks: s.collision_checks,
            edge_checks: s.edge_checks,
            paper_checks: s.paper_checks,
            interval_checks: s.interval_checks,
            distance_queries: s.distance_queries,
        },
    )?;
    d.set_item("expanded_states", s.expanded_states)?;
    d.set_item("wall_ms", s.wall_ms)
}

/// The check counts into `d` (`collision_checks`, `edge_checks`, `paper_checks`,
/// `interval_checks`, `distance_queries`).
pub(crate) fn put_counts(d: &Bound<'_, PyDict>, c: &dynaplan_robot::CheckCounts) -> PyResult<()> {
    d.set_item("collision_checks", c.collision_checks)?;
    d.set_item("edge_checks", c.edge_checks)?;
    d.set_item("paper_checks", c.paper_checks)?;
    d.set_item("interval_checks", c.interval_checks)?;
    d.set_item("distance_queries", c.distance_queries)
}

/// Runs `work` on a pool of `threads` threads (all cores when `None`).
pub(crate) fn in_pool<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> T + Send,
) -> Result<T, String> {
    match threads {
        None => Ok(work()),
        Some(0) => Err("threads must be at least 1".into()),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(work))
            .map_err(|e| e.to_string()),
    }
}

/// What a planner made of a problem: the plan (or why there is none) and what it cost.
#[pyclass(name = "Plan", module = "dynaplan._dynaplan", frozen)]
pub struct PyPlan {
    outcome: PlanOutcome,
    problem: Arc<Loaded>,
}

impl PyPlan {
    pub(crate) fn new(outcome: PlanOutcome, problem: Arc<Loaded>) -> PyPlan {
        PyPlan { outcome, problem }
    }
}

#[pymethods]
impl PyPlan {
    /// Whether a plan was found.
    #[getter]
    fn success(&self) -> bool {
        self.outcome.result.is_ok()
    }

    /// Why no plan was found (`None` on success).
    #[getter]
    fn failure(&self) -> Option<String> {
        self.outcome
            .result
            .as_ref()
            .err()
            .map(PlanFailure::to_string)
    }

    /// The step at which the plan reaches the goal (`None` without a plan).
    #[getter]
    fn arrival(&self) -> Option<usize> {
        self.outcome.arrival_time()
    }

    /// `[n, 2]` int64: the plan's waypoints `(vertex, step)`; empty without a plan. Between two
    /// waypoints the ego waits (same vertex) or moves along the edge.
    fn waypoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let flat: Vec<i64> = match &self.outcome.result {
            Ok(plan) => plan
                .waypoints
                .iter()
                .flat_map(|w| [w.vertex as i64, w.time as i64])
                .collect(),
            Err(_) => Vec::new(),
        };
        Array2::from_shape_vec((flat.len() / 2, 2), flat)
            .expect("two values per waypoint")
            .into_pyarray(py)
    }

    /// Re-simulates the plan on its problem with the library's validator, on the roadmap it
    /// was made on (a plan off the roadmap, `sipp+shortcut`'s, carries a grown copy): `None`
    /// for a valid plan; raises `InvalidPlanError` saying what is wrong, or `DynaplanError`
    /// when there is no plan.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        let plan = self
            .outcome
            .result
            .as_ref()
            .map_err(|e| library(format!("no plan to validate: {e}")))?;
        let problem = &self.problem.problem;
        py.detach(|| validate_plan(problem, plan))
            .map_err(|e| InvalidPlanError::new_err(e.to_string()))
    }

    /// A short name of why no plan was found (`no_path`, `dead_end`, `goal_blocked_for_good`,
    /// `deadline_unreachable`, …; `None` on success).
    #[getter]
    fn failure_kind(&self) -> Option<&'static str> {
        self.outcome.result.as_ref().err().map(PlanFailure::kind)
    }

    /// `[n, dof]` float64: the configuration at each waypoint (rows of `waypoints()`), taken
    /// from the roadmap the plan was made on, grown or not: the plan without its roadmap.
    fn configurations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let dof = self.problem.problem.roadmap().dof();
        let flat: Vec<f64> = match &self.outcome.result {
            Ok(plan) => {
                let roadmap = plan.roadmap_in(&self.problem.problem);
                plan.waypoints
                    .iter()
                    .flat_map(|w| roadmap.vertex(w.vertex).iter().copied())
                    .collect()
            }
            Err(_) => Vec::new(),
        };
        Array2::from_shape_vec((flat.len() / dof.max(1), dof), flat)
            .expect("dof values per waypoint")
            .into_pyarray(py)
    }

    /// What planning cost: collision checks (three ways), expanded states and wall time.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        put_stats(&d, &self.outcome.stats)?;
        Ok(d)
    }

    /// The plan as a joint trajectory in seconds: a dict of `time` `[S]`, `positions` and
    /// `velocities` `[S, dof]` and `joint_names`; one sample per step, a step lasting
    /// `step_seconds` (default: the scene's, else the shortest the roadmap's speed and the
    /// joints' velocity limits allow).
    #[pyo3(signature = (step_seconds=None))]
    fn trajectory<'py>(
        &self,
        py: Python<'py>,
        step_seconds: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let plan = self
            .outcome
            .result
            .as_ref()
            .map_err(|e| library(format!("no plan to time: {e}")))?;
        let p = &self.problem;
        let dofs = p.world.ego().chain().dofs();
        let roadmap = plan.roadmap_in(&p.problem);
        let t = JointTrajectory::from_plan(plan, roadmap, dofs, step_seconds.or(p.step_seconds))
            .map_err(library)?;
        let dof = roadmap.dof();
        let n = t.samples.len();
        let time: Vec<f64> = t.samples.iter().map(|s| s.time).collect();
        let pos: Vec<f64> = t.samples.iter().flat_map(|s| s.positions.clone()).collect();
        let vel: Vec<f64> = t
            .samples
            .iter()
            .flat_map(|s| s.velocities.clone())
            .collect();
        let d = PyDict::new(py);
        d.set_item("time", time.into_pyarray(py))?;
        d.set_item(
            "positions",
            Array2::from_shape_vec((n, dof), pos)
                .map_err(library)?
                .into_pyarray(py),
        )?;
        d.set_item(
            "velocities",
            Array2::from_shape_vec((n, dof), vel)
                .map_err(library)?
                .into_pyarray(py),
        )?;
        d.set_item("joint_names", t.joint_names.clone())?;
        d.set_item("step_seconds", t.step_seconds)?;
        Ok(d)
    }

    /// The plan as a trajectory a controller can follow: every joint within its velocity,
    /// acceleration and jerk limits (Ruckig's jerk-limited profiles, stopping at each vertex),
    /// certified collision-free in continuous time, repaired along its path or replanned rest to
    /// rest where the smoothing runs into an obstacle. A dict of `time` and `step` `[S]`,
    /// `positions`, `velocities`, `accelerations` `[S, dof]` sampled at `rate` Hz,
    /// `joint_names`, `step_seconds`, `arrival_seconds`, `arrival_step`, `arrival_ratio` (its
    /// arrival over the plan's) and `schedule` (`plan`, `repaired`, `replanned`). Limits: one
    /// value for every joint or one per joint (default: the Panda's datasheet, else 5 × the
    /// velocity limit per second and 10 × that per second). Raises `NoSafeTimingError` when no
    /// timing is safe, `DynaplanError` for bad limits.
    #[pyo3(signature = (step_seconds=None, acceleration=None, jerk=None, rate=1000.0))]
    fn followable<'py>(
        &self,
        py: Python<'py>,
        step_seconds: Option<f64>,
        acceleration: Option<Vec<f64>>,
        jerk: Option<Vec<f64>>,
        rate: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        use dynaplan_trajectory::{TimingConfig, TimingError, followable};
        let plan = self
            .outcome
            .result
            .as_ref()
            .map_err(|e| library(format!("no plan to time: {e}")))?;
        if !(rate.is_finite() && rate > 0.0) {
            return Err(library(format!(
                "rate {rate} must be a positive number of samples per second"
            )));
        }
        let p = &self.problem;
        let dof = p.world.dof();
        let config = TimingConfig::for_world(
            &p.world,
            step_seconds.or(p.step_seconds),
            (acceleration.as_deref(), jerk.as_deref()),
            p.problem.goal_test(),
        )
        .map_err(library)?;
        let dt = config.step_seconds;
        let timing = py
            .detach(|| {
                followable(
                    plan,
                    &p.problem,
                    &p.world,
                    &config,
                    Some(&dynaplan_sipp::Sipp),
                )
            })
            .map_err(|e| match e {
                TimingError::NoSafeTiming(_) => NoSafeTimingError::new_err(e.to_string()),
                other => library(other),
            })?;
        let sampled = timing.trajectory.sampled(1.0 / rate);
        let n = sampled.samples.len();
        let column = |f: &dyn Fn(&dynaplan_trajectory::TimedSample) -> &[f64]| {
            let flat: Vec<f64> = sampled.samples.iter().flat_map(|s| f(s).to_vec()).collect();
            Array2::from_shape_vec((n, dof), flat)
                .map_err(library)
                .map(|a| a.into_pyarray(py))
        };
        let d = PyDict::new(py);
        let time: Vec<f64> = sampled.samples.iter().map(|s| s.time).collect();
        let step: Vec<f64> = sampled.samples.iter().map(|s| s.step).collect();
        d.set_item("time", time.into_pyarray(py))?;
        d.set_item("step", step.into_pyarray(py))?;
        d.set_item("positions", column(&|s| &s.positions)?)?;
        d.set_item("velocities", column(&|s| &s.velocities)?)?;
        d.set_item("accelerations", column(&|s| &s.accelerations)?)?;
        d.set_item("joint_names", sampled.joints.clone())?;
        d.set_item("step_seconds", dt)?;
        d.set_item("arrival_seconds", sampled.arrival_seconds)?;
        d.set_item("arrival_step", timing.report.arrival)?;
        d.set_item("arrival_ratio", timing.report.arrival_ratio())?;
        d.set_item("schedule", timing.report.schedule.name())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        match &self.outcome.result {
            Ok(plan) => format!(
                "Plan(arrival={}, waypoints={}, collision_checks={})",
                plan.arrival_time().unwrap_or(0),
                plan.waypoints.len(),
                self.outcome.stats.collision_checks
            ),
            Err(e) => format!("Plan(failure={:?})", e.to_string()),
        }
    }
}

/// The options planner `name` declares (the registry's `PlannerParam`s: `(keyword, what it
/// does)` pairs), each a keyword argument of `Planner(...)`; an unknown name raises.
#[pyfunction]
pub fn planner_params(name: &str) -> PyResult<Vec<(String, String)>> {
    let registry = dynaplan::planners();
    if !registry.contains(name) {
        return Err(library(format!(
            "unknown planner `{name}` (known: {})",
            registry.names().join(", ")
        )));
    }
    Ok(registry
        .params(name)
        .iter()
        .map(|p| (p.name.to_string(), p.doc.to_string()))
        .collect())
}

/// The names and one-line summaries of every planner (`(name, summary)` pairs).
#[pyfunction]
pub fn planners() -> Vec<(String, String)> {
    let registry = dynaplan::planners();
    registry
        .names()
        .into_iter()
        .map(|n| (n.to_string(), registry.summary(n).unwrap_or("").to_string()))
        .collect()
}

/// Plans `problem` with the planner called `planner` (the learned ones with the shipped model
/// of the problem's environment unless `model` names a checkpoint). For many problems, make a
/// `Planner` once and call `plan_many`.
#[pyfunction]
#[pyo3(signature = (problem, planner="sipp".to_string(), model=None))]
pub fn plan(
    py: Python<'_>,
    problem: &PyProblem,
    planner: String,
    model: Option<PathBuf>,
) -> PyResult<PyPlan> {
    let settings = PlannerSettings {
        env: problem.inner.env().map(str::to_string),
        model,
        ..PlannerSettings::default()
    };
    let p = PyPlanner::from_settings(py, &planner, &settings)?;
    Ok(p.plan(py, problem))
}

/// Checks a plan made elsewhere against `problem`: `waypoints` is a sequence of `(vertex, step)`
/// pairs (a list of tuples or an `[n, 2]` integer array) from the start at the start time to
/// the goal, each move along a roadmap edge taking the edge's steps. Returns `None` for a valid
/// plan; raises `InvalidPlanError` saying what is wrong otherwise.
#[pyfunction]
pub fn validate(py: Python<'_>, problem: &PyProblem, waypoints: Vec<Vec<i64>>) -> PyResult<()> {
    let mut ws = Vec::with_capacity(waypoints.len());
    for (i, w) in waypoints.iter().enumerate() {
        let (Some(&v), Some(&t), 2) = (w.first(), w.get(1), w.len()) else {
            return Err(library(format!(
                "waypoint {i} has {} values, not (vertex, step)",
                w.len()
            )));
        };
        let (Ok(vertex), Ok(time)) = (u32::try_from(v), usize::try_from(t)) else {
            return Err(library(format!(
                "waypoint {i} ({v}, {t}) is not a vertex and a step"
            )));
        };
        ws.push(Waypoint { vertex, time });
    }
    let loaded = problem.inner.clone();
    let verdict = py.detach(|| validate_plan(&loaded.problem, &Plan::new(ws)));
    verdict.map_err(|e| InvalidPlanError::new_err(e.to_string()))
}
