//! What a learned planner reads of the moving obstacles: one token of numbers per time step.
//! Reading them is not a collision check and counts nothing, so they live apart from
//! [`CollisionChecker`](crate::CollisionChecker): a checker wrapper (a cache) need not pass them
//! through, and a world without tokens can still be planned by every complete planner.

use dynaplan_robot::World;

/// The obstacles' observable state over time (for GNN-TE: their link positions per step).
pub trait ObstacleObservations: Send + Sync {
    /// Values in one step's token.
    fn token_size(&self) -> usize;
    /// The token at step `t` (`token_size` values; steps past the horizon hold the last one).
    fn obstacle_tokens(&self, t: usize) -> &[f32];
}

impl ObstacleObservations for World {
    fn token_size(&self) -> usize {
        World::token_size(self)
    }
    fn obstacle_tokens(&self, t: usize) -> &[f32] {
        World::obstacle_tokens(self, t)
    }
}
