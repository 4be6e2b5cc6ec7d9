//! The collision checker of the rest-to-rest motion model: every roadmap edge run from rest to
//! rest by its jerk-limited law, certified as the robot will follow it.
//!
//! Any planner that sees a problem only through [`CollisionChecker`] plans in this model when
//! given [`RestToRestChecker::problem`]: the same roadmap with each edge lasting the whole steps
//! its law needs ([`segment_law`]), and motion checks that place the ego where the law puts it
//! at every step and certify every step interval with the law's speed
//! ([`World::is_free_between_along`]), waits certified in continuous time whatever the world's
//! time model. SIPP on it is optimal and complete among trajectories that stop at every roadmap
//! vertex — the repair of last resort when no timing of a plan's own path is free
//! ([`crate::followable()`]).

use std::sync::Arc;

use dynaplan_core::{CollisionChecker, Problem, Roadmap};
use dynaplan_robot::{CheckCounts, Contact, MotionCheck, Progress, RobotError, TimeModel, World};

use crate::certify::{hold_violation, move_violation};
use crate::error::TimingError;
use crate::limits::DynamicLimits;
use crate::retime::segment_law;

/// A world whose motions run from rest to rest under joint limits.
#[derive(Clone)]
pub struct RestToRestChecker {
    world: Arc<World>,
    limits: DynamicLimits,
    step_seconds: f64,
}

impl RestToRestChecker {
    /// The rest-to-rest model of `world` under `limits`, one step lasting `step_seconds`.
    pub fn new(
        world: Arc<World>,
        limits: DynamicLimits,
        step_seconds: f64,
    ) -> Result<RestToRestChecker, TimingError> {
        if !(step_seconds.is_finite() && step_seconds > 0.0) {
            return Err(TimingError::StepSeconds(step_seconds));
        }
        if limits.dof() != world.dof() {
            return Err(TimingError::Dimension {
                what: "limits",
                given: limits.dof(),
                dof: world.dof(),
            });
        }
        Ok(RestToRestChecker {
            world,
            limits,
            step_seconds,
        })
    }

    /// The world it checks in.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    /// `roadmap` with every edge lasting the steps its rest-to-rest law needs.
    pub fn roadmap(&self, roadmap: &Roadmap) -> Result<Roadmap, TimingError> {
        roadmap.with_edge_steps(|u, v, _| {
            let law = segment_law(
                &self.limits,
                (roadmap.vertex(u), roadmap.vertex(v)),
                self.step_seconds,
                0,
            )?;
            Ok(law.map_or(1, |(_, steps)| steps as u32))
        })
    }

    /// `problem` in the rest-to-rest model: its roadmap retimed ([`Self::roadmap`]), this
    /// checker, the same start, goal, start step, goal test and deadline.
    pub fn problem(self: &Arc<Self>, problem: &Problem) -> Result<Problem, TimingError> {
        let roadmap = Arc::new(self.roadmap(problem.roadmap())?);
        let checker: Arc<dyn CollisionChecker> = self.clone();
        let out = Problem::new(
            roadmap,
            checker,
            problem.start(),
            problem.goal(),
            problem.start_time(),
        )
        .map_err(|e| TimingError::Plan(e.to_string()))?;
        Ok(out
            .with_goal_test(problem.goal_test())
            .with_deadline(problem.deadline()))
    }

    /// The motion check of `from → to` from `t0`: its pose at `t0` if `first_pose`, then every
    /// step and interval, its last pose if `last_pose`.
    fn motion(
        &self,
        (from, to): (&[f64], &[f64]),
        t0: usize,
        (first_pose, last_pose): (bool, bool),
    ) -> Result<MotionCheck, RobotError> {
        self.world.validate(from)?;
        self.world.validate(to)?;
        let law =
            segment_law(&self.limits, (from, to), self.step_seconds, 0).map_err(robot_error)?;
        self.world
            .counters()
            .add_edge_check(dynaplan_core::cspace::distance(from, to));
        let Some((law, steps)) = law else {
            let free = !first_pose || self.world.is_free(from, t0)?;
            return Ok(MotionCheck {
                steps: 0,
                collision: (!free).then_some(0),
                in_interval: false,
            });
        };
        let collision = |k: usize, in_interval: bool| MotionCheck {
            steps,
            collision: Some(k),
            in_interval,
        };
        if first_pose && !self.world.is_free(from, t0)? {
            return Ok(collision(0, false));
        }
        let hit = move_violation(
            &self.world,
            (from, to),
            &law,
            (t0, steps, self.step_seconds),
            last_pose,
        )
        .map_err(robot_error)?;
        Ok(match hit {
            None => MotionCheck {
                steps,
                collision: None,
                in_interval: false,
            },
            // an interval starting at step t ends at pose t − t0 + 1
            Some((t, true)) => collision(t - t0 + 1, true),
            Some((t, false)) => collision(t - t0, false),
        })
    }
}

/// A timing error as the checker interface reports it.
fn robot_error(e: TimingError) -> RobotError {
    match e {
        TimingError::Robot(r) => r,
        other => RobotError::spec("rest-to-rest motion", other.to_string()),
    }
}

impl CollisionChecker for RestToRestChecker {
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
        self.world.is_free(q, t)
    }
    fn free_steps(
        &self,
        q: &[f64],
        steps: std::ops::Range<usize>,
        out: &mut Vec<bool>,
    ) -> Result<(), RobotError> {
        self.world.free_steps(q, steps, out)
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        self.motion((from, to), t0, (true, true))
    }
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError> {
        self.motion((from, to), t0, (false, false))
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        self.world.validate(q)?;
        self.world.counters().add_edge_check(0.0);
        let steps = to_t.saturating_sub(from_t);
        if !self.world.is_free(q, from_t)? {
            return Ok(MotionCheck {
                steps,
                collision: Some(0),
                in_interval: false,
            });
        }
        let hit = hold_violation(&self.world, q, from_t, steps).map_err(robot_error)?;
        Ok(MotionCheck {
            steps,
            collision: hit.map(|(t, between)| t - from_t + usize::from(between)),
            in_interval: hit.is_some_and(|(_, between)| between),
        })
    }
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError> {
        self.world
            .is_free_between_along(from, to, t, &Progress::LINEAR)
    }
    fn time_model(&self) -> TimeModel {
        TimeModel::Continuous
    }
    fn counts(&self) -> CheckCounts {
        self.world.counts()
    }
    fn fork(&self) -> Arc<dyn CollisionChecker> {
        Arc::new(RestToRestChecker {
            world: Arc::new(self.world.fork()),
            limits: self.limits.clone(),
            step_seconds: self.step_seconds,
        })
    }
    fn contacts(&self, q: &[f64], t: usize) -> Result<Vec<Contact>, RobotError> {
        self.world.contacts(q, t)
    }
}
