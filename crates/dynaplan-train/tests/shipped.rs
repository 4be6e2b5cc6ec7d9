//! The shipped models: one per environment (and its behaviour-cloning and fast models), each
//! loads for its environment only, fits the environment's robot and obstacles, and plans better
//! than an untrained network of the same shape.

mod common;

use dynaplan_core::{Planner, PlannerSettings, run_planner, validate_plan};
use dynaplan_gnn::{ComputeBackend, GnnTePlanner, load_checkpoint};
use dynaplan_scenario::{ArmLibrary, Environment, fixtures::fixture, preset::known_environments};
use dynaplan_train::{TrainConfig, Trainer};

#[test]
fn every_2arms_variant_ships_with_its_own_network_switches() {
    let device = ComputeBackend::Flex.device();
    // the ablations are the shipped network (late edge attention) with one part taken out, and
    // `full` the network itself, all five trained by one recipe
    for variant in dynaplan_gnn::VARIANTS {
        let name = format!("2arms-{variant}");
        let (_, manifest) = load_checkpoint(
            &fixture(&format!("models/{name}.json")),
            Some("2arms"),
            &device,
        )
        .unwrap_or_else(|err| panic!("{name}: {err}"));
        let c = &manifest.config;
        let want = dynaplan_gnn::GnnTeConfig::new(c.dof, c.token_size)
            .variant(&format!("late-edge-attention+{variant}"))
            .unwrap();
        assert_eq!(c.ablation, want.ablation, "{name}");
        assert_eq!(c.window, want.window, "{name}");
    }
}

#[test]
fn every_environment_ships_a_model_that_fits_it() {
    let device = ComputeBackend::Flex.device();
    let library = ArmLibrary::new();
    let envs = known_environments();
    assert_eq!(envs.len(), 6);
    for env in &envs {
        let e = Environment::load(env, &library).unwrap();
        let fast = format!("{env}{}", dynaplan_gnn::FAST_SUFFIX);
        for name in [env.clone(), format!("{env}-bc"), fast.clone()] {
            let path = fixture(&format!("models/{name}.json"));
            let (model, manifest) = load_checkpoint(&path, Some(env), &device)
                .unwrap_or_else(|err| panic!("{name}: {err}"));
            assert_eq!(manifest.env, *env);
            assert_eq!(manifest.config.dof, e.dof(), "{name}");
            assert_eq!(manifest.config.token_size, e.token_size(), "{name}");
            let other = envs.iter().find(|o| *o != env).unwrap();
            assert!(load_checkpoint(&path, Some(other), &device).is_err());
            // the fast model (the hybrid's) encodes each vertex when first read
            let planner = GnnTePlanner::fused(&model, manifest.config);
            assert_eq!(planner.encodes_on_demand(), name == fast, "{name}");
        }
    }
}

#[test]
fn the_shipped_2arms_model_beats_an_untrained_one() {
    let problems = common::problems_of_size(30, 4242, 200, 20);
    let device = ComputeBackend::Flex.device();
    let (model, manifest) =
        load_checkpoint(&fixture("models/2arms.json"), Some("2arms"), &device).unwrap();
    let trained = GnnTePlanner::fused(&model, manifest.config.clone());
    // the same shape, seeded initial weights
    let fresh = Trainer::new(manifest.config.clone(), TrainConfig::default()).unwrap();
    let untrained = GnnTePlanner::fused(&fresh.model(), manifest.config);
    let solved = |planner: &dyn Planner| {
        problems
            .iter()
            .filter(|p| {
                let out = run_planner(planner, p);
                out.result.is_ok_and(|plan| validate_plan(p, &plan).is_ok())
            })
            .count()
    };
    let (t, u) = (solved(&trained), solved(&untrained));
    eprintln!("shipped 2arms model: {t}/30 solved, untrained: {u}/30");
    assert!(t >= 24, "the shipped model solves {t}/30");
    assert!(t > u, "trained {t} vs untrained {u}");
}

/// `hybrid` and `auto` plan with the environment's fast model (no node messages) where one is
/// shipped: the hybrid's plans are the fast model's depth-first plans (with the hybrid's
/// `HYBRID_MAX_WAITS` waits in a row, or the paper's one when the settings ask for it) wherever
/// those succeed within its budget, on problems where the main model plans otherwise.
#[test]
fn the_hybrid_plans_with_the_fast_model_where_one_is_shipped() {
    let device = ComputeBackend::Flex.device();
    let load = |name: &str| {
        load_checkpoint(
            &fixture(&format!("models/{name}.json")),
            Some("2arms"),
            &device,
        )
        .unwrap_or_else(|err| panic!("{name}: {err}"))
    };
    let (fast, fast_manifest) = load("2arms-fast");
    assert_eq!(fast_manifest.config.loops, 0);
    assert!(fast_manifest.config.ablation.late_edge_attention);
    let (main, main_manifest) = load("2arms");
    let settings = PlannerSettings {
        env: Some("2arms".into()),
        ..PlannerSettings::default()
    };
    let mut registry = dynaplan_sipp::registry();
    dynaplan_gnn::register(&mut registry);
    let hybrid = registry.make("hybrid", &settings).unwrap();
    // the paper's wait rule when asked for
    let one_wait = PlannerSettings {
        max_waits: Some(1),
        ..settings.clone()
    };
    let hybrid_one_wait = registry.make("hybrid", &one_wait).unwrap();
    let depth_first = |model, config, waits| {
        let mut p = GnnTePlanner::fused(model, config).with_depth_first(5);
        p.rollout.until = settings.budget;
        p.rollout.max_waits = waits;
        p
    };
    let fast_one_wait = depth_first(&fast, fast_manifest.config.clone(), 1);
    let waits = dynaplan_gnn::HYBRID_MAX_WAITS;
    let fast = depth_first(&fast, fast_manifest.config, waits);
    let main = depth_first(&main, main_manifest.config, waits);
    let (mut compared, mut told_apart) = (0, 0);
    for p in common::problems_of_size(8, 40, 120, 12) {
        if let Ok(plan) = run_planner(&fast_one_wait, &p).result {
            assert_eq!(run_planner(hybrid_one_wait.as_ref(), &p).result, Ok(plan));
        }
        let Ok(plan) = run_planner(&fast, &p).result else {
            continue;
        };
        assert_eq!(run_planner(hybrid.as_ref(), &p).result, Ok(plan.clone()));
        compared += 1;
        if run_planner(&main, &p).result != Ok(plan) {
            told_apart += 1;
        }
    }
    assert!(compared >= 4, "{compared} problems the fast model solved");
    assert!(
        told_apart >= 1,
        "the two models planned alike on every problem"
    );
}

/// Regression: once the hybrid looked for `ENV-fast`, `gnn-te-bc` with no checkpoint named
/// loaded `ENV` (the model after DAgger) instead of `ENV-bc`, so the tables' "GNN-TE w/o DAgger"
/// rows repeated GNN-TE's. The registry's `gnn-te-bc` plans as the `-bc` model does.
#[test]
fn gnn_te_bc_loads_the_behaviour_cloning_model() {
    let device = ComputeBackend::Flex.device();
    let settings = PlannerSettings {
        env: Some("2arms".into()),
        ..PlannerSettings::default()
    };
    let mut registry = dynaplan_sipp::registry();
    dynaplan_gnn::register(&mut registry);
    let bc = registry.make("gnn-te-bc", &settings).unwrap();
    let load = |name: &str| {
        let (model, manifest) = load_checkpoint(
            &fixture(&format!("models/{name}.json")),
            Some("2arms"),
            &device,
        )
        .unwrap();
        GnnTePlanner::fused(&model, manifest.config)
    };
    let (bc_model, main_model) = (load("2arms-bc"), load("2arms"));
    let mut told_apart = 0;
    for p in common::problems_of_size(12, 77, 120, 12) {
        let plan = run_planner(bc.as_ref(), &p).result;
        assert_eq!(plan, run_planner(&bc_model, &p).result);
        if plan != run_planner(&main_model, &p).result {
            told_apart += 1;
        }
    }
    assert!(
        told_apart >= 1,
        "the -bc and main models planned alike everywhere"
    );
}
