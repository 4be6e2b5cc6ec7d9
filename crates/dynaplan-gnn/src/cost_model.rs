//! Picking the planner by cost: lazy SIPP while it stays cheaper than an encode, then the hybrid.
//!
//! Lazy SIPP is the fastest planner on the problems that need little search, and the learned
//! planner pays for its Stage 1 encode only on those where lazy SIPP's search grows. Which kind a
//! problem is cannot be told before searching, so [`CostModelPlanner`] decides while it plans,
//! as in the ski-rental problem: it runs lazy SIPP under a budget of expanded states worth one
//! encode ([`CostModel::break_even`]), and only if that runs out does it encode and run the
//! hybrid (GNN-TE under an edge budget, then lazy SIPP to completion), all through one check
//! cache, so the states lazy SIPP checked are not checked again. On a problem lazy SIPP solves
//! within the budget it costs what lazy SIPP costs; otherwise at most the budget (≈ one encode)
//! more than the hybrid. Complete, as its last stage is.
//!
//! The budget comes from two figures of [`CostModel`]: how fast the fused engine does the
//! encode's multiply-adds, and what one expanded state of lazy SIPP costs in the world at hand
//! (its checks and its queue; a world of mesh links costs more per state than one of capsules).
//! The defaults were measured on the machine the benchmarks ran on (docs/benchmarks.md); the
//! budget depends on no clock, so plans and counts stay reproducible.

use dynaplan_core::{PlanFailure, Planner, PlannerOutput, Problem, through_one_cache};

use crate::model::GnnTeConfig;
use crate::planner::GnnTePlanner;

/// Multiply-adds of the fused Stage 1 of `config` on `vertices` vertices and `edges` edges over
/// a horizon of `horizon` steps with `loops` message-passing loops: per vertex and edge row and
/// attention block, the folded `[C, 2C + T]` layer, the `[T, C]` value product and the two
/// feed-forward layers; per edge two `C × C` layers a loop for the node messages and one for
/// the edge update of every loop but the last (which Stage 2 makes for the edges it scores),
/// plus the edge encoder's second layer where its output is stored (everywhere but late edge
/// attention at one loop or none, where it is folded into the messages or left to Stage 2); per vertex and loop the two
/// split first layers (`C × 2C` each). With late edge attention only the vertex rows attend in
/// Stage 1. The obstacle and node encoders are left out (a few per cent of the time).
pub fn encode_multiply_adds(
    config: &GnnTeConfig,
    vertices: usize,
    edges: usize,
    horizon: usize,
    loops: usize,
) -> f64 {
    let (c, t) = (config.width, horizon);
    let blocks = if config.ablation.global_obstacles {
        config.attention_blocks
    } else {
        0
    };
    let block = c * (2 * c + t) + t * c + 2 * c * c;
    let rows = attending_rows(config, vertices, edges) * blocks * block;
    let stored = usize::from(!(config.ablation.late_edge_attention && loops <= 1));
    let per_edge = (2 * loops + loops.saturating_sub(1) + stored) * c * c;
    let message = edges * per_edge + loops * vertices * 2 * (c * 2 * c);
    (rows + message) as f64
}

/// Rows that attend over the obstacles in Stage 1: the vertices, and the edges unless they
/// attend only when scored.
fn attending_rows(config: &GnnTeConfig, vertices: usize, edges: usize) -> usize {
    if config.ablation.late_edge_attention {
        vertices
    } else {
        vertices + edges
    }
}

/// What an encode and a state of lazy SIPP cost, for [`CostModelPlanner`]: an encode costs its
/// multiply-adds at the engine's rate, plus a fixed time per row and attention block (the
/// softmax's `exp` over the obstacle tokens and two LayerNorms, which do few multiply-adds),
/// plus a fixed time per edge (its input row, its encoder and the message-passing gathers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostModel {
    /// Multiply-adds per microsecond the fused engine sustains in an encode.
    pub encode_multiply_adds_per_us: f64,
    /// Microseconds per vertex or edge row and attention block besides its multiply-adds.
    pub row_block_us: f64,
    /// Microseconds per edge of the encoded roadmap besides its multiply-adds.
    pub edge_us: f64,
    /// Microseconds lazy SIPP spends per expanded state in the world at hand.
    pub expansion_us: f64,
    /// Microseconds a plan's encode costs when the network encodes on demand
    /// ([`GnnTePlanner::encodes_on_demand`]): the problem-wide part and the vertices the plan
    /// reads, which depend on the plan rather than on the roadmap's size.
    pub on_demand_encode_us: f64,
}

impl Default for CostModel {
    /// The figures measured for the benchmarks (docs/benchmarks.md): the three encode figures
    /// are the least-squares fit, with no figure negative, of `t = F / rate + R · row_block +
    /// E · edge` to the ten whole-encode rows of the frontier table of 2026-12-20 (`python3
    /// benches/fit_cost_model.py`: F = [`encode_multiply_adds`], R the attending rows times the
    /// attention blocks, E the encoded edges; every row within 18 % of its measured encode; the
    /// row term fits to almost zero: the softmax's cost is in the multiply-add rate); the state's cost
    /// is lazy SIPP's mean wall time per expanded state on the hard 2arms set of
    /// docs/results.md (8.44 ms over 1,239 states); the encode on demand is the largest mean of
    /// the fast models' on the four held-out sets of 2arms and kuka7 with the hybrid's rules
    /// (`RULES=hybrid examples/encode_frontier.rs`, 2026-12-20: 0.26–0.46 ms, 100–224 vertices
    /// read of 1,002).
    fn default() -> Self {
        CostModel {
            encode_multiply_adds_per_us: 38_911.0,
            row_block_us: 0.0015,
            edge_us: 0.0239,
            expansion_us: 6.8,
            on_demand_encode_us: 460.0,
        }
    }
}

impl CostModel {
    /// Predicted microseconds of an encode by `config` (with its loops) of `vertices` vertices
    /// and `edges` edges over `horizon` steps.
    pub fn encode_us(
        &self,
        config: &GnnTeConfig,
        vertices: usize,
        edges: usize,
        horizon: usize,
    ) -> f64 {
        let blocks = if config.ablation.global_obstacles {
            config.attention_blocks
        } else {
            0
        };
        encode_multiply_adds(config, vertices, edges, horizon, config.loops)
            / self.encode_multiply_adds_per_us
            + (attending_rows(config, vertices, edges) * blocks) as f64 * self.row_block_us
            + edges as f64 * self.edge_us
    }

    /// States of lazy SIPP that cost as much as that encode: the budget of the first try.
    pub fn break_even(
        &self,
        config: &GnnTeConfig,
        vertices: usize,
        edges: usize,
        horizon: usize,
    ) -> u64 {
        (self.encode_us(config, vertices, edges, horizon) / self.expansion_us).max(1.0) as u64
    }
}

/// Lazy SIPP under a budget worth one encode, then the hybrid (see the module's docs).
pub struct CostModelPlanner {
    learned: GnnTePlanner,
    complete: Box<dyn Planner>,
    cost: CostModel,
}

impl std::fmt::Debug for CostModelPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CostModelPlanner")
            .field("learned", &self.learned.name())
            .field("complete", &self.complete.name())
            .field("cost", &self.cost)
            .finish()
    }
}

impl CostModelPlanner {
    /// `learned` (under its own edge budget) between a first try and the last stage of
    /// `complete`, which must support [`Planner::plan_until`] (lazy SIPP does) for the first
    /// try to happen at all.
    pub fn new(learned: GnnTePlanner, complete: Box<dyn Planner>, cost: CostModel) -> Self {
        CostModelPlanner {
            learned,
            complete,
            cost,
        }
    }

    /// The expansions the first try may spend on `problem`: the break-even of an encode of the
    /// part of its roadmap the learned planner would encode (or of an encode on demand).
    pub fn budget(&self, problem: &Problem) -> u64 {
        if self.learned.encodes_on_demand() {
            return (self.cost.on_demand_encode_us / self.cost.expansion_us).max(1.0) as u64;
        }
        let r = problem.roadmap();
        let (vertices, edges) = match self.learned.focus {
            None => (r.len(), r.edge_count()),
            Some(focus) => {
                let keep = focus.keep(problem);
                let kept = |v: u32| keep[v as usize];
                let vertices = (0..r.len() as u32).filter(|&v| kept(v));
                let edges = vertices
                    .clone()
                    .map(|v| r.neighbors(v).iter().filter(|e| kept(e.to)).count())
                    .sum();
                (vertices.count(), edges)
            }
        };
        self.cost
            .break_even(self.learned.config(), vertices, edges, problem.horizon())
    }
}

impl Planner for CostModelPlanner {
    fn name(&self) -> &str {
        "auto"
    }

    fn plan(&self, problem: &Problem) -> PlannerOutput {
        let cached = match through_one_cache(problem) {
            Ok(p) => p,
            Err(out) => return out,
        };
        let mut expanded = 0;
        let first_try = dynaplan_core::Termination::after_expansions(self.budget(&cached));
        if let Some(first) = self.complete.plan_until(&cached, &first_try) {
            if !matches!(first.result, Err(PlanFailure::Budget(_))) {
                return first;
            }
            expanded += first.expanded_states;
        }
        let learned = self.learned.plan(&cached);
        expanded += learned.expanded_states;
        if matches!(learned.result, Ok(_) | Err(PlanFailure::Invalid(_))) {
            return PlannerOutput {
                result: learned.result,
                expanded_states: expanded,
            };
        }
        let last = self.complete.plan(&cached);
        PlannerOutput {
            result: last.result,
            expanded_states: expanded + last.expanded_states,
        }
    }
}
