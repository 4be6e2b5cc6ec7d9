//! # dynaplan
//!
//! Motion planning for robot arms among moving obstacles. This facade crate re-exports the
//! workspace's crates so that one dependency gives the whole system; depend on a single crate
//! (such as `dynaplan-robot`) to keep builds small.
//!
//! * [`robot`]: URDF arms, forward kinematics, collision shapes and the counted world over time.

pub use dynaplan_robot as robot;
