//! Pair tests between placed shapes: the specialised routines for round shapes and boxes, the
//! bounding/inner round shapes as a cheap filter around exact shapes, and parry3d for the rest.

use std::borrow::Borrow;

use parry3d::math::Pose;
use parry3d::query;
use parry3d::shape::{Ball, Capsule, Cuboid, Shape};

use super::placed::{ExactShape, Frame, PlacedShape, ShapeKind, to_parry, translation_pose};
use super::primitives::{
    Obb, Round, round_box_distance, round_box_intersect, round_round_distance,
    round_round_intersect,
};

/// A temporary parry shape standing for a specialised one in a fallback query.
enum Temp {
    Ball(Ball),
    Capsule(Capsule),
    Cuboid(Cuboid),
}

impl Temp {
    fn shape(&self) -> &dyn Shape {
        match self {
            Temp::Ball(b) => b,
            Temp::Capsule(c) => c,
            Temp::Cuboid(c) => c,
        }
    }
}

fn round_as_parry(r: &Round) -> (Pose, Temp) {
    if (r.a - r.b).norm_squared() == 0.0 {
        (translation_pose(&r.a), Temp::Ball(Ball::new(r.r)))
    } else {
        (
            Pose::IDENTITY,
            Temp::Capsule(Capsule::new(to_parry(&r.a), to_parry(&r.b), r.r)),
        )
    }
}

fn box_as_parry(b: &Obb) -> (Pose, Temp) {
    let frame = Frame {
        rot: b.rot,
        pos: b.center,
    };
    (
        frame.to_pose(),
        Temp::Cuboid(Cuboid::new(to_parry(&b.half))),
    )
}

/// Calls `f` with the parry pose and shape of a placed shape.
fn with_parry<S: Borrow<ExactShape>, R>(
    p: &PlacedShape<S>,
    f: impl FnOnce(&Pose, &dyn Shape) -> R,
) -> R {
    match &p.kind {
        ShapeKind::Round(r) => {
            let (pose, t) = round_as_parry(r);
            f(&pose, t.shape())
        }
        ShapeKind::Box(b) => {
            let (pose, t) = box_as_parry(b);
            f(&pose, t.shape())
        }
        ShapeKind::Exact(e) => f(&e.pose().to_pose(), e.shape().as_ref()),
    }
}

/// parry's answer for a pair. A pair parry cannot handle counts as colliding (the safe answer).
pub fn parry_intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> bool {
    with_parry(x, |px, sx| {
        with_parry(y, |py, sy| {
            query::intersection_test(px, sx, py, sy)
                .map(|i| i.intersecting)
                .unwrap_or(true)
        })
    })
}

/// parry's distance for a pair (zero when they overlap). An unsupported pair reports zero.
pub fn parry_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> f32 {
    with_parry(x, |px, sx| {
        with_parry(y, |py, sy| {
            query::distance(px, sx, py, sy)
                .map(|d| d.distance.max(0.0))
                .unwrap_or(0.0)
        })
    })
}

/// Whether two placed shapes overlap (touching counts). Bounding boxes are not tested here.
#[inline]
pub fn intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> bool {
    match (&x.kind, &y.kind) {
        (ShapeKind::Round(a), ShapeKind::Round(b)) => round_round_intersect(a, b),
        (ShapeKind::Round(a), ShapeKind::Box(b)) | (ShapeKind::Box(b), ShapeKind::Round(a)) => {
            round_box_intersect(a, b)
        }
        _ => exact_intersects(x, y),
    }
}

/// The slow path: at least one exact shape, or two boxes.
fn exact_intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> bool {
    // Outer shapes separated: the shapes are separated.
    let separated = match (x.outer(), y.outer(), &x.kind, &y.kind) {
        (Some(a), Some(b), _, _) => !round_round_intersect(a, b),
        (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
            !round_box_intersect(a, b)
        }
        _ => false,
    };
    if separated {
        return false;
    }
    // Inner shapes overlapping: the shapes overlap.
    let overlapping = match (x.inner(), y.inner(), &x.kind, &y.kind) {
        (Some(a), Some(b), _, _) => round_round_intersect(&a, &b),
        (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
            round_box_intersect(&a, b)
        }
        _ => false,
    };
    if overlapping {
        return true;
    }
    parry_intersects(x, y)
}

/// Distance between two placed shapes, zero when they overlap.
pub fn distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> f32 {
    match (&x.kind, &y.kind) {
        (ShapeKind::Round(a), ShapeKind::Round(b)) => round_round_distance(a, b),
        (ShapeKind::Round(a), ShapeKind::Box(b)) | (ShapeKind::Box(b), ShapeKind::Round(a)) => {
            round_box_distance(a, b)
        }
        _ => parry_distance(x, y),
    }
}

/// A lower bound on the distance between two placed shapes (zero when they may touch), in
/// closed form wherever one exists: exact for round shapes and round–box pairs; an exact shape
/// (cylinder, mesh) stands in through its bounding round shape, so the bound can fall short of
/// the true distance by that shape's slack; two boxes use parry's distance less 1 mm.
#[inline]
pub fn lower_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> f32 {
    match (&x.kind, &y.kind) {
        (ShapeKind::Round(a), ShapeKind::Round(b)) => round_round_distance(a, b),
        (ShapeKind::Round(a), ShapeKind::Box(b)) | (ShapeKind::Box(b), ShapeKind::Round(a)) => {
            round_box_distance(a, b)
        }
        _ => match (x.outer(), y.outer(), &x.kind, &y.kind) {
            (Some(a), Some(b), _, _) => round_round_distance(a, b),
            (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
                round_box_distance(a, b)
            }
            _ => (parry_distance(x, y) - 1e-3).max(0.0),
        },
    }
}

/// Whether two placed shapes come within `clearance` of each other (touching counts; with a
/// zero clearance exactly [`intersects`]). Beyond zero the test is [`lower_distance`]'s, so it
/// is conservative for exact shapes.
#[inline]
pub fn within<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    clearance: f32,
) -> bool {
    if clearance <= 0.0 {
        intersects(x, y)
    } else {
        intersects(x, y) || lower_distance(x, y) <= clearance
    }
}
