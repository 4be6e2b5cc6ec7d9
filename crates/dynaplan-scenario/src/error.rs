//! Errors of problem generation, problem files and scenes.

use std::path::PathBuf;

use dynaplan_core::{ProblemError, RoadmapError};
use dynaplan_robot::RobotError;

/// Why a roadmap, a problem, a generated set or a problem-set file could not be made or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemSetError {
    /// The robot, the world or an environment preset.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The roadmap's vertices or edges.
    #[error(transparent)]
    Roadmap(#[from] RoadmapError),
    /// A scene's roadmap (its settings, its start or goal, its samples).
    #[error(transparent)]
    RoadmapBuild(#[from] dynaplan_roadmap::RoadmapBuildError),
    /// The problem's start, goal or dimension.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// Reading or writing a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// A file that is not a problem set, or a problem that does not parse.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A problem set written by an unsupported version of the format.
    #[error("{}: problem-set format version {found} is not supported (this build reads versions 1 to {supported})", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// A file cut off inside a record (read with `ProblemSet::read_readable` to use the
    /// problems before the cut).
    #[error("{}: the file is cut off {cut_bytes} bytes into record {readable} (at byte {offset}); the {readable} problems before it are readable", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Whole problems before the cut.
        readable: usize,
        /// Byte offset where the cut record starts.
        offset: u64,
        /// Bytes of the cut record present.
        cut_bytes: u64,
    },
    /// A record whose checksum or contents are wrong.
    #[error("{}: record {index} at byte {offset} is corrupt: {message}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Record number.
        index: usize,
        /// Byte offset of the record.
        offset: u64,
        /// What is wrong.
        message: String,
    },
    /// A problem index past the end of a set.
    #[error("problem {index} does not exist: the set holds {len} problems")]
    Index {
        /// Index asked for.
        index: usize,
        /// Problems in the set.
        len: usize,
    },
    /// Generation gave up.
    #[error("generation failed: {0}")]
    Generation(String),
    /// A problem's roadmap is given neither as edges nor as a connection rule.
    #[error("the roadmap has neither `edges` nor a `connection` rule")]
    NoEdges,
}

/// Result with this crate's [`ProblemSetError`].
pub type Result<T, E = ProblemSetError> = std::result::Result<T, E>;
