//! Every trajectory `time_plan` gives keeps its joints' velocity, acceleration and jerk limits
//! (checked on the sampled output) and is free of the obstacles it was planned for at every
//! sampled instant (the world's direct test, independent of the certificate), on 2arms and
//! kuka7 problems solved by SIPP.

use dynaplan_core::trajectory::min_step_seconds;
use dynaplan_core::{Planner, TimeModel, run_planner};
use dynaplan_robot::World;
use dynaplan_sipp::Sipp;
use dynaplan_trajectory::{
    DynamicLimits, Schedule, TimedTrajectory, TimingConfig, TimingError, time_plan,
};

/// Checks the limits on samples `period` seconds apart, the jerk by differences of the
/// accelerations (their mean over each period, so never above the true peak).
fn assert_keeps_limits(tr: &TimedTrajectory, limits: &DynamicLimits, period: f64, what: &str) {
    let samples = tr.sample(period);
    let tol = 1e-6;
    for (n, s) in samples.iter().enumerate() {
        for j in 0..limits.dof() {
            let (v, a) = (s.velocities[j].abs(), s.accelerations[j].abs());
            assert!(
                v <= limits.velocity[j] * (1.0 + tol) + 1e-12,
                "{what}: sample {n} joint {j} speed {v} > {}",
                limits.velocity[j]
            );
            assert!(
                a <= limits.acceleration[j] * (1.0 + tol) + 1e-9,
                "{what}: sample {n} joint {j} acceleration {a} > {}",
                limits.acceleration[j]
            );
        }
    }
    for (n, w) in samples.windows(2).enumerate() {
        let h = w[1].time - w[0].time;
        if h <= 0.0 {
            continue;
        }
        for j in 0..limits.dof() {
            let jerk = (w[1].accelerations[j] - w[0].accelerations[j]).abs() / h;
            assert!(
                jerk <= limits.jerk[j] * (1.0 + 1e-4),
                "{what}: samples {n}-{} joint {j} jerk {jerk} > {}",
                n + 1,
                limits.jerk[j]
            );
        }
    }
}

/// The sampled check: the ego at `per_step` instants of every step, the world's direct test.
fn first_sampled_collision(tr: &TimedTrajectory, world: &World, per_step: usize) -> Option<f64> {
    let world = world.fork();
    let period = tr.step_seconds / per_step as f64;
    tr.sample(period)
        .into_iter()
        .find(|s| !world.is_free_at_time(&s.positions, s.step).unwrap())
        .map(|s| s.step)
}

fn check(env: &str, samples: usize, k: usize, cases: u64) {
    let generator = dynaplan_testkit::generator_in(env, samples, k, TimeModel::Continuous);
    let (mut timed, mut repaired) = (0, 0);
    for seed in 0..cases {
        let instance = dynaplan_testkit::any_problem(&generator, seed);
        let problem = &instance.problem;
        let Ok(plan) = run_planner(&Sipp, problem).result else {
            continue;
        };
        let world = &instance.world;
        let dofs = world.ego().chain().dofs();
        let limits = DynamicLimits::defaults(dofs).unwrap();
        let velocity: Vec<_> = dofs.iter().map(|d| d.max_velocity).collect();
        let config = TimingConfig {
            limits: limits.clone(),
            step_seconds: min_step_seconds(world.speed(), &velocity).unwrap(),
            goal_test: problem.goal_test(),
        };
        let timing = match time_plan(&plan, plan.roadmap_in(problem), world, &config) {
            Ok(t) => t,
            Err(TimingError::NoSafeTiming(_)) => continue,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        timed += 1;
        let tr = &timing.trajectory;
        let what = format!("{env} seed {seed}");
        assert_keeps_limits(tr, &limits, 1e-3, &what);
        assert_eq!(
            first_sampled_collision(tr, world, 40),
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
        if timing.report.schedule == Schedule::Repaired {
            repaired += 1;
            assert!(timing.report.violation.is_some());
        }
    }
    assert!(timed >= cases as usize / 2, "{env}: only {timed} timed");
    eprintln!("{env}: {timed} timed, {repaired} repaired");
}

#[test]
fn timed_trajectories_keep_their_limits_and_stay_free_on_2arms() {
    check("2arms", 150, 15, 20);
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
