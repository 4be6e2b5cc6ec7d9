//! Rigid obstacles of any shape: boxes, spheres, capsules, cylinders and meshes, static at a
//! pose or following a pose trajectory given by keyframes.
//!
//! A [`MovingShape`] is at keyframe `i`'s pose at its step `sᵢ` (integer steps, strictly
//! increasing), holds its first pose before the first keyframe and its last after the last, and
//! between two keyframes moves its position linearly and its rotation by spherical linear
//! interpolation (slerp), both at a constant rate. Because keyframes sit on steps, the motion
//! during one step interval `[t, t + 1]` is itself a straight line and a slerp between the poses
//! at `t` and `t + 1`, exactly what the continuous-time model certifies: no point of the shape
//! moves farther than `|Δp| + θ · r` in the interval (`θ` the angle turned, `r` the farthest
//! point of the shape from its frame's origin).

use nalgebra::{Isometry3, Translation3};

use crate::error::{Result, RobotError};
use crate::geometry::ShapeGeometry;
use crate::limits::{MAX_STEPS, within_extent};

/// A pose a [`MovingShape`] passes through at a step.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseKeyframe {
    /// The step at which the shape is at `pose`.
    pub step: usize,
    /// The pose of the shape's frame in the world.
    pub pose: Isometry3<f64>,
}

/// A rigid obstacle of any shape following a pose trajectory over time steps.
#[derive(Debug, Clone)]
pub struct MovingShape {
    /// A name for reports and drawings.
    pub name: String,
    /// The shape, in its own frame (a mesh as loaded by [`ShapeGeometry::load_mesh`]).
    pub geometry: ShapeGeometry,
    /// The poses it passes through, by strictly increasing step (at least one).
    pub keyframes: Vec<PoseKeyframe>,
}

impl MovingShape {
    /// A shape standing still at `pose`.
    pub fn fixed(name: impl Into<String>, geometry: ShapeGeometry, pose: Isometry3<f64>) -> Self {
        MovingShape {
            name: name.into(),
            geometry,
            keyframes: vec![PoseKeyframe { step: 0, pose }],
        }
    }

    /// A shape moving through `keyframes` (`(step, pose)` pairs).
    pub fn through(
        name: impl Into<String>,
        geometry: ShapeGeometry,
        keyframes: impl IntoIterator<Item = (usize, Isometry3<f64>)>,
    ) -> Self {
        MovingShape {
            name: name.into(),
            geometry,
            keyframes: keyframes
                .into_iter()
                .map(|(step, pose)| PoseKeyframe { step, pose })
                .collect(),
        }
    }

    /// The pose at the (fractional) time `time` in steps.
    pub fn pose_at(&self, time: f64) -> Isometry3<f64> {
        let k = &self.keyframes;
        let Some(first) = k.first() else {
            return Isometry3::identity();
        };
        if time <= first.step as f64 {
            return first.pose;
        }
        let next = k.partition_point(|f| (f.step as f64) <= time);
        if next >= k.len() {
            return k[k.len() - 1].pose;
        }
        let (a, b) = (&k[next - 1], &k[next]);
        let u = (time - a.step as f64) / (b.step - a.step) as f64;
        let p = a
            .pose
            .translation
            .vector
            .lerp(&b.pose.translation.vector, u);
        let r = a
            .pose
            .rotation
            .try_slerp(&b.pose.rotation, u, 1e-9)
            .unwrap_or(a.pose.rotation);
        Isometry3::from_parts(Translation3::from(p), r)
    }

    /// The step after which the shape no longer moves (its last keyframe's).
    pub fn last_step(&self) -> usize {
        self.keyframes.last().map_or(0, |k| k.step)
    }

    /// Whether the shape ever moves.
    pub fn moves(&self) -> bool {
        self.keyframes.windows(2).any(|w| w[0].pose != w[1].pose)
    }

    /// Checks the keyframes: at least one, strictly increasing steps within the step limit,
    /// finite poses within the extent limit, and no half turn between two keyframes (where
    /// slerp has no unique path).
    pub(crate) fn validate(&self, context: &str) -> Result<()> {
        let err = |reason: String| RobotError::spec(context.to_string(), reason);
        if self.keyframes.is_empty() {
            return Err(err("has no keyframe".into()));
        }
        for (i, k) in self.keyframes.iter().enumerate() {
            let finite = k.pose.translation.vector.iter().all(|v| v.is_finite())
                && k.pose.rotation.coords.iter().all(|v| v.is_finite());
            if !finite {
                return Err(err(format!("keyframe {i}: the pose is not finite")));
            }
            if !k.pose.translation.vector.iter().all(|v| within_extent(*v)) {
                return Err(err(format!(
                    "keyframe {i}: the position lies beyond the limit of {} m",
                    crate::limits::MAX_EXTENT
                )));
            }
            if k.step >= MAX_STEPS {
                return Err(err(format!(
                    "keyframe {i}: step {} is beyond the limit of {MAX_STEPS} steps",
                    k.step
                )));
            }
        }
        for (i, w) in self.keyframes.windows(2).enumerate() {
            if w[1].step <= w[0].step {
                return Err(err(format!(
                    "keyframe {}: step {} does not follow step {}",
                    i + 1,
                    w[1].step,
                    w[0].step
                )));
            }
            if w[0].pose.rotation.angle_to(&w[1].pose.rotation) > std::f64::consts::PI - 1e-6 {
                return Err(err(format!(
                    "keyframes {i} and {}: a half turn has no unique interpolation; add a \
                     keyframe between them",
                    i + 1
                )));
            }
        }
        Ok(())
    }
}
