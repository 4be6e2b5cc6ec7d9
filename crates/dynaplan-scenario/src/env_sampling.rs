//! The per-element draws of an environment preset, each from a caller-given seeded RNG: obstacle
//! bases, the number of static cuboids and the cuboids themselves. The generator composes them
//! into problems; their order of draws is part of what a seed means.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{Rng, RngExt};

use crate::preset::BaseDistribution;
use crate::preset::Environment;
use dynaplan_robot::{Cuboid, Result, RobotError};

/// A value uniform in `[range[0], range[1])`.
fn uniform(rng: &mut impl Rng, range: [f64; 2]) -> f64 {
    range[0] + (range[1] - range[0]) * rng.random::<f64>()
}

/// Draws obstacle arm `i`'s base pose from `env`'s distribution for it.
pub fn obstacle_base(env: &Environment, i: usize, rng: &mut impl Rng) -> Result<Isometry3<f64>> {
    let o = env
        .preset()
        .obstacles
        .get(i)
        .ok_or_else(|| RobotError::spec(env.name(), format!("there is no obstacle arm {i}")))?;
    match &o.base {
        BaseDistribution::Fixed { pose } => pose.to_isometry(),
        BaseDistribution::Polar {
            radius,
            angle,
            x_offset,
            z,
            min_y,
            yaw_offset,
        } => {
            const TRIES: usize = 10_000;
            for _ in 0..TRIES {
                let r = uniform(rng, *radius);
                let a = uniform(rng, *angle);
                let x0 = uniform(rng, *x_offset);
                let (x, y) = (x0 + r * a.cos(), r * a.sin());
                if min_y.is_some_and(|m| y <= m) {
                    continue;
                }
                return Ok(Isometry3::from_parts(
                    Translation3::new(x, y, *z),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_offset + a),
                ));
            }
            Err(RobotError::spec(
                env.name(),
                format!("obstacle {i}: no base with y > {min_y:?} in {TRIES} draws"),
            ))
        }
    }
}

/// Draws the number of static cuboids of a problem of `env`.
pub fn cuboid_count(env: &Environment, rng: &mut impl Rng) -> usize {
    let [lo, hi] = env.preset().cuboids.count;
    if lo == hi {
        lo
    } else {
        rng.random_range(lo..=hi)
    }
}

/// Draws one axis-aligned cuboid of `env` (callers reject it against starts, goals and
/// obstacles).
pub fn cuboid(env: &Environment, rng: &mut impl Rng) -> Cuboid {
    let c = &env.preset().cuboids;
    let center = [
        uniform(rng, c.center),
        uniform(rng, c.center),
        uniform(rng, c.center),
    ];
    let half = [
        uniform(rng, c.half_extent),
        uniform(rng, c.half_extent),
        uniform(rng, c.half_extent),
    ];
    Cuboid::axis_aligned(center, half)
}
