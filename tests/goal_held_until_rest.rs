//! Safe for as long as the robot is there: no planner may return a plan that parks the robot at
//! a goal an obstacle crosses after the arrival, in either time model; a goal blocked for good
//! and a deadline out of reach are refused before any search, with their typed causes.

use std::sync::Arc;

use dynaplan::core::{
    GoalTest, PlanFailure, PlanViolation, Planner, PlannerSettings, Problem, TimeModel,
    run_planner, validate_plan,
};
use dynaplan::scenario::{ArmLibrary, SceneFile, fixtures::fixture};

/// The problem of the safety scene `name`, in time model `model`.
fn scene_problem(name: &str, model: TimeModel) -> Problem {
    let scene = SceneFile::load(&fixture(&format!("scenes/safety/{name}.toml"))).unwrap();
    let plan = scene.plan.as_ref().unwrap();
    let mut spec = scene.world.clone();
    spec.time_model = model;
    let world = Arc::new(spec.build(&ArmLibrary::new()).unwrap());
    plan.roadmap
        .builder()
        .unwrap()
        .problem(world, &plan.start, &plan.goal, plan.start_time)
        .unwrap()
        .with_goal_test(plan.goal_test)
        .with_deadline(plan.deadline)
}

/// Every planner that needs no trained model, by its command-line name.
fn model_free_planners() -> Vec<(String, Box<dyn Planner>)> {
    let registry = dynaplan::planners();
    [
        "sipp",
        "lazy-sipp",
        "dijkstra-h",
        "dijkstra-h-bt",
        "dijkstra-h-dfs",
        "brute-force",
        "brute-force-waits",
    ]
    .iter()
    .map(|n| {
        let p = registry.make(n, &PlannerSettings::default()).unwrap();
        (n.to_string(), p)
    })
    .collect()
}

/// The ball of `goal_hit_after_arrival` crosses the goal pose at these steps.
fn ball_at_goal(problem: &Problem) -> Vec<usize> {
    let q = problem.roadmap().vertex(problem.goal());
    (0..problem.horizon())
        .filter(|&t| !problem.checker().fork().is_free(q, t).unwrap())
        .collect()
}

#[test]
fn no_planner_parks_where_the_goal_is_hit_after_the_arrival() {
    for model in [TimeModel::Discrete, TimeModel::Continuous] {
        let problem = scene_problem("goal_hit_after_arrival", model);
        assert_eq!(problem.goal_test(), GoalTest::HoldUntilRest, "the default");
        let hit = ball_at_goal(&problem);
        let last_hit = *hit.last().expect("the ball crosses the goal");
        // under the paper's test SIPP arrives long before the ball, and the plan it returns
        // parks the robot in the ball's way: the validator, holding the goal, refuses it
        let paper = problem.clone().with_goal_test(GoalTest::Arrival);
        let early = run_planner(&dynaplan::sipp::Sipp, &paper).result.unwrap();
        assert!(early.arrival_time().unwrap() < hit[0], "{model:?}");
        assert_eq!(validate_plan(&paper, &early), Ok(()));
        // (in continuous time the ball may be caught between two steps, before it is at a
        // step: no contact to name then)
        assert!(
            matches!(
                validate_plan(&problem, &early),
                Err(PlanViolation::GoalHitAfterArrival { time, ref contacts, .. })
                    if (hit.contains(&time) && !contacts.is_empty()) || time + 1 == hit[0]
            ),
            "{model:?}: {:?}",
            validate_plan(&problem, &early)
        );
        let mut solved = Vec::new();
        for (name, planner) in model_free_planners() {
            let out = run_planner(planner.as_ref(), &problem);
            match &out.result {
                Ok(plan) => {
                    assert_eq!(validate_plan(&problem, plan), Ok(()), "{name} {model:?}");
                    assert!(plan.arrival_time().unwrap() > last_hit, "{name} {model:?}");
                    solved.push((name, plan.arrival_time().unwrap()));
                }
                Err(f) => assert!(
                    matches!(f, PlanFailure::DeadEnd { .. } | PlanFailure::NoPath),
                    "{name} {model:?}: {f}"
                ),
            }
        }
        // the complete planners find the same optimum: the first arrival that may stay
        let optimum = |n: &str| solved.iter().find(|(m, _)| m == n).map(|(_, t)| *t);
        assert!(optimum("sipp").is_some(), "{model:?}: {solved:?}");
        assert_eq!(optimum("sipp"), optimum("lazy-sipp"), "{model:?}");
        assert_eq!(optimum("sipp"), optimum("brute-force"), "{model:?}");
    }
}

#[test]
fn a_goal_blocked_for_good_is_refused_before_any_search() {
    for model in [TimeModel::Discrete, TimeModel::Continuous] {
        let problem = scene_problem("goal_blocked_for_good", model);
        let from = ball_at_goal(&problem)[0];
        for (name, planner) in model_free_planners() {
            let out = run_planner(planner.as_ref(), &problem);
            assert_eq!(
                out.result,
                Err(PlanFailure::GoalBlockedForGood { from }),
                "{name} {model:?}"
            );
            // no search: the goal pose alone, checked back from rest to the ball's arrival
            assert_eq!(out.stats.expanded_states, 0, "{name}");
            assert!(
                out.stats.collision_checks <= (problem.horizon() - from + 1) as u64,
                "{name}: {:?}",
                out.stats
            );
        }
        // the paper's test still plans there (it arrives before the ball)
        let paper = problem.clone().with_goal_test(GoalTest::Arrival);
        assert!(run_planner(&dynaplan::sipp::Sipp, &paper).result.is_ok());
    }
}

#[test]
fn a_deadline_out_of_reach_is_refused_with_the_distance_and_a_reachable_one_is_kept() {
    let problem = scene_problem("horizon_too_short", TimeModel::Continuous);
    for (name, planner) in model_free_planners() {
        let out = run_planner(planner.as_ref(), &problem);
        assert!(
            matches!(
                out.result,
                Err(PlanFailure::DeadlineUnreachable { steps, deadline: 10, start_time: 0 })
                    if steps > 10
            ),
            "{name}: {:?}",
            out.result
        );
        assert_eq!(out.stats.expanded_states, 0, "{name}");
    }
    // the ball scene: the goal is free for good only after the ball, so a deadline before it
    // is refused for that reason, and one after it bounds the plan
    let hold = scene_problem("goal_hit_after_arrival", TimeModel::Discrete);
    let free_from = ball_at_goal(&hold).last().unwrap() + 1;
    let early = hold.clone().with_deadline(Some(free_from - 5));
    assert_eq!(
        run_planner(&dynaplan::sipp::Sipp, &early).result,
        Err(PlanFailure::GoalFreeAfterDeadline {
            free_from,
            deadline: free_from - 5
        })
    );
    let optimum = run_planner(&dynaplan::sipp::Sipp, &hold)
        .arrival_time()
        .unwrap();
    for deadline in [optimum, optimum - 1] {
        let bounded = hold.clone().with_deadline(Some(deadline));
        for (name, planner) in model_free_planners() {
            match run_planner(planner.as_ref(), &bounded).result {
                Ok(plan) => {
                    assert!(plan.arrival_time().unwrap() <= deadline, "{name}");
                    assert_eq!(validate_plan(&bounded, &plan), Ok(()), "{name}");
                }
                Err(f) => assert!(
                    deadline < optimum || !["sipp", "lazy-sipp", "brute-force"].contains(&&*name),
                    "{name} failed within the optimum's deadline: {f}"
                ),
            }
        }
    }
}

/// `instance`'s world and roadmap with a nearer goal (10 to 20 steps from the start, where the
/// presets' goals lie beyond the horizon, when the obstacles rest already), under the hold test,
/// and its obstacle arm sent through that goal: it holds its first pose until step 24, reaches
/// over the goal pose by step 32 and is back by the horizon, so that the robot could arrive
/// before it and would be hit if it stayed. `None` if no such goal or reach is found.
#[cfg(feature = "gnn")]
fn crossing_the_goal(instance: &dynaplan::scenario::Instance) -> Option<Problem> {
    use dynaplan::core::EdgeMetric;
    use dynaplan::robot::cspace::straight_line;
    use dynaplan::robot::{ObstacleArm, WorldBuilder};
    let w = &instance.world;
    let p = &instance.problem;
    let from_start = p.roadmap().distances_to(p.start(), EdgeMetric::Steps);
    let goal_vertex =
        (0..p.roadmap().len() as u32).find(|&v| (10.0..=20.0).contains(&from_start[v as usize]))?;
    let goal = p.roadmap().vertex(goal_vertex);
    let o = &w.obstacles()[0];
    let rest = o.trajectory[0].clone();
    let world = |trajectory: Vec<Vec<f64>>| {
        let mut b = WorldBuilder::new(w.ego().clone())
            .ego_base(*w.ego_base())
            .horizon(w.horizon())
            .speed(w.speed())
            .time_model(w.time_model())
            .obstacle(ObstacleArm {
                trajectory,
                ..o.clone()
            });
        for c in w.cuboids() {
            b = b.cuboid(c.clone());
        }
        b.build().unwrap()
    };
    let grid = (0..16).map(|i| i as f64 * 0.2);
    let reach = grid
        .clone()
        .flat_map(|a| grid.clone().map(move |b| vec![a, b]))
        .find(|q| !world(vec![q.clone()]).is_free(goal, 0).unwrap())?;
    let mut trajectory = vec![rest.clone(); 24];
    trajectory.extend(straight_line(&rest, &reach, 8));
    trajectory.extend(straight_line(&reach, &rest, w.horizon() - 32));
    Some(
        Problem::in_world(
            p.roadmap_arc().clone(),
            Arc::new(world(trajectory)),
            p.start(),
            goal_vertex,
            p.start_time(),
        )
        .unwrap(),
    )
}

#[cfg(feature = "gnn")]
#[test]
fn learned_planners_never_park_where_the_goal_is_hit_after_the_arrival() {
    // the paper's 2arms problems under the hold test: the obstacle arms sweep through many
    // goal poses after the robot could have arrived
    let registry = dynaplan::planners();
    for model in [TimeModel::Discrete, TimeModel::Continuous] {
        let generator = dynaplan_testkit::generator_in("2arms", 200, 15, model);
        let mut exercised = 0;
        let mut solved_past = std::collections::BTreeMap::<String, usize>::new();
        let planners: Vec<(String, Box<dyn Planner>)> =
            ["gnn-te", "gnn-te-bt", "gnn-te-bc", "hybrid"]
                .iter()
                .map(|n| {
                    let p = registry
                        .make(n, &PlannerSettings::for_env("2arms"))
                        .unwrap();
                    (n.to_string(), p)
                })
                .collect();
        for seed in 0..24 {
            let Some(problem) = crossing_the_goal(&dynaplan_testkit::any_problem(&generator, seed))
            else {
                continue;
            };
            let paper = problem.clone().with_goal_test(GoalTest::Arrival);
            let hit_later = run_planner(&dynaplan::sipp::Sipp, &paper)
                .result
                .is_ok_and(|plan| {
                    matches!(
                        validate_plan(&problem, &plan),
                        Err(PlanViolation::GoalHitAfterArrival { .. })
                    )
                });
            exercised += usize::from(hit_later);
            for (name, planner) in &planners {
                if let Ok(plan) = run_planner(planner.as_ref(), &problem).result {
                    assert_eq!(
                        validate_plan(&problem, &plan),
                        Ok(()),
                        "{name} {model:?} seed {seed}"
                    );
                    if hit_later {
                        *solved_past.entry(name.clone()).or_insert(0) += 1;
                    }
                }
            }
        }
        // the hybrid ends in a complete search: where the earliest arrival is hit, it plans past
        // it
        assert!(
            solved_past.get("hybrid").copied().unwrap_or(0) > 0,
            "{model:?}: {solved_past:?}"
        );
        assert!(
            exercised > 0,
            "{model:?}: no problem's earliest arrival is hit afterwards"
        );
    }
}
