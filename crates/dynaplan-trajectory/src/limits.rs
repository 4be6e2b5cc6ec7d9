//! Per-joint velocity, acceleration and jerk limits, and the defaults for the shipped arms.
//!
//! Velocity limits come from the URDF. Acceleration and jerk limits are the robot's settings:
//! URDF has no place for them. The defaults ([`DynamicLimits::defaults`]):
//!
//! - **Franka Panda** (joints `panda_joint1..7`): the datasheet's limits (Franka Control
//!   Interface, "Limits for Panda"): acceleration 15, 7.5, 10, 12.5, 15, 20, 20 rad/s², jerk
//!   7500, 3750, 5000, 6250, 7500, 10000, 10000 rad/s³.
//! - **Any other arm** (the KUKA iiwa, whose maker publishes no acceleration limits, and the
//!   planar arms): a rule of thumb, not a datasheet: acceleration 5 × the velocity limit per
//!   second (full speed in 0.2 s), jerk 10 × the acceleration limit per second. Give the
//!   robot's own where they matter.

use serde::{Deserialize, Serialize};

use crate::error::TimingError;
use dynaplan_robot::Dof;

/// The Panda datasheet's acceleration limits (rad/s²), joints 1 to 7.
pub const PANDA_ACCELERATION: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
/// The Panda datasheet's jerk limits (rad/s³), joints 1 to 7.
pub const PANDA_JERK: [f64; 7] = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];
/// Default acceleration limit of an arm without a datasheet entry, per unit of velocity limit
/// (1/s): full speed in 0.2 s.
pub const DEFAULT_ACCELERATION_PER_VELOCITY: f64 = 5.0;
/// Default jerk limit of an arm without a datasheet entry, per unit of acceleration limit (1/s).
pub const DEFAULT_JERK_PER_ACCELERATION: f64 = 10.0;

/// Per-joint limits a followable trajectory keeps, in configuration order (rad or m, per
/// second, per second squared, per second cubed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicLimits {
    /// The joints' names.
    pub joints: Vec<String>,
    /// Velocity limits.
    pub velocity: Vec<f64>,
    /// Acceleration limits.
    pub acceleration: Vec<f64>,
    /// Jerk limits.
    pub jerk: Vec<f64>,
}

impl DynamicLimits {
    /// Limits for the joints `joints` (names), each list one value per joint, every value a
    /// positive finite number.
    pub fn new(
        joints: Vec<String>,
        velocity: Vec<f64>,
        acceleration: Vec<f64>,
        jerk: Vec<f64>,
    ) -> Result<DynamicLimits, TimingError> {
        let dof = joints.len();
        for (what, list) in [
            ("velocity limits", &velocity),
            ("acceleration limits", &acceleration),
            ("jerk limits", &jerk),
        ] {
            if list.len() != dof {
                return Err(TimingError::Dimension {
                    what,
                    given: list.len(),
                    dof,
                });
            }
        }
        for (kind, list) in [
            ("velocity", &velocity),
            ("acceleration", &acceleration),
            ("jerk", &jerk),
        ] {
            if let Some((j, &value)) = list
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v > 0.0))
            {
                return Err(TimingError::Limit {
                    joint: joints[j].clone(),
                    kind,
                    value,
                });
            }
        }
        Ok(DynamicLimits {
            joints,
            velocity,
            acceleration,
            jerk,
        })
    }

    /// The defaults of the module docs for the planning joints `dofs`: velocity from the
    /// URDF, acceleration and jerk from the Panda datasheet for `panda_joint1..7`, else the
    /// rule of thumb.
    pub fn defaults(dofs: &[Dof]) -> Result<DynamicLimits, TimingError> {
        let joints: Vec<String> = dofs.iter().map(|d| d.joint_name.clone()).collect();
        let velocity = dofs
            .iter()
            .map(|d| {
                d.max_velocity
                    .filter(|v| v.is_finite() && *v > 0.0)
                    .ok_or_else(|| TimingError::MissingVelocity(d.joint_name.clone()))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        let (mut acceleration, mut jerk) = (Vec::new(), Vec::new());
        for (name, v) in joints.iter().zip(&velocity) {
            let panda = name
                .strip_prefix("panda_joint")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|n| (1..=7).contains(n));
            match panda {
                Some(n) => {
                    acceleration.push(PANDA_ACCELERATION[n - 1]);
                    jerk.push(PANDA_JERK[n - 1]);
                }
                None => {
                    let a = DEFAULT_ACCELERATION_PER_VELOCITY * v;
                    acceleration.push(a);
                    jerk.push(DEFAULT_JERK_PER_ACCELERATION * a);
                }
            }
        }
        DynamicLimits::new(joints, velocity, acceleration, jerk)
    }

    /// These limits with the acceleration limits replaced by `acceleration` (one value for
    /// every joint, or one per joint).
    pub fn with_acceleration(self, acceleration: &[f64]) -> Result<DynamicLimits, TimingError> {
        let a = self.spread("acceleration limits", acceleration)?;
        DynamicLimits::new(self.joints, self.velocity, a, self.jerk)
    }

    /// These limits with the jerk limits replaced by `jerk` (one value for every joint, or one
    /// per joint).
    pub fn with_jerk(self, jerk: &[f64]) -> Result<DynamicLimits, TimingError> {
        let j = self.spread("jerk limits", jerk)?;
        DynamicLimits::new(self.joints, self.velocity, self.acceleration, j)
    }

    /// These limits with the velocity limits replaced by `velocity` (one value for every
    /// joint, or one per joint).
    pub fn with_velocity(self, velocity: &[f64]) -> Result<DynamicLimits, TimingError> {
        let v = self.spread("velocity limits", velocity)?;
        DynamicLimits::new(self.joints, v, self.acceleration, self.jerk)
    }

    fn spread(&self, what: &'static str, values: &[f64]) -> Result<Vec<f64>, TimingError> {
        let dof = self.dof();
        match values.len() {
            1 => Ok(vec![values[0]; dof]),
            n if n == dof => Ok(values.to_vec()),
            given => Err(TimingError::Dimension { what, given, dof }),
        }
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The limits of the path parameter `λ ∈ [0, 1]` of a straight motion by `delta` (the
    /// joints' displacements): `(v, a, j)` with `v = min_j v_j / |Δq_j|` and so on over the
    /// joints that move, so that every joint keeps its limits. `None` when nothing moves.
    pub fn along(&self, delta: &[f64]) -> Option<(f64, f64, f64)> {
        let mut out: Option<(f64, f64, f64)> = None;
        for (j, d) in delta.iter().enumerate() {
            let d = d.abs();
            if d == 0.0 {
                continue;
            }
            let l = (
                self.velocity[j] / d,
                self.acceleration[j] / d,
                self.jerk[j] / d,
            );
            out = Some(match out {
                None => l,
                Some(o) => (o.0.min(l.0), o.1.min(l.1), o.2.min(l.2)),
            });
        }
        out
    }
}
