//! Lazy SIPP resumed: a search stopped every few expansions (or every few microseconds) and
//! resumed ends with the plan, the arrival and the expansions of one uninterrupted search; a
//! clone taken mid-search goes on on its own to the same end.

use dynaplan_core::{PlanFailure, Planner, PlannerOutput, Termination, TimeModel};
use dynaplan_sipp::LazySipp;

/// Resumes `search` with `until` until it ends: its output, the expansions summed, the calls.
fn run_to_end(
    search: &mut dyn dynaplan_core::ResumableSearch,
    until: &Termination,
) -> (PlannerOutput, u64, usize) {
    let (mut expanded, mut calls) = (0, 0);
    loop {
        let out = search.resume(until);
        expanded += out.expanded_states;
        calls += 1;
        if !matches!(
            out.result,
            Err(PlanFailure::Budget(_) | PlanFailure::OutOfTime { .. })
        ) {
            return (out, expanded, calls);
        }
        assert!(calls < 1_000_000, "the search never ends");
    }
}

fn check(env: &str, model: TimeModel, cases: u64) {
    let generator = dynaplan_testkit::generator_in(env, 150, 15, model);
    let mut paused = 0;
    for seed in 0..cases {
        let instance = dynaplan_testkit::any_problem(&generator, seed);
        let problem = &instance.problem;
        let whole = LazySipp.plan(problem);
        for until in [
            Termination {
                attempts: None,
                expansions: Some(3),
                wall: None,
            },
            Termination {
                attempts: None,
                expansions: None,
                wall: Some(std::time::Duration::from_micros(20)),
            },
        ] {
            let mut search = LazySipp.begin(problem).expect("lazy SIPP resumes");
            let (out, expanded, calls) = run_to_end(search.as_mut(), &until);
            assert_eq!(out.result, whole.result, "{env} seed {seed} {until:?}");
            if until.expansions.is_some() {
                assert_eq!(expanded, whole.expanded_states, "{env} seed {seed}");
            }
            paused += usize::from(calls > 1);
            // an ended search gives its result again
            assert_eq!(search.resume(&until).result, whole.result);
        }
        // a clone taken part-way ends where the original does
        let mut search = LazySipp.begin(problem).unwrap();
        let few = Termination {
            attempts: None,
            expansions: Some(5),
            wall: None,
        };
        search.resume(&few);
        let mut copy = search.boxed_clone();
        let a = run_to_end(search.as_mut(), &few).0;
        let b = run_to_end(copy.as_mut(), &Termination::NEVER).0;
        assert_eq!(a.result, whole.result, "{env} seed {seed}");
        assert_eq!(b.result, whole.result, "{env} seed {seed}");
    }
    assert!(paused > 0, "{env}: no search was ever stopped");
}

#[test]
fn a_resumed_search_ends_as_one_uninterrupted_search_on_2arms() {
    check("2arms", TimeModel::Discrete, 12);
}

#[test]
fn a_resumed_search_ends_as_one_uninterrupted_search_in_continuous_time_on_2arms() {
    check("2arms", TimeModel::Continuous, 8);
}
