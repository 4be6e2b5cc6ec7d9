//! Regression (issue 36, replanning latency): a lazy-SIPP search with no plan because an
//! obstacle rests around the goal explored every vertex the robot could reach once the world
//! rests — hundreds of milliseconds on kuka7 — before it gave up. It now grows the goal's basin
//! at rest beside it and drops the states that cannot reach it: the same answers as SIPP, in
//! fewer expansions where the basin is small.

use dynaplan_core::{PlanFailure, Planner, Problem, TimeModel, run_planner};
use dynaplan_sipp::{LazySipp, Sipp};

/// The vertices joined to `from` by motions free in the world at rest, `from` included
/// (breadth first, asked as lazy SIPP asks: the pose, then the edge's interior).
fn reachable_at_rest(problem: &Problem, from: u32) -> usize {
    let (roadmap, checker) = (problem.roadmap(), problem.checker());
    let rest = problem.horizon() - 1;
    let mut seen = vec![false; roadmap.len()];
    seen[from as usize] = true;
    let mut queue = vec![from];
    while let Some(u) = queue.pop() {
        for e in roadmap.neighbors(u) {
            let v = e.to;
            if seen[v as usize]
                || !checker.is_free(roadmap.vertex(v), rest).unwrap()
                || !checker
                    .check_motion_interior(roadmap.vertex(u), roadmap.vertex(v), rest)
                    .unwrap()
                    .is_free()
            {
                continue;
            }
            seen[v as usize] = true;
            queue.push(v);
        }
    }
    seen.iter().filter(|s| **s).count()
}

#[test]
fn regression_a_goal_walled_off_at_rest_is_given_up_without_exploring_the_roadmap_at_rest() {
    for model in [TimeModel::Discrete, TimeModel::Continuous] {
        let generator = dynaplan_testkit::generator_in("2arms", 400, 10, model);
        let (mut failed, mut pruned) = (0, 0);
        for seed in 0..80 {
            let instance = dynaplan_testkit::any_problem(&generator, seed);
            let rest = instance.problem.horizon() - 1;
            // planned from the step the world rests on: every state is at rest
            let Ok(problem) = instance.problem.with_start(instance.problem.start(), rest) else {
                continue;
            };
            let lazy = run_planner(&LazySipp, &problem);
            let sipp = run_planner(&Sipp, &problem);
            assert_eq!(
                lazy.arrival_time(),
                sipp.arrival_time(),
                "{model:?} seed {seed}"
            );
            if matches!(lazy.result, Err(PlanFailure::NoPath)) {
                failed += 1;
                let reachable = reachable_at_rest(&problem, problem.start());
                let expanded = LazySipp.plan(&problem).expanded_states as usize;
                assert!(expanded <= reachable, "{model:?} seed {seed}");
                pruned += usize::from(expanded < reachable);
            }
        }
        assert!(
            pruned > 0,
            "{model:?}: none of {failed} searches with no plan was cut short by the basin"
        );
    }
}
