//! `dynaplan generate`: draw a problem set for an environment preset.

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use dynaplan_roadmap::Connection;
use dynaplan_scenario::{
    ArmLibrary, Environment, GeneratorConfig, ProblemDistribution, ProblemGenerator,
    ProblemSetWriter, SetHeader, TrajectoryShape, WorkspaceIk,
};

use super::{CmdResult, outln, progress};

/// Arguments of `dynaplan generate`.
#[derive(Args)]
pub struct GenerateArgs {
    /// Environment preset name (see `dynaplan envs`) or preset file.
    #[arg(long)]
    env: String,
    /// Number of problems.
    #[arg(long, default_value_t = 100)]
    count: usize,
    /// Seed of the set (problem i is drawn from a seed derived from it and i).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Keep only problems Dijkstra-H fails and SIPP solves (the paper's hard set).
    #[arg(long)]
    hard: bool,
    /// Roadmap samples besides start and goal.
    #[arg(long, default_value_t = 1000)]
    vertices: usize,
    /// Nearest neighbours per vertex (default 50; not with `--radius`).
    #[arg(long)]
    k: Option<usize>,
    /// Connect all pairs within this radius instead of k nearest neighbours.
    #[arg(long)]
    radius: Option<f64>,
    /// Reject roadmap samples that touch a static cuboid (the iiwa presets and 3arms do).
    #[arg(long)]
    reject_static: bool,
    /// Reject roadmap samples that touch an obstacle arm at its last pose (the iiwa presets and
    /// 3arms do).
    #[arg(long)]
    reject_final_obstacles: bool,
    /// How starts, goals and obstacle trajectories are drawn: `uniform` (uniform in joint space,
    /// the planar presets' way) or `workspace-ik` (the reference's iiwa generator, the iiwa
    /// presets' way); default: the preset's.
    #[arg(long, value_name = "NAME")]
    generator: Option<String>,
    /// Obstacle trajectories through this many random waypoints instead of straight lines.
    #[arg(long)]
    waypoints: Option<usize>,
    /// Draws per problem before giving up (default: 1000, or 100000 with --hard, where most
    /// draws are easy for Dijkstra-H).
    #[arg(long)]
    max_attempts: Option<u32>,
    /// Output problem-set file. An existing set with the same settings is resumed.
    #[arg(long)]
    out: PathBuf,
    /// Generate only slice I of N of the set (`I/N`, from 0), for a cluster's job array;
    /// `dynaplan merge` joins the slices into the set one job would have made.
    #[arg(long)]
    shard: Option<String>,
    /// Replace an existing file instead of resuming it.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    world: super::WorldArgs,
}

/// Runs `dynaplan generate`.
pub fn run(a: GenerateArgs) -> CmdResult {
    let library = Arc::new(ArmLibrary::new());
    let env = Environment::load(&a.env, &library)?;
    let distribution = match a.generator.as_deref() {
        None => None,
        Some("uniform") => Some(ProblemDistribution::Uniform),
        Some("workspace-ik") => Some(ProblemDistribution::WorkspaceIk(
            match &env.preset().problems {
                ProblemDistribution::WorkspaceIk(p) => p.clone(),
                ProblemDistribution::Uniform => WorkspaceIk::default(),
            },
        )),
        Some(other) => {
            return Err(
                format!("unknown generator `{other}` (known: uniform, workspace-ik)").into(),
            );
        }
    };
    let config = GeneratorConfig {
        samples: a.vertices,
        connection: match (a.radius, a.k) {
            (Some(_), Some(_)) => {
                return Err(
                    "--radius and --k are two ways to connect the roadmap; give one".into(),
                );
            }
            (Some(radius), None) => Connection::RDisc { radius },
            (None, k) => Connection::Knn { k: k.unwrap_or(50) },
        },
        reject_static: a.reject_static,
        reject_final_obstacles: a.reject_final_obstacles,
        distribution,
        time_model: a.world.time_model,
        clearance: a.world.clearance,
        trajectory: match a.waypoints {
            Some(segments) => TrajectoryShape::Waypoints { segments },
            None => TrajectoryShape::Straight,
        },
        max_attempts: a
            .max_attempts
            .unwrap_or(if a.hard { 100_000 } else { 1000 }),
        ..GeneratorConfig::default()
    };
    let header = SetHeader {
        env: env.name().to_string(),
        set_seed: Some(a.seed),
        hard: a.hard,
        generator: Some(config.clone()),
        preset: Some({
            let mut p = env.preset().clone();
            p.map_paths(&|p| dynaplan_scenario::fixtures::to_portable(p));
            p
        }),
        created_by: format!("dynaplan {}", env!("CARGO_PKG_VERSION")),
        shard: a
            .shard
            .as_deref()
            .map(|s| dynaplan_scenario::Shard::parse(s, a.count))
            .transpose()?,
    };
    let range = header.shard.map_or(0..a.count, |s| s.range());
    let generator = ProblemGenerator::new(env, config, library)?;
    let (mut writer, mut done) = if a.out.exists() && !a.force {
        let (writer, set) = ProblemSetWriter::resume(&a.out)?;
        let mut theirs = set.header.clone();
        theirs.created_by.clone_from(&header.created_by);
        if theirs != header {
            return Err(format!(
                "{} holds a set made with other settings; pass --force to replace it",
                a.out.display()
            )
            .into());
        }
        let n = set.len();
        (writer, range.start + n)
    } else {
        (ProblemSetWriter::create(&a.out, &header)?, range.start)
    };
    if done > range.end {
        return Err(format!(
            "{} already holds {} problems, more than the {} asked for",
            a.out.display(),
            done - range.start,
            range.len()
        )
        .into());
    }
    let accept = dynaplan_eval::acceptance(a.hard);
    let label = format!(
        "generating {}{}",
        header.env,
        if a.hard { " (hard)" } else { "" }
    );
    let pb = progress::bar(range.len(), &label, a.quiet);
    pb.set_position((done - range.start) as u64);
    // chunks keep the file in index order and lose at most one chunk when interrupted
    let chunk = 4 * rayon::current_num_threads().max(1);
    while done < range.end {
        let end = (done + chunk).min(range.end);
        let base = done - range.start;
        let specs = generator.generate(a.seed, done..end, &accept, &|n| {
            pb.set_position((base + n) as u64)
        })?;
        for s in &specs {
            writer.write(s)?;
        }
        done = end;
    }
    pb.finish_and_clear();
    outln!("wrote {} problems to {}", writer.len(), a.out.display());
    Ok(())
}
