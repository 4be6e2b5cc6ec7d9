//! One problem made concrete, with what the front doors report about it: where it came from (a
//! preset's problem set or a scene file), its world, its problem and the optimum stored with it.
//! The command-line tool and the Python package both load through [`Case`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use dynaplan_core::Problem;
use dynaplan_robot::{GoalTest, TimeModel, World};

use crate::error::{ProblemSetError, Result};
use crate::file::ProblemSet;
use crate::problem_spec::ProblemSpec;
use crate::scene::{ArmLibrary, SceneFile, WorldSpec};

/// Changes to a problem's world and goal test asked for on top of what its file says.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WorldOverrides {
    /// Another time model (continuous or the paper's discrete one).
    pub time_model: Option<TimeModel>,
    /// Another clearance for every obstacle (metres).
    pub clearance: Option<f64>,
    /// Another goal test.
    pub goal_test: Option<GoalTest>,
}

impl WorldOverrides {
    /// Applies the overrides to a world description.
    pub fn apply_to_world(&self, world: &mut WorldSpec) {
        if let Some(m) = self.time_model {
            world.time_model = m;
        }
        if let Some(c) = self.clearance {
            world.clearance = c;
        }
    }

    /// Applies the overrides to one problem (its world, its goal test). A problem they change
    /// loses the optimum stored with it (SIPP's arrival in the world it was drawn in).
    pub fn apply(&self, spec: &mut ProblemSpec) {
        let before = (spec.world.time_model, spec.world.clearance, spec.goal_test);
        self.apply_to_world(&mut spec.world);
        if let Some(g) = self.goal_test {
            spec.goal_test = g;
        }
        if (spec.world.time_model, spec.world.clearance, spec.goal_test) != before {
            spec.sipp_arrival = None;
        }
    }
}

/// Where a [`Case`] came from.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseSource {
    /// A problem drawn for an environment preset (from a set, or a spec of its own).
    Preset {
        /// The preset's name.
        env: String,
        /// Its index in the set it was read from, if any.
        index: Option<usize>,
    },
    /// A scene file with a `[plan]` section.
    Scene {
        /// The file.
        path: PathBuf,
    },
}

/// A problem made concrete, with its world and what reports say about it.
#[derive(Clone)]
pub struct Case {
    /// Where it came from.
    pub source: CaseSource,
    /// The world (counted; the problem's checker and observations).
    pub world: Arc<World>,
    /// The problem.
    pub problem: Problem,
    /// SIPP's optimal arrival, when the set stores it (and no override changed the problem).
    pub sipp_arrival: Option<usize>,
    /// Seconds per step a scene asks of its trajectory.
    pub step_seconds: Option<f64>,
}

impl Case {
    /// The problem of a spec (a set's record, or one of its own).
    pub fn from_spec(spec: &ProblemSpec, library: &ArmLibrary) -> Result<Case> {
        let instance = spec.instantiate(library)?;
        Ok(Case {
            source: CaseSource::Preset {
                env: spec.env.clone(),
                index: None,
            },
            world: instance.world,
            problem: instance.problem,
            sipp_arrival: spec.sipp_arrival,
            step_seconds: None,
        })
    }

    /// Problem `index` of the set in `path`, the overrides applied.
    pub fn from_set(
        path: &Path,
        index: usize,
        overrides: &WorldOverrides,
        library: &ArmLibrary,
    ) -> Result<Case> {
        let set = ProblemSet::read(path)?;
        let mut spec = set.get(index)?.clone();
        overrides.apply(&mut spec);
        let mut case = Case::from_spec(&spec, library)?;
        case.source = CaseSource::Preset {
            env: spec.env,
            index: Some(index),
        };
        Ok(case)
    }

    /// The problem a scene file with a `[plan]` section describes (its world, start, goal,
    /// roadmap settings, goal test and deadline), the overrides applied.
    pub fn from_scene(
        path: &Path,
        overrides: &WorldOverrides,
        library: &ArmLibrary,
    ) -> Result<Case> {
        let scene = SceneFile::load(path)?;
        let plan = scene.plan.as_ref().ok_or_else(|| ProblemSetError::Format {
            path: path.to_path_buf(),
            message: "the scene has no [plan] section: give the start and goal configurations \
                      there"
                .into(),
        })?;
        let mut spec = scene.world.clone();
        overrides.apply_to_world(&mut spec);
        let world = Arc::new(spec.build(library)?);
        let problem = plan
            .roadmap
            .builder()?
            .problem(world.clone(), &plan.start, &plan.goal, plan.start_time)?
            .with_goal_test(overrides.goal_test.unwrap_or(plan.goal_test))
            .with_deadline(plan.deadline);
        Ok(Case {
            source: CaseSource::Scene {
                path: path.to_path_buf(),
            },
            world,
            problem,
            sipp_arrival: None,
            step_seconds: plan.step_seconds,
        })
    }

    /// The environment preset the problem was drawn for (`None` for a scene).
    pub fn env(&self) -> Option<&str> {
        match &self.source {
            CaseSource::Preset { env, .. } => Some(env),
            CaseSource::Scene { .. } => None,
        }
    }

    /// What reports call it: the problem index and its preset, or the scene file.
    pub fn label(&self) -> String {
        match &self.source {
            CaseSource::Preset {
                env,
                index: Some(i),
            } => format!("problem {i} ({env})"),
            CaseSource::Preset { env, index: None } => format!("a problem of {env}"),
            CaseSource::Scene { path } => format!("scene {}", path.display()),
        }
    }
}
