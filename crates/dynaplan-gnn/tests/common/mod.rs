//! Problems and configurations shared by the integration tests.

use std::sync::Arc;

use dynaplan_core::Problem;
use dynaplan_gnn::GnnTeConfig;
use dynaplan_roadmap::{Connection, GeneratorConfig, ProblemGenerator};
use dynaplan_robot::{ArmLibrary, Environment};

/// An accepted random problem of `env` with `samples` roadmap samples and `k` neighbours.
pub fn problem(env: &str, samples: usize, k: usize, seed: u64) -> Problem {
    drawn(env, samples, k, seed, false)
}

/// An accepted hard problem (Dijkstra-H fails, SIPP solves) of `env`.
#[allow(dead_code)] // each test binary uses its own subset of these helpers
pub fn hard_problem(env: &str, samples: usize, k: usize, seed: u64) -> Problem {
    drawn(env, samples, k, seed, true)
}

fn drawn(env: &str, samples: usize, k: usize, seed: u64, hard: bool) -> Problem {
    let lib = Arc::new(ArmLibrary::new());
    let env = Environment::load(env, &lib).unwrap();
    let g = ProblemGenerator::new(
        env,
        GeneratorConfig {
            samples,
            connection: Connection::Knn { k },
            ..GeneratorConfig::default()
        },
        lib,
    )
    .unwrap();
    g.generate_one(seed, &dynaplan_eval::acceptance(hard))
        .unwrap()
        .1
        .problem
}

/// The default network for `p`'s robot, obstacle tokens and horizon.
pub fn config_for(p: &Problem) -> GnnTeConfig {
    GnnTeConfig::for_problem(p).unwrap()
}

/// The paper's four ablations of `base`: no TE, no global obstacles, no local obstacles,
/// GNN-basic.
#[allow(dead_code)] // each test binary uses its own subset of these helpers
pub fn ablations(base: &GnnTeConfig) -> Vec<GnnTeConfig> {
    dynaplan_gnn::VARIANTS[1..]
        .iter()
        .map(|v| base.clone().variant(v).unwrap())
        .collect()
}
