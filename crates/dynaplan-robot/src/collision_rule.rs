//! How a preset's worlds decide contact: the geometry its arms must carry, the distance under
//! which two shapes count as touching, and whether pairs of shapes that never move are tested.
//!
//! The GNN-TE authors collide with pybullet: convex hulls of the iiwa's meshes, "any contact
//! point" after `performCollisionDetection`. That test reports pairs a few millimetres apart
//! (always under 4 mm, often under 6 mm, rarely beyond) and never pairs two static bodies (an
//! arm's fixed base link and a cuboid, or two bases). The paper's iiwa presets ask for the same
//! ([`CollisionRule::pybullet`]); docs/environments.md gives the measurements.

use serde::{Deserialize, Serialize};

use crate::arm::Arm;
use crate::error::{Result, RobotError};
use crate::geometry::ShapeGeometry;
use crate::world::WorldBuilder;

/// The collision geometry a preset's arms must carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RequiredGeometry {
    /// Whatever the URDF gives.
    #[default]
    Any,
    /// Every collision shape a mesh, collided as its convex hull (pybullet's reading of URDF
    /// meshes).
    ConvexHulls,
    /// Spheres, capsules, cylinders and boxes only (fitted primitives: the fast variants).
    Primitives,
}

impl RequiredGeometry {
    /// Whether `shape` is of this geometry.
    fn admits(self, shape: &ShapeGeometry) -> bool {
        match self {
            RequiredGeometry::Any => true,
            RequiredGeometry::ConvexHulls => shape.kind_name() == "convex-hull",
            RequiredGeometry::Primitives => !matches!(shape, ShapeGeometry::Mesh { .. }),
        }
    }

    /// The name a preset writes.
    pub fn name(self) -> &'static str {
        match self {
            RequiredGeometry::Any => "any",
            RequiredGeometry::ConvexHulls => "convex-hulls",
            RequiredGeometry::Primitives => "primitives",
        }
    }
}

/// How the worlds of a preset decide contact (`[collision]` in a preset file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionRule {
    /// The geometry every arm of the preset must carry; an arm without it is refused by name.
    pub geometry: RequiredGeometry,
    /// Distance (metres) under which two shapes count as touching, in generation and in every
    /// world built from the preset (0: contact only).
    pub contact_distance: f64,
    /// Whether the pairs of shapes that never move go untested
    /// ([`WorldBuilder::ignore_static_pairs`]).
    pub ignore_static_pairs: bool,
}

impl Default for CollisionRule {
    fn default() -> Self {
        CollisionRule {
            geometry: RequiredGeometry::Any,
            contact_distance: 0.0,
            ignore_static_pairs: false,
        }
    }
}

impl CollisionRule {
    /// pybullet's contact test as the authors' code uses it on convex hulls: touching within
    /// [`PYBULLET_CONTACT_DISTANCE`], static pairs untested.
    pub fn pybullet() -> CollisionRule {
        CollisionRule {
            geometry: RequiredGeometry::ConvexHulls,
            contact_distance: PYBULLET_CONTACT_DISTANCE,
            ignore_static_pairs: true,
        }
    }

    /// An error unless the rule's numbers make sense (`ctx` names the preset).
    pub fn validate(&self, ctx: &str) -> Result<()> {
        if !(self.contact_distance.is_finite() && self.contact_distance >= 0.0) {
            return Err(RobotError::spec(
                ctx.to_string(),
                format!(
                    "collision.contact_distance {} must be a non-negative number of metres",
                    self.contact_distance
                ),
            ));
        }
        Ok(())
    }

    /// An error naming the first link of `arm` whose shape is not of the required geometry
    /// (`ctx` names the preset and the arm's role in it).
    pub fn check_arm(&self, arm: &Arm, ctx: &str) -> Result<()> {
        let names = arm.chain().link_names();
        for (link, shapes) in arm.link_shapes().iter().enumerate() {
            if let Some(s) = shapes.iter().find(|s| !self.geometry.admits(&s.geometry)) {
                let file = arm
                    .source()
                    .map(|p| format!(" ({})", p.display()))
                    .unwrap_or_default();
                return Err(RobotError::spec(
                    ctx.to_string(),
                    format!(
                        "the preset asks for {} collision geometry, but arm `{}`{file} link `{}` \
                         has a {}",
                        self.geometry.name(),
                        arm.name(),
                        names.get(link).map(String::as_str).unwrap_or("?"),
                        s.geometry.kind_name()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `builder` deciding contact by this rule (on top of any clearance it keeps).
    pub fn apply(&self, builder: WorldBuilder, clearance: f64) -> WorldBuilder {
        builder
            .clearance(clearance + self.contact_distance)
            .ignore_static_pairs(self.ignore_static_pairs)
    }
}

/// The distance under which the kuka presets count two shapes as touching, as pybullet's
/// contact test between convex hulls does (metres). `python3 benches/pybullet_check.py --pairs
/// 4000` (kuka7's arm–arm placements): every pair under 4 mm apart is reported in contact,
/// about two in three between 4 and 6 mm, a few between 6 and 10 mm, none beyond; hulls with
/// contact under 4 mm agree with pybullet's test on 99.70% of the placements, under 5 mm on
/// 99.85% (a difference the problem statistics do not resolve: docs/environments.md).
pub const PYBULLET_CONTACT_DISTANCE: f64 = 0.004;
