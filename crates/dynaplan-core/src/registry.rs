//! Planners by name: one table that the command line, the evaluator and a user's own program
//! share. Each crate that ships planners registers them (`dynaplan_sipp::register`,
//! `dynaplan_gnn::register`); a user adds their own with [`PlannerRegistry::register`], and every
//! command that takes planner names then knows it.
//!
//! A planner is made on demand by its factory from [`PlannerSettings`] — the environment the
//! problems come from and the options a learned planner needs — and may build on other entries
//! of the same registry (the hybrid planner asks it for lazy SIPP).

use std::path::PathBuf;
use std::sync::Arc;

use crate::planner::Planner;

/// What a factory may read to make its planner.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// The environment the problems come from (a learned planner loads its model for it).
    pub env: Option<String>,
    /// A learned planner's checkpoint; default: the environment's shipped model.
    pub model: Option<PathBuf>,
    /// What runs a learned planner: `fused` (the fused CPU engine) or a burn backend name.
    pub backend: String,
    /// When the learned stage of a two-stage planner (hybrid, auto) gives up and the complete
    /// planner takes over: edge attempts (200 by default), or wall time too.
    pub budget: crate::Termination,
    /// Plans in all, the first included, that a learned planner makes while each ends at a dead
    /// end, the roadmap grown by more samples before each retry (ours). The default, 1
    /// ([`crate::PAPER_PLAN_ATTEMPTS`]), is the paper's protocol: one try on the problem's
    /// roadmap (0 is read as 1).
    pub plan_attempts: usize,
    /// Message-passing loops a learned planner encodes with; default: its model's.
    pub loops: Option<usize>,
    /// A learned planner encodes only the vertices on some path from start to goal at most this
    /// many times the static shortest one (in steps); default: the whole roadmap.
    pub focus: Option<f64>,
    /// A learned planner encodes the whole roadmap before its first step even where its
    /// network could encode each vertex when first read (the same plans; for comparisons).
    pub whole_encode: bool,
    /// Most one-step waits in a row a rollout planner (Dijkstra-H, the learned planners) may
    /// take; `None`: each planner's own ([`PlannerSettings::waits_or`]): the paper's rule of 1
    /// ([`crate::PAPER_MAX_WAITS`]) for Dijkstra-H and GNN-TE, more for the hybrid planners,
    /// whose complete last stage keeps them complete whatever the first one does.
    pub max_waits: Option<usize>,
    /// How a rollout planner recovers from a dead end; `None`: what its name says (`-bt`: the
    /// reference's stack, `-dfs`: depth-first, else none).
    pub backtracking: Option<crate::Backtracking>,
    /// Which of the environment's shipped models a learned planner loads: `main`, `bc` (the
    /// same run at the end of behaviour cloning, before DAgger) or `fast` (the network without
    /// node messages); `None`: what its name says (`gnn-te-bc`: `bc`; the hybrid: `fast` where
    /// shipped; else `main`). With a checkpoint named, `bc` and `fast` add their suffix to its
    /// stem (`m.json` → `m-bc`).
    pub model_variant: Option<String>,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            env: None,
            model: None,
            backend: "fused".into(),
            budget: crate::Termination::after_attempts(200),
            plan_attempts: crate::PAPER_PLAN_ATTEMPTS,
            loops: None,
            focus: None,
            whole_encode: false,
            max_waits: None,
            backtracking: None,
            model_variant: None,
        }
    }
}

impl PlannerSettings {
    /// The waits in a row a rollout planner whose own default is `default` may take.
    pub fn waits_or(&self, default: usize) -> usize {
        self.max_waits.unwrap_or(default)
    }

    /// Default settings for problems of environment `env`.
    pub fn for_env(env: impl Into<String>) -> Self {
        PlannerSettings {
            env: Some(env.into()),
            ..PlannerSettings::default()
        }
    }
}

/// One option a planner reads from [`PlannerSettings`], declared with it in the registry (as
/// OMPL's planners declare theirs with `declareParam`): the name users give it — the Python
/// keyword argument (`plan_attempts`), and with dashes the command line's flag
/// (`--plan-attempts`) — and what it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlannerParam {
    /// The keyword (snake case).
    pub name: &'static str,
    /// One line on what it does.
    pub doc: &'static str,
}

impl PlannerParam {
    /// The command line's flag for it: `--` and the name with dashes.
    pub fn flag(&self) -> String {
        format!("--{}", self.name.replace('_', "-"))
    }
}

/// The options of [`PlannerSettings`] a planner may declare, one constant each.
pub mod params {
    use super::PlannerParam;

    /// [`PlannerSettings::model`](super::PlannerSettings::model).
    pub const MODEL: PlannerParam = PlannerParam {
        name: "model",
        doc: "a GNN-TE checkpoint; default: the environment's shipped model",
    };
    /// [`PlannerSettings::backend`](super::PlannerSettings::backend).
    pub const BACKEND: PlannerParam = PlannerParam {
        name: "backend",
        doc: "what runs the network: fused (the fused CPU engine), flex, ndarray or auto",
    };
    /// [`PlannerSettings::budget`](super::PlannerSettings::budget).
    pub const BUDGET: PlannerParam = PlannerParam {
        name: "budget",
        doc: "edge attempts the learned stage may make before the complete planner takes over",
    };
    /// [`PlannerSettings::plan_attempts`](super::PlannerSettings::plan_attempts).
    pub const PLAN_ATTEMPTS: PlannerParam = PlannerParam {
        name: "plan_attempts",
        doc: "plans in all while each ends at a dead end, the roadmap grown before each retry",
    };
    /// [`PlannerSettings::loops`](super::PlannerSettings::loops).
    pub const LOOPS: PlannerParam = PlannerParam {
        name: "loops",
        doc: "message-passing loops the network encodes with; default: the model's",
    };
    /// [`PlannerSettings::focus`](super::PlannerSettings::focus).
    pub const FOCUS: PlannerParam = PlannerParam {
        name: "focus",
        doc: "encode only vertices on paths at most this many times the shortest one",
    };
    /// [`PlannerSettings::whole_encode`](super::PlannerSettings::whole_encode).
    pub const WHOLE_ENCODE: PlannerParam = PlannerParam {
        name: "whole_encode",
        doc: "encode the whole roadmap before the first step (the same plans, slower)",
    };
    /// [`PlannerSettings::backtracking`](super::PlannerSettings::backtracking).
    pub const BACKTRACKING: PlannerParam = PlannerParam {
        name: "backtracking",
        doc: "dead-end recovery: none, history (the reference's stack) or dfs; default: the name's",
    };
    /// [`PlannerSettings::model_variant`](super::PlannerSettings::model_variant).
    pub const MODEL_VARIANT: PlannerParam = PlannerParam {
        name: "model_variant",
        doc: "which shipped model: main, bc (before DAgger) or fast; default: the name's",
    };
    /// [`PlannerSettings::max_waits`](super::PlannerSettings::max_waits).
    pub const MAX_WAITS: PlannerParam = PlannerParam {
        name: "max_waits",
        doc: "most one-step waits in a row a rollout may take",
    };
}

/// Why a planner cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// No planner of that name is registered.
    #[error("unknown planner `{name}` (known: {})", known.join(", "))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The registered names.
        known: Vec<String>,
    },
    /// The planner exists but cannot be made with these settings (its model is missing, say).
    #[error("planner `{name}`: {source}")]
    Unavailable {
        /// The planner's name.
        name: String,
        /// What stopped its factory.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// Makes one planner from the registry it is in and the settings.
pub type PlannerFactory = dyn Fn(
        &PlannerRegistry,
        &PlannerSettings,
    ) -> Result<Box<dyn Planner>, Box<dyn std::error::Error + Send + Sync>>
    + Send
    + Sync;

/// One registered planner.
#[derive(Clone)]
struct Entry {
    name: String,
    summary: String,
    factory: Arc<PlannerFactory>,
    params: Vec<PlannerParam>,
}

/// Wraps a planner the registry made (the part before `+` in `sipp+shortcut`) in a
/// post-processor, from the registry and the settings.
pub type PostProcessorFactory = dyn Fn(
        &PlannerRegistry,
        &PlannerSettings,
        Box<dyn Planner>,
    ) -> Result<Box<dyn Planner>, Box<dyn std::error::Error + Send + Sync>>
    + Send
    + Sync;

/// One registered post-processor.
#[derive(Clone)]
struct PostEntry {
    suffix: String,
    summary: String,
    factory: Arc<PostProcessorFactory>,
}

/// Planners by name, in registration order, and the post-processors any of them can be wrapped
/// in (`NAME+SUFFIX`).
#[derive(Clone, Default)]
pub struct PlannerRegistry {
    entries: Vec<Entry>,
    post: Vec<PostEntry>,
}

impl std::fmt::Debug for PlannerRegistry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.names()).finish()
    }
}

impl PlannerRegistry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers (or replaces) the planner `name`, described in one line by `summary`.
    ///
    /// # Examples
    ///
    /// ```
    /// use dynaplan_core::{PlanFailure, Planner, PlannerOutput, PlannerRegistry, PlannerSettings, Problem};
    ///
    /// /// A planner that never finds anything.
    /// struct Never;
    /// impl Planner for Never {
    ///     fn name(&self) -> &str { "never" }
    ///     fn plan(&self, _: &Problem) -> PlannerOutput {
    ///         PlannerOutput { result: Err(PlanFailure::NoPath), expanded_states: 0 }
    ///     }
    /// }
    ///
    /// let mut registry = PlannerRegistry::new();
    /// registry.register("never", "gives up at once", |_, _| Ok(Box::new(Never)));
    /// let planner = registry.make("never", &PlannerSettings::default())?;
    /// assert_eq!(planner.name(), "never");
    /// assert!(registry.make("always", &PlannerSettings::default()).is_err());
    /// # Ok::<(), dynaplan_core::RegistryError>(())
    /// ```
    pub fn register<F>(&mut self, name: &str, summary: &str, factory: F) -> &mut Self
    where
        F: Fn(
                &PlannerRegistry,
                &PlannerSettings,
            ) -> Result<Box<dyn Planner>, Box<dyn std::error::Error + Send + Sync>>
            + Send
            + Sync
            + 'static,
    {
        let entry = Entry {
            name: name.to_string(),
            summary: summary.to_string(),
            factory: Arc::new(factory),
            params: Vec::new(),
        };
        match self.entries.iter_mut().find(|e| e.name == name) {
            Some(old) => *old = entry,
            None => self.entries.push(entry),
        }
        self
    }

    /// Registers (or replaces) the post-processor `suffix`: `NAME+SUFFIX` then makes planner
    /// `NAME` and wraps it with `factory` (`sipp+shortcut`). Post-processors chain
    /// (`a+x+y` is `a+x` wrapped in `y`).
    pub fn register_post_processor<F>(
        &mut self,
        suffix: &str,
        summary: &str,
        factory: F,
    ) -> &mut Self
    where
        F: Fn(
                &PlannerRegistry,
                &PlannerSettings,
                Box<dyn Planner>,
            ) -> Result<Box<dyn Planner>, Box<dyn std::error::Error + Send + Sync>>
            + Send
            + Sync
            + 'static,
    {
        let entry = PostEntry {
            suffix: suffix.to_string(),
            summary: summary.to_string(),
            factory: Arc::new(factory),
        };
        match self.post.iter_mut().find(|e| e.suffix == suffix) {
            Some(old) => *old = entry,
            None => self.post.push(entry),
        }
        self
    }

    /// The post-processors' suffixes with their summaries, in registration order.
    pub fn post_processors(&self) -> Vec<(&str, &str)> {
        self.post
            .iter()
            .map(|e| (e.suffix.as_str(), e.summary.as_str()))
            .collect()
    }

    /// `name` split into the planner it wraps and a registered post-processor, if it is one.
    fn post_processed<'n>(&self, name: &'n str) -> Option<(&'n str, &PostEntry)> {
        let (base, suffix) = name.rsplit_once('+')?;
        let post = self.post.iter().find(|e| e.suffix == suffix)?;
        Some((base, post))
    }

    /// Declares the options planner `name` reads from [`PlannerSettings`] (replacing any it
    /// declared before); the command line and the Python package offer each of them, and their
    /// tests fail when one is missing. Unknown names are ignored.
    pub fn declare_params(&mut self, name: &str, params: &[PlannerParam]) -> &mut Self {
        if let Some(e) = self.entries.iter_mut().find(|e| e.name == name) {
            e.params = params.to_vec();
        }
        self
    }

    /// The options planner `name` declared (none for an unknown name; a post-processed one's
    /// are those of the planner it wraps).
    pub fn params(&self, name: &str) -> &[PlannerParam] {
        match self.entries.iter().find(|e| e.name == name) {
            Some(e) => e.params.as_slice(),
            None => self
                .post_processed(name)
                .map_or(&[], |(base, _)| self.params(base)),
        }
    }

    /// The registered names, in registration order.
    pub fn names(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.name.as_str()).collect()
    }

    /// Whether `name` is registered, or a registered planner with registered post-processors.
    pub fn contains(&self, name: &str) -> bool {
        self.entries.iter().any(|e| e.name == name)
            || self
                .post_processed(name)
                .is_some_and(|(base, _)| self.contains(base))
    }

    /// The one-line summary of planner `name` (of its last post-processor for `NAME+SUFFIX`).
    pub fn summary(&self, name: &str) -> Option<&str> {
        match self.entries.iter().find(|e| e.name == name) {
            Some(e) => Some(e.summary.as_str()),
            None => self
                .post_processed(name)
                .filter(|(base, _)| self.contains(base))
                .map(|(_, post)| post.summary.as_str()),
        }
    }

    /// Makes the planner called `name` with `settings`.
    pub fn make(
        &self,
        name: &str,
        settings: &PlannerSettings,
    ) -> Result<Box<dyn Planner>, RegistryError> {
        let Some(entry) = self.entries.iter().find(|e| e.name == name) else {
            if let Some((base, post)) = self.post_processed(name)
                && self.contains(base)
            {
                let inner = self.make(base, settings)?;
                return (post.factory)(self, settings, inner).map_err(|source| {
                    RegistryError::Unavailable {
                        name: name.to_string(),
                        source,
                    }
                });
            }
            let mut known: Vec<String> = self.entries.iter().map(|e| e.name.clone()).collect();
            known.extend(self.post.iter().map(|e| format!("NAME+{}", e.suffix)));
            return Err(RegistryError::Unknown {
                name: name.to_string(),
                known,
            });
        };
        (entry.factory)(self, settings).map_err(|source| RegistryError::Unavailable {
            name: name.to_string(),
            source,
        })
    }
}
