//! Small problems drawn from the shipped environment presets.

#![allow(dead_code)]

use std::sync::{Arc, OnceLock};

use dynaplan_roadmap::{Connection, GeneratorConfig, Instance, ProblemGenerator, Verdict};
use dynaplan_robot::{ArmLibrary, Environment, TimeModel};

fn library() -> Arc<ArmLibrary> {
    static LIB: OnceLock<Arc<ArmLibrary>> = OnceLock::new();
    LIB.get_or_init(|| Arc::new(ArmLibrary::new())).clone()
}

/// A generator for `env` with `samples` roadmap samples and `k` neighbours.
pub fn generator(env: &str, samples: usize, k: usize) -> ProblemGenerator {
    generator_in(env, samples, k, TimeModel::default())
}

/// [`generator`] whose problems' worlds use time model `model`.
pub fn generator_in(env: &str, samples: usize, k: usize, model: TimeModel) -> ProblemGenerator {
    let lib = library();
    let env = Environment::load(env, &lib).expect("shipped preset loads");
    ProblemGenerator::new(
        env,
        GeneratorConfig {
            samples,
            connection: Connection::Knn { k },
            time_model: Some(model),
            ..GeneratorConfig::default()
        },
        lib,
    )
    .expect("valid generator")
}

/// Problem `seed` of `generator`, whatever its solvability.
pub fn any_problem(generator: &ProblemGenerator, seed: u64) -> Instance {
    generator
        .generate_one(seed, &|_| Verdict::Keep { sipp_arrival: None })
        .expect("problem draws")
        .1
}
