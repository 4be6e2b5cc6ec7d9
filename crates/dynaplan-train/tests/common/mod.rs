//! Small 2arms problems and a small network shared by the training tests.

#![allow(dead_code)]

use dynaplan_core::Problem;
use dynaplan_gnn::{FusedGnnTe, GnnTeConfig, GraphInput};
use dynaplan_train::{Demonstration, TrainConfig, Trainer, demonstrations};

/// `n` accepted 2arms problems on roadmaps of `samples` samples and `k` neighbours, drawn
/// from `seed`.
pub fn problems_of_size(n: usize, seed: u64, samples: usize, k: usize) -> Vec<Problem> {
    dynaplan_testkit::accepted_set(&dynaplan_testkit::generator("2arms", samples, k), n, seed)
}

/// `n` accepted 2arms problems on 40-sample roadmaps (k = 6), drawn from `seed`.
pub fn problems(n: usize, seed: u64) -> Vec<Problem> {
    problems_of_size(n, seed, 40, 6)
}

/// A one-block network for those problems and SIPP's demonstrations of six of them.
pub fn setup() -> (GnnTeConfig, Vec<Demonstration>) {
    let ps = problems(6, 7);
    let demos: Vec<Demonstration> = demonstrations(&ps).into_iter().flatten().collect();
    assert!(demos.len() >= 4, "SIPP solves accepted problems");
    let p = &ps[0];
    let config = GnnTeConfig::for_problem(p)
        .unwrap()
        .with_attention_blocks(1);
    (config, demos)
}

/// A fast training configuration.
pub fn train_config() -> TrainConfig {
    TrainConfig {
        learning_rate: 3e-3,
        accumulation: 2,
        min_loops: 1,
        max_loops: 3,
        seed: 5,
    }
}

/// All weights of a trainer's model, through the fused engine's view of one input.
pub fn fingerprint(t: &Trainer, input: &GraphInput) -> Vec<f32> {
    let fused = FusedGnnTe::new(&t.model(), t.model_config());
    let enc = fused.encode(input, 2);
    fused.score(&enc, 0, 0)
}
