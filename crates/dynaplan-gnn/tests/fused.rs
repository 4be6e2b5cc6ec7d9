//! The fused CPU engine computes the same network as the burn model: same vertex and edge
//! embeddings after Stage 1, same Stage 2 scores, for every ablation and on padded inputs.

mod common;

use dynaplan_gnn::{ComputeBackend, FusedGnnTe, GnnTeConfig, GraphInput, GraphTensors};

use common::{assert_close, config_for, problem};

fn compare(config: &GnnTeConfig, input: &GraphInput, loops: usize) {
    let device = ComputeBackend::Flex.device();
    let model = config.init(&device);
    let fused = FusedGnnTe::new(&model, config);
    let g = GraphTensors::new(input, config.width, config.te_base, &device);
    let enc = model.encode(&g, config, loops);
    let mine = fused.encode(input, loops);
    let c = config.width;
    let read = |t: burn::tensor::Tensor<2>| t.into_data().try_to_vec::<f32>().unwrap();
    assert_close("x", &mine.x, &read(enc.x.clone()), 2e-4);
    assert_close(
        "obstacles",
        &mine.obstacles,
        &read(enc.obstacles.clone()),
        2e-4,
    );
    let y = enc
        .y
        .clone()
        .reshape([input.vertices * input.slots, c])
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    let k = input.slots;
    for v in 0..input.vertices {
        let got = fused.edge_embeddings(&mine, v);
        for s in (0..k).filter(|s| input.valid[v * k + s]) {
            let slot = v * k + s;
            assert_close(
                "y",
                &got[s * c..(s + 1) * c],
                &y[slot * c..(slot + 1) * c],
                2e-4,
            );
        }
    }
    let horizon = input.horizon;
    for v in [0, input.vertices / 2, input.vertices - 1] {
        for t in [0, 3, horizon - 1, horizon + 5] {
            let want = model
                .score(&enc, config, v, t)
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            let got = fused.score(&mine, v, t);
            assert_eq!(got.len(), input.slots);
            for s in 0..input.slots {
                if input.valid[v * input.slots + s] {
                    assert_close("score", &got[s..s + 1], &want[s..s + 1], 2e-4);
                } else {
                    assert!(got[s] < -1e8, "padding slot {s} scores {}", got[s]);
                }
            }
        }
    }
}

#[test]
fn fused_engine_matches_burn_for_every_ablation() {
    let p = problem("2arms", 70, 8, 11);
    let base = config_for(&p);
    let input = GraphInput::from_problem(&p).unwrap();
    let mut variants = vec![base.clone()];
    variants.extend(common::ablations(&base));
    for config in variants {
        compare(&config, &input, 3);
    }
    // zero loops: Stage 1 without node messages, the edges updated from their endpoints once
    compare(&base, &input, 0);
}

/// Late edge attention at one loop (or none) never stores the edge encoder's output (its second
/// layer is folded into the node messages and Stage 2 encodes the edges it scores): the same
/// network.
#[test]
fn fused_engine_without_stored_edge_embeddings_matches_burn() {
    for (env, seed) in [("2arms", 13), ("kuka7", 14)] {
        let p = problem(env, 60, 7, seed);
        let late = config_for(&p).variant("late-edge-attention").unwrap();
        let input = GraphInput::from_problem(&p).unwrap();
        compare(&late, &input, 1);
        compare(&late, &input, 0);
        // an input built without edge features (what the planner builds for such an encode)
        // derives the same ones where they are read
        let lean = GraphInput::for_encode(&p, None, false).unwrap();
        assert!(lean.edge_features.is_empty() && lean.edges == input.edges);
        assert_close(
            "derived edge features",
            &lean.edge_feature_rows(),
            &input.edge_features,
            1e-5,
        );
        compare(&late, &lean, 1);
        compare(&config_for(&p), &lean, 2);
        compare(&late, &input.clone().padded_to(input.slots + 3), 1);
        compare(&late.clone().with_width(24), &input, 1);
    }
}

#[test]
fn fused_engine_matches_burn_on_kuka_with_padding_and_other_widths() {
    let p = problem("kuka7", 50, 6, 12);
    let input = GraphInput::from_problem(&p)
        .unwrap()
        .padded_to(GraphInput::from_problem(&p).unwrap().slots + 5);
    // a width that is not a whole number of 16-column tiles, and a deeper scorer
    let config = config_for(&p)
        .with_width(24)
        .with_scorer_hidden(vec![40, 24])
        .with_window(1);
    compare(&config, &input, 2);
}

#[test]
fn fused_and_burn_planners_make_the_same_plans() {
    use dynaplan_core::{run_planner, validate_plan};
    use dynaplan_gnn::GnnTePlanner;
    for seed in [21, 22, 23] {
        let p = problem("2arms", 80, 8, seed);
        let config = config_for(&p);
        let device = ComputeBackend::Flex.device();
        let model = config.init(&device);
        let fused = GnnTePlanner::fused(&model, config.clone()).with_depth_first(5);
        let burn = GnnTePlanner::new(model, config, device).with_depth_first(5);
        let (a, b) = (run_planner(&fused, &p), run_planner(&burn, &p));
        assert_eq!(a.result.is_ok(), b.result.is_ok(), "seed {seed}");
        assert_eq!(
            a.stats.collision_checks, b.stats.collision_checks,
            "seed {seed}"
        );
        if let (Ok(pa), Ok(pb)) = (&a.result, &b.result) {
            assert_eq!(pa, pb, "seed {seed}");
            validate_plan(&p, pa).unwrap();
        }
    }
}
