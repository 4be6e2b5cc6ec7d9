//! `dynaplan train`: behaviour cloning of SIPP on a problem set, with a validation success rate
//! per epoch, a CSV log, checkpoints and `--resume`.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use dynaplan_core::{Problem, run_planner, validate_plan};
use dynaplan_gnn::{GnnTeConfig, GnnTePlanner};
use dynaplan_roadmap::ProblemSet;
use dynaplan_robot::ArmLibrary;
use dynaplan_train::{Demonstration, TrainConfig, Trainer, demonstrations};
use rayon::prelude::*;

use super::{CmdResult, outln, progress};

/// Arguments of `dynaplan train`.
#[derive(Args)]
pub struct TrainArgs {
    /// Environment the model is for (must match the problem sets).
    #[arg(long)]
    env: String,
    /// Training problem set.
    #[arg(long)]
    train: PathBuf,
    /// Validation problem set (success rate of GNN-TE after each epoch).
    #[arg(long)]
    val: Option<PathBuf>,
    /// Epochs to reach in total (a resumed run continues up to this many).
    #[arg(long)]
    epochs: usize,
    /// Checkpoint to write (`NAME.json`, `NAME.bpk`, `NAME.optim.bpk`, `NAME.train.json`,
    /// `NAME.log.csv`).
    #[arg(long)]
    out: PathBuf,
    /// Continue the run saved at `--out`.
    #[arg(long)]
    resume: bool,
    /// Seed of the initial weights, epoch orders and loop counts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 1e-3)]
    lr: f64,
    /// Problems per optimiser step.
    #[arg(long, default_value_t = 10)]
    accumulation: usize,
    /// Most message-passing loops drawn per training problem (fewest: 1).
    #[arg(long, default_value_t = 9)]
    max_loops: usize,
    /// Write the checkpoint every N epochs (and after the last).
    #[arg(long, default_value_t = 1)]
    checkpoint_every: usize,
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

/// Runs `dynaplan train`.
pub fn run(a: TrainArgs) -> CmdResult {
    if a.epochs == 0 {
        return Err("--epochs must be at least 1".into());
    }
    let library = ArmLibrary::new();
    let train = load(&a.train, &a.env, &library)?;
    let val = match &a.val {
        Some(p) => load(p, &a.env, &library)?,
        None => Vec::new(),
    };
    let Some(first) = train.first() else {
        return Err(format!("{} holds no problem", a.train.display()).into());
    };
    let pb = progress::bar(train.len(), "demonstrating (SIPP)", a.quiet);
    let demos: Vec<Demonstration> = demonstrations(&train).into_iter().flatten().collect();
    pb.finish_and_clear();
    if demos.is_empty() {
        return Err("SIPP solved none of the training problems".into());
    }
    let mut trainer = if a.resume {
        Trainer::resume(&a.out, &a.env)?
    } else {
        let config = GnnTeConfig::new(first.roadmap().dof(), first.checker().token_size())
            .with_horizon(first.horizon());
        Trainer::new(
            config,
            TrainConfig {
                learning_rate: a.lr,
                accumulation: a.accumulation,
                min_loops: 1,
                max_loops: a.max_loops,
                seed: a.seed,
            },
        )?
    };
    let csv = a.out.with_extension("log.csv");
    if !a.resume {
        std::fs::write(&csv, "epoch,mean_loss,decisions,steps,wall_s,val_success\n")?;
    }
    outln!(
        "{} demonstrations of {} problems; epochs {}..={}",
        demos.len(),
        train.len(),
        trainer.log().len() + 1,
        a.epochs
    );
    while trainer.log().len() < a.epochs {
        let epoch = trainer.log().len() + 1;
        let pb = progress::bar(demos.len(), &format!("epoch {epoch}/{}", a.epochs), a.quiet);
        let entry = trainer.epoch(&demos, |done, _, loss| {
            pb.set_position(done as u64);
            pb.set_message(format!("epoch {epoch}/{} loss {loss:.3}", a.epochs));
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
        if epoch % a.checkpoint_every.max(1) == 0 || epoch == a.epochs {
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
    outln!("wrote {}", a.out.with_extension("json").display());
    Ok(())
}
