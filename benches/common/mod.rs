//! Problems shared by the benchmarks.

#![allow(dead_code)]

use std::sync::Arc;

use dynaplan::core::Problem;
use dynaplan::robot::Arm;
use dynaplan::scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, ProblemSpec, problem_seed,
};
use rand::RngExt;

/// The same problem with the convex hulls of pybullet's iiwa meshes (the authors' collision
/// model) for the ego and the obstacle instead of the fitted capsules.
pub fn with_hulls(p: &Problem, spec: &ProblemSpec) -> Problem {
    let mut world = spec.world.clone();
    world.map_paths(&|p| dynaplan::scenario::fixtures::from_portable(p));
    let mesh = dynaplan::scenario::fixtures::fixture("robots/kuka_iiwa/model.urdf");
    world.ego.urdf = mesh.clone();
    for o in &mut world.obstacles {
        o.arm.urdf = mesh.clone();
    }
    let world = Arc::new(world.build(&ArmLibrary::new()).expect("mesh world"));
    Problem::in_world(p.roadmap_arc().clone(), world, p.start(), p.goal(), 0).expect("same roadmap")
}

/// The preset the benchmarks draw `env`'s problems from: the iiwa environments' capsule
/// variants (`kuka7-capsules`: the preset as it was when docs/benchmarks.md was measured, which
/// draws the same problems), the others themselves; `with_hulls` gives the hull worlds.
pub fn bench_preset(env: &str) -> String {
    if env.starts_with("kuka") {
        format!("{env}-capsules")
    } else {
        env.to_string()
    }
}

/// `n` accepted full-size problems of `env` (1000 samples, k = 50), seed 2026, drawn from
/// [`bench_preset`]`(env)`.
pub fn problems(env: &str, n: usize) -> Vec<(ProblemSpec, Problem)> {
    problems_of(&bench_preset(env), n)
}

/// `n` accepted full-size problems of the shipped preset `preset` as it is (1000 samples,
/// k = 50), seed 2026.
pub fn problems_of(preset: &str, n: usize) -> Vec<(ProblemSpec, Problem)> {
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load(preset, &library).expect("shipped preset");
    let generator =
        ProblemGenerator::new(env, GeneratorConfig::default(), library).expect("generator");
    let accept = dynaplan::eval::acceptance(false);
    (0..n)
        .map(|i| {
            let (spec, instance) = generator
                .generate_one(problem_seed(2026, i), &accept)
                .expect("problem");
            (spec, instance.problem)
        })
        .collect()
}

/// The world of `spec` (its paths made local) in time model `model`.
pub fn world_in(spec: &ProblemSpec, model: dynaplan::robot::TimeModel) -> dynaplan::robot::World {
    let mut world = spec.world.clone();
    world.map_paths(&|p| dynaplan::scenario::fixtures::from_portable(p));
    world.time_model = model;
    world.build(&ArmLibrary::new()).expect("shipped world")
}

/// `p` with its world replaced by `checker` (same roadmap, start, goal and observations; no
/// roadmap growth, so the learned planner does not retry on a grown roadmap).
pub fn with_checker(p: &Problem, checker: Arc<dyn dynaplan::core::CollisionChecker>) -> Problem {
    let mut q = Problem::new(p.roadmap_arc().clone(), checker, p.start(), p.goal(), 0)
        .expect("same roadmap");
    if let Some(observations) = p.observations_arc() {
        q = q.with_observations(observations.clone());
    }
    q
}

/// A configuration drawn uniformly within `arm`'s joint limits.
pub fn random_q(arm: &Arm, rng: &mut impl rand::Rng) -> Vec<f64> {
    arm.chain()
        .dofs()
        .iter()
        .map(|d| rng.random_range(d.lower..=d.upper))
        .collect()
}
