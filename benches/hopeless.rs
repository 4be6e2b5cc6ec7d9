//! What knowing the goal first saves: SIPP and lazy SIPP on the safety scenes
//! (`fixtures/scenes/safety/`) — a goal blocked for good and a deadline out of reach, refused by
//! the goal window before any search, and the goal hit after the arrival, planned past under the
//! default hold-until-rest test and (for comparison) under the paper's arrival test.
//!
//! `cargo bench --bench hopeless`

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use dynaplan::core::{GoalTest, Planner, Problem, run_planner};
use dynaplan::scenario::{ArmLibrary, SceneFile, fixtures::fixture};
use dynaplan::sipp::{LazySipp, Sipp};

/// The problem of safety scene `name` (continuous time, the scene's goal test and deadline).
fn scene_problem(name: &str) -> Problem {
    let scene = SceneFile::load(&fixture(&format!("scenes/safety/{name}.toml"))).unwrap();
    let plan = scene.plan.as_ref().unwrap();
    let world = Arc::new(scene.world.build(&ArmLibrary::new()).unwrap());
    plan.roadmap
        .builder()
        .unwrap()
        .problem(world, &plan.start, &plan.goal, plan.start_time)
        .unwrap()
        .with_goal_test(plan.goal_test)
        .with_deadline(plan.deadline)
}

fn bench(c: &mut Criterion) {
    let cases = [
        (
            "goal_blocked_for_good",
            scene_problem("goal_blocked_for_good"),
        ),
        ("horizon_too_short", scene_problem("horizon_too_short")),
        (
            "goal_hit_after_arrival",
            scene_problem("goal_hit_after_arrival"),
        ),
        (
            "goal_hit_after_arrival/arrival-test",
            scene_problem("goal_hit_after_arrival").with_goal_test(GoalTest::Arrival),
        ),
    ];
    let planners: [&dyn Planner; 2] = [&Sipp, &LazySipp];
    let mut g = c.benchmark_group("hopeless");
    for (name, problem) in &cases {
        for planner in planners {
            g.bench_function(format!("{name}/{}", planner.name()), |b| {
                b.iter(|| run_planner(planner, problem))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
