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
                world.as_ref(),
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

/// The refuge search as it was before its checks were lazy (issue 36): every motion out of a
/// state checked as the state is expanded. The reference the lazy search must agree with.
fn eager_refuge(
    world: &dyn dynaplan_core::CollisionChecker,
    roadmap: &dynaplan_core::Roadmap,
    start: u32,
    t0: usize,
) -> Option<Vec<(u32, usize)>> {
    use std::cmp::Reverse;
    let rest = world.horizon().saturating_sub(1).max(t0);
    let slots = rest - t0 + 1;
    let slot = |v: u32, t: usize| v as usize * slots + (t.min(rest) - t0);
    let safe = |v: u32| {
        let q = roadmap.vertex(v);
        world.is_free(q, rest).unwrap().then(|| {
            let mut t = rest;
            while t > t0
                && world.is_free(q, t - 1).unwrap()
                && world.is_free_between(q, q, t - 1).unwrap()
            {
                t -= 1;
            }
            t
        })
    };
    let mut parent = vec![None; roadmap.len() * slots];
    let mut seen = vec![false; roadmap.len() * slots];
    let mut open = std::collections::BinaryHeap::new();
    open.push(Reverse((t0, start)));
    seen[slot(start, t0)] = true;
    while let Some(Reverse((t, v))) = open.pop() {
        if safe(v).is_some_and(|s| s <= t) {
            let mut way = vec![(v, t)];
            while let Some(p) = parent[slot(way.last().unwrap().0, way.last().unwrap().1)] {
                way.push(p);
            }
            way.reverse();
            return Some(way);
        }
        if t >= rest {
            continue;
        }
        let q = roadmap.vertex(v);
        if !seen[slot(v, t + 1)]
            && world.is_free_between(q, q, t).unwrap()
            && world.is_free(q, t + 1).unwrap()
        {
            seen[slot(v, t + 1)] = true;
            parent[slot(v, t + 1)] = Some((v, t));
            open.push(Reverse((t + 1, v)));
        }
        for e in roadmap.neighbors(v) {
            let arrival = t + e.steps as usize;
            if e.to == v || arrival > rest || seen[slot(e.to, arrival)] {
                continue;
            }
            let qu = roadmap.vertex(e.to);
            if world.check_motion_interior(q, qu, t).unwrap().is_free()
                && world.is_free(qu, arrival).unwrap()
            {
                seen[slot(e.to, arrival)] = true;
                parent[slot(e.to, arrival)] = Some((v, t));
                open.push(Reverse((arrival, e.to)));
            }
        }
    }
    None
}

/// The refuge search checks a motion only when its state comes up in time order, and keeps
/// the one an eager search would (the first free motion into the state, in the order the
/// states it comes from were reached): the same refuge by the same way as the eager search,
/// with no more motion checks. Against the arm's new goals, from several steps.
#[test]
fn the_lazy_refuge_search_finds_the_eager_ones_refuge_with_fewer_checks() {
    let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
    let (mut compared, mut fewer, mut checks) = (0, 0, (0, 0));
    for seed in 0..8 {
        let instance = dynaplan_testkit::accepted(&generator, seed, false);
        let truth = Truth::draw(&instance.world, DeviationKind::NewGoal, seed);
        let world = truth.true_world().unwrap();
        let roadmap = instance.problem.roadmap();
        for (start, t0) in [(instance.problem.start(), 0), (instance.problem.goal(), 5)]
            .into_iter()
            .chain((0..4).map(|k| (k * 37 % roadmap.len() as u32, 3 + 4 * k as usize)))
        {
            let (lazy_world, eager_world) = (world.fork(), world.fork());
            let lazy = dynaplan_replan::refuge::nearest_refuge(
                &lazy_world,
                roadmap,
                start,
                t0,
                None,
                None,
            )
            .unwrap()
            .map(|p| {
                p.waypoints
                    .iter()
                    .map(|w| (w.vertex, w.time))
                    .collect::<Vec<_>>()
            });
            let eager = eager_refuge(&eager_world, roadmap, start, t0);
            assert_eq!(lazy, eager, "seed {seed}: from {start} at {t0}");
            let (l, e) = (lazy_world.counts(), eager_world.counts());
            assert!(l.edge_checks <= e.edge_checks, "seed {seed}: {l:?} {e:?}");
            compared += 1;
            fewer += usize::from(l.edge_checks < e.edge_checks);
            checks = (checks.0 + l.edge_checks, checks.1 + e.edge_checks);
        }
    }
    // most searches end at their start (a refuge already); of the others, some check less
    assert!(
        fewer >= 4 && checks.0 < checks.1,
        "fewer checks in {fewer} of {compared} searches; {checks:?} motion checks in all"
    );
    eprintln!("{compared} searches, {fewer} with fewer checks; motion checks {checks:?}");
}

/// The random walk's spread is a true bound of its error: at every revision, every true
/// configuration lies within the predicted one plus the spread on every joint, the spread is
/// zero now and grows no further than its lookahead.
#[test]
fn the_random_walk_stays_inside_its_predicted_spread() {
    let generator = dynaplan_testkit::generator_in("kuka7", 120, 10, TimeModel::Continuous);
    let instance = dynaplan_testkit::accepted(&generator, 1, false);
    for seed in 0..12 {
        let truth = Truth::draw(&instance.world, DeviationKind::RandomWalk, seed);
        let real = &truth.true_trajectories()[0];
        let d = &truth.deviations()[0];
        for r in [0, 3, 11, 25] {
            let predicted = &truth.predicted_trajectories(r)[0];
            let spread = d.spread(r, predicted.len(), None).unwrap();
            assert!(spread[..=r.min(spread.len() - 1)].iter().all(|s| *s == 0.0));
            for (t, (p, q)) in predicted.iter().zip(real).enumerate() {
                for (a, b) in p.iter().zip(q) {
                    assert!(
                        (a - b).abs() <= spread[t] + 1e-12,
                        "seed {seed}, revision {r}, step {t}: off by {} beyond {}",
                        (a - b).abs(),
                        spread[t]
                    );
                }
            }
            let capped = d.spread(r, predicted.len(), Some(2)).unwrap();
            let most = 2.0 * dynaplan_replan::deviation::random_walk_bound();
            assert!(capped.iter().all(|s| *s <= most + 1e-12));
        }
        // the other kinds carry no spread
        let stop = Truth::draw(&instance.world, DeviationKind::Stop, seed);
        assert!(stop.deviations()[0].spread(0, 10, None).is_none());
    }
}

/// Regression: a new goal drawn in a random direction could park the obstacle arm in the
/// robot's base column, leaving no roadmap vertex free at rest (every kuka7 run of such a truth
/// "collided", whatever the replanner did). A drawn new goal now leaves the robot room at every
/// step.
#[test]
fn regression_a_new_goal_never_parks_the_arm_where_no_configuration_is_free() {
    let generator = dynaplan_testkit::generator_in("kuka7", 200, 10, TimeModel::Continuous);
    for seed in 0..60 {
        let instance = dynaplan_testkit::accepted(&generator, seed, false);
        let roadmap = instance.problem.roadmap();
        let truth = Truth::draw(&instance.world, DeviationKind::NewGoal, seed);
        let world = truth.true_world().unwrap();
        for t in 0..world.horizon() {
            assert!(!world.ego_base_hit(t), "seed {seed}, step {t}");
        }
        let rest = world.horizon() - 1;
        let free = (0..roadmap.len() as u32)
            .filter(|&v| world.is_free(roadmap.vertex(v), rest).unwrap())
            .count();
        assert!(free > 0, "seed {seed}: no vertex free at rest");
    }
}

/// A random walk kept clear of its spread: where the first plan keeps clear of the whole first
/// prediction, the replanner never touches the true obstacle (on these problems; capped sets
/// guarantee nothing in general), and the first plan is made against the prediction as given.
#[test]
fn a_start_clear_of_the_random_walks_sets_is_not_hit() {
    let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
    let replanner = Replanner::new(Arc::new(LazySipp), ReplanConfig::default());
    let mut safe = 0;
    for seed in 0..16 {
        let instance = dynaplan_testkit::accepted(&generator, seed, false);
        let truth =
            Truth::draw(&instance.world, DeviationKind::RandomWalk, seed).with_spread(Some(1));
        let out = run_scenario(
            &instance.problem,
            &instance.world,
            &truth,
            &replanner,
            &ScenarioConfig::default(),
        )
        .unwrap();
        if out.safe_start {
            safe += 1;
            assert_eq!(out.replanning.collision, None, "seed {seed}");
        }
    }
    assert!(safe >= 8, "{safe} safe starts");
}

/// A revision out of time: no plan, the robot keeps its old schedule while its next step is
/// free (or holds), and the session asks for a revision at the next step; given time, the same
/// revision replans.
#[test]
fn a_revision_out_of_time_keeps_the_schedule_and_asks_again() {
    let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
    let hurried = Replanner::new(
        Arc::new(LazySipp),
        ReplanConfig {
            deadline: Some(std::time::Duration::from_nanos(1)),
            ..ReplanConfig::default()
        },
    );
    let patient = Replanner::new(Arc::new(LazySipp), ReplanConfig::default());
    let mut tried = 0;
    for seed in 0..40u64 {
        let instance = dynaplan_testkit::accepted(&generator, seed, false);
        let truth = Truth::draw(&instance.world, DeviationKind::Speed, seed);
        let mut session = hurried
            .start(&instance.problem, instance.world.clone())
            .unwrap();
        let mut other = patient
            .start(&instance.problem, instance.world.clone())
            .unwrap();
        for _ in 0..5 {
            session.advance();
            other.advance();
        }
        let world = Arc::new(truth.predicted_world(5).unwrap());
        let before = session.schedule_end();
        let r = session.revise(5, world.clone()).unwrap();
        if r.still_valid {
            assert!(!session.unresolved());
            continue;
        }
        tried += 1;
        assert!(!r.plan_found && session.unresolved(), "seed {seed}");
        // kept (its next step free) or holding where it is
        let end = session.schedule_end();
        assert!(
            end == before || end == 5,
            "seed {seed}: schedule ends at {end}"
        );
        let given_time = other.revise(5, world).unwrap();
        assert!(!given_time.still_valid && !other.unresolved());
    }
    assert!(tried >= 2, "{tried} revisions needed a replan");
}
