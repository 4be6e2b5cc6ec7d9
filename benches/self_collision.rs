//! The cost of self-collision on the Franka Panda (the whole tree, both fingers): one
//! configuration-time check (`World::is_free`) among a second Panda on a joint trajectory and a
//! cuboid, without self-collision, with the shipped SRDF allow list
//! (`fixtures/robots/franka_panda/panda.srdf`, written by `dynaplan robot allowed-collisions`),
//! and with only adjacent and default pairs allowed (`WorldBuilder::self_collision(true)`).
//!
//! One iteration answers the same 1,000 seeded queries (random configurations within the
//! limits at random steps); criterion's throughput is per query.
//!
//! A second group, `panda_motion`, validates short motions in the same worlds; its throughput
//! is per pose checked.
//!
//! Run: `cargo bench --bench self_collision` (medians and the ratio in docs/benchmarks.md).

mod common;

use std::hint::black_box;
use std::sync::Arc;

use common::random_q;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dynaplan::robot::cspace::straight_line;
use dynaplan::robot::{
    AllowedCollisions, Cuboid, ObstacleArm, TimeModel, UrdfOptions, World, WorldBuilder, load_arm,
};
use dynaplan::scenario::fixtures::fixture;
use nalgebra::{Isometry3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// A query: a configuration at a step.
type Query = (Vec<f64>, usize);

/// The three worlds by name (in time model `model`), and the queries.
fn worlds(model: TimeModel) -> (Vec<(&'static str, World)>, Vec<Query>) {
    let urdf = fixture("robots/franka_panda/panda.urdf");
    let arm = Arc::new(load_arm(&urdf, &UrdfOptions::default()).unwrap());
    let mut rng = StdRng::seed_from_u64(16);
    let (a, b) = (random_q(&arm, &mut rng), random_q(&arm, &mut rng));
    let base = || {
        WorldBuilder::new(arm.clone())
            .obstacle(ObstacleArm {
                arm: arm.clone(),
                base: Isometry3::new(
                    Vector3::new(0.9, 0.0, 0.0),
                    Vector3::z() * std::f64::consts::PI,
                ),
                trajectory: straight_line(&a, &b, 40),
            })
            .cuboid(Cuboid::axis_aligned([0.45, 0.4, 0.3], [0.1, 0.1, 0.3]))
            .horizon(40)
            .time_model(model)
    };
    let srdf = AllowedCollisions::load_srdf(fixture("robots/franka_panda/panda.srdf")).unwrap();
    let worlds = vec![
        ("off", base().build().unwrap()),
        ("srdf", base().allowed_collisions(srdf).build().unwrap()),
        (
            "adjacent_default",
            base().self_collision(true).build().unwrap(),
        ),
    ];
    let queries = (0..1000)
        .map(|_| (random_q(&arm, &mut rng), rng.random_range(0..40)))
        .collect();
    (worlds, queries)
}

fn self_collision(c: &mut Criterion) {
    let (worlds, queries) = worlds(TimeModel::default());
    let mut group = c.benchmark_group("panda_is_free");
    group.throughput(Throughput::Elements(queries.len() as u64));
    for (name, world) in &worlds {
        let free = queries
            .iter()
            .filter(|(q, t)| world.is_free(q, *t).unwrap())
            .count();
        eprintln!("{name}: {free} of {} queries free", queries.len());
        group.bench_function(*name, |b| {
            b.iter(|| {
                let mut free = 0;
                for (q, t) in &queries {
                    free += world.is_free(black_box(q), *t).unwrap() as usize;
                }
                free
            })
        });
    }
    group.finish();
}

/// Short motions as a roadmap's edges are (each joint within 0.25 rad, about ten poses at the
/// default speed), from random configurations at random steps, in the discrete time model: the
/// configuration check per pose inside a motion validation, where consecutive poses share
/// their separating axes. Throughput: the collision checks one pass counts.
fn motion_validation(c: &mut Criterion) {
    let (worlds, _) = worlds(TimeModel::Discrete);
    let mut rng = StdRng::seed_from_u64(34);
    let arm = worlds[0].1.ego().clone();
    let motions: Vec<(Vec<f64>, Vec<f64>, usize)> = (0..300)
        .map(|_| {
            let a = random_q(&arm, &mut rng);
            let b: Vec<f64> = a
                .iter()
                .zip(arm.chain().dofs())
                .map(|(x, d)| (x + rng.random_range(-0.25..0.25)).clamp(d.lower, d.upper))
                .collect();
            (a, b, rng.random_range(0..30))
        })
        .collect();
    let mut group = c.benchmark_group("panda_motion");
    for (name, world) in &worlds {
        let before = world.counts().collision_checks;
        let free = motions
            .iter()
            .filter(|(a, b, t)| world.check_motion(a, b, *t).unwrap().is_free())
            .count();
        let checks = world.counts().collision_checks - before;
        eprintln!(
            "{name}: {free} of {} motions free, {checks} poses checked",
            motions.len()
        );
        group.throughput(Throughput::Elements(checks));
        group.bench_function(*name, |b| {
            b.iter(|| {
                let mut free = 0;
                for (a, q, t) in &motions {
                    free += world.check_motion(black_box(a), q, *t).unwrap().is_free() as usize;
                }
                free
            })
        });
    }
    group.finish();
}

criterion_group!(benches, self_collision, motion_validation);
criterion_main!(benches);
