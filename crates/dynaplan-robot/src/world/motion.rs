//! Motion validation over time: an edge from `qa` to `qb` starting at `t₀`, or a wait.
//!
//! Moving from `qa` to `qb` takes `Δ = ceil(‖qb − qa‖₂ / speed)` steps; interpolated pose
//! `k = 0..=Δ` (`qa + k/Δ · (qb − qa)`) is checked at time `t₀ + k`, stopping at the first
//! collision. Each motion counts one edge check plus one collision check per pose checked. In
//! the continuous-time model the step interval between consecutive poses is certified too
//! ([`World::is_free_between`]): in time order with the poses for a whole motion
//! ([`World::check_motion`], whose first collision is the motion's first), after every pose for
//! an interior ([`World::check_motion_interior`], the planners' lazy check: a pose in collision
//! costs one placement where certifying the intervals before it costs many, most near the
//! obstacle).

use super::batch::{PlacedEgo, StepScratch};
use super::continuous::SharedEnd;
use super::{TimeModel, World};
use crate::cspace::{distance, interpolate_into, steps_for_distance};
use crate::error::Result;

/// Largest number of degrees of freedom interpolated in a stack buffer.
const STACK_DOF: usize = 16;

/// The outcome of a motion check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MotionCheck {
    /// Duration of the motion in steps (`Δ`; the number of poses is `Δ + 1`).
    pub steps: usize,
    /// Index `k` of the first colliding pose (at time `t₀ + k`), `None` when the motion is free.
    /// With `in_interval`, the motion was not certified between poses `k − 1` and `k` instead
    /// (pose `k` itself was not checked).
    pub collision: Option<usize>,
    /// Whether the collision lies between two steps (continuous-time model).
    #[serde(default)]
    pub in_interval: bool,
}

impl MotionCheck {
    /// Whether every pose of the motion is free.
    pub fn is_free(&self) -> bool {
        self.collision.is_none()
    }
}

impl World {
    /// Steps needed to cover configuration-space distance `distance` at the world's speed.
    pub fn steps_for_distance(&self, distance: f64) -> usize {
        steps_for_distance(distance, self.speed())
    }

    /// `Δ` for a motion from `from` to `to` (both validated).
    pub fn motion_steps(&self, from: &[f64], to: &[f64]) -> Result<usize> {
        Ok(self.steps_for_distance(self.motion_length(from, to)?))
    }

    /// Checks the ego moving from `from` to `to` starting at step `t0`: every pose `0..=Δ`.
    pub fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck> {
        let length = self.motion_length(from, to)?;
        let steps = self.steps_for_distance(length);
        self.counters().add_edge_check(length);
        let continuous = self.time_model() == TimeModel::Continuous;
        Ok(self.check_poses((from, to, t0), steps, 0..=steps, continuous))
    }

    /// Checks only the interior poses `1..Δ` of the motion from `from` to `to` starting at
    /// `t0`, for planners that already know both end poses are free at their times (a motion
    /// of one step has no interior pose and costs only its edge check). In the continuous
    /// model the poses are checked before the intervals: a colliding pose is reported (the
    /// first in time, `in_interval` false) without asking the intervals, which may fail
    /// earlier; where every pose is free, the first interval not certified is.
    pub fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck> {
        let length = self.motion_length(from, to)?;
        let steps = self.steps_for_distance(length);
        self.counters().add_edge_check(length);
        let at_poses = self.check_poses((from, to, t0), steps, 1..=steps.saturating_sub(1), false);
        if self.time_model() == TimeModel::Discrete || !at_poses.is_free() {
            return Ok(at_poses);
        }
        // every pose free: the intervals alone (an empty range of poses)
        #[allow(clippy::reversed_empty_ranges)]
        Ok(self.check_poses((from, to, t0), steps, 1..=0, true))
    }

    /// The joint-space length of a motion from `from` to `to` (both validated), refused when
    /// it takes more than [`crate::limits::MAX_STEPS`] steps at the world's speed.
    pub fn motion_length(&self, from: &[f64], to: &[f64]) -> Result<f64> {
        self.validate(from)?;
        self.validate(to)?;
        let length = distance(from, to);
        if self.steps_for_distance(length) > crate::limits::MAX_STEPS {
            return Err(crate::error::RobotError::spec(
                "motion",
                format!(
                    "{length:.3e} long, it takes more than the limit of {} steps at speed {:e}",
                    crate::limits::MAX_STEPS,
                    self.speed()
                ),
            ));
        }
        Ok(length)
    }

    /// Checks `poses` of the `steps`-step motion from `from` at `t0` to `to` and, where
    /// `intervals` (the continuous model), every interval between its poses `0..=steps`, in
    /// time order with them; stops at the first collision. Counts the poses placed (the edge
    /// check is the caller's to count).
    fn check_poses(
        &self,
        (from, to, t0): (&[f64], &[f64], usize),
        steps: usize,
        poses: std::ops::RangeInclusive<usize>,
        intervals: bool,
    ) -> MotionCheck {
        let n = self.dof();
        let mut stack = [0.0f64; STACK_DOF];
        let mut heap = Vec::new();
        let q: &mut [f64] = if n <= STACK_DOF {
            &mut stack[..n]
        } else {
            heap.resize(n, 0.0);
            &mut heap
        };
        let mut checked = 0u64;
        let mut collision = None;
        let mut in_interval = false;
        // each pose placed once and its pairs settled before parry, the axes that separated a
        // pair at one pose tried first at the next (the batched check's step test)
        let mut ego = PlacedEgo::empty();
        let mut scratch = StepScratch::default();
        if !intervals {
            for k in poses {
                interpolate_into(from, to, k, steps, q);
                checked += 1;
                self.place_ego_into(q, &mut ego);
                if self.placed_collides(&ego, t0 + k, &mut scratch) {
                    collision = Some(k);
                    break;
                }
            }
        } else {
            // every interval of the motion, with the poses asked for, in time order
            let mut prev = vec![0.0f64; n];
            let mut shared = SharedEnd::default();
            for k in 0..=steps {
                interpolate_into(from, to, k, steps, q);
                if k > 0 && !self.is_free_between_sharing(&prev, q, t0 + k - 1, Some(&mut shared)) {
                    collision = Some(k);
                    in_interval = true;
                    break;
                }
                if poses.contains(&k) {
                    checked += 1;
                    self.place_ego_into(q, &mut ego);
                    if self.placed_collides(&ego, t0 + k, &mut scratch) {
                        collision = Some(k);
                        break;
                    }
                }
                prev.copy_from_slice(q);
            }
        }
        self.counters().add_collision_checks(checked);
        MotionCheck {
            steps,
            collision,
            in_interval,
        }
    }

    /// The first step of `path` (one configuration a step, `path[k]` at step `t0 + k`) that is
    /// not free: the index `k` of the first step interval from `path[k]` to `path[k + 1]` not
    /// certified (the continuous model) or, that one free, of the first pose `path[k + 1]` at
    /// `t0 + k + 1` in collision; `None` where every one is free (`path[0]` itself is the
    /// caller's to know). The answers and counts of [`World::is_free_between`] then
    /// [`World::is_free`] at each step in turn, the ego placed once a step and the bounds at
    /// each shared step computed once (a schedule checked from now on). Every configuration is
    /// validated first.
    pub fn first_blocked_step(&self, path: &[&[f64]], t0: usize) -> Result<Option<usize>> {
        for q in path {
            self.validate(q)?;
        }
        let mut ego = PlacedEgo::empty();
        let mut scratch = StepScratch::default();
        let mut shared = SharedEnd::default();
        let mut checked = 0u64;
        let mut blocked = None;
        for (k, pair) in path.windows(2).enumerate() {
            let (a, b) = (pair[0], pair[1]);
            if !self.is_free_between_sharing(a, b, t0 + k, Some(&mut shared)) {
                blocked = Some(k);
                break;
            }
            checked += 1;
            self.place_ego_into(b, &mut ego);
            if self.placed_collides(&ego, t0 + k + 1, &mut scratch) {
                blocked = Some(k);
                break;
            }
        }
        self.counters().add_collision_checks(checked);
        Ok(blocked)
    }

    /// Checks the ego waiting at `q` from step `from_t` to step `to_t` (both included).
    pub fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck> {
        self.validate(q)?;
        self.counters().add_edge_check(0.0);
        let steps = to_t.saturating_sub(from_t);
        let mut checked = 0u64;
        let mut collision = None;
        let mut in_interval = false;
        let mut shared = SharedEnd::default();
        for k in 0..=steps {
            if k > 0 && !self.is_free_between_sharing(q, q, from_t + k - 1, Some(&mut shared)) {
                collision = Some(k);
                in_interval = true;
                break;
            }
            checked += 1;
            if self.collides_unchecked(q, from_t + k) {
                collision = Some(k);
                break;
            }
        }
        self.counters().add_collision_checks(checked);
        Ok(MotionCheck {
            steps,
            collision,
            in_interval,
        })
    }
}
