//! Stage 1 on demand: a network without node messages and with late edge attention encodes each
//! vertex when Stage 2 first reads it, with the scores and plans of the whole encode.

mod common;

use dynaplan_core::run_planner;
use dynaplan_gnn::{
    ComputeBackend, FusedGnnTe, GnnTeConfig, GnnTePlanner, GraphInput, OnDemandError,
};

use common::{assert_close, config_for, problem};

/// `base` with late edge attention and no node messages (what the fast models are).
fn per_vertex(base: &GnnTeConfig, extra: &str) -> GnnTeConfig {
    let mut config = base
        .clone()
        .variant(&format!("late-edge-attention{extra}"))
        .unwrap();
    config.loops = 0;
    config
}

#[test]
fn on_demand_scores_match_the_whole_encode() {
    for (env, seed) in [("2arms", 31), ("kuka7", 32)] {
        let p = problem(env, 60, 7, seed);
        let base = config_for(&p);
        for extra in ["", "+no-te", "+no-global", "+no-local"] {
            let config = per_vertex(&base, extra);
            let model = config.init(&ComputeBackend::Flex.device());
            let fused = FusedGnnTe::new(&model, &config);
            assert!(fused.encodes_per_vertex(0), "{env}{extra}");
            let input = GraphInput::from_problem(&p).unwrap();
            let whole = fused.encode(&input, 0);
            let mut lazy = fused.encode_on_demand(&p).unwrap();
            // a second encoding scored in between must not disturb the first's kept terms
            let mut other = fused.encode_on_demand(&p).unwrap();
            assert_eq!(lazy.vertices_encoded(), 0);
            let r = p.roadmap();
            let k = input.slots;
            let (c, horizon) = (config.width, p.horizon());
            for v in (0..r.len() as u32).step_by(5) {
                for t in [0, 2, 3, horizon + 4] {
                    let got = fused.score_on_demand(&mut lazy, v, t);
                    let want = fused.score(&whole, v as usize, t);
                    let degree = r.neighbors(v).len();
                    // without a subset, slot s of a vertex is its s-th roadmap edge
                    assert_close(
                        &format!("{env}{extra} v{v} t{t}"),
                        &got,
                        &want[..degree],
                        2e-4,
                    );
                    assert!(want[degree..k].iter().all(|&s| s < -1e8));
                    let _ = fused.score_on_demand(&mut other, (v + 1) % r.len() as u32, t);
                }
                let row = v as usize * c..(v as usize + 1) * c;
                assert_close("x", lazy.vertex_embedding(v).unwrap(), &whole.x[row], 2e-4);
            }
            assert!(
                fused
                    .score_on_demand(&mut lazy, r.len() as u32, 0)
                    .is_empty()
            );
        }
    }
}

#[test]
fn a_step_encodes_the_vertex_and_its_targets_once() {
    let p = problem("2arms", 60, 7, 33);
    let config = per_vertex(&config_for(&p), "");
    let fused = FusedGnnTe::new(&config.init(&ComputeBackend::Flex.device()), &config);
    let mut enc = fused.encode_on_demand(&p).unwrap();
    let r = p.roadmap();
    let v = p.start();
    let mut read: Vec<u32> = r.neighbors(v).iter().map(|e| e.to).collect();
    read.push(v);
    read.sort_unstable();
    read.dedup();
    fused.score_on_demand(&mut enc, v, 0);
    assert_eq!(enc.vertices_encoded(), read.len());
    fused.score_on_demand(&mut enc, v, 1);
    assert_eq!(enc.vertices_encoded(), read.len(), "a wait encodes nothing");
    assert!(enc.vertex_embedding(v).is_some());
    let unread = (0..r.len() as u32).find(|u| read.binary_search(u).is_err());
    if let Some(u) = unread {
        assert!(enc.vertex_embedding(u).is_none());
        // encoded ahead of any step: once, whatever else the list names
        fused.encode_vertices(&mut enc, &[u, u, v, r.len() as u32 + 7]);
        assert_eq!(enc.vertices_encoded(), read.len() + 1);
        assert!(enc.vertex_embedding(u).is_some());
    }
}

#[test]
fn only_per_vertex_networks_encode_on_demand() {
    let p = problem("2arms", 40, 6, 34);
    let base = config_for(&p);
    let device = ComputeBackend::Flex.device();
    let full = FusedGnnTe::new(&base.init(&device), &base);
    assert!(!full.encodes_per_vertex(0) && !full.encodes_per_vertex(3));
    assert_eq!(
        full.encode_on_demand(&p).unwrap_err(),
        OnDemandError::NotPerVertex
    );
    let late = per_vertex(&base, "");
    let fused = FusedGnnTe::new(&late.init(&device), &late);
    assert!(fused.encodes_per_vertex(0) && !fused.encodes_per_vertex(1));
    // the planner encodes on demand only where it can, and not with a focus
    let planner = GnnTePlanner::fused(&late.init(&device), late.clone());
    assert!(planner.encodes_on_demand());
    assert!(!planner.with_whole_encode().encodes_on_demand());
    let one_loop = GnnTePlanner::fused(&late.init(&device), late.clone())
        .with_loops(1)
        .unwrap();
    assert!(!one_loop.encodes_on_demand());
    let focused = GnnTePlanner::fused(&late.init(&device), late)
        .with_focus(dynaplan_gnn::Focus::new(1.5).unwrap());
    assert!(!focused.encodes_on_demand());
}

#[test]
fn on_demand_and_whole_encodes_plan_alike() {
    for (env, seed) in [("2arms", 35), ("2arms", 36), ("kuka7", 37)] {
        let p = problem(env, 80, 8, seed);
        let config = per_vertex(&config_for(&p), "");
        let model = config.init(&ComputeBackend::Flex.device());
        for dfs in [false, true] {
            let mut lazy = GnnTePlanner::fused(&model, config.clone());
            if dfs {
                lazy = lazy.with_depth_first(5);
            }
            lazy.rollout.max_waits = 3;
            let mut whole = GnnTePlanner::fused(&model, config.clone()).with_whole_encode();
            whole.rollout = lazy.rollout;
            let (a, b) = (run_planner(&lazy, &p), run_planner(&whole, &p));
            assert_eq!(a.result, b.result, "{env} seed {seed} dfs {dfs}");
            assert_eq!(a.stats.collision_checks, b.stats.collision_checks);
            assert_eq!(a.stats.expanded_states, b.stats.expanded_states);
        }
    }
}
