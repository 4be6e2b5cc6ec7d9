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
//! **Conservative advancement**: every pair of shapes still in question gets a lower bound
//! `d` on its distance at both ends of a span `[a, b]` of the interval (closed form; cylinders
//! and meshes through their bounding round shapes and bounding boxes,
//! `geometry::narrow::lower_distance`, and, where those would reject the pair, the proved
//! distance between the exact shapes (the gap along parry's witness direction, tightened by
//! Frank–Wolfe where parry's GJK stalled and the bound would reject),
//! `geometry::narrow::refined_lower_distance_past`; that exact distance is asked only where a
//! decision needs it: the gap along the direction of the pair's last witness points, two
//! support queries and never above the exact bound, `geometry::narrow::axis_lower_distance`,
//! settles most pairs first, with the decision the exact bound would make). Inside the span
//! the distance is at
//! least `max(da − v (s − a), db − v (b − s)) ≥ (da + db − v (b − a)) / 2` with `v = Dₑ + Dₒ`;
//! a pair whose bound exceeds 0.1 mm is settled for the span, and a span with pairs left is
//! split in two at its middle, where both arms are placed again. The interval is **certified**
//! when every pair is settled on every span: the shapes stay more than 0.1 mm (plus the
//! clearance asked for) apart throughout. It is **rejected** as soon as a pair it cannot settle
//! has a bound at an instant inside the interval at or below the tolerance [`TOLERANCE`] (1 mm)
//! plus the clearance, or at one of the interval's ends (the steps) at or below 0.2 mm: a real
//! collision, or shapes within about 1.1 mm of each other between the steps (0.3 mm at them). So
//! the model never certifies an interval in which the shapes touch, and rejects a free one only
//! when its shapes pass that close; the gap between the thresholds bounds the splitting (a span
//! is settled once `v (b − a)` is below 1 mm). Each placement of the arms (the two ends, then every middle) counts one
//! distance query. Consecutive intervals of one wait or one motion share a step: the exact
//! bounds computed at the end of one are the start's of the next ([`SharedEnd`]), the same
//! numbers computed once.
//!
//! A broad phase comes first: the box swept by each ego shape (its box at the start, grown by
//! the link's motion bound) against the box swept by each obstacle arm and the cuboids;
//! most intervals end there at about the cost of one discrete check. What does not depend on
//! the ego's configuration is settled when the world is built: the ego's fixed links (before
//! its first moving joint) against the obstacles over every interval, and the obstacles placed
//! at every interval's middle, where the narrow phase splits first. The narrow phase places only
//! the ego shapes that are in some pair, and a waiting ego once. Self-collision is checked at the
//! steps only.

use super::{Scene, World};
use crate::error::Result;
use crate::geometry::placed::{ExactShape, PlacedShape};
use crate::geometry::primitives::{Aabb, V3};
use crate::geometry::{axis, narrow};

/// A step interval in which the lower bound on two shapes' distance falls to this (metres,
/// beyond the clearance) at some instant between its ends is rejected.
pub const TOLERANCE: f32 = 1e-3;

/// How the world treats the time between two steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeModel {
    /// The paper's: the ego is checked at the integer steps only.
    Discrete,
    /// Every step interval is certified by conservative advancement as well (the default).
    #[default]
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

/// How the ego advances along its straight joint-space line during one step interval: the
/// fraction of the line covered at fraction `s` of the interval. The planners' motions are
/// linear in time ([`Progress::LINEAR`]); a jerk-limited trajectory speeds up and slows down
/// along the same line. The certificate needs where the ego is at any instant and how fast it
/// can move: `rate` bounds the law's derivative, so no point of an ego link moves farther than
/// `rate · Dₑ · Δs` in a span `Δs` of the interval.
#[derive(Clone, Copy)]
pub struct Progress<'a> {
    /// An upper bound on `d at(s) / ds` over the interval (1 for the linear law).
    pub rate: f64,
    /// The fraction of the line covered at `s ∈ [0, 1]`: `at(0) = 0`, `at(1) = 1`,
    /// non-decreasing; `None`: `s` itself.
    pub at: Option<&'a (dyn Fn(f64) -> f64 + Sync)>,
}

impl Progress<'_> {
    /// Motion linear in time, the planners' model.
    pub const LINEAR: Progress<'static> = Progress {
        rate: 1.0,
        at: None,
    };

    /// The fraction of the line covered at fraction `s` of the interval.
    pub fn at(&self, s: f64) -> f64 {
        self.at.map_or(s, |f| f(s))
    }

    /// Whether `rate` is a usable bound: finite and at least 1 (a law from 0 to 1 over the
    /// interval has a mean rate of 1).
    fn is_valid(&self) -> bool {
        self.rate.is_finite() && self.rate >= 1.0 - 1e-9
    }
}

fn grow(b: &Aabb, by: f32) -> Aabb {
    let g = V3::repeat(by);
    Aabb {
        min: b.min - g,
        max: b.max + g,
    }
}

/// `a + s (b − a)` into `out` (resized to fit).
fn lerp_into(a: &[f64], b: &[f64], s: f64, out: &mut Vec<f64>) {
    out.clear();
    out.extend(a.iter().zip(b).map(|(x, y)| x + s * (y - x)));
}

fn abs_diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| (y - x).abs()).collect()
}

/// An arm's shapes placed somewhere, with their link indices.
type Placed<'a> = Vec<(usize, PlacedShape<&'a ExactShape>)>;

/// An ego shape and an obstacle shape (`arm == None`: a cuboid) still in question, and how fast
/// their distance can shrink (metres per unit of `s`).
#[derive(Clone, Copy)]
struct Pair {
    ego: usize,
    arm: Option<usize>,
    shape: usize,
    speed: f32,
    /// Whether the closed-form bound is loose for this pair (an exact shape or two boxes).
    loose: bool,
    /// The distance the pair must keep (the world's clearance and the obstacle's own).
    clearance: f32,
    /// The direction of the witness points of the pair's last exact distance (from the ego
    /// shape toward the obstacle's), whose gap bounds the distance at a nearby instant.
    axis: Option<V3>,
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
        self.is_free_between_sharing(from, to, t, None)
    }

    /// [`World::is_free_between_unchecked`], the bounds at the interval's ends shared with the
    /// interval before and the one after through `shared` (a motion's consecutive intervals).
    pub(crate) fn is_free_between_sharing(
        &self,
        from: &[f64],
        to: &[f64],
        t: usize,
        shared: Option<&mut SharedEnd>,
    ) -> bool {
        if self.time_model() == TimeModel::Discrete {
            return true;
        }
        self.counters.add_interval_check();
        let scene = &*self.scene;
        let last_slice = scene.slices.len() - 1;
        // the fixed links are settled once per interval when the world is built
        let first = if scene.intervals[t.min(last_slice)].fixed_links_clear {
            scene.moving_from
        } else {
            0
        };
        certify(
            scene,
            (from, to, &Progress::LINEAR),
            t,
            first..usize::MAX,
            None,
            &|| self.counters.add_distance_query(),
            shared,
        )
    }
}

impl World {
    /// Is the ego free between steps `t` and `t + 1` while moving along the straight line from
    /// `from` (at `t`) to `to` (at `t + 1`) by the law `progress`, the obstacles moving from
    /// their poses at `t` to those at `t + 1`? The certificate of the module docs with the
    /// ego's motion bound scaled by `progress.rate` and the ego placed where the law puts it,
    /// asked **whatever the world's time model** (what a timed trajectory is certified with).
    /// The end poses are the caller's to check. Counts one interval check and its distance
    /// queries.
    pub fn is_free_between_along(
        &self,
        from: &[f64],
        to: &[f64],
        t: usize,
        progress: &Progress<'_>,
    ) -> Result<bool> {
        self.validate(from)?;
        self.validate(to)?;
        if !progress.is_valid() {
            return Err(crate::error::RobotError::spec(
                "progress",
                format!(
                    "rate {} must be a finite bound of at least 1 on the law's derivative",
                    progress.rate
                ),
            ));
        }
        self.counters.add_interval_check();
        let scene = &*self.scene;
        let last_slice = scene.slices.len() - 1;
        let first = if scene.intervals[t.min(last_slice)].fixed_links_clear {
            scene.moving_from
        } else {
            0
        };
        Ok(certify(
            scene,
            (from, to, progress),
            t,
            first..usize::MAX,
            None,
            &|| self.counters.add_distance_query(),
            None,
        ))
    }
}

impl World {
    /// Whether the ego waiting at `q` is free between steps `t` and `t + 1` for each `t` of
    /// `steps`, written to `out` (cleared first, one entry a step): the answers and counts of
    /// [`World::is_free_between`]`(q, q, t)` at each, with the ego placed once for them all.
    pub fn free_waiting(&self, q: &[f64], steps: &[usize], out: &mut Vec<bool>) -> Result<()> {
        self.validate(q)?;
        out.clear();
        if self.time_model() == TimeModel::Discrete {
            out.extend(steps.iter().map(|_| true));
            return Ok(());
        }
        let scene = &*self.scene;
        let mut placed: Placed<'_> = Vec::new();
        let _ = scene
            .ego
            .for_each_placed_shape(q, &scene.ego_frame, 0, |link, a| {
                placed.push((link, a));
                std::ops::ControlFlow::Continue(())
            });
        let moving_at = placed.partition_point(|(link, _)| *link < scene.moving_from);
        let last_slice = scene.slices.len() - 1;
        let mut shared = SharedEnd::default();
        for &t in steps {
            self.counters.add_interval_check();
            // the fixed links are settled once per interval when the world is built
            let (first, shapes) = if scene.intervals[t.min(last_slice)].fixed_links_clear {
                (scene.moving_from, &placed[moving_at..])
            } else {
                (0, &placed[..])
            };
            out.push(certify(
                scene,
                (q, q, &Progress::LINEAR),
                t,
                first..usize::MAX,
                Some(shapes),
                &|| self.counters.add_distance_query(),
                Some(&mut shared),
            ));
        }
        Ok(())
    }
}

/// What the obstacles do during one step interval, precomputed when the world is built: which
/// arms move, how far each of their links can move, and the boxes they sweep.
#[derive(Clone, Default)]
pub(crate) struct IntervalBoxes {
    /// Whether obstacle arm `k` moves.
    moving: Vec<bool>,
    /// How far each link of arm `k` can move (metres).
    link_bound: Vec<Vec<f32>>,
    /// The box each obstacle shape sweeps (slice order), grown by half its link's bound.
    shape_box: Vec<Aabb>,
    /// The box arm `k` sweeps (`None` for an arm without shapes).
    arm_box: Vec<Option<Aabb>>,
    /// Whether the ego's fixed links (before its first moving joint) are certified free of the
    /// obstacles throughout the interval: the same answer for every configuration.
    pub(crate) fixed_links_clear: bool,
    /// Every obstacle shape placed at the middle of the interval, where the narrow phase
    /// splits first (laid out as a step's slice).
    middle: super::ShapeGroups,
    /// The clearance each obstacle shape adds for its arm's spread over the interval (the
    /// larger of its ends'), empty where no arm has one.
    spread: Vec<f32>,
}

impl IntervalBoxes {
    /// The interval `[t, t + 1]` of a world whose obstacles and slices are given.
    pub(crate) fn of(
        movers: &super::Movers,
        obstacle_shapes: &[(usize, Vec<usize>)],
        slices: &[super::ShapeGroups],
        t: usize,
    ) -> IntervalBoxes {
        let last_slice = slices.len() - 1;
        let (sa, sb) = (&slices[t.min(last_slice)], &slices[(t + 1).min(last_slice)]);
        let mut out = IntervalBoxes::default();
        if !(sa.spread.is_empty() && sb.spread.is_empty()) {
            out.spread = (0..sa.shapes.len())
                .map(|j| sa.spread_of(j).max(sb.spread_of(j)))
                .collect();
        }
        for (k, (start, links)) in obstacle_shapes.iter().enumerate().take(movers.len()) {
            out.middle.push_group(movers.place_owned(k, t, 0.5));
            let bounds = movers.link_bounds(k, t);
            let mut arm = Aabb::EMPTY;
            for (i, &l) in links.iter().enumerate() {
                let b = grow(
                    &sa.shapes[start + i].aabb.merge(&sb.shapes[start + i].aabb),
                    bounds[l] / 2.0,
                );
                arm = arm.merge(&b);
                out.shape_box.push(b);
            }
            out.moving.push(bounds.iter().any(|b| *b > 0.0));
            out.arm_box.push((!links.is_empty()).then_some(arm));
            out.link_bound.push(bounds);
        }
        out
    }

    /// Whether any obstacle moves during the interval.
    pub(crate) fn any_moving(&self) -> bool {
        self.moving.iter().any(|m| *m)
    }
}

/// Whether the ego's links before `moving_from` (which never move) stay free of the obstacles
/// throughout the interval `[t, t + 1]` of `scene`: [`certify`] for those links alone, which
/// every configuration shares.
pub(crate) fn fixed_links_clear(scene: &Scene, t: usize) -> bool {
    let any_q = vec![0.0; scene.ego.dof()];
    certify(
        scene,
        (&any_q, &any_q, &Progress::LINEAR),
        t,
        0..scene.moving_from,
        None,
        &|| {},
        None,
    )
}

/// The ego's shapes numbered in `needed` (ascending; shapes counted from the first of link
/// `from_link`) placed at `q`, into `out` (cleared first) in that order.
fn place_ego<'a>(
    scene: &'a Scene,
    q: &[f64],
    from_link: usize,
    needed: &[usize],
    out: &mut Placed<'a>,
) {
    out.clear();
    let Some(&last) = needed.last() else {
        return;
    };
    let (mut i, mut next) = (0, needed.iter().peekable());
    let _ = scene
        .ego
        .for_each_shape_frame(q, &scene.ego_frame, from_link, |link, shape, frame| {
            if next.peek() == Some(&&i) {
                out.push((link, shape.place(frame)));
                next.next();
            }
            i += 1;
            if i > last {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        });
}

/// The broad phase of [`certify`]: each pair of an ego shape (on `links`, numbered in placement
/// order) and an obstacle shape whose boxes meet once the ego shape's box is grown by how far it
/// can move (`motion`: the joint motion, `None` for a waiting ego) — against each obstacle arm's box first, then each of its
/// shapes' (the slice `sa` holds every obstacle shape placed at the step), and against the
/// static shapes when the ego moves. The shapes are placed on the fly and not kept, or taken
/// from `still` (a waiting ego's shapes on `links.start..`, placed once for many intervals).
fn swept_pairs(
    scene: &Scene,
    qa: &[f64],
    (motion, rate): (Option<&[f64]>, f32),
    boxes: &IntervalBoxes,
    sa: &super::ShapeGroups,
    links: std::ops::Range<usize>,
    still: Option<&[(usize, PlacedShape<&ExactShape>)]>,
) -> Vec<(Pair, f32, f32)> {
    let widest = scene.rules.widest;
    let ego_moves = motion.is_some();
    let ego = &scene.ego;
    let statics = &scene.statics;
    let statics_box = scene.statics.groups.first().map(|g| g.0);
    let mut pairs: Vec<(Pair, f32, f32)> = Vec::new();
    let mut i = 0;
    let mut visit = |link: usize, a: &PlacedShape<&ExactShape>| {
        if link >= links.end {
            return std::ops::ControlFlow::Break(());
        }
        let bound = motion.map_or(0.0, |dq| ego.motion_bounds().link_motion(link, dq) as f32);
        // every point of the shape stays within `bound` of where it is at the start (the end
        // pose is placed only if some pair needs it)
        let swept = grow(&a.aabb, bound + widest);
        for (k, (start, links)) in scene.obstacle_shapes.iter().enumerate() {
            if !(ego_moves || boxes.moving[k])
                || !boxes.arm_box[k].is_some_and(|b| swept.overlaps(&b))
            {
                continue;
            }
            for (m, &l) in links.iter().enumerate() {
                if swept.overlaps(&boxes.shape_box[start + m])
                    && scene.pair_tested(link, Some((k, l)))
                {
                    let pair = Pair {
                        ego: i,
                        arm: Some(k),
                        shape: m,
                        speed: rate * bound + boxes.link_bound[k][l],
                        loose: narrow::bound_is_loose(a, &sa.shapes[start + m]),
                        clearance: scene.rules.slice_clearance[start + m]
                            + boxes.spread.get(start + m).copied().unwrap_or(0.0),
                        axis: None,
                    };
                    pairs.push((pair, 0.0, 0.0));
                }
            }
        }
        if ego_moves
            && statics_box.is_some_and(|b| swept.overlaps(&b))
            && scene.pair_tested(link, None)
        {
            for (c, cuboid) in statics.shapes.iter().enumerate() {
                let Some(clearance) = scene.rules.static_rule(link, c) else {
                    continue; // an allowed contact
                };
                if swept.overlaps(&cuboid.aabb) {
                    let pair = Pair {
                        ego: i,
                        arm: None,
                        shape: c,
                        speed: rate * bound,
                        loose: narrow::bound_is_loose(a, cuboid),
                        clearance,
                        axis: None,
                    };
                    pairs.push((pair, 0.0, 0.0));
                }
            }
        }
        i += 1;
        std::ops::ControlFlow::Continue(())
    };
    match still {
        // a waiting ego placed once for a batch of intervals
        Some(placed) => {
            for (link, a) in placed {
                if visit(*link, a).is_break() {
                    break;
                }
            }
        }
        None => {
            let _ = ego.for_each_placed_shape(qa, &scene.ego_frame, links.start, |link, a| {
                visit(link, &a)
            });
        }
    }
    pairs
}

/// The tight distance bounds at the end of the last interval certified, for the next one to
/// start from: consecutive intervals share a step (the end of `[t, t + 1]` is the start of
/// `[t + 1, t + 2]`), and with the ego at the same configuration there the bounds are the same
/// numbers, so a wait over many steps or a motion's poses compute each once. Keyed by the ego
/// shape (as placed from the interval's first link), the obstacle arm and its shape.
#[derive(Default)]
pub(crate) struct SharedEnd {
    /// The step and the ego's first link the values hold for.
    at: Option<(usize, usize)>,
    /// The ego's configuration at that step.
    q: Vec<f64>,
    values: Vec<EndBound>,
}

/// A pair's tight bound at a shared step.
#[derive(Clone, Copy)]
struct EndBound {
    key: BoundKey,
    /// The bound (beyond the pair's clearance).
    value: f32,
    /// Whether `value` is the final tight bound, or only a lower bound on it (from the
    /// bounding boxes or a separating axis) that sufficed where it was computed.
    exact: bool,
    /// The pair's witness direction.
    axis: Option<V3>,
}

/// A pair of shapes as [`SharedEnd`] knows it: the ego shape, the obstacle arm (`None`: a
/// static shape) and its shape.
type BoundKey = (usize, Option<usize>, usize);

/// The conservative-advancement certificate of one step interval (see the module docs) for the
/// ego's shapes on the links in `links`; `shared` carries the end bounds from one interval to the
/// next.
fn certify(
    scene: &Scene,
    (qa, qb, law): (&[f64], &[f64], &Progress<'_>),
    t: usize,
    links: std::ops::Range<usize>,
    still: Option<&[(usize, PlacedShape<&ExactShape>)]>,
    query: &dyn Fn(),
    shared: Option<&mut SharedEnd>,
) -> bool {
    // the tight bounds the interval before left at this interval's start, if it ended here
    let (prev, mut shared) = match shared {
        Some(s) => {
            let valid = s.at == Some((t, links.start)) && s.q == qa;
            let prev = if valid {
                std::mem::take(&mut s.values)
            } else {
                Vec::new()
            };
            s.at = Some((t + 1, links.start));
            s.q.clear();
            s.q.extend_from_slice(qb);
            s.values.clear();
            (prev, Some(s))
        }
        None => (Vec::new(), None),
    };
    // the joint motion, on the stack for arms of up to 16 joints (no allocation per query)
    let mut dq_stack = [0.0f64; 16];
    let dq_heap;
    let dq: &[f64] = if qa.len() <= dq_stack.len() {
        for ((d, a), b) in dq_stack.iter_mut().zip(qa).zip(qb) {
            *d = (b - a).abs();
        }
        &dq_stack[..qa.len()]
    } else {
        dq_heap = abs_diff(qa, qb);
        &dq_heap
    };
    let ego_moves = dq.iter().any(|d| *d > 0.0);
    let last_slice = scene.slices.len() - 1;
    let boxes = &scene.intervals[t.min(last_slice)];
    if !ego_moves && !boxes.any_moving() {
        return true; // nothing moves: the end poses decide
    }
    let (sa, sb) = (
        &scene.slices[t.min(last_slice)],
        &scene.slices[(t + 1).min(last_slice)],
    );
    let motion = ego_moves.then_some(dq);
    let mut pairs = swept_pairs(
        scene,
        qa,
        (motion, law.rate as f32),
        boxes,
        sa,
        links.clone(),
        still,
    );
    let statics = &scene.statics;
    if pairs.is_empty() {
        return true;
    }
    // only the ego shapes in some pair are placed again, numbered anew in their order (a
    // still ego placed for the batch is used as it is, numbered as placed)
    let mut needed: Vec<usize> = Vec::new();
    let mut placed_a = Vec::new();
    let ego_a: &[(usize, PlacedShape<&ExactShape>)] = match still {
        Some(placed) => placed,
        None => {
            needed = pairs.iter().map(|(p, _, _)| p.ego).collect();
            needed.sort_unstable();
            needed.dedup();
            for (p, _, _) in &mut pairs {
                p.ego = needed.partition_point(|&n| n < p.ego);
            }
            placed_a.reserve(needed.len());
            place_ego(scene, qa, links.start, &needed, &mut placed_a);
            &placed_a
        }
    };
    // narrow phase: bounds from both ends of a span, the span split where they do not suffice.
    // The ends of the whole interval are placed already: the ego above, the obstacles in the
    // slices of steps t and t + 1.
    // (a waiting ego stays where it is: one placement serves the whole interval)
    let mut ego_b = Vec::new();
    if ego_moves {
        ego_b.reserve(ego_a.len());
        place_ego(scene, qb, links.start, &needed, &mut ego_b);
    }
    let ends = [
        Snapshot {
            ego: ego_a,
            arms: Obstacles::Step(sa, &scene.obstacle_shapes),
        },
        Snapshot {
            ego: if ego_moves { &ego_b } else { ego_a },
            arms: Obstacles::Step(sb, &scene.obstacle_shapes),
        },
    ];
    // lower bounds on a pair's distance at one instant: from the bounding round shapes first,
    // then (for exact shapes, where that settles nothing) the bounding boxes, and the exact
    // shapes where the bounding shapes alone would reject the pair
    //
    // The tight bound is the boxes' where it exceeds the tolerance, else the exact shapes'
    // (parry's distance, `Exact`); that exact distance is computed only where a decision needs
    // it: a lower bound on it (the boxes', or the gap along the pair's witness direction, which
    // never exceeds it) that already settles the pair makes the same decision, since settling
    // only gets easier as a bound grows. Such a lower bound is never carried into a later
    // decision: a pair settled by it leaves the span, and one shared with the next interval is
    // marked as not final (`EndBound::exact`).
    let coarse = |snap: &Snapshot, p: &Pair| snap.ask(p, statics, &Bound::Coarse) - p.clearance;
    // the boxes' bound, and whether it is the final tight bound
    let boxed = |snap: &Snapshot, p: &Pair| {
        let b = snap.ask(p, statics, &Bound::Boxes) - p.clearance;
        (b, b > TOLERANCE)
    };
    // a lower bound on the exact one, from the boxes' bound `b` and the pair's axis (or, without
    // one, the direction between the bounding shapes' cores)
    let along = |snap: &Snapshot, p: &Pair, b: f32| {
        snap.ask(p, statics, &Along(p.axis))
            .map_or(b, |g| b.max(g - p.clearance))
    };
    // the exact bound, the pair's axis updated from its witnesses
    let exact = |snap: &Snapshot, p: &mut Pair| {
        let decide = p.clearance + TOLERANCE;
        let (d, axis) = snap.ask(p, statics, &ExactWithAxis { decide });
        if axis.is_some() {
            p.axis = axis;
        }
        d - p.clearance
    };
    // d(s) ≥ max(da − v (s − a), db − v (b − s)) ≥ (da + db − v (b − a)) / 2
    let settled =
        |p: &Pair, da: f32, db: f32, span: f32| (da + db - p.speed * span) / 2.0 > CERTIFIED;
    query();
    // every pair with its bounds at both ends of the interval
    for (p, da, db) in &mut pairs {
        (*da, *db) = (coarse(&ends[0], p), coarse(&ends[1], p));
        if p.loose && !settled(p, *da, *db, 1.0) {
            // the ego shape as placed from `links.start` (before the renumbering above)
            let key = (needed.get(p.ego).copied().unwrap_or(p.ego), p.arm, p.shape);
            let (mut ta, fa) = match prev.iter().find(|e| e.key == key) {
                Some(e) => {
                    p.axis = e.axis;
                    (e.value, e.exact)
                }
                None => boxed(&ends[0], p),
            };
            let (mut tb, mut fb) = boxed(&ends[1], p);
            if !(fa && fb || settled(p, ta, tb, 1.0)) {
                if !fa {
                    ta = along(&ends[0], p, ta);
                }
                if !fb {
                    tb = along(&ends[1], p, tb);
                }
                if !settled(p, ta, tb, 1.0) {
                    if !fa {
                        ta = exact(&ends[0], p);
                    }
                    if !fb {
                        (tb, fb) = (exact(&ends[1], p), true);
                    }
                }
            }
            if let Some(s) = shared.as_mut() {
                s.values.push(EndBound {
                    key,
                    value: tb,
                    exact: fb,
                    axis: p.axis,
                });
            }
            (*da, *db) = (ta, tb);
        }
        // at the steps themselves a closer pass is allowed: the end poses are the caller's
        // exact checks, and the gap from `AT_STEPS` up to `TOLERANCE` still bounds the splitting
        if !settled(p, *da, *db, 1.0) && (*da <= AT_STEPS || *db <= AT_STEPS) {
            return false;
        }
    }
    // each span carries its pairs with their bounds at both ends; the middle of a span is
    // placed into buffers made at the first split and kept
    let (mut ego_mid, mut arms_mid): (Placed, Vec<Placed>) = (Vec::new(), Vec::new());
    let (mut q_mid, mut c_mid) = (Vec::new(), Vec::new());
    let movers = scene.movers();
    let mut stack = vec![(0.0f64, 1.0f64, pairs)];
    while let Some((a, b, mut left)) = stack.pop() {
        let span = (b - a) as f32;
        left.retain(|(p, da, db)| !settled(p, *da, *db, span));
        if left.is_empty() {
            continue;
        }
        if b - a < MIN_SPAN {
            return false; // cannot happen below ~100 m per step; rejecting is the safe answer
        }
        let m = 0.5 * (a + b);
        if ego_moves {
            lerp_into(qa, qb, law.at(m), &mut q_mid);
            place_ego(scene, &q_mid, links.start, &needed, &mut ego_mid);
        }
        // the obstacles at the interval's middle are placed already
        let first_split = a == 0.0 && b == 1.0;
        arms_mid.resize_with(movers.len(), Vec::new);
        for (k, shapes) in arms_mid.iter_mut().enumerate() {
            if first_split {
                break;
            }
            shapes.clear();
            if left.iter().any(|(p, _, _)| p.arm == Some(k)) {
                movers.place_into(k, t, m, &mut c_mid, shapes);
            }
        }
        let mid = Snapshot {
            ego: if ego_moves { &ego_mid } else { ego_a },
            arms: if first_split {
                Obstacles::Step(&boxes.middle, &scene.obstacle_shapes)
            } else {
                Obstacles::Placed(&arms_mid)
            },
        };
        let mid = &mid;
        query();
        let half = span / 2.0;
        let mut late = Vec::with_capacity(left.len());
        for (p, da, db) in &mut left {
            let (pair, ea, eb) = (*p, *da, *db);
            let both = |dm: f32| settled(&pair, ea, dm, half) && settled(&pair, dm, eb, half);
            let mut dm = coarse(mid, p);
            if p.loose && !both(dm) {
                let (b, fin) = boxed(mid, p);
                dm = b;
                if !fin {
                    let g = along(mid, p, b);
                    dm = if both(g) { g } else { exact(mid, p) };
                }
            }
            if !both(dm) && dm <= TOLERANCE {
                return false;
            }
            late.push((*p, dm, *db));
            *db = dm; // this entry goes on as the early half's
        }
        stack.push((m, b, late));
        stack.push((a, m, left));
    }
    true
}

/// The shortest span the narrow phase splits down to (1/65536 of the interval). A span is
/// settled once its pairs' closing `v · span` falls below `2 (TOLERANCE − CERTIFIED)`, so
/// splitting stops far above this unless a point moves ~100 m in one step.
const MIN_SPAN: f64 = 1.0 / 65536.0;

/// What a certified interval is proved to keep between the shapes (metres, beyond the
/// clearance): 0.1 mm. Between it and [`TOLERANCE`] lies the gap that bounds the splitting.
const CERTIFIED: f32 = 1e-4;

/// How close a pair may be at the interval's own ends (the steps) before the interval is
/// rejected (metres, beyond the clearance): 0.2 mm. A span with one end there and the other
/// above [`TOLERANCE`] settles once `v · span` is below 1 mm.
const AT_STEPS: f32 = 2.0 * CERTIFIED;

/// The obstacle shapes at one instant: a step's precomputed slice (with where each arm's shapes
/// start in it), or each arm's shapes placed for this instant (none for arms no pair needs).
enum Obstacles<'s, 'a> {
    Step(&'a super::ShapeGroups, &'a [(usize, Vec<usize>)]),
    Placed(&'s [Placed<'a>]),
}

/// Every shape at one instant of the interval.
struct Snapshot<'s, 'a> {
    ego: &'s [(usize, PlacedShape<&'a ExactShape>)],
    arms: Obstacles<'s, 'a>,
}

/// A question about one pair of placed shapes, asked of whatever form its shapes take.
trait PairQuestion {
    /// What the question answers.
    type Answer;
    /// The answer for the ego shape `x` and the obstacle shape `y`.
    fn ask<A, B>(&self, x: &PlacedShape<A>, y: &PlacedShape<B>) -> Self::Answer
    where
        A: std::borrow::Borrow<ExactShape>,
        B: std::borrow::Borrow<ExactShape>;
}

/// Which lower bound on a pair's distance to compute, cheapest first.
#[derive(Clone, Copy)]
enum Bound {
    /// [`narrow::coarse_lower_distance`]: bounding round shapes.
    Coarse,
    /// [`narrow::lower_distance`]: bounding round shapes and boxes.
    Boxes,
}

impl PairQuestion for Bound {
    type Answer = f32;
    fn ask<A, B>(&self, x: &PlacedShape<A>, y: &PlacedShape<B>) -> f32
    where
        A: std::borrow::Borrow<ExactShape>,
        B: std::borrow::Borrow<ExactShape>,
    {
        match self {
            Bound::Coarse => narrow::coarse_lower_distance(x, y),
            Bound::Boxes => narrow::lower_distance(x, y),
        }
    }
}

/// [`narrow::refined_lower_distance_past`]: the exact shapes through parry (tightened by
/// Frank–Wolfe where GJK stalled and the bound would reject: at most the pair's clearance plus
/// [`TOLERANCE`]), with the direction that proves it.
struct ExactWithAxis {
    /// The bound at or below which the pair may be rejected (metres).
    decide: f32,
}

impl PairQuestion for ExactWithAxis {
    type Answer = (f32, Option<V3>);
    fn ask<A, B>(&self, x: &PlacedShape<A>, y: &PlacedShape<B>) -> (f32, Option<V3>)
    where
        A: std::borrow::Borrow<ExactShape>,
        B: std::borrow::Borrow<ExactShape>,
    {
        narrow::refined_lower_distance_past(x, y, self.decide)
    }
}

/// [`narrow::axis_lower_distance`] along a pair's axis, or without one along the direction
/// between the shapes' bounding cores (`geometry::axis::guess`): a lower bound on the exact
/// bound, `None` where there is no direction or a shape has no support function.
struct Along(Option<V3>);

impl PairQuestion for Along {
    type Answer = Option<f32>;
    fn ask<A, B>(&self, x: &PlacedShape<A>, y: &PlacedShape<B>) -> Option<f32>
    where
        A: std::borrow::Borrow<ExactShape>,
        B: std::borrow::Borrow<ExactShape>,
    {
        let d = self.0.or_else(|| axis::guess(x, y))?;
        narrow::axis_lower_distance(x, y, &d)
    }
}

impl Snapshot<'_, '_> {
    /// `question` asked of `pair`'s shapes at this instant.
    fn ask<Q: PairQuestion>(
        &self,
        pair: &Pair,
        statics: &super::ShapeGroups,
        question: &Q,
    ) -> Q::Answer {
        let e = &self.ego[pair.ego].1;
        match pair.arm {
            None => question.ask(e, &statics.shapes[pair.shape]),
            Some(k) => match &self.arms {
                Obstacles::Step(slice, starts) => {
                    question.ask(e, &slice.shapes[starts[k].0 + pair.shape])
                }
                Obstacles::Placed(arms) => question.ask(e, &arms[k][pair.shape].1),
            },
        }
    }
}

impl World {
    /// Is the ego at `q` free at the fractional time `time` (obstacles between their poses at
    /// `⌊time⌋` and `⌊time⌋ + 1`, in a straight joint-space line)? A direct sampled test,
    /// independent of the certification above: what fine-grained plan checks are built on.
    /// Counts one collision check.
    pub fn is_free_at_time(&self, q: &[f64], time: f64) -> Result<bool> {
        self.validate(q)?;
        if !(time.is_finite() && time >= 0.0) {
            return Err(crate::error::RobotError::spec(
                "time",
                format!("{time} is not a non-negative number of steps"),
            ));
        }
        self.counters.add_collision_checks(1);
        let s = &*self.scene;
        let t = time.floor() as usize;
        let frac = time - t as f64;
        let ego = s.ego.placed_shapes(q, &s.ego_frame);
        let movers = s.movers();
        let (mut c, mut theirs) = (Vec::new(), Vec::new());
        for k in 0..movers.len() {
            movers.place_into(k, t, frac, &mut c, &mut theirs);
            // the mover's clearance: that of its shapes in a slice, and the widest its spread
            // adds to one of them at either end of the interval
            let (start, ref links) = s.obstacle_shapes[k];
            let last = s.slices.len() - 1;
            let spread = (start..start + links.len())
                .map(|j| {
                    s.slices[t.min(last)]
                        .spread_of(j)
                        .max(s.slices[(t + 1).min(last)].spread_of(j))
                })
                .fold(0.0f32, f32::max);
            let clearance = s
                .rules
                .slice_clearance
                .get(start)
                .copied()
                .unwrap_or(s.clearance as f32)
                + spread;
            if ego.iter().any(|(la, a)| {
                theirs.iter().any(|(lb, b)| {
                    s.pair_tested(*la, Some((k, *lb))) && narrow::within(a, b, clearance)
                })
            }) {
                return Ok(false);
            }
        }
        let statics = &s.statics.shapes;
        Ok(!ego.iter().any(|(la, a)| {
            s.pair_tested(*la, None)
                && statics.iter().enumerate().any(|(i, b)| {
                    s.rules
                        .static_rule(*la, i)
                        .is_some_and(|clearance| narrow::within(a, b, clearance))
                })
        }))
    }
}
