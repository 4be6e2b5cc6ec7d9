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

/// Prefix of a path stored relative to the fixtures directory in data files, so that files
/// written on one machine load on another.
pub const FIXTURES_PREFIX: &str = "@fixtures";

/// `path` with the fixtures directory replaced by [`FIXTURES_PREFIX`] when it lies inside it
/// (otherwise unchanged).
pub fn to_portable(path: &std::path::Path) -> PathBuf {
    let dir = fixtures_dir();
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    match canonical.strip_prefix(&dir) {
        Ok(rel) => PathBuf::from(FIXTURES_PREFIX).join(rel),
        Err(_) => path.to_path_buf(),
    }
}

/// `path` with a leading [`FIXTURES_PREFIX`] replaced by the fixtures directory.
pub fn from_portable(path: &std::path::Path) -> PathBuf {
    match path.strip_prefix(FIXTURES_PREFIX) {
        Ok(rel) => fixtures_dir().join(rel),
        Err(_) => path.to_path_buf(),
    }
}
