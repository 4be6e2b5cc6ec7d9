//! Write your own planner and evaluate it with the paper's metrics: a greedy planner that ranks
//! edges by straight-line distance to the goal in configuration space (Dijkstra-H ranks by the
//! roadmap's shortest distance instead), run with the learned planner's stepping rules and
//! compared with Dijkstra-H and SIPP on the same problems. It joins the planner registry, so that
//! it is made by name like the shipped ones.
//!
//! `cargo run --release --example custom_planner [PROBLEMS]`

use std::sync::Arc;

use dynaplan::core::cspace::distance;
use dynaplan::core::{
    Backtracking, Edge, EdgeRanker, Planner, PlannerOutput, PlannerSettings, Problem,
    RolloutConfig, Waypoint, rollout,
};
use dynaplan::roadmap::Connection;
use dynaplan::scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, problem_seed,
};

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
    let (specs, problems): (Vec<_>, Vec<_>) = (0..count)
        .map(|i| {
            let (spec, instance) = generator.generate_one(problem_seed(3, i), &accept)?;
            Ok((spec, instance.problem))
        })
        .collect::<Result<Vec<_>, Box<dyn std::error::Error>>>()?
        .into_iter()
        .unzip();

    // our planner beside the shipped ones, made by name like them
    let mut registry = dynaplan::sipp::registry();
    registry.register(
        "straight-line-bt",
        "greedy by straight-line distance to the goal, depth-first backtracking",
        |_, _| Ok(Box::new(Greedy)),
    );
    let names = ["sipp", "dijkstra-h-bt", "straight-line-bt"].map(String::from);
    let settings = PlannerSettings::for_env("2arms");
    let planners = names
        .iter()
        .map(|n| registry.make(n, &settings))
        .collect::<Result<Vec<_>, _>>()?;
    // every plan is validated; runs[p][i] is planner p on problem i
    let runs = dynaplan::eval::run_all(&problems, &planners, &|_| {});
    // the optimum: SIPP's arrival stored with each problem by the acceptance test
    let optimal = dynaplan::eval::optimal_durations(&specs, &names, &runs);
    let report = dynaplan::eval::summarise("2arms", &names, &runs, &optimal, 5, 0);
    println!("{}", dynaplan::eval::table::render(&report));
    Ok(())
}
