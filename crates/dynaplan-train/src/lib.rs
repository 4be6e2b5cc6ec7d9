//! # dynaplan-train
//!
//! Training GNN-TE by imitation of SIPP, then DAgger and hard-problem mining.
//!
//! * [`mod@demonstration`]: SIPP's optimal plan of a problem as the learned planner's decisions
//!   (vertex, step, edge taken; waits become self-loop steps).
//! * [`mod@trainer`]: behaviour cloning — summed cross-entropy over each path, Adam, gradients
//!   accumulated over several problems, a random number of message-passing loops per problem;
//!   one epoch at a time, deterministic for a seed, and resumable exactly from a checkpoint
//!   (weights, optimiser state, the epoch log and the DAgger rounds).
//! * [`mod@dagger`]: the training data ([`TrainingData`]) grows by DAgger rounds (SIPP labels the
//!   states the current model reaches) and hard-problem mining (pool problems it fails on).
//! * [`mod@run`]: the whole schedule as `dynaplan train` runs it ([`TrainingRun`]: behaviour
//!   cloning, then DAgger rounds, validation, the `-bc` model, the CSV log, checkpoints and
//!   resume), reporting through a [`RunObserver`] so that any front door shows its progress.
//!
//! ## Example
//!
//! Behaviour cloning on SIPP's demonstrations of four small 2Arms problems, two epochs:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_gnn::GnnTeConfig;
//! use dynaplan_roadmap::Connection;
//! use dynaplan_scenario::{GeneratorConfig, ProblemGenerator, ArmLibrary, Environment};
//! use dynaplan_train::{TrainConfig, Trainer, demonstrations};
//!
//! let library = Arc::new(ArmLibrary::new());
//! let env = Environment::load("2arms", &library)?;
//! let config = GeneratorConfig { samples: 60, connection: Connection::Knn { k: 8 }, ..Default::default() };
//! let generator = ProblemGenerator::new(env, config, library.clone())?;
//! let specs = generator.generate(1, 0..4, &dynaplan_eval::acceptance(false), &|_| {})?;
//! let problems = specs.iter().map(|s| Ok(s.instantiate(&library)?.problem));
//! let problems = problems.collect::<Result<Vec<_>, dynaplan_scenario::ProblemSetError>>()?;
//! let demos: Vec<_> = demonstrations(&problems).into_iter().flatten().collect();
//! let network = GnnTeConfig::for_problem(&problems[0])?.with_width(16).with_attention_blocks(1);
//! let mut trainer = Trainer::new(network, TrainConfig::default())?;
//! let first = trainer.epoch(&demos, |_done, _total, _loss| {});
//! let second = trainer.epoch(&demos, |_, _, _| {});
//! assert!(second.mean_loss < first.mean_loss, "{first:?} → {second:?}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod dagger;
pub mod demonstration;
pub mod run;
pub mod trainer;

pub use dagger::{DaggerConfig, Relabel, RoundLog, Step, TrainingData};
pub use demonstration::{
    Demonstration, LabelScheme, demonstration, demonstration_labelled, demonstrations,
    demonstrations_labelled,
};
pub use run::{
    Quiet, RunObserver, RunProblems, RunStart, TrainingRun, refuse_overwrite, same_run,
    success_rate,
};
pub use trainer::{EpochLog, Schedule, TrainConfig, TrainError, Trainer};
