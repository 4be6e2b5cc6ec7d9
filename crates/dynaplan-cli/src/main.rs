//! `dynaplan`: the command-line tool of the dynaplan workspace.
//!
//! Thin by design: argument parsing and printing only; the work is done by the library crates.
//! JSON goes to stdout; an error is one readable line on stderr and a non-zero exit status.

mod commands;

use clap::{Parser, Subcommand};

/// Motion planning for robot arms among moving obstacles.
#[derive(Parser)]
#[command(name = "dynaplan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the environment presets.
    Envs(commands::envs::EnvsArgs),
    /// Inspect a robot or measure distances between two copies of it.
    #[command(subcommand)]
    Robot(commands::robot::RobotCommand),
    /// Check a scene file (a world and the configurations and motions to check in it).
    #[command(subcommand)]
    Scene(commands::scene::SceneCommand),
    /// Draw a problem set for an environment preset.
    Generate(commands::generate::GenerateArgs),
    /// Plan one problem of a set.
    Plan(commands::plan::PlanArgs),
    /// Run planners over a problem set and report success, path time and checks.
    Eval(commands::eval::EvalArgs),
    /// Execute plans while the obstacles' predictions are revised, against a simulated truth.
    Replan(commands::replan::ReplanArgs),
    /// Train GNN-TE by imitation of SIPP on a problem set, then DAgger.
    Train(commands::train::TrainArgs),
    /// Draw the paper's overall-performance figure from evaluation reports.
    Plot(commands::plot::PlotArgs),
    /// Draw one planner's plan of one problem as SVG snapshots.
    Render(commands::render::RenderArgs),
    /// Join shards of a problem set, or run logs of a sharded evaluation.
    Merge(commands::merge::MergeArgs),
    /// Write one problem of a set as plain JSON.
    Export(commands::interop::ExportArgs),
    /// Build a problem set from problem JSON files.
    Import(commands::interop::ImportArgs),
    /// The first thing to run: inspect a shipped robot and check a shipped scene.
    Demo(commands::demo::DemoArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Envs(a) => commands::envs::run(a),
        Command::Robot(c) => commands::robot::run(c),
        Command::Scene(c) => commands::scene::run(c),
        Command::Demo(a) => commands::demo::run(a),
        Command::Generate(a) => commands::generate::run(a),
        Command::Train(a) => commands::train::run(a),
        Command::Merge(a) => commands::merge::run(a),
        Command::Render(a) => commands::render::run(a),
        Command::Plot(a) => commands::plot::run(a),
        Command::Plan(a) => commands::plan::run(a),
        Command::Eval(a) => commands::eval::run(a),
        Command::Replan(a) => commands::replan::run(a),
        Command::Export(a) => commands::interop::export(a),
        Command::Import(a) => commands::interop::import(a),
    };
    if let Err(e) = result {
        if e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        {
            return;
        }
        let line = one_line(&e.to_string());
        eprintln!("dynaplan: error: {line}");
        let code = e
            .downcast_ref::<commands::plan::PlanFailed>()
            .map_or(1, |f| f.code);
        std::process::exit(code);
    }
}

/// An error message as one readable line: newlines become spaces, and a message longer than
/// 1000 characters (one that echoes a huge argument, say) keeps its first 500 and last 200.
fn one_line(message: &str) -> String {
    let line = message.replace('\n', " ");
    let chars: Vec<char> = line.chars().collect();
    if chars.len() <= 1000 {
        return line;
    }
    let head: String = chars[..500].iter().collect();
    let tail: String = chars[chars.len() - 200..].iter().collect();
    format!(
        "{head} … [{} characters left out] … {tail}",
        chars.len() - 700
    )
}
