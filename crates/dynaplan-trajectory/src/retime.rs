//! Time parametrisation of a plan, certified, and repaired along its path where the smoothing
//! makes it late or early into a collision.
//!
//! The plan's path is cut into straight segments (its edges; waits dropped). Each segment runs
//! rest to rest ([`RestToRest`]) in `nᵢ = ⌈Tᵢ / Δt⌉` steps, `Tᵢ` Ruckig's minimum duration under
//! the joints' limits. First the plan's own schedule is kept where it fits ([`Schedule::Plan`]):
//! a segment departs when the plan departs (waiting until then if it is early) and, where the
//! plan gives it at least `nᵢ` steps, takes exactly the plan's steps, so it reaches every vertex
//! when the plan does; a segment the plan gives fewer steps arrives late and the rest of the
//! schedule slips. That trajectory is certified in continuous time ([`first_violation`]). Where
//! it is not free, the **repair** searches the earliest safe timing of the same path: states
//! (segment end `i`, step `t`) at rest, actions *wait one step* or *run segment `i`* (its `nᵢ`
//! steps, certified), in time order — every way of waiting earlier or later at the path's
//! vertices is tried, and the first that reaches the goal (and holds it, under
//! [`GoalTest::HoldUntilRest`], until the rest step) is the earliest. After the obstacles'
//! rest step nothing changes, so the search ends there once every segment could have run.

use dynaplan_core::{Plan, Roadmap};
use dynaplan_robot::{GoalTest, World};
use serde::{Deserialize, Serialize};

use crate::certify::{Violation, first_violation, hold_violation, move_violation};
use crate::error::TimingError;
use crate::limits::DynamicLimits;
use crate::rest_to_rest::RestToRest;
use crate::timed::{Piece, TimedTrajectory};

/// Settings of the time parametrisation.
#[derive(Debug, Clone)]
pub struct TimingConfig {
    /// The joints' limits.
    pub limits: DynamicLimits,
    /// Seconds per world step.
    pub step_seconds: f64,
    /// Whether the goal must stay free until the obstacles rest.
    pub goal_test: GoalTest,
}

impl TimingConfig {
    /// The settings for `world`'s ego: [`DynamicLimits::defaults`] with `acceleration` and
    /// `jerk` replacing theirs where given (one value for every joint, or one per joint), one
    /// step lasting `step_seconds`, or where `None` the shortest step at which the world's
    /// speed keeps every URDF velocity limit ([`min_step_seconds`]).
    ///
    /// [`min_step_seconds`]: dynaplan_core::trajectory::min_step_seconds
    pub fn for_world(
        world: &dynaplan_robot::World,
        step_seconds: Option<f64>,
        (acceleration, jerk): (Option<&[f64]>, Option<&[f64]>),
        goal_test: GoalTest,
    ) -> Result<TimingConfig, TimingError> {
        let dofs = world.ego().chain().dofs();
        let mut limits = DynamicLimits::defaults(dofs)?;
        if let Some(a) = acceleration {
            limits = limits.with_acceleration(a)?;
        }
        if let Some(j) = jerk {
            limits = limits.with_jerk(j)?;
        }
        let step_seconds = match step_seconds {
            Some(s) => s,
            None => {
                let velocity: Vec<Option<f64>> = dofs.iter().map(|d| d.max_velocity).collect();
                dynaplan_core::trajectory::min_step_seconds(world.speed(), &velocity)
                    .map_err(|e| TimingError::Plan(e.to_string()))?
            }
        };
        Ok(TimingConfig {
            limits,
            step_seconds,
            goal_test,
        })
    }
}

/// How the certified trajectory was timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Schedule {
    /// The plan's own schedule, smoothed, was certified.
    Plan,
    /// The plan's schedule touched an obstacle once smoothed; the repair's earliest safe timing
    /// of the same path is given.
    Repaired,
    /// No timing of the plan's path was free; the plan of a search in the rest-to-rest model
    /// ([`crate::RestToRestChecker`]) is given, every edge run from rest to rest as certified.
    Replanned,
}

impl Schedule {
    /// The name used in files and reports (`plan`, `repaired`, `replanned`).
    pub fn name(self) -> &'static str {
        match self {
            Schedule::Plan => "plan",
            Schedule::Repaired => "repaired",
            Schedule::Replanned => "replanned",
        }
    }

    /// What it means, for a report line.
    pub fn describe(self) -> &'static str {
        match self {
            Schedule::Plan => "the plan's schedule smoothed",
            Schedule::Repaired => "repaired along its path",
            Schedule::Replanned => "replanned rest to rest",
        }
    }
}

/// What the time parametrisation did and what it cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimingReport {
    /// The plan's start step.
    pub start_step: usize,
    /// The step the plan arrives (instant velocity changes).
    pub plan_arrival: usize,
    /// The step the timed trajectory arrives.
    pub arrival: usize,
    /// Straight segments of the path.
    pub segments: usize,
    /// Which schedule was certified.
    pub schedule: Schedule,
    /// Where the plan's schedule, smoothed, touched an obstacle (the reason for the repair).
    pub violation: Option<(usize, usize, bool)>,
    /// Interval checks made (certificate and repair).
    pub interval_checks: u64,
}

impl TimingReport {
    /// Arrival of the followable trajectory against the plan's (`1.0`: no slower), counted
    /// from the start.
    pub fn arrival_ratio(&self) -> f64 {
        let plan = self.plan_arrival.saturating_sub(self.start_step).max(1);
        self.arrival.saturating_sub(self.start_step) as f64 / plan as f64
    }
}

/// A certified trajectory and its report.
#[derive(Debug, Clone)]
pub struct Timing {
    /// The trajectory: followable, certified free in continuous time.
    pub trajectory: TimedTrajectory,
    /// What it cost.
    pub report: TimingReport,
}

/// One straight segment of the plan's path.
struct Segment {
    from: Vec<f64>,
    to: Vec<f64>,
    /// When the plan departs from `from` and arrives at `to`.
    plan: (usize, usize),
    law: RestToRest,
    /// `nᵢ`: the steps the law needs.
    steps: usize,
}

/// The followable, certified timing of `plan` (on `roadmap`) in `world`: the plan's schedule
/// smoothed where that is free, else the repair's earliest safe timing of its path (module
/// docs). [`TimingError::NoSafeTiming`] when no timing of the path is free.
pub fn time_plan(
    plan: &Plan,
    roadmap: &Roadmap,
    world: &World,
    config: &TimingConfig,
) -> Result<Timing, TimingError> {
    let dt = config.step_seconds;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(TimingError::StepSeconds(dt));
    }
    let dof = roadmap.dof();
    if config.limits.dof() != dof {
        return Err(TimingError::Dimension {
            what: "limits",
            given: config.limits.dof(),
            dof,
        });
    }
    let before = world.counts().interval_checks;
    let (start, segments) = segments_of(plan, roadmap, &config.limits, dt)?;
    let start_step = plan.waypoints[0].time;
    let plan_arrival = plan.arrival_time().unwrap_or(start_step);
    let rest = world.horizon().saturating_sub(1).max(start_step);
    let hold_until = match config.goal_test {
        GoalTest::HoldUntilRest => Some(rest),
        GoalTest::Arrival => None,
    };
    let kept = plan_schedule(&start, &segments, start_step, hold_until, config);
    let violation = first_violation(&kept, world)?;
    let (trajectory, schedule) = match violation {
        None => (kept, Schedule::Plan),
        Some(_) => (
            repair(
                world, &start, &segments, start_step, hold_until, rest, config,
            )?,
            Schedule::Repaired,
        ),
    };
    let report = TimingReport {
        start_step,
        plan_arrival,
        arrival: trajectory.arrival_step,
        segments: segments.len(),
        schedule,
        violation: violation.map(|v: Violation| (v.piece, v.step, v.between)),
        interval_checks: world.counts().interval_checks - before,
    };
    Ok(Timing { trajectory, report })
}

/// The plan's start configuration and its straight segments with their laws.
fn segments_of(
    plan: &Plan,
    roadmap: &Roadmap,
    limits: &DynamicLimits,
    dt: f64,
) -> Result<(Vec<f64>, Vec<Segment>), TimingError> {
    let Some(first) = plan.waypoints.first() else {
        return Err(TimingError::Plan("it has no waypoint".into()));
    };
    let n = roadmap.len() as u32;
    let vertex = |v: u32| {
        if v < n {
            Ok(roadmap.vertex(v).to_vec())
        } else {
            Err(TimingError::Plan(format!(
                "vertex {v} is not in a roadmap of {n}"
            )))
        }
    };
    let start = vertex(first.vertex)?;
    let mut segments = Vec::new();
    for w in plan.waypoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b.time < a.time {
            return Err(TimingError::Plan(format!(
                "waypoint at step {} follows one at step {}",
                b.time, a.time
            )));
        }
        if a.vertex == b.vertex {
            continue;
        }
        let (from, to) = (vertex(a.vertex)?, vertex(b.vertex)?);
        let Some((law, steps)) = segment_law(limits, (&from, &to), dt, segments.len())? else {
            continue; // two vertices at one configuration
        };
        segments.push(Segment {
            from,
            to,
            plan: (a.time, b.time),
            law,
            steps,
        });
    }
    Ok((start, segments))
}

/// The rest-to-rest law of the straight motion `from → to` under `limits` and the whole steps
/// of `dt` seconds it takes, the law stretched to them; `None` when nothing moves. `segment`
/// names the motion in errors. Every part of the crate times a motion through this one
/// function, so a search in the rest-to-rest model and the trajectory made of its plan agree.
pub fn segment_law(
    limits: &DynamicLimits,
    (from, to): (&[f64], &[f64]),
    dt: f64,
    segment: usize,
) -> Result<Option<(RestToRest, usize)>, TimingError> {
    let delta: Vec<f64> = from.iter().zip(to).map(|(x, y)| y - x).collect();
    let Some(along) = limits.along(&delta) else {
        return Ok(None);
    };
    let law = RestToRest::new(along, segment)?;
    // whole steps, with a slack against rounding a profile that fits exactly
    let steps = ((law.minimum() / dt) * (1.0 - 1e-9)).ceil().max(1.0);
    if steps > dynaplan_robot::limits::MAX_STEPS as f64 {
        return Err(TimingError::Plan(format!(
            "segment {segment} takes more than {} steps of {dt} s",
            dynaplan_robot::limits::MAX_STEPS
        )));
    }
    let steps = steps as usize;
    Ok(Some((law.stretched(steps as f64 * dt), steps)))
}

/// The plan's own schedule, smoothed (module docs), with the goal held until `hold_until`.
fn plan_schedule(
    start: &[f64],
    segments: &[Segment],
    start_step: usize,
    hold_until: Option<usize>,
    config: &TimingConfig,
) -> TimedTrajectory {
    let dt = config.step_seconds;
    let mut pieces = Vec::new();
    let mut now = start_step;
    let mut here = start.to_vec();
    for s in segments {
        let depart = now.max(s.plan.0);
        if depart > now {
            pieces.push(Piece::Hold {
                at: here.clone(),
                start_step: now,
                steps: depart - now,
            });
        }
        let window = s.plan.1.saturating_sub(depart);
        let steps = if window >= s.steps { window } else { s.steps };
        pieces.push(Piece::Move {
            from: s.from.clone(),
            to: s.to.clone(),
            start_step: depart,
            steps,
            law: s.law.clone().stretched(steps as f64 * dt),
        });
        now = depart + steps;
        here.clone_from(&s.to);
    }
    finish(pieces, here, now, hold_until, config)
}

/// The trajectory of `pieces` arriving at `goal` at `arrival`, the goal held until `hold_until`.
fn finish(
    mut pieces: Vec<Piece>,
    goal: Vec<f64>,
    arrival: usize,
    hold_until: Option<usize>,
    config: &TimingConfig,
) -> TimedTrajectory {
    if let Some(h) = hold_until.filter(|h| *h > arrival) {
        pieces.push(Piece::Hold {
            at: goal,
            start_step: arrival,
            steps: h - arrival,
        });
    }
    TimedTrajectory {
        joints: config.limits.joints.clone(),
        step_seconds: config.step_seconds,
        pieces,
        arrival_step: arrival,
    }
}

/// What reached a search state: a wait at the same vertex or a segment's run.
#[derive(Clone, Copy)]
enum Came {
    Start,
    Waited,
    Ran,
}

/// The earliest safe timing of the path (module docs).
fn repair(
    world: &World,
    start: &[f64],
    segments: &[Segment],
    start_step: usize,
    hold_until: Option<usize>,
    rest: usize,
    config: &TimingConfig,
) -> Result<TimedTrajectory, TimingError> {
    let m = segments.len();
    let vertex = |i: usize| -> &[f64] { if i == 0 { start } else { &segments[i - 1].to } };
    let total: usize = segments.iter().map(|s| s.steps).sum();
    let last = rest.max(start_step) + total + m + 1;
    let span = last - start_step + 1;
    // came[t - start_step][i]: how the ego got to rest at vertex i at step t (None: it did not)
    let mut came: Vec<Vec<Option<Came>>> = vec![vec![None; m + 1]; span];
    if !world.is_free(start, start_step)? {
        return Err(TimingError::NoSafeTiming(format!(
            "the start is in collision at step {start_step}"
        )));
    }
    came[0][0] = Some(Came::Start);
    let dt = config.step_seconds;
    for k in 0..span {
        let t = start_step + k;
        for i in 0..=m {
            if came[k][i].is_none() {
                continue;
            }
            if i == m {
                let holds = match hold_until.filter(|h| *h > t) {
                    Some(h) => hold_violation(world, vertex(m), t, h - t)?.is_none(),
                    None => true,
                };
                if holds {
                    return Ok(rebuild(
                        &came, segments, start, start_step, t, hold_until, config,
                    ));
                }
            }
            if k + 1 < span
                && came[k + 1][i].is_none()
                && hold_violation(world, vertex(i), t, 1)?.is_none()
            {
                came[k + 1][i] = Some(Came::Waited);
            }
            if i < m {
                let s = &segments[i];
                let end = k + s.steps;
                if end < span
                    && came[end][i + 1].is_none()
                    && move_violation(world, (&s.from, &s.to), &s.law, (t, s.steps, dt), true)?
                        .is_none()
                {
                    came[end][i + 1] = Some(Came::Ran);
                }
            }
        }
    }
    Err(TimingError::NoSafeTiming(format!(
        "no timing of the path's {m} segments (waiting at its vertices up to step {last}) is free"
    )))
}

/// The trajectory the search's `came` leads to, arriving at step `arrival`.
fn rebuild(
    came: &[Vec<Option<Came>>],
    segments: &[Segment],
    start: &[f64],
    start_step: usize,
    arrival: usize,
    hold_until: Option<usize>,
    config: &TimingConfig,
) -> TimedTrajectory {
    // walk back from (goal, arrival) to the start: `Some(i)` for a run of segment i, `None`
    // for a wait of one step
    let (mut i, mut k) = (segments.len(), arrival - start_step);
    let mut actions: Vec<Option<usize>> = Vec::new();
    while let Some(how) = came[k][i] {
        match how {
            Came::Start => break,
            Came::Waited => {
                actions.push(None);
                k -= 1;
            }
            Came::Ran => {
                i -= 1;
                actions.push(Some(i));
                k -= segments[i].steps;
            }
        }
    }
    let mut pieces: Vec<Piece> = Vec::new();
    let mut now = start_step;
    let mut here = start.to_vec();
    for action in actions.into_iter().rev() {
        match action {
            None => match pieces.last_mut() {
                Some(Piece::Hold { steps, .. }) => *steps += 1,
                _ => pieces.push(Piece::Hold {
                    at: here.clone(),
                    start_step: now,
                    steps: 1,
                }),
            },
            Some(i) => {
                let s = &segments[i];
                pieces.push(Piece::Move {
                    from: s.from.clone(),
                    to: s.to.clone(),
                    start_step: now,
                    steps: s.steps,
                    law: s.law.clone(),
                });
                here.clone_from(&s.to);
            }
        }
        now = pieces.last().map_or(now, Piece::end_step);
    }
    finish(pieces, here, now, hold_until, config)
}
