//! # dynaplan-roadmap
//!
//! Roadmaps in configuration space, for any robot in any world:
//!
//! * [`builder`]: a roadmap and a problem for a world, a start and a goal ([`RoadmapBuilder`]).
//! * [`sampling`]: uniform configurations inside joint limits, and points a given distance away.
//! * [`mod@connect`]: k-nearest-neighbour (k-d tree) or r-disc edges, symmetric, with self-loops.
//! * [`growth`]: more uniform samples and new edges for a problem's roadmap (the learned
//!   planner's dead-end retry).
//!
//! The roadmap type itself lives in `dynaplan-core` so that planners need not depend on
//! this crate; the environment presets' problem generation and the problem-set files are
//! `dynaplan-scenario`'s.
//!
//! See [`builder`] for an example.

pub mod builder;
pub mod connect;
pub mod growth;
pub mod sampling;

pub use builder::{RoadmapBuildError, RoadmapBuilder};
pub use connect::{Connection, connect};
pub use growth::UniformGrowth;
pub use sampling::JointBox;
