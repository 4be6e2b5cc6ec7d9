//! Where `dynaplan plan` and `dynaplan render` get their problem: one problem of a set, or a
//! scene file with a `[plan]` section (any robot, any moving scene, no problem set).

use std::path::PathBuf;

use clap::Args;
use dynaplan_core::Planner;
use dynaplan_scenario::{ArmLibrary, Case};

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
        if let Some(path) = &self.scene {
            return Ok(Case::from_scene(path, &overrides, &library)?);
        }
        let path = self
            .problems
            .as_ref()
            .ok_or("give --problems FILE or --scene FILE")?;
        Ok(Case::from_set(path, self.index, &overrides, &library)?)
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
