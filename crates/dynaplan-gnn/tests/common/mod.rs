//! Problems (from dynaplan-testkit) and network configurations shared by the integration tests.

use dynaplan_core::Problem;
use dynaplan_gnn::GnnTeConfig;

/// An accepted random problem of `env` with `samples` roadmap samples and `k` neighbours.
pub fn problem(env: &str, samples: usize, k: usize, seed: u64) -> Problem {
    dynaplan_testkit::accepted(&dynaplan_testkit::generator(env, samples, k), seed, false).problem
}

/// An accepted hard problem (Dijkstra-H fails, SIPP solves) of `env`.
#[allow(dead_code)] // each test binary uses its own subset of these helpers
pub fn hard_problem(env: &str, samples: usize, k: usize, seed: u64) -> Problem {
    dynaplan_testkit::accepted(&dynaplan_testkit::generator(env, samples, k), seed, true).problem
}

/// The default network for `p`'s robot, obstacle tokens and horizon.
#[allow(dead_code)] // each test binary uses its own subset of these helpers
pub fn config_for(p: &Problem) -> GnnTeConfig {
    GnnTeConfig::for_problem(p).unwrap()
}

/// The paper's four ablations of `base` (no TE, no global obstacles, no local obstacles,
/// GNN-basic) and ours (Stage 2 on raw tokens).
#[allow(dead_code)] // each test binary uses its own subset of these helpers
pub fn ablations(base: &GnnTeConfig) -> Vec<GnnTeConfig> {
    dynaplan_gnn::VARIANTS[1..]
        .iter()
        .chain(&dynaplan_gnn::EXTRA_VARIANTS)
        .map(|v| base.clone().variant(v).unwrap())
        .collect()
}

/// `|got − want| ≤ tol · (1 + |want|)` for every element (`want`: the reference computation).
#[allow(dead_code)] // each test binary uses its own subset of these helpers
pub fn assert_close(what: &str, got: &[f32], want: &[f32], tol: f32) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * (1.0 + w.abs()),
            "{what}[{i}]: {g} against the reference's {w}"
        );
    }
}
