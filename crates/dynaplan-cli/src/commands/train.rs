//! `dynaplan train`: behaviour cloning of SIPP on a problem set, then DAgger rounds with
//! hard-problem mining, with a validation success rate per epoch, a CSV log, checkpoints and
//! `--resume`.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use dynaplan_core::{Problem, run_planner, validate_plan};
use dynaplan_gnn::{ComputeBackend, GnnTeConfig, GnnTePlanner};
use dynaplan_roadmap::ProblemSet;
use dynaplan_robot::ArmLibrary;
use dynaplan_train::{DaggerConfig, Schedule, Step, TrainConfig, Trainer, TrainingData};
use rayon::prelude::*;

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

/// Refuses to resume `trainer` under options that describe another run than the one it saved:
/// another network, training configuration or schedule. A schedule may be extended (more
/// behaviour-cloning epochs before the first DAgger round, more rounds).
fn same_run(
    trainer: &Trainer,
    model: &GnnTeConfig,
    config: &TrainConfig,
    schedule: &Schedule,
) -> Result<(), String> {
    let differs = |what: &str, asked: String, saved: String| {
        Err(format!(
            "the run was started with {what} {saved}, not {asked}; a resumed run keeps the \
             options it began with"
        ))
    };
    let saved = trainer.config();
    for (what, asked, saved) in [
        (
            "--lr",
            config.learning_rate.to_string(),
            saved.learning_rate.to_string(),
        ),
        (
            "--accumulation",
            config.accumulation.to_string(),
            saved.accumulation.to_string(),
        ),
        (
            "--min-loops",
            config.min_loops.to_string(),
            saved.min_loops.to_string(),
        ),
        (
            "--max-loops",
            config.max_loops.to_string(),
            saved.max_loops.to_string(),
        ),
        ("--seed", config.seed.to_string(), saved.seed.to_string()),
    ] {
        if asked != saved {
            return differs(what, asked, saved);
        }
    }
    if model != trainer.model_config() {
        return Err(
            "the run's network differs from the one these options and problem sets make \
             (--variant, or problem sets of another dimension or horizon)"
                .into(),
        );
    }
    // a schedule may be extended: more behaviour-cloning epochs before the first DAgger round,
    // more rounds at any time (the run then equals a fresh one with the extended schedule)
    if let Some(saved) = trainer.schedule() {
        let (a, b) = (&schedule.dagger, &saved.dagger);
        for (what, asked, saved) in [
            (
                "--dagger-problems",
                a.problems_per_round,
                b.problems_per_round,
            ),
            ("--round-epochs", a.epochs_per_round, b.epochs_per_round),
            (
                "--mine-per-round (with --mine)",
                a.mine_per_round,
                b.mine_per_round,
            ),
        ] {
            if asked != saved {
                return differs(what, asked.to_string(), saved.to_string());
            }
        }
        let (epochs, rounds) = (trainer.log().len(), trainer.rounds().len());
        if schedule.bc_epochs != saved.bc_epochs && (rounds > 0 || schedule.bc_epochs < epochs) {
            return Err(format!(
                "the run was started with --epochs {}; --epochs may only grow, and only before \
                 the first DAgger round ({epochs} epochs and {rounds} rounds are done)",
                saved.bc_epochs
            ));
        }
        if a.rounds < rounds {
            return Err(format!(
                "--dagger-rounds {} is fewer than the {rounds} rounds the run has done",
                a.rounds
            ));
        }
    }
    Ok(())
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

/// Fraction of `problems` GNN-TE (no backtracking) solves with valid plans.
fn success_rate(trainer: &Trainer, problems: &[Problem]) -> f64 {
    let planner = GnnTePlanner::fused(&trainer.model(), trainer.model_config().clone());
    let solved = problems
        .par_iter()
        .filter(|p| {
            let out = run_planner(&planner, p);
            out.result.is_ok_and(|plan| validate_plan(p, &plan).is_ok())
        })
        .count();
    solved as f64 / problems.len().max(1) as f64
}

/// Where the model at the end of behaviour cloning is kept (`OUT-bc`, "GNN-TE w/o DAgger").
fn behaviour_cloning_path(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push("-bc");
    PathBuf::from(name)
}

/// Runs `dynaplan train`.
pub fn run(a: TrainArgs) -> CmdResult {
    if a.epochs == 0 {
        return Err("--epochs must be at least 1".into());
    }
    if !a.resume {
        // a trained model (or a run to resume) is not silently replaced
        for ext in ["json", "train.json"] {
            let existing = a.out.with_extension(ext);
            if existing.exists() {
                return Err(format!(
                    "{}: a model is there already; pass --resume to continue its run, or \
                     choose another --out",
                    existing.display()
                )
                .into());
            }
        }
    }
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
    let schedule = Schedule {
        bc_epochs: a.epochs,
        dagger: dagger.clone(),
    };
    let mut trainer = if a.resume {
        let trainer = Trainer::resume_on(&a.out, &a.env, backend)?;
        same_run(&trainer, &model_config, &train_config, &schedule)
            .map_err(|e| format!("{}: {e}", a.out.display()))?;
        trainer
    } else {
        Trainer::on_backend(model_config, train_config, backend)?
    };
    trainer.set_schedule(schedule);
    // the SIPP demonstrations, once the options are known to describe this run
    let pb = progress::bar(train.len(), "demonstrating (SIPP)", a.quiet);
    let mut data = TrainingData::labelled(&train, a.labels);
    pb.finish_and_clear();
    if data.demos().is_empty() {
        return Err("SIPP solved none of the training problems".into());
    }
    for round in trainer.rounds() {
        data.apply(round, &pool)?;
    }
    let csv = a.out.with_extension("log.csv");
    if !a.resume {
        std::fs::write(&csv, "epoch,mean_loss,decisions,steps,wall_s,val_success\n")?;
    }
    let total = dagger.total_epochs(a.epochs);
    outln!(
        "{} demonstrations of {} problems ({} decisions); epochs {}..={total}, DAgger rounds {}..={}",
        data.demos().len(),
        train.len(),
        data.decisions(),
        trainer.log().len() + 1,
        trainer.rounds().len() + 1,
        dagger.rounds
    );
    loop {
        let epoch = trainer.log().len() + 1;
        match dagger.next_step(a.epochs, trainer.log().len(), trainer.rounds().len()) {
            Step::Done => break,
            Step::Round(round) => {
                if round == 1 {
                    let bc = behaviour_cloning_path(&a.out);
                    trainer.save_model(&bc, &a.env)?;
                    outln!(
                        "behaviour-cloning model: {}",
                        bc.with_extension("json").display()
                    );
                }
                let pb =
                    progress::spinner(&format!("DAgger round {round}/{}", dagger.rounds), a.quiet);
                let log = data.round(
                    &trainer.model(),
                    trainer.model_config(),
                    &dagger,
                    &pool,
                    round,
                    a.seed,
                );
                pb.finish_and_clear();
                data.apply(&log, &pool)?;
                outln!(
                    "DAgger round {round}: the model solved {}/{} training problems; {} labels on {} problems, {} mined; now {} demonstrations, {} decisions ({:.1} s)",
                    log.policy_solved,
                    log.rolled_out,
                    log.labels_added(),
                    log.relabels.len(),
                    log.mined.len(),
                    data.demos().len(),
                    data.decisions(),
                    log.wall_s
                );
                trainer.push_round(log);
                trainer.save(&a.out, &a.env)?;
            }
            Step::Epoch => {
                let demos = data.demos();
                let pb = progress::bar(demos.len(), &format!("epoch {epoch}/{total}"), a.quiet);
                let entry = trainer.epoch(demos, |done, _, loss| {
                    pb.set_position(done as u64);
                    pb.set_message(format!("epoch {epoch}/{total} loss {loss:.3}"));
                });
                pb.finish_and_clear();
                let success = (!val.is_empty()).then(|| success_rate(&trainer, &val));
                let mut log = std::fs::OpenOptions::new().append(true).open(&csv)?;
                writeln!(
                    log,
                    "{},{},{},{},{:.3},{}",
                    entry.epoch,
                    entry.mean_loss,
                    entry.decisions,
                    entry.steps,
                    entry.wall_s,
                    success.map_or(String::new(), |s| format!("{s:.4}"))
                )?;
                let next = dagger.next_step(a.epochs, epoch, trainer.rounds().len());
                if epoch % a.checkpoint_every.max(1) == 0 || next != Step::Epoch {
                    trainer.save(&a.out, &a.env)?;
                }
                outln!(
                    "epoch {epoch}: loss {:.4}{} ({:.1} s)",
                    entry.mean_loss,
                    success.map_or(String::new(), |s| format!(
                        ", validation success {:.1}%",
                        100.0 * s
                    )),
                    entry.wall_s
                );
            }
        }
    }
    outln!("wrote {}", a.out.with_extension("json").display());
    Ok(())
}
