//! From plan to robot: trajectories a controller can follow, certified against the moving
//! obstacles in continuous time.
//!
//! A planner's plan is piecewise linear in joint space at the speed limit: it changes velocity
//! instantly. This crate turns it into a trajectory that keeps every joint's velocity,
//! acceleration and jerk limits ([`DynamicLimits`]) and is still collision-free:
//!
//! - [`rest_to_rest`]: a straight segment followed from rest to rest by Ruckig's time-optimal
//!   jerk-limited profile (the only way to follow a path with corners exactly);
//! - [`timed`]: the [`TimedTrajectory`] of such motions and holds on the world's steps,
//!   sampled in seconds (positions, velocities, accelerations; JSON or CSV);
//! - [`certify`]: its continuous-time certificate against the obstacles;
//! - [`retime`]: [`time_plan`], the plan's schedule smoothed, certified, and repaired along its
//!   path (waiting earlier or later) where the smoothing runs into an obstacle.

pub mod certify;
pub mod error;
pub mod limits;
pub mod rest_to_rest;
pub mod retime;
pub mod timed;

pub use certify::{Violation, first_violation};
pub use error::TimingError;
pub use limits::DynamicLimits;
pub use rest_to_rest::{PathState, RestToRest};
pub use retime::{Schedule, Timing, TimingConfig, TimingReport, time_plan};
pub use timed::{Piece, TimedSample, TimedTrajectory};
