//! What a session remembers from one revision to the next, and when it still answers.
//!
//! A revision brings a new world, but a prediction revised is often the old one from now on:
//! a new goal once announced, a speed once known, is the truth from then on; an arm that stays
//! stopped is predicted at the next step as it was at this one, one step later. Where the
//! world at step `now` agrees with a remembered one from some step on
//! ([`World::agrees_with`], shifted or not), its answers carry over:
//!
//! - [`CheckedSteps`]: the steps of a schedule found free (the interval to the next step and
//!   the pose at it, keyed by the two configurations): a schedule check asks again only what
//!   is new. A robot holding at its goal while the stopped arm is predicted one step later is
//!   the same question, shifted.
//! - [`CarriedChecks`]: the check caches of the latest searches ([`CheckCache::continuing`]):
//!   a search asks the world only what the last one in an agreeing world did not (the
//!   robot on its way to a refuge while the goal stays out of reach searches the same
//!   time-expanded roadmap again, each time from a new mid-edge vertex).
//! - [`Failures`]: the searches to the goal that found **no** plan (the open list exhausted).
//!   Every state such a search reached has no plan either, in its world and on its roadmap: a
//!   plan from it would extend the way there into a plan from the start. So where the robot
//!   stands now at a state a failed search reached (or at that search's start, shifted in
//!   time), in a world that agrees from now on, on a roadmap within the search's, the goal is
//!   out of reach without a search. That is the revision that repeats: the robot holding at a
//!   refuge while the goal stays out of reach, which searched the same time-expanded roadmap
//!   again at every revision.

use std::collections::HashSet;
use std::sync::Arc;

use dynaplan_core::{CheckCache, CollisionChecker, Problem, ResumableSearch, Roadmap};
use dynaplan_robot::World;

/// The memories of each kind kept, failed searches and check caches (the latest ones: one per
/// predicted set a replan tries).
pub(crate) const KEPT: usize = 4;

/// The shift `d` such that `world` from `now` on is `then` (a world remembered at step `from`)
/// from `now − d` on: none (the same prediction), or `now − from` (a prediction one step
/// later for each step since, as for an arm that stays stopped).
fn shift_between(world: &World, now: usize, then: &World, from: usize) -> Option<usize> {
    if now < from {
        return None;
    }
    [0, now - from]
        .into_iter()
        .find(|&d| world.agrees_with(now, then, now - d))
}

/// The check caches of the latest searches, each with its world and the step it was made at:
/// a search in a world that agrees with one of them from now on starts knowing what that
/// one's checks found (module docs).
#[derive(Clone, Default)]
pub(crate) struct CarriedChecks {
    kept: Vec<(Arc<World>, usize, Arc<CheckCache>)>,
}

impl CarriedChecks {
    /// A cache over `world` for the searches at step `now`, going on from a kept one whose
    /// world agrees from now on, and kept itself for the next searches; with `carry` off, a
    /// fresh one, kept for nothing.
    pub(crate) fn cache_for(
        &mut self,
        world: &Arc<World>,
        now: usize,
        carry: bool,
    ) -> Arc<CheckCache> {
        let inner: Arc<dyn CollisionChecker> = world.clone();
        if !carry {
            return Arc::new(CheckCache::new(inner));
        }
        let earlier = self.kept.iter().rev().find_map(|(then, from, cache)| {
            shift_between(world, now, then, *from).map(|d| (cache, d))
        });
        let cache = Arc::new(match earlier {
            Some((cache, d)) => CheckCache::continuing(inner, cache, d, now),
            None => CheckCache::new(inner),
        });
        if self.kept.len() == KEPT {
            self.kept.remove(0);
        }
        self.kept.push((world.clone(), now, cache.clone()));
        cache
    }
}

/// How a remembered world's answers carry over to a world revised at step `now`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Carry {
    /// The revised world from `now` on is the remembered one from `now − d` on.
    Shifted(usize),
    /// The two rest alike (every obstacle resting in the same place, the same statics and
    /// rules), though not before: a question at or after the revised world's rest step (this
    /// one) answers as the remembered world's at its own. An arm predicted stopped is predicted
    /// so at each step, its alternative going on one step later each time to end where it
    /// ended: a schedule's steps once both rest are the same questions.
    AtRest(usize),
}

/// The steps of schedules found free in one world (module docs).
#[derive(Clone)]
pub(crate) struct CheckedSteps {
    world: Arc<World>,
    /// The first step checked in `world`.
    from: usize,
    /// The step `world` rests from: steps after it are remembered as it.
    rest: usize,
    free: HashSet<StepKey>,
}

/// A step of a schedule: the configurations at `t` and `t + 1` (as bits) and `t`.
type StepKey = (Box<[u64]>, Box<[u64]>, usize);

fn key(a: &[f64], b: &[f64], t: usize) -> StepKey {
    let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect();
    (bits(a), bits(b), t)
}

/// The step `world` rests from: nothing moves from it on.
fn rest_step(world: &World) -> usize {
    world.horizon().saturating_sub(1)
}

impl CheckedSteps {
    /// None checked yet in `world`, from step `from` on.
    pub(crate) fn new(world: Arc<World>, from: usize) -> CheckedSteps {
        CheckedSteps {
            rest: rest_step(&world),
            world,
            from,
            free: HashSet::new(),
        }
    }

    /// How this memory answers for `world` revised at `now`, where it does: shifted (none,
    /// or the robot holding behind a stopped arm: one a step), or at rest only.
    pub(crate) fn carry_for(&self, world: &World, now: usize) -> Option<Carry> {
        if let Some(d) = shift_between(world, now, &self.world, self.from) {
            return Some(Carry::Shifted(d));
        }
        let rest = rest_step(world);
        world
            .agrees_with(rest, &self.world, self.rest)
            .then_some(Carry::AtRest(rest))
    }

    /// Whether the step `a` at `t` → `b` at `t + 1` is known free by `carry`.
    pub(crate) fn knows_free(&self, a: &[f64], b: &[f64], t: usize, carry: Carry) -> bool {
        match carry {
            Carry::Shifted(d) => t >= d && self.free.contains(&key(a, b, (t - d).min(self.rest))),
            Carry::AtRest(rest) => t >= rest && self.free.contains(&key(a, b, self.rest)),
        }
    }

    /// Remembers the step `a` at `t` → `b` at `t + 1` as free (from the rest step on, as the
    /// rest step: the same question).
    pub(crate) fn insert(&mut self, a: &[f64], b: &[f64], t: usize) {
        self.free.insert(key(a, b, t.min(self.rest)));
    }
}

/// The latest searches to the goal that found no plan, with their worlds (module docs).
#[derive(Default)]
pub(crate) struct Failures {
    kept: Vec<(Box<dyn ResumableSearch>, Arc<World>)>,
}

impl Clone for Failures {
    fn clone(&self) -> Self {
        Failures {
            kept: self
                .kept
                .iter()
                .map(|(s, w)| (s.boxed_clone(), w.clone()))
                .collect(),
        }
    }
}

impl Failures {
    /// Keeps `search` (which found no plan in `world`), the oldest given up past
    /// [`KEPT`].
    pub(crate) fn remember(&mut self, search: Box<dyn ResumableSearch>, world: Arc<World>) {
        if self.kept.len() == KEPT {
            self.kept.remove(0);
        }
        self.kept.push((search, world));
    }

    /// Whether `problem` (a search to the goal in `world`, on the session's roadmap `base`
    /// or it with one vertex added) is known to find no plan (module docs). Problems with a
    /// deadline or a known goal window are never answered.
    pub(crate) fn known(&self, world: &World, problem: &Problem, base: &Arc<Roadmap>) -> bool {
        let now = problem.start_time();
        let plain = |p: &Problem| p.deadline().is_none() && p.goal_hold().is_none();
        plain(problem)
            && self.kept.iter().any(|(search, then)| {
                let p = search.problem();
                let t0 = p.start_time();
                plain(p)
                    && p.goal() == problem.goal()
                    && p.goal_test() == problem.goal_test()
                    && now >= t0
                    && within(problem.roadmap_arc(), base, p.roadmap_arc())
                    && [now, t0].into_iter().any(|t| {
                        search.reached(problem.start(), t) && world.agrees_with(now, then, t)
                    })
            })
    }
}

/// Whether every vertex and edge of `roadmap` is one of `other`'s (the same index, place and
/// steps). Both are `base` or `base` with one vertex added after its own
/// (`Session::roadmap_from`), so only the added vertex and its edges can differ.
fn within(roadmap: &Arc<Roadmap>, base: &Arc<Roadmap>, other: &Arc<Roadmap>) -> bool {
    let n = base.len();
    if Arc::ptr_eq(roadmap, base) || Arc::ptr_eq(roadmap, other) {
        return other.len() >= n;
    }
    if roadmap.len() != n + 1 || other.len() != n + 1 {
        return false;
    }
    let here = n as u32;
    let has = |r: &Roadmap, from: u32, to: u32, steps: u32| {
        r.neighbors(from)
            .iter()
            .any(|e| e.to == to && e.steps == steps)
    };
    roadmap.vertex(here) == other.vertex(here)
        && roadmap.neighbors(here).iter().all(|e| {
            has(other, here, e.to, e.steps)
                && (e.to == here
                    || roadmap
                        .neighbors(e.to)
                        .iter()
                        .filter(|back| back.to == here)
                        .all(|back| has(other, e.to, here, back.steps)))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DeviationKind, Truth};
    use dynaplan_robot::TimeModel;

    /// A speed revised: the other arm keeps to its path at another pace, so the two worlds
    /// differ before they rest and agree once both do — schedule steps from the rest step on
    /// carry over, and no step before it.
    #[test]
    fn steps_at_rest_carry_over_to_a_world_that_rests_alike_and_no_others() {
        let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
        let instance = dynaplan_testkit::accepted(&generator, 3, false);
        let truth = Truth::draw(&instance.world, DeviationKind::Speed, 3);
        let first = Arc::new(truth.predicted_world(0).unwrap());
        let revised = Arc::new(truth.predicted_world(5).unwrap());
        let (a, b) = (vec![0.1; first.dof()], vec![0.2; first.dof()]);
        let (rest, revised_rest) = (rest_step(&first), rest_step(&revised));
        let mut steps = CheckedSteps::new(first.clone(), 0);
        steps.insert(&a, &b, 1);
        steps.insert(&a, &b, rest + 4);
        let carry = steps.carry_for(&revised, 5);
        assert_eq!(carry, Some(Carry::AtRest(revised_rest)));
        let carry = carry.unwrap();
        for t in [revised_rest, revised_rest + 1, revised_rest + 30] {
            assert!(steps.knows_free(&a, &b, t, carry), "step {t}");
        }
        assert!(!steps.knows_free(&b, &a, revised_rest, carry));
        for t in [1, revised_rest - 1] {
            assert!(
                !steps.knows_free(&a, &b, t, carry),
                "step {t} is before rest"
            );
        }
        // a world resting elsewhere (the arm turned to a new goal) carries nothing
        let turned = Truth::draw(&instance.world, DeviationKind::NewGoal, 3);
        let elsewhere = turned.true_world().unwrap();
        assert_eq!(steps.carry_for(&elsewhere, 5), None);
    }
}
