//! Where the ego and the obstacles are at each step of a plan.

use dynaplan_core::cspace::interpolate_into;
use dynaplan_core::{Plan, Roadmap};
use dynaplan_robot::{RobotError, World};
use nalgebra::Point3;

use crate::outline::{arm_line as chain, shape_line};

/// The scene at one step: each arm as the line through its link frames' origins
/// ([`crate::outline::arm_line`]), each moving shape as the line along its box's edges.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The step.
    pub time: usize,
    /// The ego's line, root first, its tip last.
    pub ego: Vec<Point3<f64>>,
    /// Each obstacle arm's line, then each moving shape's.
    pub obstacles: Vec<Vec<Point3<f64>>>,
}

/// A plan in its world, queried by step.
#[derive(Debug, Clone, Copy)]
pub struct Timeline<'a> {
    world: &'a World,
    roadmap: &'a Roadmap,
    plan: &'a Plan,
}

impl<'a> Timeline<'a> {
    /// `plan` on `roadmap` in `world`.
    pub fn new(world: &'a World, roadmap: &'a Roadmap, plan: &'a Plan) -> Timeline<'a> {
        Timeline {
            world,
            roadmap,
            plan,
        }
    }

    /// First and last step of the plan (its start and its arrival).
    pub fn span(&self) -> (usize, usize) {
        let w = &self.plan.waypoints;
        match (w.first(), w.last()) {
            (Some(a), Some(b)) => (a.time, b.time),
            _ => (0, 0),
        }
    }

    /// The ego's configuration at step `t` (held before the start and after the arrival): on a
    /// motion `u → v` from `t₀` over `Δ` steps, pose `t − t₀` of its `Δ`-step interpolation.
    pub fn ego_configuration(&self, t: usize) -> Vec<f64> {
        let w = &self.plan.waypoints;
        let Some(first) = w.first() else {
            return Vec::new();
        };
        let mut q = self.roadmap.vertex(first.vertex).to_vec();
        for pair in w.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if t >= b.time {
                q.copy_from_slice(self.roadmap.vertex(b.vertex));
                continue;
            }
            if t > a.time {
                let (from, to) = (self.roadmap.vertex(a.vertex), self.roadmap.vertex(b.vertex));
                interpolate_into(from, to, t - a.time, b.time - a.time, &mut q);
            }
            break;
        }
        q
    }

    /// Everything at step `t`.
    pub fn at(&self, t: usize) -> Result<Snapshot, RobotError> {
        let ego = chain(
            self.world.ego(),
            &self.ego_configuration(t),
            self.world.ego_base(),
        )?;
        let mut obstacles: Vec<Vec<Point3<f64>>> = (0..self.world.obstacles().len())
            .map(|i| {
                let o = &self.world.obstacles()[i];
                let q = self
                    .world
                    .obstacle_configuration(i, t)
                    .map(<[f64]>::to_vec)
                    .unwrap_or_default();
                chain(&o.arm, &q, &o.base)
            })
            .collect::<Result<_, _>>()?;
        obstacles.extend(
            self.world
                .shapes()
                .iter()
                .filter(|m| m.moves())
                .map(|m| shape_line(m, t)),
        );
        Ok(Snapshot {
            time: t,
            ego,
            obstacles,
        })
    }
}
