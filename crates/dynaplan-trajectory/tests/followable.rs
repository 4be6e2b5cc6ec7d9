//! Every trajectory `followable` gives keeps its joints' velocity, acceleration and jerk limits
//! (checked on the sampled output) and is free of the obstacles it was planned for at every
//! sampled instant (the world's direct test, independent of the certificate), on 2arms and
//! kuka7 problems solved by SIPP; where the plan's path has no safe timing, the search in the
//! rest-to-rest model gives one whose own schedule is certified as it is.

use dynaplan_core::{Planner, TimeModel, run_planner};
use dynaplan_sipp::Sipp;
use dynaplan_trajectory::{
    DynamicLimits, Schedule, TimingConfig, TimingError, followable, time_plan,
};

fn check(env: &str, samples: usize, k: usize, cases: u64) -> [usize; 3] {
    let generator = dynaplan_testkit::generator_in(env, samples, k, TimeModel::Continuous);
    let mut schedules = [0; 3];
    let mut timed = 0;
    for seed in 0..cases {
        let instance = dynaplan_testkit::any_problem(&generator, seed);
        let problem = &instance.problem;
        let world = &instance.world;
        let Ok(plan) = run_planner(&Sipp, problem).result else {
            continue;
        };
        let config =
            TimingConfig::for_world(world, None, (None, None), problem.goal_test()).unwrap();
        let limits = config.limits.clone();
        let timing = match followable(&plan, problem, world, &config, Some(&Sipp)) {
            Ok(t) => t,
            Err(TimingError::NoSafeTiming(_)) => continue,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        timed += 1;
        let tr = &timing.trajectory;
        let what = format!("{env} seed {seed}");
        if let Err(e) = tr.check_limits(&tr.sample(1e-3), &limits) {
            panic!("{what}: {e}");
        }
        assert_eq!(
            tr.first_sampled_collision(world, 40).unwrap(),
            None,
            "{what}: the timed trajectory touches an obstacle"
        );
        // it starts at the plan's start and arrives at its goal, no earlier than possible
        let roadmap = plan.roadmap_in(problem);
        let first = tr.sample_at(0.0);
        assert_eq!(first.positions, roadmap.vertex(problem.start()));
        let at_goal = tr.sample_at(tr.arrival_seconds());
        assert_eq!(at_goal.positions, roadmap.vertex(problem.goal()));
        assert!(at_goal.velocities.iter().all(|v| v.abs() < 1e-9));
        assert!(timing.report.arrival >= tr.start_step());
        match timing.report.schedule {
            Schedule::Plan => schedules[0] += 1,
            Schedule::Repaired => {
                schedules[1] += 1;
                assert!(timing.report.violation.is_some());
            }
            Schedule::Replanned => {
                schedules[2] += 1;
                // the search in the rest-to-rest model certified the very motions it gives
                assert_eq!(timing.report.violation, None, "{what}");
                assert!(
                    time_plan(&plan, plan.roadmap_in(problem), world, &config).is_err(),
                    "{what}: replanned although the plan's path had a timing"
                );
            }
        }
    }
    assert!(timed >= cases as usize / 2, "{env}: only {timed} timed");
    eprintln!("{env}: {timed} timed, {schedules:?} kept / repaired / replanned");
    schedules
}

#[test]
fn timed_trajectories_keep_their_limits_and_stay_free_on_2arms() {
    let [_, _, replanned] = check("2arms", 150, 15, 30);
    // the seeds hold plans that no timing of their path makes safe
    assert!(replanned > 0, "no plan needed the rest-to-rest search");
}

#[test]
fn timed_trajectories_keep_their_limits_and_stay_free_on_kuka7() {
    check("kuka7", 120, 10, 6);
}

/// A wrong number of limits, or a step that is not positive, is refused before any check.
#[test]
fn bad_settings_are_refused_with_one_clear_error() {
    let (instance, plan) = dynaplan_testkit::solved_small("2arms");
    let dofs = instance.world.ego().chain().dofs();
    let limits = DynamicLimits::defaults(dofs).unwrap();
    for bad in [0.0, -1.0, f64::NAN] {
        let e = limits.clone().with_acceleration(&[bad]).unwrap_err();
        assert!(
            matches!(
                e,
                TimingError::Limit {
                    kind: "acceleration",
                    ..
                }
            ),
            "{e}"
        );
        let e = limits.clone().with_jerk(&[1.0, bad]).unwrap_err();
        assert!(matches!(e, TimingError::Limit { kind: "jerk", .. }), "{e}");
        let e = limits.clone().with_velocity(&[bad, 1.0]).unwrap_err();
        assert!(e.to_string().contains("velocity limit"), "{e}");
        let config = TimingConfig {
            limits: limits.clone(),
            step_seconds: bad,
            goal_test: instance.problem.goal_test(),
        };
        let e = time_plan(&plan, instance.problem.roadmap(), &instance.world, &config).unwrap_err();
        assert!(matches!(e, TimingError::StepSeconds(_)), "{e}");
    }
    let e = limits.clone().with_jerk(&[1.0, 2.0, 3.0]).unwrap_err();
    assert!(
        matches!(
            e,
            TimingError::Dimension {
                given: 3,
                dof: 2,
                ..
            }
        ),
        "{e}"
    );
    let _ = Sipp.name();
}

/// The limit check catches a trajectory timed for faster joints than it is checked against.
#[test]
fn the_limit_check_catches_a_trajectory_too_fast_for_its_joints() {
    let (instance, plan) = dynaplan_testkit::solved_small("2arms");
    let world = &instance.world;
    let dofs = world.ego().chain().dofs();
    let limits = DynamicLimits::defaults(dofs).unwrap();
    let config = TimingConfig {
        limits: limits.clone(),
        step_seconds: 0.05,
        goal_test: dynaplan_core::GoalTest::Arrival,
    };
    let tr = time_plan(&plan, instance.problem.roadmap(), world, &config)
        .unwrap()
        .trajectory;
    let samples = tr.sample(1e-3);
    assert!(tr.check_limits(&samples, &limits).is_ok());
    for (kind, slower) in [
        ("speed", limits.clone().with_velocity(&[0.1]).unwrap()),
        (
            "acceleration",
            limits.clone().with_acceleration(&[0.1]).unwrap(),
        ),
        ("jerk", limits.clone().with_jerk(&[0.1]).unwrap()),
    ] {
        let e = tr.check_limits(&samples, &slower).unwrap_err();
        assert_eq!(e.kind, kind, "{e}");
    }
}

/// The Panda workcell (its scene file's problem): the datasheet's limits kept, free at every
/// sampled instant, the goal held until the obstacles rest.
#[test]
fn the_panda_workcell_trajectory_keeps_the_datasheet_limits_and_stays_free() {
    use dynaplan_scenario::{ArmLibrary, Case, WorldOverrides, fixtures::fixture};
    let case = Case::from_scene(
        &fixture("scenes/panda_workcell.toml"),
        &WorldOverrides::default(),
        &ArmLibrary::new(),
    )
    .unwrap();
    let (world, problem) = (&case.world, &case.problem);
    let plan = run_planner(&Sipp, problem).result.unwrap();
    let config = TimingConfig::for_world(world, None, (None, None), problem.goal_test()).unwrap();
    let limits = config.limits.clone();
    assert_eq!(limits.acceleration[1], 7.5, "the datasheet's joint 2");
    assert_eq!(limits.jerk[6], 10000.0, "the datasheet's joint 7");
    let timing = followable(&plan, problem, world, &config, Some(&Sipp)).unwrap();
    let tr = &timing.trajectory;
    tr.check_limits(&tr.sample(1e-3), &limits).unwrap();
    assert_eq!(tr.first_sampled_collision(world, 40).unwrap(), None);
    assert_eq!(
        tr.end_step(),
        world.horizon() - 1,
        "held until the rest step"
    );
}
