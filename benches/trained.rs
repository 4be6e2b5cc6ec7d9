//! The shipped (trained) GNN-TE models against SIPP and lazy SIPP on full-size problems: eight
//! accepted `2arms` and `kuka7` problems (1000 samples, k = 50), and the kuka7 ones again with
//! the convex-hull mesh collision model. Wall time per plan, cycling over the problems; the
//! success and mean collision checks of each planner over them are printed first (they do not
//! depend on timing).
//!
//! `cargo bench --bench trained`

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::core::{Planner, PlannerSettings, Problem, run_planner, validate_plan};
use dynaplan::gnn::{ComputeBackend, GnnTePlanner, load_checkpoint};
use dynaplan::sipp::{LazySipp, Sipp};
use std::cell::Cell;

mod common;

/// SIPP, lazy SIPP, GNN-TE with the shipped model of `env`, and `hybrid` and `auto` as the
/// registry makes them (their learned stage on the environment's fast model where one is
/// shipped).
fn planners(env: &str) -> Vec<Box<dyn Planner>> {
    let path = dynaplan::scenario::fixtures::fixture(&format!("models/{env}.json"));
    let (model, manifest) = load_checkpoint(&path, Some(env), &ComputeBackend::Flex.device())
        .expect("the shipped model loads");
    let registry = dynaplan::planners();
    let settings = PlannerSettings::for_env(env);
    let made = |name: &str| {
        registry
            .make(name, &settings)
            .expect("a registered planner")
    };
    vec![
        Box::new(Sipp),
        Box::new(LazySipp),
        Box::new(GnnTePlanner::fused(&model, manifest.config)),
        made("hybrid"),
        made("auto"),
    ]
}

fn report(label: &str, planner: &dyn Planner, problems: &[Problem]) {
    let (mut solved, mut checks, mut edges) = (0, 0u64, 0u64);
    for p in problems {
        let out = run_planner(planner, p);
        if out
            .result
            .as_ref()
            .is_ok_and(|plan| validate_plan(p, plan).is_ok())
        {
            solved += 1;
        }
        checks += out.stats.collision_checks;
        edges += out.stats.edge_checks;
    }
    let n = problems.len() as f64;
    eprintln!(
        "{label} {}: solved {solved}/{}, mean {:.1} collision checks, {:.1} edge checks",
        planner.name(),
        problems.len(),
        checks as f64 / n,
        edges as f64 / n
    );
}

fn bench(c: &mut Criterion) {
    for env in ["2arms", "kuka7"] {
        let specs = common::problems(env, 8);
        let mut sets = vec![(
            format!("trained/{env}"),
            specs.iter().map(|(_, p)| p.clone()).collect::<Vec<_>>(),
        )];
        if env == "kuka7" {
            sets.push((
                "trained/kuka7_hulls".to_string(),
                specs
                    .iter()
                    .map(|(s, p)| common::with_hulls(p, s))
                    .collect(),
            ));
        }
        let planners = planners(env);
        for (label, problems) in &sets {
            let mut group = c.benchmark_group(label.as_str());
            group.sample_size(10);
            for planner in &planners {
                report(label, planner.as_ref(), problems);
                let next = Cell::new(0);
                group.bench_function(planner.name(), |b| {
                    b.iter(|| {
                        let i = next.get();
                        next.set((i + 1) % problems.len());
                        run_planner(planner.as_ref(), &problems[i])
                    })
                });
            }
            group.finish();
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
