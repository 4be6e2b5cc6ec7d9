//! The learned planners in a [`PlannerRegistry`]: `gnn-te`, `gnn-te-bt`, `gnn-te-dfs`,
//! `gnn-te-bc`, `hybrid` (GNN-TE with depth-first backtracking under an edge budget, then the
//! registry's `lazy-sipp` on the same problem through one check cache) and `auto` (lazy SIPP
//! under a budget worth one encode, then the hybrid: [`crate::cost_model`]). The hybrid's
//! learned stage loads the environment's fast model where one is shipped ([`FAST_SUFFIX`]).

use std::path::{Path, PathBuf};

use dynaplan_core::{Backtracking, Planner, PlannerRegistry, PlannerSettings};

use crate::backend::ComputeBackend;
use crate::checkpoint::load_checkpoint;
use crate::cost_model::{CostModel, CostModelPlanner};
use crate::planner::{Focus, GnnTePlanner, Resample};

/// The learned planners [`register`] adds, `hybrid` and `auto` last.
pub const LEARNED_PLANNERS: &[&str] = &[
    "gnn-te",
    "gnn-te-bt",
    "gnn-te-dfs",
    "gnn-te-bc",
    "hybrid",
    "auto",
];

/// A learned planner asked for without a checkpoint, for an environment with no shipped model.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MissingModel {
    /// No environment was given to look a shipped model up for.
    #[error("a learned planner needs a checkpoint or an environment whose shipped model it loads")]
    NoEnvironment,
    /// Nothing is shipped for the environment.
    #[error(
        "no trained GNN-TE model is shipped for `{env}` (looked for {}); name a checkpoint",
        path.display()
    )]
    NotShipped {
        /// The environment.
        env: String,
        /// Where the shipped model would be.
        path: PathBuf,
    },
}

/// The manifest path of the model shipped for `env` (`ENV.json` in `dynaplan-models`, which
/// `fixtures/models/` links to in the workspace), whether or not it exists.
pub fn shipped_model(env: &str) -> PathBuf {
    dynaplan_models::shipped(env)
}

/// `path` with `suffix` added to its stem (`m.json` + `-bc` → `m-bc`).
fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut name = path.with_extension("").into_os_string();
    name.push(suffix);
    PathBuf::from(name)
}

/// Which of an environment's shipped models a learned planner loads
/// ([`PlannerSettings::model_variant`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ModelVariant {
    /// `ENV`: the shipped model (after DAgger).
    Main,
    /// `ENV-bc`: the same run at the end of behaviour cloning.
    Bc,
    /// `ENV-fast`: the network without node messages.
    Fast,
    /// `ENV-fast` where shipped, else `ENV` (the first stage of `hybrid` and `auto`).
    FastIfShipped,
}

impl ModelVariant {
    /// The variant `settings` asks for, else `default`.
    fn from_settings(
        settings: &PlannerSettings,
        default: ModelVariant,
    ) -> Result<ModelVariant, String> {
        match settings.model_variant.as_deref() {
            None => Ok(default),
            Some("main") => Ok(ModelVariant::Main),
            Some("bc") => Ok(ModelVariant::Bc),
            Some("fast") => Ok(ModelVariant::Fast),
            Some(other) => Err(format!(
                "unknown model variant `{other}` (known: main, bc, fast)"
            )),
        }
    }

    /// What the variant adds to a checkpoint's stem.
    fn suffix(self) -> &'static str {
        match self {
            ModelVariant::Main | ModelVariant::FastIfShipped => "",
            ModelVariant::Bc => "-bc",
            ModelVariant::Fast => FAST_SUFFIX,
        }
    }
}

/// What a learned planner's name says when the settings do not: its backtracking and model.
fn name_defaults(name: &str) -> (Backtracking, ModelVariant) {
    match name {
        "gnn-te-bt" => (Backtracking::PAPER, ModelVariant::Main),
        "gnn-te-dfs" => (Backtracking::DEPTH_FIRST, ModelVariant::Main),
        "gnn-te-bc" => (Backtracking::None, ModelVariant::Bc),
        _ => (Backtracking::None, ModelVariant::Main),
    }
}

/// The learned planner `name` (one of the first four of [`LEARNED_PLANNERS`]) with `settings`.
fn learned(
    name: &str,
    settings: &PlannerSettings,
) -> Result<GnnTePlanner, Box<dyn std::error::Error + Send + Sync>> {
    let (backtracking, variant) = name_defaults(name);
    learned_with(settings, backtracking, variant)
}

/// A learned planner with `settings`, its backtracking and model variant defaulting to
/// `backtracking` and `variant`: the checkpoint named (with the variant's suffix), else the
/// environment's shipped model of that variant.
fn learned_with(
    settings: &PlannerSettings,
    backtracking: Backtracking,
    variant: ModelVariant,
) -> Result<GnnTePlanner, Box<dyn std::error::Error + Send + Sync>> {
    let backend: ComputeBackend = settings.backend.parse()?;
    let variant = ModelVariant::from_settings(settings, variant)?;
    let backtracking = settings.backtracking.unwrap_or(backtracking);
    // a preset's variant (kuka7-capsules) is served by the models of the preset it varies
    let env = settings
        .env
        .as_deref()
        .map(dynaplan_scenario::preset::model_environment);
    let path = match (&settings.model, &env) {
        (Some(model), _) => with_suffix(model, variant.suffix()),
        (None, Some(env)) => {
            // the fast model where one is shipped (the hybrid's), else the variant's
            let preferred = (variant == ModelVariant::FastIfShipped)
                .then(|| with_suffix(&shipped_model(env), FAST_SUFFIX).with_extension("json"))
                .filter(|p| p.is_file());
            let path = preferred.unwrap_or_else(|| {
                with_suffix(&shipped_model(env), variant.suffix()).with_extension("json")
            });
            if !path.is_file() {
                return Err(Box::new(MissingModel::NotShipped {
                    env: env.clone(),
                    path,
                }));
            }
            path
        }
        (None, None) => return Err(Box::new(MissingModel::NoEnvironment)),
    };
    let (model, manifest) = load_checkpoint(&path, env.as_deref(), &backend.device())?;
    let mut planner = GnnTePlanner::on_backend(model, manifest.config, backend);
    if settings.plan_attempts > 1 {
        planner = planner.with_resampling(Resample {
            attempts: settings.plan_attempts,
            ..Resample::default()
        });
    }
    if let Some(loops) = settings.loops {
        planner = planner.with_loops(loops)?;
    }
    if settings.whole_encode {
        planner = planner.with_whole_encode();
    }
    if let Some(stretch) = settings.focus {
        planner = planner.with_focus(Focus::new(stretch)?);
    }
    planner.rollout.max_waits = settings.waits_or(dynaplan_core::PAPER_MAX_WAITS);
    planner.rollout.backtracking = backtracking;
    if variant == ModelVariant::Bc {
        // the paper's "without DAgger" rows
        let name = format!("{}-bc", planner.name());
        planner = planner.named(name);
    }
    Ok(planner)
}

/// The shipped model the first stage of `hybrid` and `auto` loads when an environment ships it
/// (`ENV-fast`: a network without node messages, whose encode costs a third of the main model's;
/// docs/benchmarks.md), else the environment's model.
pub const FAST_SUFFIX: &str = "-fast";

/// Most waits in a row the learned stage of `hybrid` and `auto` takes unless told otherwise: the
/// paper's horizon (T = 40 steps, after which its obstacles rest), so that it may wait out an
/// obstacle as long as the obstacle moves. The hard iiwa problems need many waits at the start
/// (docs/results.md), and lazy SIPP after the learned stage keeps the planner complete whatever
/// it waits.
pub const HYBRID_MAX_WAITS: usize = 40;

/// The two stages of `hybrid` and `auto`: GNN-TE with depth-first backtracking (no dead-end
/// retry: the complete planner after it replaces it), on the environment's fast model when it
/// ships one ([`FAST_SUFFIX`]), and the registry's `lazy-sipp`.
fn learned_then_complete(
    registry: &PlannerRegistry,
    settings: &PlannerSettings,
) -> Result<(GnnTePlanner, Box<dyn Planner>), Box<dyn std::error::Error + Send + Sync>> {
    let mut first = learned_with(
        settings,
        Backtracking::DEPTH_FIRST,
        ModelVariant::FastIfShipped,
    )?;
    first.resample = None;
    first.rollout.max_waits = settings.waits_or(HYBRID_MAX_WAITS);
    Ok((first, registry.make("lazy-sipp", settings)?))
}

/// Registers the learned planners ([`LEARNED_PLANNERS`]). `hybrid` makes `lazy-sipp` from the
/// registry when it is made, so register the complete planners too (`dynaplan_sipp::register`).
pub fn register(registry: &mut PlannerRegistry) -> &mut PlannerRegistry {
    let summaries = [
        "GNN-TE: the learned planner, greedy on its edge scores",
        "GNN-TE with the reference's backtracking stack (gnn-te, backtracking history)",
        "GNN-TE with depth-first backtracking over the top 5 edges (backtracking dfs)",
        "GNN-TE with the model at the end of behaviour cloning (model variant bc)",
    ];
    use dynaplan_core::params::{
        BACKEND, BACKTRACKING, BUDGET, FOCUS, LOOPS, MAX_WAITS, MODEL, MODEL_VARIANT,
        PLAN_ATTEMPTS, WHOLE_ENCODE,
    };
    for (&name, summary) in LEARNED_PLANNERS.iter().zip(summaries) {
        registry
            .register(name, summary, move |_, settings| {
                Ok(Box::new(learned(name, settings)?) as Box<dyn Planner>)
            })
            .declare_params(
                name,
                &[
                    MODEL,
                    MODEL_VARIANT,
                    BACKEND,
                    PLAN_ATTEMPTS,
                    LOOPS,
                    FOCUS,
                    WHOLE_ENCODE,
                    MAX_WAITS,
                    BACKTRACKING,
                ],
            );
    }
    // the two-stage planners: no dead-end retry (the complete stage replaces it), a budget
    let staged = [
        MODEL,
        MODEL_VARIANT,
        BACKEND,
        BUDGET,
        LOOPS,
        FOCUS,
        WHOLE_ENCODE,
        MAX_WAITS,
        BACKTRACKING,
    ];
    registry.register(
        "hybrid",
        "GNN-TE (depth-first) under an edge budget, then lazy SIPP through the same cache",
        |registry, settings| {
            let (first, complete) = learned_then_complete(registry, settings)?;
            Ok(Box::new(first.hybrid(settings.budget, complete)))
        },
    );
    registry.register(
        "auto",
        "lazy SIPP under a budget worth one encode, then the hybrid (a cost model picks)",
        |registry, settings| {
            let (mut learned, complete) = learned_then_complete(registry, settings)?;
            learned.rollout.until = settings.budget;
            Ok(Box::new(CostModelPlanner::new(
                learned,
                complete,
                CostModel::default(),
            )))
        },
    );
    registry
        .declare_params("hybrid", &staged)
        .declare_params("auto", &staged)
}
