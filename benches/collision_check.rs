//! One configuration-time collision check (`World::is_free`) on `2arms` and on `kuka7` with four
//! cuboids, for the primitive (capsule) and the convex-hull mesh collision models, next to the
//! same query answered by parry3d alone.
//!
//! The `step_interval` group replays the queries SIPP makes in the continuous time model on 16
//! problems of each environment: every certified step interval (`World::is_free_between`) next to
//! every configuration-time check (`World::is_free`) of the same plans, in the order SIPP asked
//! them: one iteration replays all of them, so the time per iteration over the query count
//! (criterion's throughput) is the average over SIPP's queries.
//!
//! Run: `cargo bench --bench collision_check` (single-threaded; medians in docs/benchmarks.md).

#[path = "support/recorded_queries.rs"]
mod recorded_queries;

mod common;

use std::hint::black_box;
use std::sync::{Arc, Mutex};

use common::random_q;
use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use dynaplan::core::run_planner;
use dynaplan::robot::cspace::straight_line;
use dynaplan::robot::{
    Arm, Cuboid, ObstacleArm, TimeModel, UrdfOptions, World, WorldBuilder, load_arm,
};
use dynaplan::scenario::{ArmLibrary, Environment, fixtures::fixture};
use dynaplan::sipp::Sipp;
use nalgebra::Isometry3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use recorded_queries::{Queries, Recorder};

/// A straight joint-space trajectory of `length` rad from a random pose, clipped to the limits.
fn trajectory(arm: &Arm, length: f64, steps: usize, rng: &mut StdRng) -> Vec<Vec<f64>> {
    let from = random_q(arm, rng);
    let dir: Vec<f64> = (0..arm.dof())
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let norm = dir.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
    let to: Vec<f64> = from
        .iter()
        .zip(&dir)
        .zip(arm.chain().dofs())
        .map(|((a, d), dof)| (a + d / norm * length).clamp(dof.lower, dof.upper))
        .collect();
    straight_line(&from, &to, steps)
}

struct Setup {
    bases: Vec<Isometry3<f64>>,
    trajectories: Vec<Vec<Vec<f64>>>,
    cuboids: Vec<Cuboid>,
}

fn setup(env: &Environment, cuboids: usize, seed: u64) -> Setup {
    let mut rng = StdRng::seed_from_u64(seed);
    let bases = (0..env.obstacle_arms().len())
        .map(|i| dynaplan::scenario::env_sampling::obstacle_base(env, i, &mut rng).unwrap())
        .collect();
    let p = env.preset();
    let trajectories = env
        .obstacle_arms()
        .iter()
        .map(|a| trajectory(a, p.trajectory_length, p.horizon, &mut rng))
        .collect();
    let cuboids = (0..cuboids)
        .map(|_| dynaplan::scenario::env_sampling::cuboid(env, &mut rng))
        .collect();
    Setup {
        bases,
        trajectories,
        cuboids,
    }
}

fn mesh_world(s: &Setup) -> World {
    let mesh: Arc<Arm> = Arc::new(
        load_arm(
            fixture("robots/iiwa_description/urdf/iiwa7_mesh.urdf"),
            // as the presets load the iiwa: their trajectories leave the URDF's limits
            &UrdfOptions {
                ignore_limits: true,
                ..UrdfOptions::default()
            },
        )
        .unwrap(),
    );
    let mut b = WorldBuilder::new(Arc::clone(&mesh));
    for (base, traj) in s.bases.iter().zip(&s.trajectories) {
        b = b.obstacle(ObstacleArm {
            arm: Arc::clone(&mesh),
            base: *base,
            trajectory: traj.clone(),
        });
    }
    for c in &s.cuboids {
        b = b.cuboid(c.clone());
    }
    b.build().unwrap()
}

/// Benchmarks over `worlds` (problems drawn from one environment): 1024 queries spread evenly
/// over the worlds, each a random configuration within the limits at a random step.
fn bench_worlds(c: &mut Criterion, name: &str, worlds: &[World]) {
    let mut rng = StdRng::seed_from_u64(99);
    let queries: Vec<(&World, Vec<f64>, usize)> = (0..1024)
        .map(|i| {
            let w = &worlds[i % worlds.len()];
            (w, random_q(w.ego(), &mut rng), rng.random_range(0..40))
        })
        .collect();
    let colliding = queries
        .iter()
        .filter(|(w, q, t)| !w.is_free(q, *t).unwrap())
        .count();
    eprintln!(
        "{name}: {colliding} of {} benchmark queries collide",
        queries.len()
    );
    let mut group = c.benchmark_group("config_time_check");
    let mut i = 0usize;
    group.bench_function(name, |b| {
        b.iter(|| {
            let (world, q, t) = &queries[i & 1023];
            i += 1;
            black_box(world.is_free(black_box(q), *t).unwrap())
        })
    });
    let mut i = 0usize;
    group.bench_function(format!("{name}/parry_only"), |b| {
        b.iter(|| {
            let (world, q, t) = &queries[i & 1023];
            i += 1;
            black_box(world.is_free_reference(black_box(q), *t).unwrap())
        })
    });
    group.finish();
}

/// Number of worlds (problems) each benchmark spreads its queries over.
const WORLDS: u64 = 16;

fn collision_checks(c: &mut Criterion) {
    let lib = ArmLibrary::new();
    let two = Environment::load("2arms", &lib).unwrap();
    let worlds: Vec<World> = (0..WORLDS)
        .map(|seed| {
            let s = setup(&two, 0, seed);
            two.world(&s.bases, &s.trajectories, &s.cuboids).unwrap()
        })
        .collect();
    bench_worlds(c, "2arms", &worlds);

    // the capsule variant: the preset the figures of docs/benchmarks.md were measured on
    let kuka = Environment::load("kuka7-capsules", &lib).unwrap();
    let setups: Vec<Setup> = (0..WORLDS)
        .map(|seed| setup(&kuka, 4, 1000 + seed))
        .collect();
    let worlds: Vec<World> = setups
        .iter()
        .map(|s| kuka.world(&s.bases, &s.trajectories, &s.cuboids).unwrap())
        .collect();
    bench_worlds(c, "kuka7_capsules_4cuboids", &worlds);
    let worlds: Vec<World> = setups.iter().map(mesh_world).collect();
    bench_worlds(c, "kuka7_convex_hulls_4cuboids", &worlds);
}

/// SIPP's queries on 16 problems of `env` in the continuous model, with the worlds they were
/// made in (`(world index, query)`).
struct Recorded {
    worlds: Vec<World>,
    points: Vec<(usize, Vec<f64>, usize)>,
    intervals: Vec<(usize, Vec<f64>, Vec<f64>, usize)>,
}

fn record_sipp(env: &str) -> Recorded {
    let mut out = Recorded {
        worlds: Vec::new(),
        points: Vec::new(),
        intervals: Vec::new(),
    };
    for (w, (spec, problem)) in common::problems(env, WORLDS as usize).iter().enumerate() {
        let world = common::world_in(spec, TimeModel::Continuous);
        let queries = Arc::new(Mutex::new(Queries::default()));
        let recorder = Arc::new(Recorder::new(world.fork(), Arc::clone(&queries)));
        let plan = run_planner(&Sipp, &common::with_checker(problem, recorder));
        assert!(plan.result.is_ok(), "SIPP solves the accepted problems");
        let q = std::mem::take(&mut *queries.lock().unwrap());
        out.points
            .extend(q.points.into_iter().map(|(c, t)| (w, c, t)));
        out.intervals
            .extend(q.intervals.into_iter().map(|(a, b, t)| (w, a, b, t)));
        out.worlds.push(world);
    }
    out
}

/// Is the interval free at `n` evenly spaced times strictly inside it (sampled, not certified)?
fn sampled_free(world: &World, a: &[f64], b: &[f64], t: usize, n: usize) -> bool {
    let mut q = vec![0.0; a.len()];
    (1..n).all(|i| {
        dynaplan::core::cspace::interpolate_into(a, b, i, n, &mut q);
        world
            .is_free_at_time(&q, t as f64 + i as f64 / n as f64)
            .unwrap()
    })
}

fn step_intervals(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_interval");
    // one iteration replays ~700,000 queries (≈ 0.2–0.8 s): few, flat samples
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .measurement_time(std::time::Duration::from_secs(20));
    for env in ["2arms", "kuka7"] {
        let r = record_sipp(env);
        let free = r
            .intervals
            .iter()
            .filter(|(w, a, b, t)| r.worlds[*w].is_free_between(a, b, *t).unwrap())
            .count();
        let queries = r
            .worlds
            .iter()
            .map(|w| w.counts().distance_queries)
            .sum::<u64>();
        // what the tolerance costs: rejected intervals with no collision at 1000 sub-steps
        let rejected_free = r
            .intervals
            .iter()
            .filter(|(w, a, b, t)| {
                let world = &r.worlds[*w];
                !world.is_free_between(a, b, *t).unwrap() && sampled_free(world, a, b, *t, 1000)
            })
            .count();
        eprintln!(
            "{env}: SIPP made {} configuration-time checks and {} interval checks ({free} \
             certified free, {:.2} distance queries each; {rejected_free} of the {} rejected \
             are free at 1000 sub-steps)",
            r.points.len(),
            r.intervals.len(),
            queries as f64 / r.intervals.len().max(1) as f64,
            r.intervals.len() - free,
        );
        group.throughput(Throughput::Elements(r.points.len() as u64));
        group.bench_function(format!("{env}/discrete_check"), |b| {
            b.iter(|| {
                for (w, q, t) in &r.points {
                    black_box(r.worlds[*w].is_free(black_box(q), *t).unwrap());
                }
            })
        });
        group.throughput(Throughput::Elements(r.intervals.len() as u64));
        group.bench_function(format!("{env}/certified_interval"), |b| {
            b.iter(|| {
                for (w, a, b_, t) in &r.intervals {
                    black_box(r.worlds[*w].is_free_between(black_box(a), b_, *t).unwrap());
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, collision_checks, step_intervals);
criterion_main!(benches);
