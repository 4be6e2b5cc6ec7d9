//! The world's checks for other planners: a `World` (from a scene file or a problem) answering
//! "is this configuration free at this time", batched on NumPy arrays with the GIL released,
//! motions and step intervals (the continuous-time certificate), distances and the counters —
//! what an OMPL `StateValidityChecker` / `MotionValidator` or a reinforcement-learning
//! environment needs, with the library's answers and counts.

use std::path::PathBuf;
use std::sync::Arc;

use dynaplan_robot::{TimeModel, World};
use dynaplan_scenario::{ArmLibrary, Case, WorldOverrides};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::library;

/// A world of moving obstacles and its ego arm, for checks from Python: every answer and
/// count is the library's (`World` in dynaplan-robot). Times are steps: at step `t` the
/// obstacles are at their trajectories' pose `t`; they rest from step `horizon − 1` on, and a
/// time must lie in `[0, horizon − 1 + 10,000]` (the longest a motion may take after that).
#[pyclass(name = "World", module = "dynaplan._dynaplan", frozen)]
pub struct PyWorld {
    pub(crate) world: Arc<World>,
}

/// The counts of a world as a dict (`collision_checks`, `edge_checks`, `paper_checks`,
/// `interval_checks`, `distance_queries`).
fn counts_dict<'py>(py: Python<'py>, world: &World) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    crate::planning::put_counts(&d, &world.counts())?;
    Ok(d)
}

/// The error for a time outside the world's steps `0..=last` (the obstacles resting from
/// `rest` on).
fn outside(what: &str, t: f64, last: usize, rest: usize) -> PyErr {
    library(format!(
        "{what} {t} lies outside the world's steps 0..={last} (the obstacles rest from step \
         {rest} on, and a motion may take at most {} steps after that)",
        dynaplan_robot::limits::MAX_STEPS
    ))
}

impl PyWorld {
    /// A world with counters of its own over `world`'s geometry.
    pub(crate) fn of(world: &World) -> PyWorld {
        PyWorld {
            world: Arc::new(world.fork()),
        }
    }

    /// `t` as a step of this world, refused outside `[0, horizon − 1 + MAX_STEPS]`.
    fn step(&self, t: i64, what: &str) -> PyResult<usize> {
        let (rest, last) = self.steps();
        if t < 0 || t as u64 > last as u64 {
            return Err(outside(what, t as f64, last, rest));
        }
        Ok(t as usize)
    }

    /// The step from which the obstacles rest (`horizon − 1`), and the last step a check may
    /// ask about: [`dynaplan_robot::limits::MAX_STEPS`] after it (the longest a motion takes).
    fn steps(&self) -> (usize, usize) {
        let rest = self.world.horizon().saturating_sub(1);
        (rest, rest + dynaplan_robot::limits::MAX_STEPS)
    }

    /// `time` as a fractional step of this world, refused outside `[0, horizon − 1 + MAX_STEPS]` or not a
    /// number.
    fn time(&self, time: f64) -> PyResult<f64> {
        let (rest, last) = self.steps();
        if !(time.is_finite() && (0.0..=last as f64).contains(&time)) {
            return Err(outside("time", time, last, rest));
        }
        Ok(time)
    }
}

#[pymethods]
impl PyWorld {
    /// The world a scene file (TOML or JSON) describes; its `[plan]` section, if any, is not
    /// needed. `time_model` (`"continuous"` or `"discrete"`) and `clearance` (metres) override
    /// the file's.
    #[staticmethod]
    #[pyo3(signature = (path, time_model=None, clearance=None))]
    fn from_scene(
        py: Python<'_>,
        path: PathBuf,
        time_model: Option<String>,
        clearance: Option<f64>,
    ) -> PyResult<PyWorld> {
        let time_model = time_model
            .map(|m| m.parse::<TimeModel>())
            .transpose()
            .map_err(library)?;
        let overrides = WorldOverrides {
            time_model,
            clearance,
            goal_test: None,
        };
        let world = py
            .detach(|| Case::world_of_scene(&path, &overrides, &ArmLibrary::new()))
            .map_err(library)?;
        Ok(PyWorld {
            world: Arc::new(world),
        })
    }

    /// The world of an environment preset (`dynaplan.environments()` lists them) as `seed`
    /// draws it: that of the first problem `generate(env, 1, seed)` draws. `time_model`
    /// overrides the preset's.
    #[staticmethod]
    #[pyo3(signature = (env, seed=0, time_model=None))]
    fn from_preset(
        py: Python<'_>,
        env: String,
        seed: u64,
        time_model: Option<String>,
    ) -> PyResult<PyWorld> {
        let set = crate::problems::generate(py, env, 1, seed, false, 1000, 50, time_model, None)?;
        let problem = set.__getitem__(py, 0)?;
        Ok(problem.world())
    }

    /// Degrees of freedom of the ego (the length of a configuration).
    #[getter]
    fn dof(&self) -> usize {
        self.world.dof()
    }

    /// The horizon `T`: the obstacles move during steps `0..T` and rest from step `T − 1` on.
    #[getter]
    fn horizon(&self) -> usize {
        self.world.horizon()
    }

    /// The ego's speed limit: joint-space distance per step.
    #[getter]
    fn speed(&self) -> f64 {
        self.world.speed()
    }

    /// `"continuous"` (step intervals certified too) or `"discrete"` (the paper's: the steps
    /// only).
    #[getter]
    fn time_model(&self) -> &'static str {
        self.world.time_model().name()
    }

    /// The names of the ego's planning joints, in configuration order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        let dofs = self.world.ego().chain().dofs();
        dofs.iter().map(|d| d.joint_name.clone()).collect()
    }

    /// `[dof, 2]` float64: each joint's lower and upper limit.
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let dofs = self.world.ego().chain().dofs();
        let flat: Vec<f64> = dofs.iter().flat_map(|d| [d.lower, d.upper]).collect();
        Array2::from_shape_vec((dofs.len(), 2), flat)
            .expect("two limits a joint")
            .into_pyarray(py)
    }

    /// Whether the ego at `q` is free at step `t` (the obstacles at their pose `t`). Counts
    /// one collision check. A configuration of the wrong length, with NaN or outside the joint
    /// limits, or a step outside `[0, horizon − 1 + 10,000]`, raises `DynaplanError`.
    fn is_free(&self, q: Vec<f64>, t: i64) -> PyResult<bool> {
        let t = self.step(t, "step")?;
        self.world.is_free(&q, t).map_err(library)
    }

    /// Whether the ego at `q` is free at the fractional time `time` (in steps; the obstacles
    /// between their poses at `⌊time⌋` and `⌊time⌋ + 1` on straight joint-space lines): one
    /// sampled instant, counted as one collision check.
    fn is_free_at(&self, q: Vec<f64>, time: f64) -> PyResult<bool> {
        let time = self.time(time)?;
        self.world.is_free_at_time(&q, time).map_err(library)
    }

    /// `[N]` bool: whether the ego at row `i` of `qs` (`[N, dof]` float64) is free at step
    /// `ts[i]` (`ts`: `[N]` int64, or one step for every row); the answers and counts of
    /// `is_free` row by row, computed on all cores with the GIL released. A bad row raises
    /// `DynaplanError` naming it, and nothing is returned.
    fn is_free_many<'py>(
        &self,
        py: Python<'py>,
        qs: PyReadonlyArray2<'py, f64>,
        ts: Steps<'py>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let view = qs.as_array();
        let (n, dof) = view.dim();
        if dof != self.world.dof() {
            return Err(library(format!(
                "qs has {dof} columns, the ego has {} degrees of freedom",
                self.world.dof()
            )));
        }
        let steps: Vec<usize> = match &ts {
            Steps::One(t) => vec![self.step(*t, "step")?; n],
            Steps::Many(a) => {
                let a = a.as_array();
                if a.len() != n {
                    return Err(library(format!(
                        "ts has {} entries for the {n} rows of qs",
                        a.len()
                    )));
                }
                a.iter()
                    .enumerate()
                    .map(|(i, &t)| self.step(t, &format!("ts[{i}] =")))
                    .collect::<PyResult<_>>()?
            }
        };
        // one copy of the rows, the array's own memory not read with the GIL released
        let flat: Vec<f64> = view.iter().copied().collect();
        let world = &*self.world;
        let answers = py.detach(|| {
            flat.par_chunks(dof.max(1))
                .zip(&steps)
                .enumerate()
                .map(|(i, (q, &t))| world.is_free(q, t).map_err(|e| format!("row {i}: {e}")))
                .collect::<Result<Vec<bool>, String>>()
        });
        Ok(answers.map_err(library)?.into_pyarray(py))
    }

    /// Whether the ego moving in a straight joint-space line from `q0` (at step `t0`) to `q1`
    /// at the world's speed is free: the planners' motion check, every pose `0..=Δ` at steps
    /// `t0..=t0 + Δ` (`Δ = motion_steps(q0, q1)`) and, in the continuous model, every step
    /// interval between them certified. Counts as the planners' checks do.
    fn motion_free(&self, q0: Vec<f64>, q1: Vec<f64>, t0: i64) -> PyResult<bool> {
        let t0 = self.step(t0, "start step")?;
        let check = self.world.check_motion(&q0, &q1, t0).map_err(library)?;
        Ok(check.is_free())
    }

    /// The steps a straight motion from `q0` to `q1` takes at the world's speed (`Δ`).
    fn motion_steps(&self, q0: Vec<f64>, q1: Vec<f64>) -> PyResult<usize> {
        self.world.motion_steps(&q0, &q1).map_err(library)
    }

    /// Whether the ego moving in a straight joint-space line from `q0` at the fractional time
    /// `t0` to `q1` at `t1` (any speed up to the world's: a space-time segment, as an OMPL
    /// planner over joints × time makes them) is free at `per_step` evenly spaced instants per
    /// step and at both ends: a sampled check (`is_free_at` at each instant, counted as one
    /// collision check each, in time order, stopping at the first collision), computed with
    /// the GIL released. Refused where `t1 < t0` or the motion is faster than the world's speed
    /// limit.
    #[pyo3(signature = (q0, t0, q1, t1, per_step=8))]
    fn segment_free(
        &self,
        py: Python<'_>,
        q0: Vec<f64>,
        t0: f64,
        q1: Vec<f64>,
        t1: f64,
        per_step: usize,
    ) -> PyResult<bool> {
        let (t0, t1) = (self.time(t0)?, self.time(t1)?);
        if t1 < t0 {
            return Err(library(format!(
                "the segment ends at time {t1}, before it starts ({t0})"
            )));
        }
        if per_step == 0 {
            return Err(library("per_step must be at least 1"));
        }
        let world = &*self.world;
        let length = world.motion_length(&q0, &q1).map_err(library)?;
        // the speed limit, with the rounding of a motion that takes exactly its steps
        if length > world.speed() * (t1 - t0) * (1.0 + 1e-9) + 1e-12 {
            return Err(library(format!(
                "the segment covers {length:.6} in {:.6} steps, faster than the world's speed \
                 limit of {} per step",
                t1 - t0,
                world.speed()
            )));
        }
        let instants = ((t1 - t0) * per_step as f64).ceil() as usize + 1;
        py.detach(|| {
            let mut q = Vec::with_capacity(q0.len());
            for i in 0..instants.max(2) {
                let s = i as f64 / (instants.max(2) - 1) as f64;
                q.clear();
                q.extend(q0.iter().zip(&q1).map(|(a, b)| a + s * (b - a)));
                if !world.is_free_at_time(&q, t0 + s * (t1 - t0))? {
                    return Ok(false);
                }
            }
            Ok(true)
        })
        .map_err(|e: dynaplan_robot::RobotError| library(e))
    }

    /// The continuous-time certificate of one step interval: whether the ego moving in a
    /// straight line from `qa` (at step `t`) to `qb` (at `t + 1`) stays free while the
    /// obstacles move from their poses at `t` to those at `t + 1` (conservative advancement:
    /// true means proved free, with 0.1 mm to spare). The end poses are not part of the
    /// question. Always true in the discrete model; counts one interval check.
    fn interval_free(&self, qa: Vec<f64>, qb: Vec<f64>, t: i64) -> PyResult<bool> {
        let t = self.step(t, "step")?;
        self.world.is_free_between(&qa, &qb, t).map_err(library)
    }

    /// The distance (metres) between the ego at `q` and every obstacle at step `t` (zero in
    /// contact, infinite in an empty world). Counts one collision check.
    fn distance(&self, q: Vec<f64>, t: i64) -> PyResult<f64> {
        let t = self.step(t, "step")?;
        self.world.clearance(&q, t).map_err(library)
    }

    /// The checks counted so far (`collision_checks`, `edge_checks`, `paper_checks`,
    /// `interval_checks`, `distance_queries`).
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        counts_dict(py, &self.world)
    }

    /// Sets the counters to zero, returning the counts until now.
    fn reset_counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let before = counts_dict(py, &self.world)?;
        self.world.counters().reset();
        Ok(before)
    }

    /// The same world with counters of its own.
    fn fork(&self) -> PyWorld {
        PyWorld::of(&self.world)
    }

    fn __repr__(&self) -> String {
        format!(
            "World(dof={}, horizon={}, obstacles={}, cuboids={}, time_model={:?})",
            self.world.dof(),
            self.world.horizon(),
            self.world.obstacles().len() + self.world.shapes().len(),
            self.world.cuboids().len(),
            self.world.time_model().name()
        )
    }
}

/// The steps of `is_free_many`: one for every row, or one a row.
#[derive(FromPyObject)]
pub enum Steps<'py> {
    /// One step for every row.
    One(i64),
    /// One step a row.
    Many(PyReadonlyArray1<'py, i64>),
}
