//! The check cache answers exactly as the world does and counts only what it had to ask; a
//! fallback from an incomplete planner to lazy SIPP is complete and optimal where the first
//! planner fails, and pays only for the checks the first did not make.

use std::sync::Arc;

use dynaplan_core::{CheckCache, Fallback, Planner, Problem, run_planner, validate_plan};
use dynaplan_sipp::{DijkstraH, LazySipp, Sipp};
use dynaplan_testkit::{any_problem, generator};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn cached(p: &Problem) -> (Problem, Arc<CheckCache>) {
    let fresh = p.fork();
    let cache = Arc::new(CheckCache::new(fresh.checker_arc().clone()));
    (fresh.with_checker(cache.clone()).unwrap(), cache)
}

#[test]
fn a_cache_answers_as_the_world_does_and_counts_only_new_checks() {
    let g = generator("2arms", 60, 8);
    let p = any_problem(&g, 3).problem;
    let world = p.fork();
    let (through, cache) = cached(&p);
    let (r, w, c) = (p.roadmap(), world.checker(), through.checker());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let horizon = p.horizon();
    let mut queries = Vec::new();
    for _ in 0..400 {
        let a = rng.random_range(0..r.len() as u32);
        let edges = r.neighbors(a);
        let b = edges[rng.random_range(0..edges.len())].to;
        let t = rng.random_range(0..horizon + 3);
        queries.push((rng.random_range(0..4u8), a, b, t));
    }
    // twice: the second pass is answered from memory
    for pass in 0..2 {
        let before = c.counts();
        for &(kind, a, b, t) in &queries {
            let (qa, qb) = (r.vertex(a), r.vertex(b));
            match kind {
                0 => assert_eq!(c.is_free(qa, t).unwrap(), w.is_free(qa, t).unwrap()),
                1 => assert_eq!(
                    c.check_motion(qa, qb, t).unwrap(),
                    w.check_motion(qa, qb, t).unwrap()
                ),
                2 => {
                    // interior answers agree on whether the interior is free, and where not
                    let (x, y) = (
                        c.check_motion_interior(qa, qb, t).unwrap(),
                        w.check_motion_interior(qa, qb, t).unwrap(),
                    );
                    assert_eq!(x, y, "interior {a}->{b} at {t}");
                }
                _ => assert_eq!(
                    c.check_wait(qa, t, t + 2).unwrap(),
                    w.check_wait(qa, t, t + 2).unwrap()
                ),
            }
        }
        let spent = c.counts().since(&before);
        if pass == 1 {
            assert_eq!(spent.collision_checks, 0, "the second pass is free");
            assert_eq!(spent.edge_checks, 0);
        }
    }
    assert!(cache.known_poses() > 0);
    // the cache made fewer checks than the world did for the same two passes
    assert!(c.counts().collision_checks < w.counts().collision_checks);
    // bad input is still refused
    assert!(c.is_free(&[f64::NAN, 0.0], 0).is_err());
}

#[test]
fn lazy_sipp_through_a_warm_cache_checks_nothing_new() {
    let g = generator("2arms", 60, 8);
    let p = any_problem(&g, 5).problem;
    let (through, _) = cached(&p);
    let first = LazySipp.plan(&through);
    let after_first = through.checker().counts();
    let second = LazySipp.plan(&through);
    assert_eq!(first.result, second.result);
    assert_eq!(through.checker().counts(), after_first);
}

#[test]
fn dijkstra_h_then_lazy_sipp_is_complete_optimal_on_failures_and_never_pays_twice() {
    let g = generator("2arms", 80, 8);
    let hybrid = Fallback::new(
        "dijkstra-h+lazy-sipp",
        Box::new(DijkstraH::new()),
        Box::new(LazySipp),
    );
    assert_eq!(hybrid.name(), "dijkstra-h+lazy-sipp");
    let mut fell_back = 0;
    for seed in 0..40 {
        let p = any_problem(&g, seed).problem;
        let sipp = run_planner(&Sipp, &p);
        let first = run_planner(&DijkstraH::new(), &p);
        let lazy = run_planner(&LazySipp, &p);
        let out = run_planner(&hybrid, &p);
        assert_eq!(
            out.result.is_ok(),
            sipp.result.is_ok(),
            "complete (seed {seed})"
        );
        if let Ok(plan) = &out.result {
            validate_plan(&p, plan).unwrap();
        }
        if first.result.is_err() {
            fell_back += 1;
            assert_eq!(
                out.arrival_time(),
                sipp.arrival_time(),
                "optimal (seed {seed})"
            );
            // the fallback reuses the first planner's answers
            assert!(
                out.stats.collision_checks
                    <= first.stats.collision_checks + lazy.stats.collision_checks,
                "seed {seed}: {} > {} + {}",
                out.stats.collision_checks,
                first.stats.collision_checks,
                lazy.stats.collision_checks
            );
        } else {
            assert_eq!(out.result, first.result);
            assert_eq!(out.stats.collision_checks, first.stats.collision_checks);
        }
    }
    assert!(fell_back > 0, "some problems need the fallback");
}

/// A cache that goes on from an earlier one ([`CheckCache::continuing`]) in a world one step
/// later (the same prediction, delayed: an arm predicted to resume one step later) answers
/// the shifted queries as that world does without asking it, and asks it what lies before.
#[test]
fn a_continuing_cache_answers_a_world_one_step_later_from_the_earlier_memory() {
    let g = generator("2arms", 60, 8);
    let instance = any_problem(&g, 3);
    let (p, before) = (&instance.problem, instance.world.clone());
    let delayed: Vec<Vec<Vec<f64>>> = before
        .obstacles()
        .iter()
        .map(|o| {
            let mut t = o.trajectory.clone();
            t.insert(0, t[0].clone());
            t
        })
        .collect();
    let later = Arc::new(before.with_obstacle_trajectories(&delayed).unwrap());
    let from = 6;
    assert!(later.agrees_with(from + 1, &before, from), "the premise");
    let earlier = CheckCache::new(Arc::new(before.fork()));
    let r = p.roadmap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut queries = Vec::new();
    for _ in 0..300 {
        let a = rng.random_range(0..r.len() as u32);
        let edges = r.neighbors(a);
        let b = edges[rng.random_range(0..edges.len())].to;
        queries.push((
            rng.random_range(0..4u8),
            a,
            b,
            rng.random_range(from..p.horizon() + 3),
        ));
    }
    let ask = |c: &dyn dynaplan_core::CollisionChecker, kind: u8, a: u32, b: u32, t: usize| {
        let (qa, qb) = (r.vertex(a), r.vertex(b));
        match kind {
            0 => format!("{:?}", c.is_free(qa, t).unwrap()),
            1 => format!("{:?}", c.check_motion(qa, qb, t).unwrap()),
            2 => format!("{:?}", c.check_motion_interior(qa, qb, t).unwrap()),
            _ => format!("{:?}", c.check_wait(qa, t, t + 2).unwrap()),
        }
    };
    for &(kind, a, b, t) in &queries {
        ask(&earlier, kind, a, b, t);
    }
    let inner = Arc::new(later.fork());
    let going_on = CheckCache::continuing(inner.clone(), &earlier, 1, from + 1);
    let reference = later.fork();
    for &(kind, a, b, t) in &queries {
        assert_eq!(
            ask(&going_on, kind, a, b, t + 1),
            ask(&reference, kind, a, b, t + 1),
            "query {kind} {a}->{b} at {}",
            t + 1
        );
    }
    assert_eq!(inner.counts().collision_checks, 0, "all known, shifted");
    assert_eq!(inner.counts().edge_checks, 0);
    // before the step it goes on from, the world is asked
    dynaplan_core::CollisionChecker::is_free(&going_on, r.vertex(0), from).unwrap();
    assert_eq!(inner.counts().collision_checks, 1);
}
