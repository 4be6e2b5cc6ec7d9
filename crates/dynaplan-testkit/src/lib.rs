//! # dynaplan-testkit
//!
//! What the workspace's tests share: small problems drawn from the shipped environment presets
//! on roadmaps of a chosen size, accepted as the problem sets accept them (SIPP solves them; for
//! hard ones Dijkstra-H does not) or whatever their solvability, and a problem with SIPP's plan.
//! A dev-dependency only; not published.
//!
//! ```
//! let generator = dynaplan_testkit::generator("2arms", 60, 8);
//! let problem = dynaplan_testkit::accepted(&generator, 3, false).problem;
//! assert_eq!(problem.roadmap().len(), 62); // the samples, the start and the goal
//! ```

pub mod allocations;
pub use allocations::{CountingAllocator, allocations_of};
use std::sync::{Arc, OnceLock};

use dynaplan_core::{Plan, Problem, run_planner};
use dynaplan_roadmap::Connection;
use dynaplan_robot::TimeModel;
use dynaplan_scenario::{
    ArmLibrary, Environment, GeneratorConfig, Instance, ProblemGenerator, Verdict, problem_seed,
};

/// The arm library every helper loads arms through (each arm once per test binary).
pub fn library() -> Arc<ArmLibrary> {
    static LIB: OnceLock<Arc<ArmLibrary>> = OnceLock::new();
    LIB.get_or_init(|| Arc::new(ArmLibrary::new())).clone()
}

/// A generator for `env` with `samples` roadmap samples and `k` neighbours.
pub fn generator(env: &str, samples: usize, k: usize) -> ProblemGenerator {
    generator_with(
        env,
        GeneratorConfig {
            samples,
            connection: Connection::Knn { k },
            ..GeneratorConfig::default()
        },
    )
}

/// [`generator`] whose problems' worlds use time model `model`.
pub fn generator_in(env: &str, samples: usize, k: usize, model: TimeModel) -> ProblemGenerator {
    generator_with(
        env,
        GeneratorConfig {
            samples,
            connection: Connection::Knn { k },
            time_model: Some(model),
            ..GeneratorConfig::default()
        },
    )
}

/// A generator for `env` with `config`.
pub fn generator_with(env: &str, config: GeneratorConfig) -> ProblemGenerator {
    let lib = library();
    let env = Environment::load(env, &lib).expect("shipped preset loads");
    ProblemGenerator::new(env, config, lib).expect("valid generator")
}

/// Problem `seed` of `generator`, whatever its solvability.
pub fn any_problem(generator: &ProblemGenerator, seed: u64) -> Instance {
    generator
        .generate_one(seed, &|_| Verdict::Keep { sipp_arrival: None })
        .expect("problem draws")
        .1
}

/// Problem `seed` of `generator` as sets accept it: SIPP solves it (and, when `hard`,
/// Dijkstra-H does not).
pub fn accepted(generator: &ProblemGenerator, seed: u64, hard: bool) -> Instance {
    generator
        .generate_one(seed, &dynaplan_eval::acceptance(hard))
        .expect("an accepted problem")
        .1
}

/// `n` accepted random problems of `generator`: those of the set seeded `set_seed`.
pub fn accepted_set(generator: &ProblemGenerator, n: usize, set_seed: u64) -> Vec<Problem> {
    (0..n)
        .map(|i| accepted(generator, problem_seed(set_seed, i), false).problem)
        .collect()
}

/// Accepted problem `seed` of `generator` with SIPP's plan of it.
pub fn solved(generator: &ProblemGenerator, seed: u64) -> (Instance, Plan) {
    let instance = accepted(generator, seed, false);
    let plan = run_planner(&dynaplan_sipp::Sipp, &instance.problem)
        .result
        .expect("accepted problems are SIPP-solvable");
    (instance, plan)
}

/// An accepted problem of `env` on a 120-sample roadmap (k = 12) with SIPP's plan: the scene the
/// drawing tests draw.
pub fn solved_small(env: &str) -> (Instance, Plan) {
    solved(&generator(env, 120, 12), problem_seed(21, 0))
}
