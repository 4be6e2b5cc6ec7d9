//! Which drawn problems a set keeps: the hard test runs Dijkstra-H before SIPP (a problem
//! Dijkstra-H solves is solvable, so rejected either way), and keeps exactly the problems SIPP
//! solves and Dijkstra-H fails, with SIPP's arrival.

use dynaplan_core::{Planner, run_planner};
use dynaplan_scenario::Verdict;
use dynaplan_sipp::{DijkstraH, Sipp};

#[test]
fn the_hard_test_keeps_what_sipp_solves_and_dijkstra_h_fails() {
    let generator = dynaplan_testkit::generator("2arms", 60, 8);
    let (random, hard) = (
        dynaplan_eval::acceptance(false),
        dynaplan_eval::acceptance(true),
    );
    let (mut kept_hard, mut kept_random) = (0, 0);
    for seed in 0..60 {
        let instance = dynaplan_testkit::any_problem(&generator, seed);
        let sipp = run_planner(&Sipp, &instance.problem).arrival_time();
        let dijkstra = DijkstraH::new().plan(&instance.problem).result.is_ok();
        let expect = |keep: bool| {
            if keep {
                Verdict::Keep { sipp_arrival: sipp }
            } else {
                Verdict::Reject
            }
        };
        assert_eq!(random(&instance), expect(sipp.is_some()), "seed {seed}");
        assert_eq!(
            hard(&instance),
            expect(sipp.is_some() && !dijkstra),
            "seed {seed}"
        );
        kept_random += sipp.is_some() as usize;
        kept_hard += (sipp.is_some() && !dijkstra) as usize;
    }
    // both verdicts occur on both tests
    assert!(
        kept_hard > 0 && kept_hard < kept_random && kept_random < 60,
        "{kept_hard} {kept_random}"
    );
}
