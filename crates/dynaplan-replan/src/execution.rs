//! The independent check of what the robot did: its executed configurations (one per step,
//! straight lines between) against the true obstacles, sampled.

use dynaplan_robot::{RobotError, World};

/// The first instant (world step, fractional) at which the robot following `executed` (one
/// configuration per step from `start_step`) touches an obstacle of `world`, or `None`: every
/// step and `substeps − 1` instants inside every step interval, the world's direct test
/// ([`World::is_free_at_time`], independent of any planner's certificate), then the last
/// configuration held until step `hold_until` (checked the same way). Checks are made on a fork
/// of `world`.
pub fn first_collision(
    executed: &[Vec<f64>],
    start_step: usize,
    world: &World,
    substeps: usize,
    hold_until: usize,
) -> Result<Option<f64>, RobotError> {
    let world = world.fork();
    let n = substeps.max(1);
    let Some(last) = executed.last() else {
        return Ok(None);
    };
    let end = (start_step + executed.len() - 1).max(hold_until);
    let at = |t: usize| -> &[f64] {
        executed
            .get(t - start_step)
            .map_or(last.as_slice(), Vec::as_slice)
    };
    let mut q = vec![0.0; last.len()];
    if !world.is_free_at_time(at(start_step), start_step as f64)? {
        return Ok(Some(start_step as f64));
    }
    for t in start_step..end {
        let (a, b) = (at(t), at(t + 1));
        for k in 1..=n {
            let f = k as f64 / n as f64;
            for ((x, p), r) in q.iter_mut().zip(a).zip(b) {
                *x = p + f * (r - p);
            }
            let time = t as f64 + f;
            if !world.is_free_at_time(&q, time)? {
                return Ok(Some(time));
            }
        }
    }
    Ok(None)
}
