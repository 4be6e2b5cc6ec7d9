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
use crate::scene_plan::ScenePlan;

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
    /// A start and a goal configuration in a world given directly ([`Case::between`]).
    Configurations,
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
        let world = Arc::new(scene_world(&scene, overrides, library)?);
        let mut case = Case::between(
            CaseSource::Scene {
                path: path.to_path_buf(),
            },
            world,
            plan,
        )?;
        if let Some(g) = overrides.goal_test {
            case.problem = case.problem.with_goal_test(g);
        }
        Ok(case)
    }

    /// The world a scene file describes (its `[plan]` section, if any, not read), the
    /// overrides applied: what `World.from_scene` gives Python callers.
    pub fn world_of_scene(
        path: &Path,
        overrides: &WorldOverrides,
        library: &ArmLibrary,
    ) -> Result<World> {
        scene_world(&SceneFile::load(path)?, overrides, library)
    }

    /// A problem between two configurations of `world`: a roadmap built by `plan`'s settings
    /// with the start and the goal inserted (vertices 0 and 1), its start step, goal test and
    /// deadline. Bad configurations (wrong dimension, NaN, outside the joint limits, in
    /// collision with the static geometry) are refused with the one that is bad.
    pub fn between(source: CaseSource, world: Arc<World>, plan: &ScenePlan) -> Result<Case> {
        let problem = plan
            .roadmap
            .builder()?
            .problem(world.clone(), &plan.start, &plan.goal, plan.start_time)?
            .with_goal_test(plan.goal_test)
            .with_deadline(plan.deadline);
        Ok(Case {
            source,
            world,
            problem,
            sipp_arrival: None,
            step_seconds: plan.step_seconds,
        })
    }

    /// This case's world with another start and goal (and roadmap): [`Case::between`] from the
    /// same source, for planning between configurations of a drawn problem's world.
    pub fn with_plan(&self, plan: &ScenePlan) -> Result<Case> {
        Case::between(self.source.clone(), Arc::new(self.world.fork()), plan)
    }

    /// The environment preset the problem was drawn for (`None` for a scene).
    pub fn env(&self) -> Option<&str> {
        match &self.source {
            CaseSource::Preset { env, .. } => Some(env),
            CaseSource::Scene { .. } | CaseSource::Configurations => None,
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
            CaseSource::Configurations => "a problem between two configurations".to_string(),
        }
    }
}

/// The world of a loaded scene file, the overrides applied.
fn scene_world(
    scene: &SceneFile,
    overrides: &WorldOverrides,
    library: &ArmLibrary,
) -> Result<World> {
    let mut spec = scene.world.clone();
    overrides.apply_to_world(&mut spec);
    Ok(spec.build(library)?)
}
