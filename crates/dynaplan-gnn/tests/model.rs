//! The network's contracts: shapes, the temporal encoding, permutation invariance, padding,
//! determinism, checkpoints, and the planner's plans (learning on one problem: learning.rs).

mod common;

use std::sync::Arc;

use burn::module::Module;
use burn::tensor::Device;
use dynaplan_core::{Planner, Problem, Roadmap, run_planner, validate_plan};
use dynaplan_gnn::{
    ComputeBackend, GnnTe, GnnTeConfig, GnnTePlanner, GraphInput, GraphTensors, Manifest,
    load_checkpoint, save_checkpoint,
};

use common::{config_for, problem};

fn scores(
    model: &GnnTe,
    config: &GnnTeConfig,
    input: &GraphInput,
    device: &Device,
    v: usize,
    t: usize,
) -> Vec<f32> {
    let g = GraphTensors::new(input, config.width, config.te_base, device);
    let enc = model.encode(&g, config, 3);
    model
        .score(&enc, config, v, t)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap()
}

#[test]
fn shapes_of_each_stage_on_both_backends() {
    let p = problem("2arms", 60, 8, 1);
    let config = config_for(&p);
    let input = GraphInput::from_problem(&p).unwrap();
    for backend in [ComputeBackend::Flex, ComputeBackend::NdArray] {
        let device = backend.device();
        let model = config.init(&device);
        let g = GraphTensors::new(&input, config.width, config.te_base, &device);
        let enc = model.encode(&g, &config, 2);
        assert_eq!(enc.x.dims(), [62, 32]);
        assert_eq!(enc.y.dims(), [62, input.slots, 32]);
        assert_eq!(enc.obstacles.dims(), [40, 32]);
        assert_eq!(input.token_size, 9);
        let s = model.score(&enc, &config, 0, 45); // past the horizon: clipped
        assert_eq!(s.dims(), [input.slots]);
        let v: Vec<f32> = s.into_data().try_to_vec::<f32>().unwrap();
        let real = p.roadmap().neighbors(0).len();
        assert!(
            v[..real].iter().all(|x| x.is_finite() && x.abs() < 1e6),
            "{backend:?}"
        );
        assert!(v[real..].iter().all(|&x| x < -1e8), "padding must score −∞");
    }
}

#[test]
fn same_weights_and_input_give_the_same_scores() {
    let p = problem("2arms", 60, 8, 2);
    let config = config_for(&p);
    let device = ComputeBackend::Flex.device();
    let model = config.init(&device);
    let input = GraphInput::from_problem(&p).unwrap();
    assert_eq!(
        scores(&model, &config, &input, &device, 3, 7),
        scores(&model, &config, &input, &device, 3, 7)
    );
    // and the scores depend on time (the temporal encoding and the window reach them)
    assert_ne!(
        scores(&model, &config, &input, &device, 3, 0),
        scores(&model, &config, &input, &device, 3, 20)
    );
}

#[test]
fn padding_never_changes_a_score() {
    let p = problem("3arms", 50, 6, 3);
    let config = config_for(&p);
    let device = ComputeBackend::Flex.device();
    let model = config.init(&device);
    let input = GraphInput::from_problem(&p).unwrap();
    let padded = input.padded_to(input.slots + 7);
    for v in [0usize, 5, 17] {
        let a = scores(&model, &config, &input, &device, v, 9);
        let b = scores(&model, &config, &padded, &device, v, 9);
        let real = p.roadmap().neighbors(v as u32).len();
        for s in 0..real {
            assert!(
                (a[s] - b[s]).abs() < 1e-5,
                "vertex {v} slot {s}: {} vs {}",
                a[s],
                b[s]
            );
        }
    }
}

#[test]
fn relabelling_the_vertices_relabels_the_scores() {
    let p = problem("2arms", 60, 8, 4);
    let r = p.roadmap();
    let n = r.len();
    // a fixed permutation: new index of old vertex v
    let perm: Vec<u32> = (0..n as u32).map(|v| (v * 37 + 11) % n as u32).collect();
    assert_eq!(
        {
            let mut s = perm.clone();
            s.sort();
            s.dedup();
            s.len()
        },
        n
    );
    let mut vertices = vec![0.0; n * r.dof()];
    let mut adjacency = vec![Vec::new(); n];
    for v in 0..n as u32 {
        let nv = perm[v as usize] as usize;
        vertices[nv * r.dof()..(nv + 1) * r.dof()].copy_from_slice(r.vertex(v));
        adjacency[nv] = r.neighbors(v).iter().map(|e| perm[e.to as usize]).collect();
    }
    let permuted = Roadmap::new(r.dof(), vertices, &adjacency, r.speed()).unwrap();
    let q = Problem::new(
        Arc::new(permuted),
        p.checker_arc().clone(),
        perm[p.start() as usize],
        perm[p.goal() as usize],
        0,
    )
    .unwrap()
    .with_observations(p.observations_arc().unwrap().clone());
    let config = config_for(&p);
    let device = ComputeBackend::Flex.device();
    let model = config.init(&device);
    let (a_in, b_in) = (
        GraphInput::from_problem(&p).unwrap(),
        GraphInput::from_problem(&q).unwrap(),
    );
    for v in [0u32, 9, 33] {
        let a = scores(&model, &config, &a_in, &device, v as usize, 5);
        let b = scores(
            &model,
            &config,
            &b_in,
            &device,
            perm[v as usize] as usize,
            5,
        );
        for e in p.roadmap().neighbors(v) {
            let sa = a[a_in.slot_of(v, e.to).unwrap()];
            let sb = b[b_in.slot_of(perm[v as usize], perm[e.to as usize]).unwrap()];
            assert!((sa - sb).abs() < 1e-4, "edge {v}→{}: {sa} vs {sb}", e.to);
        }
    }
}

#[test]
fn checkpoints_round_trip_and_refuse_the_wrong_thing() {
    let p = problem("2arms", 40, 6, 6);
    let config = config_for(&p);
    let device = ComputeBackend::Flex.device();
    let model = config.init(&device);
    let input = GraphInput::from_problem(&p).unwrap();
    let before = scores(&model, &config, &input, &device, 2, 3);
    let dir = std::env::temp_dir().join(format!("dynaplan-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m");
    let manifest = Manifest::new("2arms", config.clone(), "test");
    save_checkpoint(model, &manifest, &path).unwrap();
    let (loaded, m) = load_checkpoint(&path, Some("2arms"), &device).unwrap();
    assert_eq!(m.config, config);
    assert!(m.checksum.is_some());
    assert_eq!(scores(&loaded, &config, &input, &device, 2, 3), before);
    let saved = m.clone();

    // edits that keep valid values: refused by the checksum; the free-text notes are not covered
    let write = |m: &Manifest| {
        std::fs::write(dir.join("m.json"), serde_json::to_string_pretty(m).unwrap()).unwrap()
    };
    let mut fewer_loops = saved.clone();
    fewer_loops.config.loops = config.loops - 1;
    let mut no_te = saved.clone();
    no_te.config.ablation.temporal_encoding = !config.ablation.temporal_encoding;
    let mut renamed = saved.clone();
    renamed.env = "3arms".into();
    for edited in [&fewer_loops, &no_te, &renamed] {
        write(edited);
        let e = load_checkpoint(&path, None, &device).unwrap_err();
        assert!(e.to_string().contains("checksum"), "{e}");
    }
    let mut renoted = saved.clone();
    renoted.notes = "retrained by hand".into();
    write(&renoted);
    assert!(load_checkpoint(&path, Some("2arms"), &device).is_ok());
    // without a checksum (a manifest written by hand) the values alone decide
    let mut unsummed = fewer_loops.clone();
    unsummed.checksum = None;
    write(&unsummed);
    let (_, m) = load_checkpoint(&path, None, &device).unwrap();
    assert_eq!(m.config.loops, config.loops - 1);
    // weights from another save of the same configuration (burn stores random ids): refused
    write(&saved);
    let other_dir = dir.join("other");
    std::fs::create_dir_all(&other_dir).unwrap();
    save_checkpoint(config.init(&device), &manifest, &other_dir.join("m")).unwrap();
    std::fs::copy(other_dir.join("m.bpk"), dir.join("m.bpk")).unwrap();
    let e = load_checkpoint(&path, None, &device).unwrap_err();
    assert!(e.to_string().contains("checksum"), "{e}");
    // below, manifests without a checksum, to reach the weights
    let mut manifest = unsummed;
    manifest.config = config.clone();

    let e = load_checkpoint(&path, Some("kuka7"), &device).unwrap_err();
    assert!(e.to_string().contains("trained for `2arms`"), "{e}");
    // a manifest whose shape does not match the weights
    let mut other = manifest.clone();
    other.config = config.clone().with_width(16);
    std::fs::write(dir.join("m.json"), serde_json::to_string(&other).unwrap()).unwrap();
    let e = load_checkpoint(&path, None, &device).unwrap_err();
    assert!(e.to_string().contains("do not fit"), "{e}");
    // corrupt weights
    std::fs::write(
        dir.join("m.json"),
        serde_json::to_string(&manifest).unwrap(),
    )
    .unwrap();
    std::fs::write(dir.join("m.bpk"), b"garbage").unwrap();
    assert!(load_checkpoint(&path, None, &device).is_err());
    // a corrupt manifest
    std::fs::write(dir.join("m.json"), "{").unwrap();
    let e = load_checkpoint(&path, None, &device).unwrap_err();
    assert!(e.to_string().contains("manifest"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_untrained_planner_returns_valid_plans_or_a_failure() {
    let device = ComputeBackend::Flex.device();
    for seed in 0..4 {
        let p = problem("2arms", 80, 10, 10 + seed);
        let config = config_for(&p);
        let planner = GnnTePlanner::new(config.init(&device), config.clone(), device.clone());
        let bt =
            GnnTePlanner::new(config.init(&device), config, device.clone()).with_depth_first(5);
        for pl in [&planner as &dyn Planner, &bt] {
            let out = run_planner(pl, &p);
            if let Ok(plan) = &out.result {
                assert_eq!(validate_plan(&p, plan), Ok(()));
            }
            assert!(out.stats.edge_checks > 0);
        }
    }
}

#[test]
fn every_ablation_builds_encodes_and_scores() {
    use dynaplan_gnn::Ablation;
    let p = problem("2arms", 40, 6, 7);
    let base = config_for(&p);
    let device = ComputeBackend::Flex.device();
    let input = GraphInput::from_problem(&p).unwrap();
    let full = base.init(&device).num_params();
    let variants = common::ablations(&base);
    for config in variants {
        let model = config.init(&device);
        if !config.ablation.global_obstacles {
            assert!(
                model.num_params() < full,
                "no attention blocks without global obstacles"
            );
        }
        let s = scores(&model, &config, &input, &device, 1, 4);
        assert_eq!(s.len(), input.slots);
        assert!(
            s[..p.roadmap().neighbors(1).len()]
                .iter()
                .all(|x| x.is_finite())
        );
    }
    // raw-local: the scorer's window weights shrink from C to o values a step, and the switch
    // is written to a manifest only when it is on (older manifests keep their checksums)
    let raw = base.clone().variant("raw-local").unwrap();
    let w = 2 * raw.window + 1;
    assert_eq!(
        full - raw.init(&device).num_params(),
        raw.scorer_hidden[0] * w * (raw.width - raw.token_size)
    );
    let text = serde_json::to_string(&raw).unwrap();
    assert!(text.contains(r#""local_input":"raw""#), "{text}");
    assert!(
        !serde_json::to_string(&base)
            .unwrap()
            .contains("local_input")
    );
    let back: dynaplan_gnn::GnnTeConfig = serde_json::from_str(&text).unwrap();
    assert_eq!(back, raw);
    // without local obstacles the window is TE only: scores still move with time
    let config = base.with_ablation(Ablation {
        local_obstacles: false,
        ..Ablation::default()
    });
    let model = config.init(&device);
    assert_ne!(
        scores(&model, &config, &input, &device, 1, 0),
        scores(&model, &config, &input, &device, 1, 30)
    );
}

#[test]
fn variants_joined_by_plus_apply_in_turn() {
    use dynaplan_gnn::Ablation;
    let base = GnnTeConfig::new(2, 9);
    let late = base.clone().variant("late-edge-attention").unwrap();
    let both = base.clone().variant("late-edge-attention+no-te").unwrap();
    assert!(both.ablation.late_edge_attention && !both.ablation.temporal_encoding);
    assert!(both.ablation.global_obstacles && both.ablation.local_obstacles);
    // one name alone is what it always was, from any starting point of the switches
    assert_eq!(
        base.clone().variant("no-te").unwrap().ablation,
        Ablation {
            temporal_encoding: false,
            ..Ablation::default()
        }
    );
    assert_eq!(late.clone().variant("full").unwrap(), late);
    // basic replaces what was named before it
    assert_eq!(
        base.clone().variant("late-edge-attention+basic").unwrap(),
        base.clone().variant("basic").unwrap()
    );
    let err = base
        .clone()
        .variant("late-edge-attention+no-such")
        .unwrap_err();
    assert!(err.contains("no-such") && err.contains('+'), "{err}");
    assert!(base.variant("").is_err());
}

#[test]
fn the_dead_end_retry_grows_the_roadmap_and_plans_again() {
    use dynaplan_core::PlanFailure;
    use dynaplan_gnn::{Resample, load_checkpoint};
    // the shipped 2arms model on sparse roadmaps, where it meets dead ends
    let (model, manifest) = load_checkpoint(
        &dynaplan_scenario::fixtures::fixture("models/2arms.json"),
        Some("2arms"),
        &ComputeBackend::Flex.device(),
    )
    .unwrap();
    let plain = GnnTePlanner::fused(&model, manifest.config.clone());
    let retry = GnnTePlanner::fused(&model, manifest.config.clone()).with_resampling(Resample {
        samples: 200,
        attempts: 2,
        seed: 3,
    });
    let (mut dead_ends, mut rescued) = (0, 0);
    for seed in 0..16 {
        let p = common::hard_problem("2arms", 60, 8, 40 + seed);
        let first = run_planner(&plain, &p);
        let second = run_planner(&retry, &p);
        // the same seed, the same outcome
        assert_eq!(run_planner(&retry, &p).result, second.result);
        match &first.result {
            Err(PlanFailure::DeadEnd { .. }) => {
                dead_ends += 1;
                // a second plan on a grown roadmap: more work than the first alone
                assert!(second.stats.edge_checks > first.stats.edge_checks);
                assert!(second.stats.expanded_states > first.stats.expanded_states);
                if let Ok(plan) = &second.result {
                    let grown = plan.roadmap.as_ref().expect("planned on the grown roadmap");
                    assert_eq!(grown.len(), p.roadmap().len() + 200);
                    assert_eq!(validate_plan(&p, plan), Ok(()));
                    rescued += 1;
                }
            }
            // without a dead end the retry changes nothing
            other => assert_eq!(&second.result, other),
        }
    }
    assert!(rescued > 0, "none of {dead_ends} dead ends was rescued");
}

#[test]
fn more_plan_attempts_grow_the_roadmap_again_at_each_dead_end() {
    use dynaplan_core::{PlanFailure, PlannerRegistry, PlannerSettings};
    let mut registry = PlannerRegistry::new();
    dynaplan_gnn::register(&mut registry);
    let make = |plan_attempts: usize| {
        let settings = PlannerSettings {
            plan_attempts,
            ..PlannerSettings::for_env("2arms")
        };
        registry.make("gnn-te", &settings).unwrap()
    };
    let (reference, four, one) = (make(2), make(4), make(1));
    let default = registry
        .make("gnn-te", &PlannerSettings::for_env("2arms"))
        .unwrap();
    let mut rescued_later = 0;
    for seed in 0..16 {
        let p = common::hard_problem("2arms", 60, 8, 40 + seed);
        let (two, more) = (
            run_planner(reference.as_ref(), &p),
            run_planner(four.as_ref(), &p),
        );
        // the default is the paper's protocol: one plan in all, on the problem's roadmap
        let once = run_planner(default.as_ref(), &p);
        assert_eq!(run_planner(one.as_ref(), &p).result, once.result);
        if let Ok(plan) = &once.result {
            assert!(plan.roadmap.is_none(), "the default grew the roadmap");
        }
        match &two.result {
            // the second plan dead-ended: a third and fourth may follow
            Err(PlanFailure::DeadEnd { .. }) => {
                assert!(more.stats.edge_checks >= two.stats.edge_checks);
                if let Ok(plan) = &more.result {
                    let grown = plan.roadmap.as_ref().expect("planned on a grown roadmap");
                    // 200 samples a retry, at least two retries
                    assert!(grown.len() >= p.roadmap().len() + 400, "{}", grown.len());
                    assert!(grown.len() <= p.roadmap().len() + 600, "{}", grown.len());
                    assert_eq!(validate_plan(&p, plan), Ok(()));
                    rescued_later += 1;
                }
            }
            // the first two plans are the two-plan retry's
            other => assert_eq!(&more.result, other),
        }
    }
    assert!(
        rescued_later > 0,
        "no problem was solved by a third or fourth plan"
    );
}
