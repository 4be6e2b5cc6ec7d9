//! Collision shapes compiled for the hot path (`f32`, link frame) and placed in the world.
//!
//! A [`LocalShape`] is a link shape prepared once per arm: capsules and balls become a
//! [`Round`], boxes an [`Obb`], and everything else (cylinders, meshes) an exact parry shape
//! together with a *bounding* round shape that contains it and, where one exists, an *inner*
//! round shape contained in it. Placing a local shape with a link [`Frame`] gives a
//! [`PlacedShape`] in world coordinates with its bounding box.

use std::borrow::Borrow;
use std::sync::Arc;

use nalgebra::{Isometry3, Vector3};
use parry3d::math::{Matrix, Pose, Rotation, Vector};
use parry3d::shape::SharedShape;

use super::hull::{ClimbingHull, fitted_capsules};
use super::primitives::{Aabb, M3, Obb, Round, V3};
use super::shape::{LinkShape, ShapeGeometry};

/// A rigid frame in the collision model's precision: `x ↦ rot · x + pos`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Rotation matrix.
    pub rot: M3,
    /// Translation.
    pub pos: V3,
}

impl Frame {
    /// The identity frame.
    pub const IDENTITY: Frame = Frame {
        rot: M3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: V3::new(0.0, 0.0, 0.0),
    };

    /// Converts an `f64` isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Frame {
        let rot: M3 = iso.rotation.to_rotation_matrix().into_inner().cast::<f32>();
        Frame {
            rot,
            pos: iso.translation.vector.cast::<f32>(),
        }
    }

    /// Maps a point from this frame to its parent.
    #[inline]
    pub fn point(&self, p: &V3) -> V3 {
        self.rot * p + self.pos
    }

    /// Composition `self ∘ other`.
    #[inline]
    pub fn then(&self, other: &Frame) -> Frame {
        Frame {
            rot: self.rot * other.rot,
            pos: self.rot * other.pos + self.pos,
        }
    }

    /// The same frame as a parry pose.
    pub fn to_pose(self) -> Pose {
        let c = |i: usize| Vector::new(self.rot[(0, i)], self.rot[(1, i)], self.rot[(2, i)]);
        let rotation = Rotation::from_mat3(&Matrix::from_cols(c(0), c(1), c(2))).normalize();
        Pose::from_parts(to_parry(&self.pos), rotation)
    }
}

/// Converts a vector to parry's math type.
#[inline]
pub fn to_parry(v: &V3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// The link-frame part of an exact shape: the parry shape, its pose in the link, and a round
/// shape contained in it (in the link frame), if one is useful.
pub struct ExactShape {
    /// The parry shape.
    pub shape: SharedShape,
    /// Pose of the parry shape in the link frame.
    pub local: Frame,
    /// A round shape contained in the exact shape, in the link frame.
    pub inner: Option<Round>,
    /// A box containing the exact shape (parry's local AABB), in the link frame: with the
    /// bounding round shape, what closed-form distance bounds use.
    pub outer_box: Obb,
    /// A convex hull's vertices in climbing form, for GJK's support queries (`None` for other
    /// shapes and small hulls).
    pub climbing: Option<ClimbingHull>,
}

impl ExactShape {
    /// `shape` at `local` in the link frame, with `inner` inside it.
    fn new(shape: SharedShape, local: Frame, inner: Option<Round>) -> ExactShape {
        let b = shape.compute_local_aabb();
        let (c, h) = ((b.mins + b.maxs) * 0.5, (b.maxs - b.mins) * 0.5);
        // grown by a relative 1e-6 (and 1 µm) against rounding, so that it contains the shape
        let half = V3::new(h.x, h.y, h.z) * (1.0 + 1e-6) + V3::repeat(1e-6);
        let outer_box = Obb {
            center: local.point(&V3::new(c.x, c.y, c.z)),
            rot: local.rot,
            half,
        };
        let climbing = shape.as_convex_polyhedron().and_then(ClimbingHull::new);
        ExactShape {
            shape,
            local,
            inner,
            outer_box,
            climbing,
        }
    }
}

/// An exact parry shape placed in the world with its bounding round shape.
///
/// Only the bounding shape is placed eagerly: the inner shape and the parry pose are computed
/// when a pair is not settled by the bounding shapes (most pairs are).
#[derive(Clone)]
pub struct Exact<S> {
    /// Frame of the link the shape is attached to.
    pub link: Frame,
    /// The link-frame part (`&ExactShape` or `Arc<ExactShape>`).
    pub part: S,
    /// A round shape containing the exact shape, in the world.
    pub outer: Round,
}

impl<S: Borrow<ExactShape>> Exact<S> {
    /// The box containing the exact shape, in the world.
    #[inline]
    pub fn outer_box(&self) -> Obb {
        let b = &self.part.borrow().outer_box;
        Obb {
            center: self.link.point(&b.center),
            rot: self.link.rot * b.rot,
            half: b.half,
        }
    }

    /// Pose of the parry shape in the world.
    #[inline]
    pub fn pose(&self) -> Frame {
        self.link.then(&self.part.borrow().local)
    }

    /// The parry shape.
    #[inline]
    pub fn shape(&self) -> &SharedShape {
        &self.part.borrow().shape
    }

    /// The inner round shape in the world.
    #[inline]
    pub fn inner(&self) -> Option<Round> {
        self.part
            .borrow()
            .inner
            .map(|r| place_round(&self.link, &r))
    }
}

/// The kinds of shape the narrow phase distinguishes.
#[derive(Clone)]
pub enum ShapeKind<S> {
    /// A capsule or ball.
    Round(Round),
    /// An oriented box.
    Box(Obb),
    /// Anything else, tested through parry.
    Exact(Exact<S>),
}

/// A shape placed in the world, with its bounding box.
#[derive(Clone)]
pub struct PlacedShape<S> {
    /// Bounding box in world coordinates.
    pub aabb: Aabb,
    /// The shape.
    pub kind: ShapeKind<S>,
}

impl<S: Borrow<ExactShape>> PlacedShape<S> {
    /// A round shape that contains this one, if any (boxes have none).
    #[inline]
    pub fn outer(&self) -> Option<&Round> {
        match &self.kind {
            ShapeKind::Round(r) => Some(r),
            ShapeKind::Box(_) => None,
            ShapeKind::Exact(e) => Some(&e.outer),
        }
    }

    /// A round shape contained in this one, if any.
    #[inline]
    pub fn inner(&self) -> Option<Round> {
        match &self.kind {
            ShapeKind::Round(r) => Some(*r),
            ShapeKind::Box(_) => None,
            ShapeKind::Exact(e) => e.inner(),
        }
    }
}

/// A compiled link shape (link frame, `f32`).
#[derive(Clone)]
enum LocalKind {
    Round(Round),
    Box(Obb),
    Exact { part: Arc<ExactShape>, outer: Round },
}

/// A link shape compiled for fast placement (link frame, `f32`).
#[derive(Clone)]
pub struct LocalShape {
    kind: LocalKind,
}

fn round_along_z(frame: &Frame, half: f32, r: f32) -> Round {
    Round {
        a: frame.point(&V3::new(0.0, 0.0, -half)),
        b: frame.point(&V3::new(0.0, 0.0, half)),
        r,
    }
}

/// The volume of a round shape (to pick the tighter of two containers).
fn volume(r: &Round) -> f32 {
    let rr = r.r * r.r;
    std::f32::consts::PI * rr * ((r.b - r.a).norm() + 4.0 / 3.0 * r.r)
}

#[inline]
fn place_round(link: &Frame, r: &Round) -> Round {
    Round {
        a: link.point(&r.a),
        b: link.point(&r.b),
        r: r.r,
    }
}

impl LocalShape {
    /// Compiles a link shape. Sizes were validated when the shape was loaded.
    pub fn compile(shape: &LinkShape) -> LocalShape {
        let frame = Frame::from_isometry(&shape.origin);
        let kind = match &shape.geometry {
            ShapeGeometry::Sphere { radius } => LocalKind::Round(Round {
                a: frame.pos,
                b: frame.pos,
                r: *radius as f32,
            }),
            ShapeGeometry::Capsule {
                radius,
                half_length,
            } => LocalKind::Round(round_along_z(&frame, *half_length as f32, *radius as f32)),
            ShapeGeometry::Box { half_extents } => LocalKind::Box(Obb {
                center: frame.pos,
                rot: frame.rot,
                half: half_extents.cast::<f32>(),
            }),
            ShapeGeometry::Cylinder {
                radius,
                half_length,
            } => {
                let (r, h) = (*radius as f32, *half_length as f32);
                // parry's cylinder lies along y; URDF's along z: rotate y onto z.
                let y_to_z = Frame {
                    rot: M3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
                    pos: V3::zeros(),
                };
                let inner = if h > r {
                    round_along_z(&frame, h - r, r)
                } else {
                    Round {
                        a: frame.pos,
                        b: frame.pos,
                        r: h,
                    }
                };
                LocalKind::Exact {
                    part: Arc::new(ExactShape::new(
                        SharedShape::cylinder(h, r),
                        frame.then(&y_to_z),
                        Some(inner),
                    )),
                    outer: round_along_z(&frame, h, r),
                }
            }
            ShapeGeometry::Mesh {
                shape,
                bounding_center,
                bounding_radius,
                ..
            } => {
                let c: Vector3<f32> = bounding_center.cast::<f32>();
                let centre = frame.point(&c);
                let sphere = Round {
                    a: centre,
                    b: centre,
                    r: *bounding_radius as f32,
                };
                // a hull: the capsules fitted along its axis, the outer one where it is
                // smaller than the bounding sphere
                let (outer, inner) = match shape.as_convex_polyhedron().map(fitted_capsules) {
                    Some((outer, inner)) => {
                        let outer = place_round(&frame, &outer);
                        let inner = inner.map(|i| place_round(&frame, &i));
                        (
                            if volume(&outer) < volume(&sphere) {
                                outer
                            } else {
                                sphere
                            },
                            inner,
                        )
                    }
                    None => (sphere, None),
                };
                LocalKind::Exact {
                    part: Arc::new(ExactShape::new(shape.clone(), frame, inner)),
                    outer,
                }
            }
        };
        LocalShape { kind }
    }

    /// Places the shape with its link at `link` (a world frame), borrowing any parry shape.
    #[inline]
    pub fn place<'a>(&'a self, link: &Frame) -> PlacedShape<&'a ExactShape> {
        match &self.kind {
            LocalKind::Round(r) => {
                let r = place_round(link, r);
                PlacedShape {
                    aabb: r.aabb(),
                    kind: ShapeKind::Round(r),
                }
            }
            LocalKind::Box(b) => {
                let b = Obb {
                    center: link.point(&b.center),
                    rot: link.rot * b.rot,
                    half: b.half,
                };
                PlacedShape {
                    aabb: b.aabb(),
                    kind: ShapeKind::Box(b),
                }
            }
            LocalKind::Exact { part, outer } => {
                let outer = place_round(link, outer);
                PlacedShape {
                    aabb: outer.aabb(),
                    kind: ShapeKind::Exact(Exact {
                        link: *link,
                        part: &**part,
                        outer,
                    }),
                }
            }
        }
    }

    /// Places the shape and keeps a shared handle on its parry part (for precomputed timelines).
    pub fn place_owned(&self, link: &Frame) -> PlacedShape<Arc<ExactShape>> {
        let placed = self.place(link);
        let kind = match (placed.kind, &self.kind) {
            (ShapeKind::Round(r), _) => ShapeKind::Round(r),
            (ShapeKind::Box(b), _) => ShapeKind::Box(b),
            (ShapeKind::Exact(e), LocalKind::Exact { part, .. }) => ShapeKind::Exact(Exact {
                link: e.link,
                part: Arc::clone(part),
                outer: e.outer,
            }),
            (ShapeKind::Exact(_), _) => {
                unreachable!("an exact placement comes from an exact shape")
            }
        };
        PlacedShape {
            aabb: placed.aabb,
            kind,
        }
    }
}

/// A placed static box (a cuboid obstacle).
pub fn placed_box(center: V3, rot: M3, half: V3) -> PlacedShape<Arc<ExactShape>> {
    let b = Obb { center, rot, half };
    PlacedShape {
        aabb: b.aabb(),
        kind: ShapeKind::Box(b),
    }
}

/// Convenience: the pose of a parry shape that has no rotation.
pub fn translation_pose(v: &V3) -> Pose {
    Pose::from_translation(to_parry(v))
}
