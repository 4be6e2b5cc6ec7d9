//! Expert demonstrations: SIPP's optimal plan of a problem as the learned planner's decisions.

use dynaplan_core::{Problem, run_planner};
use dynaplan_gnn::{Decision, GraphInput, decisions};
use dynaplan_sipp::Sipp;
use rayon::prelude::*;

/// One problem's network input and the expert's decisions on it.
#[derive(Debug, Clone)]
pub struct Demonstration {
    /// The network's view of the problem.
    pub input: GraphInput,
    /// The expert's decisions, in path order.
    pub decisions: Vec<Decision>,
}

/// Demonstrations of `problems` by SIPP, in order; problems SIPP cannot solve (or whose plan
/// is a single waypoint, or that carry no obstacle observations) give `None`.
pub fn demonstrations(problems: &[Problem]) -> Vec<Option<Demonstration>> {
    problems.par_iter().map(demonstration).collect()
}

/// SIPP's demonstration of one problem (`None` as in [`demonstrations`]).
pub fn demonstration(problem: &Problem) -> Option<Demonstration> {
    let plan = run_planner(&Sipp, problem).result.ok()?;
    let input = GraphInput::from_problem(problem).ok()?;
    let decisions = decisions(&input, &plan)?;
    (!decisions.is_empty()).then_some(Demonstration { input, decisions })
}
