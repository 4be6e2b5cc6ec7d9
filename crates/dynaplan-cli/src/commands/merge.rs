//! `dynaplan merge`: join the slices of a sharded job array — problem-set shards
//! (`generate --shard`) into the whole set, or run logs (`eval --shard --runs`) into the whole
//! evaluation (or the evaluation of some of its planners).

use std::path::PathBuf;

use clap::Args;
use dynaplan_eval::RunLog;
use dynaplan_scenario::{ProblemSet, ProblemSetWriter, merge_shards};

use super::{CmdResult, outln, print_json, read_json};

/// Arguments of `dynaplan merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Problem-set shards, or run logs (JSON), all of one set, in any order.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Where the merged set (required for sets) or the merged run log goes.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Random groups the success-rate deviation is computed over (run logs).
    #[arg(long, default_value_t = 5)]
    groups: usize,
    /// Seed of the grouping (run logs).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print the merged evaluation as JSON instead of a table (run logs).
    #[arg(long)]
    json: bool,
    /// Report only these comma-separated planners of the run logs, their common successes
    /// among themselves (as an evaluation of them alone would report).
    #[arg(long, value_delimiter = ',')]
    planners: Option<Vec<String>>,
}

/// Whether `path` starts like a problem-set file.
fn is_problem_set(path: &std::path::Path) -> std::io::Result<bool> {
    use std::io::Read as _;
    let mut magic = [0u8; 18];
    let mut file = std::fs::File::open(path)?;
    let n = file.read(&mut magic)?;
    Ok(n == magic.len() && &magic == dynaplan_scenario::file::MAGIC)
}

/// Runs `dynaplan merge`.
pub fn run(a: MergeArgs) -> CmdResult {
    if a.groups == 0 {
        return Err("--groups must be at least 1".into());
    }
    if let Some(out) = &a.out {
        let inputs: Vec<&std::path::Path> = a.inputs.iter().map(|p| p.as_path()).collect();
        super::output::check_output(out, &inputs)?;
    }
    let sets = a
        .inputs
        .iter()
        .map(|p| is_problem_set(p).map_err(|e| format!("{}: {e}", p.display())))
        .collect::<Result<Vec<bool>, String>>()?;
    if sets.iter().all(|&s| s) {
        let out = a
            .out
            .as_ref()
            .ok_or("merging problem sets needs --out FILE")?;
        let shards = a
            .inputs
            .iter()
            .map(|p| ProblemSet::read(p))
            .collect::<Result<Vec<_>, _>>()?;
        let (header, problems) = merge_shards(&shards)?;
        let temp = super::output::temporary(out);
        let mut writer = ProblemSetWriter::create(&temp, &header)?;
        for p in &problems {
            writer.write(p)?;
        }
        let written = writer.len();
        drop(writer);
        super::output::commit(&temp, out)?;
        outln!(
            "merged {} shards: {written} problems to {}",
            shards.len(),
            out.display()
        );
        return Ok(());
    }
    if sets.iter().any(|&s| s) {
        return Err("give either problem-set shards or run logs, not both".into());
    }
    let logs = a
        .inputs
        .iter()
        .map(|p| read_json::<RunLog>(p, "a run log"))
        .collect::<Result<Vec<_>, String>>()?;
    let mut merged = RunLog::merge(logs)?;
    if let Some(planners) = &a.planners {
        merged = merged.select(planners)?;
    }
    if let Some(out) = &a.out {
        super::output::write_file(out, serde_json::to_string(&merged)?)?;
    }
    let report = merged.summarise(a.groups, a.seed);
    if a.json {
        return print_json(&report);
    }
    outln!("{}", dynaplan_eval::table::render(&report).trim_end());
    Ok(())
}
