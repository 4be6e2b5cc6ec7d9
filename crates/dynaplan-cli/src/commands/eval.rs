//! `dynaplan eval`: run planners over a problem set and report the paper's metrics.

use std::path::PathBuf;

use clap::Args;
use dynaplan_scenario::{ArmLibrary, ProblemSet};

use super::{CmdResult, outln, planner_named, print_json, progress};

/// Arguments of `dynaplan eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// Problem-set file.
    #[arg(long)]
    problems: PathBuf,
    /// Comma-separated planners (`--help` lists them).
    #[arg(
        long,
        default_value = "sipp,lazy-sipp,dijkstra-h,dijkstra-h-bt",
        value_delimiter = ',',
        long_help = super::planner_help()
    )]
    planners: Vec<String>,
    /// Random groups the success-rate deviation is computed over.
    #[arg(long, default_value_t = 5)]
    groups: usize,
    /// Seed of the grouping.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Evaluate only the first N problems.
    #[arg(long)]
    limit: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write the runs as an OMPL benchmark log (for `ompl_benchmark_statistics.py` and
    /// Planner Arena).
    #[arg(long)]
    ompl_log: Option<PathBuf>,
    /// Also draw the paper's overall-performance figure of this evaluation (SVG).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Evaluate only slice I of N of the set's problems (`I/N`, from 0), for a cluster's job
    /// array; write `--runs` and join the slices with `dynaplan merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Also write every run (planner × problem) as JSON, for `dynaplan merge`.
    #[arg(long)]
    runs: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also check every valid plan between the steps at this many instants per step (an
    /// independent sampled check; the table's "between" column counts the plans that collide).
    #[arg(long, value_name = "N")]
    substeps: Option<usize>,
    /// Evaluate the whole problems of a set cut off inside a record (an interrupted
    /// `generate`) instead of refusing it.
    #[arg(long)]
    allow_truncated: bool,
    #[command(flatten)]
    models: super::ModelArgs,
    #[command(flatten)]
    world: super::WorldArgs,
}

/// Runs `dynaplan eval`.
pub fn run(a: EvalArgs) -> CmdResult {
    if a.groups == 0 {
        return Err("--groups must be at least 1".into());
    }
    for out in [&a.runs, &a.ompl_log, &a.plot].into_iter().flatten() {
        super::output::check_output(out, &[&a.problems])?;
    }
    let mut set = if a.allow_truncated {
        let set = ProblemSet::read_readable(&a.problems)?;
        if set.truncated_bytes > 0 {
            eprintln!(
                "{}: cut off inside record {}; evaluating the {} whole problems before it",
                a.problems.display(),
                set.len(),
                set.len()
            );
        }
        set
    } else {
        ProblemSet::read(&a.problems)?
    };
    let planners = a
        .planners
        .iter()
        .map(|n| planner_named(n, &set.header.env, &a.models))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(n) = a.limit {
        set.problems.truncate(n);
    }
    // where these problems sit in the whole set (a shard file, or a slice asked for here)
    let (mut first, mut total) = set
        .header
        .shard
        .map_or((0, set.len()), |s| (s.range().start, s.total));
    if let Some(spec) = &a.shard {
        if set.header.shard.is_some() {
            return Err(format!("{} is a shard already", a.problems.display()).into());
        }
        let range = dynaplan_scenario::Shard::parse(spec, set.len())?.range();
        (first, total) = (range.start, set.len());
        set.problems = set.problems[range].to_vec();
    }
    if set.is_empty() {
        let is_shard = set.header.shard.is_some() || a.shard.is_some();
        if !is_shard {
            return Err(format!("{} holds no problem", a.problems.display()).into());
        }
        // an empty shard (more shards than problems) is a job with nothing to do: its run
        // log still merges with the others
        if let Some(path) = &a.runs {
            let log = dynaplan_eval::RunLog {
                env: set.header.env.clone(),
                planners: a.planners.clone(),
                total,
                first,
                optimal: Vec::new(),
                runs: vec![Vec::new(); a.planners.len()],
            };
            super::output::write_file(path, serde_json::to_string(&log)?)?;
        }
        outln!("this shard of {total} problems holds none (it starts at problem {first})");
        return Ok(());
    }
    for spec in &mut set.problems {
        a.world.apply(spec);
    }
    let library = ArmLibrary::new();
    let instances = dynaplan_eval::load_instances(&set, &library)?;
    let problems: Vec<_> = instances.iter().map(|i| i.problem.clone()).collect();
    let pb = progress::bar(problems.len(), "evaluating", a.quiet);
    let started = std::time::SystemTime::now();
    let tick = |n: usize| pb.set_position(n as u64);
    let runs = match a.substeps {
        Some(n) => dynaplan_eval::run_all_checked(&instances, &planners, n, &tick),
        None => dynaplan_eval::run_all(&problems, &planners, &tick),
    };
    pb.finish_and_clear();
    let optimal = dynaplan_eval::optimal_durations(&set.problems, &a.planners, &runs);
    if let Some(path) = &a.ompl_log {
        let experiment = dynaplan_eval::OmplExperiment {
            name: a
                .problems
                .file_stem()
                .map_or(set.header.env.clone(), |s| s.to_string_lossy().into_owned()),
            host: std::env::var("HOSTNAME")
                .ok()
                .or_else(|| std::fs::read_to_string("/etc/hostname").ok())
                .unwrap_or_default()
                .trim()
                .to_string(),
            date: dynaplan_eval::ompl::utc_date(
                started
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs()),
            ),
            setup: format!(
                "dynaplan eval of {}: {} problems of environment {} (hard: {}), planners {}",
                a.problems.display(),
                problems.len(),
                set.header.env,
                set.header.hard,
                a.planners.join(", ")
            ),
            seed: set.header.set_seed.unwrap_or(0),
            total_seconds: started.elapsed().map_or(0.0, |d| d.as_secs_f64()),
            first_problem: first,
        };
        let mut log = Vec::new();
        dynaplan_eval::write_ompl_log(&mut log, &experiment, &a.planners, &runs, &optimal)?;
        super::output::write_file(path, log)?;
    }
    let log = dynaplan_eval::RunLog {
        env: set.header.env.clone(),
        planners: a.planners.clone(),
        total,
        first,
        optimal,
        runs,
    };
    if let Some(path) = &a.runs {
        super::output::write_file(path, serde_json::to_string(&log)?)?;
    }
    let report = log.summarise(a.groups, a.seed);
    if let Some(path) = &a.plot {
        let title = format!("{} ({} problems)", report.env, report.problems);
        super::output::write_file(
            path,
            dynaplan_viz::plot_reports(std::slice::from_ref(&report), &title)?,
        )?;
    }
    if a.json {
        return print_json(&report);
    }
    outln!("{}", dynaplan_eval::table::render(&report).trim_end());
    Ok(())
}
