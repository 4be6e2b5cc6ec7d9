//! The roadmap crate's [`RoadmapGrowth`]: uniform samples in the box the roadmap was drawn in,
//! edges rebuilt by its connection rule (the reference learned planner's dead-end retry).

use dynaplan_core::{Roadmap, RoadmapError, RoadmapGrowth};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::connect::{Connection, connect};
use crate::sampling::JointBox;

/// Grows a roadmap by uniform samples in `samples` and rebuilds its edges with `connection`.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformGrowth {
    /// Where new samples are drawn (not collision-filtered, as in the reference).
    pub samples: JointBox,
    /// How the grown roadmap is connected.
    pub connection: Connection,
}

impl RoadmapGrowth for UniformGrowth {
    fn grow(&self, roadmap: &Roadmap, extra: usize, seed: u64) -> Result<Roadmap, RoadmapError> {
        let dof = roadmap.dof();
        if self.samples.dof() != dof {
            return Err(RoadmapError::Shape {
                values: self.samples.dof(),
                dof,
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut flat = roadmap.vertices().to_vec();
        flat.reserve(extra * dof);
        for _ in 0..extra {
            flat.extend(self.samples.sample(&mut rng));
        }
        let adjacency = connect(dof, &flat, self.connection);
        Roadmap::new(dof, flat, &adjacency, roadmap.speed())
    }
}
