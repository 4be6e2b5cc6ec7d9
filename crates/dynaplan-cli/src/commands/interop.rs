//! `dynaplan export` and `dynaplan import`: single problems as plain JSON, for other tools.

use std::path::PathBuf;

use clap::Args;
use dynaplan_scenario::{ArmLibrary, ProblemSet, ProblemSetWriter, ProblemSpec, SetHeader};

use super::{CmdResult, outln};

/// Arguments of `dynaplan export`.
#[derive(Args)]
pub struct ExportArgs {
    /// Problem-set file.
    #[arg(long)]
    problems: PathBuf,
    /// Index of the problem.
    #[arg(long, default_value_t = 0)]
    index: usize,
    /// Write JSON (the only format; the flag is for explicitness).
    #[arg(long)]
    json: bool,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `dynaplan export`.
pub fn export(a: ExportArgs) -> CmdResult {
    if let Some(out) = &a.out {
        super::output::check_output(out, &[&a.problems])?;
    }
    let set = ProblemSet::read(&a.problems)?;
    let spec = set.get(a.index)?.with_explicit_edges(&ArmLibrary::new())?;
    let text = serde_json::to_string_pretty(&spec)?;
    match a.out {
        Some(path) => super::output::write_file(&path, text + "\n")?,
        None => outln!("{text}"),
    }
    Ok(())
}

/// Arguments of `dynaplan import`.
#[derive(Args)]
pub struct ImportArgs {
    /// Problem JSON files (as `dynaplan export` writes them).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output problem-set file.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `dynaplan import`.
pub fn import(a: ImportArgs) -> CmdResult {
    let inputs: Vec<&std::path::Path> = a.files.iter().map(|p| p.as_path()).collect();
    super::output::check_output(&a.out, &inputs)?;
    let library = ArmLibrary::new();
    let mut specs = Vec::new();
    for path in &a.files {
        let text = dynaplan_robot::limits::read_text(path, dynaplan_robot::limits::MAX_TEXT_BYTES)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let mut spec: ProblemSpec =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        // relative paths (other than `@fixtures/…`) are relative to the JSON file
        let dir = path
            .parent()
            .map(std::path::Path::to_path_buf)
            .unwrap_or_default();
        spec.world.map_paths(&|p| {
            if p.is_absolute() || p.starts_with(dynaplan_scenario::fixtures::FIXTURES_PREFIX) {
                p.to_path_buf()
            } else {
                dir.join(p)
            }
        });
        // (instantiating refuses vertices outside the joint limits, as every world does)
        let instance = spec
            .instantiate(&library)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        // the optimum that path time ratios are measured against is SIPP's, never the file's
        let arrival =
            dynaplan_core::run_planner(&dynaplan_sipp::Sipp, &instance.problem).arrival_time();
        if let Some(claimed) = spec.sipp_arrival
            && Some(claimed) != arrival
        {
            return Err(format!(
                "{}: sipp_arrival is {claimed}, but SIPP {} on this problem",
                path.display(),
                match arrival {
                    Some(t) => format!("arrives at step {t}"),
                    None => "finds no plan".into(),
                }
            )
            .into());
        }
        spec.sipp_arrival = arrival;
        spec.make_portable();
        specs.push(spec);
    }
    let env = specs[0].env.clone();
    let header = SetHeader {
        env: if specs.iter().all(|s| s.env == env) {
            env
        } else {
            "mixed".into()
        },
        set_seed: None,
        hard: false,
        generator: None,
        preset: None,
        created_by: format!("dynaplan {} import", env!("CARGO_PKG_VERSION")),
        shard: None,
    };
    let temp = super::output::temporary(&a.out);
    let mut writer = ProblemSetWriter::create(&temp, &header)?;
    for s in &specs {
        writer.write(s)?;
    }
    let written = writer.len();
    drop(writer);
    super::output::commit(&temp, &a.out)?;
    outln!("wrote {written} problems to {}", a.out.display());
    Ok(())
}
