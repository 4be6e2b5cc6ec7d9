//! Draw one `2arms` problem as the paper does, plan it with SIPP, lazy SIPP and Dijkstra-H, and
//! check every plan with the independent validator.
//!
//! `cargo run --release --example plan_problem [SEED]`

use std::sync::Arc;

use dynaplan::core::{Planner, run_planner, validate_plan};
use dynaplan::scenario::{ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, Verdict};
use dynaplan::sipp::{DijkstraH, LazySipp, Sipp};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed: u64 = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("seed `{s}` is not a number"))?,
        None => 7,
    };
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load("2arms", &library)?;
    // 1000 samples, k = 50, start and goal 39/19 rad apart, a straight obstacle trajectory
    let generator = ProblemGenerator::new(env, GeneratorConfig::default(), library)?;
    // keep whatever is drawn: this problem may be unsolvable
    let (spec, instance) =
        generator.generate_one(seed, &|_| Verdict::Keep { sipp_arrival: None })?;
    let problem = &instance.problem;
    println!(
        "seed {seed}: {} vertices, {} directed edges, start {} goal {}, {} cuboids",
        problem.roadmap().len(),
        problem.roadmap().edge_count(),
        spec.start,
        spec.goal,
        spec.world.cuboids.len()
    );
    let planners: [&dyn Planner; 4] = [
        &Sipp,
        &LazySipp,
        &DijkstraH::new(),
        &DijkstraH::with_backtracking(),
    ];
    for planner in planners {
        let out = run_planner(planner, problem);
        match &out.result {
            Ok(plan) => {
                validate_plan(problem, plan)?;
                println!(
                    "{:<14} arrives at step {:>3} through {} vertices; {} collision checks, {:.2} ms",
                    planner.name(),
                    plan.arrival_time().unwrap_or(0),
                    plan.vertices().len(),
                    out.stats.collision_checks,
                    out.stats.wall_ms
                );
            }
            Err(failure) => println!(
                "{:<14} {failure}; {} collision checks",
                planner.name(),
                out.stats.collision_checks
            ),
        }
    }
    Ok(())
}
