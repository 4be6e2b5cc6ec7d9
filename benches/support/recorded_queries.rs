//! The world queries a planner makes, recorded so that a benchmark can replay them one by one:
//! the configuration-time checks (`World::is_free`) and the step intervals
//! (`World::is_free_between`) it asked, in the order it asked them.

use std::sync::{Arc, Mutex};

use dynaplan::core::CollisionChecker;
use dynaplan::core::cspace::interpolate_into;
use dynaplan::robot::{CheckCounts, MotionCheck, RobotError, TimeModel, World};

/// One configuration checked at one step.
pub type PointQuery = (Vec<f64>, usize);
/// One step interval `t → t + 1` of a straight joint-space motion `from → to`.
pub type IntervalQuery = (Vec<f64>, Vec<f64>, usize);

/// The queries recorded so far.
#[derive(Default)]
pub struct Queries {
    /// Configuration-time checks.
    pub points: Vec<PointQuery>,
    /// Step intervals.
    pub intervals: Vec<IntervalQuery>,
}

/// A checker that answers as its world does and records every query the world evaluates,
/// expanding motions and waits into their poses and intervals exactly as the world walks them
/// (interval before pose, stopping at the first collision).
pub struct Recorder {
    world: World,
    queries: Arc<Mutex<Queries>>,
}

impl Recorder {
    /// Records the queries made to `world` into `queries`.
    pub fn new(world: World, queries: Arc<Mutex<Queries>>) -> Recorder {
        Recorder { world, queries }
    }

    /// Records `poses` of the motion and, with `intervals`, its intervals, in time order, as
    /// the world walks them: whether all were free (it stops at the first that is not).
    fn walk(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
        steps: usize,
        poses: std::ops::RangeInclusive<usize>,
        intervals: bool,
    ) -> bool {
        let mut q = vec![0.0; from.len()];
        let mut prev = from.to_vec();
        let mut log = self.queries.lock().unwrap();
        for k in 0..=steps {
            interpolate_into(from, to, k, steps, &mut q);
            if intervals && k > 0 {
                log.intervals.push((prev.clone(), q.clone(), t0 + k - 1));
                if !self
                    .world
                    .fork()
                    .is_free_between(&prev, &q, t0 + k - 1)
                    .unwrap()
                {
                    return false;
                }
            }
            if poses.contains(&k) {
                log.points.push((q.clone(), t0 + k));
                if !self.world.fork().is_free(&q, t0 + k).unwrap() {
                    return false;
                }
            }
            prev.copy_from_slice(&q);
        }
        true
    }
}

impl CollisionChecker for Recorder {
    fn dof(&self) -> usize {
        self.world.dof()
    }
    fn horizon(&self) -> usize {
        self.world.horizon()
    }
    fn speed(&self) -> f64 {
        self.world.speed()
    }
    fn validate(&self, q: &[f64]) -> Result<(), RobotError> {
        self.world.validate(q)
    }
    fn is_free(&self, q: &[f64], t: usize) -> Result<bool, RobotError> {
        self.queries.lock().unwrap().points.push((q.to_vec(), t));
        self.world.is_free(q, t)
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        let steps = self.world.motion_steps(from, to)?;
        let continuous = self.world.time_model() == TimeModel::Continuous;
        self.walk(from, to, t0, steps, 0..=steps, continuous);
        self.world.check_motion(from, to, t0)
    }
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError> {
        // as the world walks an interior: every interior pose first, then (all free) the
        // intervals
        let steps = self.world.motion_steps(from, to)?;
        let continuous = self.world.time_model() == TimeModel::Continuous;
        if self.walk(from, to, t0, steps, 1..=steps.saturating_sub(1), false) && continuous {
            #[allow(clippy::reversed_empty_ranges)]
            self.walk(from, to, t0, steps, 1..=0, true);
        }
        self.world.check_motion_interior(from, to, t0)
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        let steps = to_t.saturating_sub(from_t);
        let continuous = self.world.time_model() == TimeModel::Continuous;
        self.walk(q, q, from_t, steps, 0..=steps, continuous);
        self.world.check_wait(q, from_t, to_t)
    }
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError> {
        if self.world.time_model() == TimeModel::Continuous {
            let mut log = self.queries.lock().unwrap();
            log.intervals.push((from.to_vec(), to.to_vec(), t));
        }
        self.world.is_free_between(from, to, t)
    }
    fn time_model(&self) -> TimeModel {
        self.world.time_model()
    }
    fn counts(&self) -> CheckCounts {
        self.world.counts()
    }
    fn fork(&self) -> Arc<dyn CollisionChecker> {
        Arc::new(Recorder::new(self.world.fork(), Arc::clone(&self.queries)))
    }
}
