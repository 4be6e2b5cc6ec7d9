//! What the library accepts at most: the bounds that keep a hostile or careless input from
//! asking for unbounded memory or time, or for geometry outside the range where `f32` is exact
//! enough.
//!
//! Every reader and builder that takes a size from a file or an option checks it against these
//! *before* it allocates, and refuses what exceeds them with an error that names the limit
//! (the list, with the reader that applies each, is in `docs/formats.md`, "Limits"). They are
//! generous for robot work: the paper's worlds use 40 steps and 1002 vertices, and a workcell is
//! a few metres across.

use std::io::Read;
use std::path::Path;

/// The most time steps of a world's horizon and of an obstacle trajectory, and the most steps
/// one roadmap edge may take (at the world's speed).
pub const MAX_STEPS: usize = 10_000;

/// The largest magnitude (metres) of a position, offset or size in a world: base poses, cuboid
/// centres and half extents, URDF joint and collision origins, shape dimensions, mesh vertices
/// and prismatic joint limits. The collision model works in `f32`, whose resolution at 100 m is
/// under 8 µm, well inside the continuous model's 0.1 mm certificate.
pub const MAX_EXTENT: f64 = 100.0;

/// The most bytes of a text file read whole: URDF, scene and environment TOML, problem JSON,
/// model manifests and training states.
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// The most bytes of a mesh file (STL, OBJ, COLLADA) and of a material file it names.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// The most vertices of a roadmap (built or read).
pub const MAX_VERTICES: usize = 1_000_000;

/// Reads the file at `path` whole, refusing one of more than `limit` bytes without reading past
/// the limit (so that `/dev/zero` or a huge file costs at most `limit` bytes of memory).
pub fn read_bounded(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
    if size > limit {
        return Err(too_large(limit));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(limit));
    }
    Ok(bytes)
}

/// [`read_bounded`] for UTF-8 text.
pub fn read_text(path: &Path, limit: u64) -> std::io::Result<String> {
    String::from_utf8(read_bounded(path, limit)?).map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "the file is not UTF-8 text",
        )
    })
}

fn too_large(limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("the file is larger than the limit of {} MiB", limit >> 20),
    )
}

/// Whether `v` is a finite number of at most [`MAX_EXTENT`] in magnitude.
pub fn within_extent(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_EXTENT
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dev_zero_is_refused_after_the_limit_not_read_forever() {
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let err = read_bounded(zero, 1 << 16).unwrap_err();
            assert!(err.to_string().contains("larger than the limit"), "{err}");
        }
    }

    #[test]
    fn a_file_within_the_limit_is_read_whole() {
        let dir = std::env::temp_dir().join(format!("dynaplan-limits-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("small.txt");
        std::fs::write(&path, "hello").unwrap();
        assert_eq!(read_text(&path, 5).unwrap(), "hello");
        assert!(read_text(&path, 4).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
