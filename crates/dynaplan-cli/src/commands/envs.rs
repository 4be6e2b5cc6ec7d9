//! `dynaplan envs`: the environment presets and their sizes.

use clap::Args;
use dynaplan_scenario::{ArmLibrary, Environment, preset::known_environments};
use serde::Serialize;

use super::{CmdResult, outln, print_json};

/// Arguments of `dynaplan envs`.
#[derive(Args)]
pub struct EnvsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct EnvSummary {
    name: String,
    dof: usize,
    obstacle_arms: usize,
    token_size: usize,
    description: String,
}

/// Runs the command.
pub fn run(args: EnvsArgs) -> CmdResult {
    let library = ArmLibrary::new();
    let mut rows = Vec::new();
    for name in known_environments() {
        let env = Environment::load(&name, &library)?;
        rows.push(EnvSummary {
            name: env.name().to_string(),
            dof: env.dof(),
            obstacle_arms: env.obstacle_arms().len(),
            token_size: env.token_size(),
            description: env.preset().description.clone(),
        });
    }
    if args.json {
        return print_json(&rows);
    }
    outln!(
        "{:<10} {:>4} {:>9} {:>6}  description",
        "name",
        "dof",
        "obstacles",
        "token"
    );
    for r in rows {
        outln!(
            "{:<10} {:>4} {:>9} {:>6}  {}",
            r.name,
            r.dof,
            r.obstacle_arms,
            r.token_size,
            r.description
        );
    }
    Ok(())
}
