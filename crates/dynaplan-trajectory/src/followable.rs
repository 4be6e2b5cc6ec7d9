//! A plan made followable, whatever it takes: smoothing, the repair along its path, and last a
//! search in the rest-to-rest model.
//!
//! [`followable`] is what leaves the library: [`time_plan`] first (the plan's schedule
//! smoothed, or the earliest safe timing of its path); where no timing of the path is free — the
//! plan squeezes between obstacles at a speed no limited acceleration reaches — the `fallback`
//! planner plans the problem again in the rest-to-rest model
//! ([`RestToRestChecker::problem`]), where every edge lasts what its law needs and is certified
//! as followed; with SIPP that plan is the earliest among those that stop at every vertex. Its
//! trajectory is certified once more as it is given.

use std::sync::Arc;

use dynaplan_core::{Plan, Planner, Problem};
use dynaplan_robot::World;

use crate::error::TimingError;
use crate::rest_to_rest_checker::RestToRestChecker;
use crate::retime::{Schedule, Timing, TimingConfig, time_plan};

/// The followable, certified trajectory of `plan` for `problem` in `world` (module docs):
/// `fallback` plans again in the rest-to-rest model where no timing of the plan's path is free
/// (`None`: [`TimingError::NoSafeTiming`] then).
pub fn followable(
    plan: &Plan,
    problem: &Problem,
    world: &Arc<World>,
    config: &TimingConfig,
    fallback: Option<&dyn Planner>,
) -> Result<Timing, TimingError> {
    let before = world.counts().interval_checks;
    let first = time_plan(plan, plan.roadmap_in(problem), world, config);
    let (Err(TimingError::NoSafeTiming(why)), Some(planner)) = (&first, fallback) else {
        return first;
    };
    let checker = Arc::new(RestToRestChecker::new(
        world.clone(),
        config.limits.clone(),
        config.step_seconds,
    )?);
    let model = checker.problem(problem)?;
    let again = match planner.plan(&model).result {
        Ok(p) => p,
        Err(failure) => {
            return Err(TimingError::NoSafeTiming(format!(
                "{why}; and {} finds no plan that stops at every vertex: {failure}",
                planner.name()
            )));
        }
    };
    let mut timing = time_plan(&again, again.roadmap_in(&model), world, config)?;
    timing.report.schedule = Schedule::Replanned;
    timing.report.plan_arrival = plan.arrival_time().unwrap_or(timing.report.start_step);
    timing.report.interval_checks = world.counts().interval_checks - before;
    Ok(timing)
}
