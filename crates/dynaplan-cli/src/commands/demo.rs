//! `dynaplan demo`: inspect the shipped robots, check the shipped scenes, and plan one problem
//! of each of two environments with every planner (GNN-TE with the shipped model).

use std::sync::Arc;

use clap::Args;
use dynaplan_core::{run_planner, validate_plan};
use dynaplan_robot::{UrdfOptions, load_arm};
use dynaplan_scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemGenerator, fixtures::fixture, problem_seed,
};
use nalgebra::Isometry3;

use super::scene::{check_scene, print_report};
use super::{CmdResult, outln};

/// Arguments of `dynaplan demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// Where `demo.svg` and `demo.html` (pictures of the 2arms plan) go.
    #[arg(long, default_value = ".")]
    out_dir: std::path::PathBuf,
    #[command(flatten)]
    world: super::WorldArgs,
}

/// Runs the demo.
pub fn run(args: DemoArgs) -> CmdResult {
    for urdf in [
        "robots/planar_2dof/planar_2dof.urdf",
        "robots/kuka_iiwa/model.urdf",
    ] {
        let path = fixture(urdf);
        let arm = load_arm(&path, &UrdfOptions::default())?;
        let poses = arm.forward_kinematics(&vec![0.0; arm.dof()], &Isometry3::identity())?;
        let tip = poses.last().expect("a chain has a link").translation.vector;
        outln!(
            "robot `{}` ({}): {} DoF, {} links, {} collision shapes, tip at q = 0: ({:.3}, {:.3}, {:.3})",
            arm.name(),
            path.display(),
            arm.dof(),
            arm.chain().link_count(),
            arm.shape_count(),
            tip.x,
            tip.y,
            tip.z
        );
    }
    for scene in ["scenes/2arms_crossing.toml", "scenes/kuka7_cuboids.toml"] {
        let path = fixture(scene);
        outln!("\nscene {}:", path.display());
        print_report(&check_scene(&path)?)?;
    }
    let library = Arc::new(ArmLibrary::new());
    for env in ["2arms", "kuka7"] {
        let generator = ProblemGenerator::new(
            Environment::load(env, &library)?,
            GeneratorConfig {
                time_model: args.world.time_model,
                clearance: args.world.clearance,
                ..GeneratorConfig::default()
            },
            library.clone(),
        )?;
        let accept = dynaplan_eval::acceptance(false);
        let (spec, instance) = generator.generate_one(problem_seed(0, 0), &accept)?;
        outln!(
            "\nplanning in {env} ({} time model): {} roadmap vertices, start and goal {:.3} rad \
             apart (seed {})",
            instance.problem.checker().time_model().name(),
            instance.problem.roadmap().len(),
            dynaplan_core::cspace::distance(
                instance.problem.roadmap().vertex(spec.start),
                instance.problem.roadmap().vertex(spec.goal)
            ),
            spec.seed
        );
        let registry = dynaplan::planners();
        let names = registry
            .names()
            .into_iter()
            .filter(|n| !["brute-force", "brute-force-waits", "gnn-te-bc"].contains(n));
        // the plan drawn: the learned planner's when it has one, else SIPP's
        let mut drawn: Option<(String, dynaplan_core::Plan, u64)> = None;
        for name in names {
            let settings = super::ModelArgs::default().settings(env);
            let planner = match registry.make(name, &settings) {
                Ok(p) => p,
                // the learned planners need the shipped model; say so and go on
                Err(e) if dynaplan_gnn::LEARNED_PLANNERS.contains(&name) => {
                    outln!("  {name:<14} skipped: {e}");
                    continue;
                }
                Err(e) => return Err(e.into()),
            };
            let out = run_planner(planner.as_ref(), &instance.problem);
            if let Ok(plan) = &out.result {
                let better = drawn.as_ref().is_none_or(|(n, _, _)| n == "sipp");
                if (name == "sipp" || name == "gnn-te") && better {
                    drawn = Some((name.to_string(), plan.clone(), out.stats.collision_checks));
                }
            }
            let verdict = match &out.result {
                Ok(plan) => match validate_plan(&instance.problem, plan) {
                    Ok(()) => format!(
                        "arrives at step {} (valid)",
                        plan.arrival_time().unwrap_or(0)
                    ),
                    Err(v) => format!("INVALID PLAN: {v}"),
                },
                Err(f) => format!("fails: {f}"),
            };
            outln!(
                "  {name:<14} {verdict:<28} {:>7} collision checks {:>6} edge checks {:>6} \
                 interval checks {:>8.2} ms",
                out.stats.collision_checks,
                out.stats.edge_checks,
                out.stats.interval_checks,
                out.stats.wall_ms
            );
        }
        if let (Some((name, plan, checks)), "2arms") = (drawn, env) {
            let title = format!(
                "{env} demo problem — {name}: arrival at step {}, {checks} collision checks",
                plan.arrival_time().unwrap_or(0)
            );
            let options = dynaplan_viz::RenderOptions {
                title: title.clone(),
                ..dynaplan_viz::RenderOptions::default()
            };
            let roadmap = instance.problem.roadmap();
            std::fs::create_dir_all(&args.out_dir)?;
            let (svg, html) = (
                args.out_dir.join("demo.svg"),
                args.out_dir.join("demo.html"),
            );
            std::fs::write(
                &svg,
                dynaplan_viz::render_svg(&instance.world, roadmap, &plan, &options)?,
            )?;
            std::fs::write(
                &html,
                dynaplan_viz::render_html(&instance.world, roadmap, &plan, &title, 360.0)?,
            )?;
            outln!(
                "  pictures of the {name} plan: {} (snapshots), {} (animation; open in a browser)",
                svg.display(),
                html.display()
            );
        }
    }
    Ok(())
}
