//! How often two collision models of one arm give the same answer: arm–arm placements drawn as
//! an environment draws them, each judged by both models.
//!
//! Used to choose a collision model (fitted capsules against the convex hulls the reference
//! collides, say): [`model_agreement`] places the ego at the environment's base and one obstacle
//! arm at a base drawn from the environment's distribution for obstacle arm 0, both at
//! configurations uniform in the preset's sample range within the joint limits, and asks each
//! model whether the two copies touch.

use dynaplan_robot::nalgebra::Isometry3;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

use dynaplan_robot::{Arm, Result, RobotError};
use dynaplan_scenario::{Environment, env_sampling};

/// Counts of the answers of model A and model B on the same placements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Agreement {
    /// Placements judged.
    pub placements: usize,
    /// Both models say the arms touch.
    pub both_collide: usize,
    /// Both say they are apart.
    pub both_free: usize,
    /// Only model A says they touch.
    pub only_a: usize,
    /// Only model B says they touch.
    pub only_b: usize,
}

impl Agreement {
    /// Fraction of placements with the same answer.
    pub fn rate(&self) -> f64 {
        if self.placements == 0 {
            return 1.0;
        }
        (self.both_collide + self.both_free) as f64 / self.placements as f64
    }
}

fn uniform_in(arm: &Arm, range: Option<[f64; 2]>, rng: &mut ChaCha8Rng) -> Vec<f64> {
    arm.chain()
        .dofs()
        .iter()
        .map(|d| {
            let (mut lo, mut hi) = (d.lower, d.upper);
            if let Some([a, b]) = range {
                (lo, hi) = (lo.max(a), hi.min(b));
                if lo > hi {
                    (lo, hi) = (d.lower, d.upper);
                }
            }
            if hi > lo {
                rng.random_range(lo..hi)
            } else {
                lo
            }
        })
        .collect()
}

/// Compares models `a` and `b` of `env`'s ego arm (same kinematics, other shapes) on
/// `placements` arm–arm placements drawn from `seed`.
///
/// Errors: an environment without obstacle arms, or models whose degrees of freedom differ from
/// each other or from the environment's obstacle arm.
pub fn model_agreement(
    env: &Environment,
    a: &Arm,
    b: &Arm,
    placements: usize,
    seed: u64,
) -> Result<Agreement> {
    if env.obstacle_arms().is_empty() {
        return Err(RobotError::spec(env.name(), "has no obstacle arm to place"));
    }
    let dof = env.obstacle_arms()[0].dof();
    if a.dof() != b.dof() || a.dof() != dof {
        return Err(RobotError::spec(
            "collision models",
            format!(
                "the models have {} and {} degrees of freedom, the environment's arms {dof}",
                a.dof(),
                b.dof()
            ),
        ));
    }
    let range = env.preset().sample_range;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ego_base: Isometry3<f64> = *env.ego_base();
    let mut out = Agreement::default();
    for _ in 0..placements {
        let base = env_sampling::obstacle_base(env, 0, &mut rng)?;
        let qa = uniform_in(a, range, &mut rng);
        let qb = uniform_in(a, range, &mut rng);
        let in_a = a.intersects_arm(&ego_base, &qa, a, &base, &qb)?;
        let in_b = b.intersects_arm(&ego_base, &qa, b, &base, &qb)?;
        out.placements += 1;
        match (in_a, in_b) {
            (true, true) => out.both_collide += 1,
            (false, false) => out.both_free += 1,
            (true, false) => out.only_a += 1,
            (false, true) => out.only_b += 1,
        }
    }
    Ok(out)
}
