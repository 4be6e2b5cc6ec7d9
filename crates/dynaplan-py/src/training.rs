//! Training GNN-TE from Python with the schedule `dynaplan train` runs
//! (`dynaplan_train::TrainingRun`): behaviour cloning of SIPP, then DAgger rounds with
//! hard-problem mining, checkpoints and resume.

use std::path::PathBuf;

use dynaplan::gnn::{ComputeBackend, GnnTeConfig};
use dynaplan::train::{
    DaggerConfig, LabelScheme, Quiet, RunProblems, Schedule, TrainConfig, TrainingRun,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::library;
use crate::problems::PyProblemSet;

/// The problems of `set`, checked to be of `env`.
fn problems_of(set: &PyProblemSet, env: &str) -> Result<Vec<dynaplan::core::Problem>, String> {
    if set.header.env != env {
        return Err(format!(
            "a set of `{}` problems cannot train a model for `{env}`",
            set.header.env
        ));
    }
    Ok(set.load_all()?.into_iter().map(|l| l.problem).collect())
}

/// Trains a GNN-TE model on `train` (a `ProblemSet`) and writes it to `out` (`OUT.json`,
/// `OUT.bpk`, the optimiser state, `OUT.train.json`, `OUT.log.csv`; `OUT-bc` at the end of
/// behaviour cloning when DAgger rounds follow): `epochs` epochs of behaviour cloning, then
/// `dagger_rounds` DAgger rounds of `round_epochs` epochs each, mining `mine` (a `ProblemSet`)
/// for problems the model fails. The options are `dynaplan train`'s, with its defaults; the
/// same seed gives the same model. Returns `{"epochs": [{"epoch", "mean_loss", "decisions",
/// "steps", "wall_s"}, …], "rounds": N, "model": "OUT.json"}`. The GIL is released.
#[pyfunction]
#[pyo3(signature = (
    train, out, epochs, val=None, mine=None, dagger_rounds=0, dagger_problems=0, round_epochs=2,
    mine_per_round=50, variant="full".to_string(), labels="per-step".to_string(), seed=0,
    lr=1e-3, accumulation=10, min_loops=1, max_loops=9, checkpoint_every=1,
    backend="flex".to_string(), resume=false
))]
#[allow(clippy::too_many_arguments)]
pub fn train<'py>(
    py: Python<'py>,
    train: &PyProblemSet,
    out: PathBuf,
    epochs: usize,
    val: Option<&PyProblemSet>,
    mine: Option<&PyProblemSet>,
    dagger_rounds: usize,
    dagger_problems: usize,
    round_epochs: usize,
    mine_per_round: usize,
    variant: String,
    labels: String,
    seed: u64,
    lr: f64,
    accumulation: usize,
    min_loops: usize,
    max_loops: usize,
    checkpoint_every: usize,
    backend: String,
    resume: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let env = train.header.env.clone();
    let labels: LabelScheme = labels.parse().map_err(library)?;
    let backend: ComputeBackend = backend.parse().map_err(library)?;
    let trainer = py
        .detach(|| -> Result<_, String> {
            let train_problems = problems_of(train, &env)?;
            let val = match val {
                Some(s) => problems_of(s, &env)?,
                None => Vec::new(),
            };
            let pool = match mine {
                Some(s) => problems_of(s, &env)?,
                None => Vec::new(),
            };
            let first = train_problems
                .first()
                .ok_or("the training set holds no problem")?;
            let model = GnnTeConfig::for_problem(first)
                .map_err(|e| e.to_string())?
                .variant(&variant)
                .map_err(|e| e.to_string())?;
            let run = TrainingRun {
                env: env.clone(),
                out: out.clone(),
                model,
                config: TrainConfig {
                    learning_rate: lr,
                    accumulation,
                    min_loops,
                    max_loops,
                    seed,
                },
                schedule: Schedule {
                    bc_epochs: epochs,
                    dagger: DaggerConfig {
                        rounds: dagger_rounds,
                        problems_per_round: dagger_problems,
                        epochs_per_round: round_epochs,
                        mine_per_round: if pool.is_empty() { 0 } else { mine_per_round },
                        labels,
                    },
                },
                checkpoint_every,
                backend,
                resume,
            };
            let problems = RunProblems {
                train: &train_problems,
                val: &val,
                pool: &pool,
            };
            run.run(problems, &mut Quiet).map_err(|e| e.to_string())
        })
        .map_err(library)?;
    let d = PyDict::new(py);
    let epochs: Vec<Bound<'py, PyDict>> = trainer
        .log()
        .iter()
        .map(|e| -> PyResult<Bound<'py, PyDict>> {
            let row = PyDict::new(py);
            row.set_item("epoch", e.epoch)?;
            row.set_item("mean_loss", e.mean_loss)?;
            row.set_item("decisions", e.decisions)?;
            row.set_item("steps", e.steps)?;
            row.set_item("wall_s", e.wall_s)?;
            Ok(row)
        })
        .collect::<PyResult<_>>()?;
    d.set_item("epochs", epochs)?;
    d.set_item("rounds", trainer.rounds().len())?;
    d.set_item("model", out.with_extension("json"))?;
    Ok(d)
}
