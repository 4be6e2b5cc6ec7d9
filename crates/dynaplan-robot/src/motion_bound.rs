//! How far any point of each link can move when the configuration moves: the bound the
//! continuous-time collision model's conservative advancement rests on.
//!
//! A revolute joint turned by `δ` moves a point at distance `ρ` from its axis along an arc of
//! length `ρ·|δ|`; a prismatic joint moved by `δ` moves it by `|δ|`. For link `j` and joint `i`
//! before it, `ρ` is at most the length of the chain from joint `i`'s frame origin to link
//! `j`'s frame along the tree (the joint origins' translations, plus the travel of prismatic
//! joints between)
//! plus the reach of link `j`'s shapes from its frame. So along a straight joint-space motion
//! `q(s) = qa + s·(qb − qa)`, `s ∈ [0, 1]`, every point of link `j` moves at most
//! `Σ_d C[j][d] · |qb_d − qa_d|`, with `C[j][d]` the sum of those levers over the joints driven by
//! degree of freedom `d` (times `|multiplier|` for mimic joints). Computed once per arm.

use crate::chain::{JointMotion, JointValue, KinematicChain};
use crate::geometry::{LinkShape, ShapeGeometry};

/// Per-link, per-degree-of-freedom bounds on point motion (metres per unit of joint motion).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionBounds {
    dof: usize,
    /// `coef[j * dof + d]`.
    coef: Vec<f64>,
}

/// Farthest any point of `shape` lies from its link's frame origin.
pub(crate) fn reach(shape: &LinkShape) -> f64 {
    let o = shape.origin.translation.vector;
    match &shape.geometry {
        ShapeGeometry::Sphere { radius } => o.norm() + radius,
        ShapeGeometry::Capsule {
            radius,
            half_length,
        } => o.norm() + half_length + radius,
        ShapeGeometry::Cylinder {
            radius,
            half_length,
        } => o.norm() + radius.hypot(*half_length),
        ShapeGeometry::Box { half_extents } => o.norm() + half_extents.norm(),
        ShapeGeometry::Mesh {
            bounding_center,
            bounding_radius,
            ..
        } => {
            (shape.origin * nalgebra::Point3::from(*bounding_center))
                .coords
                .norm()
                .max(0.0)
                + bounding_radius
        }
    }
}

impl MotionBounds {
    /// The bounds of a chain whose link `j` carries the shapes `link_shapes[j]`.
    pub fn new(chain: &KinematicChain, link_shapes: &[Vec<LinkShape>]) -> MotionBounds {
        let dof = chain.dof();
        let links = chain.link_count();
        let joints = chain.joints();
        let extent: Vec<f64> = (0..links)
            .map(|j| {
                link_shapes
                    .get(j)
                    .map_or(0.0, |s| s.iter().map(reach).fold(0.0, f64::max))
            })
            .collect();
        // how far joint k's child frame can sit from its parent frame
        let hop: Vec<f64> = joints
            .iter()
            .map(|jt| {
                let t = jt.origin.translation.vector.norm();
                match jt.motion {
                    JointMotion::Prismatic { .. } => t + jt.limits.0.abs().max(jt.limits.1.abs()),
                    _ => t,
                }
            })
            .collect();
        let mut coef = vec![0.0; links * dof];
        for (i, joint) in joints.iter().enumerate() {
            let (d, factor) = match joint.value {
                JointValue::Dof(d) => (d, 1.0),
                JointValue::Mimic {
                    dof, multiplier, ..
                } => (dof, multiplier.abs()),
                JointValue::None | JointValue::Constant(_) => continue,
            };
            // joint i moves its child, link i + 1, and the links below it; the lever reaches
            // from the joint's frame down the path to link j
            for j in i + 1..links {
                if !chain.is_below(j, i + 1) {
                    continue;
                }
                let chain_length: f64 = chain
                    .joints_above(j)
                    .take_while(|&k| k != i)
                    .map(|k| hop[k])
                    .sum();
                let lever = match joint.motion {
                    JointMotion::Revolute { .. } => chain_length + extent[j],
                    JointMotion::Prismatic { .. } => 1.0,
                    JointMotion::Fixed => 0.0,
                };
                coef[j * dof + d] += factor * lever;
            }
        }
        MotionBounds { dof, coef }
    }

    /// The farthest any point of link `link` moves along the straight motion whose joint
    /// displacements (absolute values) are `dq`.
    #[inline]
    pub fn link_motion(&self, link: usize, dq: &[f64]) -> f64 {
        self.coef[link * self.dof..(link + 1) * self.dof]
            .iter()
            .zip(dq)
            .map(|(c, d)| c * d)
            .sum()
    }

    /// The farthest any point of any link moves along that motion.
    pub fn arm_motion(&self, dq: &[f64]) -> f64 {
        let links = self.coef.len() / self.dof.max(1);
        (0..links)
            .map(|j| self.link_motion(j, dq))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::urdf::{UrdfOptions, load_arm};

    #[test]
    fn the_bound_holds_on_random_motions() {
        use rand::rngs::ChaCha8Rng;
        use rand::{RngExt, SeedableRng};
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../dynaplan-scenario/fixtures/robots/kuka_iiwa/model_capsules.urdf");
        let arm = load_arm(path, &UrdfOptions::default()).unwrap();
        let bounds = MotionBounds::new(arm.chain(), arm.link_shapes());
        let base = nalgebra::Isometry3::identity();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let qa: Vec<f64> = (0..7).map(|_| rng.random_range(-2.0..2.0)).collect();
            let qb: Vec<f64> = qa.iter().map(|v| v + rng.random_range(-0.3..0.3)).collect();
            let dq: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| (a - b).abs()).collect();
            let frame = crate::geometry::placed::Frame::from_isometry(&base);
            let a = arm.placed_shapes(&qa, &frame);
            let b = arm.placed_shapes(&qb, &frame);
            for ((link, sa), (_, sb)) in a.iter().zip(&b) {
                // the capsules' segment ends are points of the link's shapes
                let (Some(ra), Some(rb)) = (sa.outer(), sb.outer()) else {
                    continue;
                };
                for (pa, pb) in [(ra.a, rb.a), (ra.b, rb.b)] {
                    let moved = (pa - pb).norm() as f64;
                    assert!(
                        moved <= bounds.link_motion(*link, &dq) + 1e-5,
                        "link {link}"
                    );
                }
            }
        }
        // the base link never moves; the last link moves most
        let dq = [0.1; 7];
        assert_eq!(bounds.link_motion(0, &dq), 0.0);
        assert!(bounds.link_motion(7, &dq) >= bounds.link_motion(3, &dq));
        assert_eq!(bounds.arm_motion(&dq), bounds.link_motion(7, &dq));
    }
}
