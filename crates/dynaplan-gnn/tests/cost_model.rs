//! The planner picked by cost (`auto`, issue 18): lazy SIPP under a budget worth one encode,
//! then the hybrid; complete, and exactly lazy SIPP where the budget suffices.

mod common;

use common::{config_for, hard_problem, problem};
use dynaplan_core::{PlanFailure, Planner, Termination, run_planner, validate_plan};
use dynaplan_gnn::{
    ComputeBackend, CostModel, CostModelPlanner, GnnTePlanner, encode_multiply_adds,
};
use dynaplan_sipp::{LazySipp, Sipp};

fn auto(cost: CostModel, p: &dynaplan_core::Problem) -> CostModelPlanner {
    let config = config_for(p);
    let model = config.init(&ComputeBackend::Flex.device());
    let mut learned = GnnTePlanner::fused(&model, config).with_depth_first(5);
    learned.rollout.until = Termination::after_attempts(50);
    CostModelPlanner::new(learned, Box::new(LazySipp), cost)
}

#[test]
fn lazy_sipp_within_a_budget_is_lazy_sipp_or_gives_up() {
    let p = hard_problem("2arms", 80, 10, 31);
    let whole = LazySipp.plan(&p);
    let roomy = LazySipp.plan_until(&p, &Termination::NEVER).unwrap();
    assert_eq!(whole.result, roomy.result);
    let tight = LazySipp
        .plan_until(&p, &Termination::after_expansions(1))
        .unwrap();
    assert_eq!(tight.result, Err(PlanFailure::Budget(1)));
    let late = LazySipp
        .plan_until(&p, &Termination::NEVER.with_wall(std::time::Duration::ZERO))
        .unwrap();
    assert_eq!(late.result, Err(PlanFailure::OutOfTime { ms: 0 }));
    // planners without a budget say so
    assert!(
        Sipp.plan_until(&p, &Termination::after_expansions(10))
            .is_none()
    );
}

#[test]
fn a_budget_that_suffices_gives_lazy_sipps_plan_and_one_that_does_not_stays_complete() {
    let roomy = CostModel {
        encode_multiply_adds_per_us: 1e-6,
        row_block_us: 0.0,
        edge_us: 0.0,
        expansion_us: 1.0,
        on_demand_encode_us: 0.0,
    };
    let tight = CostModel {
        encode_multiply_adds_per_us: 1e12,
        row_block_us: 0.0,
        edge_us: 0.0,
        expansion_us: 1.0,
        on_demand_encode_us: 0.0,
    };
    for seed in 0..4 {
        for p in [
            problem("2arms", 80, 10, 40 + seed),
            hard_problem("2arms", 80, 10, 50 + seed),
        ] {
            let lazy = run_planner(&LazySipp, &p);
            let sipp = run_planner(&Sipp, &p).result.unwrap();
            let a = auto(roomy, &p);
            assert!(a.budget(&p) > 1_000_000);
            assert_eq!(run_planner(&a, &p).result, lazy.result);
            let b = auto(tight, &p);
            assert_eq!(b.budget(&p), 1);
            let out = run_planner(&b, &p);
            let plan = out.result.expect("complete: SIPP solves it");
            validate_plan(&p, &plan).unwrap();
            assert!(plan.arrival_time() >= sipp.arrival_time());
            assert_eq!(b.name(), "auto");
        }
    }
}

#[test]
fn the_break_even_grows_with_the_encode_and_falls_with_the_check_cost() {
    let p = problem("2arms", 60, 8, 7);
    let config = config_for(&p);
    let cost = CostModel::default();
    let (n, e, t) = (1000, 50_000, 40);
    let full = cost.break_even(&config, n, e, t);
    assert!(cost.break_even(&config, n / 4, e / 4, t) < full);
    let small = config.clone().with_width(16).with_attention_blocks(1);
    assert!(cost.break_even(&small, n, e, t) < full);
    let costly_checks = CostModel {
        expansion_us: cost.expansion_us * 10.0,
        ..cost
    };
    assert!(costly_checks.break_even(&config, n, e, t) < full);
    // the count itself: per row and block C(2C + T) + TC + 2C², per edge and loop 3C²,
    // per vertex and loop 4C²
    let c = 32;
    let want =
        (n + e) * 3 * (c * (2 * c + t) + t * c + 2 * c * c) + 5 * (e * 3 * c * c + n * 4 * c * c);
    assert_eq!(encode_multiply_adds(&config, n, e, t, 5), want as f64);
}

/// Regression: the two-term encode model (multiply-adds and row-blocks alone) predicted 2.9 ms
/// for the late-attention network at one loop where 7.97 ms were measured, so `auto` gave up on
/// lazy SIPP too early for it; and the fit to rows measured before the engine's edge embeddings
/// on demand predicted 8.5 ms where 4.9 ms were measured after it. Refitted to the frontier
/// rows of 2026-12-20 (docs/benchmarks.md, `benches/fit_cost_model.py`) every kind of network
/// is predicted within the fit's error.
#[test]
fn the_encode_model_predicts_late_attention_and_full_networks_alike() {
    let p = problem("2arms", 60, 8, 7);
    let config = config_for(&p).with_width(32).with_attention_blocks(3);
    let cost = CostModel::default();
    let (n, e, t) = (1002, 56_589, 40);
    let full = config.clone().with_loops(5);
    let late = config.variant("late-edge-attention").unwrap();
    // the frontier table of docs/benchmarks.md (2026-12-20): the full network at five loops,
    // the shipped late-attention network at one and without node messages (whole encodes)
    for (net, measured_ms) in [
        (full, 54.30),
        (late.clone().with_loops(1), 4.19),
        (late.with_loops(0), 1.78),
    ] {
        let ratio = cost.encode_us(&net, n, e, t) / 1000.0 / measured_ms;
        assert!((0.75..1.35).contains(&ratio), "predicted/measured {ratio}");
    }
}

/// A network that encodes on demand pays for the vertices a plan reads, not for the roadmap:
/// its budget is the on-demand figure's, whatever the roadmap's size.
#[test]
fn an_encode_on_demand_has_its_own_break_even() {
    let p = problem("2arms", 60, 8, 7);
    let mut config = config_for(&p).variant("late-edge-attention").unwrap();
    config.loops = 0;
    let model = config.init(&ComputeBackend::Flex.device());
    let cost = CostModel::default();
    let planner = |learned: GnnTePlanner| CostModelPlanner::new(learned, Box::new(LazySipp), cost);
    let on_demand = planner(GnnTePlanner::fused(&model, config.clone()));
    let want = (cost.on_demand_encode_us / cost.expansion_us) as u64;
    assert_eq!(on_demand.budget(&p), want);
    let r = p.roadmap();
    let whole_encode = cost.break_even(&config, r.len(), r.edge_count(), p.horizon());
    let whole = planner(GnnTePlanner::fused(&model, config).with_whole_encode());
    assert_eq!(whole.budget(&p), whole_encode);
    assert_ne!(whole_encode, want);
}
