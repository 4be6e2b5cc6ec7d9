//! Plan one full-size `2arms` problem with the shipped GNN-TE model (`fixtures/models/2arms`)
//! and compare it with SIPP: success, arrival step, collision checks and wall time. Also the
//! hybrid planner: GNN-TE w. BT under an edge budget, then lazy SIPP through a shared cache.
//!
//! `cargo run --release --example learned_vs_sipp [SEED]`

use std::sync::Arc;

use dynaplan::core::{Planner, Termination, run_planner, validate_plan};
use dynaplan::gnn::{ComputeBackend, GnnTePlanner, load_checkpoint};
use dynaplan::scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, fixtures::fixture,
};
use dynaplan::sipp::{LazySipp, Sipp};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed: u64 = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("seed `{s}` is not a number"))?,
        None => 11,
    };
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load("2arms", &library)?;
    // the paper's problems: 1000 samples, k = 50; keep only problems SIPP solves
    let generator = ProblemGenerator::new(env, GeneratorConfig::default(), library)?;
    let (_, instance) = generator.generate_one(seed, &dynaplan::eval::acceptance(false))?;
    let problem = &instance.problem;

    // the checkpoint names its environment; loading it for another one is an error
    let (model, manifest) = load_checkpoint(
        &fixture("models/2arms.json"),
        Some("2arms"),
        &ComputeBackend::Flex.device(),
    )?;
    println!("model: {}", manifest.notes);
    // the fused CPU engine runs the same network as burn, several times faster
    let gnn = GnnTePlanner::fused(&model, manifest.config.clone());
    // hybrid: GNN-TE with depth-first backtracking under 200 edge attempts, then lazy SIPP through a shared cache
    let hybrid = GnnTePlanner::fused(&model, manifest.config)
        .with_depth_first(5)
        .hybrid(Termination::after_attempts(200), Box::new(LazySipp));

    let planners: [&dyn Planner; 4] = [&Sipp, &LazySipp, &gnn, &hybrid];
    for planner in planners {
        let out = run_planner(planner, problem);
        let verdict = match &out.result {
            Ok(plan) => {
                validate_plan(problem, plan)?;
                format!("arrives at step {}", plan.arrival_time().unwrap_or(0))
            }
            Err(failure) => format!("fails ({failure})"),
        };
        println!(
            "{:<10} {verdict:<22} {:>6} collision checks {:>4} edge checks {:>8.2} ms",
            planner.name(),
            out.stats.collision_checks,
            out.stats.edge_checks,
            out.stats.wall_ms
        );
    }
    Ok(())
}
