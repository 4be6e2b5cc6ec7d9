//! `dynaplan replan`: execute plans while the obstacles' predictions are revised, against a
//! simulated truth that deviates from them (their speed off by up to ±30%, a stop, a new goal,
//! a random walk), and compare with the plan-once baseline and the omniscient SIPP.
//!
//! Per deviation kind, over the set's problems: the omniscient SIPP's solved count, the
//! replanner's successes and collisions with the true obstacles (the independent sampled
//! check), the plan-once baseline's, arrival against the omniscient optimum, and the revision
//! latency (every revision, and those that replanned: p50 and p99, one thread). `--runs`
//! writes every scenario as a JSON line as it finishes, so an interrupted run keeps what it did.

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use dynaplan_core::Problem;
use dynaplan_replan::{
    DeviationKind, ReplanConfig, Replanner, ScenarioConfig, Summary, Truth, run_scenario,
};
use dynaplan_robot::World;
use dynaplan_scenario::{ArmLibrary, ProblemSet, problem_seed};
use serde::Serialize;

use super::{CmdResult, outln, planner_named, print_json, progress};

/// Arguments of `dynaplan replan`.
#[derive(Args)]
pub struct ReplanArgs {
    /// Problem-set file.
    #[arg(long, required_unless_present = "scene", conflicts_with = "scene")]
    problems: Option<PathBuf>,
    /// A scene file with a `[plan]` section instead: its one problem against `--truths`
    /// truths drawn per deviation kind (the scene's obstacle arms deviate; its moving shapes
    /// keep to their keyframes).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Truths drawn per deviation kind for `--scene`.
    #[arg(long, default_value_t = 20)]
    truths: usize,
    /// Only the first N problems.
    #[arg(long)]
    limit: Option<usize>,
    /// Comma-separated deviation kinds (speed, stop, new-goal, random-walk).
    #[arg(
        long,
        default_value = "speed,stop,new-goal,random-walk",
        value_delimiter = ','
    )]
    deviations: Vec<DeviationKind>,
    /// The planner that plans and replans (`--help` of `plan` lists them).
    #[arg(long, default_value = "lazy-sipp")]
    planner: String,
    /// A revision every this many steps (besides the revision events).
    #[arg(long, default_value_t = 5)]
    every: usize,
    /// No revision at the events (a stop, a start again, a new goal): every `--every` steps
    /// only.
    #[arg(long)]
    no_events: bool,
    /// Seed of the truths drawn (problem i's is derived from it and i).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Instants per step interval of the independent check against the truth.
    #[arg(long, default_value_t = 20)]
    substeps: usize,
    /// Roadmap vertices a mid-edge configuration is joined to when replanning.
    #[arg(long, default_value_t = 10)]
    neighbours: usize,
    /// The most search states a revision's searches to the goal may expand (and its searches
    /// for a refuge as many again): a bound on the latency, at the cost of completeness.
    #[arg(long, value_name = "STATES")]
    search_budget: Option<u64>,
    /// The most wall time one revision may take (milliseconds): its searches stop there, the
    /// robot keeping its old schedule while that is free (else holding) and revising again at
    /// the next step. A bound on the latency, at the cost of completeness.
    #[arg(long, value_name = "MS")]
    deadline: Option<f64>,
    /// Replan a broken schedule with the planner straight away, without first retiming its
    /// path (its waits and arrival times searched again on the path alone).
    #[arg(long)]
    no_retime: bool,
    /// With --deadline: a search cut short goes on at the next steps' revisions from where it
    /// stopped (the robot led along its old schedule, or holding, meanwhile) instead of
    /// starting over at each step.
    #[arg(long)]
    resume: bool,
    /// Carry nothing from one revision to the next: no schedule steps found free, no checks
    /// of the searches, no searches that found no plan (the same revisions, found later; for
    /// comparisons).
    #[arg(long)]
    forget: bool,
    /// Metres of extra clearance the predictions keep around every obstacle arm (a margin for
    /// their error; the truth is judged without it).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "METRES",
        allow_negative_numbers = true
    )]
    margin: f64,
    /// Predictions as sets: each arm kept clear of within the error its prediction knows it
    /// has (a random walk's reachable box, growing with how far ahead it reaches), grown for
    /// at most this many steps ahead (`all`: as far as it reaches).
    #[arg(long, value_name = "STEPS|all", value_parser = parse_lookahead)]
    spread: Option<Lookahead>,
    /// Write every scenario's outcome as a JSON line, as it finishes.
    #[arg(long)]
    runs: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    models: super::ModelArgs,
    #[command(flatten)]
    world: super::WorldArgs,
}

/// How far ahead a prediction's spread grows (`None`: all the way).
#[derive(Debug, Clone, Copy)]
struct Lookahead(Option<usize>);

impl std::fmt::Display for Lookahead {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            None => write!(f, "all"),
            Some(n) => write!(f, "{n}"),
        }
    }
}

fn parse_lookahead(s: &str) -> Result<Lookahead, String> {
    if s == "all" {
        return Ok(Lookahead(None));
    }
    s.parse::<usize>()
        .map(|n| Lookahead(Some(n)))
        .map_err(|_| format!("`{s}` is neither a number of steps nor `all`"))
}

/// One row of the table.
#[derive(Serialize)]
struct Row {
    deviation: DeviationKind,
    #[serde(flatten)]
    summary: Summary,
}

/// One scenario, as `--runs` writes it.
#[derive(Serialize)]
struct RunLine<'a> {
    deviation: DeviationKind,
    problem: usize,
    #[serde(flatten)]
    outcome: &'a dynaplan_replan::ScenarioOutcome,
}

/// A problem with its world (the first prediction), as the scenarios run it.
type Scenario = (Problem, Arc<World>);

/// Runs `dynaplan replan`.
pub fn run(a: ReplanArgs) -> CmdResult {
    if a.every == 0 {
        return Err("--every must be at least 1 step".into());
    }
    let deadline = match a.deadline {
        None => None,
        Some(ms) if ms.is_finite() && ms > 0.0 => {
            Some(std::time::Duration::from_secs_f64(ms / 1e3))
        }
        Some(ms) => {
            return Err(
                format!("--deadline {ms} must be a positive number of milliseconds").into(),
            );
        }
    };
    if !(a.margin.is_finite() && a.margin >= 0.0) {
        return Err(format!(
            "--margin {} must be a non-negative number of metres",
            a.margin
        )
        .into());
    }
    let inputs: Vec<&std::path::Path> = a
        .problems
        .iter()
        .chain(&a.scene)
        .map(PathBuf::as_path)
        .collect();
    if let Some(out) = &a.runs {
        super::output::check_output(out, &inputs)?;
    }
    let library = ArmLibrary::new();
    // the problems, each with its world, and what the table calls them
    let (label, planner, cases): (String, Box<dyn dynaplan_core::Planner>, Vec<Scenario>) =
        match (&a.problems, &a.scene) {
            (Some(path), _) => {
                let mut set = ProblemSet::read(path)?;
                if let Some(n) = a.limit {
                    set.problems.truncate(n);
                }
                if set.is_empty() {
                    return Err(format!("{} holds no problem", path.display()).into());
                }
                for spec in &mut set.problems {
                    a.world.apply(spec);
                }
                let instances = dynaplan_eval::load_instances(&set, &library)?;
                (
                    format!("{} ({} problems)", set.header.env, instances.len()),
                    planner_named(&a.planner, &set.header.env, &a.models)?,
                    instances
                        .into_iter()
                        .map(|i| (i.problem, i.world))
                        .collect(),
                )
            }
            (None, Some(path)) => {
                if a.truths == 0 {
                    return Err("--truths must be at least 1".into());
                }
                let case =
                    dynaplan_scenario::Case::from_scene(path, &a.world.overrides(), &library)?;
                if case.world.obstacles().is_empty() {
                    return Err(format!(
                        "{}: the scene has no obstacle arm to deviate",
                        path.display()
                    )
                    .into());
                }
                (
                    format!("{} ({} truths a deviation)", path.display(), a.truths),
                    super::source::planner_for(&a.planner, &case, &a.models)?,
                    vec![(case.problem.clone(), case.world.clone()); a.truths],
                )
            }
            (None, None) => return Err("give --problems or --scene".into()),
        };
    let planner: Arc<dyn dynaplan_core::Planner> = Arc::from(planner);
    let replanner = Replanner::new(
        planner,
        ReplanConfig {
            neighbours: a.neighbours,
            budget: a.search_budget,
            deadline,
            retime: !a.no_retime,
            resume: a.resume,
            remember: !a.forget,
        },
    );
    let config = ScenarioConfig {
        every: a.every,
        on_events: !a.no_events,
        substeps: a.substeps,
    };
    let mut runs = match &a.runs {
        Some(path) => Some(std::io::BufWriter::new(std::fs::File::create(path)?)),
        None => None,
    };
    let mut rows = Vec::new();
    for &kind in &a.deviations {
        let pb = progress::bar(cases.len(), kind.name(), a.quiet);
        let mut outcomes = Vec::with_capacity(cases.len());
        for (i, (problem, world)) in cases.iter().enumerate() {
            let mut truth = Truth::draw(world, kind, problem_seed(a.seed, i)).with_margin(a.margin);
            if let Some(Lookahead(l)) = a.spread {
                truth = truth.with_spread(l);
            }
            let out = run_scenario(problem, world, &truth, &replanner, &config)
                .map_err(|e| format!("problem {i}, deviation {}: {e}", kind.name()))?;
            if let Some(w) = runs.as_mut() {
                serde_json::to_writer(
                    &mut *w,
                    &RunLine {
                        deviation: kind,
                        problem: i,
                        outcome: &out,
                    },
                )?;
                w.write_all(b"\n")?;
                w.flush()?;
            }
            outcomes.push(out);
            pb.set_position(i as u64 + 1);
        }
        pb.finish_and_clear();
        rows.push(Row {
            deviation: kind,
            summary: Summary::of(&outcomes),
        });
    }
    if a.json {
        return print_json(&serde_json::json!({
            "problems": label,
            "planner": a.planner,
            "every": a.every,
            "events": !a.no_events,
            "margin": a.margin,
            "spread": a.spread.map(|l| l.to_string()),
            "rows": rows,
        }));
    }
    outln!(
        "{}, planner {}, a revision every {} steps{}, margin {} m{}",
        label,
        a.planner,
        a.every,
        if a.no_events { "" } else { " and at events" },
        a.margin,
        a.spread
            .map_or(String::new(), |l| format!(", spread over {l} steps ahead"))
    );
    outln!(
        "{:<12} {:>6} {:>13} {:>12} {:>11} {:>10} {:>9} {:>10} {:>13} {:>14} {:>14}",
        "deviation",
        "solved",
        "replanned",
        "collide*",
        "safe-start",
        "plan-once",
        "collide",
        "arrival",
        "replans",
        "latency p50/99",
        "replan p50/99"
    );
    for r in &rows {
        let s = &r.summary;
        outln!(
            "{:<12} {:>6} {:>13} {:>12} {:>11} {:>10} {:>9} {:>10.3} {:>13} {:>6.2}/{:<7.2} {:>6.2}/{:<7.2}",
            r.deviation.name(),
            s.omniscient_solved,
            format!("{} ({:.3})", s.replanning_success, s.success_vs_omniscient),
            format!(
                "{} ({}, {})",
                s.replanning_collisions,
                s.replanning_collisions_solvable,
                s.replanning_collisions_survivable
            ),
            format!("{}/{}", s.replanning_collisions_safe_start, s.safe_starts),
            s.plan_once_success,
            s.plan_once_collisions,
            s.arrival_vs_omniscient,
            format!("{} ({})", s.replans, s.retimed),
            s.latency_p50_ms,
            s.latency_p99_ms,
            s.replan_p50_ms,
            s.replan_p99_ms
        );
    }
    outln!(
        "(collide*: all, and in brackets among the problems the omniscient SIPP solves and \
         among those where some motion avoids the true obstacles; \
         safe-start: collisions among the runs whose first plan kept clear of the whole first \
         prediction, and how many those are; replans: in brackets those that retimed the old \
         path)"
    );
    Ok(())
}
