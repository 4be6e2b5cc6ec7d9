//! Where commands write: never onto one of their inputs, and through a temporary file renamed
//! into place, so that an interrupted or failed write leaves the old file (or none) behind.

use std::path::{Path, PathBuf};

use super::CmdResult;

/// Whether `a` and `b` name the same existing file (same canonical path, or same device and
/// inode through a link).
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(x), Ok(y)) = (a.canonicalize(), b.canonicalize())
        && x == y
    {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Checks, before any work, that `out` is not one of the inputs and that a file can be written
/// next to it (its temporary file is created and removed again); an error names `out`.
pub fn check_output(out: &Path, inputs: &[&Path]) -> CmdResult {
    refuse_inputs(out, inputs)?;
    let temp = temporary(out);
    std::fs::write(&temp, b"").map_err(|e| format!("{}: cannot write here: {e}", out.display()))?;
    let _ = std::fs::remove_file(&temp);
    Ok(())
}

/// Refuses an output that is one of the command's inputs.
pub fn refuse_inputs(out: &Path, inputs: &[&Path]) -> CmdResult {
    match inputs.iter().find(|i| same_file(out, i)) {
        Some(i) => Err(format!(
            "{}: is also an input ({}); refusing to overwrite it",
            out.display(),
            i.display()
        )
        .into()),
        None => Ok(()),
    }
}

/// The temporary file an output is written to before it is renamed into place.
pub fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Moves a finished temporary file onto `path`.
pub fn commit(temp: &Path, path: &Path) -> CmdResult {
    std::fs::rename(temp, path).map_err(|e| {
        let _ = std::fs::remove_file(temp);
        format!("{}: {e}", path.display()).into()
    })
}

/// Writes `bytes` to `path` through a temporary file; an error names `path`.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> CmdResult {
    let temp = temporary(path);
    std::fs::write(&temp, bytes).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        format!("{}: {e}", path.display())
    })?;
    commit(&temp, path)
}
