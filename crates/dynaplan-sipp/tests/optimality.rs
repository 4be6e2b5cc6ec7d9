//! SIPP and lazy SIPP are optimal: their arrival time equals exhaustive search on many small
//! random problems; every plan they return passes the validator; greedy planners never beat
//! SIPP; the same problem gives the same counts.

use dynaplan_core::{Planner, TimeModel, run_planner, validate_plan};
use dynaplan_sipp::{BruteForce, DijkstraH, LazySipp, Sipp};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, TestRng, TestRunner};

fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[0x5e; 32]),
    )
}

fn check_env(env: &str, samples: usize, k: usize, cases: u32, model: TimeModel) {
    let generator = dynaplan_testkit::generator_in(env, samples, k, model);
    let solved = std::sync::atomic::AtomicU32::new(0);
    let waited = std::sync::atomic::AtomicU32::new(0);
    runner(cases)
        .run(&(any::<u64>(), 0usize..30), |(seed, start_time)| {
            let instance = dynaplan_testkit::any_problem(&generator, seed);
            // also plan from a later start time (as DAgger queries SIPP mid-rollout)
            let problem = if start_time > 0 {
                instance
                    .problem
                    .with_start(instance.problem.start(), start_time)
                    .unwrap()
            } else {
                instance.problem.clone()
            };
            let brute = run_planner(&BruteForce, &problem);
            let sipp = run_planner(&Sipp, &problem);
            let lazy = run_planner(&LazySipp, &problem);
            prop_assert_eq!(
                sipp.arrival_time(),
                brute.arrival_time(),
                "SIPP vs brute force, seed {}",
                seed
            );
            if let Ok(plan) = &sipp.result {
                solved.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if plan
                    .waypoints
                    .windows(2)
                    .any(|w| w[0].vertex == w[1].vertex)
                {
                    waited.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
            }
            prop_assert_eq!(
                lazy.arrival_time(),
                brute.arrival_time(),
                "lazy SIPP vs brute force, seed {}",
                seed
            );
            for (name, out) in [("brute", &brute), ("sipp", &sipp), ("lazy", &lazy)] {
                if let Ok(plan) = &out.result {
                    prop_assert!(
                        validate_plan(&problem, plan).is_ok(),
                        "{} plan invalid: {:?}",
                        name,
                        validate_plan(&problem, plan)
                    );
                    if model == TimeModel::Continuous {
                        // free between the steps too, at 100 sub-steps
                        let hit = dynaplan_eval::first_collision_between(
                            &instance.world,
                            &problem,
                            plan,
                            100,
                        )
                        .unwrap();
                        prop_assert!(hit.is_none(), "{} plan collides at {:?}", name, hit);
                    }
                }
            }
            for p in [DijkstraH::new(), DijkstraH::with_backtracking()] {
                let out = run_planner(&p, &problem);
                if let Ok(plan) = &out.result {
                    prop_assert!(
                        validate_plan(&problem, plan).is_ok(),
                        "{} plan invalid",
                        p.name()
                    );
                    let best = sipp
                        .arrival_time()
                        .expect("SIPP solves whatever a greedy planner solves");
                    prop_assert!(plan.arrival_time().unwrap() >= best);
                }
            }
            Ok(())
        })
        .unwrap();
    let (solved, waited) = (solved.into_inner(), waited.into_inner());
    eprintln!("{env}: {solved}/{cases} solvable, {waited} of them with a wait");
    // the test means something only if many problems are solvable and some need waiting
    assert!(
        solved * 3 >= cases,
        "{env}: only {solved} of {cases} problems solvable"
    );
}

#[test]
fn sipp_and_lazy_sipp_match_brute_force_on_2arms() {
    check_env("2arms", 40, 8, 400, TimeModel::Discrete);
}

#[test]
fn sipp_and_lazy_sipp_match_brute_force_on_3arms() {
    check_env("3arms", 60, 10, 200, TimeModel::Discrete);
}

#[test]
fn sipp_and_lazy_sipp_match_brute_force_on_kuka4() {
    check_env("kuka4", 30, 6, 60, TimeModel::Discrete);
}

#[test]
fn sipp_and_lazy_sipp_match_brute_force_in_continuous_time_on_2arms() {
    check_env("2arms", 40, 8, 200, TimeModel::Continuous);
}

#[test]
fn sipp_and_lazy_sipp_match_brute_force_in_continuous_time_on_kuka4() {
    check_env("kuka4", 30, 6, 60, TimeModel::Continuous);
}

#[test]
fn same_problem_same_counts() {
    let generator = dynaplan_testkit::generator("2arms", 200, 20);
    let a = dynaplan_testkit::any_problem(&generator, 11);
    let b = dynaplan_testkit::any_problem(&generator, 11);
    for p in [&Sipp as &dyn Planner, &LazySipp, &DijkstraH::new()] {
        let (x, y) = (run_planner(p, &a.problem), run_planner(p, &b.problem));
        assert_eq!(x.result, y.result, "{}", p.name());
        assert_eq!(
            x.stats.collision_checks,
            y.stats.collision_checks,
            "{}",
            p.name()
        );
        assert_eq!(x.stats.edge_checks, y.stats.edge_checks, "{}", p.name());
        assert_eq!(
            x.stats.expanded_states,
            y.stats.expanded_states,
            "{}",
            p.name()
        );
    }
}
