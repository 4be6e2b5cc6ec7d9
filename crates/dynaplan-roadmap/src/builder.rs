//! A roadmap for any robot in any world, and a problem on it, in a few lines: uniform samples
//! inside the ego's joint limits (optionally only those free of the static geometry and of
//! self-collision), k-nearest-neighbour or r-disc edges, the start and the goal inserted as
//! vertices 0 and 1.
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_robot::{Cuboid, UrdfOptions, WorldBuilder, load_arm};
//! use dynaplan_scenario::fixtures::fixture;
//! use dynaplan_roadmap::{Connection, RoadmapBuilder};
//!
//! let arm = Arc::new(load_arm(fixture("robots/planar_2dof/planar_2dof.urdf"), &UrdfOptions::default())?);
//! let world = Arc::new(
//!     WorldBuilder::new(arm)
//!         .cuboid(Cuboid::axis_aligned([0.6, 0.0, 0.9], [0.1, 0.1, 0.1]))
//!         .build()?,
//! );
//! let builder = RoadmapBuilder {
//!     samples: 200,
//!     connection: Connection::Knn { k: 10 },
//!     reject_static: true,
//!     seed: 3,
//! };
//! let problem = builder.problem(world, &[0.2, 0.3], &[2.5, 0.5], 0)?;
//! assert_eq!(problem.roadmap().len(), 202);
//! assert_eq!((problem.start(), problem.goal()), (0, 1));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;

use dynaplan_core::{Problem, ProblemError, Roadmap, RoadmapError};
use dynaplan_robot::{RobotError, World};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::connect::{Connection, connect};
use crate::growth::UniformGrowth;
use crate::sampling::JointBox;

/// Why a roadmap or a problem could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RoadmapBuildError {
    /// The start or the goal is not a valid configuration of the ego.
    #[error("the {which} configuration: {source}")]
    Configuration {
        /// `start` or `goal`.
        which: &'static str,
        /// What is wrong with it.
        #[source]
        source: RobotError,
    },
    /// The start or the goal touches the static geometry or the robot itself.
    #[error("the {which} configuration collides with the static geometry: {contacts}")]
    Blocked {
        /// `start` or `goal`.
        which: &'static str,
        /// Where: the links and what each touches (``link `base_link` touches shape 0
        /// (`table`)``, …).
        contacts: String,
    },
    /// The connection rule cannot be used.
    #[error("connection: {0}")]
    Connection(String),
    /// Too few samples passed the static filter.
    #[error(
        "only {drawn} of {wanted} samples were free of the static geometry after {tries} draws"
    )]
    Rejected {
        /// Samples kept.
        drawn: usize,
        /// Samples asked for.
        wanted: usize,
        /// Draws made.
        tries: usize,
    },
    /// The world could not be queried.
    #[error(transparent)]
    World(#[from] RobotError),
    /// The roadmap could not be made.
    #[error(transparent)]
    Roadmap(#[from] RoadmapError),
    /// The problem could not be made.
    #[error(transparent)]
    Problem(#[from] ProblemError),
}

/// How to build a roadmap for a world's ego.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadmapBuilder {
    /// Samples besides the start and the goal.
    pub samples: usize,
    /// How vertices are connected.
    pub connection: Connection,
    /// Keep only samples free of the world's static geometry (cuboids, static shapes) and, when
    /// the world checks it, of self-collision.
    pub reject_static: bool,
    /// Seed of the samples.
    pub seed: u64,
}

impl Default for RoadmapBuilder {
    /// The paper's size: 1000 samples, 50 nearest neighbours, nothing rejected, seed 0.
    fn default() -> Self {
        RoadmapBuilder {
            samples: 1000,
            connection: Connection::default(),
            reject_static: false,
            seed: 0,
        }
    }
}

impl RoadmapBuilder {
    /// A roadmap of `world`'s ego with `start` at vertex 0 and `goal` at vertex 1, its edge
    /// durations at the world's speed.
    pub fn build(
        &self,
        world: &World,
        start: &[f64],
        goal: &[f64],
    ) -> Result<Roadmap, RoadmapBuildError> {
        for (which, q) in [("start", start), ("goal", goal)] {
            world
                .validate(q)
                .map_err(|source| RoadmapBuildError::Configuration { which, source })?;
        }
        self.connection
            .validate()
            .map_err(RoadmapBuildError::Connection)?;
        if self.samples > dynaplan_robot::limits::MAX_VERTICES - 2 {
            return Err(RoadmapError::TooLarge(self.samples + 2).into());
        }
        let filter = self
            .reject_static
            .then(|| world.static_world())
            .transpose()?;
        if let Some(f) = &filter {
            for (which, q) in [("start", start), ("goal", goal)] {
                if !f.is_free(q, 0)? {
                    let contacts = dynaplan_robot::describe_contacts(&f.contacts(q, 0)?);
                    return Err(RoadmapBuildError::Blocked { which, contacts });
                }
            }
        }
        let dof = world.dof();
        let limits = JointBox::of_chain(world.ego().chain());
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut flat = Vec::with_capacity((self.samples + 2) * dof);
        flat.extend_from_slice(start);
        flat.extend_from_slice(goal);
        let (mut drawn, mut tries) = (0, 0usize);
        let max_tries = 100 * self.samples.max(1);
        while drawn < self.samples {
            if tries >= max_tries {
                return Err(RoadmapBuildError::Rejected {
                    drawn,
                    wanted: self.samples,
                    tries,
                });
            }
            tries += 1;
            let q = limits.sample(&mut rng);
            if let Some(f) = &filter
                && !f.is_free(&q, 0)?
            {
                continue;
            }
            flat.extend_from_slice(&q);
            drawn += 1;
        }
        let edges = connect(dof, &flat, self.connection);
        Ok(Roadmap::new(dof, flat, &edges, world.speed())?)
    }

    /// A problem in `world` from `start` (at step `start_time`) to `goal` on a roadmap built
    /// by [`RoadmapBuilder::build`], which the learned planner's dead-end retry may grow.
    pub fn problem(
        &self,
        world: Arc<World>,
        start: &[f64],
        goal: &[f64],
        start_time: usize,
    ) -> Result<Problem, RoadmapBuildError> {
        let roadmap = Arc::new(self.build(&world, start, goal)?);
        let growth = UniformGrowth {
            samples: JointBox::of_chain(world.ego().chain()),
            connection: self.connection,
        };
        Ok(Problem::in_world(roadmap, world, 0, 1, start_time)?.with_growth(Arc::new(growth)))
    }
}
