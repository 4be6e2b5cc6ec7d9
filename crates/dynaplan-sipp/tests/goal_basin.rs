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
        for seed in 0..240 {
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

/// Whether the motion from `u` to `v` is free at rest, `u`'s pose included (as lazy SIPP asks).
fn free_at_rest(problem: &Problem, u: u32, v: u32) -> bool {
    let (roadmap, checker) = (problem.roadmap(), problem.checker());
    let rest = problem.horizon() - 1;
    checker.is_free(roadmap.vertex(u), rest).unwrap()
        && checker
            .check_motion_interior(roadmap.vertex(u), roadmap.vertex(v), rest)
            .unwrap()
            .is_free()
}

/// Regression (issue 36, kuka7's random walk): a goal whose pose is free at rest but every
/// motion into it blocked (the other arm resting around it) was known to be out of reach only
/// after the search had closed `BASIN_AFTER` states at rest, each a motion check, before the
/// basin began to grow. A basin of the goal alone is now grown to the end at the first state at
/// rest popped: from the rest step, such a search ends at its start.
#[test]
fn regression_a_goal_walled_off_alone_is_known_at_the_first_state_at_rest() {
    let mut found = 0;
    for model in [TimeModel::Discrete, TimeModel::Continuous] {
        let generator = dynaplan_testkit::generator_in("2arms", 400, 10, model);
        for seed in 0..40 {
            let instance = dynaplan_testkit::any_problem(&generator, seed);
            let p = &instance.problem;
            let (roadmap, rest) = (p.roadmap(), p.horizon() - 1);
            let n = roadmap.len() as u32;
            let Some(goal) = (0..n).find(|&g| {
                p.checker().is_free(roadmap.vertex(g), rest).unwrap()
                    && (0..n).all(|u| {
                        u == g
                            || roadmap
                                .neighbors(u)
                                .iter()
                                .all(|e| e.to != g || !free_at_rest(p, u, g))
                    })
            }) else {
                continue;
            };
            let start = (0..n).find(|&s| {
                s != goal
                    && p.checker().is_free(roadmap.vertex(s), rest).unwrap()
                    && reachable_at_rest(p, s) > dynaplan_sipp::lazy_sipp::BASIN_AFTER as usize
            });
            let Some(start) = start else {
                continue;
            };
            let problem = Problem::in_world(
                p.roadmap_arc().clone(),
                instance.world.clone(),
                start,
                goal,
                rest,
            )
            .unwrap();
            let lazy = LazySipp.plan(&problem);
            assert!(
                matches!(lazy.result, Err(PlanFailure::NoPath)),
                "{model:?} seed {seed}"
            );
            assert!(matches!(
                run_planner(&Sipp, &problem).result,
                Err(PlanFailure::NoPath)
            ));
            assert!(
                lazy.expanded_states <= 1,
                "{model:?} seed {seed}: {} states expanded",
                lazy.expanded_states
            );
            found += 1;
        }
    }
    assert!(found >= 2, "only {found} goals walled off alone at rest");
}
