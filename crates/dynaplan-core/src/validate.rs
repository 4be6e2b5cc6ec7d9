//! The plan validator: re-simulates a plan pose by pose, independently of the planner, on the
//! problem's roadmap or on the grown copy the plan carries.

use crate::cspace::interpolate_into;
use dynaplan_robot::{Contact, describe_contacts};

use crate::plan::{Plan, Waypoint};
use crate::problem::Problem;

/// What is wrong with a plan.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PlanViolation {
    /// The plan has no waypoint.
    #[error("the plan is empty")]
    Empty,
    /// The first waypoint is not the start vertex at the start time.
    #[error("the plan starts at vertex {} step {}, not at the problem's start", .0.vertex, .0.time)]
    WrongStart(Waypoint),
    /// The last waypoint is not the goal vertex.
    #[error("the plan ends at vertex {0}, not at the goal")]
    WrongGoal(u32),
    /// A waypoint names a vertex the roadmap does not have.
    #[error("waypoint {index} names vertex {vertex}, which is not in the roadmap")]
    UnknownVertex {
        /// Waypoint index.
        index: usize,
        /// The vertex.
        vertex: u32,
    },
    /// Two consecutive waypoints at different vertices with no edge between them.
    #[error("no roadmap edge {from} → {to} (waypoint {index})")]
    MissingEdge {
        /// Index of the second waypoint.
        index: usize,
        /// Source vertex.
        from: u32,
        /// Target vertex.
        to: u32,
    },
    /// Time does not advance by the edge's duration (or a wait goes backwards).
    #[error("waypoint {index}: {from} → {to} takes {expected} steps, the plan gives {given}")]
    WrongDuration {
        /// Index of the second waypoint.
        index: usize,
        /// Source vertex.
        from: u32,
        /// Target vertex.
        to: u32,
        /// The edge's duration (at least 1 for a wait).
        expected: usize,
        /// The time difference in the plan.
        given: i64,
    },
    /// A pose of the plan collides.
    #[error(
        "collision at step {time} on the way to waypoint {index}{}",
        contacts_suffix(contacts)
    )]
    Collision {
        /// Index of the waypoint being approached (0: the start pose).
        index: usize,
        /// The step at which the ego collides.
        time: usize,
        /// Where: each ego link and what it touches (empty when the checker cannot say).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        contacts: Vec<Contact>,
    },
    /// The plan is not certified free between two steps (continuous-time model).
    #[error("collision between steps {time} and {} on the way to waypoint {index}", .time + 1)]
    CollisionBetween {
        /// Index of the waypoint being approached.
        index: usize,
        /// The step the interval starts at.
        time: usize,
    },
    /// The world rejected a configuration.
    #[error("the world rejected a configuration: {0}")]
    Checker(String),
    /// The goal pose collides after the plan's arrival, before the obstacles come to rest
    /// ([`crate::GoalTest::HoldUntilRest`]: the robot stays at its goal).
    #[error(
        "the goal pose collides at step {time}, after the plan's arrival at step {arrival}: the \
         robot would be hit where it stays{}",
        contacts_suffix(contacts)
    )]
    GoalHitAfterArrival {
        /// The arrival step.
        arrival: usize,
        /// The step of the collision.
        time: usize,
        /// Where (empty when the checker cannot say, or the hit is between two steps).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        contacts: Vec<Contact>,
    },
    /// The plan arrives after the problem's deadline.
    #[error("the plan arrives at step {arrival}, after the deadline at step {deadline}")]
    LateArrival {
        /// The arrival step.
        arrival: usize,
        /// The deadline.
        deadline: usize,
    },
    /// The plan's own roadmap does not start with the problem's vertices.
    #[error("the plan's roadmap does not extend the problem's (vertex {0} differs)")]
    ForeignRoadmap(u32),
}

/// `": <contacts>"`, or nothing without any.
fn contacts_suffix(contacts: &[Contact]) -> String {
    if contacts.is_empty() {
        String::new()
    } else {
        format!(": {}", describe_contacts(contacts))
    }
}

/// Re-simulates `plan` on `problem`: every edge exists with the stated duration, waits go
/// forward in time, and every interpolated pose is free at its time (and, in the continuous
/// time model, the ego is certified free between consecutive steps). Under
/// [`GoalTest::HoldUntilRest`](crate::GoalTest::HoldUntilRest) the goal pose is then held, step
/// by step, from the arrival until the world's rest step; a deadline bounds the arrival. The
/// checks are made on a fork of the problem's checker, so they are not added to any planner's
/// counts.
pub fn validate_plan(problem: &Problem, plan: &Plan) -> Result<(), PlanViolation> {
    let roadmap = plan.roadmap_in(problem);
    if let Some(grown) = &plan.roadmap {
        let own = problem.roadmap();
        if grown.len() < own.len() || grown.dof() != own.dof() {
            return Err(PlanViolation::ForeignRoadmap(0));
        }
        if let Some(v) = (0..own.len() as u32).find(|&v| grown.vertex(v) != own.vertex(v)) {
            return Err(PlanViolation::ForeignRoadmap(v));
        }
    }
    let checker = problem.checker().fork();
    let ws = &plan.waypoints;
    let first = *ws.first().ok_or(PlanViolation::Empty)?;
    if first.vertex != problem.start() || first.time != problem.start_time() {
        return Err(PlanViolation::WrongStart(first));
    }
    for (index, w) in ws.iter().enumerate() {
        if w.vertex as usize >= roadmap.len() {
            return Err(PlanViolation::UnknownVertex {
                index,
                vertex: w.vertex,
            });
        }
    }
    let last = ws[ws.len() - 1];
    if last.vertex != problem.goal() {
        return Err(PlanViolation::WrongGoal(last.vertex));
    }
    let free = |q: &[f64], time: usize, index: usize| -> Result<(), PlanViolation> {
        match checker.is_free(q, time) {
            Ok(true) => Ok(()),
            Ok(false) => Err(PlanViolation::Collision {
                index,
                time,
                contacts: checker.contacts(q, time).unwrap_or_default(),
            }),
            Err(e) => Err(PlanViolation::Checker(e.to_string())),
        }
    };
    // between two steps (continuous-time model; always free in the discrete one)
    let between =
        |qa: &[f64], qb: &[f64], time: usize, index: usize| -> Result<(), PlanViolation> {
            match checker.is_free_between(qa, qb, time) {
                Ok(true) => Ok(()),
                Ok(false) => Err(PlanViolation::CollisionBetween { index, time }),
                Err(e) => Err(PlanViolation::Checker(e.to_string())),
            }
        };
    free(roadmap.vertex(first.vertex), first.time, 0)?;
    let mut q = vec![0.0; roadmap.dof()];
    let mut prev = vec![0.0; roadmap.dof()];
    for index in 1..ws.len() {
        let (a, b) = (ws[index - 1], ws[index]);
        let given = b.time as i64 - a.time as i64;
        if a.vertex == b.vertex {
            if given < 1 {
                return Err(PlanViolation::WrongDuration {
                    index,
                    from: a.vertex,
                    to: b.vertex,
                    expected: 1,
                    given,
                });
            }
            let qa = roadmap.vertex(a.vertex);
            for t in a.time + 1..=b.time {
                between(qa, qa, t - 1, index)?;
                free(qa, t, index)?;
            }
            continue;
        }
        let edge = roadmap
            .edge(a.vertex, b.vertex)
            .ok_or(PlanViolation::MissingEdge {
                index,
                from: a.vertex,
                to: b.vertex,
            })?;
        let steps = edge.steps as usize;
        if given != steps as i64 {
            return Err(PlanViolation::WrongDuration {
                index,
                from: a.vertex,
                to: b.vertex,
                expected: steps,
                given,
            });
        }
        let (qa, qb) = (roadmap.vertex(a.vertex), roadmap.vertex(b.vertex));
        prev.copy_from_slice(qa);
        for k in 1..=steps {
            interpolate_into(qa, qb, k, steps, &mut q);
            between(&prev, &q, a.time + k - 1, index)?;
            free(&q, a.time + k, index)?;
            prev.copy_from_slice(&q);
        }
    }
    if let Some(deadline) = problem.deadline()
        && last.time > deadline
    {
        return Err(PlanViolation::LateArrival {
            arrival: last.time,
            deadline,
        });
    }
    if problem.goal_test() == crate::GoalTest::HoldUntilRest {
        // the robot stays at the goal: hold it there until nothing moves any more
        let qg = roadmap.vertex(last.vertex);
        let hit = |time, contacts| PlanViolation::GoalHitAfterArrival {
            arrival: last.time,
            time,
            contacts,
        };
        for t in last.time + 1..=crate::rest_step(problem) {
            match checker.is_free_between(qg, qg, t - 1) {
                Ok(true) => {}
                Ok(false) => return Err(hit(t - 1, Vec::new())),
                Err(e) => return Err(PlanViolation::Checker(e.to_string())),
            }
            match checker.is_free(qg, t) {
                Ok(true) => {}
                Ok(false) => return Err(hit(t, checker.contacts(qg, t).unwrap_or_default())),
                Err(e) => return Err(PlanViolation::Checker(e.to_string())),
            }
        }
    }
    Ok(())
}
