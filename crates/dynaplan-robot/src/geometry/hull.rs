//! Support points of convex hulls by hill climbing over their vertex graph.
//!
//! parry's `ConvexPolyhedron` answers GJK's support queries by scanning every vertex; the
//! iiwa's and the Panda's link hulls have hundreds, and on the kuka presets that scan was more
//! than half of all planning time. On a convex polytope a linear function has no local maximum
//! on the vertex graph that is not global, so walking from a good seed to the best neighbour
//! until none is better finds the same maximum after a few dozen dot products. Ties are broken
//! toward the lowest vertex index, as parry's scan breaks them, so that GJK sees the very same
//! support points and returns the very same answers.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use parry3d::math::Vector;
use parry3d::shape::{ConvexPolyhedron, SupportMap};

use super::primitives::{Round, V3};

/// Cells per edge of a cube face in the map of directions to their support vertices that
/// seeds each climb (6 · 8 · 8 directions).
const MAP_CELLS: usize = 8;

/// Below this many vertices a scan is as fast as a climb.
const SCAN_BELOW: usize = 24;

/// A convex hull's vertices with their adjacency, answering support queries by hill climbing.
#[derive(Debug, Clone)]
pub struct ClimbingHull {
    points: Vec<Vector>,
    /// Neighbours of vertex `i`: `neighbours[starts[i]..starts[i + 1]]`.
    starts: Vec<u32>,
    neighbours: Vec<u32>,
    /// The support vertex of the centre direction of each cell of a cube map
    /// ([`MAP_CELLS`]² cells on each of the six faces): where a climb along a direction in that
    /// cell starts, a step or two from its end.
    seeds: Vec<u32>,
}

impl ClimbingHull {
    /// The climbing form of `hull`'s vertices, `None` for a hull too small to gain from it.
    pub fn new(hull: &ConvexPolyhedron) -> Option<ClimbingHull> {
        let points = hull.points().to_vec();
        if points.len() < SCAN_BELOW {
            return None;
        }
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for e in hull.edges() {
            let [a, b] = e.vertices;
            if a == b || a as usize >= points.len() || b as usize >= points.len() {
                continue;
            }
            lists[a as usize].push(b);
            lists[b as usize].push(a);
        }
        let mut starts = Vec::with_capacity(points.len() + 1);
        let mut neighbours = Vec::new();
        starts.push(0u32);
        for l in &mut lists {
            l.sort_unstable();
            l.dedup();
            neighbours.extend_from_slice(l);
            starts.push(neighbours.len() as u32);
        }
        // a vertex without neighbours would stop every climb that reaches it: scan instead
        if starts.windows(2).any(|w| w[0] == w[1]) {
            return None;
        }
        let seeds = (0..6 * MAP_CELLS * MAP_CELLS)
            .map(|cell| scan(cell_direction(cell), &points) as u32)
            .collect();
        Some(ClimbingHull {
            points,
            starts,
            neighbours,
            seeds,
        })
    }

    /// The index of the vertex farthest along `dir`, the lowest such index where several tie:
    /// what a scan of every vertex returns.
    pub fn support_id(&self, dir: Vector) -> usize {
        let p = &self.points;
        // the seed of the direction's cell
        let mut at = self.seeds[direction_cell(dir)] as usize;
        let mut best = p[at].dot(dir);
        // steepest ascent
        loop {
            let (mut next, mut next_dot) = (at, best);
            let mut tie = false;
            for &n in self.around(at) {
                let d = p[n as usize].dot(dir);
                if d > next_dot {
                    (next, next_dot) = (n as usize, d);
                }
                tie |= d == best;
            }
            if next == at {
                return if tie {
                    self.lowest_tied(at, best, dir)
                } else {
                    at
                };
            }
            (at, best) = (next, next_dot);
        }
    }

    /// The lowest index among the vertices reached from `at` through vertices as far along
    /// `dir` as it (`best`): the maximum's face or edge, where a scan takes the first vertex.
    #[cold]
    fn lowest_tied(&self, at: usize, best: f32, dir: Vector) -> usize {
        let mut seen = vec![at as u32];
        let mut todo = vec![at as u32];
        while let Some(v) = todo.pop() {
            for &n in self.around(v as usize) {
                if self.points[n as usize].dot(dir) == best && !seen.contains(&n) {
                    seen.push(n);
                    todo.push(n);
                }
            }
        }
        seen.into_iter().min().map_or(at, |i| i as usize)
    }

    /// The neighbours of vertex `i`.
    fn around(&self, i: usize) -> &[u32] {
        &self.neighbours[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}

impl SupportMap for ClimbingHull {
    #[inline]
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.points[self.support_id(dir)]
    }
}

/// The cell of the cube map a direction falls in: the face of its largest coordinate, then
/// the other two coordinates over it on a [`MAP_CELLS`]² grid (a zero or non-finite direction
/// falls in some cell: the climb finds the answer from any vertex).
#[inline]
fn direction_cell(d: Vector) -> usize {
    let a = d.abs();
    let (axis, u, v, m) = if a.x >= a.y && a.x >= a.z {
        (0, d.y, d.z, d.x)
    } else if a.y >= a.z {
        (1, d.z, d.x, d.y)
    } else {
        (2, d.x, d.y, d.z)
    };
    let face = 2 * axis + usize::from(m < 0.0);
    let n = MAP_CELLS as f32;
    let cell = |c: f32| {
        let x = ((c / m.abs() + 1.0) * 0.5 * n) as usize; // NaN and negatives cast to 0
        x.min(MAP_CELLS - 1)
    };
    (face * MAP_CELLS + cell(u)) * MAP_CELLS + cell(v)
}

/// The centre direction of cube-map cell `cell` (the inverse of [`direction_cell`]).
fn cell_direction(cell: usize) -> Vector {
    let (face, i, j) = (
        cell / (MAP_CELLS * MAP_CELLS),
        cell / MAP_CELLS % MAP_CELLS,
        cell % MAP_CELLS,
    );
    let c = |k: usize| (k as f32 + 0.5) / MAP_CELLS as f32 * 2.0 - 1.0;
    let (u, v) = (c(i), c(j));
    let m = if face % 2 == 0 { 1.0 } else { -1.0 };
    match face / 2 {
        0 => Vector::new(m, u, v),
        1 => Vector::new(v, m, u),
        _ => Vector::new(u, v, m),
    }
}

/// The first vertex farthest along `dir` (parry's scan).
fn scan(dir: Vector, points: &[Vector]) -> usize {
    let mut best = 0;
    let mut best_dot = points[0].dot(dir);
    for (i, p) in points.iter().enumerate().skip(1) {
        let d = p.dot(dir);
        if d > best_dot {
            best_dot = d;
            best = i;
        }
    }
    best
}

/// Round shapes fitted to a hull along its principal axis, in the hull's frame: a capsule that
/// contains every vertex (so the hull), and a capsule inside every face's plane (so inside the
/// hull), `None` when no such capsule has a positive radius. Much tighter than a bounding
/// sphere for the elongated links of an arm: most pairs are then decided without GJK.
pub(crate) fn fitted_capsules(hull: &ConvexPolyhedron) -> (Round, Option<Round>) {
    let pts: Vec<Vector3<f64>> = hull
        .points()
        .iter()
        .map(|p| Vector3::new(p.x as f64, p.y as f64, p.z as f64))
        .collect();
    let c = pts.iter().sum::<Vector3<f64>>() / pts.len() as f64;
    let cov = pts
        .iter()
        .fold(Matrix3::zeros(), |m, p| m + (p - c) * (p - c).transpose());
    let eig = SymmetricEigen::new(cov);
    let u = eig.eigenvectors.column(eig.eigenvalues.imax()).normalize();
    let along: Vec<f64> = pts.iter().map(|p| (p - c).dot(&u)).collect();
    let (lo, hi) = along
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let radial = pts
        .iter()
        .zip(&along)
        .map(|(p, t)| (p - c - u * *t).norm())
        .fold(0.0, f64::max);
    // the outer core: the axis less the radius at both ends
    let (a, b) = if hi - lo > 2.0 * radial {
        (lo + radial, hi - radial)
    } else {
        ((lo + hi) / 2.0, (lo + hi) / 2.0)
    };
    let (oa, ob) = (c + u * a, c + u * b);
    let reach = pts
        .iter()
        .map(|p| segment_point_distance(&oa, &ob, p))
        .fold(0.0, f64::max);
    let outer = Round {
        a: v3(&oa),
        b: v3(&ob),
        // grown against rounding, as the bounding boxes are
        r: (reach * (1.0 + 1e-6) + 1e-6) as f32,
    };
    (outer, inner_capsule(hull, &c, &u, (lo, hi)))
}

/// The largest of a few capsules on the axis `c + t u` (`t` in a shrinking part of `lo..hi`)
/// that keep inside every face's plane.
fn inner_capsule(
    hull: &ConvexPolyhedron,
    c: &Vector3<f64>,
    u: &Vector3<f64>,
    (lo, hi): (f64, f64),
) -> Option<Round> {
    let pts = hull.points();
    let around = hull.vertices_adj_to_face();
    let mut planes = Vec::with_capacity(hull.faces().len());
    for f in hull.faces() {
        let n = Vector3::new(f.normal.x as f64, f.normal.y as f64, f.normal.z as f64);
        if (n.norm() - 1.0).abs() > 1e-3 {
            return None; // a degenerate face: no plane to keep inside
        }
        let first = f.first_vertex_or_edge as usize;
        let face = &around[first..first + f.num_vertices_or_edges as usize];
        // the face's innermost vertex: a plane at or inside the face (faces merged from
        // nearly coplanar triangles are not exactly flat)
        let offset = face
            .iter()
            .map(|&i| {
                let p = pts[i as usize];
                n.dot(&Vector3::new(p.x as f64, p.y as f64, p.z as f64))
            })
            .fold(f64::INFINITY, f64::min);
        planes.push((n, offset));
    }
    let depth = |p: &Vector3<f64>| {
        planes
            .iter()
            .map(|(n, o)| o - n.dot(p))
            .fold(f64::INFINITY, f64::min)
    };
    let mut best: Option<(f64, Round)> = None;
    for s in [0.0, 0.2, 0.4, 0.6, 0.8] {
        let (a, b) = (c + u * (lo * s), c + u * (hi * s));
        // the distance to a plane is linear along the core: its least is at an end
        let r = depth(&a).min(depth(&b)) - 1e-5;
        if r <= 0.0 {
            continue;
        }
        let volume = r * r * ((b - a).norm() + 4.0 / 3.0 * r);
        if best.as_ref().is_none_or(|(v, _)| volume > *v) {
            let round = Round {
                a: v3(&a),
                b: v3(&b),
                r: (r * (1.0 - 1e-6)) as f32,
            };
            best = Some((volume, round));
        }
    }
    best.map(|(_, r)| r)
}

/// Distance from `p` to the segment `a b`.
fn segment_point_distance(a: &Vector3<f64>, b: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
    let d = b - a;
    let l = d.norm_squared();
    let t = if l > 0.0 {
        ((p - a).dot(&d) / l).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).norm()
}

fn v3(p: &Vector3<f64>) -> V3 {
    V3::new(p.x as f32, p.y as f32, p.z as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a lumpy sphere: a hull of a few hundred vertices with near-flat regions.
    fn lumpy(n: usize, seed: u64) -> ConvexPolyhedron {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64 / (1u64 << 31) as f64) as f32
        };
        let pts: Vec<Vector> = (0..n)
            .map(|_| {
                let v = Vector::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
                v * Vector::new(0.05, 0.08, 0.2) * (1.0 + 0.01 * next())
            })
            .collect();
        ConvexPolyhedron::from_convex_hull(&pts).expect("a hull")
    }

    #[test]
    fn climbing_finds_the_scans_vertex_in_every_direction() {
        for seed in 1..6 {
            let hull = lumpy(400, seed);
            let climb = ClimbingHull::new(&hull).expect("large enough to climb");
            let mut s = seed * 7919;
            for _ in 0..5000 {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let a = (s >> 40) as f32 / (1u64 << 24) as f32 * std::f32::consts::TAU;
                let z = ((s >> 16) & 0xffff) as f32 / 65536.0 * 2.0 - 1.0;
                let r = (1.0 - z * z).sqrt();
                let dir = Vector::new(r * a.cos(), r * a.sin(), z);
                assert_eq!(climb.support_id(dir), scan(dir, hull.points()));
            }
        }
    }

    /// Points of a round shape's surface and core, spread over it.
    fn round_points(r: &Round) -> Vec<V3> {
        let mut out = Vec::new();
        for i in 0..=8 {
            let c = r.a + (r.b - r.a) * (i as f32 / 8.0);
            out.push(c);
            for k in 0..40 {
                let z = (k as f32 + 0.5) / 40.0 * 2.0 - 1.0;
                let a = k as f32 * 2.399_963;
                let rr = (1.0 - z * z).sqrt();
                out.push(c + V3::new(rr * a.cos(), rr * a.sin(), z) * r.r);
            }
        }
        out
    }

    #[test]
    fn the_fitted_capsules_contain_the_hull_and_lie_inside_it() {
        use parry3d::query::PointQuery;
        for seed in 1..6 {
            let hull = lumpy(300, seed);
            let (outer, inner) = fitted_capsules(&hull);
            for p in hull.points() {
                let q = Vector3::new(p.x as f64, p.y as f64, p.z as f64);
                let d = segment_point_distance(&outer.a.cast::<f64>(), &outer.b.cast::<f64>(), &q);
                assert!(
                    d <= outer.r as f64,
                    "vertex {q:?} outside the outer capsule"
                );
            }
            let inner = inner.expect("a lumpy ellipsoid has room inside");
            assert!(inner.r > 0.02, "inner radius {}", inner.r);
            for p in round_points(&inner) {
                assert!(
                    hull.contains_local_point(Vector::new(p.x, p.y, p.z)),
                    "{p:?} of the inner capsule outside the hull"
                );
            }
            // tighter than the bounding sphere for an elongated hull
            let sphere = hull
                .points()
                .iter()
                .map(|p| p.length())
                .fold(0.0f32, f32::max);
            assert!(outer.r < 0.7 * sphere, "outer {} sphere {sphere}", outer.r);
        }
    }

    #[test]
    fn every_cell_centre_maps_to_its_cell() {
        for cell in 0..6 * MAP_CELLS * MAP_CELLS {
            assert_eq!(direction_cell(cell_direction(cell)), cell);
            assert_eq!(direction_cell(cell_direction(cell) * 3.5), cell);
        }
        // degenerate directions fall in some cell
        for d in [
            Vector::ZERO,
            Vector::splat(f32::NAN),
            Vector::new(f32::INFINITY, 0.0, 1.0),
        ] {
            assert!(direction_cell(d) < 6 * MAP_CELLS * MAP_CELLS);
        }
    }

    #[test]
    fn ties_go_to_the_lowest_index_as_in_the_scan() {
        // a prism over a 32-gon: along ±z 32 vertices tie, along a side's normal four
        let ring = |z: f32| {
            (0..32).map(move |i| {
                let a = i as f32 / 32.0 * std::f32::consts::TAU;
                Vector::new(a.cos(), a.sin(), z)
            })
        };
        let pts: Vec<Vector> = ring(1.0).chain(ring(-1.0)).collect();
        let hull = ConvexPolyhedron::from_convex_hull(&pts).expect("a hull");
        let climb = ClimbingHull::new(&hull).expect("large enough to climb");
        let side = |i: f32| {
            let a = (i + 0.5) / 32.0 * std::f32::consts::TAU;
            Vector::new(a.cos(), a.sin(), 0.0)
        };
        for dir in [
            Vector::Z,
            -Vector::Z,
            side(0.0),
            side(7.0),
            side(20.0),
            Vector::X,
        ] {
            assert_eq!(climb.support_id(dir), scan(dir, hull.points()), "{dir:?}");
        }
    }
}
