//! One replanned run beside its plan-once twin, as pictures: a held-out 2arms problem (seed
//! 2036, continuous time) whose obstacle arm runs off its predicted speed; the first problem of
//! the set where following the first plan blindly touches the true obstacle and replanning
//! (lazy SIPP, a revision every 5 steps) reaches the goal untouched. Both executions are drawn
//! against the **true** obstacle: SVG snapshots and animated pages side by side.
//!
//! Run: `cargo run --release --example replanned_vs_plan_once -- [OUT_DIR [DEVIATION]]`
//! (default `docs/figures/replanning`, `speed`)

use std::path::PathBuf;
use std::sync::Arc;

use dynaplan::core::{Plan, Roadmap, TimeModel, Waypoint};
use dynaplan::replan::{
    DeviationKind, ReplanConfig, Replanner, ScenarioConfig, Session, Truth, run_scenario,
};
use dynaplan::robot::World;
use dynaplan::scenario::{GeneratorConfig, problem_seed};
use dynaplan::sipp::LazySipp;
use dynaplan::viz::{RenderOptions, render_html, render_svg};

/// `executed` (one configuration per step from `start`) as a path on a roadmap of its own.
fn as_plan(executed: &[Vec<f64>], start: usize, speed: f64) -> (Roadmap, Plan) {
    let dof = executed[0].len();
    let flat: Vec<f64> = executed.iter().flatten().copied().collect();
    let n = executed.len() as u32;
    let adjacency: Vec<Vec<u32>> = (0..n).map(|i| vec![(i + 1).min(n - 1)]).collect();
    let roadmap = Roadmap::new(dof, flat, &adjacency, speed).expect("a path of configurations");
    let plan = Plan::new(
        (0..n)
            .map(|i| Waypoint {
                vertex: i,
                time: start + i as usize,
            })
            .collect(),
    );
    (roadmap, plan)
}

/// What a session executed, run to its end against `truth`'s predictions (a revision every
/// `every` steps and at the events, as the scenario runs it; none with `every` 0).
fn executed(session: &mut Session, truth: &Truth, every: usize, until: usize) -> Vec<Vec<f64>> {
    let events = truth.events();
    while session.step() < until {
        let t = session.step();
        if every > 0 && t > 0 && (t.is_multiple_of(every) || events.contains(&t)) {
            let world = Arc::new(truth.predicted_world(t).expect("a prediction"));
            session.revise(t, world).expect("a revision now");
        }
        if session.arrived() && every > 0 {
            break;
        }
        session.advance();
    }
    session.executed().to_vec()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/figures/replanning".into())
        .into();
    let kind: DeviationKind = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "speed".into())
        .parse()?;
    let config = GeneratorConfig {
        time_model: Some(TimeModel::Continuous),
        ..GeneratorConfig::default()
    };
    let generator = dynaplan_testkit::generator_with("2arms", config);
    let replanner = Replanner::new(Arc::new(LazySipp), ReplanConfig::default());
    for i in 0..200 {
        let instance = dynaplan_testkit::accepted(&generator, problem_seed(2036, i), false);
        let (problem, world) = (&instance.problem, &instance.world);
        let truth = Truth::draw(world, kind, problem_seed(0, i));
        let outcome = run_scenario(
            problem,
            world,
            &truth,
            &replanner,
            &ScenarioConfig::default(),
        )?;
        if !(outcome.replanning.success() && outcome.plan_once.collision.is_some()) {
            continue;
        }
        let true_world: World = truth.true_world()?;
        let until = true_world.horizon();
        let mut session = replanner.start(problem, world.clone())?;
        let once = executed(&mut session.clone(), &truth, 0, until);
        let replanned = executed(&mut session, &truth, 5, 4 * until);
        std::fs::create_dir_all(&out)?;
        let start = problem.start_time();
        for (name, path, what) in [
            ("replanned", &replanned, "replanned every 5 steps"),
            ("plan-once", &once, "the first plan followed blindly"),
        ] {
            let (roadmap, plan) = as_plan(path, start, world.speed());
            let title = format!(
                "2arms problem {i}, obstacle {} off its prediction: {what}",
                kind.name()
            );
            let options = RenderOptions {
                snapshots: 6,
                title: title.clone(),
                ..RenderOptions::default()
            };
            std::fs::write(
                out.join(format!("{name}.svg")),
                render_svg(&true_world, &roadmap, &plan, &options)?,
            )?;
            std::fs::write(
                out.join(format!("{name}.html")),
                render_html(&true_world, &roadmap, &plan, &title, 320.0)?,
            )?;
        }
        std::fs::write(
            out.join("index.html"),
            "<!doctype html><meta charset=utf-8><title>replanned beside plan once</title>\
             <div style=\"display:flex;gap:8px\">\
             <iframe src=\"replanned.html\" width=\"49%\" height=\"520\"></iframe>\
             <iframe src=\"plan-once.html\" width=\"49%\" height=\"520\"></iframe></div>\n",
        )?;
        println!(
            "problem {i}: plan once touches the true obstacle at step {:.2}; replanning arrives at \
             step {} untouched (the omniscient SIPP at {:?}); wrote {}",
            outcome.plan_once.collision.unwrap_or(f64::NAN),
            outcome.replanning.arrival.unwrap_or(0),
            outcome.omniscient_arrival,
            out.display()
        );
        return Ok(());
    }
    Err("no problem of the first 200 shows the difference".into())
}
