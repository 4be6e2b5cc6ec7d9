//! GNN-TE benchmarks (untrained weights: speed does not depend on their values): Stage 1
//! encode, and a whole plan, on a `2arms` and a `kuka7` problem (1000 samples, k = 50), on the
//! flex and ndarray backends; SIPP and lazy SIPP on the same problems for the wall-time
//! comparison.
//!
//! `cargo bench --bench gnn`

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::core::{Planner, Problem, run_planner};
use dynaplan::gnn::{ComputeBackend, GnnTeConfig, GnnTePlanner, GraphInput, GraphTensors};
use dynaplan::roadmap::{GeneratorConfig, ProblemGenerator, problem_seed};
use dynaplan::robot::{ArmLibrary, Environment};
use dynaplan::sipp::{LazySipp, Sipp};

fn problem(env: &str) -> Problem {
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load(env, &library).expect("shipped preset");
    let generator =
        ProblemGenerator::new(env, GeneratorConfig::default(), library).expect("generator");
    let accept = dynaplan::eval::acceptance(false);
    generator
        .generate_one(problem_seed(2026, 0), &accept)
        .expect("problem")
        .1
        .problem
}

fn bench(c: &mut Criterion) {
    for env in ["2arms", "kuka7"] {
        let p = problem(env);
        let config =
            GnnTeConfig::new(p.roadmap().dof(), p.checker().token_size()).with_horizon(p.horizon());
        let mut group = c.benchmark_group(format!("gnn/{env}"));
        group.sample_size(10);
        for backend in [ComputeBackend::Flex, ComputeBackend::NdArray] {
            let device = backend.device();
            let model = config.init(&device);
            let input = GraphInput::from_problem(&p);
            group.bench_function(format!("encode_{}", backend.name()), |b| {
                b.iter(|| {
                    let g = GraphTensors::new(&input, config.width, config.te_base, &device);
                    let enc = model.encode(&g, &config, config.loops);
                    // force the computation
                    enc.y.clone().slice([0..1, 0..1, 0..1]).into_data()
                })
            });
            let planner = GnnTePlanner::new(model, config.clone(), device.clone());
            group.bench_function(format!("plan_{}", backend.name()), |b| {
                b.iter(|| run_planner(&planner, &p))
            });
        }
        for (name, planner) in [("sipp", &Sipp as &dyn Planner), ("lazy-sipp", &LazySipp)] {
            group.bench_function(name, |b| b.iter(|| run_planner(planner, &p)));
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
