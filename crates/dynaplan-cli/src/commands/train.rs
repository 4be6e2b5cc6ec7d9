//! `dynaplan train`: behaviour cloning of SIPP on a problem set, then DAgger rounds with
//! hard-problem mining, with a validation success rate per epoch, a CSV log, checkpoints and
//! `--resume`. The schedule is `dynaplan_train::TrainingRun`'s; this parses the options, loads
//! the problem sets and prints the progress.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use dynaplan_core::Problem;
use dynaplan_gnn::{ComputeBackend, GnnTeConfig};
use dynaplan_scenario::{ArmLibrary, ProblemSet};
use dynaplan_train::{
    DaggerConfig, EpochLog, RoundLog, RunObserver, RunProblems, RunStart, Schedule, TrainConfig,
    TrainingData, TrainingRun,
};

use super::{CmdResult, outln, progress};

/// Arguments of `dynaplan train`.
#[derive(Args)]
pub struct TrainArgs {
    /// Environment the model is for (must match the problem sets).
    #[arg(long)]
    env: String,
    /// Training problem sets: one, or several joined by commas whose problems train together
    /// in the order given (roadmaps of mixed sizes, say).
    #[arg(long, required = true, value_delimiter = ',')]
    train: Vec<PathBuf>,
    /// Validation problem set (success rate of GNN-TE after each epoch).
    #[arg(long)]
    val: Option<PathBuf>,
    /// Behaviour-cloning epochs before the first DAgger round (a resumed run continues the
    /// same schedule).
    #[arg(long)]
    epochs: usize,
    /// DAgger rounds after the behaviour-cloning epochs.
    #[arg(long, default_value_t = 0)]
    dagger_rounds: usize,
    /// Training problems rolled out per DAgger round (0: all).
    #[arg(long, default_value_t = 0)]
    dagger_problems: usize,
    /// Epochs trained after each DAgger round.
    #[arg(long, default_value_t = 2)]
    round_epochs: usize,
    /// Pool of extra problems for hard-problem mining (those the model fails on are added).
    #[arg(long)]
    mine: Option<PathBuf>,
    /// Most pool problems added per DAgger round.
    #[arg(long, default_value_t = 50)]
    mine_per_round: usize,
    /// Checkpoint to write (`NAME.json`, `NAME.bpk`, `NAME.optim.bpk`, `NAME.train.json`,
    /// `NAME.log.csv`).
    #[arg(long)]
    out: PathBuf,
    /// Continue the run saved at `--out` (with the same problem sets and schedule).
    #[arg(long)]
    resume: bool,
    /// Network variant: full, one of the paper's ablations (no-te, no-global, no-local,
    /// basic), raw-local (Stage 2 on the raw obstacle tokens plus TE, as the authors' code) or
    /// late-edge-attention; several joined by `+` (late-edge-attention+no-te).
    #[arg(long, default_value = "full")]
    variant: String,
    /// Embedding width `C` of the network (default: 32, the paper's); a smaller one encodes
    /// faster (issue 18's distilled network).
    #[arg(long)]
    width: Option<usize>,
    /// Attention blocks over the obstacles, for vertices and for edges each (default: 3).
    #[arg(long)]
    attention_blocks: Option<usize>,
    /// Message-passing loops the trained model encodes with at inference (default: 5; 0: no
    /// node messages, the edges read their endpoints' encodings once).
    #[arg(long)]
    loops: Option<usize>,
    /// Which of SIPP's steps become labels: per-step (every step, an n-step wait as n waits,
    /// against every slot; the shipped models') or followable (only the steps the learned
    /// planner's rules allow, each against the slots they allow there).
    #[arg(long, default_value = "per-step")]
    labels: dynaplan_train::LabelScheme,
    /// Seed of the initial weights, epoch orders and loop counts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 1e-3)]
    lr: f64,
    /// Problems per optimiser step.
    #[arg(long, default_value_t = 10)]
    accumulation: usize,
    /// Most message-passing loops drawn per training problem.
    #[arg(long, default_value_t = 9)]
    max_loops: usize,
    /// Fewest message-passing loops drawn per training problem.
    #[arg(long, default_value_t = 1)]
    min_loops: usize,
    /// Write the checkpoint every N epochs (and after the last, and after every round).
    #[arg(long, default_value_t = 1)]
    checkpoint_every: usize,
    /// burn backend that trains: flex, ndarray, or auto (a GPU when the binary is built with
    /// `--features cuda` or `wgpu`; `BURN_DEVICE` picks).
    #[arg(long, default_value = "flex")]
    backend: String,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// The problems of a set file, checked to be of `env`.
fn load(path: &Path, env: &str, library: &ArmLibrary) -> Result<Vec<Problem>, String> {
    let set = ProblemSet::read(path).map_err(|e| e.to_string())?;
    if set.header.env != env {
        return Err(format!(
            "{} holds `{}` problems, not `{env}`",
            path.display(),
            set.header.env
        ));
    }
    let instances = dynaplan_eval::load_instances(&set, library).map_err(|e| e.to_string())?;
    Ok(instances.into_iter().map(|i| i.problem).collect())
}

/// Runs `dynaplan train`.
pub fn run(a: TrainArgs) -> CmdResult {
    if a.epochs == 0 {
        return Err("--epochs must be at least 1".into());
    }
    // a trained model (or a run to resume) is not silently replaced: refused before the sets
    // are read
    dynaplan_train::refuse_overwrite(&a.out, a.resume)?;
    let inputs: Vec<&Path> = a
        .train
        .iter()
        .chain(a.val.as_ref())
        .chain(a.mine.as_ref())
        .map(|p| p.as_path())
        .collect();
    super::output::check_output(&a.out.with_extension("bpk"), &inputs)?;
    let library = ArmLibrary::new();
    let mut train = Vec::new();
    for path in &a.train {
        train.extend(load(path, &a.env, &library)?);
    }
    let val = match &a.val {
        Some(p) => load(p, &a.env, &library)?,
        None => Vec::new(),
    };
    let Some(first) = train.first() else {
        let names: Vec<String> = a.train.iter().map(|p| p.display().to_string()).collect();
        return Err(format!("{} holds no problem", names.join(", ")).into());
    };
    let pool = match &a.mine {
        Some(p) => load(p, &a.env, &library)?,
        None => Vec::new(),
    };
    let dagger = DaggerConfig {
        rounds: a.dagger_rounds,
        problems_per_round: a.dagger_problems,
        epochs_per_round: a.round_epochs,
        mine_per_round: if pool.is_empty() { 0 } else { a.mine_per_round },
        labels: a.labels,
    };
    let backend: ComputeBackend = a.backend.parse()?;
    let mut model_config = GnnTeConfig::for_problem(first)?.variant(&a.variant)?;
    if let Some(width) = a.width {
        model_config.width = width;
    }
    if let Some(blocks) = a.attention_blocks {
        model_config.attention_blocks = blocks;
    }
    if let Some(loops) = a.loops {
        model_config.loops = loops;
    }
    model_config
        .check()
        .map_err(|e| format!("the network's configuration: {e}"))?;
    let train_config = TrainConfig {
        learning_rate: a.lr,
        accumulation: a.accumulation,
        min_loops: a.min_loops,
        max_loops: a.max_loops,
        seed: a.seed,
    };
    let run = TrainingRun {
        env: a.env.clone(),
        out: a.out.clone(),
        model: model_config,
        config: train_config,
        schedule: Schedule {
            bc_epochs: a.epochs,
            dagger,
        },
        checkpoint_every: a.checkpoint_every,
        backend,
        resume: a.resume,
    };
    let mut printer = Printer {
        quiet: a.quiet,
        bar: None,
        failed: None,
    };
    let problems = RunProblems {
        train: &train,
        val: &val,
        pool: &pool,
    };
    let result = run.run(problems, &mut printer);
    if let Some(bar) = printer.bar.take() {
        bar.finish_and_clear();
    }
    if let Some(e) = printer.failed {
        return Err(e.into());
    }
    result?;
    outln!("wrote {}", a.out.with_extension("json").display());
    Ok(())
}

/// `dynaplan train`'s progress: bars while work is under way, one line per epoch and round.
struct Printer {
    quiet: bool,
    bar: Option<indicatif::ProgressBar>,
    /// The first line that could not be printed (a closed pipe), ending the command.
    failed: Option<std::io::Error>,
}

impl Printer {
    fn line(&mut self, text: String) {
        if self.failed.is_some() {
            return;
        }
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        let mut out = std::io::stdout();
        if let Err(e) = writeln!(out, "{text}") {
            self.failed = Some(e);
        }
    }
}

impl RunObserver for Printer {
    fn demonstrating(&mut self, done: usize, total: usize) {
        if done == 0 {
            self.bar = Some(progress::bar(total, "demonstrating (SIPP)", self.quiet));
        } else if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    fn started(&mut self, s: &RunStart) {
        self.line(format!(
            "{} demonstrations of {} problems ({} decisions); epochs {}..={}, DAgger rounds {}..={}",
            s.demonstrations,
            s.problems,
            s.decisions,
            s.first_epoch,
            s.total_epochs,
            s.first_round,
            s.rounds
        ));
    }

    fn epoch_progress(
        &mut self,
        epoch: usize,
        total_epochs: usize,
        done: usize,
        total: usize,
        loss: f64,
    ) {
        let quiet = self.quiet;
        let bar = self.bar.get_or_insert_with(|| {
            progress::bar(total, &format!("epoch {epoch}/{total_epochs}"), quiet)
        });
        bar.set_position(done as u64);
        bar.set_message(format!("epoch {epoch}/{total_epochs} loss {loss:.3}"));
    }

    fn epoch_done(&mut self, entry: &EpochLog, success: Option<f64>) {
        self.line(format!(
            "epoch {}: loss {:.4}{} ({:.1} s)",
            entry.epoch,
            entry.mean_loss,
            success.map_or(String::new(), |s| format!(
                ", validation success {:.1}%",
                100.0 * s
            )),
            entry.wall_s
        ));
    }

    fn behaviour_cloning_saved(&mut self, path: &Path) {
        self.line(format!(
            "behaviour-cloning model: {}",
            path.with_extension("json").display()
        ));
    }

    fn round_started(&mut self, round: usize, rounds: usize) {
        self.bar = Some(progress::spinner(
            &format!("DAgger round {round}/{rounds}"),
            self.quiet,
        ));
    }

    fn round_done(&mut self, round: usize, log: &RoundLog, data: &TrainingData) {
        self.line(format!(
            "DAgger round {round}: the model solved {}/{} training problems; {} labels on {} problems, {} mined; now {} demonstrations, {} decisions ({:.1} s)",
            log.policy_solved,
            log.rolled_out,
            log.labels_added(),
            log.relabels.len(),
            log.mined.len(),
            data.demos().len(),
            data.decisions(),
            log.wall_s
        ));
    }
}
