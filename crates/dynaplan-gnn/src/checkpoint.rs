//! Checkpoints: the weights (burnpack, `NAME.bpk`) beside a JSON manifest (`NAME.json`) with the
//! configuration and the environment the model was trained for.
//!
//! The manifest carries a checksum (CRC-32) of its environment, its configuration and the bytes
//! of the weights file, so that an edit that keeps valid values (loops 5 → 3, an ablation flag
//! flipped) or weights swapped from another checkpoint are refused on loading rather than
//! silently giving another network. The notes are free text and not covered. A manifest without
//! a checksum (written by hand, or by an older build) is loaded on its values alone.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::model::{GnnTe, GnnTeConfig};

/// The manifest format this build writes and reads.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// Why a checkpoint cannot be saved or loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// A manifest whose checksum does not match its values and weights (edited after saving).
    #[error(
        "{}: the checksum {stored} does not match the environment, configuration and weights \
         ({found}): the manifest was edited or the weights replaced after saving",
        path.display()
    )]
    Checksum {
        /// The manifest.
        path: PathBuf,
        /// The checksum the manifest stores.
        stored: String,
        /// The checksum its values and weights give.
        found: String,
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
    /// CRC-32 (8 hex digits) of `env`, `config` and the weights file, set by [`save_checkpoint`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checksum: Option<String>,
}

impl Manifest {
    /// A manifest of `config` for `env`, with notes and no checksum yet.
    pub fn new(env: impl Into<String>, config: GnnTeConfig, notes: impl Into<String>) -> Self {
        Self {
            format: CHECKPOINT_FORMAT,
            env: env.into(),
            config,
            notes: notes.into(),
            checksum: None,
        }
    }

    /// The checksum this manifest's environment and configuration give with `weights` (the bytes
    /// of the weights file).
    pub fn checksum_with(&self, weights: &[u8]) -> String {
        let mut hasher = crc32fast::Hasher::new();
        // serde_json writes the same text for the same values (fields in declaration order,
        // shortest round-trip floats), so the checksum does not depend on the file's layout
        let described = serde_json::to_string(&(&self.format, &self.env, &self.config))
            .expect("a manifest always serialises");
        hasher.update(described.as_bytes());
        hasher.update(&(weights.len() as u64).to_le_bytes());
        hasher.update(weights);
        format!("{:08x}", hasher.finalize())
    }
}

/// The manifest and weights paths of checkpoint `path` (with or without extension).
pub fn checkpoint_paths(path: &Path) -> (PathBuf, PathBuf) {
    let stem = path.with_extension("");
    (stem.with_extension("json"), stem.with_extension("bpk"))
}

/// Reads the weights file `path` (bounded by [`MAX_WEIGHTS_BYTES`]).
fn read_weights(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    dynaplan_robot::limits::read_bounded(path, MAX_WEIGHTS_BYTES).map_err(|source| {
        CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// The largest weights file a checkpoint may have (the shipped ones are under 1 MiB).
pub const MAX_WEIGHTS_BYTES: u64 = 1 << 30;

/// Writes `bytes` to `path` through a temporary file renamed into place.
fn write_replacing(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut temp = path.as_os_str().to_owned();
    temp.push(".partial");
    let temp = PathBuf::from(temp);
    std::fs::write(&temp, bytes)
        .and_then(|()| std::fs::rename(&temp, path))
        .map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })
}

/// Saves `model` with its manifest at `path` (`.json` and `.bpk` beside each other); the manifest
/// written carries the checksum of the weights written (whatever `manifest.checksum` was).
pub fn save_checkpoint(
    model: GnnTe,
    manifest: &Manifest,
    path: &Path,
) -> Result<(), CheckpointError> {
    let (json, weights) = checkpoint_paths(path);
    let bytes = model
        .into_record()
        .into_bytes()
        .map_err(|e| CheckpointError::Weights {
            path: weights.clone(),
            message: e.to_string(),
        })?;
    let mut manifest = manifest.clone();
    manifest.checksum = Some(manifest.checksum_with(&bytes));
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| CheckpointError::Manifest {
        path: json.clone(),
        message: e.to_string(),
    })?;
    // the weights first, the manifest last: a checkpoint cut short by an interruption has an old
    // manifest whose checksum refuses the new weights, never a new one that looks whole
    write_replacing(&weights, &bytes)?;
    write_replacing(&json, text.as_bytes())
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
    // read once: checked against the checksum, then loaded
    let bytes = read_weights(&weights)?;
    if let Some(stored) = &manifest.checksum {
        let found = manifest.checksum_with(&bytes);
        if !stored.eq_ignore_ascii_case(&found) {
            return Err(CheckpointError::Checksum {
                path: json,
                stored: stored.clone(),
                found,
            });
        }
    }
    let weights_error = |e: burn::store::RecordError| CheckpointError::Weights {
        path: weights.clone(),
        message: e.to_string(),
    };
    let record = burn::store::ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes))
        .map_err(weights_error)?;
    let model = manifest
        .config
        .init(device)
        .try_load_record(record)
        .map_err(weights_error)?;
    Ok((model, manifest))
}
