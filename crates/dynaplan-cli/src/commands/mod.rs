//! One module per subcommand, plus the shared argument parsers.

pub mod demo;
pub mod envs;
pub mod eval;
pub mod generate;
pub mod interop;
pub mod merge;
pub mod numbers;
pub mod output;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod render;
pub mod replan;
pub mod robot;
pub mod scene;
pub mod source;
pub mod train;

/// `println!` that returns the write error instead of panicking (a closed pipe ends the
/// command quietly; see `main`).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}
pub(crate) use outln;

/// The `--planner` help: every planner the registry holds, with its one-line summary (derived
/// from the registry, so that `--help` cannot fall behind it).
pub fn planner_help() -> String {
    let registry = dynaplan::planners();
    let mut lines = vec!["The planner, by name:".to_string()];
    for name in registry.names() {
        lines.push(format!(
            "  {name}: {}",
            registry.summary(name).unwrap_or_default()
        ));
    }
    for (suffix, summary) in registry.post_processors() {
        lines.push(format!(
            "  NAME+{suffix} (any planner above, e.g. sipp+{suffix}): {summary}"
        ));
    }
    lines.join("\n")
}

/// Any error a command reports: printed as one line.
pub type CmdResult = Result<(), Box<dyn std::error::Error>>;

/// Reads the JSON file `path` as a `what` (e.g. "run log"), or one readable error line.
pub fn read_json<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    what: &str,
) -> Result<T, String> {
    let text = dynaplan_robot::limits::read_text(path, dynaplan_robot::limits::MAX_TEXT_BYTES)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{} is not {what}: {e}", path.display()))
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json(value: &impl serde::Serialize) -> CmdResult {
    outln!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Parses `NAME=VALUE` pairs of frozen joints.
pub fn parse_frozen(
    specs: &[String],
) -> Result<std::collections::BTreeMap<String, f64>, Box<dyn std::error::Error>> {
    let mut out = std::collections::BTreeMap::new();
    for s in specs {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| format!("--freeze `{s}` is not of the form JOINT=VALUE"))?;
        if out
            .insert(
                name.to_string(),
                dynaplan_scenario::pose::parse_scalar(value)?,
            )
            .is_some()
        {
            return Err(format!("--freeze names joint `{name}` more than once").into());
        }
    }
    Ok(out)
}

/// Where learned planners come from: a checkpoint, or the environment's shipped model.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// GNN-TE checkpoint (`NAME.json` + `NAME.bpk`); default: the environment's shipped model
    /// in fixtures/models/. `gnn-te-bc` loads `NAME-bc` (the model before DAgger).
    #[arg(long)]
    pub model: Option<std::path::PathBuf>,
    /// What runs learned planners: fused (the fused CPU engine), or a burn backend: flex,
    /// ndarray, or auto (burn's default device, a GPU when one is compiled in; `BURN_DEVICE`
    /// picks).
    #[arg(long, default_value = "fused")]
    pub backend: String,
    /// `hybrid`: edge attempts GNN-TE (depth-first backtracking) may make before lazy SIPP
    /// takes over.
    #[arg(long, default_value_t = 200)]
    pub budget: u64,
    /// Plans in all, the first included, that `gnn-te`, `gnn-te-bt`, `gnn-te-dfs` and
    /// `gnn-te-bc` make while each ends at a dead end, the roadmap grown by 200 samples, encoded
    /// again and planned from the start before each retry (ours). 1, the default, is the
    /// paper's protocol: one try on the problem's roadmap.
    #[arg(long, value_name = "N", default_value_t = dynaplan_core::PAPER_PLAN_ATTEMPTS,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub plan_attempts: usize,
    /// Message-passing loops the learned planners encode with (default: the model's).
    #[arg(long)]
    pub loops: Option<usize>,
    /// Learned planners encode only the vertices on some path from start to goal at most this
    /// many times the static shortest one, in steps (e.g. 1.5; default: the whole roadmap).
    #[arg(long, value_name = "STRETCH")]
    pub focus: Option<f64>,
    /// Learned planners encode the whole roadmap before the first step even where the model
    /// (one without node messages, as the fast models) could encode each vertex when a step
    /// first reads it: the same plans, slower; for comparisons.
    #[arg(long)]
    pub whole_encode: bool,
    /// Most one-step waits in a row the rollout planners (Dijkstra-H, GNN-TE, the learned stage
    /// of hybrid and auto) may take; 0 forbids waiting. Default: 1, the paper's rule, for
    /// Dijkstra-H and GNN-TE; 40 for hybrid and auto.
    #[arg(long)]
    pub max_waits: Option<usize>,
    /// How Dijkstra-H and the learned planners recover from a dead end: `none`, `history`
    /// (the reference's stack; `history:N` pushes N) or `dfs` (depth-first over the top 5;
    /// `dfs:K`). Default: what the planner's name says (`-bt`: history, `-dfs` and the learned
    /// stage of hybrid and auto: dfs, else none).
    #[arg(long, value_name = "RULE")]
    pub backtracking: Option<dynaplan_core::Backtracking>,
    /// Which of the environment's shipped models the learned planners load: `main`, `bc` (the
    /// same run at the end of behaviour cloning) or `fast` (no node messages). Default: what
    /// the planner's name says (`gnn-te-bc`: bc; hybrid and auto: fast where shipped).
    #[arg(long, value_name = "VARIANT")]
    pub model_variant: Option<String>,
}

impl Default for ModelArgs {
    fn default() -> Self {
        ModelArgs {
            model: None,
            backend: "fused".into(),
            budget: 200,
            plan_attempts: dynaplan_core::PAPER_PLAN_ATTEMPTS,
            loops: None,
            focus: None,
            whole_encode: false,
            max_waits: None,
            backtracking: None,
            model_variant: None,
        }
    }
}

/// How the problems' worlds are checked, overriding what their files say.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct WorldArgs {
    /// How the time between steps is checked: `continuous` (certified between the steps) or
    /// `discrete` (the paper's: at the steps only); default: what each problem's world says.
    #[arg(long, value_name = "MODEL")]
    pub time_model: Option<dynaplan_robot::TimeModel>,
    /// A distance (metres) the ego must keep from every obstacle; default: each world's own.
    #[arg(long, value_name = "METRES")]
    pub clearance: Option<f64>,
    /// When the goal counts as reached: `hold-until-rest` (the goal pose stays free from the
    /// arrival until the obstacles rest) or `arrival` (the paper's); default: what each problem
    /// says (the paper's presets: `arrival`; scenes: `hold-until-rest`).
    #[arg(long, value_name = "TEST")]
    pub goal_test: Option<dynaplan_core::GoalTest>,
}

impl WorldArgs {
    /// The overrides as the scenario layer takes them.
    pub fn overrides(&self) -> dynaplan_scenario::WorldOverrides {
        dynaplan_scenario::WorldOverrides {
            time_model: self.time_model,
            clearance: self.clearance,
            goal_test: self.goal_test,
        }
    }

    /// Applies the overrides to one problem (its world, its goal test). A problem they change
    /// loses the optimum stored with it (SIPP's arrival in the world it was drawn in).
    pub fn apply(&self, spec: &mut dynaplan_scenario::ProblemSpec) {
        self.overrides().apply(spec);
    }
}

impl ModelArgs {
    /// The registry's settings for problems of `env`.
    pub fn settings(&self, env: &str) -> dynaplan_core::PlannerSettings {
        dynaplan_core::PlannerSettings {
            env: Some(env.to_string()),
            model: self.model.clone(),
            backend: self.backend.clone(),
            budget: dynaplan_core::Termination::after_attempts(self.budget),
            plan_attempts: self.plan_attempts,
            loops: self.loops,
            focus: self.focus,
            whole_encode: self.whole_encode,
            max_waits: self.max_waits,
            backtracking: self.backtracking,
            model_variant: self.model_variant.clone(),
        }
    }
}

/// The planner called `name` for problems of environment `env`, or an error listing the known
/// names (or saying which model is missing).
pub fn planner_named(
    name: &str,
    env: &str,
    models: &ModelArgs,
) -> Result<Box<dyn dynaplan_core::Planner>, Box<dyn std::error::Error>> {
    Ok(dynaplan::planners().make(name, &models.settings(env))?)
}
