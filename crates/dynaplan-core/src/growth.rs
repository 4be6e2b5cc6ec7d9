//! Growing a problem's roadmap: more samples, the edges rebuilt. The reference's learned
//! planner does this at a dead end (200 more uniform samples, a new k-NN graph, a new encoding,
//! a fresh start); whoever built the problem knows how its roadmap was sampled and connected, so
//! it attaches a [`RoadmapGrowth`] to the [`Problem`](crate::Problem).

use crate::roadmap::{Roadmap, RoadmapError};

/// Makes a larger roadmap from a problem's one.
pub trait RoadmapGrowth: Send + Sync + std::fmt::Debug {
    /// `roadmap` with `extra` more vertices drawn from `seed` appended after its own (which keep
    /// their indices) and every edge rebuilt by the rule the roadmap was made with, at the roadmap's
    /// speed.
    fn grow(&self, roadmap: &Roadmap, extra: usize, seed: u64) -> Result<Roadmap, RoadmapError>;
}
