//! Plain-data descriptions (TOML or JSON) of what a [`WorldSpec`](crate::WorldSpec) holds
//! besides arms and cuboids: rigid obstacles of any shape, static or on pose keyframes, and the
//! self-collision allow list.
//!
//! ```toml
//! [[world.shapes]]
//! name = "crossing box"
//! geometry = { kind = "box", size = [0.2, 0.2, 0.2] }
//! keyframes = [
//!     { step = 0, pose = { xyz = [0.6, -0.8, 0.4] } },
//!     { step = 30, pose = { xyz = [0.6, 0.8, 0.4], rpy = [0, 0, 1.2] } },
//! ]
//!
//! [[world.shapes]]
//! name = "fixture"
//! geometry = { kind = "mesh", file = "meshes/fixture.stl", scale = [0.001, 0.001, 0.001] }
//! pose = { xyz = [-0.5, 0.0, 0.0] }
//!
//! [world.allowed_collisions]
//! srdf = "panda.srdf"
//! ```

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::pose::PoseSpec;
use dynaplan_robot::Arm;
use dynaplan_robot::geometry::{MeshMode, ShapeGeometry};
use dynaplan_robot::limits::MAX_EXTENT;
use dynaplan_robot::self_collision::{AllowListConfig, AllowedCollisions, DisableReason};
use dynaplan_robot::world::MovingShape;
use dynaplan_robot::{Result, RobotError};

/// The geometry of a rigid obstacle (capsules and cylinders along their frame's z axis).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum GeometrySpec {
    /// A box of full size `size` (metres).
    Box {
        /// Edge lengths along x, y, z.
        size: [f64; 3],
    },
    /// A ball.
    Sphere {
        /// Radius (metres).
        radius: f64,
    },
    /// A capsule: a segment of `length` swept by a ball of `radius`.
    Capsule {
        /// Radius (metres).
        radius: f64,
        /// Length of the core segment (metres).
        length: f64,
    },
    /// A cylinder.
    Cylinder {
        /// Radius (metres).
        radius: f64,
        /// Length (metres).
        length: f64,
    },
    /// A mesh file (STL, OBJ, COLLADA), relative to the file holding the spec.
    Mesh {
        /// The mesh file.
        file: PathBuf,
        /// Scale of its vertices per axis.
        #[serde(default = "unit_scale")]
        scale: [f64; 3],
        /// Convex hull (default) or exact triangle mesh.
        #[serde(default)]
        mode: MeshMode,
    },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl GeometrySpec {
    /// The collision geometry (a mesh is loaded).
    pub fn geometry(&self) -> Result<ShapeGeometry> {
        let bad = |reason: String| RobotError::spec("shape geometry", reason);
        let size = |what: &str, v: f64, zero_ok: bool| -> Result<f64> {
            if !(v.is_finite() && (v > 0.0 || zero_ok && v == 0.0) && v <= MAX_EXTENT) {
                Err(bad(format!(
                    "{what} {v} must be a positive number of at most {MAX_EXTENT} m"
                )))
            } else {
                Ok(v)
            }
        };
        Ok(match self {
            GeometrySpec::Box { size: s } => ShapeGeometry::Box {
                half_extents: Vector3::new(
                    0.5 * size("box size x", s[0], false)?,
                    0.5 * size("box size y", s[1], false)?,
                    0.5 * size("box size z", s[2], false)?,
                ),
            },
            GeometrySpec::Sphere { radius } => ShapeGeometry::Sphere {
                radius: size("sphere radius", *radius, false)?,
            },
            GeometrySpec::Capsule { radius, length } => ShapeGeometry::Capsule {
                radius: size("capsule radius", *radius, false)?,
                half_length: 0.5 * size("capsule length", *length, true)?,
            },
            GeometrySpec::Cylinder { radius, length } => ShapeGeometry::Cylinder {
                radius: size("cylinder radius", *radius, false)?,
                half_length: 0.5 * size("cylinder length", *length, false)?,
            },
            GeometrySpec::Mesh { file, scale, mode } => {
                ShapeGeometry::load_mesh(file, *scale, *mode)?
            }
        })
    }
}

/// A pose a shape passes through at a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyframeSpec {
    /// The step.
    pub step: usize,
    /// The pose at that step.
    pub pose: PoseSpec,
}

/// A rigid obstacle: at one `pose` (static) or through `keyframes` (moving).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSpec {
    /// A name for reports and drawings.
    pub name: String,
    /// Its geometry.
    pub geometry: GeometrySpec,
    /// Where it stands, for a static shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<PoseSpec>,
    /// The poses it moves through (linear position, slerp rotation between them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keyframes: Vec<KeyframeSpec>,
    /// A distance (metres) the ego must keep from this shape on top of the world's clearance.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub clearance: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl ShapeSpec {
    /// The obstacle this spec describes.
    pub fn build(&self) -> Result<MovingShape> {
        let ctx = |e: RobotError| RobotError::spec(format!("shape `{}`", self.name), e.to_string());
        let geometry = self.geometry.geometry().map_err(ctx)?;
        match (&self.pose, self.keyframes.is_empty()) {
            (Some(pose), true) => Ok(MovingShape::fixed(
                self.name.clone(),
                geometry,
                pose.to_isometry().map_err(ctx)?,
            )),
            (None, false) => {
                let frames = self
                    .keyframes
                    .iter()
                    .map(|k| Ok((k.step, k.pose.to_isometry()?)))
                    .collect::<Result<Vec<_>>>()
                    .map_err(ctx)?;
                Ok(MovingShape::through(self.name.clone(), geometry, frames))
            }
            _ => Err(RobotError::spec(
                format!("shape `{}`", self.name),
                "give either `pose` (static) or `keyframes` (moving), not both or neither",
            )),
        }
    }

    /// Makes a relative mesh path relative to `dir`.
    pub fn rebase(&mut self, dir: &Path) {
        if let GeometrySpec::Mesh { file, .. } = &mut self.geometry
            && file.is_relative()
        {
            *file = dir.join(&*file);
        }
    }
}

/// How [`AllowedCollisions::generate`] is asked for in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    /// Random configurations sampled.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Their seed.
    #[serde(default)]
    pub seed: u64,
}

fn default_samples() -> usize {
    AllowListConfig::default().samples
}

/// The self-collision allow list of a world: the pairs of an SRDF file, of the automatic list,
/// and pairs given here, together (adjacent links and links touching at the default
/// configuration when none of them is given).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedCollisionsSpec {
    /// An SRDF file whose `<disable_collisions>` are allowed, relative to the file holding the
    /// spec.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub srdf: Option<PathBuf>,
    /// The automatic list (adjacent, default, always and never-colliding pairs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generate: Option<GenerateSpec>,
    /// More link pairs allowed to touch.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<[String; 2]>,
}

impl AllowedCollisionsSpec {
    /// The list for `arm`.
    pub fn build(&self, arm: &Arm) -> Result<AllowedCollisions> {
        if self.srdf.is_none() && self.generate.is_none() && self.pairs.is_empty() {
            return Ok(AllowedCollisions::adjacent_and_default(arm));
        }
        let mut list = match &self.srdf {
            Some(path) => AllowedCollisions::load_srdf(path)?,
            None => AllowedCollisions::new(),
        };
        if let Some(g) = &self.generate {
            let config = AllowListConfig {
                samples: g.samples,
                seed: g.seed,
                ..Default::default()
            };
            for (a, b, reason) in AllowedCollisions::generate(arm, &config).iter() {
                list.allow(a, b, reason);
            }
        }
        for [a, b] in &self.pairs {
            list.allow(a, b, DisableReason::User);
        }
        list.check_links(arm)?;
        Ok(list)
    }

    /// Makes a relative SRDF path relative to `dir`.
    pub fn rebase(&mut self, dir: &Path) {
        if let Some(p) = &mut self.srdf
            && p.is_relative()
        {
            *p = dir.join(&*p);
        }
    }
}
