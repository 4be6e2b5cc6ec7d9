//! # dynaplan-robot
//!
//! Robot arms from URDF, forward kinematics, link collision shapes, and a *counted* collision
//! world over discrete time — the ground every dynaplan planner stands on.
//!
//! ## The model
//!
//! * An [`Arm`] is a robot loaded from URDF ([`load_arm`]) as the whole [`KinematicChain`] tree
//!   below its root (or one chain of it): revolute, continuous, prismatic and fixed joints, every
//!   link colliding, branches such as both fingers of a gripper moving with their parents. The
//!   planning joints are the movable joints less frozen ones (this is how Kuka-4DoF and
//!   Kuka-5DoF are made from the 7-DoF iiwa) and mimic joints, or a chosen subset. Limits are
//!   exactly the URDF's (only infinite ones become a half turn) and a configuration outside them
//!   is an error wherever one enters; velocity limits are loaded. Each link carries the
//!   [`LinkShape`]s of its `<collision>` elements: spheres, capsules, cylinders, boxes and meshes
//!   (convex hulls by default, as pybullet does, or exact triangle meshes).
//! * [`ik`] solves inverse kinematics for the position of any link of a chain: a converging
//!   damped least-squares solver inside the joint limits ([`inverse_kinematics`] reports an
//!   unreachable target as [`RobotError::Unreachable`]) and pybullet's own fixed-damping solver,
//!   reproduced exactly, with which the GNN-TE authors drew their iiwa problems.
//! * A [`World`] places the ego arm at a base pose among obstacle arms that follow joint
//!   trajectories over integer time steps (holding their last pose after the end), static
//!   [`Cuboid`]s, and rigid [`MovingShape`]s of any kind (boxes, spheres, capsules, cylinders,
//!   meshes) static or on pose keyframes. Obstacle shapes are placed once per time step when the
//!   world is built. Self-collision is off by default (as in the paper); an SRDF allow list or
//!   MoveIt's automatic one ([`AllowedCollisions`]) turns it on.
//! * The core query is [`World::is_free`]: is the ego at `q` free of collision at step `t`?
//!   Motions ([`World::check_motion`], [`World::check_wait`]) check one interpolated pose per
//!   step. **Every** configuration-time query counts one collision check and every motion one
//!   edge check, in atomic [`CheckCounters`] that stay exact when planners share a world across
//!   threads; [`World::fork`] gives the same geometry fresh counters. [`World::free_steps`] and
//!   [`World::free_waiting`] ask one configuration at many steps at once (the ego placed once),
//!   with the same answers and counts.
//!
//! ## Example
//!
//! Load the planar arm, put a second one beside it that leans towards it over 20 steps, and
//! ask when the upright ego is free:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_robot::nalgebra::Isometry3;
//! use dynaplan_robot::cspace::straight_line;
//! use dynaplan_robot::{ObstacleArm, UrdfOptions, WorldBuilder, load_arm};
//! use dynaplan_scenario::fixtures::fixture; // the shipped robots
//!
//! let urdf = fixture("robots/planar_2dof/planar_2dof.urdf");
//! let arm = Arc::new(load_arm(urdf, &UrdfOptions::default())?);
//! let world = WorldBuilder::new(arm.clone())
//!     .obstacle(ObstacleArm {
//!         arm,
//!         base: Isometry3::translation(0.0, 1.0, 0.0),
//!         trajectory: straight_line(&[0.0, 0.0], &[1.0, 0.0], 20), // joint 1: 0 → 1 rad
//!     })
//!     .horizon(20)
//!     .build()?;
//! let free: Vec<bool> = (0..20)
//!     .map(|t| world.is_free(&[0.0, 0.0], t))
//!     .collect::<Result<_, _>>()?;
//! assert!(free[0] && !free[19]); // free while the obstacle stands, hit once it leans in
//! assert_eq!(world.counts().collision_checks, 20);
//! # Ok::<(), dynaplan_robot::RobotError>(())
//! ```
//!
//! ## Speed
//!
//! Capsules, balls and boxes — the shapes of the shipped arms and the static obstacles — are
//! tested by specialised closed-form routines (`geometry/primitives.rs`); cylinders and meshes are
//! first filtered by a bounding capsule (and an inner capsule that proves contact), then handed to
//! parry3d, which is also the reference the specialised routines are property-tested against.
//! Convex hulls answer GJK's support queries by hill climbing over their vertex graph
//! ([`geometry::hull::ClimbingHull`]: parry's vertex, found in a few dozen dot products), and a
//! batched check or a motion tries each pair GJK would decide first along the axis that
//! separated it at the step or pose before. Configurations are `f64`; the collision model works
//! in `f32`.
//!
//! ## What is not here
//!
//! Environment presets, scene files, problem generation and the shipped robot descriptions are
//! `dynaplan-scenario`'s: this crate knows robots, geometry and worlds, and nothing of where a
//! particular world comes from.

pub mod arm;
pub mod chain;
pub mod collision_rule;
pub mod cspace;
pub mod error;
pub mod geometry;
pub mod goal_test;
pub mod ik;
pub mod limits;
pub mod motion_bound;
pub mod self_collision;
pub mod urdf;
pub mod world;

/// The linear algebra of poses and configurations, at the version this crate uses.
pub use nalgebra;

pub use arm::Arm;
pub use chain::{Dof, JointType, KinematicChain};
pub use collision_rule::{CollisionRule, PYBULLET_CONTACT_DISTANCE, RequiredGeometry};
pub use error::{Result, RobotError};
pub use geometry::{LinkShape, MeshMode, ShapeGeometry};
pub use goal_test::GoalTest;
pub use ik::{IkConfig, IkMethod, IkSolution, inverse_kinematics, solve_position};
pub use self_collision::{AllowListConfig, AllowedCollisions, DisableReason};
pub use urdf::{PackageMap, UrdfOptions, load_arm, load_arm_from_str};
pub use world::{
    CheckCounters, CheckCounts, Contact, Cuboid, MotionCheck, MovingShape, ObstacleArm, ObstacleId,
    PoseKeyframe, Progress, TimeModel, Touched, World, WorldBuilder, describe_contacts,
};
