//! A plan as a time-parametrised joint trajectory in seconds: one sample per step with the
//! positions the validator checks and the velocities between them.
//!
//! A plan moves along each roadmap edge in equal joint-space increments, one per step, each no
//! longer than the roadmap's speed (configuration-space distance per step). Every joint thus
//! moves at most `speed` per step, and with a step of `Δt` seconds joint `j` moves at most
//! `speed / Δt`; [`min_step_seconds`] is the shortest `Δt` that keeps that within every URDF
//! velocity limit. The step is one duration for the whole world (the obstacles' trajectories are
//! given per step), so the whole plan shares it. Between samples the trajectory is linear: the
//! velocity of sample `k` is that of the segment from `k` to `k + 1` (zero at the last sample),
//! the convention of a piecewise-linear `JointTrajectory`.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::plan::Plan;
use crate::roadmap::Roadmap;
use dynaplan_robot::chain::{Dof, LIMIT_TOLERANCE};

/// Why a plan could not become a trajectory, or a trajectory breaks a limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// No joint has a velocity limit and no step duration was given.
    #[error("no joint has a velocity limit: give the step duration in seconds")]
    NoVelocityLimits,
    /// A step duration that is not a positive number.
    #[error("the step duration {0} s must be a positive number")]
    StepSeconds(f64),
    /// The plan has no waypoint, or its waypoints do not follow roadmap edges.
    #[error("the plan cannot be followed: {0}")]
    Plan(String),
    /// The joints described do not match the roadmap's configurations.
    #[error("{joints} joints are described but the roadmap's configurations have {dof} values")]
    Dimension {
        /// Joints described.
        joints: usize,
        /// Values per configuration.
        dof: usize,
    },
    /// A sample outside a joint's position limits.
    #[error("sample {sample}: joint `{joint}` at {value} is outside [{lower}, {upper}]")]
    Position {
        /// The sample.
        sample: usize,
        /// The joint.
        joint: String,
        /// Its position.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// A sample whose velocity exceeds a joint's limit.
    #[error(
        "sample {sample}: joint `{joint}` moves at {value} per second, above its limit {limit}"
    )]
    Velocity {
        /// The sample.
        sample: usize,
        /// The joint.
        joint: String,
        /// Its speed (absolute).
        value: f64,
        /// Its velocity limit.
        limit: f64,
    },
}

/// The shortest step (seconds) at which moving `speed` per step keeps every joint within its
/// velocity limit: `speed / min(limits)` over the joints that have one.
pub fn min_step_seconds(
    speed: f64,
    velocity_limits: &[Option<f64>],
) -> Result<f64, TrajectoryError> {
    velocity_limits
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .reduce(f64::min)
        .map(|slowest| speed / slowest)
        .ok_or(TrajectoryError::NoVelocityLimits)
}

/// One sample of a [`JointTrajectory`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// The world's time step.
    pub step: usize,
    /// Seconds since the plan's first sample.
    pub time: f64,
    /// Joint positions (rad or m), one per planning joint.
    pub positions: Vec<f64>,
    /// Joint velocities (rad/s or m/s) until the next sample; zero at the last.
    pub velocities: Vec<f64>,
}

/// A plan as a time-parametrised joint trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// The planning joints, in configuration order.
    pub joint_names: Vec<String>,
    /// Seconds per step.
    pub step_seconds: f64,
    /// One sample per step, from the plan's start to its arrival.
    pub samples: Vec<TrajectorySample>,
}

impl JointTrajectory {
    /// The trajectory of `plan` on `roadmap` for the joints `dofs` (configuration order), one
    /// step lasting `step_seconds`, or [`min_step_seconds`] of the roadmap's speed and the
    /// joints' velocity limits when `None`.
    pub fn from_plan(
        plan: &Plan,
        roadmap: &Roadmap,
        dofs: &[Dof],
        step_seconds: Option<f64>,
    ) -> Result<JointTrajectory, TrajectoryError> {
        let dof = roadmap.dof();
        if dofs.len() != dof {
            return Err(TrajectoryError::Dimension {
                joints: dofs.len(),
                dof,
            });
        }
        let dt = match step_seconds {
            Some(s) if s.is_finite() && s > 0.0 => s,
            Some(s) => return Err(TrajectoryError::StepSeconds(s)),
            None => {
                let limits: Vec<Option<f64>> = dofs.iter().map(|d| d.max_velocity).collect();
                min_step_seconds(roadmap.speed(), &limits)?
            }
        };
        let Some(first) = plan.waypoints.first() else {
            return Err(TrajectoryError::Plan("it has no waypoint".into()));
        };
        let n = roadmap.len() as u32;
        let vertex = |v: u32| {
            if v < n {
                Ok(roadmap.vertex(v))
            } else {
                Err(TrajectoryError::Plan(format!(
                    "vertex {v} is not in a roadmap of {n}"
                )))
            }
        };
        let mut positions: Vec<Vec<f64>> = vec![vertex(first.vertex)?.to_vec()];
        for pair in plan.waypoints.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let Some(steps) = b.time.checked_sub(a.time) else {
                return Err(TrajectoryError::Plan(format!(
                    "time goes back from step {} to {}",
                    a.time, b.time
                )));
            };
            let (qa, qb) = (vertex(a.vertex)?, vertex(b.vertex)?);
            if a.vertex == b.vertex {
                positions.extend(std::iter::repeat_n(qa.to_vec(), steps));
                continue;
            }
            match roadmap.edge(a.vertex, b.vertex) {
                Some(e) if e.steps as usize == steps => {}
                _ => {
                    return Err(TrajectoryError::Plan(format!(
                        "no edge of {steps} steps from vertex {} to {}",
                        a.vertex, b.vertex
                    )));
                }
            }
            let mut q = vec![0.0; dof];
            for k in 1..=steps {
                crate::cspace::interpolate_into(qa, qb, k, steps, &mut q);
                positions.push(q.clone());
            }
        }
        let samples = positions
            .iter()
            .enumerate()
            .map(|(k, q)| TrajectorySample {
                step: first.time + k,
                time: k as f64 * dt,
                positions: q.clone(),
                velocities: match positions.get(k + 1) {
                    Some(next) => next.iter().zip(q).map(|(b, a)| (b - a) / dt).collect(),
                    None => vec![0.0; dof],
                },
            })
            .collect();
        Ok(JointTrajectory {
            joint_names: dofs.iter().map(|d| d.joint_name.clone()).collect(),
            step_seconds: dt,
            samples,
        })
    }

    /// Checks every sample against the position and velocity limits of `dofs`.
    pub fn check_limits(&self, dofs: &[Dof]) -> Result<(), TrajectoryError> {
        for (k, s) in self.samples.iter().enumerate() {
            if s.positions.len() != dofs.len() || s.velocities.len() != dofs.len() {
                return Err(TrajectoryError::Dimension {
                    joints: dofs.len(),
                    dof: s.positions.len(),
                });
            }
            for ((d, &q), &v) in dofs.iter().zip(&s.positions).zip(&s.velocities) {
                if !d.admits(q) {
                    return Err(TrajectoryError::Position {
                        sample: k,
                        joint: d.joint_name.clone(),
                        value: q,
                        lower: d.lower,
                        upper: d.upper,
                    });
                }
                if let Some(limit) = d.max_velocity
                    && v.abs() > limit * (1.0 + 1e-9) + LIMIT_TOLERANCE
                {
                    return Err(TrajectoryError::Velocity {
                        sample: k,
                        joint: d.joint_name.clone(),
                        value: v.abs(),
                        limit,
                    });
                }
            }
        }
        Ok(())
    }

    /// Duration in seconds from the first sample to the last.
    pub fn duration(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.time)
    }

    /// The trajectory as CSV: a header `step,time,<joint>,…,<joint>_velocity,…`, then one row
    /// per sample.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("step,time");
        for n in &self.joint_names {
            let _ = write!(out, ",{n}");
        }
        for n in &self.joint_names {
            let _ = write!(out, ",{n}_velocity");
        }
        out.push('\n');
        for s in &self.samples {
            let _ = write!(out, "{},{}", s.step, s.time);
            for v in s.positions.iter().chain(&s.velocities) {
                let _ = write!(out, ",{v}");
            }
            out.push('\n');
        }
        out
    }
}
