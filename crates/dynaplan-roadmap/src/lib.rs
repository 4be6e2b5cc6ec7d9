//! # dynaplan-roadmap
//!
//! Where planning problems come from:
//!
//! * [`sampling`]: uniform configurations inside joint limits, and points a given distance away.
//! * [`mod@connect`]: k-nearest-neighbour (k-d tree) or r-disc edges, symmetric, with self-loops.
//! * [`generate`]: problems for an environment preset drawn from one seed each, as the paper's
//!   reference draws them, in parallel.
//! * [`workspace_ik`]: the reference's iiwa problems, coupled in the workspace by inverse
//!   kinematics.
//! * [`growth`]: more uniform samples and new edges for a problem's roadmap (the learned
//!   planner's dead-end retry).
//! * [`spec`]: a problem as plain data ([`ProblemSpec`]) and its concrete [`Instance`].
//! * [`mod@file`]: versioned, checksummed, appendable problem-set files.
//!
//! The roadmap type itself lives in `dynaplan-core` so that planners need not depend on
//! this crate.

pub mod connect;
pub mod error;
pub mod file;
pub mod generate;
pub mod growth;
pub mod sampling;
pub mod shard;
pub mod spec;
pub mod workspace_ik;

pub use connect::{Connection, connect};
pub use error::{Error, Result};
pub use file::{FORMAT_VERSION, ProblemSet, ProblemSetWriter, SetHeader};
pub use generate::{GeneratorConfig, ProblemGenerator, TrajectoryShape, Verdict, problem_seed};
pub use growth::UniformGrowth;
pub use sampling::JointBox;
pub use shard::{Shard, merge_shards};
pub use spec::{Instance, ProblemSpec, RoadmapSpec};
