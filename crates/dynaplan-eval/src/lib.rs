//! # dynaplan-eval
//!
//! Measuring planners on problem sets the way the paper does:
//!
//! * [`accept`]: which drawn problems a set keeps (SIPP-solvable; `hard`: also Dijkstra-H fails).
//! * [`run`]: every planner on every problem, in parallel, each plan validated (and, when
//!   asked, checked between the steps by [`fine`]).
//! * [`metrics`]: success rate (± std over groups), path time ratio, checks on common
//!   successes, wall time.
//! * [`table`]: the report as text.
//! * [`load_instances`]: a problem set made concrete.

pub mod accept;
pub mod fine;
pub mod metrics;
pub mod ompl;
pub mod run;
pub mod runlog;
pub mod table;

pub use accept::acceptance;
pub use fine::first_collision_between;
pub use metrics::{EvalReport, PlannerSummary, summarise};
pub use ompl::{OmplExperiment, write_ompl_log};
pub use run::{Run, run_all, run_all_checked};
pub use runlog::RunLog;

use dynaplan_roadmap::{Instance, ProblemSet};
use dynaplan_robot::ArmLibrary;
use rayon::prelude::*;

/// Builds every problem of `set` (in parallel), loading arms once through `library`.
pub fn load_instances(
    set: &ProblemSet,
    library: &ArmLibrary,
) -> dynaplan_roadmap::Result<Vec<Instance>> {
    set.problems
        .par_iter()
        .map(|p| p.instantiate(library))
        .collect()
}
