//! Whether two worlds agree from some step on, possibly shifted in time: what lets a caller
//! reuse an answer one world gave for the same question asked of another (a replanner whose
//! prediction was revised but, from now on, says what it said before).
//!
//! Every query of a world at step `t` depends on the ego, the static scene, the rules, and the
//! obstacles' poses (and spreads) at `t` and `t + 1`; from the last step on nothing moves. So
//! where world `A` from step `a` on is world `B` from step `b` on — the same ego and rules, the
//! same statics, every obstacle arm and shape in the same place at `a + k` as at `b + k` for
//! every `k ≥ 0`, with the same spread, and as many steps left to move (none for both from
//! the horizon's last step on, where everything rests) — every query of `A` at `a + k`
//! answers as the same query of `B` at `b + k`.

use std::sync::Arc;

use super::{Scene, World};
use crate::geometry::shape::ShapeGeometry;

impl World {
    /// Whether this world from step `from` on is `other` from step `other_from` on (module
    /// docs): a query of this world at `from + k` then answers as the same query of `other`
    /// at `other_from + k`. Conservative: worlds built apart from each other (another ego
    /// `Arc`, a mesh loaded twice) do not agree, nor do moving shapes shifted in time.
    pub fn agrees_with(&self, from: usize, other: &World, other_from: usize) -> bool {
        let (s, o) = (&*self.scene, &*other.scene);
        // the steps each has left to move: from the horizon's last step on both rest
        let steps = s.horizon.saturating_sub(1).saturating_sub(from);
        if self.discrete_view != other.discrete_view
            || steps != o.horizon.saturating_sub(1).saturating_sub(other_from)
            || !same_rules(s, o)
        {
            return false;
        }
        let arms_agree = s.obstacles.len() == o.obstacles.len()
            && s.obstacles.iter().zip(&o.obstacles).all(|(x, y)| {
                Arc::ptr_eq(&x.arm, &y.arm)
                    && x.base == y.base
                    && (0..=steps).all(|k| pose(x, from + k) == pose(y, other_from + k))
            });
        let shapes_agree = s.shapes.len() == o.shapes.len()
            && s.shapes.iter().zip(&o.shapes).all(|(x, y)| {
                x.name == y.name
                    && same_geometry(&x.geometry, &y.geometry)
                    && x.keyframes == y.keyframes
                    && (from == other_from || !x.moves())
            });
        arms_agree && shapes_agree && same_spreads(s, from, o, other_from, steps)
    }
}

/// The arm's configuration at step `t` (held after its trajectory's last).
fn pose(a: &super::ObstacleArm, t: usize) -> Option<&[f64]> {
    a.trajectory
        .get(t)
        .or(a.trajectory.last())
        .map(|q| q.as_slice())
}

/// The ego, its base, the statics, the time model and every rule and clearance the same.
fn same_rules(s: &Scene, o: &Scene) -> bool {
    Arc::ptr_eq(&s.ego, &o.ego)
        && s.ego_base == o.ego_base
        && s.cuboids == o.cuboids
        && s.speed == o.speed
        && s.time_model == o.time_model
        && s.clearance == o.clearance
        && s.ignore_static_pairs == o.ignore_static_pairs
        && s.allowed == o.allowed
        && s.margins == o.margins
        && s.allowed_contacts == o.allowed_contacts
}

/// Every arm's spread at `from + k` in `s` the same as at `other_from + k` in `o`, `k ≥ 0`
/// (a spread is held after its last step; an arm without one has none), where both have
/// `steps` steps left to move.
fn same_spreads(s: &Scene, from: usize, o: &Scene, other_from: usize, steps: usize) -> bool {
    let at = |v: &Vec<f64>, t: usize| v.get(t).or(v.last()).copied().unwrap_or(0.0);
    (0..s.obstacles.len()).all(|arm| {
        let (x, y) = (spreads_of(s, arm), spreads_of(o, arm));
        if x.len() != y.len() {
            return false;
        }
        x.iter().zip(&y).all(|(x, y)| {
            let reach = (x.len().saturating_sub(from))
                .max(y.len().saturating_sub(other_from))
                .max(steps);
            (0..=reach).all(|k| at(x, from + k) == at(y, other_from + k))
        })
    })
}

/// The spreads given to obstacle arm `arm` (in order).
fn spreads_of(scene: &Scene, arm: usize) -> Vec<&Vec<f64>> {
    scene
        .spreads
        .iter()
        .filter(|(a, _)| *a == arm)
        .map(|(_, v)| v)
        .collect()
}

/// The same geometry: the same primitive, or the same loaded mesh.
fn same_geometry(a: &ShapeGeometry, b: &ShapeGeometry) -> bool {
    use ShapeGeometry as G;
    match (a, b) {
        (G::Sphere { radius: r }, G::Sphere { radius: s }) => r == s,
        (
            G::Capsule {
                radius: r,
                half_length: h,
            },
            G::Capsule {
                radius: s,
                half_length: k,
            },
        )
        | (
            G::Cylinder {
                radius: r,
                half_length: h,
            },
            G::Cylinder {
                radius: s,
                half_length: k,
            },
        ) => r == s && h == k,
        (G::Box { half_extents: x }, G::Box { half_extents: y }) => x == y,
        (
            G::Mesh {
                shape: x, mode: m, ..
            },
            G::Mesh {
                shape: y, mode: n, ..
            },
        ) => Arc::ptr_eq(&x.0, &y.0) && m == n,
        _ => false,
    }
}
