//! Where the shipped data lives: robots, environment presets, scenes and models.

use std::path::PathBuf;

/// The fixtures directory: `$DYNAPLAN_FIXTURES` if set, else the workspace's `fixtures/`
/// (found from this crate's source location), else `./fixtures`.
pub fn fixtures_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("DYNAPLAN_FIXTURES") {
        return PathBuf::from(dir);
    }
    let built = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"));
    if built.is_dir() {
        return built.canonicalize().unwrap_or(built);
    }
    PathBuf::from("fixtures")
}

/// A path under the fixtures directory.
pub fn fixture(rel: &str) -> PathBuf {
    fixtures_dir().join(rel)
}
