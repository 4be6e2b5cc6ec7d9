//! The time law of one straight motion from rest to rest: Ruckig's time-optimal jerk-limited
//! profile of the path parameter `λ` from 0 to 1, stretched to the time the motion is given.
//!
//! A path made of straight joint-space segments can be followed exactly, with bounded
//! acceleration, only by stopping at every corner; along one segment every joint then moves in
//! proportion (`q = a + λ (b − a)`), so the motion is one scalar profile `λ(τ)` under the
//! tightest joint's limits ([`crate::DynamicLimits::along`]) — Ruckig's phase-synchronised
//! rest-to-rest motion, computed here as its one-degree-of-freedom case. The profile is
//! symmetric, its speed rising to a peak at the middle and falling back; a motion given more
//! time than the profile's minimum runs the same profile slowed down uniformly (`λ(τ) =
//! p(τ · T / W)`), which scales velocity by `T / W`, acceleration by its square and jerk by its
//! cube: every limit still holds.

use std::sync::Arc;

use crate::error::TimingError;

/// Ruckig's computed profile, owned.
struct Profile(ruckig::Trajectory);

// SAFETY: a `ruckig::Trajectory` is a plain C++ value (vectors of polynomial profiles) with no
// thread affinity; after it is computed it is only read, through `Trajectory::at_time`, a const
// member function that writes only into the caller's buffers.
unsafe impl Send for Profile {}
// SAFETY: see above: shared use only calls the const `at_time`.
unsafe impl Sync for Profile {}

/// A rest-to-rest motion of the path parameter `λ` from 0 to 1 under scalar limits.
#[derive(Clone)]
pub struct RestToRest {
    /// The limits `(v, a, j)` of `λ`.
    limits: (f64, f64, f64),
    /// Ruckig's minimum duration (seconds).
    minimum: f64,
    /// The time the motion is given (seconds, at least `minimum`).
    window: f64,
    profile: Arc<Profile>,
}

impl std::fmt::Debug for RestToRest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RestToRest")
            .field("limits", &self.limits)
            .field("minimum", &self.minimum)
            .field("window", &self.window)
            .finish()
    }
}

/// Where the path parameter is at one instant: `λ` and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// `λ ∈ [0, 1]`.
    pub position: f64,
    /// `dλ/dτ` (1/s).
    pub velocity: f64,
    /// `d²λ/dτ²` (1/s²).
    pub acceleration: f64,
}

impl RestToRest {
    /// The time-optimal motion of `λ` from 0 to 1 under `(v, a, j)`; `segment` names the
    /// path's segment in errors.
    pub fn new(limits: (f64, f64, f64), segment: usize) -> Result<RestToRest, TimingError> {
        let (v, a, j) = limits;
        let mut input = ruckig::InputParameter::new(1);
        input.current_position = vec![0.0];
        input.target_position = vec![1.0];
        input.max_velocity = vec![v];
        input.max_acceleration = vec![a];
        input.max_jerk = vec![j];
        let mut otg = ruckig::Ruckig::new_direct_and_offline(1);
        let mut trajectory = ruckig::Trajectory::new_direct(1);
        let result = otg.calculate(&mut input, &mut trajectory);
        let code = result as i32;
        let minimum = trajectory.get_duration();
        if code < 0 || !(minimum.is_finite() && minimum > 0.0) {
            return Err(TimingError::Ruckig { segment, code });
        }
        Ok(RestToRest {
            limits,
            minimum,
            window: minimum,
            profile: Arc::new(Profile(trajectory)),
        })
    }

    /// The same profile given `window` seconds (at least its minimum; shorter is kept at the
    /// minimum).
    pub fn stretched(mut self, window: f64) -> RestToRest {
        self.window = window.max(self.minimum);
        self
    }

    /// Ruckig's minimum duration (seconds).
    pub fn minimum(&self) -> f64 {
        self.minimum
    }

    /// The time the motion takes (seconds).
    pub fn duration(&self) -> f64 {
        self.window
    }

    /// The limits `(v, a, j)` of `λ` the profile keeps.
    pub fn limits(&self) -> (f64, f64, f64) {
        self.limits
    }

    /// How much slower than the profile's minimum the motion runs (`T / W ≤ 1`).
    fn scale(&self) -> f64 {
        self.minimum / self.window
    }

    /// `λ` and its derivatives at `tau` seconds into the motion (clamped to the motion).
    pub fn state(&self, tau: f64) -> PathState {
        let k = self.scale();
        // at rest at both ends, exactly
        if tau >= self.window || tau <= 0.0 {
            let position = if tau > 0.0 { 1.0 } else { 0.0 };
            return PathState {
                position,
                velocity: 0.0,
                acceleration: 0.0,
            };
        }
        let inner = (tau.clamp(0.0, self.window) * k).min(self.minimum);
        let (p, v, a) = self.profile.0.at_time(inner);
        PathState {
            position: p[0].clamp(0.0, 1.0),
            velocity: v[0] * k,
            acceleration: a[0] * k * k,
        }
    }

    /// `λ` at `tau` seconds into the motion.
    pub fn position(&self, tau: f64) -> f64 {
        self.state(tau).position
    }

    /// The largest `dλ/dτ` over `[t0, t1]` (seconds into the motion): the speed at the middle
    /// of the motion where the span contains it, else the faster end's (the speed rises to
    /// the middle and falls after it).
    pub fn peak_speed(&self, t0: f64, t1: f64) -> f64 {
        let middle = 0.5 * self.window;
        if t0 <= middle && middle <= t1 {
            self.state(middle).velocity
        } else {
            self.state(t0).velocity.max(self.state(t1).velocity)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With a jerk limit far above the rest the profile is the trapezoid of the textbook: from
    /// 0 to 1 at `v = a = 1` it accelerates for 1 s and brakes for 1 s.
    #[test]
    fn a_nearly_unlimited_jerk_gives_the_trapezoid() {
        let law = RestToRest::new((1.0, 1.0, 1e7), 0).unwrap();
        assert!((law.minimum() - 2.0).abs() < 1e-3, "{}", law.minimum());
        let mid = law.state(1.0);
        assert!((mid.position - 0.5).abs() < 1e-3 && (mid.velocity - 1.0).abs() < 1e-3);
    }

    /// The speed bound the certificate uses is never below the speed anywhere in the span, and
    /// the profile is symmetric about its middle.
    #[test]
    fn peak_speed_bounds_every_sampled_speed_in_the_span() {
        for limits in [(3.0, 20.0, 400.0), (0.5, 50.0, 100.0), (10.0, 5.0, 20.0)] {
            for stretch in [1.0, 1.7] {
                let law = RestToRest::new(limits, 0).unwrap();
                let law = law.clone().stretched(law.minimum() * stretch);
                let w = law.duration();
                for x in 0..40 {
                    let t = w * x as f64 / 40.0;
                    let mirrored = law.state(w - t).velocity;
                    assert!((law.state(t).velocity - mirrored).abs() < 1e-9 * limits.0.max(1.0));
                }
                for (a, b) in [(0.0, 0.1), (0.2, 0.45), (0.4, 0.6), (0.7, 1.0), (0.0, 1.0)] {
                    let (t0, t1) = (a * w, b * w);
                    let peak = law.peak_speed(t0, t1);
                    for x in 0..=100 {
                        let v = law.state(t0 + (t1 - t0) * x as f64 / 100.0).velocity;
                        assert!(
                            v <= peak * (1.0 + 1e-12) + 1e-15,
                            "{limits:?}: {v} > {peak}"
                        );
                    }
                }
            }
        }
    }

    /// Stretching slows the profile down uniformly: speed by `T / W`, acceleration by its
    /// square, the same path covered.
    #[test]
    fn stretching_scales_speed_and_acceleration_down() {
        let law = RestToRest::new((2.0, 10.0, 100.0), 0).unwrap();
        let slow = law.clone().stretched(2.0 * law.minimum());
        for x in 1..20 {
            let u = x as f64 / 20.0;
            let (a, b) = (
                law.state(u * law.minimum()),
                slow.state(u * slow.duration()),
            );
            assert!((a.position - b.position).abs() < 1e-12);
            assert!((a.velocity / 2.0 - b.velocity).abs() < 1e-9);
            assert!((a.acceleration / 4.0 - b.acceleration).abs() < 1e-9);
        }
    }

    /// Limits Ruckig cannot use are refused with its result code, not a panic.
    #[test]
    fn zero_limits_are_refused() {
        assert!(matches!(
            RestToRest::new((0.0, 1.0, 1.0), 4),
            Err(TimingError::Ruckig { segment: 4, .. })
        ));
    }
}
