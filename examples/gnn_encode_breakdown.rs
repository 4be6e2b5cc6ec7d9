//! Where GNN-TE's Stage 1 spends its time on a `2arms` problem (1000 samples, k = 50): the
//! encode with and without the attention blocks and the message-passing loops (untrained
//! weights; speed does not depend on them). Best of three runs, burn's flex backend and the fused
//! CPU engine. Then the encode's arithmetic floor: its multiply-adds after the engine's folding,
//! as 16-lane FMA instructions, against the FMA rate this core sustains (measured here).
//!
//! `cargo run --release --example gnn_encode_breakdown [ENV]`

use std::sync::Arc;
use std::time::Instant;

use dynaplan::gnn::{ComputeBackend, FusedGnnTe, GnnTeConfig, GraphInput, GraphTensors};
use dynaplan::scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, problem_seed,
};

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
    let input = GraphInput::from_problem(&problem)?;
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
    let config = GnnTeConfig::new(dof, token);
    let fmas = dynaplan::gnn::encode_multiply_adds(
        &config,
        input.vertices,
        problem.roadmap().edge_count(),
        input.horizon,
        5,
    ) / 16.0;
    match fma_rate() {
        Some(rate) => println!(
            "floor (3 blocks, 5 loops): {:.0} M 16-lane FMAs; this core sustains {:.2} G/s \
             (16 independent chains): {:.1} ms",
            fmas / 1e6,
            rate / 1e9,
            fmas / rate * 1e3
        ),
        None => println!("floor: {:.0} M 16-lane FMAs (no AVX-512 here)", fmas / 1e6),
    }
    Ok(())
}

/// 16-lane FMA instructions per second on this core (16 independent dependency chains, so that
/// latency does not limit them), or `None` without AVX-512F.
fn fma_rate() -> Option<f64> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        let n = 20_000_000;
        let start = Instant::now();
        // SAFETY: checked above that the CPU has AVX-512F.
        let sink = unsafe { fma_chains(n) };
        let secs = start.elapsed().as_secs_f64();
        std::hint::black_box(sink);
        return Some((n * 16) as f64 / secs);
    }
    None
}

/// `n` rounds of 16 independent 16-lane FMAs.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn fma_chains(n: usize) -> f32 {
    use std::arch::x86_64::{_mm512_fmadd_ps, _mm512_reduce_add_ps, _mm512_set1_ps};
    let mut acc = [_mm512_set1_ps(1.0); 16];
    let m = _mm512_set1_ps(std::hint::black_box(0.999_999));
    let b = _mm512_set1_ps(std::hint::black_box(1.0e-6));
    for _ in 0..std::hint::black_box(n) {
        for a in &mut acc {
            *a = _mm512_fmadd_ps(*a, m, b);
        }
    }
    acc.iter().map(|&a| _mm512_reduce_add_ps(a)).sum()
}
