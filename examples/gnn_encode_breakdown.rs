//! Where GNN-TE's Stage 1 spends its time on a `2arms` problem (1000 samples, k = 50): the
//! encode with and without the attention blocks and the message-passing loops (untrained
//! weights; speed does not depend on them). Best of three runs, burn's flex backend and the fused
//! CPU engine.
//!
//! `cargo run --release --example gnn_encode_breakdown [ENV]`

use std::sync::Arc;
use std::time::Instant;

use dynaplan::gnn::{ComputeBackend, FusedGnnTe, GnnTeConfig, GraphInput, GraphTensors};
use dynaplan::roadmap::{GeneratorConfig, ProblemGenerator, problem_seed};
use dynaplan::robot::{ArmLibrary, Environment};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let env_name = std::env::args().nth(1).unwrap_or_else(|| "2arms".into());
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load(&env_name, &library)?;
    let generator = ProblemGenerator::new(env, GeneratorConfig::default(), library)?;
    let accept = dynaplan::eval::acceptance(false);
    let problem = generator
        .generate_one(problem_seed(2026, 0), &accept)?
        .1
        .problem;
    let input = GraphInput::from_problem(&problem);
    println!(
        "{env_name}: N = {}, K = {} slots per vertex, {} real edges of {} slots",
        input.vertices,
        input.slots,
        problem.roadmap().edge_count(),
        input.vertices * input.slots
    );
    let device = ComputeBackend::Flex.device();
    let (dof, token) = (problem.roadmap().dof(), input.token_size);
    for (blocks, loops) in [(3, 5), (0, 5), (3, 0), (0, 0)] {
        let config = GnnTeConfig::new(dof, token).with_attention_blocks(blocks);
        let model = config.init(&device);
        let tensors = GraphTensors::new(&input, config.width, config.te_base, &device);
        let mut best = f64::MAX;
        for _ in 0..3 {
            let start = Instant::now();
            let enc = model.encode(&tensors, &config, loops);
            let _ = enc.y.slice([0..1, 0..1, 0..1]).into_data();
            best = best.min(start.elapsed().as_secs_f64() * 1e3);
        }
        let fused = FusedGnnTe::new(&model, &config);
        let mut best_fused = f64::MAX;
        for _ in 0..3 {
            let start = Instant::now();
            let enc = fused.encode(&input, loops);
            std::hint::black_box(&enc);
            best_fused = best_fused.min(start.elapsed().as_secs_f64() * 1e3);
        }
        println!(
            "attention blocks {blocks}, loops {loops}: flex {best:.1} ms, fused {best_fused:.1} ms"
        );
    }
    Ok(())
}
