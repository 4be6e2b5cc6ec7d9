//! One module per subcommand, plus the shared argument parsers.

pub mod demo;
pub mod envs;
pub mod eval;
pub mod generate;
pub mod interop;
pub mod plan;
pub mod progress;
pub mod robot;
pub mod scene;

/// `println!` that returns the write error instead of panicking (a closed pipe ends the
/// command quietly; see `main`).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}
pub(crate) use outln;

/// Any error a command reports: printed as one line.
pub type CmdResult = Result<(), Box<dyn std::error::Error>>;

/// Prints a value as pretty JSON on stdout.
pub fn print_json(value: &impl serde::Serialize) -> CmdResult {
    outln!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Parses `NAME=VALUE` pairs of frozen joints.
pub fn parse_frozen(
    specs: &[String],
) -> Result<std::collections::BTreeMap<String, f64>, Box<dyn std::error::Error>> {
    let mut out = std::collections::BTreeMap::new();
    for s in specs {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| format!("--freeze `{s}` is not of the form JOINT=VALUE"))?;
        out.insert(name.to_string(), dynaplan_robot::pose::parse_scalar(value)?);
    }
    Ok(out)
}

/// The planner called `name`, or an error listing the known names.
pub fn planner_named(
    name: &str,
) -> Result<Box<dyn dynaplan_core::Planner>, Box<dyn std::error::Error>> {
    dynaplan_sipp::planner_by_name(name).ok_or_else(|| {
        format!(
            "unknown planner `{name}` (known: {})",
            dynaplan_sipp::PLANNER_NAMES.join(", ")
        )
        .into()
    })
}
