//! The wait-limited exhaustive search is optimal under its rule: with no real limit it is the
//! brute force (and SIPP); with a limit of `k` waits in a row its plans keep the rule, arrive
//! no earlier than with `k + 1`, and it solves whatever a rollout planner under the same limit
//! solves, no later.

use dynaplan_core::{Plan, Planner, run_planner, validate_plan};
use dynaplan_sipp::{BruteForce, DijkstraH, Sipp, WaitLimitedBruteForce};

/// The longest run of waits (the same vertex at consecutive waypoints, one step apart) in `plan`.
fn longest_wait(plan: &Plan) -> usize {
    let (mut run, mut longest) = (0, 0);
    for w in plan.waypoints.windows(2) {
        if w[0].vertex == w[1].vertex {
            // a compacted plan keeps a wait of n steps as one pair n steps apart
            run += w[1].time - w[0].time;
            longest = longest.max(run);
        } else {
            run = 0;
        }
    }
    longest
}

fn check(env: &str, samples: usize, k: usize, seeds: std::ops::Range<u64>, hard: bool) -> usize {
    let generator = dynaplan_testkit::generator(env, samples, k);
    let mut limited_out = 0;
    for seed in seeds {
        let problem = if hard {
            dynaplan_testkit::accepted(&generator, seed, true).problem
        } else {
            dynaplan_testkit::any_problem(&generator, seed).problem
        };
        let brute = run_planner(&BruteForce, &problem);
        let sipp = run_planner(&Sipp, &problem);
        let unlimited = WaitLimitedBruteForce {
            max_waits: problem.horizon() + 1,
        };
        assert_eq!(
            run_planner(&unlimited, &problem).arrival_time(),
            brute.arrival_time(),
            "{env} seed {seed}: no limit is the brute force"
        );
        assert_eq!(sipp.arrival_time(), brute.arrival_time());
        let mut later = brute.arrival_time();
        for waits in [3, 2, 1, 0] {
            let bound = run_planner(&WaitLimitedBruteForce { max_waits: waits }, &problem);
            if let Ok(plan) = &bound.result {
                validate_plan(&problem, plan).unwrap();
                assert!(
                    longest_wait(plan) <= waits,
                    "{env} seed {seed}: {waits} waits"
                );
            }
            // fewer waits allowed: never earlier, and unsolvable once unsolvable
            match (later, bound.arrival_time()) {
                (Some(a), Some(b)) => assert!(b >= a, "{env} seed {seed}: {waits} waits"),
                (None, Some(_)) => panic!("{env} seed {seed}: solved with fewer waits"),
                _ => {}
            }
            if waits == 1 && bound.result.is_err() && sipp.result.is_ok() {
                limited_out += 1;
            }
            later = bound.arrival_time();
            // every rollout planner under the same limit: solved ⇒ the bound solves it, no
            // later. The reference's backtracking can take a second wait in a row through a
            // stale history entry (it has no wait counter): its plans that do leave the rule.
            for rollout in [
                DijkstraH::new(),
                DijkstraH::with_backtracking(),
                DijkstraH::depth_first(),
            ] {
                let rollout = rollout.with_max_waits(waits);
                let out = run_planner(&rollout, &problem);
                let keeps_rule = out.result.as_ref().is_ok_and(|p| longest_wait(p) <= waits);
                if out.result.is_ok() && rollout.name() != "dijkstra-h-bt" {
                    assert!(
                        keeps_rule,
                        "{env} seed {seed}: {} broke the rule",
                        rollout.name()
                    );
                }
                if let (Some(arrival), true) = (out.arrival_time(), keeps_rule) {
                    let best = bound.arrival_time();
                    assert!(
                        best.is_some_and(|b| b <= arrival),
                        "{env} seed {seed}: {} with {waits} waits arrives at {arrival}, the \
                         bound at {best:?}",
                        rollout.name()
                    );
                }
            }
        }
    }
    limited_out
}

#[test]
fn the_wait_limited_search_is_optimal_under_its_rule_on_2arms() {
    check("2arms", 60, 8, 0..12, false);
    // hard problems (Dijkstra-H fails them)
    let out = check("2arms", 60, 8, 100..110, true);
    eprintln!("2arms hard: {out} of 10 need more than one wait in a row");
}

#[test]
fn the_wait_limited_search_is_optimal_under_its_rule_on_kuka4() {
    check("kuka4", 40, 6, 0..6, false);
    // the iiwa's hard problems mostly need waits in a row at the start: the limit binds
    let out = check("kuka4", 40, 6, 100..106, true);
    eprintln!("kuka4 hard: {out} of 6 need more than one wait in a row");
    assert!(out >= 1, "no hard kuka4 problem needed two waits in a row");
}
