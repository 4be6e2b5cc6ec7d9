//! # dynaplan-eval
//!
//! Measuring planners on problem sets the way the paper does:
//!
//! * [`agreement`]: how often two collision models of an arm agree on placements drawn as an
//!   environment draws them.
//! * [`accept`]: which drawn problems a set keeps (SIPP-solvable; `hard`: also Dijkstra-H fails).
//! * [`run`]: every planner on every problem, in parallel, each plan validated (and, when
//!   asked, checked between the steps by [`fine`]).
//! * [`metrics`]: success rate (± std over groups), path time ratio, checks on common
//!   successes, wall time.
//! * [`table`]: the report as text.
//! * [`load_instances`]: a problem set made concrete.
//!
//! ## Example
//!
//! SIPP and Dijkstra-H on six small 2Arms problems, summarised as the paper's table:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_scenario::{GeneratorConfig, ProblemGenerator, ArmLibrary, Environment};
//!
//! let library = Arc::new(ArmLibrary::new());
//! let env = Environment::load("2arms", &library)?;
//! let config = GeneratorConfig { samples: 200, ..Default::default() };
//! let generator = ProblemGenerator::new(env, config, library.clone())?;
//! let specs = generator.generate(5, 0..6, &dynaplan_eval::acceptance(false), &|_| {})?;
//! let problems: Vec<_> = specs
//!     .iter()
//!     .map(|s| Ok(s.instantiate(&library)?.problem))
//!     .collect::<Result<_, dynaplan_scenario::ProblemSetError>>()?;
//! let names = ["sipp", "dijkstra-h"].map(String::from);
//! let registry = dynaplan_sipp::registry();
//! let settings = dynaplan_core::PlannerSettings::for_env("2arms");
//! let planners: Vec<_> = names.iter().map(|n| registry.make(n, &settings)).collect::<Result<_, _>>()?;
//! let runs = dynaplan_eval::run_all(&problems, &planners, &|_| {}); // runs[planner][problem]
//! let optimal = dynaplan_eval::optimal_durations(&specs, &names, &runs);
//! let report = dynaplan_eval::summarise("2arms", &names, &runs, &optimal, 1, 0);
//! assert_eq!(report.planners["sipp"].success_rate, 1.0); // every kept problem is SIPP-solvable
//! assert_eq!(report.planners["sipp"].path_time_ratio, Some(1.0)); // and it is the optimum
//! println!("{}", dynaplan_eval::table::render(&report));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod accept;
pub mod agreement;
pub mod fine;
pub mod metrics;
pub mod ompl;
pub mod run;
pub mod runlog;
pub mod table;

pub use accept::acceptance;
pub use fine::first_collision_between;
pub use metrics::{EvalReport, PlannerSummary, optimal_durations, summarise};
pub use ompl::{OmplExperiment, write_ompl_log};
pub use run::{Run, RunResult, run_all, run_all_checked};
pub use runlog::RunLog;

use dynaplan_scenario::{ArmLibrary, Instance, ProblemSet};
use rayon::prelude::*;

/// Builds every problem of `set` (in parallel), loading arms once through `library`.
pub fn load_instances(
    set: &ProblemSet,
    library: &ArmLibrary,
) -> dynaplan_scenario::Result<Vec<Instance>> {
    set.problems
        .par_iter()
        .map(|p| p.instantiate(library))
        .collect()
}
