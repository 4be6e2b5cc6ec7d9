//! Where `dynaplan plan` and `dynaplan render` get their problem: one problem of a set, or a
//! scene file with a `[plan]` section (any robot, any moving scene, no problem set).

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use dynaplan_core::{Planner, Problem};
use dynaplan_roadmap::{ProblemSet, RoadmapBuilder};
use dynaplan_robot::{ArmLibrary, SceneFile, World};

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

/// The problem to plan, and what the reports say about it.
pub struct Loaded {
    /// The environment preset the problem was drawn for, `None` for a scene.
    pub env: Option<String>,
    /// What the reports call it: the preset and the problem index, or the scene file.
    pub label: String,
    /// The world.
    pub world: Arc<World>,
    /// The problem.
    pub problem: Problem,
    /// SIPP's optimal arrival when the set stores it.
    pub sipp_arrival: Option<usize>,
    /// Seconds per step the scene asks of its trajectory.
    pub step_seconds: Option<f64>,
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
    pub fn load(
        &self,
        world_args: &super::WorldArgs,
    ) -> Result<Loaded, Box<dyn std::error::Error>> {
        if let Some(path) = &self.scene {
            return load_scene(path, world_args);
        }
        let path = self
            .problems
            .as_ref()
            .ok_or("give --problems FILE or --scene FILE")?;
        let set = ProblemSet::read(path)?;
        let mut spec = set.get(self.index)?.clone();
        world_args.apply(&mut spec);
        let instance = spec.instantiate(&ArmLibrary::new())?;
        Ok(Loaded {
            env: Some(spec.env.clone()),
            label: format!("problem {} ({})", self.index, spec.env),
            world: instance.world,
            problem: instance.problem,
            sipp_arrival: spec.sipp_arrival,
            step_seconds: None,
        })
    }
}

fn load_scene(
    path: &std::path::Path,
    world_args: &super::WorldArgs,
) -> Result<Loaded, Box<dyn std::error::Error>> {
    let scene = SceneFile::load(path)?;
    let plan = scene.plan.as_ref().ok_or_else(|| {
        format!(
            "scene {} has no [plan] section: give the start and goal configurations there",
            path.display()
        )
    })?;
    let mut spec = scene.world.clone();
    if let Some(m) = world_args.time_model {
        spec.time_model = m;
    }
    if let Some(c) = world_args.clearance {
        spec.clearance = c;
    }
    let world = Arc::new(spec.build(&ArmLibrary::new())?);
    let problem = RoadmapBuilder::from_settings(&plan.roadmap)?
        .problem(world.clone(), &plan.start, &plan.goal, plan.start_time)?
        .with_goal_test(world_args.goal_test.unwrap_or(plan.goal_test))
        .with_deadline(plan.deadline);
    Ok(Loaded {
        env: None,
        label: format!("scene {}", path.display()),
        world,
        problem,
        sipp_arrival: None,
        step_seconds: plan.step_seconds,
    })
}

/// The planner `name` for `loaded`'s problem: a learned planner on a scene needs a model given.
pub fn planner_for(
    name: &str,
    loaded: &Loaded,
    models: &super::ModelArgs,
) -> Result<Box<dyn Planner>, Box<dyn std::error::Error>> {
    match &loaded.env {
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
