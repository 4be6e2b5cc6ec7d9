//! A whole training run, as `dynaplan train` runs it: behaviour cloning of SIPP for the
//! schedule's epochs, then DAgger rounds with hard-problem mining, a validation success rate
//! after each epoch, the model at the end of behaviour cloning kept as `OUT-bc`, a CSV log and
//! checkpoints — resumable from the checkpoint at `out` with the options it began with.
//!
//! The front doors (the CLI, a Python caller) load the problems and say how progress is shown
//! ([`RunObserver`]); the schedule itself lives here, in the spirit of burn-train's learner: a
//! [`TrainingRun`] is configured, then [`TrainingRun::run`] trains.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use dynaplan_core::{Problem, run_planner, validate_plan};
use dynaplan_gnn::{ComputeBackend, GnnTeConfig, GnnTePlanner};
use rayon::prelude::*;

use crate::dagger::{DaggerConfig, RoundLog, Step, TrainingData};
use crate::trainer::{EpochLog, Schedule, TrainConfig, TrainError, Trainer};

/// What a run reports as it goes; every method has a default that ignores it.
pub trait RunObserver {
    /// SIPP demonstrates the training problems: `done` of `total`.
    fn demonstrating(&mut self, done: usize, total: usize) {
        let _ = (done, total);
    }
    /// The demonstrations are made: the run starts (or resumes).
    fn started(&mut self, start: &RunStart) {
        let _ = start;
    }
    /// An epoch is under way: `done` of `total` demonstrations seen, the running mean loss.
    fn epoch_progress(
        &mut self,
        epoch: usize,
        total_epochs: usize,
        done: usize,
        total: usize,
        loss: f64,
    ) {
        let _ = (epoch, total_epochs, done, total, loss);
    }
    /// An epoch ended, with the validation success rate when a validation set is given.
    fn epoch_done(&mut self, entry: &EpochLog, val_success: Option<f64>) {
        let _ = (entry, val_success);
    }
    /// The model at the end of behaviour cloning was written to `path` (`OUT-bc`).
    fn behaviour_cloning_saved(&mut self, path: &Path) {
        let _ = path;
    }
    /// DAgger round `round` of `rounds` starts.
    fn round_started(&mut self, round: usize, rounds: usize) {
        let _ = (round, rounds);
    }
    /// A DAgger round ended; `data` is the training data after it.
    fn round_done(&mut self, round: usize, log: &RoundLog, data: &TrainingData) {
        let _ = (round, log, data);
    }
}

/// An observer that reports nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct Quiet;

impl RunObserver for Quiet {}

/// Where a run starts: its demonstrations and the epochs and rounds left to do.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunStart {
    /// Demonstrations made (problems SIPP solved).
    pub demonstrations: usize,
    /// Training problems.
    pub problems: usize,
    /// Decisions (labels) in the demonstrations.
    pub decisions: usize,
    /// The first epoch this run trains (after those a resumed run has done).
    pub first_epoch: usize,
    /// The schedule's last epoch.
    pub total_epochs: usize,
    /// The first DAgger round this run makes.
    pub first_round: usize,
    /// The schedule's DAgger rounds.
    pub rounds: usize,
}

/// A training run: the network, the optimiser's settings, the schedule and where it is saved.
#[derive(Debug, Clone)]
pub struct TrainingRun {
    /// The environment the model is for (written into the checkpoint).
    pub env: String,
    /// The checkpoint (`OUT.json`, `.bpk`, `.optim.bpk`, `.train.json`, `.log.csv`).
    pub out: PathBuf,
    /// The network.
    pub model: GnnTeConfig,
    /// The optimiser and the loop counts.
    pub config: TrainConfig,
    /// Behaviour-cloning epochs, then DAgger rounds.
    pub schedule: Schedule,
    /// Write the checkpoint every N epochs (and after the last, and after every round).
    pub checkpoint_every: usize,
    /// What trains.
    pub backend: ComputeBackend,
    /// Continue the run saved at `out` (refused if its options describe another run).
    pub resume: bool,
}

/// The training, validation and mining problems of a run.
#[derive(Debug, Clone, Copy)]
pub struct RunProblems<'a> {
    /// SIPP demonstrates these; DAgger rolls them out.
    pub train: &'a [Problem],
    /// GNN-TE's success rate on these after each epoch (may be empty).
    pub val: &'a [Problem],
    /// Hard-problem mining adds those of these the model fails (may be empty).
    pub pool: &'a [Problem],
}

impl TrainingRun {
    /// The path of the model kept at the end of behaviour cloning (`OUT-bc`, "GNN-TE w/o
    /// DAgger").
    pub fn behaviour_cloning_path(&self) -> PathBuf {
        let mut name = self.out.as_os_str().to_owned();
        name.push("-bc");
        PathBuf::from(name)
    }

    /// Trains on `problems` by the schedule, reporting to `observer`; returns the trainer at
    /// the end (its log, its rounds, its model). Finished epochs and rounds are saved as they
    /// end, so an interrupted run resumes where it stopped.
    pub fn run(
        &self,
        problems: RunProblems<'_>,
        observer: &mut dyn RunObserver,
    ) -> Result<Trainer, TrainError> {
        let bc_epochs = self.schedule.bc_epochs;
        if bc_epochs == 0 {
            return Err(TrainError::Run("--epochs must be at least 1".into()));
        }
        refuse_overwrite(&self.out, self.resume)?;
        let dagger = self.schedule.dagger.clone();
        let mut trainer = if self.resume {
            let trainer = Trainer::resume_on(&self.out, &self.env, self.backend)?;
            same_run(&trainer, &self.model, &self.config, &self.schedule)
                .map_err(|e| TrainError::Run(format!("{}: {e}", self.out.display())))?;
            trainer
        } else {
            Trainer::on_backend(self.model.clone(), self.config.clone(), self.backend)?
        };
        trainer.set_schedule(self.schedule.clone());
        // the SIPP demonstrations, once the options are known to describe this run
        observer.demonstrating(0, problems.train.len());
        let mut data = TrainingData::labelled(problems.train, dagger.labels);
        observer.demonstrating(problems.train.len(), problems.train.len());
        if data.demos().is_empty() {
            return Err(TrainError::Run(
                "SIPP solved none of the training problems".into(),
            ));
        }
        for round in trainer.rounds() {
            data.apply(round, problems.pool).map_err(TrainError::Run)?;
        }
        let csv = self.out.with_extension("log.csv");
        let io = |e: std::io::Error| TrainError::State {
            path: csv.clone(),
            message: e.to_string(),
        };
        if !self.resume {
            std::fs::write(&csv, "epoch,mean_loss,decisions,steps,wall_s,val_success\n")
                .map_err(io)?;
        }
        let total = dagger.total_epochs(bc_epochs);
        observer.started(&RunStart {
            demonstrations: data.demos().len(),
            problems: problems.train.len(),
            decisions: data.decisions(),
            first_epoch: trainer.log().len() + 1,
            total_epochs: total,
            first_round: trainer.rounds().len() + 1,
            rounds: dagger.rounds,
        });
        loop {
            let epoch = trainer.log().len() + 1;
            match dagger.next_step(bc_epochs, trainer.log().len(), trainer.rounds().len()) {
                Step::Done => break,
                Step::Round(round) => {
                    if round == 1 {
                        let bc = self.behaviour_cloning_path();
                        trainer.save_model(&bc, &self.env)?;
                        observer.behaviour_cloning_saved(&bc);
                    }
                    observer.round_started(round, dagger.rounds);
                    let log = data.round(
                        &trainer.model(),
                        trainer.model_config(),
                        &dagger,
                        problems.pool,
                        round,
                        self.config.seed,
                    );
                    data.apply(&log, problems.pool).map_err(TrainError::Run)?;
                    observer.round_done(round, &log, &data);
                    trainer.push_round(log);
                    trainer.save(&self.out, &self.env)?;
                }
                Step::Epoch => {
                    let entry = trainer.epoch(data.demos(), |done, all, loss| {
                        observer.epoch_progress(epoch, total, done, all, loss)
                    });
                    let success =
                        (!problems.val.is_empty()).then(|| success_rate(&trainer, problems.val));
                    let mut log = std::fs::OpenOptions::new()
                        .append(true)
                        .open(&csv)
                        .map_err(io)?;
                    writeln!(
                        log,
                        "{},{},{},{},{:.3},{}",
                        entry.epoch,
                        entry.mean_loss,
                        entry.decisions,
                        entry.steps,
                        entry.wall_s,
                        success.map_or(String::new(), |s| format!("{s:.4}"))
                    )
                    .map_err(io)?;
                    let next = dagger.next_step(bc_epochs, epoch, trainer.rounds().len());
                    if epoch % self.checkpoint_every.max(1) == 0 || next != Step::Epoch {
                        trainer.save(&self.out, &self.env)?;
                    }
                    observer.epoch_done(&entry, success);
                }
            }
        }
        Ok(trainer)
    }
}

/// Refuses to start a fresh run at `out` where a model (or a run to resume) is already: a
/// trained model is not silently replaced (`resume` continues it instead).
pub fn refuse_overwrite(out: &Path, resume: bool) -> Result<(), TrainError> {
    if resume {
        return Ok(());
    }
    for ext in ["json", "train.json"] {
        let existing = out.with_extension(ext);
        if existing.exists() {
            return Err(TrainError::Run(format!(
                "{}: a model is there already; pass --resume to continue its run, or choose \
                 another --out",
                existing.display()
            )));
        }
    }
    Ok(())
}

/// Fraction of `problems` GNN-TE (no backtracking) solves with valid plans.
pub fn success_rate(trainer: &Trainer, problems: &[Problem]) -> f64 {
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

/// Refuses to resume `trainer` under options that describe another run than the one it saved:
/// another network, training configuration or schedule. A schedule may be extended (more
/// behaviour-cloning epochs before the first DAgger round, more rounds). The messages name the
/// command line's options.
pub fn same_run(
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
        let (a, b): (&DaggerConfig, &DaggerConfig) = (&schedule.dagger, &saved.dagger);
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
