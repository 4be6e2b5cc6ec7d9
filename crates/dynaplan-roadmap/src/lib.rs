//! # dynaplan-roadmap
//!
//! Where planning problems come from:
//!
//! * [`builder`]: a roadmap and a problem for any robot in any world ([`RoadmapBuilder`]).
//! * [`sampling`]: uniform configurations inside joint limits, and points a given distance away.
//! * [`mod@connect`]: k-nearest-neighbour (k-d tree) or r-disc edges, symmetric, with self-loops.
//! * [`env_sampling`]: an environment preset's draws — obstacle bases, cuboids.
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
//!
//! ## Example
//!
//! Three problems of the paper's 2Arms environment on small roadmaps, drawn twice from the same
//! seed (the same problems), each kept when a test of your own accepts it:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_robot::{ArmLibrary, Environment};
//! use dynaplan_roadmap::{Connection, GeneratorConfig, ProblemGenerator, Verdict};
//!
//! let library = Arc::new(ArmLibrary::new());
//! let env = Environment::load("2arms", &library)?;
//! let config = GeneratorConfig {
//!     samples: 100,
//!     connection: Connection::Knn { k: 10 },
//!     ..GeneratorConfig::default()
//! };
//! let generator = ProblemGenerator::new(env, config, library.clone())?;
//! // keep problems whose start and goal are not joined by an edge
//! let accept = |i: &dynaplan_roadmap::Instance| {
//!     let p = &i.problem;
//!     match p.roadmap().edge(p.start(), p.goal()) {
//!         None => Verdict::Keep { sipp_arrival: None },
//!         Some(_) => Verdict::Reject,
//!     }
//! };
//! let set = generator.generate(7, 0..3, &accept, &|_done| {})?;
//! assert_eq!(set, generator.generate(7, 0..3, &accept, &|_done| {})?);
//! let instance = set[0].instantiate(&library)?;
//! assert_eq!(instance.problem.roadmap().len(), 102); // the samples, the start and the goal
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod builder;
pub mod connect;
pub mod env_sampling;
pub mod error;
pub mod file;
pub mod generate;
pub mod growth;
pub mod sampling;
pub mod shard;
pub mod spec;
pub mod workspace_ik;

pub use builder::{RoadmapBuildError, RoadmapBuilder};
pub use connect::{Connection, connect};
pub use error::{ProblemSetError, Result};
pub use file::{FORMAT_VERSION, ProblemSet, ProblemSetWriter, SetHeader};
pub use generate::{GeneratorConfig, ProblemGenerator, TrajectoryShape, Verdict, problem_seed};
pub use growth::UniformGrowth;
pub use sampling::JointBox;
pub use shard::{Shard, merge_shards};
pub use spec::{Instance, ProblemSpec, RoadmapSpec};
