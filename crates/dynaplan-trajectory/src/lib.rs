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
//!   path (waiting earlier or later) where the smoothing runs into an obstacle;
//! - [`rest_to_rest_checker`]: the collision checker of the rest-to-rest motion model, in which
//!   any planner plans trajectories that stop at every vertex, certified as followed;
//! - [`followable`](mod@followable): [`followable()`], all of it in turn — what leaves the
//!   library is followable and certified, or a typed failure.

pub mod certify;
pub mod error;
pub mod followable;
pub mod limits;
pub mod rest_to_rest;
pub mod rest_to_rest_checker;
pub mod retime;
pub mod timed;

pub use certify::{Violation, first_violation};
pub use error::TimingError;
pub use followable::followable;
pub use limits::DynamicLimits;
pub use rest_to_rest::{PathState, RestToRest};
pub use rest_to_rest_checker::RestToRestChecker;
pub use retime::{Schedule, Timing, TimingConfig, TimingReport, segment_law, time_plan};
pub use timed::{LimitViolation, Piece, SampledTrajectory, TimedSample, TimedTrajectory};
