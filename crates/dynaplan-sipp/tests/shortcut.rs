//! Space-time shortcuts (`sipp+shortcut`): never later than the plan they shorten, every plan
//! valid (the validator, and between the steps the independent sampled check), plans off the
//! roadmap carry a grown copy of it, the same problem gives the same plan and counts, and the
//! registry wraps any planner by name.

use dynaplan_core::{Planner, TimeModel, run_planner, validate_plan};
use dynaplan_sipp::{LazySipp, Shortcut, ShortcutConfig, Sipp};

fn shortcut_of(inner: Box<dyn Planner>) -> Shortcut {
    Shortcut::new(inner, ShortcutConfig::default())
}

fn check(env: &str, samples: usize, k: usize, cases: u64, model: TimeModel) {
    let generator = dynaplan_testkit::generator_in(env, samples, k, model);
    let sipp_short = shortcut_of(Box::new(Sipp));
    let (mut solved, mut earlier) = (0, 0);
    for seed in 0..cases {
        let instance = dynaplan_testkit::any_problem(&generator, seed);
        let problem = &instance.problem;
        let sipp = run_planner(&Sipp, problem);
        let short = run_planner(&sipp_short, problem);
        assert_eq!(
            sipp.result.is_ok(),
            short.result.is_ok(),
            "seed {seed}: the shortcut solves what its planner solves"
        );
        let (Ok(plan), Some(optimum)) = (&short.result, sipp.arrival_time()) else {
            continue;
        };
        solved += 1;
        let arrival = plan.arrival_time().unwrap();
        assert!(
            arrival <= optimum,
            "seed {seed}: {arrival} > SIPP's {optimum}"
        );
        if arrival < optimum {
            earlier += 1;
            // off the roadmap: a grown copy of it, the problem's vertices first
            let grown = plan
                .roadmap
                .as_ref()
                .expect("a plan off the roadmap carries one");
            let own = problem.roadmap();
            assert!(grown.len() > own.len() || grown.edge_count() > own.edge_count());
            assert_eq!(&grown.vertices()[..own.vertices().len()], own.vertices());
        }
        if let Err(e) = validate_plan(problem, plan) {
            panic!("seed {seed}: the shortened plan is invalid: {e}");
        }
        if model == TimeModel::Continuous {
            let hit =
                dynaplan_eval::first_collision_between(&instance.world, problem, plan, 50).unwrap();
            assert!(
                hit.is_none(),
                "seed {seed}: collides between steps at {hit:?}"
            );
        }
        // the shortcut's own checks are counted with its planner's
        assert!(short.stats.collision_checks >= sipp.stats.collision_checks);
    }
    assert!(solved >= cases / 2, "{solved} of {cases} solved");
    // the shortcuts arrive earlier somewhere, so the checks above mean something
    assert!(earlier > 0, "no plan shortened in {solved}");
}

#[test]
fn shortcuts_never_arrive_later_and_every_plan_validates_on_2arms() {
    check("2arms", 150, 15, 40, TimeModel::Discrete);
}

#[test]
fn shortcuts_stay_free_between_the_steps_in_continuous_time_on_2arms() {
    check("2arms", 150, 15, 30, TimeModel::Continuous);
}

#[test]
fn shortcuts_never_arrive_later_and_every_plan_validates_on_kuka4() {
    check("kuka4", 100, 10, 10, TimeModel::Continuous);
}

#[test]
fn the_same_problem_gives_the_same_shortened_plan_and_counts() {
    let generator = dynaplan_testkit::generator("2arms", 200, 20);
    let planner = shortcut_of(Box::new(LazySipp));
    for seed in [3, 11] {
        let a = dynaplan_testkit::any_problem(&generator, seed);
        let b = dynaplan_testkit::any_problem(&generator, seed);
        let (x, y) = (
            run_planner(&planner, &a.problem),
            run_planner(&planner, &b.problem),
        );
        assert_eq!(x.result, y.result);
        assert_eq!(x.stats.collision_checks, y.stats.collision_checks);
        assert_eq!(x.stats.expanded_states, y.stats.expanded_states);
    }
}

#[test]
fn the_registry_wraps_any_planner_in_the_shortcut_by_name() {
    let registry = dynaplan_sipp::registry();
    let settings = dynaplan_core::PlannerSettings::default();
    for name in ["sipp+shortcut", "lazy-sipp+shortcut", "dijkstra-h+shortcut"] {
        assert!(registry.contains(name), "{name}");
        assert_eq!(registry.make(name, &settings).unwrap().name(), name);
    }
    // chained: a shortened plan shortened again
    assert!(registry.contains("sipp+shortcut+shortcut"));
    assert_eq!(
        registry.params("dijkstra-h+shortcut"),
        registry.params("dijkstra-h")
    );
    for bad in ["nothing+shortcut", "sipp+nothing", "+shortcut"] {
        assert!(!registry.contains(bad), "{bad}");
        let Err(e) = registry.make(bad, &settings) else {
            panic!("{bad} made a planner");
        };
        assert!(e.to_string().contains("NAME+shortcut"), "{e}");
    }
}

#[test]
fn a_known_goal_window_is_not_walked_again_and_plans_the_same() {
    let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
    let mut walked = 0;
    for seed in 0..8 {
        // the paper's presets test the arrival alone: hold the goal until rest here
        let p = dynaplan_testkit::any_problem(&generator, seed)
            .problem
            .with_goal_test(dynaplan_core::GoalTest::HoldUntilRest);
        let Ok(window) = dynaplan_core::goal_window(&p.fork()) else {
            continue;
        };
        let known = p.clone().with_goal_hold(window.earliest).fork();
        let before = known.checker().counts();
        assert_eq!(dynaplan_core::goal_window(&known), Ok(window));
        assert_eq!(
            known.checker().counts(),
            before,
            "seed {seed}: walked again"
        );
        // the same plan with and without it, fewer checks with it
        let (a, b) = (run_planner(&Sipp, &p), run_planner(&Sipp, &known));
        assert_eq!(a.result, b.result);
        assert!(b.stats.collision_checks < a.stats.collision_checks);
        walked += 1;
    }
    assert!(walked > 0);
}

/// In continuous time a round searches the discrete relaxation first; where its plan holds
/// between the steps it is the continuous optimum of the round's graph. Checked against rounds
/// searched in continuous time alone (a checker without a discrete view: the check cache).
#[test]
fn the_discrete_first_round_arrives_as_the_continuous_search_alone() {
    let generator = dynaplan_testkit::generator_in("2arms", 150, 15, TimeModel::Continuous);
    let config = ShortcutConfig::default();
    let mut compared = 0;
    for seed in 0..30 {
        let p = dynaplan_testkit::any_problem(&generator, seed).problem;
        let Ok(plan) = run_planner(&Sipp, &p).result else {
            continue;
        };
        let alone = dynaplan_core::through_one_cache(&p).unwrap();
        assert!(alone.checker().discrete_view().is_none());
        let a = dynaplan_sipp::shorten(&p.fork(), plan.clone(), &config).unwrap();
        let b = dynaplan_sipp::shorten(&alone, plan, &config).unwrap();
        assert_eq!(a.plan.arrival_time(), b.plan.arrival_time(), "seed {seed}");
        validate_plan(&p, &a.plan).unwrap();
        compared += 1;
    }
    assert!(compared >= 15);
}
