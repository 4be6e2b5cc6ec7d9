//! Separating axes: a direction along which two placed shapes are proved apart by two support
//! queries, remembered from GJK from one step of a batched check to the next.
//!
//! When GJK finds two convex shapes farther apart than a margin, it returns the direction `d`
//! along which it proved it: `min_{q ∈ B} d·q − max_{p ∈ A} d·p > margin`. Between consecutive
//! steps an obstacle moves a few centimetres, so the same direction usually still separates
//! the pair, and checking that costs one support query per shape instead of a whole GJK run.
//! A direction that fails to prove the separation proves nothing: GJK decides as before. The
//! proof asks for a little more than the margin ([`guard`]), beyond the band in which GJK's
//! own tolerance could answer either way, so that the answer is always the one GJK gives.
//! The directions come from `narrow::gjk_within` and `narrow::gjk_intersects`.

use std::borrow::Borrow;

use parry3d::math::Vector;

use super::placed::{ExactShape, PlacedShape, ShapeKind};
use super::primitives::{V3, segment_segment_closest};

/// How much farther apart than `margin` a separating axis must prove two shapes for GJK to
/// answer "apart" too: GJK stops once its bounds agree within 0.34 % (parry's `sqrt(ε)`
/// tolerance), so half a percent and 10 µm lie beyond its band.
#[inline]
pub fn guard(margin: f32) -> f32 {
    margin.max(0.0) * 1.005 + 1e-5
}

/// What an axis must prove for an overlap test (no clearance): the shapes more than a tenth
/// of a millimetre apart.
pub const OVERLAP_PROOF: f32 = 1e-4;

/// `max_{p ∈ shape} d·p`: how far the shape reaches along `d` (world frame), `None` for a shape
/// without a support function (a triangle mesh).
pub fn reach<S: Borrow<ExactShape>>(shape: &PlacedShape<S>, d: &V3) -> Option<f32> {
    match &shape.kind {
        ShapeKind::Round(r) => Some(d.dot(&r.a).max(d.dot(&r.b)) + r.r * d.norm()),
        ShapeKind::Box(b) => Some(
            d.dot(&b.center)
                + (0..3)
                    .map(|i| d.dot(&b.rot.column(i)).abs() * b.half[i])
                    .sum::<f32>(),
        ),
        ShapeKind::Exact(e) => {
            let (pose, local, p) = exact_support(e, d)?;
            Some(d.dot(&pose.pos) + local.dot(&p))
        }
    }
}

/// An exact shape's pose, `d` in its frame, and its support point along `d` in its frame (its
/// climbing form where it has one).
#[inline]
fn exact_support<S: Borrow<ExactShape>>(
    e: &super::placed::Exact<S>,
    d: &V3,
) -> Option<(super::placed::Frame, V3, V3)> {
    let pose = e.pose();
    let local = pose.rot.transpose() * d;
    let dir = Vector::new(local.x, local.y, local.z);
    let part = e.part.borrow();
    let p = match &part.climbing {
        Some(c) => parry3d::shape::SupportMap::local_support_point(c, dir),
        None => part.shape.as_support_map()?.local_support_point(dir),
    };
    Some((pose, local, V3::new(p.x, p.y, p.z)))
}

/// A point of the shape farthest along `d` (world frame; `d` need not be unit): the point whose
/// `d·p` is [`reach`]. `None` for a shape without a support function.
pub fn support_point<S: Borrow<ExactShape>>(shape: &PlacedShape<S>, d: &V3) -> Option<V3> {
    match &shape.kind {
        ShapeKind::Round(r) => {
            let end = if d.dot(&r.a) >= d.dot(&r.b) { r.a } else { r.b };
            Some(end + d.try_normalize(0.0).unwrap_or_else(V3::zeros) * r.r)
        }
        ShapeKind::Box(b) => Some((0..3).fold(b.center, |p, i| {
            let axis = b.rot.column(i).into_owned();
            p + axis * b.half[i] * d.dot(&axis).signum()
        })),
        ShapeKind::Exact(e) => {
            let (pose, _, p) = exact_support(e, d)?;
            Some(pose.pos + pose.rot * p)
        }
    }
}

/// A direction worth trying before GJK for a pair with no remembered axis: from the closest
/// point of `x`'s core segment (its bounding round shape's) to `y`'s. `None` where a shape has
/// no bounding round shape or the cores meet.
pub fn guess<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> Option<V3> {
    let ((a1, b1), (a2, b2)) = (core_of(x)?, core_of(y)?);
    let (c1, c2) = segment_segment_closest(a1, b1, a2, b2);
    (c2 - c1).try_normalize(1e-9)
}

/// The core segment of a shape's bounding round shape (a box's centre).
fn core_of<S: Borrow<ExactShape>>(p: &PlacedShape<S>) -> Option<(V3, V3)> {
    match &p.kind {
        ShapeKind::Round(r) => Some((r.a, r.b)),
        ShapeKind::Box(b) => Some((b.center, b.center)),
        ShapeKind::Exact(e) => Some((e.outer.a, e.outer.b)),
    }
}

/// Whether `d` (world frame, pointing from `x` toward `y`) proves the two shapes more than
/// [`guard`]`(margin)` apart.
#[inline]
pub fn separates<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    d: &V3,
    margin: f32,
) -> bool {
    gap(x, y, d).is_some_and(|g| g > guard(margin))
}

/// The gap between the two shapes along `d` (world frame, from `x` toward `y`):
/// `min_{q ∈ y} d·q − max_{p ∈ x} d·p`, at most their distance for a unit `d` (negative where
/// their shadows on `d` overlap). `None` for a shape without a support function.
#[inline]
pub fn gap<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    d: &V3,
) -> Option<f32> {
    // min over y of d·q is −(reach of y along −d)
    Some(-reach(y, &-d)? - reach(x, d)?)
}

/// What a distance bound from [`gap`] gives up against rounding (metres): the support points
/// and dot products of shapes a metre or two from the origin carry errors near 10⁻⁷ m in f32.
pub const ROUNDING_GUARD: f32 = 1e-5;
