//! Resolution of mesh filenames: `package://NAME/...`, `file://...`, absolute and relative paths.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Result, RobotError};

/// Where a URDF's mesh references are looked up.
#[derive(Debug, Clone, Default)]
pub struct PackageMap {
    packages: BTreeMap<String, PathBuf>,
}

impl PackageMap {
    /// An empty map: `package://` URIs are found by the fallback search only.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) the directory of package `name`.
    pub fn insert(&mut self, name: impl Into<String>, dir: impl Into<PathBuf>) {
        self.packages.insert(name.into(), dir.into());
    }

    /// Parses `NAME=DIR`, the command-line form.
    pub fn insert_spec(&mut self, spec: &str) -> Result<()> {
        match spec.split_once('=') {
            Some((name, dir)) if !name.is_empty() && !dir.is_empty() => {
                self.insert(name, dir);
                Ok(())
            }
            _ => Err(RobotError::spec(
                "package map",
                format!("`{spec}` is not of the form NAME=DIR"),
            )),
        }
    }

    /// The directory given for `name`, if any.
    pub fn get(&self, name: &str) -> Option<&Path> {
        self.packages.get(name).map(PathBuf::as_path)
    }

    /// Iterates over the entries.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Path)> {
        self.packages.iter().map(|(k, v)| (k.as_str(), v.as_path()))
    }

    /// Resolves a mesh filename from link `link` of a URDF in directory `urdf_dir`.
    ///
    /// `package://NAME/REST` uses the map first, then searches the URDF's directory and its
    /// ancestors for a directory named `NAME` (or being `NAME`), then `ROS_PACKAGE_PATH`.
    /// `file://` URIs and plain paths are taken relative to `urdf_dir` unless absolute.
    pub fn resolve(&self, uri: &str, urdf_dir: &Path, link: &str) -> Result<PathBuf> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (package, rel) = rest.split_once('/').unwrap_or((rest, ""));
            if let Some(dir) = self.get(package) {
                return Ok(dir.join(rel));
            }
            if let Some(dir) = search_package(package, urdf_dir) {
                return Ok(dir.join(rel));
            }
            return Err(RobotError::UnknownPackage {
                link: link.to_string(),
                uri: uri.to_string(),
                package: package.to_string(),
            });
        }
        let path = uri.strip_prefix("file://").unwrap_or(uri);
        let path = Path::new(path);
        Ok(if path.is_absolute() {
            path.to_path_buf()
        } else {
            urdf_dir.join(path)
        })
    }
}

/// Looks for package `name` above `start`, then in `ROS_PACKAGE_PATH`.
fn search_package(name: &str, start: &Path) -> Option<PathBuf> {
    let start = start.canonicalize().unwrap_or_else(|_| start.to_path_buf());
    for dir in start.ancestors() {
        if dir.file_name().is_some_and(|n| n == name) {
            return Some(dir.to_path_buf());
        }
        let candidate = dir.join(name);
        if candidate.is_dir() {
            return Some(candidate);
        }
    }
    let ros = std::env::var_os("ROS_PACKAGE_PATH")?;
    std::env::split_paths(&ros)
        .map(|p| p.join(name))
        .find(|p| p.is_dir())
}
