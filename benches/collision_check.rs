//! One configuration-time collision check (`World::is_free`) on `2arms` and on `kuka7` with four
//! cuboids, for the primitive (capsule) and the convex-hull mesh collision models, next to the
//! same query answered by parry3d alone.
//!
//! Run: `cargo bench --bench collision_check` (single-threaded; medians in docs/benchmarks.md).

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::robot::fixtures::fixture;
use dynaplan::robot::spec::straight_line;
use dynaplan::robot::{
    Arm, ArmLibrary, Cuboid, Environment, ObstacleArm, UrdfOptions, World, WorldBuilder, load_arm,
};
use nalgebra::Isometry3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn random_q(arm: &Arm, rng: &mut StdRng) -> Vec<f64> {
    arm.chain()
        .dofs()
        .iter()
        .map(|d| rng.random_range(d.lower..=d.upper))
        .collect()
}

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
        .map(|i| env.sample_obstacle_base(i, &mut rng).unwrap())
        .collect();
    let p = env.preset();
    let trajectories = env
        .obstacle_arms()
        .iter()
        .map(|a| trajectory(a, p.trajectory_length, p.horizon, &mut rng))
        .collect();
    let cuboids = (0..cuboids).map(|_| env.sample_cuboid(&mut rng)).collect();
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
            &UrdfOptions::default(),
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

    let kuka = Environment::load("kuka7", &lib).unwrap();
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

criterion_group!(benches, collision_checks);
criterion_main!(benches);
