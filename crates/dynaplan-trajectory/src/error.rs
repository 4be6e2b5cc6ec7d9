//! Why a plan could not become a followable, certified trajectory.

use dynaplan_robot::RobotError;

/// Why a plan could not be time-parametrised, certified or repaired.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TimingError {
    /// A velocity, acceleration or jerk limit that is not a positive finite number.
    #[error("joint `{joint}`: the {kind} limit {value} must be a positive finite number")]
    Limit {
        /// The joint.
        joint: String,
        /// `velocity`, `acceleration` or `jerk`.
        kind: &'static str,
        /// The value given.
        value: f64,
    },
    /// A joint without a velocity limit where one is needed (none in its URDF, none given).
    #[error("joint `{0}` has no velocity limit: give one")]
    MissingVelocity(String),
    /// Limits or configurations of the wrong length.
    #[error("{what}: {given} values given for {dof} joints")]
    Dimension {
        /// What had the wrong length.
        what: &'static str,
        /// Values given.
        given: usize,
        /// Joints expected.
        dof: usize,
    },
    /// A step duration that is not a positive number.
    #[error("the step duration {0} s must be a positive finite number")]
    StepSeconds(f64),
    /// The plan has no waypoint, or its waypoints do not follow roadmap edges.
    #[error("the plan cannot be followed: {0}")]
    Plan(String),
    /// Ruckig refused a motion (its result code).
    #[error("segment {segment}: Ruckig found no trajectory (result {code})")]
    Ruckig {
        /// The segment of the path.
        segment: usize,
        /// Ruckig's result code.
        code: i32,
    },
    /// No timing of the path keeps the limits and the obstacles' clearance.
    #[error("no timing of the path is both followable and collision-free: {0}")]
    NoSafeTiming(String),
    /// The world refused a configuration or a time.
    #[error(transparent)]
    Robot(#[from] RobotError),
}
