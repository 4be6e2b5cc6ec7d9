//! Executing a plan while the obstacles' predictions are revised, replanning from wherever the
//! robot is.
//!
//! A [`Session`] holds the robot's state: the step, its configuration, the schedule it follows
//! (a configuration per step, straight lines between, as the planners plan). [`Session::revise`]
//! takes the world as predicted at the current step: the rest of the schedule is checked
//! against it (poses, the intervals between them in the world's time model, and the goal held
//! until the obstacles rest where the goal test asks it), and only where that fails does the
//! planner plan again — first by retiming the old path ([`ReplanConfig::retime`]: the
//! configurations still ahead as a chain of their own, lazy SIPP choosing its waits), then
//! over the whole roadmap from the current configuration, inserted into the roadmap when the robot
//! is mid-edge (joined to its [`ReplanConfig::neighbours`] nearest vertices and to both ends of
//! the edge it is on), at the current step. What it already knows is kept: the roadmap (one
//! copy, grown by one vertex a replan), the schedule while it stays valid, and — where a
//! revised world agrees with an earlier one from now on ([`ReplanConfig::remember`]) — the
//! schedule steps found free, the searches' checks and the searches that found no plan
//! (`crate::memory`). Where no plan reaches
//! the goal, the robot makes for the nearest refuge — a vertex (its own place included) that
//! stays free until the obstacles rest, as predicted, found by one search
//! ([`crate::refuge::nearest_refuge`]) — and holds there until a later revision finds the goal
//! again. With a deadline ([`ReplanConfig::deadline`]) a search cut short starts over at the
//! next step, or with [`ReplanConfig::resume`] goes on from where it stopped while the robot
//! follows a lead to where it starts. [`Session::advance`] moves one step.

use std::sync::Arc;
use std::time::{Duration, Instant};

use dynaplan_core::cspace::{distance, interpolate_into};
use dynaplan_core::{CheckCache, GoalTest, Plan, Planner, Problem, Roadmap};
use dynaplan_robot::{RobotError, World};

use crate::memory::{CarriedChecks, CheckedSteps, Failures};

/// The share of a revision's deadline ([`ReplanConfig::deadline`]) its searches to the goal
/// leave to the search for a refuge.
pub const REFUGE_SHARE: f64 = 0.5;

/// Steps a search cut short by the deadline may go on for ([`Session`]'s continuation): the
/// robot follows its old schedule (or holds) that long while the search, resumed at each
/// step's revision, plans from where that leaves it.
pub const LEAD_STEPS: usize = 20;

/// The share of a revision's deadline a continued search leaves to the check of the plan it
/// finds.
pub const VERIFY_SHARE: f64 = 0.25;

/// States a retime ([`ReplanConfig::retime`]) may expand per step and per vertex of the path
/// it retimes: room for waits about as long again as the motion, after which the planner
/// searches the whole roadmap instead.
pub const RETIME_EXPANSIONS: u64 = 1;

/// The fractions of a prediction's spreads tried, in order, where no plan keeps clear of the
/// whole set (the last, zero, is the best guess alone).
pub const SHRUNK_SETS: [f64; 3] = [0.5, 0.25, 0.0];

/// Why a session cannot go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplanError {
    /// A revision dated before the current step (or after it).
    #[error("a revision at step {given} while the robot is at step {now}: revisions are made now")]
    RevisionNotNow {
        /// The step the revision claims.
        given: usize,
        /// The robot's step.
        now: usize,
    },
    /// A revised world of another robot.
    #[error("the revised world's ego has {given} joints, the session's {dof}")]
    Dimension {
        /// The revised world's.
        given: usize,
        /// The session's.
        dof: usize,
    },
    /// The world refused a prediction or a configuration.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The roadmap could not take the robot's configuration.
    #[error("inserting the robot's configuration into the roadmap: {0}")]
    Roadmap(String),
}

/// Settings of a [`Replanner`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanConfig {
    /// Roadmap vertices a mid-edge configuration is joined to (besides the edge's ends).
    pub neighbours: usize,
    /// The most search states one revision's search to the goal may expand, and its search
    /// for a refuge as many again (a planner
    /// that takes no such limit plans unbounded); `None`: every search runs to its end. A
    /// search cut short counts as finding nothing, so the robot makes for a refuge: a bound on
    /// the latency that costs completeness.
    pub budget: Option<u64>,
    /// The most wall time one revision may take (its searches stop there); `None`: no limit.
    /// A revision out of time with no new plan keeps the old schedule while its next step is
    /// free as predicted (else holds), and asks for another revision at the next step
    /// ([`Session::unresolved`]): a bound on the latency that costs completeness where the
    /// searches need longer.
    pub deadline: Option<Duration>,
    /// Whether a broken schedule is first **retimed**: the rest of its path kept, its waits
    /// and arrival times searched again (lazy SIPP on the path alone, [`Session`]'s module
    /// docs), before the planner searches the whole roadmap. A retimed schedule arrives no
    /// earlier than a new plan would, and costs a few edge checks instead of a search.
    pub retime: bool,
    /// Whether a search to the goal that the deadline cuts short goes on over the next steps
    /// (the robot led along its old schedule, or holding, for up to [`LEAD_STEPS`] steps, the
    /// search resumed at each step's revision from where the lead ends) rather than starting
    /// over at each step; only where the planner's searches resume ([`Planner::begin`]:
    /// lazy SIPP's do). Off by default: measured, it gains nothing on the held-out sets
    /// (docs/from-plan-to-robot.md).
    pub resume: bool,
    /// Whether a session carries what it found from one revision to the next where the
    /// revised world agrees with an earlier one from now on (`crate::memory`): the steps of
    /// its schedule found free, its searches' checks, and the searches that found no plan.
    /// The memories are exact (the same revisions, found sooner); off, for comparisons.
    pub remember: bool,
}

impl Default for ReplanConfig {
    fn default() -> Self {
        ReplanConfig {
            neighbours: 10,
            budget: None,
            deadline: None,
            retime: true,
            resume: false,
            remember: true,
        }
    }
}

/// A planner used to execute and replan (module docs).
#[derive(Clone)]
pub struct Replanner {
    planner: Arc<dyn Planner>,
    config: ReplanConfig,
}

/// What one revision did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Revision {
    /// The step it was made at.
    pub step: usize,
    /// Whether the schedule held in the revised world.
    pub still_valid: bool,
    /// Whether the planner planned again.
    pub replanned: bool,
    /// Whether a plan was found (`true` when none was needed).
    pub plan_found: bool,
    /// Whether the plan found is the old path retimed ([`ReplanConfig::retime`]).
    pub retimed: bool,
    /// Wall time of the revision: the check of the schedule and the replan (milliseconds).
    pub latency_ms: f64,
}

impl Replanner {
    /// `planner` with `config`.
    pub fn new(planner: Arc<dyn Planner>, config: ReplanConfig) -> Replanner {
        Replanner { planner, config }
    }

    /// The planner.
    pub fn planner(&self) -> &dyn Planner {
        self.planner.as_ref()
    }

    /// Starts executing `problem` in `world` (its first prediction): plans it once.
    pub fn start(&self, problem: &Problem, world: Arc<World>) -> Result<Session, ReplanError> {
        let roadmap = problem.roadmap_arc().clone();
        let q = roadmap.vertex(problem.start()).to_vec();
        let t = problem.start_time();
        let mut session = Session {
            replanner: self.clone(),
            roadmap,
            goal: problem.goal(),
            goal_test: problem.goal_test(),
            world,
            step: t,
            q: q.clone(),
            schedule: Schedule::hold(&q, t),
            executed: vec![q],
            start_step: t,
            revisions: Vec::new(),
            first_plan: None,
            first_plan_in_set: false,
            budget_left: None,
            deadline_at: None,
            cut_short: false,
            unresolved: false,
            last_plan_in_set: false,
            last_retimed: false,
            cut_in: None,
            continuation: None,
            checked: None,
            failures: Failures::default(),
            carried: CarriedChecks::default(),
            recalled: Recalled::default(),
        };
        let clock = Instant::now();
        let found = session.replan()?;
        session.first_plan = Some((found, clock.elapsed().as_secs_f64() * 1e3));
        session.first_plan_in_set = session.last_plan_in_set;
        Ok(session)
    }
}

/// A configuration per step from `start`, straight lines between, and the roadmap vertices
/// it passes (their steps and configurations).
#[derive(Debug, Clone)]
struct Schedule {
    start: usize,
    poses: Vec<Vec<f64>>,
    waypoints: Vec<(usize, Vec<f64>)>,
}

impl Schedule {
    fn end(&self) -> usize {
        self.start + self.poses.len() - 1
    }

    fn at(&self, t: usize) -> &[f64] {
        let i = t.saturating_sub(self.start).min(self.poses.len() - 1);
        &self.poses[i]
    }

    /// The schedule of `plan` on `roadmap`.
    fn of(plan: &Plan, roadmap: &Roadmap) -> Schedule {
        let ws = &plan.waypoints;
        let mut poses = vec![roadmap.vertex(ws[0].vertex).to_vec()];
        let mut q = poses[0].clone();
        for w in ws.windows(2) {
            let (a, b) = (roadmap.vertex(w[0].vertex), roadmap.vertex(w[1].vertex));
            let n = w[1].time - w[0].time;
            for k in 1..=n {
                if w[0].vertex == w[1].vertex {
                    q.copy_from_slice(a);
                } else if k == n {
                    // the vertex itself (no rounding of `a + 1 · (b − a)`)
                    q.copy_from_slice(b);
                } else {
                    interpolate_into(a, b, k, n, &mut q);
                }
                poses.push(q.clone());
            }
        }
        Schedule {
            start: ws[0].time,
            poses,
            waypoints: ws
                .iter()
                .map(|w| (w.time, roadmap.vertex(w.vertex).to_vec()))
                .collect(),
        }
    }

    /// This schedule until `next` starts (at one of its steps, at its pose there), then
    /// `next`.
    fn then(&self, next: &Schedule) -> Schedule {
        let keep = next.start.saturating_sub(self.start).min(self.poses.len());
        let mut poses = self.poses[..keep].to_vec();
        poses.extend(next.poses.iter().cloned());
        let waypoints = self
            .waypoints
            .iter()
            .filter(|(t, _)| *t < next.start)
            .chain(&next.waypoints)
            .cloned()
            .collect();
        Schedule {
            start: self.start.min(next.start),
            poses,
            waypoints,
        }
    }

    /// A schedule holding `q` from step `t`.
    fn hold(q: &[f64], t: usize) -> Schedule {
        Schedule {
            start: t,
            poses: vec![q.to_vec()],
            waypoints: vec![(t, q.to_vec())],
        }
    }

    /// The configurations of the waypoints before and after step `t` (the ends of the edge
    /// the robot is on at `t`).
    fn around(&self, t: usize) -> impl Iterator<Item = &[f64]> {
        let after = self.waypoints.partition_point(|(s, _)| *s <= t);
        let before = after.checked_sub(1);
        before
            .into_iter()
            .chain((after < self.waypoints.len()).then_some(after))
            .map(|i| self.waypoints[i].1.as_slice())
    }
}

/// A plan being executed (module docs). A clone goes on from the same state on its own.
#[derive(Clone)]
pub struct Session {
    replanner: Replanner,
    roadmap: Arc<Roadmap>,
    goal: u32,
    goal_test: GoalTest,
    world: Arc<World>,
    step: usize,
    q: Vec<f64>,
    schedule: Schedule,
    executed: Vec<Vec<f64>>,
    start_step: usize,
    revisions: Vec<Revision>,
    first_plan: Option<(bool, f64)>,
    /// Whether the first plan kept clear of the whole first prediction.
    first_plan_in_set: bool,
    /// Expansions left to the current revision's searches.
    budget_left: Option<u64>,
    /// When the current revision's time is up.
    deadline_at: Option<Instant>,
    /// Whether a search of the current revision was cut short by its deadline.
    cut_short: bool,
    /// Whether the last revision ran out of time before it found a plan.
    unresolved: bool,
    /// Whether the last replan kept clear of the whole predicted set (a plan to the goal or
    /// a refuge in the world as given, not in its best guess; see `Session::replan`).
    last_plan_in_set: bool,
    /// Whether the last replan's plan to the goal is the old path retimed.
    last_retimed: bool,
    /// The world whose search to the goal the current revision's deadline cut short.
    cut_in: Option<Arc<World>>,
    /// A search to the goal cut short by the deadline, going on over the next revisions.
    continuation: Option<Continuation>,
    /// The steps of schedules found free in the last revision's world.
    checked: Option<CheckedSteps>,
    /// The latest searches to the goal that found no plan.
    failures: Failures,
    /// The check caches of the latest searches.
    carried: CarriedChecks,
    /// How often the memories above answered.
    recalled: Recalled,
}

/// How often a session's memories answered (`crate::memory`): what its tests count.
#[derive(Debug, Clone, Copy, Default)]
struct Recalled {
    /// Steps of a schedule known free, not checked again.
    steps: usize,
    /// Searches to the goal known to fail, not run.
    failures: usize,
}

/// The path ahead of a schedule as a roadmap of its own, to retime
/// ([`ReplanConfig::retime`]), and the most states its search may expand.
struct Chain {
    roadmap: Arc<Roadmap>,
    cap: u64,
}

/// A search to the goal that a deadline cut short ([`ReplanConfig::deadline`]), going on over
/// the next revisions while the robot follows `lead` to where the search starts: its old
/// schedule while that is free as predicted, then a hold.
struct Continuation {
    search: Box<dyn dynaplan_core::ResumableSearch>,
    /// The robot's schedule until the search's start step (its last pose the search's start).
    lead: Schedule,
    /// The step the search starts from.
    from: usize,
}

impl Clone for Continuation {
    fn clone(&self) -> Self {
        Continuation {
            search: self.search.boxed_clone(),
            lead: self.lead.clone(),
            from: self.from,
        }
    }
}

impl Session {
    /// `problem` planned within what is left of the revision's budget; `None` once it is
    /// spent.
    fn search(&mut self, problem: &Problem) -> Option<Result<Plan, dynaplan_core::PlanFailure>> {
        let planner = self.replanner.planner.clone();
        self.search_with(planner.as_ref(), problem, None)
    }

    /// [`Session::search`] to the goal in `world`: a search that finds no plan (exhausted, not
    /// cut short) is remembered where the planner's searches can say what they reached
    /// ([`Planner::begin`]), to answer later replans from the states it reached
    /// (`crate::memory`).
    fn search_to_goal(
        &mut self,
        problem: &Problem,
        world: &Arc<World>,
    ) -> Option<Result<Plan, dynaplan_core::PlanFailure>> {
        let planner = self.replanner.planner.clone();
        let Some(mut search) = planner.begin(problem) else {
            return self.search(problem);
        };
        let until = self.limits(None, REFUGE_SHARE)?;
        let out = search.resume(&until);
        if self.replanner.config.remember
            && matches!(out.result, Err(dynaplan_core::PlanFailure::NoPath))
        {
            self.failures.remember(search, world.clone());
        }
        Some(self.spent(out))
    }

    /// [`Session::search`] with `planner`, expanding at most `cap` states (besides the
    /// revision's budget).
    fn search_with(
        &mut self,
        planner: &dyn Planner,
        problem: &Problem,
        cap: Option<u64>,
    ) -> Option<Result<Plan, dynaplan_core::PlanFailure>> {
        // the searches to the goal leave a share of the deadline to the search for a refuge
        let until = self.limits(cap, REFUGE_SHARE)?;
        let out = if until == dynaplan_core::Termination::NEVER {
            planner.plan(problem)
        } else {
            planner
                .plan_until(problem, &until)
                .unwrap_or_else(|| planner.plan(problem))
        };
        Some(self.spent(out))
    }

    /// What is left of the revision's budget and deadline (the share `keep` of the deadline
    /// kept back), at most `cap` expansions; `None` once it is spent.
    fn limits(&mut self, cap: Option<u64>, keep: f64) -> Option<dynaplan_core::Termination> {
        let reserve = self
            .replanner
            .config
            .deadline
            .map_or(Duration::ZERO, |d| d.mul_f64(keep));
        let wall = self
            .deadline_at
            .map(|d| d.saturating_duration_since(Instant::now() + reserve));
        if self.budget_left == Some(0) || wall == Some(Duration::ZERO) {
            self.cut_short |= wall == Some(Duration::ZERO);
            return None;
        }
        let expansions = match (self.budget_left, cap) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        Some(dynaplan_core::Termination {
            attempts: None,
            expansions,
            wall,
        })
    }

    /// A search's `out` counted against the revision: its expansions off the budget, a search
    /// out of time marking the revision cut short.
    fn spent(
        &mut self,
        out: dynaplan_core::PlannerOutput,
    ) -> Result<Plan, dynaplan_core::PlanFailure> {
        if matches!(
            out.result,
            Err(dynaplan_core::PlanFailure::OutOfTime { .. })
        ) {
            self.cut_short = true;
        }
        if let Some(left) = self.budget_left.as_mut() {
            *left = left.saturating_sub(out.expanded_states.max(1));
        }
        out.result
    }

    /// The robot's step.
    pub fn step(&self) -> usize {
        self.step
    }

    /// The robot's configuration.
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }

    /// The configurations the robot has been at, one per step from the start.
    pub fn executed(&self) -> &[Vec<f64>] {
        &self.executed
    }

    /// The step the robot started at.
    pub fn start_step(&self) -> usize {
        self.start_step
    }

    /// The revisions so far.
    pub fn revisions(&self) -> &[Revision] {
        &self.revisions
    }

    /// Whether the first plan was found, and its wall time (milliseconds).
    pub fn first_plan(&self) -> (bool, f64) {
        self.first_plan.unwrap_or((false, 0.0))
    }

    /// Whether the last revision ran out of time ([`ReplanConfig::deadline`]) before it found a
    /// plan: the robot keeps its old schedule (or holds) and wants another revision at the
    /// next step.
    pub fn unresolved(&self) -> bool {
        self.unresolved
    }

    /// Whether the first plan (to the goal, or to a refuge) kept clear of the whole first
    /// prediction — of every configuration of the obstacles' sets where they are sets
    /// ([`World::has_spreads`]): a start from which the robot can be safe whatever they do
    /// within them.
    pub fn first_plan_in_set(&self) -> bool {
        self.first_plan_in_set
    }

    /// The goal configuration.
    pub fn goal(&self) -> &[f64] {
        self.roadmap.vertex(self.goal)
    }

    /// Whether the robot is at the goal with nothing left of its schedule.
    pub fn arrived(&self) -> bool {
        self.step >= self.schedule.end() && self.q == self.goal()
    }

    /// The step its schedule ends (arrives at the goal, or holds where no plan was found).
    pub fn schedule_end(&self) -> usize {
        self.schedule.end()
    }

    /// Moves one step along the schedule (holding at its end): the new configuration.
    pub fn advance(&mut self) -> &[f64] {
        self.step += 1;
        self.q = self.schedule.at(self.step).to_vec();
        self.executed.push(self.q.clone());
        &self.q
    }

    /// The world as predicted at step `at`, which must be the robot's step: the schedule is
    /// checked against it and the planner plans again where it fails (module docs).
    pub fn revise(&mut self, at: usize, world: Arc<World>) -> Result<Revision, ReplanError> {
        if at != self.step {
            return Err(ReplanError::RevisionNotNow {
                given: at,
                now: self.step,
            });
        }
        if world.dof() != self.world.dof() {
            return Err(ReplanError::Dimension {
                given: world.dof(),
                dof: self.world.dof(),
            });
        }
        let clock = Instant::now();
        let before = (
            std::mem::replace(&mut self.world, world),
            self.schedule.clone(),
        );
        self.budget_left = self.replanner.config.budget;
        self.deadline_at = self.replanner.config.deadline.map(|d| clock + d);
        self.cut_short = false;
        self.unresolved = false;
        self.last_retimed = false;
        self.cut_in = None;
        let outcome = match self.go_on() {
            Ok(Some(found)) => Ok((false, found)),
            Ok(None) => self
                .schedule_holds()
                .and_then(|valid| Ok((valid, valid || self.replan()?))),
            Err(e) => Err(e),
        };
        self.budget_left = None;
        self.deadline_at = None;
        let (still_valid, plan_found) = match outcome {
            Ok(o) => o,
            Err(e) => {
                // the world refused a check: the session stays as it was
                (self.world, self.schedule) = before;
                return Err(e);
            }
        };
        let revision = Revision {
            step: at,
            still_valid,
            replanned: !still_valid,
            plan_found,
            retimed: self.last_retimed,
            latency_ms: clock.elapsed().as_secs_f64() * 1e3,
        };
        self.revisions.push(revision);
        Ok(revision)
    }

    /// The last step the schedule must be free until: its end, or the rest step where the goal
    /// is held until the obstacles rest.
    fn last_checked(&self) -> usize {
        let end = self.schedule.end().max(self.step);
        match self.goal_test {
            GoalTest::HoldUntilRest => end.max(self.world.horizon().saturating_sub(1)),
            GoalTest::Arrival => end,
        }
    }

    /// Whether the rest of the schedule is free in the current world to its last checked
    /// step, the goal held as the goal test asks. A schedule that ends short of the goal (a
    /// refuge, a hold) never holds.
    /// Steps found free in an earlier revision's world that agrees with this one from now on
    /// are not asked again (`crate::memory`).
    fn schedule_holds(&mut self) -> Result<bool, ReplanError> {
        let w = self.world.clone();
        let end = self.schedule.end().max(self.step);
        if self.schedule.at(end) != self.goal() {
            return Ok(false);
        }
        let remember = self.replanner.config.remember;
        let known = self
            .checked
            .take()
            .filter(|_| remember)
            .and_then(|c| c.carry_for(&w, self.step).map(|carry| (c, carry)));
        let mut checked = remember.then(|| CheckedSteps::new(w.clone(), self.step));
        let last = self.last_checked();
        let recalled = |t: usize| {
            known.as_ref().is_some_and(|(c, carry)| {
                c.knows_free(self.schedule.at(t), self.schedule.at(t + 1), t, *carry)
            })
        };
        // the steps not recalled checked in runs, each run's placements shared
        let mut holds = true;
        let mut recalled_steps = 0;
        let mut t = self.step;
        while t < last {
            if recalled(t) {
                recalled_steps += 1;
                if let Some(c) = &mut checked {
                    c.insert(self.schedule.at(t), self.schedule.at(t + 1), t);
                }
                t += 1;
                continue;
            }
            let mut end = t + 1;
            while end < last && !recalled(end) {
                end += 1;
            }
            let path: Vec<&[f64]> = (t..=end).map(|s| self.schedule.at(s)).collect();
            let blocked = w.first_blocked_step(&path, t)?;
            if let Some(c) = &mut checked {
                for (k, pair) in path.windows(2).enumerate() {
                    if blocked.is_some_and(|b| k >= b) {
                        break;
                    }
                    c.insert(pair[0], pair[1], t + k);
                }
            }
            if blocked.is_some() {
                holds = false;
                break;
            }
            t = end;
        }
        self.recalled.steps += recalled_steps;
        self.checked = checked;
        Ok(holds)
    }

    /// Plans from the current configuration and step; `false` where no plan reaches the goal
    /// (the robot making for a refuge, or holding where it is). Where the world's obstacles are
    /// sets ([`World::has_spreads`]) and nothing keeps clear of the whole set, smaller sets
    /// inside it are tried ([`SHRUNK_SETS`]: as much of the clearance as can be kept), down to
    /// the best guess itself, rather than holding into the set.
    fn replan(&mut self) -> Result<bool, ReplanError> {
        let world = self.world.clone();
        self.last_plan_in_set = false;
        // what does not depend on the world, made once for every set tried: the path ahead as
        // a chain to retime, the roadmap with the robot's configuration in it (when needed)
        let chain = if self.replanner.config.retime {
            self.chain_ahead()
        } else {
            None
        };
        let mut here = None;
        if let Some(found) = self.replan_in(&world, chain.as_ref(), &mut here)? {
            self.last_plan_in_set = true;
            return Ok(found);
        }
        if world.has_spreads() {
            for factor in SHRUNK_SETS {
                let smaller = Arc::new(world.with_spreads_scaled(factor)?);
                if let Some(found) = self.replan_in(&smaller, chain.as_ref(), &mut here)? {
                    return Ok(found);
                }
            }
        }
        if self.cut_short {
            // out of time: the search goes on over the next steps where the planner's can
            // (the robot led to where it starts); else the old schedule while its next step is
            // free as predicted, else a hold where that is, and another try at the next step
            self.unresolved = true;
            if self.begin_continuation()? {
                return Ok(false);
            }
            let t = self.step;
            let (a, b) = (
                self.schedule.at(t).to_vec(),
                self.schedule.at(t + 1).to_vec(),
            );
            if world.is_free_between(&a, &b, t)? && world.is_free(&b, t + 1)? {
                return Ok(false);
            }
        }
        self.schedule = Schedule::hold(&self.q, self.step);
        Ok(false)
    }

    /// Plans from the current configuration and step in `world`: `Some(true)` a plan to the
    /// goal, `Some(false)` one to a refuge, `None` neither (the schedule left as it was).
    /// `chain`: the path ahead to retime first; `here`: the roadmap from the robot's
    /// configuration, made on first need and kept for the next world.
    fn replan_in(
        &mut self,
        world: &Arc<World>,
        chain: Option<&Chain>,
        here: &mut Option<(Arc<Roadmap>, u32)>,
    ) -> Result<Option<bool>, ReplanError> {
        // a goal occupied from now on for good (an arm predicted to stay on it) is no search's
        // goal: straight to a refuge
        let reachable = !self.goal_occupied_for_good(world)?;
        // one check cache for the retime and the searches after it: they ask the same goal
        // pose back from the rest step, and the path's motions
        let checks = self
            .carried
            .cache_for(world, self.step, self.replanner.config.remember);
        if reachable
            && let Some(chain) = chain
            && self.retime(world, chain, &checks)?
        {
            self.last_retimed = true;
            return Ok(Some(true));
        }
        let (roadmap, start) = match here {
            Some(made) => made.clone(),
            None => here.insert(self.roadmap_from_here()?).clone(),
        };
        let problem = Problem::in_world(roadmap, world.clone(), start, self.goal, self.step)
            .and_then(|p| p.with_goal_test(self.goal_test).with_checker(checks))
            .map_err(|e| ReplanError::Roadmap(e.to_string()))?;
        let known_out_of_reach = reachable
            && self.replanner.config.remember
            && self.failures.known(world, &problem, &self.roadmap);
        self.recalled.failures += usize::from(known_out_of_reach);
        if reachable
            && !known_out_of_reach
            && let Some(Ok(plan)) = self.search_to_goal(&problem, world)
        {
            self.schedule = Schedule::of(&plan, plan.roadmap_in(&problem));
            return Ok(Some(true));
        }
        if self.cut_short && self.cut_in.is_none() {
            self.cut_in = Some(world.clone());
        }
        // no way to the goal as predicted: the nearest refuge instead, a vertex that stays
        // free until the obstacles rest (one search, with a budget of its own), until a later
        // revision finds the goal
        let roadmap = problem.roadmap_arc().clone();
        // through the searches' check cache: the search to the goal just before asked most of
        // what this one asks
        let refuge = crate::refuge::nearest_refuge(
            problem.checker(),
            &roadmap,
            start,
            self.step,
            self.replanner.config.budget,
            self.deadline_at,
        )?;
        if refuge.is_none() && self.deadline_at.is_some_and(|d| Instant::now() >= d) {
            self.cut_short = true;
        }
        Ok(refuge.map(|plan| {
            self.schedule = Schedule::of(&plan, &roadmap);
            false
        }))
    }

    /// Starts a continuation of the search the deadline cut short (in the world it searched):
    /// the robot's lead for up to [`LEAD_STEPS`] steps (the old schedule while it is free as
    /// predicted, then a hold while that is), and a search from where the lead ends, resumed
    /// at the next revisions ([`Session::go_on`]). `false` where the planner's searches do not
    /// resume or no step of a lead is free.
    fn begin_continuation(&mut self) -> Result<bool, ReplanError> {
        let Some(world) = self.cut_in.take() else {
            return Ok(false);
        };
        if !self.replanner.config.resume {
            return Ok(false);
        }
        let t = self.step;
        let mut poses = vec![self.q.clone()];
        // while the lead follows the old schedule, and the step of it where the lead is
        let (mut following, mut at_old) = (true, t);
        for s in t..t + LEAD_STEPS {
            let a = poses[poses.len() - 1].clone();
            if following {
                let b = self.schedule.at(at_old + 1);
                if world.is_free_between(&a, b, s)? && world.is_free(b, s + 1)? {
                    poses.push(b.to_vec());
                    at_old += 1;
                    continue;
                }
                following = false;
            }
            if !(world.is_free_between(&a, &a, s)? && world.is_free(&a, s + 1)?) {
                break;
            }
            poses.push(a);
        }
        if poses.len() < 2 {
            return Ok(false);
        }
        let from = t + poses.len() - 1;
        let q = poses[poses.len() - 1].clone();
        let (roadmap, start) = self.roadmap_from(&q, at_old)?;
        let Ok(problem) = Problem::in_world(roadmap, world, start, self.goal, from) else {
            return Ok(false);
        };
        let problem = problem.with_goal_test(self.goal_test);
        let Some(search) = self.replanner.planner.begin(&problem) else {
            return Ok(false);
        };
        let lead = Schedule {
            start: t,
            poses,
            waypoints: vec![(t, self.q.clone()), (from, q)],
        };
        self.schedule = lead.clone();
        self.continuation = Some(Continuation { search, lead, from });
        Ok(true)
    }

    /// Goes on with the continuation, if there is one: `Some(true)` its plan found and adopted
    /// (the lead, then the plan, holding in the world as now predicted), `Some(false)` the
    /// search still going (the robot on its lead, another revision asked for at the next
    /// step), `None` no continuation — none, or dropped: the rest of the lead no longer free,
    /// its end reached, the search ended without a plan or with one the world as now predicted
    /// refuses — for the revision to check and replan as usual.
    fn go_on(&mut self) -> Result<Option<bool>, ReplanError> {
        let Some(mut c) = self.continuation.take() else {
            return Ok(None);
        };
        if self.step >= c.from {
            return Ok(None);
        }
        for t in self.step..c.from {
            let (a, b) = (c.lead.at(t), c.lead.at(t + 1));
            if !self.world.is_free_between(a, b, t)? || !self.world.is_free(b, t + 1)? {
                return Ok(None);
            }
        }
        // no refuge is searched while the search goes on: all but the share that checks a
        // plan found
        let Some(until) = self.limits(None, VERIFY_SHARE) else {
            self.continuation = Some(c);
            self.unresolved = true;
            return Ok(Some(false));
        };
        let out = c.search.resume(&until);
        match self.spent(out) {
            Ok(plan) => {
                let rest = Schedule::of(&plan, plan.roadmap_in(c.search.problem()));
                self.schedule = c.lead.then(&rest);
                if self.schedule_holds()? {
                    return Ok(Some(true));
                }
                self.schedule = c.lead;
                Ok(None)
            }
            Err(
                dynaplan_core::PlanFailure::Budget(_)
                | dynaplan_core::PlanFailure::OutOfTime { .. },
            ) => {
                self.continuation = Some(c);
                self.unresolved = true;
                Ok(Some(false))
            }
            Err(_) => Ok(None),
        }
    }

    /// The schedule's path from here to the goal as a roadmap of its own: the configurations
    /// it passes (the robot's own first, then each vertex ahead once), each joined to itself (a
    /// wait) and to the next (the motion the schedule makes, in the steps it takes); `None`
    /// where the schedule does not end at the goal.
    fn chain_ahead(&self) -> Option<Chain> {
        let (chain, steps) = self.path_ahead()?;
        let dof = self.q.len();
        let n = chain.len() / dof;
        let adjacency: Vec<Vec<u32>> = (0..n as u32)
            .map(|i| {
                if (i as usize) + 1 < n {
                    vec![i, i + 1]
                } else {
                    vec![i]
                }
            })
            .collect();
        let roadmap = Roadmap::new(dof, chain, &adjacency, self.roadmap.speed())
            .ok()?
            .with_edge_steps(|from, _, _| Ok::<u32, std::convert::Infallible>(steps[from as usize]))
            .unwrap_or_else(|never| match never {});
        // a timing found in a few waits is what a retime is for; one that has to wait long, or
        // none at all (an arm predicted to stay on the path), is left to the planner, which
        // searches the same states and more: the chain search stops after RETIME_EXPANSIONS
        // states a step and a vertex of the path
        let path_steps: u64 = steps.iter().map(|&s| u64::from(s)).sum();
        Some(Chain {
            roadmap: Arc::new(roadmap),
            cap: RETIME_EXPANSIONS * (path_steps + n as u64),
        })
    }

    /// Retimes the schedule in `world`: lazy SIPP on `chain` from now, within its cap; `true`
    /// where that finds a plan (the new schedule), `false` where no timing of the path is
    /// found.
    fn retime(
        &mut self,
        world: &Arc<World>,
        chain: &Chain,
        checks: &Arc<CheckCache>,
    ) -> Result<bool, ReplanError> {
        let goal = chain.roadmap.len() as u32 - 1;
        let Ok(problem) =
            Problem::in_world(chain.roadmap.clone(), world.clone(), 0, goal, self.step).and_then(
                |p| {
                    p.with_goal_test(self.goal_test)
                        .with_checker(checks.clone())
                },
            )
        else {
            return Ok(false);
        };
        match self.search_with(&dynaplan_sipp::LazySipp, &problem, Some(chain.cap)) {
            Some(Ok(plan)) => {
                self.schedule = Schedule::of(&plan, &chain.roadmap);
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// The schedule's path from the robot's configuration to the goal: the configurations
    /// (flattened; the robot's first, consecutive repeats once) and the steps of each motion
    /// between consecutive ones as the schedule makes it (from the last step at one to the first
    /// at the next). `None` where the schedule does not end at the goal.
    fn path_ahead(&self) -> Option<(Vec<f64>, Vec<u32>)> {
        let end = self.schedule.end().max(self.step);
        if self.schedule.at(end) != self.goal() {
            return None;
        }
        let mut chain = self.q.clone();
        let mut steps = Vec::new();
        // (the last step at the current configuration, that configuration)
        let mut last: (usize, &[f64]) = (self.step, &self.q);
        for (t, q) in &self.schedule.waypoints {
            if *t <= self.step {
                continue;
            }
            if q.as_slice() == last.1 {
                last.0 = *t;
                continue;
            }
            steps.push((*t - last.0).max(1) as u32);
            chain.extend_from_slice(q);
            last = (*t, q);
        }
        Some((chain, steps))
    }

    /// Whether the goal pose is occupied at every step from now until the obstacles rest (and
    /// so for good) as predicted: no plan can reach it, under either goal test. Walks back
    /// from the rest step while it is occupied, one check a step.
    fn goal_occupied_for_good(&self, world: &World) -> Result<bool, ReplanError> {
        let q = self.goal();
        let rest = world.horizon().saturating_sub(1).max(self.step);
        let mut t = rest;
        loop {
            if world.is_free(q, t)? {
                return Ok(false);
            }
            if t <= self.step {
                return Ok(true);
            }
            t -= 1;
        }
    }

    /// The roadmap with the current configuration as a vertex (the session's own roadmap when
    /// the robot is at one of its vertices), and that vertex.
    fn roadmap_from_here(&self) -> Result<(Arc<Roadmap>, u32), ReplanError> {
        self.roadmap_from(&self.q, self.step)
    }

    /// [`Session::roadmap_from_here`] from `q`, the schedule's pose at step `at`.
    fn roadmap_from(&self, q: &[f64], at: usize) -> Result<(Arc<Roadmap>, u32), ReplanError> {
        let r = &self.roadmap;
        let n = r.len() as u32;
        let mut by_distance: Vec<(f64, u32)> =
            (0..n).map(|v| (distance(r.vertex(v), q), v)).collect();
        // the nearest ones first (only those are joined: no need to sort the rest)
        let k = self.replanner.config.neighbours.min(by_distance.len());
        if k > 0 && k < by_distance.len() {
            by_distance.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0));
        }
        by_distance[..k].sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(&(d, v)) = by_distance.iter().min_by(|a, b| a.0.total_cmp(&b.0))
            && d == 0.0
        {
            return Ok((r.clone(), v));
        }
        let here = n;
        let mut edges: Vec<(u32, u32)> = vec![(here, here)];
        let mut join = |v: u32| {
            edges.push((here, v));
            edges.push((v, here));
        };
        for &(_, v) in &by_distance[..k] {
            join(v);
        }
        // both ends of the edge the robot is on: the vertices it left and heads for
        for end in self.schedule.around(at) {
            if let Some(&(_, v)) = by_distance.iter().find(|(_, v)| r.vertex(*v) == end) {
                join(v);
            }
        }
        let grown = r
            .with_additions(q, &edges)
            .map_err(|e| ReplanError::Roadmap(e.to_string()))?;
        Ok((Arc::new(grown), here))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DeviationKind, Truth};
    use dynaplan_core::TimeModel;

    /// Drives a session of `replanner` on each of `seeds`' held-out 2arms problems against a
    /// `kind` truth, calling `at(seed, session, world)` at each `every`-th step (the world as
    /// predicted then; `at` revises the session) until it arrives.
    fn drive(
        replanner: &Replanner,
        kind: DeviationKind,
        seeds: std::ops::Range<u64>,
        every: usize,
        mut at: impl FnMut(u64, &mut Session, Arc<World>),
    ) {
        let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
        for seed in seeds {
            let instance = dynaplan_testkit::accepted(&generator, seed, false);
            let truth = Truth::draw(&instance.world, kind, seed);
            let mut session = replanner
                .start(&instance.problem, instance.world.clone())
                .unwrap();
            while !session.arrived() && session.step() < 4 * instance.world.horizon() {
                let t = session.step();
                if t > 0 && t.is_multiple_of(every) {
                    at(
                        seed,
                        &mut session,
                        Arc::new(truth.predicted_world(t).unwrap()),
                    );
                }
                session.advance();
            }
        }
    }

    /// A retimed revision keeps the rest of the old path (the same configurations, in order,
    /// from where the robot is) and the new schedule holds in the revised world.
    #[test]
    fn a_retimed_schedule_keeps_the_path_and_holds() {
        let replanner = Replanner::new(Arc::new(dynaplan_sipp::LazySipp), ReplanConfig::default());
        let mut retimed = 0;
        drive(
            &replanner,
            DeviationKind::Speed,
            0..12,
            3,
            |seed, session, world| {
                let (t, before) = (session.step(), session.clone());
                if session.revise(t, world).unwrap().retimed {
                    retimed += 1;
                    let (old, _) = before.path_ahead().unwrap();
                    let (new, _) = session.path_ahead().unwrap();
                    assert_eq!(old, new, "seed {seed} step {t}");
                    assert!(session.schedule_holds().unwrap(), "seed {seed} step {t}");
                }
            },
        );
        assert!(retimed > 0, "no revision retimed");
    }

    /// A search continued over the next steps ([`ReplanConfig::resume`]) plans from where its
    /// lead ends: the robot follows the lead there, and the plan adopted holds.
    #[test]
    fn a_continued_search_plans_from_the_end_of_its_lead() {
        let replanner = Replanner::new(
            Arc::new(dynaplan_sipp::LazySipp),
            ReplanConfig {
                resume: true,
                ..ReplanConfig::default()
            },
        );
        let mut continued = 0;
        drive(
            &replanner,
            DeviationKind::Stop,
            0..16,
            5,
            |seed, session, world| {
                let t = session.step();
                let mut probe = session.clone();
                probe.world = world.clone();
                // as if the revision's deadline had cut its search short
                probe.cut_in = Some(world.clone());
                if !probe.schedule_holds().unwrap() && probe.begin_continuation().unwrap() {
                    let lead = probe.schedule.clone();
                    let from = probe.continuation.as_ref().unwrap().from;
                    assert!(from > t && from <= t + LEAD_STEPS);
                    probe.advance();
                    let r = probe.revise(t + 1, world.clone()).unwrap();
                    if r.plan_found {
                        continued += 1;
                        assert!(probe.continuation.is_none());
                        for s in t..=from {
                            assert_eq!(probe.schedule.at(s), lead.at(s), "seed {seed}");
                        }
                        assert!(probe.schedule_holds().unwrap(), "seed {seed} step {t}");
                    }
                }
                session.revise(t, world).unwrap();
            },
        );
        assert!(continued > 0, "no search was continued");
        // off, no continuation starts
        let off = Replanner::new(
            Arc::new(dynaplan_sipp::LazySipp),
            ReplanConfig {
                resume: false,
                ..ReplanConfig::default()
            },
        );
        let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
        let instance = dynaplan_testkit::accepted(&generator, 0, false);
        let mut session = off
            .start(&instance.problem, instance.world.clone())
            .unwrap();
        session.cut_in = Some(instance.world.clone());
        assert!(!session.begin_continuation().unwrap());
    }

    /// The memories are exact: a session that remembers (schedule steps found free, its
    /// searches' checks, searches that found no plan) revises as a copy of it that forgets
    /// ([`ReplanConfig::remember`] off) before each revision, and the memories answer some of
    /// the revisions.
    #[test]
    fn remembered_checks_and_failures_revise_as_a_session_that_forgets() {
        let replanner = Replanner::new(Arc::new(dynaplan_sipp::LazySipp), ReplanConfig::default());
        let mut recalled = Recalled::default();
        for kind in [DeviationKind::Stop, DeviationKind::NewGoal] {
            drive(&replanner, kind, 0..40, 1, |seed, session, world| {
                let (t, before) = (session.step(), session.recalled);
                let mut forgets = session.clone();
                forgets.replanner.config.remember = false;
                let a = session.revise(t, world.clone()).unwrap();
                let b = forgets.revise(t, world).unwrap();
                let flags = |r: Revision| (r.still_valid, r.replanned, r.plan_found, r.retimed);
                assert_eq!(flags(a), flags(b), "{kind:?} seed {seed} step {t}");
                assert_eq!(session.schedule.start, forgets.schedule.start);
                assert_eq!(
                    session.schedule.poses, forgets.schedule.poses,
                    "seed {seed}"
                );
                recalled.steps += session.recalled.steps - before.steps;
                recalled.failures += session.recalled.failures - before.failures;
            });
        }
        assert!(recalled.steps > 0, "no schedule step was recalled");
        assert!(recalled.failures > 0, "no failed search was recalled");
    }

    /// With retiming off, no revision is retimed.
    #[test]
    fn retiming_off_plans_anew() {
        let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
        let config = ReplanConfig {
            retime: false,
            ..ReplanConfig::default()
        };
        let replanner = Replanner::new(Arc::new(dynaplan_sipp::LazySipp), config);
        for seed in 0..4u64 {
            let instance = dynaplan_testkit::accepted(&generator, seed, false);
            let truth = Truth::draw(&instance.world, DeviationKind::Speed, seed);
            let out = crate::run_scenario(
                &instance.problem,
                &instance.world,
                &truth,
                &replanner,
                &crate::ScenarioConfig::default(),
            )
            .unwrap();
            assert_eq!(out.retimed, 0);
        }
    }
}
