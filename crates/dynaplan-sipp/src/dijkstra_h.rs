//! Dijkstra-H (paper, Algorithm 3): greedy descent of the static graph distance to the goal,
//! each edge checked at the current time, the next best tried on a collision.
//!
//! It steps with the learned planner's rules (see [`mod@dynaplan_core::rollout`]), so it terminates:
//! at most one wait in a row, no step straight back, no revisits. **Dijkstra-H w. BT**
//! (`dijkstra-h-bt`) backtracks as the reference does (`dynaplan_core::rollout::history`): the
//! four candidates after each one taken go onto one global history of single edges, and a dead
//! end discards its top entry and tries the others one by one (the paper's "top-5").
//! `dijkstra-h-dfs` is our depth-first backtracking over the five best free edges of each
//! vertex, which solves more.

use dynaplan_core::{
    Backtracking, Edge, EdgeMetric, EdgeRanker, Planner, PlannerOutput, Problem, RolloutConfig,
    Waypoint, rollout,
};

/// Dijkstra-H, optionally with backtracking.
#[derive(Debug, Clone, Copy)]
pub struct DijkstraH {
    /// How the rollout searches: backtracking, and the most edge attempts before giving up
    /// (by default [`RolloutConfig::default`]'s).
    pub rollout: RolloutConfig,
}

impl DijkstraH {
    /// Dijkstra-H without backtracking.
    pub fn new() -> DijkstraH {
        DijkstraH {
            rollout: RolloutConfig::default(),
        }
    }

    /// The same search with at most `waits` one-step waits in a row (1: the paper's rule).
    pub fn with_max_waits(mut self, waits: usize) -> DijkstraH {
        self.rollout.max_waits = waits;
        self
    }

    /// Dijkstra-H that searches as `rollout` says.
    pub fn with_rollout(rollout: RolloutConfig) -> DijkstraH {
        DijkstraH { rollout }
    }

    /// Dijkstra-H w. BT as the paper's reference backtracks (a global history, top-5).
    pub fn with_backtracking() -> DijkstraH {
        DijkstraH::with_rollout(RolloutConfig {
            backtracking: Backtracking::Stack { push: 4 },
            ..RolloutConfig::default()
        })
    }

    /// Dijkstra-H with our depth-first backtracking over the five best free edges of a vertex.
    pub fn depth_first() -> DijkstraH {
        DijkstraH::with_rollout(RolloutConfig {
            backtracking: Backtracking::DepthFirst { top_k: 5 },
            ..RolloutConfig::default()
        })
    }
}

impl Default for DijkstraH {
    fn default() -> Self {
        DijkstraH::new()
    }
}

/// Ranks edges by the static shortest-path length from their target to the goal (ties: the
/// shorter edge, then the smaller vertex index).
#[derive(Debug, Clone)]
pub struct StaticDistanceRanker {
    distance: Vec<f64>,
}

impl StaticDistanceRanker {
    /// The ranker for `problem`'s goal (one Dijkstra on the roadmap).
    pub fn new(problem: &Problem) -> StaticDistanceRanker {
        StaticDistanceRanker {
            distance: problem
                .roadmap()
                .distances_to(problem.goal(), EdgeMetric::Length),
        }
    }
}

impl EdgeRanker for StaticDistanceRanker {
    fn rank(&mut self, _problem: &Problem, _at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        let mut order: Vec<usize> = (0..edges.len())
            .filter(|&i| self.distance[edges[i].to as usize].is_finite())
            .collect();
        order.sort_by(|&a, &b| {
            let (ea, eb) = (&edges[a], &edges[b]);
            self.distance[ea.to as usize]
                .total_cmp(&self.distance[eb.to as usize])
                .then(ea.length.total_cmp(&eb.length))
                .then(ea.to.cmp(&eb.to))
        });
        order
    }
}

impl Planner for DijkstraH {
    fn name(&self) -> &str {
        match self.rollout.backtracking {
            Backtracking::None => "dijkstra-h",
            Backtracking::Stack { .. } => "dijkstra-h-bt",
            Backtracking::DepthFirst { .. } => "dijkstra-h-dfs",
        }
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        let mut ranker = StaticDistanceRanker::new(problem);
        rollout(problem, &mut ranker, self.rollout)
    }
}
