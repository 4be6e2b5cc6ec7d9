//! Batched checks: one configuration against the obstacles at a run of steps, the question
//! SIPP's safe-interval table asks once per vertex. The ego is placed once for the whole run
//! (forward kinematics, the shapes' boxes), what does not move with time — the static geometry,
//! the ego's own links — is tested once, and each step then tests only the moving obstacles
//! placed at it, behind a cull of the ego's whole box against each obstacle's. The answers and
//! the counts are those of [`World::is_free`] at each step.

use std::ops::{ControlFlow, Range};

use super::{ShapeGroups, World, grow_box};
use crate::error::Result;
use crate::geometry::placed::{ExactShape, PlacedShape};
use crate::geometry::primitives::{Aabb, V3};
use crate::geometry::{axis, narrow};
use crate::self_collision::PairScratch;

/// The ego placed at one configuration, with what does not move with time (the static
/// geometry, the ego's own links) tested: the part of a check that is the same at every step.
pub(crate) struct PlacedEgo<'w> {
    /// The placed shapes with their links: every shape where self-collision is checked (in
    /// placement order, as its pairs number them), else those of the moving links.
    placed: Vec<(usize, PlacedShape<&'w ExactShape>)>,
    /// Where the moving links' shapes start in `placed`.
    first_moving: usize,
    /// The ego's whole box grown by the widest clearance.
    whole: Aabb,
    /// Whether the ego hits what never moves (then it collides at every step).
    never_free: bool,
    /// The self-collision pairs' scratch, kept from one pose to the next.
    pairs: PairScratch,
}

impl PlacedEgo<'_> {
    /// Storage for [`World::place_ego_into`], holding no ego yet.
    pub(crate) fn empty() -> Self {
        PlacedEgo {
            placed: Vec::new(),
            first_moving: 0,
            whole: Aabb::EMPTY,
            never_free: false,
            pairs: PairScratch::default(),
        }
    }
}

impl World {
    /// Whether the ego at `q` is free at each step of `steps`, written to `out` (cleared
    /// first, one entry per step): the same answers and the same count, one collision check a
    /// step, as [`World::is_free`] at each of them, with the ego placed once.
    pub fn free_steps(&self, q: &[f64], steps: Range<usize>, out: &mut Vec<bool>) -> Result<()> {
        self.validate(q)?;
        out.clear();
        if steps.is_empty() {
            return Ok(());
        }
        self.counters.add_collision_checks(steps.len() as u64);
        let ego = self.place_ego(q);
        let mut scratch = StepScratch::default();
        out.extend(steps.map(|t| !self.placed_collides(&ego, t, &mut scratch)));
        Ok(())
    }

    /// The ego at `q` (validated) placed, and tested against what never moves.
    pub(crate) fn place_ego(&self, q: &[f64]) -> PlacedEgo<'_> {
        let mut ego = PlacedEgo::empty();
        self.place_ego_into(q, &mut ego);
        ego
    }

    /// [`World::place_ego`] into `ego`, reusing its storage (and the self-collision pairs'
    /// separating axes of the pose before).
    pub(crate) fn place_ego_into<'w>(&'w self, q: &[f64], ego: &mut PlacedEgo<'w>) {
        let s = &*self.scene;
        // every shape where the self-collision pairs need them
        let from = if s.self_check.is_some() {
            0
        } else {
            s.moving_from
        };
        ego.placed.clear();
        let placed = &mut ego.placed;
        let _ = s
            .ego
            .for_each_placed_shape(q, &s.ego_frame, from, |link, shape| {
                placed.push((link, shape));
                ControlFlow::Continue(())
            });
        ego.first_moving = ego
            .placed
            .iter()
            .position(|(link, _)| *link >= s.moving_from)
            .unwrap_or(ego.placed.len());
        let moving = &ego.placed[ego.first_moving..];
        ego.never_free = moving
            .iter()
            .any(|(link, shape)| s.static_hits(*link, shape))
            || s.self_check
                .as_ref()
                .is_some_and(|check| check.collides_among(&ego.placed, &mut ego.pairs));
        // the ego's whole box, grown by the widest clearance: a step where every obstacle's box
        // misses it is decided without a pair test
        let reach = if s.rules.active {
            s.rules.widest
        } else {
            (s.clearance as f32).max(0.0)
        };
        ego.whole = grow_box(
            &ego.placed[ego.first_moving..]
                .iter()
                .fold(Aabb::EMPTY, |acc, (_, p)| acc.merge(&p.aabb)),
            reach,
        );
    }

    /// Whether the placed ego collides at step `t`: the answer of [`World::is_free`] (negated),
    /// nothing counted (`scratch`: what one step hands the next).
    pub(crate) fn placed_collides(
        &self,
        ego: &PlacedEgo<'_>,
        t: usize,
        scratch: &mut StepScratch,
    ) -> bool {
        let s = &*self.scene;
        let step = t.min(s.slices.len() - 1);
        let slice = &s.slices[step];
        ego.never_free
            || s.fixed_links_hit[step]
            || slice.groups.iter().any(|g| g.0.overlaps(&ego.whole))
                && self.hits_slice(&ego.placed[ego.first_moving..], slice, scratch)
    }

    /// Whether the placed ego touches a moving obstacle of `slice` (one step's): every pair the
    /// bounding and inner shapes settle first, then the pairs they leave open, each first
    /// against the axis that separated it at an earlier step (`geometry::axis`), then by parry;
    /// a collision any cheap test finds costs no parry query.
    fn hits_slice(
        &self,
        placed: &[(usize, PlacedShape<&ExactShape>)],
        slice: &ShapeGroups,
        scratch: &mut StepScratch,
    ) -> bool {
        let s = &*self.scene;
        let StepScratch { open, axes } = scratch;
        open.clear();
        let settled = placed.iter().enumerate().any(|(k, (link, shape))| {
            s.slice_settles_hit(*link, shape, slice, &mut |j, c| {
                open.push((k, j, c));
                false
            })
        });
        if settled {
            return true;
        }
        let width = slice.shapes.len();
        if axes.len() < placed.len() * width {
            axes.resize(placed.len() * width, None);
        }
        open.iter().any(|&(k, j, c)| {
            let (x, y) = (&placed[k].1, &slice.shapes[j]);
            let axis = &mut axes[k * width + j];
            // what the axis must prove: the margin parry is asked about, or for an overlap
            // test a tenth of a millimetre
            let margin = if c > 0.0 {
                c + narrow::PARRY_DISTANCE_SLACK
            } else {
                axis::OVERLAP_PROOF
            };
            if let Some(d) = axis
                && axis::separates(x, y, d, margin)
            {
                return false;
            }
            // no axis that works: the direction between the shapes' cores may
            if let Some(d) = axis::guess(x, y)
                && axis::separates(x, y, &d, margin)
            {
                *axis = Some(d);
                return false;
            }
            let asked = if c > 0.0 {
                narrow::gjk_within(x, y, margin)
            } else {
                narrow::gjk_intersects(x, y)
            };
            match asked {
                Some((near, d)) => {
                    *axis = d;
                    near
                }
                None => narrow::exact(x, y, c),
            }
        })
    }
}

/// What one step of a batched check hands the next: the pairs left open (scratch space) and,
/// per pair of an ego shape and an obstacle shape, the direction that last separated them.
#[derive(Default)]
pub(crate) struct StepScratch {
    open: Vec<(usize, usize, f32)>,
    axes: Vec<Option<V3>>,
}
