//! Write your own planner and evaluate it with the paper's metrics: a greedy planner that ranks
//! edges by straight-line distance to the goal in configuration space (Dijkstra-H ranks by the
//! roadmap's shortest distance instead), run with the learned planner's stepping rules and
//! compared with Dijkstra-H and SIPP on the same problems.
//!
//! `cargo run --release --example custom_planner [PROBLEMS]`

use std::sync::Arc;

use dynaplan::core::{
    Backtracking, Edge, EdgeRanker, Planner, PlannerOutput, Problem, RolloutConfig, Waypoint,
    rollout,
};
use dynaplan::roadmap::{Connection, GeneratorConfig, ProblemGenerator, problem_seed};
use dynaplan::robot::world::distance;
use dynaplan::robot::{ArmLibrary, Environment};
use dynaplan::sipp::{DijkstraH, Sipp};

/// Orders a vertex's edges by the straight-line distance of their ends to the goal.
struct StraightLineToGoal;

impl EdgeRanker for StraightLineToGoal {
    fn rank(&mut self, problem: &Problem, _at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        let roadmap = problem.roadmap();
        let goal = roadmap.vertex(problem.goal());
        let mut order: Vec<(f64, usize)> = edges
            .iter()
            .enumerate()
            .map(|(i, e)| (distance(roadmap.vertex(e.to), goal), i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        order.into_iter().map(|(_, i)| i).collect()
    }
}

/// The planner: the shared rollout (self-loop waits, no revisits, top-5 backtracking) driven
/// by our ranking. A planner sees the world only through the problem's counted checker.
struct Greedy;

impl Planner for Greedy {
    fn name(&self) -> &str {
        "straight-line-bt"
    }
    fn plan(&self, problem: &Problem) -> PlannerOutput {
        let config = RolloutConfig {
            backtracking: Backtracking::DepthFirst { top_k: 5 },
            ..RolloutConfig::default()
        };
        rollout(problem, &mut StraightLineToGoal, config)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let count: usize = match std::env::args().nth(1) {
        Some(s) => s.parse().map_err(|_| format!("`{s}` is not a count"))?,
        None => 20,
    };
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load("2arms", &library)?;
    let config = GeneratorConfig {
        samples: 300,
        connection: Connection::Knn { k: 20 },
        ..GeneratorConfig::default()
    };
    let generator = ProblemGenerator::new(env, config, library)?;
    let accept = dynaplan::eval::acceptance(false);
    let problems = (0..count)
        .map(|i| {
            Ok(generator
                .generate_one(problem_seed(3, i), &accept)?
                .1
                .problem)
        })
        .collect::<Result<Vec<_>, Box<dyn std::error::Error>>>()?;

    let names = ["sipp", "dijkstra-h-bt", "straight-line-bt"].map(String::from);
    let planners: Vec<Box<dyn Planner>> = vec![
        Box::new(Sipp),
        Box::new(DijkstraH::with_backtracking()),
        Box::new(Greedy),
    ];
    // every plan is validated; runs[p][i] is planner p on problem i
    let runs = dynaplan::eval::run_all(&problems, &planners, &|_| {});
    let optimal: Vec<Option<usize>> = runs[0].iter().map(|r| r.duration).collect();
    let report = dynaplan::eval::summarise("2arms", &names, &runs, &optimal, 5, 0);
    println!("{}", dynaplan::eval::table::render(&report));
    Ok(())
}
