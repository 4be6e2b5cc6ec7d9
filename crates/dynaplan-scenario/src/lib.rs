//! # dynaplan-scenario
//!
//! Where planning problems come from, between the planners and the front doors (the
//! command-line tool, the Python package, evaluation):
//!
//! * [`preset`]: the paper's six environments as TOML data under `fixtures/envs/`
//!   ([`EnvPreset`]) and the loaded [`Environment`] that builds their worlds.
//! * [`scene`]: the scene-file format ([`SceneFile`], [`WorldSpec`], [`ArmSpec`]), with
//!   [`shape_spec`] for moving shapes and allowed collisions, [`pose`] for poses and numbers as
//!   data, and [`scene_plan`] for the start, the goal and the roadmap a scene asks for.
//! * [`generate`]: problems for an environment preset drawn from one seed each, as the paper's
//!   reference draws them, in parallel; [`env_sampling`] (obstacle bases, cuboids) and
//!   [`workspace_ik`] (the reference's iiwa problems, coupled in the workspace by inverse
//!   kinematics) are its draws.
//! * [`problem_spec`]: a problem as plain data ([`ProblemSpec`]) and its concrete [`Instance`];
//!   [`mod@file`]: versioned, checksummed, appendable problem-set files; [`shard`]: sets drawn
//!   in pieces and merged.
//! * [`case`]: one problem made concrete with its world, its source and its stored optimum
//!   ([`Case`]), what the command-line tool and the Python package load.
//! * [`fixtures`]: where the shipped robots, presets and scenes live, and paths stored portably.
//!
//! `dynaplan-robot` below knows robots, geometry and worlds; `dynaplan-roadmap` builds roadmaps
//! for any world; this crate knows the particular worlds and problems the paper and the
//! examples use.
//!
//! ## Example
//!
//! Three problems of the paper's 2Arms environment on small roadmaps, drawn twice from the same
//! seed (the same problems), each kept when a test of your own accepts it:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_roadmap::Connection;
//! use dynaplan_scenario::{ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, Verdict};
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
//! let accept = |i: &dynaplan_scenario::Instance| {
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

pub mod case;
pub mod env_sampling;
pub mod error;
pub mod file;
pub mod fixtures;
pub mod generate;
pub mod pose;
pub mod preset;
pub mod problem_spec;
pub mod scene;
pub mod scene_plan;
pub mod shape_spec;
pub mod shard;
pub mod workspace_ik;

pub use case::{Case, CaseSource, WorldOverrides};
pub use error::{ProblemSetError, Result};
pub use file::{FORMAT_VERSION, ProblemSet, ProblemSetWriter, SetHeader};
pub use generate::{GeneratorConfig, ProblemGenerator, TrajectoryShape, Verdict, problem_seed};
pub use pose::PoseSpec;
pub use preset::{
    EnvPreset, Environment, GeneratorIk, ProblemDistribution, RoadmapRejection, WorkspaceIk,
};
pub use problem_spec::{Instance, ProblemSpec, RoadmapSpec};
pub use scene::{AllowedContactSpec, ArmLibrary, ArmSpec, SceneFile, WorldSpec};
pub use scene_plan::{RoadmapSettings, ScenePlan};
pub use shape_spec::{AllowedCollisionsSpec, GeometrySpec, ShapeSpec};
pub use shard::{Shard, merge_shards};
