//! Checkpoints: the weights (burnpack, `NAME.bpk`) beside a JSON manifest (`NAME.json`) with the
//! configuration and the environment the model was trained for.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::model::{GnnTe, GnnTeConfig};

/// The manifest format this build writes and reads.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// Why a checkpoint cannot be saved or loaded.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// A manifest that does not parse or has another format version.
    #[error("{}: not a dynaplan GNN-TE checkpoint manifest: {message}", path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Weights that do not load into the configured network (corrupt, or another shape).
    #[error("{}: the weights do not fit the model: {message}", path.display())]
    Weights {
        /// The weights file.
        path: PathBuf,
        /// burn's reason.
        message: String,
    },
    /// A checkpoint for another environment.
    #[error("the checkpoint was trained for `{found}`, not `{wanted}`")]
    WrongEnvironment {
        /// Environment in the checkpoint.
        found: String,
        /// Environment asked for.
        wanted: String,
    },
}

/// What a manifest says.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`CHECKPOINT_FORMAT`].
    pub format: u32,
    /// Environment the model was trained for.
    pub env: String,
    /// The network's configuration.
    pub config: GnnTeConfig,
    /// Free-form notes on training (epochs, data, seed).
    #[serde(default)]
    pub notes: String,
}

/// The manifest and weights paths of checkpoint `path` (with or without extension).
pub fn checkpoint_paths(path: &Path) -> (PathBuf, PathBuf) {
    let stem = path.with_extension("");
    (stem.with_extension("json"), stem.with_extension("bpk"))
}

/// Saves `model` with its manifest at `path` (`.json` and `.bpk` beside each other).
pub fn save_checkpoint(
    model: GnnTe,
    manifest: &Manifest,
    path: &Path,
) -> Result<(), CheckpointError> {
    let (json, weights) = checkpoint_paths(path);
    let text = serde_json::to_string_pretty(manifest).map_err(|e| CheckpointError::Manifest {
        path: json.clone(),
        message: e.to_string(),
    })?;
    std::fs::write(&json, text).map_err(|source| CheckpointError::Io {
        path: json.clone(),
        source,
    })?;
    model
        .save_file(&weights)
        .map_err(|e| CheckpointError::Weights {
            path: weights.clone(),
            message: e.to_string(),
        })
}

/// Loads checkpoint `path` onto `device`; with `env`, refuses a model trained for another one.
pub fn load_checkpoint(
    path: &Path,
    env: Option<&str>,
    device: &Device,
) -> Result<(GnnTe, Manifest), CheckpointError> {
    let (json, weights) = checkpoint_paths(path);
    let text = dynaplan_robot::limits::read_text(&json, dynaplan_robot::limits::MAX_TEXT_BYTES)
        .map_err(|source| CheckpointError::Io {
            path: json.clone(),
            source,
        })?;
    let manifest: Manifest =
        serde_json::from_str(&text).map_err(|e| CheckpointError::Manifest {
            path: json.clone(),
            message: e.to_string(),
        })?;
    if let Err(message) = manifest.config.check() {
        return Err(CheckpointError::Manifest {
            path: json,
            message,
        });
    }
    if manifest.format != CHECKPOINT_FORMAT {
        return Err(CheckpointError::Manifest {
            path: json,
            message: format!(
                "format {} (this build reads {CHECKPOINT_FORMAT})",
                manifest.format
            ),
        });
    }
    if let Some(wanted) = env
        && wanted != manifest.env
    {
        return Err(CheckpointError::WrongEnvironment {
            found: manifest.env,
            wanted: wanted.to_string(),
        });
    }
    if !weights.is_file() {
        return Err(CheckpointError::Io {
            path: weights,
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "weights file missing"),
        });
    }
    let model = manifest
        .config
        .init(device)
        .try_load_file(&weights)
        .map_err(|e| CheckpointError::Weights {
            path: weights.clone(),
            message: e.to_string(),
        })?;
    Ok((model, manifest))
}
