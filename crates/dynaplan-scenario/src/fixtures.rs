//! Where the shipped data lives: robots, environment presets and scenes (the trained models are
//! `dynaplan-models`'; `fixtures/models` links to them in the workspace).

use std::path::PathBuf;

/// The fixtures directory: `$DYNAPLAN_FIXTURES` if set, else this crate's own `fixtures/`
/// (shipped inside the package, so found from the crate's source location wherever cargo put
/// it: a checkout, or the registry for a crate used from elsewhere; the workspace's
/// `fixtures` is a link to it), else `fixtures/` of the workspace the running binary was built
/// in (`target/<profile>/..`), else `./fixtures`; always absolute when it exists, so that paths
/// inside it are stored portably.
pub fn fixtures_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("DYNAPLAN_FIXTURES") {
        return PathBuf::from(dir);
    }
    let built = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures"));
    // the source tree can move (or a shared target/ can hold another clone's build): then
    // look beside the binary and in the working directory
    let beside_binary = std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.parent()?.parent()?.join("fixtures")));
    [Some(built), beside_binary, Some(PathBuf::from("fixtures"))]
        .into_iter()
        .flatten()
        .find(|d| d.is_dir())
        .map_or_else(
            || PathBuf::from("fixtures"),
            |d| d.canonicalize().unwrap_or(d),
        )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fixtures_ship_inside_this_crate_not_beside_the_checkout() {
        let dir = fixtures_dir();
        let package = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .canonicalize()
            .unwrap();
        if std::env::var_os("DYNAPLAN_FIXTURES").is_none() {
            assert!(
                dir.starts_with(&package),
                "{} outside {}",
                dir.display(),
                package.display()
            );
        }
        // (`models/` is a link into dynaplan-models in the workspace, not part of this package)
        for needed in ["envs", "robots", "scenes"] {
            assert!(dir.join(needed).is_dir(), "{needed}");
        }
    }

    #[test]
    fn the_fixtures_dir_is_absolute_so_paths_inside_it_are_stored_portably() {
        let dir = fixtures_dir();
        assert!(dir.is_absolute(), "{}", dir.display());
        assert!(dir.join("envs").is_dir());
        let urdf = dir.join("envs/../robots/planar_2dof/planar_2dof.urdf");
        assert_eq!(
            to_portable(&urdf),
            PathBuf::from(FIXTURES_PREFIX).join("robots/planar_2dof/planar_2dof.urdf")
        );
    }
}
