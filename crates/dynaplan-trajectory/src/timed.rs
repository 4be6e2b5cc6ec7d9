//! A timed trajectory: straight rest-to-rest motions and holds on the world's steps, sampled in
//! seconds with positions, velocities and accelerations.
//!
//! Each piece starts and ends on a step of the world (the obstacles' trajectories are given per
//! step) and lasts a whole number of steps: a motion from `a` to `b` runs its
//! [`RestToRest`] law stretched to exactly its steps, a hold keeps the ego still. Between
//! pieces the ego is at rest, so velocity and acceleration are continuous (zero) where pieces
//! meet and the whole trajectory keeps every joint's limits.
//!
//! [`World::is_free_at_time`]: dynaplan_robot::World::is_free_at_time

use serde::{Deserialize, Serialize};

use crate::limits::DynamicLimits;
use crate::rest_to_rest::RestToRest;

/// One piece of a [`TimedTrajectory`].
#[derive(Debug, Clone)]
pub enum Piece {
    /// A straight motion from rest at `from` (at `start_step`) to rest at `to` (at
    /// `start_step + steps`), timed by `law`.
    Move {
        /// The configuration it starts at.
        from: Vec<f64>,
        /// The configuration it ends at.
        to: Vec<f64>,
        /// The world step it starts at.
        start_step: usize,
        /// Its length in steps.
        steps: usize,
        /// Its time law, stretched to `steps` steps.
        law: RestToRest,
    },
    /// The ego still at `at` from `start_step` for `steps` steps.
    Hold {
        /// The configuration held.
        at: Vec<f64>,
        /// The world step it starts at.
        start_step: usize,
        /// Its length in steps.
        steps: usize,
    },
}

impl Piece {
    /// The world step the piece starts at.
    pub fn start_step(&self) -> usize {
        match self {
            Piece::Move { start_step, .. } | Piece::Hold { start_step, .. } => *start_step,
        }
    }

    /// Its length in steps.
    pub fn steps(&self) -> usize {
        match self {
            Piece::Move { steps, .. } | Piece::Hold { steps, .. } => *steps,
        }
    }

    /// The world step it ends at.
    pub fn end_step(&self) -> usize {
        self.start_step() + self.steps()
    }

    /// The configuration it ends at.
    pub fn end(&self) -> &[f64] {
        match self {
            Piece::Move { to, .. } => to,
            Piece::Hold { at, .. } => at,
        }
    }

    /// The configuration it starts at.
    pub fn start(&self) -> &[f64] {
        match self {
            Piece::Move { from, .. } => from,
            Piece::Hold { at, .. } => at,
        }
    }

    /// Positions, velocities and accelerations `tau` seconds into the piece.
    fn state_into(&self, tau: f64, out: &mut TimedSample) {
        out.positions.clear();
        out.velocities.clear();
        out.accelerations.clear();
        match self {
            Piece::Hold { at, .. } => {
                out.positions.extend_from_slice(at);
                out.velocities.resize(at.len(), 0.0);
                out.accelerations.resize(at.len(), 0.0);
            }
            Piece::Move { from, to, law, .. } => {
                let s = law.state(tau);
                for (a, b) in from.iter().zip(to) {
                    let d = b - a;
                    // the ends exactly (no rounding of `a + 1 · (b − a)`)
                    out.positions.push(match s.position {
                        0.0 => *a,
                        1.0 => *b,
                        l => a + l * d,
                    });
                    out.velocities.push(s.velocity * d);
                    out.accelerations.push(s.acceleration * d);
                }
            }
        }
    }
}

/// One sample of a [`TimedTrajectory`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimedSample {
    /// Seconds since the trajectory's start.
    pub time: f64,
    /// The world's time at that instant, in steps (fractional).
    pub step: f64,
    /// Joint positions (rad or m).
    pub positions: Vec<f64>,
    /// Joint velocities (per second).
    pub velocities: Vec<f64>,
    /// Joint accelerations (per second squared).
    pub accelerations: Vec<f64>,
}

/// A followable trajectory: pieces back to back on the world's steps.
#[derive(Debug, Clone)]
pub struct TimedTrajectory {
    /// The planning joints, in configuration order.
    pub joints: Vec<String>,
    /// Seconds per world step.
    pub step_seconds: f64,
    /// The pieces, in time order, each starting where and when the one before ends.
    pub pieces: Vec<Piece>,
    /// The step the ego arrives at its goal (the end of the last motion); pieces after it hold
    /// the goal.
    pub arrival_step: usize,
}

impl TimedTrajectory {
    /// The world step the trajectory starts at.
    pub fn start_step(&self) -> usize {
        self.pieces
            .first()
            .map_or(self.arrival_step, Piece::start_step)
    }

    /// The world step its last piece ends at.
    pub fn end_step(&self) -> usize {
        self.pieces
            .last()
            .map_or(self.arrival_step, Piece::end_step)
    }

    /// Seconds from the start to the arrival at the goal.
    pub fn arrival_seconds(&self) -> f64 {
        (self.arrival_step - self.start_step()) as f64 * self.step_seconds
    }

    /// Seconds from the start to the end of the last piece.
    pub fn duration_seconds(&self) -> f64 {
        (self.end_step() - self.start_step()) as f64 * self.step_seconds
    }

    /// The sample at `time` seconds after the start (clamped to the trajectory).
    pub fn sample_at(&self, time: f64) -> TimedSample {
        let mut out = TimedSample {
            time,
            step: 0.0,
            positions: Vec::new(),
            velocities: Vec::new(),
            accelerations: Vec::new(),
        };
        self.sample_into(time, &mut out);
        out
    }

    fn sample_into(&self, time: f64, out: &mut TimedSample) {
        let time = time.clamp(0.0, self.duration_seconds());
        let step = self.start_step() as f64 + time / self.step_seconds;
        out.time = time;
        out.step = step;
        // the piece whose steps contain `step` (the last one at the very end)
        let i = self
            .pieces
            .partition_point(|p| (p.end_step() as f64) < step)
            .min(self.pieces.len().saturating_sub(1));
        match self.pieces.get(i) {
            Some(p) => {
                let tau = (step - p.start_step() as f64) * self.step_seconds;
                p.state_into(tau.max(0.0), out);
            }
            None => {
                out.positions.clear();
                out.velocities.clear();
                out.accelerations.clear();
            }
        }
    }

    /// Samples every `period` seconds from the start to the end of the last piece (the end
    /// included): what a controller is sent.
    pub fn sample(&self, period: f64) -> Vec<TimedSample> {
        let total = self.duration_seconds();
        if !(period.is_finite() && period > 0.0) {
            return vec![self.sample_at(0.0), self.sample_at(total)];
        }
        let n = (total / period).ceil() as usize;
        (0..=n)
            .map(|k| self.sample_at((k as f64 * period).min(total)))
            .collect()
    }
}

/// A timed trajectory sampled for a controller: what files and Python callers get.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledTrajectory {
    /// The planning joints, in configuration order.
    pub joints: Vec<String>,
    /// Seconds per world step.
    pub step_seconds: f64,
    /// The world step of the first sample.
    pub start_step: usize,
    /// Seconds from the start to the arrival at the goal.
    pub arrival_seconds: f64,
    /// Seconds from the start to the last sample.
    pub duration_seconds: f64,
    /// Seconds between samples.
    pub period: f64,
    /// The samples, from the start to the end of the last piece.
    pub samples: Vec<TimedSample>,
}

impl TimedTrajectory {
    /// The trajectory sampled every `period` seconds ([`TimedTrajectory::sample`]).
    pub fn sampled(&self, period: f64) -> SampledTrajectory {
        SampledTrajectory {
            joints: self.joints.clone(),
            step_seconds: self.step_seconds,
            start_step: self.start_step(),
            arrival_seconds: self.arrival_seconds(),
            duration_seconds: self.duration_seconds(),
            period,
            samples: self.sample(period),
        }
    }
}

impl SampledTrajectory {
    /// CSV: a header `time,step,<joint>_pos…,<joint>_vel…,<joint>_acc…`, then a row per
    /// sample.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::from("time,step");
        for suffix in ["pos", "vel", "acc"] {
            for j in &self.joints {
                let _ = write!(out, ",{j}_{suffix}");
            }
        }
        out.push('\n');
        for s in &self.samples {
            let _ = write!(out, "{},{}", s.time, s.step);
            for v in s
                .positions
                .iter()
                .chain(&s.velocities)
                .chain(&s.accelerations)
            {
                let _ = write!(out, ",{v}");
            }
            out.push('\n');
        }
        out
    }
}

/// A sample that breaks a joint's limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("at {time:.4} s joint `{joint}` has {kind} {value:.6e}, above its limit {limit:.6e}")]
pub struct LimitViolation {
    /// Seconds since the start.
    pub time: f64,
    /// The joint.
    pub joint: String,
    /// `speed`, `acceleration` or `jerk`.
    pub kind: &'static str,
    /// Its magnitude.
    pub value: f64,
    /// The limit.
    pub limit: f64,
}

impl TimedTrajectory {
    /// Checks `samples` (from [`TimedTrajectory::sample`]) against `limits`: every speed and
    /// acceleration, and the jerk as the difference of consecutive accelerations over their
    /// period (its mean there, never above its peak), each within a relative 1e-6 (jerk 1e-4,
    /// the samples' rounding).
    pub fn check_limits(
        &self,
        samples: &[TimedSample],
        limits: &DynamicLimits,
    ) -> Result<(), LimitViolation> {
        let over = |time: f64, j: usize, kind: &'static str, value: f64, limit: f64, tol: f64| {
            (value > limit * (1.0 + tol) + 1e-12).then(|| LimitViolation {
                time,
                joint: limits.joints[j].clone(),
                kind,
                value,
                limit,
            })
        };
        for s in samples {
            for j in 0..limits.dof().min(s.velocities.len()) {
                let v = s.velocities[j].abs();
                let a = s.accelerations[j].abs();
                if let Some(e) = over(s.time, j, "speed", v, limits.velocity[j], 1e-6)
                    .or_else(|| over(s.time, j, "acceleration", a, limits.acceleration[j], 1e-6))
                {
                    return Err(e);
                }
            }
        }
        for w in samples.windows(2) {
            let h = w[1].time - w[0].time;
            if h <= 0.0 {
                continue;
            }
            for j in 0..limits.dof().min(w[0].accelerations.len()) {
                let jerk = (w[1].accelerations[j] - w[0].accelerations[j]).abs() / h;
                if let Some(e) = over(w[0].time, j, "jerk", jerk, limits.jerk[j], 1e-4) {
                    return Err(e);
                }
            }
        }
        Ok(())
    }

    /// The first sampled instant (world step, fractional) at which the ego touches an
    /// obstacle, sampling `per_step` instants of every step with the world's direct test
    /// ([`dynaplan_robot::World::is_free_at_time`], independent of the certificate), on a fork of `world` (no
    /// planner's counts change).
    pub fn first_sampled_collision(
        &self,
        world: &dynaplan_robot::World,
        per_step: usize,
    ) -> Result<Option<f64>, dynaplan_robot::RobotError> {
        let world = world.fork();
        let period = self.step_seconds / per_step.max(1) as f64;
        for s in self.sample(period) {
            if !world.is_free_at_time(&s.positions, s.step)? {
                return Ok(Some(s.step));
            }
        }
        Ok(None)
    }
}
