//! GNN-TE benchmarks (untrained weights: speed does not depend on their values): Stage 1
//! encode, and a whole plan, on a `2arms` and a `kuka7` problem (1000 samples, k = 50), on the
//! fused CPU engine and burn's flex and ndarray backends; SIPP and lazy SIPP on the same problems for the wall-time
//! comparison, and the kuka7 problem again with the convex-hull mesh collision model.
//!
//! `cargo bench --bench gnn`

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::core::{Planner, Problem, run_planner};
use dynaplan::gnn::{
    ComputeBackend, FusedGnnTe, GnnTeConfig, GnnTePlanner, GraphInput, GraphTensors,
};
use dynaplan::scenario::ProblemSpec;
use dynaplan::sipp::{LazySipp, Sipp};

mod common;

use common::with_hulls;

fn problem(env: &str) -> (ProblemSpec, Problem) {
    common::problems(env, 1).remove(0)
}

fn bench(c: &mut Criterion) {
    for env in ["2arms", "kuka7"] {
        let (spec, p) = problem(env);
        let config = GnnTeConfig::for_problem(&p).unwrap();
        let mut group = c.benchmark_group(format!("gnn/{env}"));
        group.sample_size(10);
        {
            let model = config.init(&ComputeBackend::Fused.device());
            let fused = FusedGnnTe::new(&model, &config);
            let input = GraphInput::from_problem(&p).unwrap();
            group.bench_function("encode_fused", |b| {
                b.iter(|| fused.encode(&input, config.loops))
            });
            let planner = GnnTePlanner::fused(&model, config.clone());
            group.bench_function("plan_fused", |b| b.iter(|| run_planner(&planner, &p)));
        }
        for backend in [ComputeBackend::Flex, ComputeBackend::NdArray] {
            let device = backend.device();
            let model = config.init(&device);
            let input = GraphInput::from_problem(&p).unwrap();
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
        if env == "kuka7" {
            let hulls = with_hulls(&p, &spec);
            let device = ComputeBackend::Flex.device();
            let model = config.init(&device);
            let fused = GnnTePlanner::fused(&model, config.clone());
            group.bench_function("hulls_plan_fused", |b| {
                b.iter(|| run_planner(&fused, &hulls))
            });
            let planner = GnnTePlanner::new(model, config.clone(), device);
            group.bench_function("hulls_plan_flex", |b| {
                b.iter(|| run_planner(&planner, &hulls))
            });
            for (name, planner) in [
                ("hulls_sipp", &Sipp as &dyn Planner),
                ("hulls_lazy-sipp", &LazySipp),
            ] {
                let out = run_planner(planner, &hulls);
                eprintln!(
                    "{name}: {} collision checks, arrival {:?}",
                    out.stats.collision_checks,
                    out.arrival_time()
                );
                group.bench_function(name, |b| b.iter(|| run_planner(planner, &hulls)));
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
