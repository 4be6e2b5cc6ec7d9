//! The continuous-time collision model: certifying the time between two steps.
//!
//! During the step interval `[t, t + 1]` the ego moves in a straight joint-space line from
//! `qa` to `qb` (a stretch of an edge, or no motion for a wait) while every obstacle arm moves
//! in a straight joint-space line from its pose at `t` to its pose at `t + 1` (held after its
//! trajectory ends), the model of `docs/formats.md`. Write `s ∈ [0, 1]` for the fraction of the
//! interval. Along it, no point of ego link `j` moves farther than `Dₑ(j)` and no point of
//! obstacle link `l` farther than `Dₒ(l)` ([`crate::motion_bound::MotionBounds`]), so the
//! distance between the two shapes shrinks at most at rate `Dₑ(j) + Dₒ(l)` per unit of `s`.
//!
//! **Conservative advancement**: at `s` (starting at 0) every pair still in question gets a
//! lower bound `d` on its distance (closed form; cylinders and meshes through their bounding
//! round shapes, [`crate::geometry::narrow::lower_distance`]). A pair whose `d` exceeds what it
//! can close in the rest of the interval is settled; otherwise it cannot touch before
//! `s + d / (Dₑ + Dₒ)`, and the smallest such advance over the pairs gives the next `s`. The
//! interval is certified free when every pair is settled. It is *not* certified as soon as a
//! pair's bound falls to the tolerance [`TOLERANCE`] (1 mm) plus the clearance asked for: a real
//! collision, or shapes within 1 mm of each other (or within the bounding slack of a cylinder
//! or mesh). So the model never certifies an interval in which the shapes touch, and may reject
//! one in which they come closer than that tolerance. Each advancement step places both arms
//! and counts one distance query.
//!
//! A broad phase comes first: the box swept by each ego shape (its boxes at both ends, grown by
//! half the link's motion bound) against the box swept by each obstacle arm and the cuboids;
//! most intervals end there at about the cost of one discrete check. Self-collision is checked
//! at the steps only.

use super::{Scene, World};
use crate::error::Result;
use crate::geometry::narrow;
use crate::geometry::placed::{ExactShape, Frame, PlacedShape};
use crate::geometry::primitives::{Aabb, V3};

/// Shapes closer than this (metres) are not certified apart.
pub const TOLERANCE: f32 = 1e-3;

/// How the world treats the time between two steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeModel {
    /// The paper's: the ego is checked at the integer steps only.
    #[default]
    Discrete,
    /// Every step interval is certified by conservative advancement as well.
    Continuous,
}

impl TimeModel {
    /// The name used in files and on the command line (`discrete`, `continuous`).
    pub fn name(self) -> &'static str {
        match self {
            TimeModel::Discrete => "discrete",
            TimeModel::Continuous => "continuous",
        }
    }
}

impl std::str::FromStr for TimeModel {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<TimeModel, String> {
        match s {
            "discrete" => Ok(TimeModel::Discrete),
            "continuous" => Ok(TimeModel::Continuous),
            other => Err(format!(
                "unknown time model `{other}` (known: continuous, discrete)"
            )),
        }
    }
}

fn grow(b: &Aabb, by: f32) -> Aabb {
    let g = V3::repeat(by);
    Aabb {
        min: b.min - g,
        max: b.max + g,
    }
}

fn lerp(a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect()
}

fn abs_diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| (y - x).abs()).collect()
}

/// An arm's shapes placed somewhere, with their link indices.
type Placed<'a> = Vec<(usize, PlacedShape<&'a ExactShape>)>;

/// One obstacle arm's motion over the interval.
struct ArmMotion<'a> {
    from: &'a [f64],
    to: &'a [f64],
    dq: Vec<f64>,
    frame: Frame,
}

/// An ego shape and an obstacle shape (`arm == None`: a cuboid) still in question, and how fast
/// their distance can shrink (metres per unit of `s`).
#[derive(Clone, Copy)]
struct Pair {
    ego: usize,
    arm: Option<usize>,
    shape: usize,
    speed: f32,
}

impl World {
    /// Is the ego free *between* steps `t` and `t + 1` while moving in a straight joint-space
    /// line from `from` (at `t`) to `to` (at `t + 1`), the obstacles moving from their poses at
    /// `t` to those at `t + 1`? The two end poses are not part of the question (the caller
    /// checks them). Always true in the discrete model, where nothing is counted; in the
    /// continuous model it counts one interval check and its distance queries.
    pub fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool> {
        self.validate(from)?;
        self.validate(to)?;
        Ok(self.is_free_between_unchecked(from, to, t))
    }

    /// [`World::is_free_between`] on validated configurations.
    pub(crate) fn is_free_between_unchecked(&self, from: &[f64], to: &[f64], t: usize) -> bool {
        if self.scene.time_model == TimeModel::Discrete {
            return true;
        }
        self.counters.add_interval_check();
        certify(&self.scene, from, to, t, &|| {
            self.counters.add_distance_query()
        })
    }
}

/// The conservative-advancement certificate of one step interval (see the module docs).
fn certify(scene: &Scene, qa: &[f64], qb: &[f64], t: usize, query: &dyn Fn()) -> bool {
    let clearance = scene.clearance as f32;
    let ego = &scene.ego;
    let dq = abs_diff(qa, qb);
    let ego_moves = dq.iter().any(|d| *d > 0.0);
    let motions: Vec<ArmMotion> = scene
        .obstacles
        .iter()
        .map(|o| {
            let last = o.trajectory.len() - 1;
            let (from, to) = (&o.trajectory[t.min(last)], &o.trajectory[(t + 1).min(last)]);
            ArmMotion {
                from,
                to,
                dq: abs_diff(from, to),
                frame: Frame::from_isometry(&o.base),
            }
        })
        .collect();
    let moving: Vec<bool> = motions
        .iter()
        .map(|m| m.dq.iter().any(|d| *d > 0.0))
        .collect();
    if !ego_moves && !moving.iter().any(|m| *m) {
        return true; // nothing moves: the end poses decide
    }
    // broad phase: swept boxes
    let ego_a = ego.placed_shapes(qa, &scene.ego_frame);
    let ego_b = if ego_moves {
        ego.placed_shapes(qb, &scene.ego_frame)
    } else {
        ego_a.clone()
    };
    let ego_bound: Vec<f32> = ego_a
        .iter()
        .map(|(link, _)| ego.motion_bounds().link_motion(*link, &dq) as f32)
        .collect();
    let last_slice = scene.slices.len() - 1;
    let (sa, sb) = (
        &scene.slices[t.min(last_slice)],
        &scene.slices[(t + 1).min(last_slice)],
    );
    // the slices hold one group per obstacle arm that has shapes, in order
    let mut group_of = Vec::with_capacity(motions.len());
    let mut next = 0;
    for o in &scene.obstacles {
        group_of.push((o.arm.shape_count() > 0).then_some(next));
        next += usize::from(o.arm.shape_count() > 0);
    }
    let arm_box: Vec<Option<Aabb>> = motions
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let group = |groups: &[(Aabb, usize, usize)]| {
                group_of[k].and_then(|g| groups.get(g)).map(|g| g.0)
            };
            let reach = scene.obstacles[k].arm.motion_bounds().arm_motion(&m.dq) as f32;
            match (group(&sa.groups), group(&sb.groups)) {
                (Some(a), Some(b)) => Some(grow(&a.merge(&b), reach / 2.0)),
                _ => None,
            }
        })
        .collect();
    let statics = &scene.statics;
    let mut pairs = Vec::new();
    for (i, ((_, a), (_, b))) in ego_a.iter().zip(&ego_b).enumerate() {
        let swept = grow(&a.aabb.merge(&b.aabb), ego_bound[i] / 2.0 + clearance);
        for (k, bx) in arm_box.iter().enumerate() {
            if !(ego_moves || moving[k]) || !bx.is_some_and(|bx| swept.overlaps(&bx)) {
                continue;
            }
            let arm = &scene.obstacles[k].arm;
            for shape in 0..arm.shape_count() {
                pairs.push(Pair {
                    ego: i,
                    arm: Some(k),
                    shape,
                    speed: 0.0,
                });
            }
        }
        if ego_moves {
            for (c, cuboid) in statics.shapes.iter().enumerate() {
                if swept.overlaps(&cuboid.aabb) {
                    pairs.push(Pair {
                        ego: i,
                        arm: None,
                        shape: c,
                        speed: ego_bound[i],
                    });
                }
            }
        }
    }
    if pairs.is_empty() {
        return true;
    }
    // narrow phase: conservative advancement
    let mut s = 0.0f64;
    let mut first = true;
    loop {
        query();
        let ego_now = if s == 0.0 {
            ego_a.clone()
        } else {
            ego.placed_shapes(&lerp(qa, qb, s), &scene.ego_frame)
        };
        let arms_now: Vec<Option<Placed>> = motions
            .iter()
            .enumerate()
            .map(|(k, m)| {
                pairs.iter().any(|p| p.arm == Some(k)).then(|| {
                    scene.obstacles[k]
                        .arm
                        .placed_shapes(&lerp(m.from, m.to, s), &m.frame)
                })
            })
            .collect();
        if first {
            // each pair's closing speed, from the links involved
            for p in &mut pairs {
                if let Some(k) = p.arm {
                    let link = arms_now[k].as_ref().expect("placed above")[p.shape].0;
                    let other = scene.obstacles[k]
                        .arm
                        .motion_bounds()
                        .link_motion(link, &motions[k].dq) as f32;
                    p.speed = ego_bound[p.ego] + other;
                }
            }
            first = false;
        }
        let rest = (1.0 - s) as f32;
        let mut advance = rest;
        let mut open = Vec::with_capacity(pairs.len());
        for p in &pairs {
            let e = &ego_now[p.ego].1;
            let d = match p.arm {
                Some(k) => {
                    narrow::lower_distance(e, &arms_now[k].as_ref().expect("placed")[p.shape].1)
                }
                None => narrow::lower_distance(e, &statics.shapes[p.shape]),
            } - clearance;
            if d <= TOLERANCE {
                return false;
            }
            if p.speed * rest < d {
                continue; // cannot close the gap before the interval ends
            }
            advance = advance.min(d / p.speed);
            open.push(*p);
        }
        if open.is_empty() {
            return true;
        }
        pairs = open;
        s += advance as f64;
        if s >= 1.0 {
            return true;
        }
    }
}
