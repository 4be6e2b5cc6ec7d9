//! The specialised narrow phase: exact closest distances between segments (capsules and balls)
//! and between a segment and a box, in `f32`.
//!
//! These are the hot shape pairs of every collision check (capsule–capsule costs ≈ 30 ns here,
//! parry's general test ≈ 300 ns). They are property-tested against parry3d, which stays the
//! reference and handles every other pair.

use nalgebra::{Matrix3, Vector3};

/// A 3-vector in the collision model's precision.
pub type V3 = Vector3<f32>;
/// A 3×3 matrix in the collision model's precision.
pub type M3 = Matrix3<f32>;

/// An axis-aligned bounding box, the broad phase of every pair test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: V3,
    /// Largest corner.
    pub max: V3,
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::merge`]).
    pub const EMPTY: Aabb = Aabb {
        min: V3::new(f32::INFINITY, f32::INFINITY, f32::INFINITY),
        max: V3::new(f32::NEG_INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY),
    };

    /// Whether the two boxes overlap (touching counts).
    #[inline]
    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.x <= other.max.x
            && other.min.x <= self.max.x
            && self.min.y <= other.max.y
            && other.min.y <= self.max.y
            && self.min.z <= other.max.z
            && other.min.z <= self.max.z
    }

    /// The smallest box holding both.
    #[inline]
    pub fn merge(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }
}

/// A segment swept by a ball: a capsule, or a ball when `a == b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Round {
    /// First end of the core segment.
    pub a: V3,
    /// Second end of the core segment.
    pub b: V3,
    /// Radius of the swept ball.
    pub r: f32,
}

impl Round {
    /// The shape's bounding box.
    #[inline]
    pub fn aabb(&self) -> Aabb {
        let r = V3::repeat(self.r);
        Aabb {
            min: self.a.inf(&self.b) - r,
            max: self.a.sup(&self.b) + r,
        }
    }
}

/// An oriented box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// Centre in world coordinates.
    pub center: V3,
    /// Rotation whose columns are the box axes in world coordinates.
    pub rot: M3,
    /// Half extents along the box axes.
    pub half: V3,
}

impl Obb {
    /// The box's bounding box.
    #[inline]
    pub fn aabb(&self) -> Aabb {
        let ext = self.rot.abs() * self.half;
        Aabb {
            min: self.center - ext,
            max: self.center + ext,
        }
    }
}

impl Obb {
    /// Whether the two boxes are separated by one of the 15 axes of the separating-axis test
    /// with a margin of `1e-5 · (1 + scale)` metres, so that rounding never declares touching
    /// boxes separated. `false` means they may overlap.
    pub fn separated_from(&self, other: &Obb) -> bool {
        let (ra, rb) = (&self.rot, &other.rot);
        // `other`'s axes in `self`'s frame, and the centre offset in `self`'s frame
        let r = ra.transpose() * rb;
        let t = ra.transpose() * (other.center - self.center);
        let eps = 1e-5 * (1.0 + self.half.max() + other.half.max() + t.abs().max());
        let abs_r = r.abs().add_scalar(1e-6);
        let (a, b) = (self.half, other.half);
        for i in 0..3 {
            let rb_i = b.x * abs_r[(i, 0)] + b.y * abs_r[(i, 1)] + b.z * abs_r[(i, 2)];
            if t[i].abs() > a[i] + rb_i + eps {
                return true;
            }
        }
        for j in 0..3 {
            let ra_j = a.x * abs_r[(0, j)] + a.y * abs_r[(1, j)] + a.z * abs_r[(2, j)];
            let tj = t.x * r[(0, j)] + t.y * r[(1, j)] + t.z * r[(2, j)];
            if tj.abs() > ra_j + b[j] + eps {
                return true;
            }
        }
        for i in 0..3 {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            for j in 0..3 {
                let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
                let ra_ = a[i1] * abs_r[(i2, j)] + a[i2] * abs_r[(i1, j)];
                let rb_ = b[j1] * abs_r[(i, j2)] + b[j2] * abs_r[(i, j1)];
                let d = (t[i2] * r[(i1, j)] - t[i1] * r[(i2, j)]).abs();
                if d > ra_ + rb_ + eps {
                    return true;
                }
            }
        }
        false
    }
}

#[inline]
fn clamp01(x: f32) -> f32 {
    x.clamp(0.0, 1.0)
}

/// Squared distance between segments `[p1, q1]` and `[p2, q2]` (either may be a point).
#[inline]
pub fn segment_segment_distance_sq(p1: V3, q1: V3, p2: V3, q2: V3) -> f32 {
    let (c1, c2) = segment_segment_closest(p1, q1, p2, q2);
    (c1 - c2).norm_squared()
}

/// The closest points of segments `[p1, q1]` and `[p2, q2]` (either may be a point), one on
/// each.
#[inline(always)]
pub fn segment_segment_closest(p1: V3, q1: V3, p2: V3, q2: V3) -> (V3, V3) {
    const EPS: f32 = 1e-12;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return (p1, p2);
    }
    if a <= EPS {
        s = 0.0;
        t = clamp01(f / e);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = clamp01(-c / a);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            // Nearly parallel segments: any s works for the infinite lines; start from s = 0 and
            // let the clamping below find the closest pair.
            let s0 = if denom > 1e-6 * a * e {
                clamp01((b * f - c * e) / denom)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = clamp01(-c / a);
            } else if t0 > 1.0 {
                t = 1.0;
                s = clamp01((b - c) / a);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    (p1 + d1 * s, p2 + d2 * t)
}

/// Squared distance from point `p` to the box `[-half, half]` (zero inside).
#[inline]
pub fn point_box_distance_sq(p: V3, half: V3) -> f32 {
    let mut d = 0.0;
    for i in 0..3 {
        let excess = p[i].abs() - half[i];
        if excess > 0.0 {
            d += excess * excess;
        }
    }
    d
}

/// Squared distance between segment `[p0, p1]` and the origin-centred box `[-half, half]`.
///
/// The squared distance along the segment is a convex piecewise quadratic in the segment
/// parameter, with pieces separated where the segment crosses a slab plane. Each piece is
/// minimised in closed form and the true distance evaluated there: exact up to rounding.
pub fn segment_box_distance_sq(p0: V3, p1: V3, half: V3) -> f32 {
    let d = p1 - p0;
    let mut breaks = [0.0f32; 8];
    let mut n = 1;
    breaks[0] = 0.0;
    for i in 0..3 {
        if d[i] != 0.0 {
            for bound in [-half[i], half[i]] {
                let s = (bound - p0[i]) / d[i];
                if s > 0.0 && s < 1.0 {
                    breaks[n] = s;
                    n += 1;
                }
            }
        }
    }
    breaks[n] = 1.0;
    n += 1;
    let breaks = &mut breaks[..n];
    // insertion sort of at most 8 values
    for i in 1..breaks.len() {
        let mut j = i;
        while j > 0 && breaks[j - 1] > breaks[j] {
            breaks.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut best = point_box_distance_sq(p0, half).min(point_box_distance_sq(p1, half));
    for w in breaks.windows(2) {
        let (s0, s1) = (w[0], w[1]);
        if s1 <= s0 {
            continue;
        }
        let mid = 0.5 * (s0 + s1);
        let (mut qa, mut qb) = (0.0f32, 0.0f32);
        for i in 0..3 {
            let x = p0[i] + mid * d[i];
            let e = if x > half[i] {
                p0[i] - half[i]
            } else if x < -half[i] {
                p0[i] + half[i]
            } else {
                continue;
            };
            qa += d[i] * d[i];
            qb += 2.0 * d[i] * e;
        }
        if qa > 0.0 {
            let s = (-qb / (2.0 * qa)).clamp(s0, s1);
            best = best.min(point_box_distance_sq(p0 + d * s, half));
        } else {
            // constant on this piece: the inside of every slab it crosses
            best = best.min(point_box_distance_sq(p0 + d * mid, half));
        }
    }
    best
}

/// Squared distance between the core segment of `round` and the box `obb` (radius not removed).
#[inline]
pub fn round_box_core_distance_sq(round: &Round, obb: &Obb) -> f32 {
    let rt = obb.rot.transpose();
    let a = rt * (round.a - obb.center);
    let b = rt * (round.b - obb.center);
    segment_box_distance_sq(a, b, obb.half)
}

/// Whether two round shapes overlap (touching counts).
#[inline]
pub fn round_round_intersect(x: &Round, y: &Round) -> bool {
    let rr = x.r + y.r;
    segment_segment_distance_sq(x.a, x.b, y.a, y.b) <= rr * rr
}

/// Distance between two round shapes, zero when they overlap.
#[inline]
pub fn round_round_distance(x: &Round, y: &Round) -> f32 {
    (segment_segment_distance_sq(x.a, x.b, y.a, y.b).sqrt() - x.r - y.r).max(0.0)
}

/// Whether two round shapes are more than `gap` (≥ 0) apart: [`round_round_distance`]` > gap`
/// without its square root.
#[inline]
pub fn round_round_apart(x: &Round, y: &Round, gap: f32) -> bool {
    let reach = x.r + y.r + gap;
    segment_segment_distance_sq(x.a, x.b, y.a, y.b) > reach * reach
}

/// Whether a round shape and a box are more than `gap` (≥ 0) apart:
/// [`round_box_distance`]` > gap` without its square root.
#[inline]
pub fn round_box_apart(x: &Round, obb: &Obb, gap: f32) -> bool {
    let reach = x.r + gap;
    round_box_core_distance_sq(x, obb) > reach * reach
}

/// Whether a round shape and a box overlap (touching counts).
#[inline]
pub fn round_box_intersect(x: &Round, obb: &Obb) -> bool {
    round_box_core_distance_sq(x, obb) <= x.r * x.r
}

/// Distance between a round shape and a box, zero when they overlap.
#[inline]
pub fn round_box_distance(x: &Round, obb: &Obb) -> f32 {
    (round_box_core_distance_sq(x, obb).sqrt() - x.r).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::narrow;
    use crate::geometry::placed::ExactShape;
    use crate::geometry::placed::{PlacedShape, ShapeKind};
    use nalgebra::{Rotation3, Unit};
    use proptest::prelude::*;
    use std::sync::Arc;

    fn v(x: f32, y: f32, z: f32) -> V3 {
        V3::new(x, y, z)
    }

    #[test]
    fn parallel_segments_distance() {
        let d = segment_segment_distance_sq(
            v(0., 0., 0.),
            v(1., 0., 0.),
            v(0.5, 1., 0.),
            v(2., 1., 0.),
        );
        assert!((d - 1.0).abs() < 1e-6);
        // collinear, disjoint
        let d =
            segment_segment_distance_sq(v(0., 0., 0.), v(1., 0., 0.), v(3., 0., 0.), v(4., 0., 0.));
        assert!((d - 4.0).abs() < 1e-6);
    }

    #[test]
    fn crossing_segments_touch() {
        let d = segment_segment_distance_sq(
            v(-1., 0., 0.),
            v(1., 0., 0.),
            v(0., -1., 0.),
            v(0., 1., 0.),
        );
        assert!(d < 1e-12);
    }

    #[test]
    fn point_segments_degenerate() {
        let d =
            segment_segment_distance_sq(v(0., 0., 0.), v(0., 0., 0.), v(0., 3., 4.), v(0., 3., 4.));
        assert!((d - 25.0).abs() < 1e-5);
        let d = segment_segment_distance_sq(
            v(0., 0., 0.),
            v(0., 0., 0.),
            v(-1., 1., 0.),
            v(1., 1., 0.),
        );
        assert!((d - 1.0).abs() < 1e-6);
    }

    #[test]
    fn segment_box_hand_cases() {
        let h = v(1., 1., 1.);
        // through the box
        assert_eq!(
            segment_box_distance_sq(v(-3., 0., 0.), v(3., 0., 0.), h),
            0.0
        );
        // parallel to a face, 1 away
        assert!((segment_box_distance_sq(v(-3., 2., 0.), v(3., 2., 0.), h) - 1.0).abs() < 1e-6);
        // passing an edge diagonally: closest to the edge x = 1, y = 1
        let d = segment_box_distance_sq(v(3., 1., -5.), v(1., 3., 5.), h);
        assert!((d - 2.0).abs() < 1e-5, "{d}");
        // towards a corner, stopping short
        let d = segment_box_distance_sq(v(5., 5., 5.), v(2., 2., 2.), h);
        assert!((d - 3.0).abs() < 1e-5, "{d}");
    }

    fn arb_point() -> impl Strategy<Value = V3> {
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| v(x, y, z))
    }

    fn arb_round() -> impl Strategy<Value = Round> {
        (arb_point(), arb_point(), 0.01f32..0.3, any::<bool>()).prop_map(|(a, b, r, ball)| Round {
            a,
            b: if ball { a } else { b },
            r,
        })
    }

    fn arb_obb() -> impl Strategy<Value = Obb> {
        (
            arb_point(),
            arb_point(),
            -3.0f32..3.0,
            (0.05f32..0.5, 0.05f32..0.5, 0.05f32..0.5),
        )
            .prop_map(|(center, axis, angle, (hx, hy, hz))| {
                let axis = if axis.norm() < 1e-3 {
                    v(0., 0., 1.)
                } else {
                    axis
                };
                Obb {
                    center,
                    rot: Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).into_inner(),
                    half: v(hx, hy, hz),
                }
            })
    }

    fn placed(kind: ShapeKind<Arc<ExactShape>>) -> PlacedShape<Arc<ExactShape>> {
        let aabb = match &kind {
            ShapeKind::Round(r) => r.aabb(),
            ShapeKind::Box(b) => b.aabb(),
            ShapeKind::Exact(e) => e.outer.aabb(),
        };
        PlacedShape { aabb, kind }
    }

    /// Boundary band in which parry's boolean answer may differ from the exact one.
    const PARRY_TOLERANCE: f32 = 1e-3;
    /// parry's `distance` is GJK-based: errors up to ≈ 7e-3 m were seen on capsule pairs here
    /// (brute force agreed with ours), so distances are compared loosely and exactly by
    /// brute force below.
    const PARRY_DISTANCE_TOLERANCE: f32 = 2e-2;

    /// Minimum over a grid of point pairs: an upper bound within `grid error` of the truth.
    fn brute_force_segment_distance(p1: V3, q1: V3, p2: V3, q2: V3, n: usize) -> f32 {
        let mut best = f32::INFINITY;
        for i in 0..=n {
            let a = p1 + (q1 - p1) * (i as f32 / n as f32);
            for j in 0..=n {
                let b = p2 + (q2 - p2) * (j as f32 / n as f32);
                best = best.min((a - b).norm());
            }
        }
        best
    }

    fn brute_force_segment_box_distance(p0: V3, p1: V3, half: V3, n: usize) -> f32 {
        (0..=n)
            .map(|i| point_box_distance_sq(p0 + (p1 - p0) * (i as f32 / n as f32), half).sqrt())
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn regression_parry_capsule_distance_is_approximate() {
        // brute force over 1500² point pairs gives 0.442628 for this pair; ours must match it
        let x = Round {
            a: v(-0.50259084, -0.17156102, -0.68970114),
            b: v(0.9330357, 0.41793555, 0.302995),
            r: 0.283521,
        };
        let y = Round {
            a: v(-0.20933987, 0.0, 0.5697573),
            b: v(-0.5990374, -0.31075755, 0.086404674),
            r: 0.01,
        };
        assert!((round_round_distance(&x, &y) - 0.442628).abs() < 2e-6);
    }

    #[test]
    fn regression_parry_capsule_box_intersection_tolerance() {
        // An iiwa wrist capsule 0.83 mm from a cuboid (brute force in f64 over 20 000 points of
        // the core segment: 0.000826 m). parry's GJK intersection test reports contact here; the
        // closed form must not.
        let capsule = Round {
            a: v(-0.397_926_85, -0.232_310_8, 0.930_284_7),
            b: v(-0.415_837_63, -0.155_506_55, 0.948_759_3),
            r: 0.06,
        };
        let cuboid = Obb {
            center: v(-0.2, -0.3, 1.1),
            rot: M3::identity(),
            half: v(0.2, 0.1, 0.1),
        };
        let d = round_box_distance(&capsule, &cuboid);
        assert!((d - 0.000_826).abs() < 2e-5, "{d}");
        assert!(!round_box_intersect(&capsule, &cuboid));
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 1000,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn round_round_matches_parry(x in arb_round(), y in arb_round()) {
            let px = placed(ShapeKind::Round(x));
            let py = placed(ShapeKind::Round(y));
            let ours = round_round_distance(&x, &y);
            let parry = narrow::parry_distance(&px, &py);
            prop_assert!((ours - parry).abs() < PARRY_DISTANCE_TOLERANCE, "ours {ours} parry {parry}");
            let n = 300;
            let brute = brute_force_segment_distance(x.a, x.b, y.a, y.b, n) - x.r - y.r;
            let grid = ((x.b - x.a).norm() + (y.b - y.a).norm()) / n as f32;
            prop_assert!(ours <= brute.max(0.0) + 1e-5, "ours {ours} brute {brute}");
            prop_assert!(ours >= brute.max(0.0) - grid - 1e-5, "ours {ours} brute {brute}");
            // away from the boundary, the boolean answers agree
            let core = segment_segment_distance_sq(x.a, x.b, y.a, y.b).sqrt();
            if (core - x.r - y.r).abs() > PARRY_TOLERANCE {
                prop_assert_eq!(round_round_intersect(&x, &y), narrow::parry_intersects(&px, &py));
            }
        }

        #[test]
        fn apart_without_a_square_root_agrees_with_the_distances(
            x in arb_round(),
            y in arb_round(),
            b in arb_obb(),
            gap in 0.0f32..0.1,
        ) {
            // away from the boundary, where rounding cannot tell them apart
            let d = round_round_distance(&x, &y);
            if (d - gap).abs() > 1e-5 {
                prop_assert_eq!(round_round_apart(&x, &y, gap), d > gap);
            }
            let d = round_box_distance(&x, &b);
            if (d - gap).abs() > 1e-5 {
                prop_assert_eq!(round_box_apart(&x, &b, gap), d > gap);
            }
        }

        #[test]
        fn round_box_matches_parry(x in arb_round(), b in arb_obb()) {
            let px = placed(ShapeKind::Round(x));
            let pb = placed(ShapeKind::Box(b));
            let ours = round_box_distance(&x, &b);
            let parry = narrow::parry_distance(&px, &pb);
            prop_assert!((ours - parry).abs() < PARRY_DISTANCE_TOLERANCE, "ours {ours} parry {parry}");
            let rt = b.rot.transpose();
            let (la, lb) = (rt * (x.a - b.center), rt * (x.b - b.center));
            let n = 3000;
            let brute = brute_force_segment_box_distance(la, lb, b.half, n) - x.r;
            let grid = (x.b - x.a).norm() / n as f32;
            prop_assert!(ours <= brute.max(0.0) + 1e-5, "ours {ours} brute {brute}");
            prop_assert!(ours >= brute.max(0.0) - grid - 1e-5, "ours {ours} brute {brute}");
            let core = round_box_core_distance_sq(&x, &b).sqrt();
            if (core - x.r).abs() > PARRY_TOLERANCE {
                prop_assert_eq!(round_box_intersect(&x, &b), narrow::parry_intersects(&px, &pb));
            }
        }

        #[test]
        fn distances_are_symmetric(x in arb_round(), y in arb_round(), b in arb_obb()) {
            let (dxy, dyx) = (
                segment_segment_distance_sq(x.a, x.b, y.a, y.b),
                segment_segment_distance_sq(y.a, y.b, x.a, x.b),
            );
            prop_assert!((dxy - dyx).abs() <= 1e-6 * (1.0 + dxy), "{dxy} vs {dyx}");
            let px = placed(ShapeKind::Round(x));
            let pb = placed(ShapeKind::Box(b));
            prop_assert_eq!(narrow::distance(&px, &pb), narrow::distance(&pb, &px));
            prop_assert_eq!(narrow::intersects(&px, &pb), narrow::intersects(&pb, &px));
        }

        #[test]
        fn aabb_contains_shape(x in arb_round(), b in arb_obb()) {
            // every point of the core segment lies inside the box shrunk by the radius
            let bb = x.aabb();
            for s in [0.0f32, 0.3, 1.0] {
                let p = x.a + (x.b - x.a) * s;
                prop_assert!((0..3).all(|i| p[i] - x.r >= bb.min[i] - 1e-6 && p[i] + x.r <= bb.max[i] + 1e-6));
            }
            let ob = b.aabb();
            for corner in 0..8 {
                let sign = |bit: usize| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
                let local = v(sign(0) * b.half.x, sign(1) * b.half.y, sign(2) * b.half.z);
                let p = b.rot * local + b.center;
                prop_assert!((0..3).all(|i| p[i] >= ob.min[i] - 1e-5 && p[i] <= ob.max[i] + 1e-5));
            }
        }
    }
}
