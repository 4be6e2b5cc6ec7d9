//! A trial of the continuous model shared by the tests: a random short motion, certified or
//! not, and when certified checked free at 100 instants by worlds frozen at each.

#![allow(dead_code)]

use dynaplan_robot::cspace::interpolate_into;
use dynaplan_robot::{TimeModel, World};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

/// What a trial found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trial {
    /// The motion's end poses are not free: nothing to certify.
    Blocked,
    /// The interval was certified (and is free at every instant sampled).
    Certified,
    /// The interval was refused.
    Rejected,
}

/// Counts of trials.
#[derive(Debug, Default)]
pub struct Tally {
    /// Trials whose end poses were free.
    pub free_at_ends: usize,
    /// Of those, the certified ones.
    pub certified: usize,
    /// Of those, the rejected ones.
    pub rejected: usize,
}

impl Tally {
    /// Counts one trial.
    pub fn add(&mut self, trial: Trial) {
        match trial {
            Trial::Blocked => {}
            Trial::Certified => {
                self.free_at_ends += 1;
                self.certified += 1;
            }
            Trial::Rejected => {
                self.free_at_ends += 1;
                self.rejected += 1;
            }
        }
    }
}

/// Whether the ego collides anywhere on the interval `[t, t + 1]` moving from `qa` to `qb`,
/// sampled at `n` sub-steps, each a world frozen at that instant ([`World::frozen_at`]).
pub fn sampled_collision(w: &World, qa: &[f64], qb: &[f64], t: usize, n: usize) -> bool {
    let mut q = vec![0.0; qa.len()];
    (0..=n).any(|k| {
        interpolate_into(qa, qb, k, n, &mut q);
        let frozen = w.frozen_at(t as f64 + k as f64 / n as f64).unwrap();
        !frozen.is_free(&q, 0).unwrap()
    })
}

/// One trial in `w`: a random configuration in `[0, 3.1)` per joint, a motion of at most
/// 0.05 per joint from it (clamped to `[0, upper]` of the first joint's limit), a random step in
/// `0..7`; a certified interval must be free at 100 sub-steps.
pub fn interval_trial(w: &World, rng: &mut ChaCha8Rng) -> Trial {
    let dof = w.dof();
    let upper = w.ego().chain().dofs()[0].upper;
    let qa: Vec<f64> = (0..dof).map(|_| rng.random_range(0.0..3.1)).collect();
    let qb: Vec<f64> = qa
        .iter()
        .map(|v| (v + rng.random_range(-0.05..0.05)).clamp(0.0, upper))
        .collect();
    let t = rng.random_range(0..7);
    if !(w.is_free(&qa, t).unwrap() && w.is_free(&qb, t + 1).unwrap()) {
        return Trial::Blocked;
    }
    if w.is_free_between(&qa, &qb, t).unwrap() {
        assert!(
            !sampled_collision(w, &qa, &qb, t, 100),
            "certified but collides at t = {t}: {qa:?} → {qb:?}"
        );
        Trial::Certified
    } else {
        Trial::Rejected
    }
}

/// The world of a problem of preset `env` (a small roadmap, continuous time), drawn from `seed`.
pub fn preset_world(env: &str, seed: u64) -> World {
    let generator = dynaplan_testkit::generator_in(env, 20, 5, TimeModel::Continuous);
    let instance = dynaplan_testkit::any_problem(&generator, seed);
    (*instance.world).clone()
}

/// A configuration drawn uniformly inside the ego's limits.
pub fn random_configuration(world: &World, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let chain = world.ego().chain();
    let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
    lo.iter()
        .zip(&hi)
        .map(|(a, b)| a + (b - a) * rng.random::<f64>())
        .collect()
}
