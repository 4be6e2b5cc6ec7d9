//! Expert demonstrations: SIPP's optimal plan of a problem as the learned planner's decisions.

use dynaplan_core::{Plan, Problem, run_planner};
use dynaplan_gnn::{Decision, GraphInput, StepRules, decisions, followable_decisions};
use dynaplan_sipp::Sipp;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which of the expert's steps become labels, and against which candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LabelScheme {
    /// Every step of the expert's plan, an n-step wait as n waits, each against every slot of
    /// the vertex (what the shipped models were trained with).
    #[default]
    PerStep,
    /// Only the steps the learned planner's rules allow (a wait at most once in a row, no
    /// return to the previous vertex, no revisit), each against the slots the rules allow
    /// there ([`followable_decisions`]); DAgger's labels start in the rollout's own rule state.
    Followable,
}

impl LabelScheme {
    /// The name used on the command line and in files (`per-step`, `followable`).
    pub fn name(self) -> &'static str {
        match self {
            LabelScheme::PerStep => "per-step",
            LabelScheme::Followable => "followable",
        }
    }

    /// The labels of `plan` on `input`, whose rollout state at the plan's start is `rules`
    /// (`None`: the plan starts a rollout).
    pub fn label(
        self,
        input: &GraphInput,
        plan: &Plan,
        rules: Option<StepRules>,
    ) -> Option<Vec<Decision>> {
        match self {
            LabelScheme::PerStep => decisions(input, plan),
            LabelScheme::Followable => {
                let start = plan.waypoints.first()?.vertex;
                let rules = rules.unwrap_or_else(|| StepRules::at_start(input.vertices, start));
                followable_decisions(input, plan, rules)
            }
        }
    }
}

impl std::str::FromStr for LabelScheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "per-step" => Ok(LabelScheme::PerStep),
            "followable" => Ok(LabelScheme::Followable),
            other => Err(format!(
                "unknown label scheme `{other}` (known: per-step, followable)"
            )),
        }
    }
}

/// One problem's network input and the expert's decisions on it.
#[derive(Debug, Clone)]
pub struct Demonstration {
    /// The network's view of the problem.
    pub input: GraphInput,
    /// The expert's decisions, in path order.
    pub decisions: Vec<Decision>,
}

/// Demonstrations of `problems` by SIPP, in order, labelled [`LabelScheme::PerStep`]; problems
/// SIPP cannot solve (or whose plan is a single waypoint, or that carry no obstacle
/// observations) give `None`.
pub fn demonstrations(problems: &[Problem]) -> Vec<Option<Demonstration>> {
    demonstrations_labelled(problems, LabelScheme::PerStep)
}

/// [`demonstrations`] labelled by `scheme`.
pub fn demonstrations_labelled(
    problems: &[Problem],
    scheme: LabelScheme,
) -> Vec<Option<Demonstration>> {
    problems
        .par_iter()
        .map(|p| demonstration_labelled(p, scheme))
        .collect()
}

/// SIPP's demonstration of one problem (`None` as in [`demonstrations`]).
pub fn demonstration(problem: &Problem) -> Option<Demonstration> {
    demonstration_labelled(problem, LabelScheme::PerStep)
}

/// [`demonstration`] labelled by `scheme`.
pub fn demonstration_labelled(problem: &Problem, scheme: LabelScheme) -> Option<Demonstration> {
    let plan = run_planner(&Sipp, problem).result.ok()?;
    let input = GraphInput::from_problem(problem).ok()?;
    let decisions = scheme.label(&input, &plan, None)?;
    (!decisions.is_empty()).then_some(Demonstration { input, decisions })
}
