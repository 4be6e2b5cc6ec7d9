//! A planning problem: a roadmap in a world, a start vertex at a start time, a goal vertex, and
//! what reaching it means ([`GoalTest`], an optional deadline).

use std::sync::Arc;

use dynaplan_robot::World;

use crate::checker::CollisionChecker;
use crate::goal::GoalTest;
use crate::growth::RoadmapGrowth;
use crate::observations::ObstacleObservations;
use crate::roadmap::{Roadmap, RoadmapError};

/// Why a problem cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// The roadmap's configurations do not have the ego's dimension.
    #[error("roadmap vertices have {roadmap} values but the ego has {ego} degrees of freedom")]
    Dimension {
        /// Roadmap dimension.
        roadmap: usize,
        /// Ego degrees of freedom.
        ego: usize,
    },
    /// The start or goal names a vertex the roadmap does not have.
    #[error("{what} vertex {vertex} is not in the roadmap ({len} vertices)")]
    Vertex {
        /// "start" or "goal".
        what: &'static str,
        /// The vertex asked for.
        vertex: u32,
        /// Number of vertices.
        len: usize,
    },
    /// The roadmap's edge durations were computed at another speed than the world's.
    #[error(
        "the roadmap's edge durations are for speed {roadmap}, but the world's ego moves at {world}"
    )]
    Speed {
        /// Speed of the roadmap's edge durations.
        roadmap: f64,
        /// The world's ego speed.
        world: f64,
    },
    /// A roadmap vertex the world rejects (outside the joint limits, say).
    #[error("roadmap vertex {vertex}: {message}")]
    BadVertex {
        /// The vertex.
        vertex: u32,
        /// The world's reason.
        message: String,
    },
}

/// A problem: plan from `start` at `start_time` to `goal` on `roadmap`, checking against
/// `checker`.
#[derive(Clone)]
pub struct Problem {
    roadmap: Arc<Roadmap>,
    checker: Arc<dyn CollisionChecker>,
    start: u32,
    goal: u32,
    start_time: usize,
    growth: Option<Arc<dyn RoadmapGrowth>>,
    observations: Option<Arc<dyn ObstacleObservations>>,
    goal_test: GoalTest,
    deadline: Option<usize>,
    /// The goal window's earliest accepted arrival, when already known (see
    /// [`Problem::with_goal_hold`]).
    goal_hold: Option<usize>,
}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("vertices", &self.roadmap.len())
            .field("start", &self.start)
            .field("goal", &self.goal)
            .field("start_time", &self.start_time)
            .field("goal_test", &self.goal_test)
            .field("deadline", &self.deadline)
            .finish()
    }
}

impl Problem {
    /// A problem, after checking that the roadmap fits the world (dimension, speed) and names
    /// both vertices.
    pub fn new(
        roadmap: Arc<Roadmap>,
        checker: Arc<dyn CollisionChecker>,
        start: u32,
        goal: u32,
        start_time: usize,
    ) -> Result<Problem, ProblemError> {
        if roadmap.dof() != checker.dof() {
            return Err(ProblemError::Dimension {
                roadmap: roadmap.dof(),
                ego: checker.dof(),
            });
        }
        if roadmap.speed() != checker.speed() {
            return Err(ProblemError::Speed {
                roadmap: roadmap.speed(),
                world: checker.speed(),
            });
        }
        for (what, vertex) in [("start", start), ("goal", goal)] {
            if vertex as usize >= roadmap.len() {
                return Err(ProblemError::Vertex {
                    what,
                    vertex,
                    len: roadmap.len(),
                });
            }
        }
        Ok(Problem {
            roadmap,
            checker,
            start,
            goal,
            start_time,
            growth: None,
            observations: None,
            goal_test: GoalTest::default(),
            deadline: None,
            goal_hold: None,
        })
    }

    /// A problem in `world`, which is both its checker and its obstacle observations (what
    /// [`Problem::new`] checks, it checks).
    pub fn in_world(
        roadmap: Arc<Roadmap>,
        world: Arc<World>,
        start: u32,
        goal: u32,
        start_time: usize,
    ) -> Result<Problem, ProblemError> {
        Ok(Problem::new(roadmap, world.clone(), start, goal, start_time)?.with_observations(world))
    }

    /// The same problem with the earliest arrival its goal test accepts already known
    /// ([`crate::GoalWindow::earliest`], from [`crate::goal_window`] on this problem or on one
    /// with the same world, goal configuration, start step and goal test): `goal_window` then
    /// answers with it instead of walking the goal pose back from the rest step again.
    pub fn with_goal_hold(mut self, earliest: usize) -> Problem {
        self.goal_hold = Some(earliest);
        self
    }

    /// The earliest accepted arrival set by [`Problem::with_goal_hold`], if any.
    pub fn goal_hold(&self) -> Option<usize> {
        self.goal_hold
    }

    /// The same problem, with what a learned planner reads of its obstacles.
    pub fn with_observations(mut self, observations: Arc<dyn ObstacleObservations>) -> Problem {
        self.observations = Some(observations);
        self
    }

    /// The same problem under another goal test (default: [`GoalTest::HoldUntilRest`]).
    pub fn with_goal_test(mut self, goal_test: GoalTest) -> Problem {
        if goal_test != self.goal_test {
            self.goal_hold = None;
        }
        self.goal_test = goal_test;
        self
    }

    /// When the goal counts as reached.
    pub fn goal_test(&self) -> GoalTest {
        self.goal_test
    }

    /// The same problem with a latest arrival step (`None`: any arrival).
    pub fn with_deadline(mut self, deadline: Option<usize>) -> Problem {
        self.deadline = deadline;
        self
    }

    /// The latest step a plan may arrive at the goal, if the problem has one.
    pub fn deadline(&self) -> Option<usize> {
        self.deadline
    }

    /// What a learned planner reads of the obstacles, if the problem's maker gave it.
    pub fn observations(&self) -> Option<&dyn ObstacleObservations> {
        self.observations.as_deref()
    }

    /// The shared obstacle observations, if any.
    pub fn observations_arc(&self) -> Option<&Arc<dyn ObstacleObservations>> {
        self.observations.as_ref()
    }

    /// The same problem, with a way to grow its roadmap ([`Problem::grown`]).
    pub fn with_growth(mut self, growth: Arc<dyn RoadmapGrowth>) -> Problem {
        self.growth = Some(growth);
        self
    }

    /// How this problem's roadmap can be grown, if its maker said.
    pub fn growth(&self) -> Option<&Arc<dyn RoadmapGrowth>> {
        self.growth.as_ref()
    }

    /// The same problem (same checker and counters, start, goal and start time) on a roadmap
    /// with `extra` more samples drawn from `seed`; `None` when no growth is attached.
    pub fn grown(&self, extra: usize, seed: u64) -> Option<Result<Problem, RoadmapError>> {
        let growth = self.growth.as_ref()?;
        Some(
            growth
                .grow(&self.roadmap, extra, seed)
                .map(|roadmap| Problem {
                    roadmap: Arc::new(roadmap),
                    ..self.clone()
                }),
        )
    }

    /// Checks every roadmap vertex against the world's limits (one validation each, no
    /// collision check); planners may then assume the vertices are valid.
    pub fn validate_vertices(&self) -> Result<(), ProblemError> {
        for v in 0..self.roadmap.len() as u32 {
            self.checker
                .validate(self.roadmap.vertex(v))
                .map_err(|e| ProblemError::BadVertex {
                    vertex: v,
                    message: e.to_string(),
                })?;
        }
        Ok(())
    }

    /// The roadmap.
    pub fn roadmap(&self) -> &Roadmap {
        &self.roadmap
    }

    /// The shared roadmap.
    pub fn roadmap_arc(&self) -> &Arc<Roadmap> {
        &self.roadmap
    }

    /// The collision checker (counted).
    pub fn checker(&self) -> &dyn CollisionChecker {
        &*self.checker
    }

    /// The shared collision checker.
    pub fn checker_arc(&self) -> &Arc<dyn CollisionChecker> {
        &self.checker
    }

    /// The start vertex.
    pub fn start(&self) -> u32 {
        self.start
    }

    /// The goal vertex.
    pub fn goal(&self) -> u32 {
        self.goal
    }

    /// The step at which the ego is at the start vertex.
    pub fn start_time(&self) -> usize {
        self.start_time
    }

    /// The horizon `T` of the world.
    pub fn horizon(&self) -> usize {
        self.checker.horizon()
    }

    /// The same problem with fresh collision counters (sharing roadmap and world).
    pub fn fork(&self) -> Problem {
        Problem {
            checker: self.checker.fork(),
            ..self.clone()
        }
    }

    /// The same problem seen through another checker (a cache in front of this one, say).
    pub fn with_checker(
        &self,
        checker: Arc<dyn CollisionChecker>,
    ) -> Result<Problem, ProblemError> {
        let mut p = Problem::new(
            self.roadmap.clone(),
            checker,
            self.start,
            self.goal,
            self.start_time,
        )?;
        p.growth.clone_from(&self.growth);
        p.observations.clone_from(&self.observations);
        p.goal_test = self.goal_test;
        p.deadline = self.deadline;
        Ok(p)
    }

    /// The same world, checker (and counters), start step, goal test and deadline on another
    /// roadmap, from its vertex `start` to its vertex `goal`: a search over a graph of one's
    /// own (a post-processor's, say). No roadmap growth is attached.
    pub fn on_roadmap(
        &self,
        roadmap: Arc<Roadmap>,
        start: u32,
        goal: u32,
    ) -> Result<Problem, ProblemError> {
        let mut p = Problem::new(roadmap, self.checker.clone(), start, goal, self.start_time)?;
        p.observations.clone_from(&self.observations);
        p.goal_test = self.goal_test;
        p.deadline = self.deadline;
        Ok(p)
    }

    /// The same problem from `start` at step `start_time`.
    pub fn with_start(&self, start: u32, start_time: usize) -> Result<Problem, ProblemError> {
        let mut p = Problem::new(
            self.roadmap.clone(),
            self.checker.clone(),
            start,
            self.goal,
            start_time,
        )?;
        p.growth.clone_from(&self.growth);
        p.observations.clone_from(&self.observations);
        p.goal_test = self.goal_test;
        p.deadline = self.deadline;
        Ok(p)
    }
}
