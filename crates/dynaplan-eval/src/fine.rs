//! A fine-grained check of a plan between the steps, independent of the planners' collision
//! models: the ego and the obstacles sampled at `substeps` instants of every step interval
//! (straight joint-space lines for both, obstacles held after their trajectories), each instant
//! a direct collision test ([`World::is_free_at_time`]).

use dynaplan_core::cspace::interpolate_into;
use dynaplan_core::{Plan, Problem};
use dynaplan_robot::{RobotError, World};

/// The first sampled instant (in steps, fractional) at which the ego collides while following
/// `plan`, or `None`. The instants are `t + k / substeps` for every step `t` of the plan and
/// `k = 1..substeps` (the steps themselves are the validator's). Checks are made on a fork of
/// `world`, so no planner's counts change.
pub fn first_collision_between(
    world: &World,
    problem: &Problem,
    plan: &Plan,
    substeps: usize,
) -> Result<Option<f64>, RobotError> {
    let world = world.fork();
    let roadmap = plan.roadmap_in(problem);
    let n = substeps.max(1);
    let mut q = vec![0.0; roadmap.dof()];
    for w in plan.waypoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (qa, qb) = (roadmap.vertex(a.vertex), roadmap.vertex(b.vertex));
        let steps = b.time.saturating_sub(a.time);
        for step in 0..steps {
            for k in 1..n {
                // the ego's place along this leg at step + k / n
                let s = (step * n + k, steps * n);
                if a.vertex == b.vertex {
                    q.copy_from_slice(qa);
                } else {
                    interpolate_into(qa, qb, s.0, s.1, &mut q);
                }
                let time = (a.time + step) as f64 + k as f64 / n as f64;
                if !world.is_free_at_time(&q, time)? {
                    return Ok(Some(time));
                }
            }
        }
    }
    Ok(None)
}
