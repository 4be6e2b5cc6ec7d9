//! The continuous-time certificate of a timed trajectory against the moving obstacles.
//!
//! Every step the ego is checked at (the discrete check, [`World::is_free`]) and every step
//! interval is certified by the world's conservative advancement
//! ([`World::is_free_between_along`]), whatever the world's own time model: during a motion's
//! step `i` the ego moves along the straight line from `λ(i)` to `λ(i + 1)` of its segment by
//! the piece's law, whose fastest speed in the interval ([`RestToRest::peak_speed`]) bounds how
//! far any point of a link can move; during a hold it is still. So a certified trajectory keeps
//! the shapes more than 0.1 mm (plus the world's clearance) apart at every instant, not only at
//! the steps.

use dynaplan_robot::{Progress, World};

use crate::error::TimingError;
use crate::rest_to_rest::RestToRest;
use crate::timed::{Piece, TimedTrajectory};

/// Where a timed trajectory touches an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Violation {
    /// The piece.
    pub piece: usize,
    /// The world step of the pose, or the step that starts the interval.
    pub step: usize,
    /// Whether the contact lies between two steps (else at `step` itself).
    pub between: bool,
}

/// The first place `trajectory` is not certified free in `world`, or `None`: its first pose,
/// then every piece's steps and intervals in time order. Counts the world's checks.
pub fn first_violation(
    trajectory: &TimedTrajectory,
    world: &World,
) -> Result<Option<Violation>, TimingError> {
    let Some(first) = trajectory.pieces.first() else {
        return Ok(None);
    };
    if !world.is_free(first.start(), first.start_step())? {
        return Ok(Some(Violation {
            piece: 0,
            step: first.start_step(),
            between: false,
        }));
    }
    for (k, piece) in trajectory.pieces.iter().enumerate() {
        let found = match piece {
            Piece::Hold {
                at,
                start_step,
                steps,
            } => hold_violation(world, at, *start_step, *steps)?,
            Piece::Move {
                from,
                to,
                start_step,
                steps,
                law,
            } => move_violation(
                world,
                (from, to),
                law,
                (*start_step, *steps, trajectory.step_seconds),
                true,
            )?,
        };
        if let Some((step, between)) = found {
            return Ok(Some(Violation {
                piece: k,
                step,
                between,
            }));
        }
    }
    Ok(None)
}

/// The first contact of the ego held at `q` from `t0` for `steps` steps (the pose at `t0` is
/// the caller's): `(step, between)`.
pub(crate) fn hold_violation(
    world: &World,
    q: &[f64],
    t0: usize,
    steps: usize,
) -> Result<Option<(usize, bool)>, TimingError> {
    for i in 0..steps {
        let t = t0 + i;
        if !world.is_free_between_along(q, q, t, &Progress::LINEAR)? {
            return Ok(Some((t, true)));
        }
        if !world.is_free(q, t + 1)? {
            return Ok(Some((t + 1, false)));
        }
    }
    Ok(None)
}

/// The first contact of the ego moving from `a` to `b` by `law` (stretched to `steps` steps of
/// `dt` seconds) from step `t0` (the pose at `t0` is the caller's, and the pose at the end too
/// unless `last_pose`): `(step, between)`.
pub(crate) fn move_violation(
    world: &World,
    (a, b): (&[f64], &[f64]),
    law: &RestToRest,
    (t0, steps, dt): (usize, usize, f64),
    last_pose: bool,
) -> Result<Option<(usize, bool)>, TimingError> {
    let lerp = |l: f64| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x + l * (y - x)).collect() };
    let mut la = 0.0;
    let mut qa = a.to_vec();
    for i in 0..steps {
        let t = t0 + i;
        let (ta, tb) = (i as f64 * dt, (i + 1) as f64 * dt);
        let lb = if i + 1 == steps {
            1.0
        } else {
            law.position(tb)
        };
        let qb = if i + 1 == steps { b.to_vec() } else { lerp(lb) };
        let span = lb - la;
        let free = if span <= 1e-12 {
            // no motion worth the name in this interval: the ego is still at `qa`
            world.is_free_between_along(&qa, &qa, t, &Progress::LINEAR)?
        } else {
            let at = |s: f64| ((law.position(ta + s * dt) - la) / span).clamp(0.0, 1.0);
            // the fastest the law moves in the interval, against its mean (1 by construction),
            // with a margin for rounding
            let rate = (law.peak_speed(ta, tb) * dt / span * (1.0 + 1e-6)).max(1.0);
            let progress = Progress {
                rate,
                at: Some(&at),
            };
            world.is_free_between_along(&qa, &qb, t, &progress)?
        };
        if !free {
            return Ok(Some((t, true)));
        }
        if (last_pose || i + 1 < steps) && !world.is_free(&qb, t + 1)? {
            return Ok(Some((t + 1, false)));
        }
        la = lb;
        qa = qb;
    }
    Ok(None)
}
