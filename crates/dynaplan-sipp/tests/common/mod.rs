//! Small problems drawn from the shipped environment presets.

#![allow(dead_code)]

use std::sync::{Arc, OnceLock};

use dynaplan_roadmap::{Connection, GeneratorConfig, Instance, ProblemGenerator, Verdict};
use dynaplan_robot::{ArmLibrary, Environment, TimeModel, World};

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

/// The first instant (fractional step) at which the ego collides while following `plan`,
/// sampled at `substeps` instants of every step interval — an independent fine check.
pub fn sampled_collision(
    world: &World,
    problem: &dynaplan_core::Problem,
    plan: &dynaplan_core::Plan,
    substeps: usize,
) -> Option<f64> {
    let roadmap = plan.roadmap_in(problem);
    let mut q = vec![0.0; roadmap.dof()];
    for w in plan.waypoints.windows(2) {
        let (qa, qb) = (roadmap.vertex(w[0].vertex), roadmap.vertex(w[1].vertex));
        let steps = w[1].time - w[0].time;
        for i in 0..steps * substeps {
            dynaplan_robot::world::interpolate_into(qa, qb, i, steps * substeps, &mut q);
            let time = w[0].time as f64 + i as f64 / substeps as f64;
            if !world.is_free_at_time(&q, time).unwrap() {
                return Some(time);
            }
        }
    }
    None
}
