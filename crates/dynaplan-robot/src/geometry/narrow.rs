//! Pair tests between placed shapes: the specialised routines for round shapes and boxes, the
//! bounding/inner round shapes as a cheap filter around exact shapes, and parry3d for the rest.

use std::borrow::Borrow;

use parry3d::math::Pose;
use parry3d::query;
use parry3d::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d::shape::{Ball, Capsule, Cuboid, Shape, SupportMap};

use super::hull::ClimbingHull;

use super::placed::{Exact, ExactShape, Frame, PlacedShape, ShapeKind, to_parry, translation_pose};
use super::primitives::{
    Obb, Round, V3, round_box_apart, round_box_distance, round_box_intersect, round_round_apart,
    round_round_distance, round_round_intersect,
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

/// The climbing form of a placed convex hull ([`ClimbingHull`]).
fn climbing<S: Borrow<ExactShape>>(p: &PlacedShape<S>) -> Option<&ClimbingHull> {
    match &p.kind {
        ShapeKind::Exact(e) => e.part.borrow().climbing.as_ref(),
        _ => None,
    }
}

/// The pair as the support maps parry's dispatcher hands to GJK for a closest-points query,
/// a hull through its climbing form: `None` for a pair the dispatcher sends elsewhere (a
/// ball, a shape without a support function).
fn support_pair<'a>(
    (cx, sx): (Option<&'a ClimbingHull>, &'a dyn Shape),
    (cy, sy): (Option<&'a ClimbingHull>, &'a dyn Shape),
) -> Option<(&'a dyn SupportMap, &'a dyn SupportMap)> {
    if sx.as_ball().is_some() || sy.as_ball().is_some() {
        return None;
    }
    let gx: &dyn SupportMap = match cx {
        Some(c) => c,
        None => sx.as_support_map()?,
    };
    let gy: &dyn SupportMap = match cy {
        Some(c) => c,
        None => sy.as_support_map()?,
    };
    Some((gx, gy))
}

/// Calls `f` with the parry pose of `x`, the pose of `y` relative to it and the pair as the
/// support maps of a closest-points query ([`support_pair`]), where parry decides that query
/// by GJK.
pub(crate) fn with_gjk_pair<A: Borrow<ExactShape>, B: Borrow<ExactShape>, R>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    f: impl FnOnce(&Pose, &Pose, GjkSide<'_>, GjkSide<'_>) -> R,
) -> Option<R> {
    with_parry(x, |px, sx| {
        with_parry(y, |py, sy| {
            let (gx, gy) = support_pair((climbing(x), sx), (climbing(y), sy))?;
            Some(f(px, &px.inv_mul(py), (sx, gx), (sy, gy)))
        })
    })
}

/// One shape of a GJK pair: the parry shape, and the support map GJK asks.
pub(crate) type GjkSide<'a> = (&'a dyn Shape, &'a dyn SupportMap);

/// parry's answer for a pair. A pair parry cannot handle counts as colliding (the safe answer).
/// A pair with a cylinder is decided by parry's distance: parry 0.31's `intersection_test`
/// reports some cylinder pairs millimetres apart as intersecting (see the regression test
/// `parry_intersection_test_calls_separate_cylinders_intersecting`; the upstream report
/// dimforge/parry#396 is the opposite error on another pair of cylinders).
pub fn parry_intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> bool {
    gjk_intersects(x, y).map_or_else(
        || {
            with_parry(x, |px, sx| {
                with_parry(y, |py, sy| {
                    if sx.as_cylinder().is_some() || sy.as_cylinder().is_some() {
                        query::distance(px, sx, py, sy).map_or(true, |d| d.distance <= 0.0)
                    } else {
                        query::intersection_test(px, sx, py, sy).map_or(true, |i| i.intersecting)
                    }
                })
            })
        },
        |(hit, _)| hit,
    )
}

/// Whether parry finds the two shapes at most `margin` apart by GJK (its closest-points query,
/// within only where its witness points are: it returns witnesses "within the margin" when it
/// stalls, whatever their distance; regression test
/// `regression_hulls_beyond_the_contact_distance_are_not_called_within_it`), with the direction
/// that separates them when they are farther apart (world frame, from `x` toward `y`, for
/// `geometry::axis`): `None` for a pair parry's dispatcher sends elsewhere.
pub(crate) fn gjk_within<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    margin: f32,
) -> Option<(bool, Option<V3>)> {
    with_gjk_pair(x, y, |pos1, pos12, (_, gx), (_, gy)| {
        let r = query::details::closest_points_support_map_support_map_with_params(
            pos12,
            gx,
            gy,
            margin,
            &mut VoronoiSimplex::new(),
            None,
        );
        let world = |dir| world_direction(pos1, dir);
        match r {
            GJKResult::NoIntersection(dir) => (false, world(dir)),
            // both witnesses in the first shape's frame
            GJKResult::ClosestPoints(p1, p2, _) => {
                let gap = p2 - p1;
                if gap.length() <= margin {
                    return (true, None);
                }
                // witnesses farther apart than the margin prove nothing where GJK stalled
                // (they overstate the distance by up to a centimetre on the iiwa's hulls): the
                // gap along them, or else Frank–Wolfe's bounds, must prove it
                let Some(dir) = gap.try_normalize().and_then(world) else {
                    return (true, None);
                };
                match proved_apart(x, y, &dir, margin) {
                    Some(axis) => (false, Some(axis)),
                    None => (true, None),
                }
            }
            _ => (true, None),
        }
    })
}

/// A direction along which the two shapes are proved more than `margin` apart, starting from
/// `toward` (from `x` toward `y`): `toward` itself where the gap along it proves it, else the
/// best axis of [`distance_bounds`] where their lower bound does; `None` where neither does.
fn proved_apart<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    toward: &V3,
    margin: f32,
) -> Option<V3> {
    let beyond = margin.max(0.0) + super::axis::ROUNDING_GUARD;
    if super::axis::gap(x, y, toward)? > beyond {
        return Some(*toward);
    }
    let (lower, _, best) = distance_bounds(x, y, toward)?;
    (lower > beyond).then_some(best)
}

/// Whether GJK's distance `d` is confirmed by the gap `g` along its own witness direction:
/// within its tolerance (0.34 % relative, rounded up to half a percent) and
/// [`PARRY_DISTANCE_SLACK`]. Where it is not, GJK stalled.
#[inline]
fn gjk_converged(d: f32, g: f32) -> bool {
    g >= d - PARRY_DISTANCE_SLACK - 0.005 * d
}

/// A proved lower bound on the distance between two shapes parry's dispatcher decides by GJK,
/// with the direction that proves it (world frame, from `x` toward `y`; `None` where the
/// shapes meet): the gap along GJK's witness direction where that confirms GJK's distance
/// ([`gjk_converged`]), else the lower bound of [`distance_bounds`] started there (parry's
/// distance overstates where its GJK stalls; `docs/benchmarks.md`). Never above the true
/// distance (up to [`super::axis::ROUNDING_GUARD`]); `None` for a pair the dispatcher sends
/// elsewhere (a ball, two boxes).
pub(crate) fn proved_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> Option<(f32, Option<V3>)> {
    proved_distance_past(x, y, f32::INFINITY)
}

/// [`proved_distance`], except that where GJK stalled and the gap along its witness direction
/// already exceeds `decide`, that gap is the answer (a proof too, looser; no Frank–Wolfe run):
/// for a caller whose decision changes only at or below `decide`.
pub(crate) fn proved_distance_past<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    decide: f32,
) -> Option<(f32, Option<V3>)> {
    use super::axis::{ROUNDING_GUARD, gap};
    let (d, axis) = gjk_distance(x, y)?;
    let Some(axis) = axis.filter(|_| d > 0.0) else {
        return Some((0.0, None));
    };
    let Some(g) = gap(x, y, &axis) else {
        return Some((0.0, None));
    };
    if gjk_converged(d, g) || g - ROUNDING_GUARD > decide {
        return Some(((g - ROUNDING_GUARD).max(0.0), Some(axis)));
    }
    let Some((lower, _, best)) = distance_bounds(x, y, &axis) else {
        return Some(((g - ROUNDING_GUARD).max(0.0), Some(axis)));
    };
    let (g, axis) = if lower > g { (lower, best) } else { (g, axis) };
    Some(((g - ROUNDING_GUARD).max(0.0), Some(axis)))
}

/// Whether the two shapes overlap by GJK (a pair with a cylinder by parry's distance, see
/// [`parry_intersects`], any other by its intersection test), with the direction that
/// separates them when they do not (world frame, from `x` toward `y`, for `geometry::axis`):
/// `None` for a pair parry's dispatcher sends elsewhere.
pub(crate) fn gjk_intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> Option<(bool, Option<V3>)> {
    with_gjk_pair(x, y, |pos1, pos12, (sx, gx), (sy, gy)| {
        if sx.as_cylinder().is_some() || sy.as_cylinder().is_some() {
            // parry's distance (the very query of its dispatch), its witness direction from x
            // toward y; a stalled GJK overstates the distance, so the gap must be proved
            let (d, dir) = gjk_distance(x, y)?;
            if d <= 0.0 {
                return Some((true, None));
            }
            Some(match dir.and_then(|dir| proved_apart(x, y, &dir, 0.0)) {
                Some(axis) => (false, Some(axis)),
                None => (true, None),
            })
        } else if sx.as_cuboid().is_some() && sy.as_cuboid().is_some() {
            None // parry's own box test, not GJK
        } else {
            let (hit, dir) = query::details::intersection_test_support_map_support_map_with_params(
                pos12,
                gx,
                gy,
                &mut VoronoiSimplex::new(),
                None,
            );
            if !hit {
                return Some((false, world_direction(pos1, dir)));
            }
            // parry 0.31's test gives up, calling the pair intersecting, when its bound stalls
            // short of a separating direction: two hulls millimetres apart can be "hit"
            // (regression test `regression_hulls_millimetres_apart_are_not_called_intersecting`).
            // Its closest-points query's witnesses give an axis, or else Frank–Wolfe's bounds
            // (`distance_bounds`); where they prove a gap, the pair is apart.
            if let Some((d, Some(axis))) = gjk_distance(x, y)
                && d > 0.0
            {
                if super::axis::separates(x, y, &axis, 0.0) {
                    return Some((false, Some(axis)));
                }
                // the distance query stalled too: bounds of our own decide
                if let Some((lower, _, best)) = distance_bounds(x, y, &axis)
                    && lower > super::axis::guard(0.0)
                {
                    return Some((false, Some(best)));
                }
            }
            Some((true, None))
        }
    })
    .flatten()
}

/// A direction in the frame of the pose `pos1` as a unit world direction.
fn world_direction(pos1: &Pose, dir: parry3d::math::Vector) -> Option<V3> {
    let w = pos1.rotation * dir.try_normalize()?;
    Some(V3::new(w.x, w.y, w.z))
}

/// parry's distance for a pair (zero when they overlap). An unsupported pair reports zero.
pub fn parry_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> f32 {
    if let Some((d, _)) = gjk_distance(x, y) {
        return d.max(0.0);
    }
    with_parry(x, |px, sx| {
        with_parry(y, |py, sy| {
            query::distance(px, sx, py, sy)
                .map(|d| d.distance.max(0.0))
                .unwrap_or(0.0)
        })
    })
}

/// parry's distance for a pair its dispatcher decides by GJK (the very run of
/// `distance_support_map_support_map`, a hull through its climbing form), with the direction of
/// its witness points (world frame, from `x` toward `y`, for `geometry::axis`; `None` where
/// they meet): `None` for a pair the dispatcher sends elsewhere (a ball, two boxes). Where
/// parry's GJK stalls this can overstate the distance by millimetres
/// (`regression_a_stalled_gjk_is_not_taken_for_a_contact`; `docs/benchmarks.md`).
pub(crate) fn gjk_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> Option<(f32, Option<V3>)> {
    with_gjk_pair(x, y, |pos1, pos12, (sx, gx), (sy, gy)| {
        if sx.as_cuboid().is_some() && sy.as_cuboid().is_some() {
            return None; // parry's own box distance, not GJK
        }
        // parry's start: toward −pos12's translation, normalised as it does
        let dir = -pos12.translation;
        let eps = parry3d::math::DEFAULT_EPSILON;
        let start = if dir.length_squared() > eps * eps {
            dir.normalize()
        } else {
            parry3d::math::Vector::X
        };
        let mut simplex = VoronoiSimplex::new();
        simplex.reset(query::gjk::CsoPoint::from_shapes(pos12, gx, gy, start));
        Some(
            match query::gjk::closest_points(pos12, gx, gy, f32::MAX, true, &mut simplex) {
                GJKResult::ClosestPoints(p1, p2, _) => (
                    (p1 - p2).length(),
                    (p2 - p1)
                        .try_normalize()
                        .and_then(|d| world_direction(pos1, d)),
                ),
                _ => (0.0, None),
            },
        )
    })
    .flatten()
}

/// Bounds on the distance between two shapes by Frank–Wolfe on their Minkowski difference,
/// started along `toward` (from `x` toward `y`), for where parry's answer does not hold up: `(lower, upper, axis)`, `lower` the gap along
/// `axis` (a proof: at most the distance), `upper` the length of a point of the difference (at
/// least the distance), iterated until they agree within [`RECONCILED`] or
/// [`RECONCILE_STEPS`] steps; `None` for a shape without a support function. Independent of
/// GJK's termination: it needs only the shapes' support points.
pub(crate) fn distance_bounds<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    toward: &V3,
) -> Option<(f32, f32, V3)> {
    use super::axis::{gap, support_point};
    // z runs over x − y; the distance is min |z|
    let mut z = support_point(x, toward)? - support_point(y, &-toward)?;
    let mut best = (f32::MIN, *toward);
    for _ in 0..RECONCILE_STEPS {
        let upper = z.norm();
        let Some(u) = (-z).try_normalize(0.0) else {
            return Some((best.0.min(0.0), 0.0, best.1));
        };
        let lower = gap(x, y, &u)?;
        if lower > best.0 {
            best = (lower, u);
        }
        if upper - best.0 <= RECONCILED {
            return Some((best.0, upper, best.1));
        }
        // the point of the difference least along z, and the step toward it that shortens z most
        let s = support_point(x, &-z)? - support_point(y, &z)?;
        let d = s - z;
        let dd = d.norm_squared();
        if dd == 0.0 {
            return Some((best.0, upper, best.1));
        }
        z += d * (-z.dot(&d) / dd).clamp(0.0, 1.0);
    }
    // Frank–Wolfe creeps where the closest points lie on faces: the lower bound is polished by
    // climbing the gap (a concave function of the direction, its maximum the distance) in
    // shrinking coordinate steps from the best direction found
    let upper = z.norm();
    let mut step = 1e-2f32;
    while step > 1e-7 && upper - best.0 > RECONCILED {
        let before = best.0;
        for k in 0..6 {
            let mut e = V3::zeros();
            e[k / 2] = if k % 2 == 0 { step } else { -step };
            let Some(u) = (best.1 + e).try_normalize(0.0) else {
                continue;
            };
            let g = gap(x, y, &u)?;
            if g > best.0 {
                best = (g, u);
            }
        }
        if best.0 <= before {
            step *= 0.5;
        }
    }
    Some((best.0, upper, best.1))
}

/// How closely [`distance_bounds`] brings its bounds together (metres).
pub const RECONCILED: f32 = 1e-6;

/// The most steps [`distance_bounds`] takes.
pub const RECONCILE_STEPS: usize = 400;

/// Whether two placed shapes overlap (touching counts). Bounding boxes are not tested here.
#[inline]
pub fn intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> bool {
    settle_intersects(x, y).unwrap_or_else(|| parry_intersects(x, y))
}

/// [`intersects`] where closed forms and the bounding and inner shapes decide it, `None` where
/// it takes parry ([`exact`]).
#[inline]
fn settle_intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> Option<bool> {
    match (&x.kind, &y.kind) {
        (ShapeKind::Round(a), ShapeKind::Round(b)) => Some(round_round_intersect(a, b)),
        (ShapeKind::Round(a), ShapeKind::Box(b)) | (ShapeKind::Box(b), ShapeKind::Round(a)) => {
            Some(round_box_intersect(a, b))
        }
        _ => settle_exact_intersects(x, y),
    }
}

/// The bounds of the slow path (at least one exact shape, or two boxes).
fn settle_exact_intersects<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> Option<bool> {
    // Outer shapes separated: the shapes are separated.
    let separated = match (x.outer(), y.outer(), &x.kind, &y.kind) {
        (Some(a), Some(b), _, _) => !round_round_intersect(a, b),
        (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
            !round_box_intersect(a, b)
        }
        _ => false,
    };
    if separated {
        return Some(false);
    }
    // Containing boxes separated (exact shapes and boxes): the shapes are separated.
    if let (Some(a), Some(b)) = (outer_box(&x.kind), outer_box(&y.kind))
        && a.separated_from(&b)
    {
        return Some(false);
    }
    // Inner shapes overlapping: the shapes overlap.
    let overlapping = match (x.inner(), y.inner(), &x.kind, &y.kind) {
        (Some(a), Some(b), _, _) => round_round_intersect(&a, &b),
        (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
            round_box_intersect(&a, b)
        }
        _ => false,
    };
    overlapping.then_some(true)
}

/// A box containing the shape, for exact shapes and boxes.
#[inline]
fn outer_box<S: Borrow<ExactShape>>(kind: &ShapeKind<S>) -> Option<super::primitives::Obb> {
    match kind {
        ShapeKind::Exact(e) => Some(e.outer_box()),
        ShapeKind::Box(b) => Some(*b),
        ShapeKind::Round(_) => None,
    }
}

/// Distance between two placed shapes, zero when they overlap: exact in closed form for round
/// shapes and round–box pairs, parry's for two boxes, and for a pair with an exact shape a
/// proved lower bound within 0.1 mm and half a percent of it ([`proved_distance`]: never
/// parry's stalled overstatement).
pub fn distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> f32 {
    match (&x.kind, &y.kind) {
        (ShapeKind::Round(a), ShapeKind::Round(b)) => round_round_distance(a, b),
        (ShapeKind::Round(a), ShapeKind::Box(b)) | (ShapeKind::Box(b), ShapeKind::Round(a)) => {
            round_box_distance(a, b)
        }
        _ => proved_distance(x, y).map_or_else(|| parry_distance(x, y), |(d, _)| d),
    }
}

/// A lower bound on the distance between two placed shapes (zero when they may touch), in
/// closed form wherever one exists: exact for round shapes and round–box pairs; an exact shape
/// (cylinder, mesh) stands in through its bounding round shape and its bounding box (the
/// larger of the bounds they give), so the bound can fall short of the true distance by what
/// both containers add; two boxes use parry's distance less 1 mm.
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
        // an exact shape and a round one: the round one against both containers
        (ShapeKind::Exact(e), ShapeKind::Round(r)) => exact_round_lower(e, r),
        (ShapeKind::Round(r), ShapeKind::Exact(e)) => exact_round_lower(e, r),
        (ShapeKind::Exact(e), ShapeKind::Box(b)) => round_box_distance(&e.outer, b),
        (ShapeKind::Box(b), ShapeKind::Exact(e)) => round_box_distance(&e.outer, b),
        (ShapeKind::Exact(a), ShapeKind::Exact(b)) => round_round_distance(&a.outer, &b.outer)
            .max(round_box_distance(&a.outer, &b.outer_box()))
            .max(round_box_distance(&b.outer, &a.outer_box())),
        _ => (parry_distance(x, y) - 1e-3).max(0.0),
    }
}

/// Whether [`lower_distance`] exceeds `clearance`, its bounds tried from the cheapest and the
/// first one above the clearance deciding.
#[inline]
fn lower_distance_exceeds<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    clearance: f32,
) -> bool {
    match (&x.kind, &y.kind) {
        (ShapeKind::Exact(e), ShapeKind::Round(r)) => exact_round_exceeds(e, r, clearance),
        (ShapeKind::Round(r), ShapeKind::Exact(e)) => exact_round_exceeds(e, r, clearance),
        (ShapeKind::Exact(a), ShapeKind::Exact(b)) => {
            round_round_apart(&a.outer, &b.outer, clearance)
                || round_box_apart(&a.outer, &b.outer_box(), clearance)
                || round_box_apart(&b.outer, &a.outer_box(), clearance)
        }
        _ => lower_distance(x, y) > clearance,
    }
}

/// Whether [`exact_round_lower`] exceeds `clearance`, the round container tried first.
#[inline]
fn exact_round_exceeds<S: Borrow<ExactShape>>(e: &Exact<S>, r: &Round, clearance: f32) -> bool {
    round_round_apart(&e.outer, r, clearance) || round_box_apart(r, &e.outer_box(), clearance)
}

/// The cheapest lower bound on the distance between two placed shapes: [`lower_distance`]
/// with exact shapes through their bounding round shapes alone (no bounding boxes).
#[inline]
pub fn coarse_lower_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> f32 {
    match (x.outer(), y.outer(), &x.kind, &y.kind) {
        (Some(a), Some(b), _, _) => round_round_distance(a, b),
        (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
            round_box_distance(a, b)
        }
        _ => lower_distance(x, y),
    }
}

/// A lower bound on the distance between an exact shape and a round one, through the exact
/// shape's two containers.
#[inline]
fn exact_round_lower<S: Borrow<ExactShape>>(e: &Exact<S>, r: &Round) -> f32 {
    round_round_distance(&e.outer, r).max(round_box_distance(r, &e.outer_box()))
}

/// How far parry's GJK distance may overestimate where it converged (metres), besides its
/// relative tolerance: what [`refined_lower_distance`] subtracts from parry's distance between
/// two boxes, and part of what confirms a GJK distance by its witness gap.
pub const PARRY_DISTANCE_SLACK: f32 = 1e-4;

/// Whether [`lower_distance`] of this pair may fall short of the true distance by more than
/// rounding (an exact shape stands in through its bounding shape, or two boxes), so that
/// [`refined_lower_distance`] can say more.
#[inline]
pub fn bound_is_loose<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> bool {
    !matches!(
        (&x.kind, &y.kind),
        (ShapeKind::Round(_), ShapeKind::Round(_))
            | (ShapeKind::Round(_), ShapeKind::Box(_))
            | (ShapeKind::Box(_), ShapeKind::Round(_))
    )
}

/// A tighter lower bound than [`lower_distance`] for the pairs it bounds loosely: the larger of
/// that bound and [`proved_distance`] (the gap along parry's witness direction, or
/// Frank–Wolfe's bound where parry's GJK stalled; two boxes: parry's distance less
/// [`PARRY_DISTANCE_SLACK`]; closed form, as there, for round shapes and round–box pairs), with
/// the direction that proves it (world frame, from `x` toward `y`), for
/// [`axis_lower_distance`] at a nearby instant. Costs one parry distance query and two support
/// queries for an exact pair.
#[cfg(test)]
pub fn refined_lower_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
) -> (f32, Option<V3>) {
    refined_lower_distance_past(x, y, f32::INFINITY)
}

/// [`refined_lower_distance`] for a caller whose decision changes only at or below `decide`
/// (metres): where parry's GJK stalled, Frank–Wolfe tightens the bound only if the gap along
/// GJK's witness direction is at most `decide` (a looser bound above it, still a proof).
pub fn refined_lower_distance_past<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    decide: f32,
) -> (f32, Option<V3>) {
    if !bound_is_loose(x, y) {
        return (lower_distance(x, y), None);
    }
    let (exact, axis) = match proved_distance_past(x, y, decide) {
        Some(proved) => proved,
        None => (parry_distance(x, y) - PARRY_DISTANCE_SLACK, None),
    };
    (lower_distance(x, y).max(exact), axis)
}

/// A lower bound on the distance between two placed shapes from the gap `g` between them along
/// the unit direction `d` (from `x` toward `y`, `geometry::axis`), less GJK's tolerance (half a
/// percent and [`PARRY_DISTANCE_SLACK`]) and a guard against rounding: not above
/// [`refined_lower_distance`] (the gap along any direction is at most the true distance, which
/// the refined bound undercuts by no more than that tolerance), so that a decision it makes is
/// the one the refined bound would make. `None` for a shape without a support function.
pub fn axis_lower_distance<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    d: &V3,
) -> Option<f32> {
    let g = super::axis::gap(x, y, d)?;
    Some(g - 0.005 * g.max(0.0) - PARRY_DISTANCE_SLACK - super::axis::ROUNDING_GUARD)
}

/// Whether two placed shapes come within `clearance` of each other (touching counts; with a
/// zero clearance exactly [`intersects`]). Beyond zero: [`lower_distance`] first, exact for
/// round shapes and round–box pairs; where it bounds loosely (an exact shape, two boxes) and
/// does not settle the pair, parry's distance less [`PARRY_DISTANCE_SLACK`] decides, so that a
/// contact distance of a few millimetres between convex hulls means that distance, not the
/// gap between their bounding shapes.
#[inline]
pub fn within<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    clearance: f32,
) -> bool {
    settle(x, y, clearance).unwrap_or_else(|| exact(x, y, clearance))
}

/// [`within`] where closed forms and the bounding and inner shapes decide it, `None` where it
/// takes parry: `within(x, y, c) == settle(x, y, c).unwrap_or_else(|| exact(x, y, c))`, so that
/// a caller with many pairs can look for a pair settled as touching before paying for parry.
#[inline]
pub fn settle<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    clearance: f32,
) -> Option<bool> {
    if clearance <= 0.0 {
        return settle_intersects(x, y);
    }
    // a lower bound above the clearance: apart (touching would make it zero)
    if lower_distance_exceeds(x, y, clearance) {
        return Some(false);
    }
    if !bound_is_loose(x, y) {
        return Some(true);
    }
    // the round shapes inside the exact ones within the clearance: so are the shapes
    let inner = match (x.inner(), y.inner(), &x.kind, &y.kind) {
        (Some(a), Some(b), _, _) => round_round_distance(&a, &b) <= clearance,
        (Some(a), None, _, ShapeKind::Box(b)) | (None, Some(a), ShapeKind::Box(b), _) => {
            round_box_distance(&a, b) <= clearance
        }
        _ => false,
    };
    inner.then_some(true)
}

/// parry's answer to [`within`] for a pair [`settle`] leaves open.
pub fn exact<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    clearance: f32,
) -> bool {
    if clearance <= 0.0 {
        parry_intersects(x, y)
    } else {
        parry_within(x, y, clearance + PARRY_DISTANCE_SLACK)
    }
}

/// Whether parry finds the two shapes at most `margin` apart: its closest-points query, which
/// stops as soon as the answer is known, and, where it returns witness points, their distance
/// ([`gjk_within`] for the pairs GJK decides).
fn parry_within<A: Borrow<ExactShape>, B: Borrow<ExactShape>>(
    x: &PlacedShape<A>,
    y: &PlacedShape<B>,
    margin: f32,
) -> bool {
    gjk_within(x, y, margin).map_or_else(
        || {
            with_parry(x, |px, sx| {
                with_parry(y, |py, sy| {
                    query::closest_points(px, sx, py, sy, margin)
                        .map_or(true, |c| closest_within(c, margin))
                })
            })
        },
        |(near, _)| near,
    )
}

/// Whether a closest-points answer puts the shapes at most `margin` apart: overlapping, or
/// witness points no farther apart than the margin (both in one frame).
fn closest_within(c: query::ClosestPoints, margin: f32) -> bool {
    match c {
        query::ClosestPoints::Intersecting => true,
        query::ClosestPoints::WithinMargin(p1, p2) => (p1 - p2).length() <= margin,
        query::ClosestPoints::Disjoint => false,
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use parry3d::math::Vector;
    use parry3d::shape::SharedShape;

    use super::*;
    use crate::geometry::placed::LocalShape;
    use crate::geometry::shape::{LinkShape, MeshMode, ShapeGeometry};

    /// A small deterministic generator (xorshift) for uniform numbers in `[lo, hi)`.
    pub(super) struct Draw(pub(super) u64);
    impl Draw {
        pub(super) fn next(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn geometry(kind: u8, d: &mut Draw) -> ShapeGeometry {
        match kind {
            0 => ShapeGeometry::Sphere {
                radius: d.next(0.02, 0.2),
            },
            1 => ShapeGeometry::Capsule {
                radius: d.next(0.02, 0.1),
                half_length: d.next(0.05, 0.4),
            },
            2 => ShapeGeometry::Box {
                half_extents: Vector3::new(d.next(0.02, 0.2), d.next(0.02, 0.2), d.next(0.02, 0.3)),
            },
            3 => ShapeGeometry::Cylinder {
                radius: d.next(0.02, 0.12),
                half_length: d.next(0.02, 0.4),
            },
            _ => {
                let points: Vec<Vector> = (0..12)
                    .map(|_| {
                        let mut c = || d.next(-0.15, 0.15) as f32;
                        Vector::new(c(), c(), c() * 2.0)
                    })
                    .collect();
                let shape = SharedShape::convex_hull(&points).unwrap();
                let (lo, hi) = points.iter().fold(
                    (
                        Vector::splat(f32::INFINITY),
                        Vector::splat(f32::NEG_INFINITY),
                    ),
                    |(lo, hi), v| (lo.min(*v), hi.max(*v)),
                );
                let c = (lo + hi) * 0.5;
                let r = points.iter().map(|v| (*v - c).length()).fold(0.0, f32::max);
                ShapeGeometry::Mesh {
                    shape,
                    mode: MeshMode::ConvexHull,
                    bounding_center: Vector3::new(c.x as f64, c.y as f64, c.z as f64),
                    bounding_radius: r as f64 * (1.0 + 1e-5) + 1e-6,
                    vertex_count: 12,
                }
            }
        }
    }

    /// A random shape of kind `kind` in its own frame, compiled.
    fn shape(kind: u8, d: &mut Draw) -> LocalShape {
        LocalShape::compile(&LinkShape {
            origin: Isometry3::identity(),
            geometry: geometry(kind, d),
        })
    }

    fn pose(d: &mut Draw) -> Frame {
        Frame::from_isometry(&Isometry3::from_parts(
            Translation3::new(d.next(-0.4, 0.4), d.next(-0.4, 0.4), d.next(-0.4, 0.4)),
            UnitQuaternion::from_euler_angles(
                d.next(-3.1, 3.1),
                d.next(-3.1, 3.1),
                d.next(-3.1, 3.1),
            ),
        ))
    }

    #[test]
    fn a_remembered_separating_axis_proves_only_what_parry_finds_and_gjk_asked_for_an_axis_agrees()
    {
        use crate::geometry::axis;
        use crate::geometry::primitives::V3;
        let mut d = Draw(0x5eed_0034);
        let (mut proved, mut tried, mut guessed) = (0, 0, 0);
        for i in 0..4000 {
            let (ka, kb) = ((i % 5) as u8, (i / 5 % 5) as u8);
            let (a, b) = (shape(ka, &mut d), shape(kb, &mut d));
            let (fa, fb) = (pose(&mut d), pose(&mut d));
            let (x, y) = (a.place(&fa), b.place(&fb));
            // half the pairs asked for an overlap (no clearance), half within a margin
            let overlap = i % 2 == 0;
            let margin = if overlap {
                1e-4
            } else {
                d.next(0.0005, 0.02) as f32
            };
            // the GJK query with its axis answers as the plain one
            let asked = if overlap {
                gjk_intersects(&x, &y)
            } else {
                gjk_within(&x, &y, margin)
            };
            let Some((near, found)) = asked else {
                continue;
            };
            let plain = if overlap {
                parry_intersects(&x, &y)
            } else {
                parry_within(&x, &y, margin)
            };
            assert_eq!(near, plain, "pair {i}");
            // the guessed direction between the cores proves only what parry finds
            if let Some(g) = axis::guess(&x, &y)
                && axis::separates(&x, &y, &g, margin)
            {
                guessed += 1;
                assert!(
                    parry_distance(&x, &y) > margin,
                    "pair {i}: the guess proved too much"
                );
                assert!(!plain, "pair {i}: the guess proved a pair parry calls near");
            }
            let Some(dir) = found else { continue };
            // the axis at the next step: the second shape moved a little
            let moved = Frame {
                rot: fb.rot,
                pos: fb.pos + V3::new(0.01, -0.02, 0.015) * (d.next(-1.0, 1.0) as f32),
            };
            let y2 = b.place(&moved);
            tried += 1;
            if axis::separates(&x, &y2, &dir, margin) {
                proved += 1;
                let true_distance = parry_distance(&x, &y2);
                assert!(
                    true_distance > margin,
                    "pair {i}: the axis proved more than {margin} but parry finds {true_distance}"
                );
                assert!(!parry_within(&x, &y2, margin), "pair {i}: GJK disagrees");
                assert!(
                    !parry_intersects(&x, &y2),
                    "pair {i}: parry finds an overlap"
                );
            }
        }
        assert!(
            tried > 500 && proved > tried / 4,
            "{proved} proved of {tried}"
        );
        assert!(
            guessed > 100,
            "only {guessed} pairs proved apart by the guess"
        );
    }

    #[test]
    fn lower_distances_never_exceed_the_true_distance() {
        let mut d = Draw(0x9e37_79b9_7f4a_7c15);
        let mut tighter = 0;
        for i in 0..20_000 {
            let (ka, kb) = ((i % 5) as u8, ((i / 5) % 5) as u8);
            let (a, b) = (shape(ka, &mut d), shape(kb, &mut d));
            let (x, y) = (a.place(&pose(&mut d)), b.place(&pose(&mut d)));
            let truth = parry_distance(&x, &y);
            let lower = lower_distance(&x, &y);
            let refined = refined_lower_distance(&x, &y).0;
            assert!(lower <= truth + 1e-5, "{ka}/{kb}: {lower} > {truth}");
            assert!(refined <= truth + 1e-5, "{ka}/{kb}: {refined} > {truth}");
            assert!(refined >= lower);
            if bound_is_loose(&x, &y) && refined > lower + 1e-3 {
                tighter += 1;
            }
        }
        // the refinement says more than the closed form somewhere
        assert!(tighter > 100, "{tighter}");
    }

    /// The continuous-time certificate settles a pair by the gap along its last witness
    /// direction only because that bound never exceeds the exact (refined) bound: a decision it
    /// makes is the one the exact bound makes. Checked on random pairs one small motion after
    /// the exact query that gave the direction, and that parry's distance through
    /// `gjk_distance` is bit for bit parry's own dispatch.
    #[test]
    fn a_witness_axis_never_bounds_the_distance_above_the_refined_bound() {
        let mut d = Draw(0x2545_f491_4f6c_dd1d);
        let (mut tried, mut close) = (0, 0);
        for i in 0..20_000 {
            let (ka, kb) = ((i % 5) as u8, ((i / 5) % 5) as u8);
            let (a, b) = (shape(ka, &mut d), shape(kb, &mut d));
            let (fa, fb) = (pose(&mut d), pose(&mut d));
            let (x, y) = (a.place(&fa), b.place(&fb));
            if let Some((dist, _)) = gjk_distance(&x, &y) {
                let own = with_parry(&x, |px, sx| {
                    with_parry(&y, |py, sy| {
                        query::distance(px, sx, py, sy).unwrap().distance
                    })
                });
                assert_eq!(dist.max(0.0).to_bits(), own.max(0.0).to_bits(), "pair {i}");
            }
            let (_, Some(axis)) = refined_lower_distance(&x, &y) else {
                continue;
            };
            let moved = Frame {
                rot: fb.rot,
                pos: fb.pos + V3::new(0.01, -0.02, 0.015) * (d.next(-1.0, 1.0) as f32),
            };
            let y2 = b.place(&moved);
            let Some(along) = axis_lower_distance(&x, &y2, &axis) else {
                continue;
            };
            let (refined, _) = refined_lower_distance(&x, &y2);
            tried += 1;
            assert!(along <= refined, "pair {i}: {along} > {refined}");
            if along > refined - 2e-3 {
                close += 1;
            }
        }
        // the axis bound is worth asking: mostly within 2 mm of the exact one
        assert!(
            tried > 5_000 && close > tried / 2,
            "{close} close of {tried}"
        );
    }

    /// Regression: `within` with a positive clearance once answered from the bounding shapes of
    /// exact shapes alone, so that two convex hulls centimetres apart counted as within a 4 mm
    /// contact distance (every start of a hull-drawn kuka7 problem beside a cuboid "collided").
    /// It must agree with the true distance (closed form, or parry's for exact shapes) wherever
    /// that is not within 1 mm of the clearance (parry's queries on a round shape and a hull
    /// disagree with each other by tenths of a millimetre).
    #[test]
    fn regression_within_a_clearance_is_the_shapes_distance_not_their_bounds() {
        let mut d = Draw(0x51_7cc1_b727_220a);
        let (mut near, mut far) = (0, 0);
        for i in 0..20_000 {
            let (ka, kb) = ((i % 5) as u8, ((i / 5) % 5) as u8);
            let (a, b) = (shape(ka, &mut d), shape(kb, &mut d));
            let (x, y) = (a.place(&pose(&mut d)), b.place(&pose(&mut d)));
            if ka == 3 || kb == 3 {
                continue; // parry's distances involving cylinders are off by millimetres
            }
            // the closed form is exact (parry's GJK is not, on capsules); parry's otherwise
            let truth = if bound_is_loose(&x, &y) {
                parry_distance(&x, &y)
            } else {
                lower_distance(&x, &y)
            };
            for clearance in [0.004f32, 0.05] {
                if (truth - clearance).abs() < 1e-3 {
                    continue;
                }
                let within_truth = truth <= clearance;
                assert_eq!(
                    within(&x, &y, clearance),
                    within_truth,
                    "{ka}/{kb} {truth} {clearance}"
                );
                if !within_truth && lower_distance(&x, &y) <= clearance {
                    far += 1; // the bounds alone would have said "within"
                }
                near += within_truth as usize;
            }
        }
        assert!(
            near > 100 && far > 100,
            "{near} within, {far} settled past the bounds"
        );
    }

    #[test]
    fn the_fast_intersection_test_agrees_with_parry() {
        // every kind against every kind, the containing-box test among the filters
        let mut d = Draw(0x2545_f491_4f6c_dd1d);
        let (mut hits, mut box_separated) = (0, 0);
        for i in 0..20_000 {
            let (ka, kb) = ((i % 5) as u8, ((i / 5) % 5) as u8);
            let (a, b) = (shape(ka, &mut d), shape(kb, &mut d));
            let (x, y) = (a.place(&pose(&mut d)), b.place(&pose(&mut d)));
            let truth = parry_intersects(&x, &y);
            assert_eq!(intersects(&x, &y), truth, "{ka}/{kb}");
            hits += truth as usize;
            if let (Some(p), Some(q)) = (outer_box(&x.kind), outer_box(&y.kind))
                && p.separated_from(&q)
            {
                assert!(!truth, "{ka}/{kb}: separated boxes, touching shapes");
                box_separated += 1;
            }
        }
        assert!(
            hits > 2_000 && box_separated > 500,
            "{hits} {box_separated}"
        );
    }
}

#[cfg(test)]
mod cylinders {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    use super::*;
    use crate::geometry::placed::LocalShape;
    use crate::geometry::primitives::V3;
    use crate::geometry::shape::{LinkShape, ShapeGeometry};

    /// Whether world point `p` lies inside the placed cylinder `c` (radius `r`, half-length `h`).
    fn inside(c: &PlacedShape<&ExactShape>, r: f32, h: f32, p: V3) -> bool {
        let ShapeKind::Exact(x) = &c.kind else {
            unreachable!("a cylinder is an exact shape")
        };
        let f = x.pose();
        let l: V3 = f.rot.transpose() * (p - f.pos); // parry's cylinder lies along y
        (l.x * l.x + l.z * l.z).sqrt() <= r && l.y.abs() <= h
    }

    /// Whether a point of a grid filling cylinder `a` lies inside cylinder `b`.
    fn grid_overlap(
        a: &PlacedShape<&ExactShape>,
        (ra, ha): (f32, f32),
        b: &PlacedShape<&ExactShape>,
        (rb, hb): (f32, f32),
    ) -> bool {
        let ShapeKind::Exact(x) = &a.kind else {
            unreachable!("a cylinder is an exact shape")
        };
        let f = x.pose();
        (0..48).any(|i| {
            (0..=40).any(|j| {
                (0..=12).any(|k| {
                    let (rr, th) = (
                        ra * k as f32 / 12.0,
                        i as f32 / 48.0 * std::f32::consts::TAU,
                    );
                    let p = f.point(&V3::new(
                        rr * th.cos(),
                        ha * (j as f32 / 20.0 - 1.0),
                        rr * th.sin(),
                    ));
                    inside(b, rb, hb, p)
                })
            })
        })
    }

    #[test]
    fn parry_intersection_test_calls_separate_cylinders_intersecting() {
        let mut seed = 12345u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut parry_wrong, mut ours_wrong) = (0, 0);
        for _ in 0..20_000 {
            // squat cylinders with nearly parallel axes, like the planar arms' joints
            let (ra, rb) = (0.02 + 0.1 * next(), 0.02 + 0.1 * next());
            let (ha, hb) = (ra * (0.8 + 0.4 * next()), rb * (0.8 + 0.4 * next()));
            let cylinder = |r: f64, h: f64| {
                LocalShape::compile(&LinkShape {
                    origin: Isometry3::identity(),
                    geometry: ShapeGeometry::Cylinder {
                        radius: r,
                        half_length: h,
                    },
                })
            };
            let (a, b) = (cylinder(ra, ha), cylinder(rb, hb));
            let mut pose = || {
                Frame::from_isometry(&Isometry3::from_parts(
                    Translation3::new(
                        0.3 * next() - 0.15,
                        0.3 * next() - 0.15,
                        0.3 * next() - 0.15,
                    ),
                    UnitQuaternion::from_euler_angles(0.6 * next(), 0.6 * next(), 6.0 * next()),
                ))
            };
            let (x, y) = (a.place(&pose()), b.place(&pose()));
            let raw = with_parry(&x, |px, sx| {
                with_parry(&y, |py, sy| {
                    query::intersection_test(px, sx, py, sy).map_or(true, |i| i.intersecting)
                })
            });
            let ours = parry_intersects(&x, &y);
            if raw == ours {
                continue;
            }
            let size = |r: f64, h: f64| (r as f32, h as f32);
            let truth = grid_overlap(&x, size(ra, ha), &y, size(rb, hb))
                || grid_overlap(&y, size(rb, hb), &x, size(ra, ha));
            parry_wrong += usize::from(raw != truth);
            ours_wrong += usize::from(ours != truth);
        }
        // parry's intersection test errs on some pairs; the distance-based answer does not
        assert!(parry_wrong > 0);
        assert_eq!(ours_wrong, 0);
    }
}

#[cfg(test)]
mod regression {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use parry3d::math::Vector;

    use super::*;
    use crate::geometry::placed::Frame;

    /// The largest gap between two point sets' convex hulls along any direction, searched
    /// over a spiral of directions and refined by coordinate steps: a lower bound on their
    /// distance (positive only where they are apart), independent of GJK.
    fn widest_gap(a: &[Vector], b: &[Vector]) -> f32 {
        let gap = |d: Vector| {
            let d = d.normalize();
            let far_a = a.iter().map(|p| d.dot(*p)).fold(f32::MIN, f32::max);
            let near_b = b.iter().map(|p| d.dot(*p)).fold(f32::MAX, f32::min);
            near_b - far_a
        };
        let n = 20_000;
        let mut best = (f32::MIN, Vector::X);
        for i in 0..n {
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f32 * 2.399_963;
            let d = Vector::new(r * phi.cos(), r * phi.sin(), z);
            let g = gap(d);
            if g > best.0 {
                best = (g, d);
            }
        }
        let mut step = 0.01f32;
        while step > 1e-7 {
            let before = best.0;
            for k in 0..6 {
                let mut e = Vector::ZERO;
                e[k / 2] = if k % 2 == 0 { step } else { -step };
                let d = (best.1 + e).normalize();
                let g = gap(d);
                if g > best.0 {
                    best = (g, d);
                }
            }
            if best.0 <= before {
                step *= 0.5;
            }
        }
        best.0
    }

    /// Regression: in the Panda workcell, the ego's `panda_hand` and the second Panda's
    /// `panda_link7` (convex hulls of 102 vertices each) lie at least 3.27 mm apart (parry
    /// 0.31's GJK distance says 5.34 mm: a stall), yet parry's intersection test called them
    /// intersecting (its GJK gave up when its bound stalled), so the contact test and the
    /// distance disagreed: the certificate trusted the gap, the sampled check reported a
    /// collision.
    #[test]
    fn regression_hulls_millimetres_apart_are_not_called_intersecting() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../dynaplan-scenario/fixtures/robots/franka_panda/panda.urdf");
        let mut options = crate::UrdfOptions::default();
        options.frozen.insert("panda_finger_joint1".into(), 0.02);
        let arm = crate::load_arm(path, &options).unwrap();
        let qa = [
            -0.6884278117875496,
            -0.06389008577706591,
            -0.0471663260573207,
            -1.9713738876128573,
            -0.1932129094335782,
            2.1210218438809254,
            0.7354607173099004,
        ];
        let qb = [0.5816949152542372, 0.4, 0.0, -1.6, 0.0, 2.0, 0.8];
        let base_b = Isometry3::from_parts(
            Translation3::new(1.1, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
        );
        let a = arm.placed_shapes(&qa, &Frame::from_isometry(&Isometry3::identity()));
        let b = arm.placed_shapes(&qb, &Frame::from_isometry(&base_b));
        let names = arm.chain().link_names();
        let link = |n: &str| names.iter().position(|l| l == n).unwrap();
        let (hand, link7) = (link("panda_hand"), link("panda_link7"));
        let x = &a.iter().find(|(l, _)| *l == hand).unwrap().1;
        let y = &b.iter().find(|(l, _)| *l == link7).unwrap().1;
        // the hulls' vertices in one frame, and a gap between them found without GJK
        let gap = with_gjk_pair(x, y, |_, pos12, (sx, _), (sy, _)| {
            let pa = sx.as_convex_polyhedron().unwrap().points().to_vec();
            let pb: Vec<Vector> = sy
                .as_convex_polyhedron()
                .unwrap()
                .points()
                .iter()
                .map(|p| *pos12 * *p)
                .collect();
            widest_gap(&pa, &pb)
        })
        .unwrap();
        assert!(gap > 0.003, "the hulls are apart: a gap of {gap} m");
        // parry's GJK says 5.34 mm here, a stall too: the distance is now bounded from below
        // (within a tenth of a millimetre of the widest gap)
        let d = distance(x, y);
        assert!(
            d > gap - 1e-4 && d < 0.006,
            "distance {d}, widest gap {gap}"
        );
        assert!(!intersects(x, y), "called intersecting {d} m apart");
        assert!(!within(x, y, 0.0));
        assert!(!within(x, y, 0.003));
        // the arms as a whole agree with their distance
        let (base_a, qa, qb) = (Isometry3::identity(), qa.to_vec(), qb.to_vec());
        let between = arm
            .distance_to_arm(&base_a, &qa, &arm, &base_b, &qb)
            .unwrap();
        assert!(between > 0.0);
        assert!(
            !arm.intersects_arm(&base_a, &qa, &arm, &base_b, &qb)
                .unwrap()
        );
    }

    /// The Panda workcell's ego and second Panda (base 1.1 m away, turned half round) at `qa`
    /// and `qb`: the two placed shapes of links `la` and `lb`.
    fn workcell_pair(
        qa: &[f64; 7],
        qb: &[f64; 7],
        la: &str,
        lb: &str,
        check: impl FnOnce(&PlacedShape<&ExactShape>, &PlacedShape<&ExactShape>),
    ) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../dynaplan-scenario/fixtures/robots/franka_panda/panda.urdf");
        let mut options = crate::UrdfOptions::default();
        options.frozen.insert("panda_finger_joint1".into(), 0.02);
        let arm = crate::load_arm(path, &options).unwrap();
        let base_b = Isometry3::from_parts(
            Translation3::new(1.1, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
        );
        let a = arm.placed_shapes(qa, &Frame::from_isometry(&Isometry3::identity()));
        let b = arm.placed_shapes(qb, &Frame::from_isometry(&base_b));
        let names = arm.chain().link_names();
        let link = |n: &str| names.iter().position(|l| l == n).unwrap();
        let x = &a.iter().find(|(l, _)| *l == link(la)).unwrap().1;
        let y = &b.iter().find(|(l, _)| *l == link(lb)).unwrap().1;
        check(x, y);
    }

    /// The hulls' vertices of a GJK pair in `x`'s frame.
    fn hull_points(
        x: &PlacedShape<&ExactShape>,
        y: &PlacedShape<&ExactShape>,
    ) -> (Vec<Vector>, Vec<Vector>) {
        with_gjk_pair(x, y, |_, pos12, (sx, _), (sy, _)| {
            let pa = sx.as_convex_polyhedron().unwrap().points().to_vec();
            let pb = sy
                .as_convex_polyhedron()
                .unwrap()
                .points()
                .iter()
                .map(|p| *pos12 * *p)
                .collect();
            (pa, pb)
        })
        .unwrap()
    }

    /// Regression: in the Panda workcell the ego's `panda_rightfinger` (18 hull vertices) and
    /// the second Panda's `panda_link6` (259) lie 4.235 mm apart (Frank–Wolfe on the vertex
    /// sets, checked with NumPy), but parry 0.31's GJK stalls on witnesses 5.853 mm apart and
    /// its intersection test calls the pair touching (a replanned run "collided" there). The
    /// pair is apart by our bounds, which agree with the widest gap found without GJK.
    #[test]
    fn regression_a_stalled_gjk_is_not_taken_for_a_contact() {
        let qa = [
            -0.9550964706871615,
            -0.38378297746997736,
            0.2693544048753803,
            -1.8762180226192702,
            0.24137412264425212,
            1.6933062720559766,
            0.940927930269911,
        ];
        let qb = [0.35593220338983045, 0.4, 0.0, -1.6, 0.0, 2.0, 0.8];
        workcell_pair(&qa, &qb, "panda_rightfinger", "panda_link6", |x, y| {
            let (pa, pb) = hull_points(x, y);
            let gap = widest_gap(&pa, &pb);
            assert!(gap > 0.004, "the hulls are apart: a gap of {gap} m");
            assert!(!intersects(x, y));
            let start = crate::geometry::axis::guess(x, y).unwrap();
            let (lower, upper, axis) = distance_bounds(x, y, &start).unwrap();
            assert!(
                lower <= gap + 1e-6 && upper >= gap - 1e-6,
                "{lower}..{upper} vs {gap}"
            );
            assert!(upper - lower < 1e-4, "{lower}..{upper}");
            assert!(crate::geometry::axis::gap(x, y, &axis).unwrap() >= lower - 1e-7);
        });
    }

    /// How often parry's GJK distance stalls between the iiwa's hulls, and by how much it then
    /// overstates the distance: where the gap along its witnesses falls short of it beyond
    /// 0.1 mm + 0.5 % (GJK's own tolerance), Frank–Wolfe's bounds are asked, and must hold
    /// (their lower bound never above their upper one, nor above parry's distance). Regression
    /// for the overstatement itself: the refined lower bound and `distance` never exceed the
    /// bounds' upper one, and a clearance between it and parry's distance is `within`. Prints the
    /// counts `docs/benchmarks.md` quotes (`cargo test --release -p dynaplan-robot --lib
    /// stalls -- --nocapture`).
    #[test]
    fn parry_stalls_on_the_iiwa_hulls_are_bounded_by_distance_bounds() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../dynaplan-scenario/fixtures/robots/kuka_iiwa/model.urdf");
        let arm = crate::load_arm(path, &crate::UrdfOptions::default()).unwrap();
        let chain = arm.chain();
        let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
        let mut draw = super::tests::Draw(0x005e_ed0f_57a1);
        let base_b = Isometry3::translation(0.5, 0.1, 0.0);
        let (mut asked, mut stalled, mut worst) = (0usize, 0usize, 0.0f32);
        let mut overstated = 0usize;
        for _ in 0..2000 {
            let q = |d: &mut super::tests::Draw| -> Vec<f64> {
                lo.iter().zip(&hi).map(|(a, b)| d.next(*a, *b)).collect()
            };
            let (qa, qb) = (q(&mut draw), q(&mut draw));
            let a = arm.placed_shapes(&qa, &Frame::from_isometry(&Isometry3::identity()));
            let b = arm.placed_shapes(&qb, &Frame::from_isometry(&base_b));
            for (_, x) in &a {
                for (_, y) in &b {
                    let Some((d, Some(axis))) = gjk_distance(x, y) else {
                        continue;
                    };
                    if !(d > 0.0 && d < 0.1) {
                        continue;
                    }
                    asked += 1;
                    let g = crate::geometry::axis::gap(x, y, &axis).unwrap();
                    if gjk_converged(d, g) {
                        continue;
                    }
                    stalled += 1;
                    let (lower, upper, _) = distance_bounds(x, y, &axis).unwrap();
                    assert!(
                        lower <= upper + 1e-6 && lower <= d + 1e-6,
                        "{lower} {upper} {d}"
                    );
                    worst = worst.max(d - upper);
                    // what the checks take for the distance never exceeds it (the bounds'
                    // upper one is at least the distance)
                    let (refined, _) = refined_lower_distance(x, y);
                    let told = distance(x, y);
                    assert!(refined <= upper + 1e-6, "refined {refined} > {upper}");
                    assert!(told <= upper + 1e-6, "distance {told} > {upper}");
                    if d - upper > 1e-3 {
                        // a clearance between the true distance and parry's stalled one
                        overstated += 1;
                        let c = 0.5 * (upper + d);
                        assert!(within(x, y, c), "{upper} ≤ {c} < parry's {d}: not within");
                    }
                }
            }
        }
        assert!(asked > 1000, "{asked} distances asked");
        // the pairs where trusting parry's distance would have taken a contact for a clearance
        assert!(
            overstated > 10,
            "{overstated} overstated by over a millimetre"
        );
        eprintln!(
            "{stalled} of {asked} GJK distances under 10 cm stalled; parry's overstated the \
             bounds' upper one by up to {:.3} mm ({overstated} by over 1 mm)",
            worst * 1e3
        );
    }
}
