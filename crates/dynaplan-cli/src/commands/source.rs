//! Where `dynaplan plan` and `dynaplan render` get their problem: one problem of a set, or a
//! scene file with a `[plan]` section (any robot, any moving scene, no problem set).

use std::path::PathBuf;

use clap::Args;
use dynaplan_core::Planner;
use std::sync::Arc;

use dynaplan_scenario::{ArmLibrary, Case, CaseSource, RoadmapSettings, ScenePlan, WorldOverrides};

/// A problem of a set, or a scene.
#[derive(Args)]
pub struct SourceArgs {
    /// Problem-set file.
    #[arg(long, required_unless_present = "scene", conflicts_with = "scene")]
    problems: Option<PathBuf>,
    /// Index of the problem in the set.
    #[arg(long, default_value_t = 0)]
    index: usize,
    /// A scene file (TOML or JSON) with a `[plan]` section: its world, start, goal and roadmap
    /// settings make the problem (instead of a problem set).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Plan from this configuration instead (joint values, comma-separated; with --goal), in
    /// the world of the set's problem or of the scene, on a roadmap of its own.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "goal"
    )]
    start: Option<Vec<f64>>,
    /// Plan to this configuration instead (joint values, comma-separated; with --start).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "start"
    )]
    goal: Option<Vec<f64>>,
    /// Random configurations of the roadmap between --start and --goal.
    #[arg(long, default_value_t = 1000, requires = "start")]
    samples: usize,
    /// Nearest neighbours per vertex of that roadmap (default 50).
    #[arg(long, requires = "start")]
    k: Option<usize>,
    /// Seed of that roadmap's samples.
    #[arg(long, default_value_t = 0, requires = "start")]
    roadmap_seed: u64,
}

impl SourceArgs {
    /// The files this command reads (an output must not overwrite them).
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        self.problems
            .iter()
            .chain(&self.scene)
            .map(PathBuf::as_path)
            .collect()
    }

    /// Loads the problem, the world overrides applied.
    pub fn load(&self, world_args: &super::WorldArgs) -> Result<Case, Box<dyn std::error::Error>> {
        let overrides = world_args.overrides();
        let library = ArmLibrary::new();
        let between = self.between(&overrides);
        if let Some(path) = &self.scene {
            return Ok(match between {
                // the scene's world alone: its [plan] section, if any, gives way
                Some(plan) => Case::between(
                    CaseSource::Scene { path: path.clone() },
                    Arc::new(Case::world_of_scene(path, &overrides, &library)?),
                    &plan,
                )?,
                None => Case::from_scene(path, &overrides, &library)?,
            });
        }
        let path = self
            .problems
            .as_ref()
            .ok_or("give --problems FILE or --scene FILE")?;
        let case = Case::from_set(path, self.index, &overrides, &library)?;
        Ok(match between {
            Some(plan) => case.with_plan(&plan)?,
            None => case,
        })
    }

    /// The problem between --start and --goal, when they are given.
    fn between(&self, overrides: &WorldOverrides) -> Option<ScenePlan> {
        let (start, goal) = (self.start.clone()?, self.goal.clone()?);
        Some(ScenePlan {
            start,
            goal,
            start_time: 0,
            roadmap: RoadmapSettings {
                samples: self.samples,
                k: self.k,
                radius: None,
                reject_static: true,
                seed: self.roadmap_seed,
            },
            step_seconds: None,
            goal_test: overrides.goal_test.unwrap_or_default(),
            deadline: None,
        })
    }
}

/// The planner `name` for `loaded`'s problem: a learned planner on a scene needs a model given.
pub fn planner_for(
    name: &str,
    loaded: &Case,
    models: &super::ModelArgs,
) -> Result<Box<dyn Planner>, Box<dyn std::error::Error>> {
    match loaded.env() {
        Some(env) => super::planner_named(name, env, models),
        None => {
            if dynaplan_gnn::LEARNED_PLANNERS.contains(&name) && models.model.is_none() {
                return Err(format!(
                    "`{name}` is a learned planner and no shipped model fits a scene file: the \
                     shipped models are trained on the paper's environments (`dynaplan envs`) \
                     for their robots and obstacles; plan the scene with sipp or lazy-sipp, or \
                     give a model trained for it with --model"
                )
                .into());
            }
            let mut settings = models.settings("");
            settings.env = None;
            Ok(dynaplan::planners().make(name, &settings)?)
        }
    }
}
