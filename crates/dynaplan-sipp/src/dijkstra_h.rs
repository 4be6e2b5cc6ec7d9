//! Dijkstra-H (paper, Algorithm 3): greedy descent of the static graph distance to the goal,
//! each edge checked at the current time, the next best tried on a collision.
//!
//! It steps with the learned planner's rules (see [`mod@dynaplan_core::rollout`]), so it terminates:
//! at most one wait in a row, no step straight back, no revisits. **Dijkstra-H w. BT** tries the
//! five best edges of each vertex and backtracks when they all fail.

use dynaplan_core::{
    Edge, EdgeMetric, EdgeRanker, Planner, PlannerOutput, Problem, RolloutConfig, Waypoint, rollout,
};

/// Dijkstra-H, optionally with top-k backtracking.
#[derive(Debug, Clone, Copy)]
pub struct DijkstraH {
    /// `Some(k)`: backtrack when stuck, leaving each vertex along at most `k` edges (paper: 5).
    pub backtrack_top_k: Option<usize>,
    /// Most edge attempts before giving up.
    pub max_attempts: u64,
}

impl DijkstraH {
    /// Dijkstra-H without backtracking.
    pub fn new() -> DijkstraH {
        DijkstraH {
            backtrack_top_k: None,
            max_attempts: 100_000,
        }
    }

    /// Dijkstra-H w. BT, top-5 as in the paper.
    pub fn with_backtracking() -> DijkstraH {
        DijkstraH {
            backtrack_top_k: Some(5),
            ..DijkstraH::new()
        }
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
        if self.backtrack_top_k.is_some() {
            "dijkstra-h-bt"
        } else {
            "dijkstra-h"
        }
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        let mut ranker = StaticDistanceRanker::new(problem);
        rollout(
            problem,
            &mut ranker,
            RolloutConfig {
                backtrack_top_k: self.backtrack_top_k,
                max_attempts: self.max_attempts,
            },
        )
    }
}
