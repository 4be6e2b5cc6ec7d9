//! Problems and problem sets: presets, the seeded (and sharded) generator, `.dps` files, scenes,
//! and a problem's roadmap, obstacle trajectories and tokens as NumPy arrays.

use std::path::PathBuf;
use std::sync::Arc;

use dynaplan_roadmap::Connection;
use dynaplan_robot::TimeModel;
use dynaplan_scenario::{
    ArmLibrary, Case, Environment, GeneratorConfig, ProblemGenerator, ProblemSet, ProblemSetWriter,
    ProblemSpec, SetHeader, Shard, WorldOverrides,
};
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::library;

/// A problem made concrete, with what the bindings report about it (the scenario layer's).
pub(crate) type Loaded = Case;

/// One planning problem: a roadmap in the ego's configuration space, a world of moving
/// obstacles over a horizon of steps, a start and a goal vertex.
#[pyclass(name = "Problem", module = "dynaplan._dynaplan", frozen)]
pub struct PyProblem {
    pub(crate) inner: Arc<Loaded>,
}

impl PyProblem {
    pub(crate) fn new(loaded: Loaded) -> PyProblem {
        PyProblem {
            inner: Arc::new(loaded),
        }
    }
}

/// Loads the problem of a spec (a set's record).
fn load_spec(spec: &ProblemSpec, library: &ArmLibrary) -> PyResult<Loaded> {
    Case::from_spec(spec, library).map_err(library_err)
}

fn library_err(e: impl std::fmt::Display) -> PyErr {
    library(e)
}

#[pymethods]
impl PyProblem {
    /// The problem a scene file (TOML or JSON) with a `[plan]` section describes: its world,
    /// start and goal configurations and roadmap settings.
    #[staticmethod]
    fn from_scene(py: Python<'_>, path: PathBuf) -> PyResult<PyProblem> {
        let loaded = py.detach(|| {
            Case::from_scene(&path, &WorldOverrides::default(), &ArmLibrary::new())
                .map_err(|e| e.to_string())
        });
        Ok(PyProblem::new(loaded.map_err(library)?))
    }

    /// A problem between two configurations of `world` (a `World`, or a `Problem` whose world
    /// it takes and whose source it keeps: a preset's problem keeps its environment, so the
    /// shipped models still fit): a roadmap of `samples` random configurations (free of the
    /// static geometry and of self-collision unless `reject_static` is false; seeded by `seed`)
    /// with `start` and `goal` inserted as vertices 0 and 1, connected to their `k` nearest
    /// neighbours (or within `radius`), the start at step `start_time`. A configuration of the
    /// wrong length, with NaN, outside the joint limits or in collision with the static
    /// geometry raises `DynaplanError`.
    #[staticmethod]
    #[pyo3(signature = (world, start, goal, samples=1000, k=None, radius=None, seed=0, reject_static=true, start_time=0, goal_test="hold-until-rest".to_string(), deadline=None))]
    #[allow(clippy::too_many_arguments)] // the scene file's [plan] settings, one keyword each
    fn from_configurations(
        py: Python<'_>,
        world: WorldOf<'_>,
        start: Vec<f64>,
        goal: Vec<f64>,
        samples: usize,
        k: Option<usize>,
        radius: Option<f64>,
        seed: u64,
        reject_static: bool,
        start_time: usize,
        goal_test: String,
        deadline: Option<usize>,
    ) -> PyResult<PyProblem> {
        let plan = dynaplan_scenario::ScenePlan {
            start,
            goal,
            start_time,
            roadmap: dynaplan_scenario::RoadmapSettings {
                samples,
                k,
                radius,
                reject_static,
                seed,
            },
            step_seconds: None,
            goal_test: goal_test.parse().map_err(library_err)?,
            deadline,
        };
        // a problem's world and source, or a world of its own
        let (source, world) = match &world {
            WorldOf::World(w) => (
                dynaplan_scenario::CaseSource::Configurations,
                w.world.clone(),
            ),
            WorldOf::Problem(p) => (p.inner.source.clone(), p.inner.world.clone()),
        };
        let case = py
            .detach(|| Case::between(source, Arc::new(world.fork()), &plan))
            .map_err(library_err)?;
        Ok(PyProblem::new(case))
    }

    /// The problem's world, with counters of its own, for checks of your own.
    pub(crate) fn world(&self) -> crate::world::PyWorld {
        crate::world::PyWorld::of(&self.inner.world)
    }

    /// The environment preset the problem was drawn for (`None` for a scene).
    #[getter]
    fn env(&self) -> Option<String> {
        self.inner.env().map(str::to_string)
    }

    /// Degrees of freedom of the ego (columns of `vertices`).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.problem.roadmap().dof()
    }

    /// Steps during which the obstacles move (they hold their last pose afterwards).
    #[getter]
    fn horizon(&self) -> usize {
        self.inner.problem.horizon()
    }

    /// The start vertex.
    #[getter]
    fn start(&self) -> u32 {
        self.inner.problem.start()
    }

    /// The goal vertex.
    #[getter]
    fn goal(&self) -> u32 {
        self.inner.problem.goal()
    }

    /// The step at which the ego is at the start.
    #[getter]
    fn start_time(&self) -> usize {
        self.inner.problem.start_time()
    }

    /// When the goal counts as reached: `"hold-until-rest"` (the goal pose stays free until
    /// the obstacles rest) or `"arrival"` (the paper's test, the paper's presets').
    #[getter]
    fn goal_test(&self) -> &'static str {
        self.inner.problem.goal_test().name()
    }

    /// SIPP's optimal arrival step, when the problem set stores it.
    #[getter]
    fn optimal_arrival(&self) -> Option<usize> {
        self.inner.sipp_arrival
    }

    /// The names of the ego's planning joints, in configuration order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .world
            .ego()
            .chain()
            .dofs()
            .iter()
            .map(|d| d.joint_name.clone())
            .collect()
    }

    /// `[N, dof]` float64: the roadmap's vertices (configurations), row `v` is vertex `v`. Not a
    /// copy: a read-only view of the roadmap's own memory, which the problem keeps alive.
    fn vertices<'py>(this: Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        let inner = this.get().inner.clone();
        let r = inner.problem.roadmap();
        let view = ArrayView2::from_shape((r.len(), r.dof()), r.vertices())
            .expect("the roadmap stores len × dof values");
        // SAFETY: the values live in the roadmap behind the `Arc` this (frozen) Problem object
        // holds, never change and never move while it lives; the array keeps the object alive
        // as its base, and is made read-only below.
        let array = unsafe { PyArray2::borrow_from_array(&view, this.into_any()) };
        drop(array.readwrite().make_nonwriteable());
        array
    }

    /// `[E, 2]` int64: every directed edge `(from, to)` of the roadmap, self-loops included, in
    /// the order of each vertex's neighbours.
    fn edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let r = self.inner.problem.roadmap();
        let mut flat = Vec::with_capacity(2 * r.edge_count());
        for v in 0..r.len() as u32 {
            for e in r.neighbors(v) {
                flat.extend([v as i64, e.to as i64]);
            }
        }
        Array2::from_shape_vec((flat.len() / 2, 2), flat)
            .expect("two values per edge")
            .into_pyarray(py)
    }

    /// `[E]` int64: the steps each edge of `edges()` takes (same order).
    fn edge_steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let r = self.inner.problem.roadmap();
        (0..r.len() as u32)
            .flat_map(|v| r.neighbors(v).iter().map(|e| e.steps as i64))
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// `[T, o]` float32: the obstacle tokens the learned planner reads at each step (the
    /// obstacle links' world positions, then the moving shapes'), `T` = `horizon`.
    fn tokens<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = &self.inner.problem;
        let obs = p
            .observations()
            .ok_or_else(|| library("the problem has no obstacle observations"))?;
        let (t, o) = (p.horizon(), obs.token_size());
        let mut flat = Vec::with_capacity(t * o);
        for step in 0..t {
            flat.extend_from_slice(obs.obstacle_tokens(step));
        }
        Ok(Array2::from_shape_vec((t, o), flat)
            .expect("t × o tokens")
            .into_pyarray(py))
    }

    /// The obstacle arms' joint trajectories: one `[steps, dof_i]` float64 array per arm (the
    /// arm holds its last row after the end).
    fn obstacle_trajectories<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .world
            .obstacles()
            .iter()
            .map(|o| {
                let cols = o.trajectory.first().map_or(0, Vec::len);
                let flat: Vec<f64> = o.trajectory.iter().flatten().copied().collect();
                Array2::from_shape_vec((o.trajectory.len(), cols), flat)
                    .expect("rows of one arm's dimension")
                    .into_pyarray(py)
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        let p = &self.inner.problem;
        format!(
            "Problem(env={}, vertices={}, edges={}, dof={}, horizon={}, start={}, goal={})",
            self.inner.env().unwrap_or("scene"),
            p.roadmap().len(),
            p.roadmap().edge_count(),
            p.roadmap().dof(),
            p.horizon(),
            p.start(),
            p.goal()
        )
    }
}

/// A set of problems: what `dynaplan generate` writes and `dynaplan eval` reads (`.dps`).
#[pyclass(name = "ProblemSet", module = "dynaplan._dynaplan", frozen)]
pub struct PyProblemSet {
    pub(crate) header: SetHeader,
    pub(crate) specs: Arc<Vec<ProblemSpec>>,
}

impl PyProblemSet {
    /// Every problem, loaded in parallel.
    pub(crate) fn load_all(&self) -> Result<Vec<Loaded>, String> {
        let library = ArmLibrary::new();
        self.specs
            .par_iter()
            .map(|s| load_spec(s, &library).map_err(|e| e.to_string()))
            .collect()
    }
}

#[pymethods]
impl PyProblemSet {
    /// Reads a `.dps` file (a corrupt or cut-off file raises `DynaplanError`).
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<PyProblemSet> {
        let set = py.detach(|| ProblemSet::read(&path)).map_err(library)?;
        Ok(PyProblemSet {
            header: set.header,
            specs: Arc::new(set.problems),
        })
    }

    /// Writes the set to `path` as a `.dps` file (replacing it).
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| -> Result<(), String> {
            let mut w = ProblemSetWriter::create(&path, &self.header).map_err(|e| e.to_string())?;
            for s in self.specs.iter() {
                w.write(s).map_err(|e| e.to_string())?;
            }
            Ok(())
        })
        .map_err(library)
    }

    /// The environment preset of the set's problems.
    #[getter]
    fn env(&self) -> String {
        self.header.env.clone()
    }

    /// Whether the set holds hard problems (Dijkstra-H fails, SIPP solves).
    #[getter]
    fn hard(&self) -> bool {
        self.header.hard
    }

    /// The seed the set was generated with, if recorded.
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.header.set_seed
    }

    fn __len__(&self) -> usize {
        self.specs.len()
    }

    pub(crate) fn __getitem__(&self, py: Python<'_>, index: isize) -> PyResult<PyProblem> {
        let n = self.specs.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "problem {index} of a set of {n}"
            )));
        }
        let spec = &self.specs[i as usize];
        let loaded = py.detach(|| load_spec(spec, &ArmLibrary::new()))?;
        Ok(PyProblem::new(loaded))
    }

    /// Every problem of the set, loaded in parallel.
    fn problems(&self, py: Python<'_>) -> PyResult<Vec<PyProblem>> {
        let all = py.detach(|| self.load_all()).map_err(library)?;
        Ok(all.into_iter().map(PyProblem::new).collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "ProblemSet(env={}, problems={}, hard={})",
            self.header.env,
            self.specs.len(),
            self.header.hard
        )
    }
}

/// The names of the environment presets (`2arms`, `kuka7`, …).
#[pyfunction]
pub fn environments() -> Vec<String> {
    dynaplan_scenario::preset::known_environments()
}

/// Draws `count` problems of the preset `env` as `dynaplan generate` does, seeded: the same
/// arguments give the same problems. `hard` keeps only problems Dijkstra-H fails and SIPP
/// solves; `shard="I/N"` draws slice `I` of `N` of the `count` problems (for a cluster; the
/// slices of one seed join into the whole set). Uses every core; the GIL is released.
#[pyfunction]
#[pyo3(signature = (env, count, seed=0, hard=false, vertices=1000, k=50, time_model=None, shard=None))]
#[allow(clippy::too_many_arguments)] // one keyword argument per option of `dynaplan generate`
pub fn generate(
    py: Python<'_>,
    env: String,
    count: usize,
    seed: u64,
    hard: bool,
    vertices: usize,
    k: usize,
    time_model: Option<String>,
    shard: Option<String>,
) -> PyResult<PyProblemSet> {
    let time_model: Option<TimeModel> =
        time_model.map(|m| m.parse()).transpose().map_err(library)?;
    let (header, specs) = py
        .detach(|| -> Result<(SetHeader, Vec<ProblemSpec>), String> {
            let library = Arc::new(ArmLibrary::new());
            let environment = Environment::load(&env, &library).map_err(|e| e.to_string())?;
            let config = GeneratorConfig {
                samples: vertices,
                connection: Connection::Knn { k },
                time_model,
                max_attempts: if hard { 100_000 } else { 1000 },
                ..GeneratorConfig::default()
            };
            let shard = shard
                .as_deref()
                .map(|s| Shard::parse(s, count))
                .transpose()
                .map_err(|e| e.to_string())?;
            let header = SetHeader {
                env: environment.name().to_string(),
                set_seed: Some(seed),
                hard,
                generator: Some(config.clone()),
                preset: Some({
                    let mut p = environment.preset().clone();
                    p.map_paths(&|p| dynaplan_scenario::fixtures::to_portable(p));
                    p
                }),
                created_by: format!("dynaplan (Python) {}", env!("CARGO_PKG_VERSION")),
                shard,
            };
            let range = shard.map_or(0..count, |s| s.range());
            let generator =
                ProblemGenerator::new(environment, config, library).map_err(|e| e.to_string())?;
            let accept = dynaplan_eval::acceptance(hard);
            let specs = generator
                .generate(seed, range, &accept, &|_| {})
                .map_err(|e| e.to_string())?;
            Ok((header, specs))
        })
        .map_err(library)?;
    Ok(PyProblemSet {
        header,
        specs: Arc::new(specs),
    })
}

/// Where `Problem.from_configurations` takes its world from.
#[derive(FromPyObject)]
pub enum WorldOf<'py> {
    /// A world of its own.
    World(PyRef<'py, crate::world::PyWorld>),
    /// A problem's world and source.
    Problem(PyRef<'py, PyProblem>),
}
