//! The collision-checking interface planners see: state validity over time, motion validation
//! and counters. (What a learned planner reads of the obstacles is
//! [`ObstacleObservations`](crate::ObstacleObservations).)

use std::sync::Arc;

use dynaplan_robot::{CheckCounts, Contact, MotionCheck, RobotError, TimeModel, World};

/// State validity and motion validation over discrete time, counted.
///
/// A planner reaches the world only through this trait, so every collision check it makes is
/// counted (see [`World`]'s counting rules). Implementations must be thread-safe.
pub trait CollisionChecker: Send + Sync {
    /// The ego's degrees of freedom.
    fn dof(&self) -> usize;
    /// Horizon `T`: obstacles move during steps `0..T` and hold still afterwards.
    fn horizon(&self) -> usize;
    /// Ego speed (configuration-space distance per step).
    fn speed(&self) -> f64;
    /// Checks that `q` is a configuration of the ego (dimension, finite, inside the limits).
    /// Not a collision check.
    fn validate(&self, q: &[f64]) -> Result<(), RobotError>;
    /// Is the ego at `q` free at step `t`? One collision check.
    fn is_free(&self, q: &[f64], t: usize) -> Result<bool, RobotError>;
    /// Is the ego at `q` free at each step of `steps`? Written to `out` (cleared first, one
    /// entry a step): the answers and counts of [`is_free`](Self::is_free) at each step, which
    /// an implementation may compute as a batch (the world places the ego once). Default: one
    /// `is_free` a step.
    fn free_steps(
        &self,
        q: &[f64],
        steps: std::ops::Range<usize>,
        out: &mut Vec<bool>,
    ) -> Result<(), RobotError> {
        out.clear();
        for t in steps {
            out.push(self.is_free(q, t)?);
        }
        Ok(())
    }
    /// Checks the motion `from → to` starting at `t0`: one edge check plus its poses.
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError>;
    /// Checks only the interior poses `1..Δ` of the motion `from → to` starting at `t0`, for a
    /// planner that already knows both end poses are free: one edge check plus its poses.
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError>;
    /// Checks waiting at `q` from `from_t` to `to_t` (both included).
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError>;
    /// Is the ego free strictly between steps `t` and `t + 1` while moving in a straight line
    /// from `from` to `to` (equal for a wait)? The end poses are the caller's to check. Always
    /// true, and uncounted, in the discrete time model; one interval check in the continuous
    /// one.
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError>;
    /// Is the ego waiting at `q` free between steps `t` and `t + 1` for each `t` of `steps`?
    /// Written to `out` (cleared first, one entry a step): the answers and counts of
    /// [`is_free_between`](Self::is_free_between)`(q, q, t)` at each, which an implementation
    /// may compute as a batch. Default: one `is_free_between` a step.
    fn free_waiting(
        &self,
        q: &[f64],
        steps: &[usize],
        out: &mut Vec<bool>,
    ) -> Result<(), RobotError> {
        out.clear();
        for &t in steps {
            out.push(self.is_free_between(q, q, t)?);
        }
        Ok(())
    }
    /// How the checker treats the time between steps.
    fn time_model(&self) -> TimeModel;
    /// Checks counted so far.
    fn counts(&self) -> CheckCounts;
    /// The same checker with fresh counters.
    fn fork(&self) -> Arc<dyn CollisionChecker>;
    /// The same checker in the discrete time model, counting into the same counters (a cheap
    /// first search whose plan is then checked between the steps), where it can give one.
    /// Default: none.
    fn discrete_view(&self) -> Option<Arc<dyn CollisionChecker>> {
        None
    }
    /// Where the ego at `q` touches at step `t` (each link and what it touches), to explain a
    /// collision; not counted. Default: nothing known.
    fn contacts(&self, q: &[f64], t: usize) -> Result<Vec<Contact>, RobotError> {
        let _ = (q, t);
        Ok(Vec::new())
    }
}

impl CollisionChecker for World {
    fn dof(&self) -> usize {
        World::dof(self)
    }
    fn horizon(&self) -> usize {
        World::horizon(self)
    }
    fn speed(&self) -> f64 {
        World::speed(self)
    }
    fn validate(&self, q: &[f64]) -> Result<(), RobotError> {
        World::validate(self, q)
    }
    fn is_free(&self, q: &[f64], t: usize) -> Result<bool, RobotError> {
        World::is_free(self, q, t)
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        World::check_motion(self, from, to, t0)
    }
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError> {
        World::check_motion_interior(self, from, to, t0)
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        World::check_wait(self, q, from_t, to_t)
    }
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError> {
        World::is_free_between(self, from, to, t)
    }
    fn free_steps(
        &self,
        q: &[f64],
        steps: std::ops::Range<usize>,
        out: &mut Vec<bool>,
    ) -> Result<(), RobotError> {
        World::free_steps(self, q, steps, out)
    }
    fn free_waiting(
        &self,
        q: &[f64],
        steps: &[usize],
        out: &mut Vec<bool>,
    ) -> Result<(), RobotError> {
        World::free_waiting(self, q, steps, out)
    }
    fn time_model(&self) -> TimeModel {
        World::time_model(self)
    }
    fn counts(&self) -> CheckCounts {
        World::counts(self)
    }
    fn fork(&self) -> Arc<dyn CollisionChecker> {
        Arc::new(World::fork(self))
    }
    fn discrete_view(&self) -> Option<Arc<dyn CollisionChecker>> {
        Some(Arc::new(World::discrete_view(self)))
    }
    fn contacts(&self, q: &[f64], t: usize) -> Result<Vec<Contact>, RobotError> {
        World::contacts(self, q, t)
    }
}
