//! The batched check (`World::free_steps`: one configuration at a run of steps, the ego placed
//! once) and the batched wait (`World::free_waiting`: the continuous certificate of a waiting
//! ego over many intervals) against the scalar paths (`World::is_free`, `World::is_free_between`)
//! on random configurations of
//! every kind of world: the paper's presets (capsules and hulls, cuboids, contact distance and
//! static pairs left untested), a Panda with SRDF self-collision among a second Panda and
//! cuboids, per-obstacle margins and allowed contacts, and a clearance for every obstacle.

use dynaplan_robot::{TimeModel, World};
use dynaplan_scenario::{ArmLibrary, SceneFile, fixtures::fixture};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

mod common;
use common::{preset_world, random_configuration};

fn scene_world(path: &str, clearance: Option<f64>) -> World {
    let mut scene = SceneFile::load(&fixture(path)).unwrap();
    if let Some(c) = clearance {
        scene.world.clearance = c;
    }
    scene.world.build(&ArmLibrary::new()).unwrap()
}

/// A configuration within `reach` radians of `a` on every joint, inside the limits: the other
/// end of a short motion, as a roadmap edge is.
fn nearby(world: &World, a: &[f64], reach: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let chain = world.ego().chain();
    let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
    a.iter()
        .zip(lo.iter().zip(&hi))
        .map(|(x, (l, h))| (x + rng.random_range(-reach..reach)).clamp(*l, *h))
        .collect()
}

/// Asserts that the check in one call (`batched`) counted the poses, intervals and distance
/// queries the same checks one by one (`scalar`) did.
fn assert_same_counts(name: &str, batched: &World, scalar: &World) {
    let (c, s) = (batched.counts(), scalar.counts());
    assert_eq!(
        (c.collision_checks, c.interval_checks, c.distance_queries),
        (s.collision_checks, s.interval_checks, s.distance_queries),
        "{name}: counts"
    );
}

/// Random configurations inside the limits, each at a random run of steps, both ways: the
/// steps free and occupied, and the waits found blocked between steps.
fn agree(name: &str, world: &World, seed: u64) -> (usize, usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let horizon = world.horizon();
    let (mut free, mut hit) = (0, 0);
    let mut blocked = 0;
    let mut out = Vec::new();
    for _ in 0..60 {
        let q = random_configuration(world, &mut rng);
        let a = rng.random_range(0..horizon + 3);
        let b = rng.random_range(a..horizon + 5);
        let (batched, scalar) = (world.fork(), world.fork());
        batched.free_steps(&q, a..b, &mut out).unwrap();
        let one_by_one: Vec<bool> = (a..b).map(|t| scalar.is_free(&q, t).unwrap()).collect();
        assert_eq!(out, one_by_one, "{name}: q = {q:?}, steps {a}..{b}");
        assert_eq!(batched.counts(), scalar.counts(), "{name}: counts");
        free += out.iter().filter(|f| **f).count();
        hit += out.iter().filter(|f| !**f).count();
        // waiting at q between the steps of a few of them (the continuous certificate)
        let waits: Vec<usize> = (a..b).filter(|_| rng.random::<f64>() < 0.5).collect();
        batched.free_waiting(&q, &waits, &mut out).unwrap();
        let one_by_one: Vec<bool> = waits
            .iter()
            .map(|&t| scalar.is_free_between(&q, &q, t).unwrap())
            .collect();
        assert_eq!(out, one_by_one, "{name}: waiting at {q:?} over {waits:?}");
        assert_eq!(
            batched.counts(),
            scalar.counts(),
            "{name}: counts of the waits"
        );
        blocked += out.iter().filter(|f| !**f).count();
    }
    (free, hit, blocked)
}

#[test]
fn batched_steps_answer_and_count_as_the_scalar_check_in_every_kind_of_world() {
    let mut worlds: Vec<(String, World)> = Vec::new();
    for env in ["2arms", "3arms", "kuka7", "kuka3arms"] {
        for seed in 0..2 {
            worlds.push((format!("{env} {seed}"), preset_world(env, seed)));
        }
    }
    for (path, clearance) in [
        ("scenes/panda_workcell.toml", None),
        ("scenes/panda_workcell.toml", Some(0.05)),
        ("scenes/2arms_crossing.toml", Some(0.1)),
        ("scenes/kuka7_cuboids.toml", None),
        ("scenes/safety/obstacle_margin.toml", None),
        ("scenes/safety/flush_mounted.toml", None),
    ] {
        worlds.push((
            format!("{path} {clearance:?}"),
            scene_world(path, clearance),
        ));
    }
    let (mut free, mut hit, mut blocked) = (0, 0, 0);
    for (i, (name, world)) in worlds.iter().enumerate() {
        assert_eq!(world.time_model(), TimeModel::Continuous, "{name}");
        let (f, h, b) = agree(name, world, 17 + i as u64);
        free += f;
        hit += h;
        blocked += b;
    }
    // both answers occur often enough for the comparison to mean something
    assert!(free > 1000 && hit > 1000, "free {free}, hit {hit}");
    assert!(blocked > 20, "only {blocked} waits blocked between steps");
}

/// A motion check (its poses placed once each, their pairs' separating axes and the step
/// intervals' end bounds carried from one to the next) answers and counts as the motion checked
/// one query at a time: `is_free_between` for each interval, then `is_free` for each pose, in
/// time order, stopping at the first that fails.
#[test]
fn a_motion_answers_and_counts_as_its_intervals_and_poses_one_by_one() {
    let mut worlds: Vec<(String, World)> = Vec::new();
    for env in ["2arms", "kuka7", "kuka3arms"] {
        worlds.push((env.to_string(), preset_world(env, 3)));
    }
    worlds.push((
        "panda workcell".into(),
        scene_world("scenes/panda_workcell.toml", None),
    ));
    let (mut free, mut in_interval, mut at_pose) = (0, 0, 0);
    for (i, (name, world)) in worlds.iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(40 + i as u64);
        for _ in 0..40 {
            let a = random_configuration(world, &mut rng);
            let b = nearby(world, &a, 0.3, &mut rng);
            let t0 = rng.random_range(0..world.horizon());
            let (batched, scalar) = (world.fork(), world.fork());
            let m = batched.check_motion(&a, &b, t0).unwrap();
            // the same motion, query by query
            let steps = m.steps;
            let mut expected = (None, false);
            let mut prev = a.clone();
            for k in 0..=steps {
                let q: Vec<f64> = a
                    .iter()
                    .zip(&b)
                    .map(|(x, y)| x + (y - x) * k as f64 / steps.max(1) as f64)
                    .collect();
                if k > 0 && !scalar.is_free_between(&prev, &q, t0 + k - 1).unwrap() {
                    expected = (Some(k), true);
                    break;
                }
                if !scalar.is_free(&q, t0 + k).unwrap() {
                    expected = (Some(k), false);
                    break;
                }
                prev = q;
            }
            assert_eq!(
                (m.collision, m.in_interval),
                expected,
                "{name}: {a:?} → {b:?} at {t0}"
            );
            assert_same_counts(name, &batched, &scalar);
            match expected {
                (None, _) => free += 1,
                (Some(_), true) => in_interval += 1,
                (Some(_), false) => at_pose += 1,
            }
        }
    }
    assert!(
        free > 10 && in_interval > 3 && at_pose > 10,
        "free {free}, stopped between steps {in_interval}, at a pose {at_pose}"
    );
}

/// A path of one configuration a step (a replanner's schedule: motions and waits) checked in
/// one call (`World::first_blocked_step`, the ego placed once a step and the end bounds shared)
/// answers and counts as `is_free_between` then `is_free` at each step in turn, stopping at
/// the first that fails.
#[test]
fn a_path_answers_and_counts_as_its_steps_one_by_one() {
    let mut worlds: Vec<(String, World)> = Vec::new();
    for env in ["2arms", "kuka7"] {
        worlds.push((env.to_string(), preset_world(env, 5)));
    }
    worlds.push((
        "panda workcell".into(),
        scene_world("scenes/panda_workcell.toml", None),
    ));
    let (mut free, mut blocked) = (0, 0);
    for (i, (name, world)) in worlds.iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(70 + i as u64);
        for _ in 0..30 {
            // a few short motions and waits, a configuration a step
            let mut path = vec![random_configuration(world, &mut rng)];
            for _ in 0..rng.random_range(1..5) {
                let a = path.last().unwrap().clone();
                let b = nearby(world, &a, 0.2, &mut rng);
                let steps = rng.random_range(1..6);
                for k in 1..=steps {
                    let f = k as f64 / steps as f64;
                    path.push(a.iter().zip(&b).map(|(x, y)| x + f * (y - x)).collect());
                }
                for _ in 0..rng.random_range(0..3) {
                    path.push(b.clone());
                }
            }
            let t0 = rng.random_range(0..world.horizon() + 2);
            let (batched, scalar) = (world.fork(), world.fork());
            let refs: Vec<&[f64]> = path.iter().map(|q| q.as_slice()).collect();
            let found = batched.first_blocked_step(&refs, t0).unwrap();
            let expected = path.windows(2).enumerate().position(|(k, p)| {
                !(scalar.is_free_between(&p[0], &p[1], t0 + k).unwrap()
                    && scalar.is_free(&p[1], t0 + k + 1).unwrap())
            });
            assert_eq!(
                found,
                expected,
                "{name}: a path of {} steps at {t0}",
                path.len()
            );
            assert_same_counts(name, &batched, &scalar);
            match found {
                None => free += 1,
                Some(_) => blocked += 1,
            }
        }
    }
    assert!(free > 5 && blocked > 5, "free {free}, blocked {blocked}");
}

#[test]
fn a_bad_configuration_is_refused_before_anything_is_counted() {
    let world = scene_world("scenes/panda_workcell.toml", None);
    let mut out = vec![true];
    let short = vec![0.0; world.dof() - 1];
    assert!(world.free_steps(&short, 0..5, &mut out).is_err());
    let mut nan = vec![0.0; world.dof()];
    nan[2] = f64::NAN;
    assert!(world.free_steps(&nan, 0..5, &mut out).is_err());
    assert_eq!(world.counts().collision_checks, 0);
    // a path with a bad configuration anywhere in it
    let fine = vec![0.0; world.dof()];
    assert!(world.first_blocked_step(&[&fine, &fine, &nan], 0).is_err());
    assert!(world.first_blocked_step(&[&fine, &short], 0).is_err());
    assert_eq!(world.counts().collision_checks, 0);
    assert_eq!(world.counts().interval_checks, 0);
    // an empty run counts nothing and answers nothing
    world
        .free_steps(&vec![0.0; world.dof()], 3..3, &mut out)
        .unwrap();
    assert!(out.is_empty());
    assert_eq!(world.counts().collision_checks, 0);
}
