//! What space-time shortcuts cost (issue 35): `dynaplan::sipp::shorten` alone, with its
//! default settings, on SIPP's plans of 40 problems of the shipped 2arms and kuka7 presets (the
//! iiwa's convex hulls), in both time models. SIPP plans each problem once before the
//! measurement, the goal window known to both (as `sipp+shortcut` computes it once for the two);
//! each iteration shortens the next problem's plan on a fresh fork of its counters, so the time
//! per iteration is what the shortcut adds to SIPP per problem. The mean arrival against
//! SIPP's optimum of those plans is printed once per set.
//!
//! `cargo bench --bench shortcut`

use std::cell::Cell;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::core::{GoalTest, Plan, Planner, Problem, goal_window};
use dynaplan::robot::TimeModel;
use dynaplan::sipp::{ShortcutConfig, Sipp, shorten};

mod common;

const PROBLEMS: usize = 40;

/// The problems of `preset` in `model` with SIPP's plans, each problem with its goal window
/// known (as `Shortcut` shares it between the planner it wraps and its rounds).
fn planned(preset: &str, model: TimeModel) -> Vec<(Problem, Plan)> {
    common::problems_of(preset, PROBLEMS)
        .iter()
        .map(|(spec, p)| common::with_checker(p, Arc::new(common::world_in(spec, model))))
        .filter_map(|p| {
            let window = goal_window(&p).ok()?;
            let p = match p.goal_test() {
                GoalTest::HoldUntilRest => p.with_goal_hold(window.earliest),
                GoalTest::Arrival => p,
            };
            let plan = Sipp.plan(&p).result.ok()?;
            Some((p, plan))
        })
        .collect()
}

fn cost(c: &mut Criterion) {
    let config = ShortcutConfig::default();
    for preset in ["2arms", "kuka7"] {
        for model in [TimeModel::Discrete, TimeModel::Continuous] {
            let set = planned(preset, model);
            let ratio = set
                .iter()
                .map(|(p, plan)| {
                    let short = shorten(&p.fork(), plan.clone(), &config).expect("shortened");
                    short.plan.arrival_time().unwrap() as f64 / plan.arrival_time().unwrap() as f64
                })
                .sum::<f64>()
                / set.len() as f64;
            eprintln!(
                "{preset} {}: {} plans, arrival after the shortcut / SIPP's {ratio:.4}",
                model.name(),
                set.len()
            );
            let next = Cell::new(0);
            c.bench_function(&format!("shortcut/{preset}/{}", model.name()), |b| {
                b.iter(|| {
                    let i = next.get();
                    next.set((i + 1) % set.len());
                    let (p, plan) = &set[i];
                    shorten(&p.fork(), plan.clone(), &config).expect("shortened")
                })
            });
        }
    }
}

criterion_group! {
    name = shortcut;
    config = Criterion::default().sample_size(20);
    targets = cost
}
criterion_main!(shortcut);
