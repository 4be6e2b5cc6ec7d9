//! Replanning against deviating obstacles on small 2arms and kuka7 problems (continuous time):
//! the replanner does not touch the true obstacles, solves what the omniscient SIPP solves (all
//! but a few), and the plan-once baseline collides where the replanner does not; bad revisions
//! are refused. (On the full held-out sets the new goal and the random walk still bring
//! collisions: docs/from-plan-to-robot.md.)

use std::sync::Arc;

use dynaplan_core::TimeModel;
use dynaplan_replan::{
    DeviationKind, ReplanConfig, ReplanError, Replanner, ScenarioConfig, Summary, Truth,
    run_scenario,
};
use dynaplan_sipp::LazySipp;

fn summary(env: &str, samples: usize, k: usize, cases: u64, kind: DeviationKind) -> Summary {
    let generator = dynaplan_testkit::generator_in(env, samples, k, TimeModel::Continuous);
    let replanner = Replanner::new(Arc::new(LazySipp), ReplanConfig::default());
    let mut outcomes = Vec::new();
    for seed in 0..cases {
        let instance = dynaplan_testkit::accepted(&generator, seed, false);
        let truth = Truth::draw(&instance.world, kind, seed);
        let out = run_scenario(
            &instance.problem,
            &instance.world,
            &truth,
            &replanner,
            &ScenarioConfig::default(),
        )
        .unwrap();
        outcomes.push(out);
    }
    let s = Summary::of(&outcomes);
    eprintln!("{env} {}: {s:?}", kind.name());
    s
}

#[test]
fn replanning_never_touches_the_true_obstacles_on_2arms() {
    let mut once_collisions = 0;
    for kind in DeviationKind::ALL {
        let s = summary("2arms", 150, 15, 16, kind);
        assert_eq!(s.replanning_collisions, 0, "{}", kind.name());
        assert!(
            s.replanning_success as f64 >= 0.9 * s.omniscient_solved as f64,
            "{}: {s:?}",
            kind.name()
        );
        once_collisions += s.plan_once_collisions;
    }
    // the baseline shows what the revisions are for
    assert!(once_collisions > 0);
}

#[test]
fn replanning_never_touches_the_true_obstacles_on_kuka7_when_they_change_pace() {
    for kind in [DeviationKind::Speed, DeviationKind::Stop] {
        let s = summary("kuka7", 120, 10, 4, kind);
        assert_eq!(s.replanning_collisions, 0, "{}", kind.name());
        assert_eq!(s.replanning_success, s.omniscient_solved, "{}", kind.name());
    }
}

/// A revision dated in the past (or the future), a prediction of the wrong shape: one clear
/// error each, the session untouched.
#[test]
fn bad_revisions_are_refused_and_the_session_goes_on() {
    let generator = dynaplan_testkit::generator_in("2arms", 120, 12, TimeModel::Continuous);
    let instance = dynaplan_testkit::accepted(&generator, 3, false);
    let replanner = Replanner::new(Arc::new(LazySipp), ReplanConfig::default());
    let mut session = replanner
        .start(&instance.problem, instance.world.clone())
        .unwrap();
    session.advance();
    session.advance();
    let truth = Truth::draw(&instance.world, DeviationKind::Speed, 1);
    let world = Arc::new(truth.predicted_world(2).unwrap());
    let e = session.revise(1, world.clone()).unwrap_err();
    assert!(
        matches!(e, ReplanError::RevisionNotNow { given: 1, now: 2 }),
        "{e}"
    );
    assert!(e.to_string().contains("step 1") && e.to_string().contains("step 2"));
    // a prediction with the wrong number of arms, the wrong dimension, NaN: refused by the world
    let base = &instance.world;
    let good = truth.predicted_trajectories(2);
    let e = base.with_obstacle_trajectories(&[]).unwrap_err();
    assert!(
        e.to_string()
            .contains("0 trajectories given for the world's 1 obstacle arms"),
        "{e}"
    );
    let mut short = good.clone();
    short[0][5] = vec![0.1];
    let e = base.with_obstacle_trajectories(&short).unwrap_err();
    assert!(
        e.to_string().contains("obstacle arm 0") && e.to_string().contains("step 5"),
        "{e}"
    );
    let mut nan = good.clone();
    nan[0][7][1] = f64::NAN;
    let e = base.with_obstacle_trajectories(&nan).unwrap_err();
    assert!(e.to_string().contains("step 7"), "{e}");
    // the session goes on from where it was
    assert_eq!(session.step(), 2);
    let r = session.revise(2, world).unwrap();
    assert_eq!(r.step, 2);
}

/// The nearest refuge is a plan the validator accepts as reaching a vertex held free until the
/// obstacles rest, from any start step.
#[test]
fn the_nearest_refuge_is_held_free_until_rest() {
    use dynaplan_core::{GoalTest, Problem, validate_plan};
    let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
    let mut found = 0;
    for seed in 0..6 {
        let instance = dynaplan_testkit::accepted(&generator, seed, false);
        let (problem, world) = (&instance.problem, &instance.world);
        for t0 in [0, 7, 15] {
            let Some(plan) = dynaplan_replan::refuge::nearest_refuge(
                world,
                problem.roadmap(),
                problem.start(),
                t0,
                None,
                None,
            )
            .unwrap() else {
                continue;
            };
            found += 1;
            let refuge = plan.waypoints.last().unwrap().vertex;
            let as_problem = Problem::in_world(
                problem.roadmap_arc().clone(),
                world.clone(),
                problem.start(),
                refuge,
                t0,
            )
            .unwrap()
            .with_goal_test(GoalTest::HoldUntilRest);
            if let Err(e) = validate_plan(&as_problem, &plan) {
                panic!("seed {seed}, from step {t0}: {e}");
            }
        }
    }
    assert!(found >= 12, "{found} refuges found");
}
