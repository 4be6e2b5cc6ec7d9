//! Planner benchmarks on `2arms` and `kuka7` (1000 samples, k = 50, T = 40): one group
//! measured in collision checks (exact, see `support/check_count.rs`; the paper's discrete time
//! model, where they are its unit), one in wall time in both time models (`wall/{env}/discrete`,
//! `wall/{env}/continuous`). Each iteration plans the next of 16 problems SIPP solves in the
//! continuous model. `lazy-sipp-cached` is lazy SIPP seen through a fresh [`dynaplan::core::CheckCache`], as the
//! second stage of `hybrid` and `auto` sees it: its difference from `lazy-sipp` is what the
//! cache costs.
//!
//! `cargo bench --bench planners` (add `-- checks` or `-- wall` for one group).

#[path = "support/check_count.rs"]
mod check_count;

use std::cell::Cell;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::core::{Planner, PlannerOutput, Problem, run_planner, through_one_cache};
use dynaplan::robot::TimeModel;
use dynaplan::sipp::{DijkstraH, LazySipp, Sipp};

const PROBLEMS: usize = 16;
const ENVS: &[&str] = &["2arms", "kuka7"];

mod common;

/// The benchmark problems of `env` with their worlds in `model`.
fn problems(env: &str, model: TimeModel) -> Vec<Problem> {
    common::problems(env, PROBLEMS)
        .iter()
        .map(|(spec, p)| common::with_checker(p, Arc::new(common::world_in(spec, model))))
        .collect()
}

/// Lazy SIPP through a fresh [`dynaplan::core::CheckCache`] on every plan.
struct LazySippCached;

impl Planner for LazySippCached {
    fn name(&self) -> &str {
        "lazy-sipp-cached"
    }
    fn plan(&self, problem: &Problem) -> PlannerOutput {
        match through_one_cache(problem) {
            Ok(cached) => LazySipp.plan(&cached),
            Err(out) => out,
        }
    }
}

fn planners() -> Vec<Box<dyn Planner>> {
    vec![
        Box::new(Sipp),
        Box::new(LazySipp),
        Box::new(LazySippCached),
        Box::new(DijkstraH::new()),
    ]
}

fn cycle<'a>(problems: &'a [Problem], next: &Cell<usize>) -> &'a Problem {
    let i = next.get();
    next.set((i + 1) % problems.len());
    &problems[i]
}

fn checks(c: &mut Criterion<check_count::CollisionChecks>) {
    for env in ENVS {
        let set = problems(env, TimeModel::Discrete);
        let mut group = c.benchmark_group(format!("checks/{env}"));
        for p in planners() {
            let next = Cell::new(0);
            group.bench_function(p.name(), |b| {
                b.iter(|| {
                    let out = run_planner(p.as_ref(), cycle(&set, &next));
                    check_count::record(out.stats.collision_checks);
                })
            });
        }
        group.finish();
    }
}

fn wall(c: &mut Criterion) {
    for env in ENVS {
        for model in [TimeModel::Discrete, TimeModel::Continuous] {
            let set = problems(env, model);
            let mut group = c.benchmark_group(format!("wall/{env}/{}", model.name()));
            for p in planners() {
                let next = Cell::new(0);
                group.bench_function(p.name(), |b| {
                    b.iter(|| run_planner(p.as_ref(), cycle(&set, &next)))
                });
            }
            group.finish();
        }
    }
}

criterion_group! {
    name = by_checks;
    config = Criterion::default().with_measurement(check_count::CollisionChecks).sample_size(16);
    targets = checks
}
criterion_group! {
    name = by_wall;
    config = Criterion::default().sample_size(20);
    targets = wall
}
criterion_main!(by_checks, by_wall);
