//! Plans, their statistics, and the ways planning fails.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::roadmap::Roadmap;

/// The ego at a roadmap vertex at a time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Waypoint {
    /// The roadmap vertex.
    pub vertex: u32,
    /// The step at which the ego is at `vertex` (arrives, or has waited until).
    pub time: usize,
}

/// A path through the roadmap in time.
///
/// Consecutive waypoints either share a vertex (the ego waits there from the first time to the
/// second) or are joined by a roadmap edge whose duration is the difference of their times.
/// The vertices are the problem's roadmap's, or those of [`Plan::roadmap`] when the planner
/// grew the roadmap (the learned planner's dead-end retry); a grown roadmap keeps the
/// problem's vertices at their indices.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Plan {
    /// The waypoints, the first at the start vertex and start time, the last at the goal.
    pub waypoints: Vec<Waypoint>,
    /// The roadmap the waypoints refer to when it is not the problem's.
    #[serde(skip)]
    pub roadmap: Option<Arc<Roadmap>>,
}

impl PartialEq for Plan {
    fn eq(&self, other: &Plan) -> bool {
        self.waypoints == other.waypoints
            && match (&self.roadmap, &other.roadmap) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b) || a == b,
                _ => false,
            }
    }
}

impl Plan {
    /// A plan from its waypoints, on the problem's roadmap.
    pub fn new(waypoints: Vec<Waypoint>) -> Plan {
        Plan {
            waypoints,
            roadmap: None,
        }
    }

    /// A plan on `roadmap`, a grown copy of the problem's.
    pub fn on_roadmap(waypoints: Vec<Waypoint>, roadmap: Arc<Roadmap>) -> Plan {
        Plan {
            waypoints,
            roadmap: Some(roadmap),
        }
    }

    /// The roadmap the waypoints refer to: [`Plan::roadmap`], else `problem`'s.
    pub fn roadmap_in<'a>(&'a self, problem: &'a crate::Problem) -> &'a Roadmap {
        self.roadmap.as_deref().unwrap_or(problem.roadmap())
    }

    /// The step at which the plan reaches its last waypoint (`None` for an empty plan).
    pub fn arrival_time(&self) -> Option<usize> {
        self.waypoints.last().map(|w| w.time)
    }

    /// Steps from the first waypoint to the last (0 for an empty plan).
    pub fn duration(&self) -> usize {
        match (self.waypoints.first(), self.waypoints.last()) {
            (Some(a), Some(b)) => b.time.saturating_sub(a.time),
            _ => 0,
        }
    }

    /// The vertices visited in order, a wait counted once.
    pub fn vertices(&self) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::with_capacity(self.waypoints.len());
        for w in &self.waypoints {
            if out.last() != Some(&w.vertex) {
                out.push(w.vertex);
            }
        }
        out
    }

    /// The learned planner's decisions along the plan: one per move, one per step waited (the
    /// unit of the imitation labels, `dynaplan_gnn::decisions`).
    pub fn decisions(&self) -> usize {
        self.waypoints
            .windows(2)
            .map(|w| {
                if w[0].vertex == w[1].vertex {
                    w[1].time.saturating_sub(w[0].time)
                } else {
                    1
                }
            })
            .sum()
    }

    /// Merges consecutive waits at one vertex into one, keeping every move.
    pub fn compact(mut self) -> Plan {
        let mut out: Vec<Waypoint> = Vec::with_capacity(self.waypoints.len());
        for w in self.waypoints.drain(..) {
            let n = out.len();
            if n >= 2 && out[n - 1].vertex == w.vertex && out[n - 2].vertex == w.vertex {
                out[n - 1] = w;
            } else {
                out.push(w);
            }
        }
        Plan {
            waypoints: out,
            roadmap: self.roadmap,
        }
    }
}

/// What planning one problem cost.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlanStats {
    /// Configuration-time collision checks.
    pub collision_checks: u64,
    /// Motion validations (edges and waits tried).
    pub edge_checks: u64,
    /// The paper's unit: `1 + ⌊d / 0.5⌋` per motion validation (`d` its joint-space length).
    #[serde(default)]
    pub paper_checks: u64,
    /// Step intervals certified between the steps (continuous-time model).
    #[serde(default)]
    pub interval_checks: u64,
    /// Distance evaluations those certificates made.
    #[serde(default)]
    pub distance_queries: u64,
    /// Search states expanded (popped and expanded, or steps taken by a greedy planner).
    pub expanded_states: u64,
    /// Wall-clock time in milliseconds.
    pub wall_ms: f64,
}

/// Why a planner returned no plan.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PlanFailure {
    /// The search space was exhausted without reaching the goal.
    #[error("no collision-free path to the goal exists on the roadmap")]
    NoPath,
    /// A greedy planner had no admissible edge left.
    #[error("dead end at vertex {vertex}, step {time}")]
    DeadEnd {
        /// Where the planner got stuck.
        vertex: u32,
        /// When.
        time: usize,
    },
    /// The planner's step or expansion budget ran out.
    #[error("gave up after {0} steps")]
    Budget(u64),
    /// The planner's wall-time limit ran out.
    #[error("gave up after its time limit of {ms} ms")]
    OutOfTime {
        /// The limit.
        ms: u64,
    },
    /// The start itself collides at the start time.
    #[error("the start vertex collides at the start time")]
    StartInCollision,
    /// The problem could not be planned at all (such as a configuration the world rejects).
    #[error("invalid problem: {0}")]
    Invalid(String),
    /// The goal pose is occupied from step `from` until the obstacles come to rest, so no
    /// plan can stay at the goal ([`crate::GoalTest::HoldUntilRest`]).
    #[error(
        "the goal is never free from step {from} on: an obstacle occupies the goal pose until \
         the obstacles come to rest, so no plan can stay there"
    )]
    GoalBlockedForGood {
        /// The first step of the occupation that lasts.
        from: usize,
    },
    /// The goal pose is free for good only from a step after the problem's deadline.
    #[error(
        "the goal pose is free for good only from step {free_from} on; the deadline is step \
         {deadline}"
    )]
    GoalFreeAfterDeadline {
        /// The earliest arrival that may stay at the goal.
        free_from: usize,
        /// The latest arrival allowed.
        deadline: usize,
    },
    /// Even at full speed along the roadmap's shortest path the goal is reached after the
    /// deadline.
    #[error(
        "the goal is {steps} steps away at full speed from step {start_time}; the deadline is \
         step {deadline}"
    )]
    DeadlineUnreachable {
        /// The start step.
        start_time: usize,
        /// The roadmap's shortest path to the goal in steps, obstacles ignored.
        steps: usize,
        /// The latest arrival allowed.
        deadline: usize,
    },
}

impl PlanFailure {
    /// A short name of the cause, for JSON and tables (`no_path`, `goal_blocked_for_good`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            PlanFailure::NoPath => "no_path",
            PlanFailure::DeadEnd { .. } => "dead_end",
            PlanFailure::Budget(_) => "budget",
            PlanFailure::OutOfTime { .. } => "out_of_time",
            PlanFailure::StartInCollision => "start_in_collision",
            PlanFailure::Invalid(_) => "invalid",
            PlanFailure::GoalBlockedForGood { .. } => "goal_blocked_for_good",
            PlanFailure::GoalFreeAfterDeadline { .. } => "goal_free_after_deadline",
            PlanFailure::DeadlineUnreachable { .. } => "deadline_unreachable",
        }
    }
}
