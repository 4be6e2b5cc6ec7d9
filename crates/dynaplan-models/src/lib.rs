//! # dynaplan-models
//!
//! The trained GNN-TE checkpoints shipped with dynaplan: `models/ENV.json` (the configuration and
//! training record) with its weights `models/ENV.bpk`, for each of the paper's environments,
//! and the variants named by suffix (`ENV-bc` before DAgger, `ENV-fast` without node messages,
//! the ablations of 2arms). A crate of its own so that a program that only needs robots,
//! worlds and SIPP does not download them; `dynaplan-gnn` finds its shipped models here.
//!
//! `$DYNAPLAN_FIXTURES/models`, when that variable is set, takes the place of this crate's
//! directory (as it does for the robots and presets).

use std::path::PathBuf;

/// The directory of the shipped models: `$DYNAPLAN_FIXTURES/models` if that is set, else this
/// crate's own `models/` (inside the package, found from the crate's source location wherever
/// cargo put it), else `models/` of the workspace's `fixtures/` beside the running binary.
pub fn models_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("DYNAPLAN_FIXTURES") {
        return PathBuf::from(dir).join("models");
    }
    let built = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/models"));
    let beside_binary = std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.parent()?.parent()?.join("fixtures/models")));
    [Some(built), beside_binary]
        .into_iter()
        .flatten()
        .find(|d| d.is_dir())
        .map_or_else(
            || PathBuf::from("fixtures/models"),
            |d| d.canonicalize().unwrap_or(d),
        )
}

/// The manifest of the model shipped as `name` (`kuka7`, `2arms-bc`, …), whether or not it
/// exists.
pub fn shipped(name: &str) -> PathBuf {
    models_dir().join(format!("{name}.json"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_paper_environment_has_its_model_its_clone_and_its_fast_model() {
        for env in ["2arms", "3arms", "kuka4", "kuka5", "kuka7", "kuka3arms"] {
            for suffix in ["", "-bc", "-fast"] {
                let manifest = shipped(&format!("{env}{suffix}"));
                assert!(manifest.is_file(), "{}", manifest.display());
                assert!(
                    manifest.with_extension("bpk").is_file(),
                    "{}",
                    manifest.display()
                );
            }
        }
    }
}
