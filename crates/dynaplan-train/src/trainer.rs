//! Behaviour cloning of SIPP, one epoch at a time, resumable exactly.
//!
//! Each epoch visits the demonstrations in an order drawn from `(seed, epoch)`, encodes each
//! problem with a number of message-passing loops drawn from the same stream (the reference's
//! 1–9), sums the cross-entropy of the expert's edges over its path, and takes an Adam step
//! every `accumulation` problems (and at the end of the epoch). Because every random choice of
//! an epoch depends only on `(seed, epoch)`, a run resumed from the checkpoint written after
//! epoch `e` continues exactly as the uninterrupted run would have.
//!
//! A checkpoint `NAME` is four files: `NAME.json` + `NAME.bpk` (the model, loadable by the
//! planners), `NAME.optim.bpk` (Adam's moments) and `NAME.train.json` (this configuration and the
//! epoch log).

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{
    AdamConfig, GradientsAccumulator, GradientsParams, ModuleOptimizer, OptimizerRecord,
};
use burn::tensor::Device;
use dynaplan_gnn::{
    CheckpointError, ComputeBackend, GnnTe, GnnTeConfig, GraphTensors, Manifest, imitation_loss,
    load_checkpoint, save_checkpoint,
};
use rand::rngs::ChaCha8Rng;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::dagger::RoundLog;
use crate::demonstration::Demonstration;

/// How to train.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Adam's learning rate (reference: 10⁻³).
    pub learning_rate: f64,
    /// Problems whose gradients are summed before one optimiser step (reference: 10).
    pub accumulation: usize,
    /// Fewest message-passing loops drawn per problem (reference: 1).
    pub min_loops: usize,
    /// Most message-passing loops drawn per problem (reference: 9).
    pub max_loops: usize,
    /// Seed of the epoch orders and loop counts.
    pub seed: u64,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            learning_rate: 1e-3,
            accumulation: 10,
            min_loops: 1,
            max_loops: 9,
            seed: 0,
        }
    }
}

/// What one epoch did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochLog {
    /// Epoch number, from 1.
    pub epoch: usize,
    /// Mean over problems of the summed path cross-entropy.
    pub mean_loss: f64,
    /// Expert decisions seen.
    pub decisions: usize,
    /// Optimiser steps taken.
    pub steps: usize,
    /// Wall time of the epoch in seconds.
    pub wall_s: f64,
}

/// Why training could not go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// The model checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The optimiser state could not be written or read.
    #[error("optimiser state {path}: {message}")]
    Optimiser {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The training state file could not be written or read.
    #[error("training state {path}: {message}")]
    State {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The configuration cannot train.
    #[error("invalid training configuration: {0}")]
    Config(String),
    /// The run cannot go on as asked (a resumed run's options differ, no demonstration, …).
    #[error("{0}")]
    Run(String),
}

/// What `NAME.train.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct TrainState {
    config: TrainConfig,
    log: Vec<EpochLog>,
    #[serde(default)]
    rounds: Vec<RoundLog>,
    /// The whole run's schedule (absent in states written before it was kept).
    #[serde(default)]
    schedule: Option<Schedule>,
}

/// A run's whole schedule: the behaviour-cloning epochs and the DAgger phase after them. Kept
/// with the training state, so that a resumed run can be held to the schedule it began with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// Behaviour-cloning epochs before the first DAgger round.
    pub bc_epochs: usize,
    /// The DAgger phase.
    pub dagger: crate::DaggerConfig,
}

/// A model being trained, with its optimiser and its epoch log.
pub struct Trainer {
    model: GnnTe,
    optimiser: ModuleOptimizer,
    model_config: GnnTeConfig,
    config: TrainConfig,
    log: Vec<EpochLog>,
    rounds: Vec<RoundLog>,
    schedule: Option<Schedule>,
    device: Device,
}

impl std::fmt::Debug for Trainer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer")
            .field("model_config", &self.model_config)
            .field("config", &self.config)
            .field("epochs", &self.log.len())
            .field("rounds", &self.rounds.len())
            .finish()
    }
}

/// The paths of a checkpoint's optimiser state and training state.
fn state_paths(path: &Path) -> (PathBuf, PathBuf) {
    let stem = path.with_extension("");
    (
        stem.with_extension("optim.bpk"),
        stem.with_extension("train.json"),
    )
}

impl Trainer {
    /// A fresh model of `model_config` (initialised from `config.seed`) on burn's flex backend
    /// with autodiff.
    pub fn new(model_config: GnnTeConfig, config: TrainConfig) -> Result<Trainer, TrainError> {
        Trainer::on_backend(model_config, config, ComputeBackend::Flex)
    }

    /// [`Trainer::new`] on another burn backend (`Auto`: a GPU when burn's `cuda` or `wgpu`
    /// feature is compiled in). The fused engine runs inference only and is refused.
    pub fn on_backend(
        model_config: GnnTeConfig,
        config: TrainConfig,
        backend: ComputeBackend,
    ) -> Result<Trainer, TrainError> {
        check(&config)?;
        let device = training_device(backend)?;
        let model = model_config.init_seeded(&device, config.seed);
        Ok(Trainer {
            model,
            optimiser: AdamConfig::new().init(),
            model_config,
            config,
            log: Vec::new(),
            rounds: Vec::new(),
            schedule: None,
            device,
        })
    }

    /// The epochs done so far.
    pub fn log(&self) -> &[EpochLog] {
        &self.log
    }

    /// The DAgger rounds done so far (what they added to the training data).
    pub fn rounds(&self) -> &[RoundLog] {
        &self.rounds
    }

    /// Records a DAgger round (saved with the next checkpoint).
    pub fn push_round(&mut self, round: RoundLog) {
        self.rounds.push(round);
    }

    /// Records the run's whole schedule (saved with every checkpoint).
    pub fn set_schedule(&mut self, schedule: Schedule) {
        self.schedule = Some(schedule);
    }

    /// The run's schedule, if one was recorded.
    pub fn schedule(&self) -> Option<&Schedule> {
        self.schedule.as_ref()
    }

    /// The training configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The network's configuration.
    pub fn model_config(&self) -> &GnnTeConfig {
        &self.model_config
    }

    /// The model being trained, without autodiff (for planning and validation).
    pub fn model(&self) -> GnnTe {
        self.model.valid()
    }

    /// One epoch over `demos`; `progress(done, total, running mean loss)` after each problem.
    pub fn epoch(
        &mut self,
        demos: &[Demonstration],
        mut progress: impl FnMut(usize, usize, f64),
    ) -> EpochLog {
        let start = Instant::now();
        let epoch = self.log.len() + 1;
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.config.seed ^ (epoch as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        let mut order: Vec<usize> = (0..demos.len()).collect();
        order.shuffle(&mut rng);
        let loops: Vec<usize> = order
            .iter()
            .map(|_| rng.random_range(self.config.min_loops..=self.config.max_loops))
            .collect();
        let mut accumulator = GradientsAccumulator::<GnnTe>::new();
        let (mut pending, mut steps, mut total, mut decisions) = (0, 0, 0.0, 0);
        for (done, (&i, &l)) in order.iter().zip(&loops).enumerate() {
            let demo = &demos[i];
            let c = &self.model_config;
            let g = GraphTensors::new(&demo.input, c.width, c.te_base, &self.device);
            let encoding = self.model.encode(&g, c, l);
            let loss = imitation_loss(&self.model, c, &encoding, &demo.decisions);
            total += loss.clone().into_scalar::<f32>() as f64;
            decisions += demo.decisions.len();
            let grads = GradientsParams::from_grads(loss.backward(), &self.model);
            accumulator.accumulate(&self.model, grads);
            pending += 1;
            if pending == self.config.accumulation || done + 1 == order.len() {
                let grads = accumulator.grads();
                self.model =
                    self.optimiser
                        .step(self.config.learning_rate, self.model.clone(), grads);
                pending = 0;
                steps += 1;
            }
            progress(done + 1, order.len(), total / (done + 1) as f64);
        }
        let entry = EpochLog {
            epoch,
            mean_loss: if demos.is_empty() {
                0.0
            } else {
                total / demos.len() as f64
            },
            decisions,
            steps,
            wall_s: start.elapsed().as_secs_f64(),
        };
        self.log.push(entry.clone());
        entry
    }

    /// Writes only the model (`NAME.json` + `NAME.bpk`, what the planners load) for `env`.
    pub fn save_model(&self, path: &Path, env: &str) -> Result<(), TrainError> {
        let manifest = Manifest::new(
            env,
            self.model_config.clone(),
            format!(
                "imitation of SIPP: {} epochs, {} DAgger rounds, seed {}",
                self.log.len(),
                self.rounds.len(),
                self.config.seed
            ),
        );
        Ok(save_checkpoint(self.model(), &manifest, path)?)
    }

    /// Writes the checkpoint `path` (`NAME.json`, `NAME.bpk`, `NAME.optim.bpk`,
    /// `NAME.train.json`) for environment `env`.
    pub fn save(&self, path: &Path, env: &str) -> Result<(), TrainError> {
        let (optim, state) = state_paths(path);
        self.save_model(path, env)?;
        self.optimiser
            .to_record()
            .save(&optim)
            .map_err(|e| TrainError::Optimiser {
                path: optim.clone(),
                message: e.to_string(),
            })?;
        let text = serde_json::to_string_pretty(&TrainState {
            config: self.config.clone(),
            log: self.log.clone(),
            rounds: self.rounds.clone(),
            schedule: self.schedule.clone(),
        })
        .map_err(|e| TrainError::State {
            path: state.clone(),
            message: e.to_string(),
        })?;
        std::fs::write(&state, text).map_err(|e| TrainError::State {
            path: state,
            message: e.to_string(),
        })
    }

    /// Continues the run saved at `path` for environment `env` (on burn's flex backend).
    pub fn resume(path: &Path, env: &str) -> Result<Trainer, TrainError> {
        Trainer::resume_on(path, env, ComputeBackend::Flex)
    }

    /// [`Trainer::resume`] on another burn backend.
    pub fn resume_on(
        path: &Path,
        env: &str,
        backend: ComputeBackend,
    ) -> Result<Trainer, TrainError> {
        let (optim, state) = state_paths(path);
        let text =
            dynaplan_robot::limits::read_text(&state, dynaplan_robot::limits::MAX_TEXT_BYTES)
                .map_err(|e| TrainError::State {
                    path: state.clone(),
                    message: e.to_string(),
                })?;
        let saved: TrainState = serde_json::from_str(&text).map_err(|e| TrainError::State {
            path: state.clone(),
            message: e.to_string(),
        })?;
        check(&saved.config)?;
        let device = training_device(backend)?;
        let (model, manifest) = load_checkpoint(path, Some(env), &device)?;
        let record = OptimizerRecord::load(&optim).map_err(|e| TrainError::Optimiser {
            path: optim.clone(),
            message: e.to_string(),
        })?;
        Ok(Trainer {
            model,
            optimiser: AdamConfig::new().init().load_record(record),
            model_config: manifest.config,
            config: saved.config,
            log: saved.log,
            rounds: saved.rounds,
            schedule: saved.schedule,
            device,
        })
    }
}

/// The autodiff device of `backend`, which must be one of burn's.
fn training_device(backend: ComputeBackend) -> Result<Device, TrainError> {
    if backend == ComputeBackend::Fused {
        return Err(TrainError::Config(
            "the fused engine runs inference only; train on flex, ndarray or auto".into(),
        ));
    }
    Ok(backend.device().autodiff())
}

/// Refuses configurations that cannot train.
fn check(config: &TrainConfig) -> Result<(), TrainError> {
    if config.accumulation == 0 {
        return Err(TrainError::Config("accumulation must be at least 1".into()));
    }
    if config.min_loops > config.max_loops {
        return Err(TrainError::Config(format!(
            "min_loops {} exceeds max_loops {}",
            config.min_loops, config.max_loops
        )));
    }
    if !(config.learning_rate.is_finite() && config.learning_rate > 0.0) {
        return Err(TrainError::Config(format!(
            "learning rate {} is not a positive number",
            config.learning_rate
        )));
    }
    Ok(())
}
