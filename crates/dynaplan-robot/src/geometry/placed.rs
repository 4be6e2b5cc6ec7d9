//! Collision shapes compiled for the hot path (`f32`, link frame) and placed in the world.
//!
//! A [`LocalShape`] is a link shape prepared once per arm: capsules and balls become a
//! [`Round`], boxes an [`Obb`], and everything else (cylinders, meshes) an exact parry shape
//! together with a *bounding* round shape that contains it and, where one exists, an *inner*
//! round shape contained in it. Placing a local shape with a link [`Frame`] gives a
//! [`PlacedShape`] in world coordinates with its bounding box.

use std::borrow::Borrow;

use nalgebra::{Isometry3, Vector3};
use parry3d::math::{Matrix, Pose, Rotation, Vector};
use parry3d::shape::SharedShape;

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
    pub fn to_pose(&self) -> Pose {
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

/// An exact parry shape with its bounding and inner round shapes.
#[derive(Clone)]
pub struct Exact<S> {
    /// Pose of the parry shape.
    pub pose: Frame,
    /// The parry shape.
    pub shape: S,
    /// A round shape containing the exact shape.
    pub outer: Round,
    /// A round shape contained in the exact shape, if one is useful.
    pub inner: Option<Round>,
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

impl<S: Borrow<SharedShape>> PlacedShape<S> {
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
    pub fn inner(&self) -> Option<&Round> {
        match &self.kind {
            ShapeKind::Round(r) => Some(r),
            ShapeKind::Box(_) => None,
            ShapeKind::Exact(e) => e.inner.as_ref(),
        }
    }
}

/// A link shape compiled for fast placement (link frame, `f32`).
#[derive(Clone)]
pub struct LocalShape {
    kind: ShapeKind<SharedShape>,
}

fn round_along_z(frame: &Frame, half: f32, r: f32) -> Round {
    Round {
        a: frame.point(&V3::new(0.0, 0.0, -half)),
        b: frame.point(&V3::new(0.0, 0.0, half)),
        r,
    }
}

impl LocalShape {
    /// Compiles a link shape. Sizes were validated when the shape was loaded.
    pub fn compile(shape: &LinkShape) -> LocalShape {
        let frame = Frame::from_isometry(&shape.origin);
        let kind = match &shape.geometry {
            ShapeGeometry::Sphere { radius } => ShapeKind::Round(Round {
                a: frame.pos,
                b: frame.pos,
                r: *radius as f32,
            }),
            ShapeGeometry::Capsule {
                radius,
                half_length,
            } => ShapeKind::Round(round_along_z(&frame, *half_length as f32, *radius as f32)),
            ShapeGeometry::Box { half_extents } => ShapeKind::Box(Obb {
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
                ShapeKind::Exact(Exact {
                    pose: frame.then(&y_to_z),
                    shape: SharedShape::cylinder(h, r),
                    outer: round_along_z(&frame, h, r),
                    inner: Some(inner),
                })
            }
            ShapeGeometry::Mesh {
                shape,
                bounding_center,
                bounding_radius,
                ..
            } => {
                let c: Vector3<f32> = bounding_center.cast::<f32>();
                let centre = frame.point(&c);
                ShapeKind::Exact(Exact {
                    pose: frame,
                    shape: shape.clone(),
                    outer: Round {
                        a: centre,
                        b: centre,
                        r: *bounding_radius as f32,
                    },
                    inner: None,
                })
            }
        };
        LocalShape { kind }
    }

    /// Places the shape with its link at `link` (a world frame), borrowing any parry shape.
    #[inline]
    pub fn place<'a>(&'a self, link: &Frame) -> PlacedShape<&'a SharedShape> {
        match &self.kind {
            ShapeKind::Round(r) => {
                let r = Round {
                    a: link.point(&r.a),
                    b: link.point(&r.b),
                    r: r.r,
                };
                PlacedShape {
                    aabb: r.aabb(),
                    kind: ShapeKind::Round(r),
                }
            }
            ShapeKind::Box(b) => {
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
            ShapeKind::Exact(e) => {
                let place_round = |r: &Round| Round {
                    a: link.point(&r.a),
                    b: link.point(&r.b),
                    r: r.r,
                };
                let outer = place_round(&e.outer);
                PlacedShape {
                    aabb: outer.aabb(),
                    kind: ShapeKind::Exact(Exact {
                        pose: link.then(&e.pose),
                        shape: &e.shape,
                        outer,
                        inner: e.inner.as_ref().map(place_round),
                    }),
                }
            }
        }
    }
}

/// Turns a borrowed placed shape into one that owns its parry shape (for precomputed timelines).
pub fn to_owned_shape(p: PlacedShape<&SharedShape>) -> PlacedShape<SharedShape> {
    let kind = match p.kind {
        ShapeKind::Round(r) => ShapeKind::Round(r),
        ShapeKind::Box(b) => ShapeKind::Box(b),
        ShapeKind::Exact(e) => ShapeKind::Exact(Exact {
            pose: e.pose,
            shape: e.shape.clone(),
            outer: e.outer,
            inner: e.inner,
        }),
    };
    PlacedShape { aabb: p.aabb, kind }
}

/// A placed static box (a cuboid obstacle).
pub fn placed_box(center: V3, rot: M3, half: V3) -> PlacedShape<SharedShape> {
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
