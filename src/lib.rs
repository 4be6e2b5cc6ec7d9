#![doc = include_str!("../README.md")]
//!
//! ## Crates
//!
//! * [`robot`]: URDF arms, forward kinematics, collision shapes and the counted world over time.

pub use dynaplan_robot as robot;
