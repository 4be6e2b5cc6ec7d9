//! `dynaplan plot`: the paper's overall-performance figure from evaluation reports
//! (`dynaplan eval --json`), one group of bars per report (environment).

use std::path::PathBuf;

use clap::Args;
use dynaplan_eval::EvalReport;

use super::{CmdResult, outln, read_json};

/// Arguments of `dynaplan plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// Evaluation reports (`dynaplan eval --json` output), one per environment, in order.
    #[arg(required = true)]
    reports: Vec<PathBuf>,
    /// Title of the figure.
    #[arg(long, default_value = "")]
    title: String,
    /// Where the SVG goes.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `dynaplan plot`.
pub fn run(a: PlotArgs) -> CmdResult {
    let inputs: Vec<&std::path::Path> = a.reports.iter().map(|p| p.as_path()).collect();
    super::output::check_output(&a.out, &inputs)?;
    let reports = a
        .reports
        .iter()
        .map(|p| read_json::<EvalReport>(p, "an evaluation report"))
        .collect::<Result<Vec<_>, String>>()?;
    super::output::write_file(&a.out, dynaplan_viz::plot_reports(&reports, &a.title)?)?;
    outln!("wrote {}", a.out.display());
    Ok(())
}
