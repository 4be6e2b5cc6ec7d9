//! A solved problem shared by the drawing tests.

use std::sync::Arc;

use dynaplan_core::{Plan, run_planner};
use dynaplan_roadmap::{Connection, GeneratorConfig, Instance, ProblemGenerator, problem_seed};
use dynaplan_robot::{ArmLibrary, Environment};
use dynaplan_sipp::Sipp;

/// An accepted problem of `env` on a 120-sample roadmap and SIPP's plan of it.
pub fn solved(env: &str) -> (Instance, Plan) {
    let lib = Arc::new(ArmLibrary::new());
    let generator = ProblemGenerator::new(
        Environment::load(env, &lib).unwrap(),
        GeneratorConfig {
            samples: 120,
            connection: Connection::Knn { k: 12 },
            ..GeneratorConfig::default()
        },
        lib,
    )
    .unwrap();
    let (_, instance) = generator
        .generate_one(problem_seed(21, 0), &dynaplan_eval::acceptance(false))
        .unwrap();
    let plan = run_planner(&Sipp, &instance.problem).result.unwrap();
    (instance, plan)
}
