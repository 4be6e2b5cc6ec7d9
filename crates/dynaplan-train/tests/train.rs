//! Training contracts: the loss goes down, runs are deterministic, a resumed run continues
//! exactly, bad configurations and missing state are typed errors.

use std::sync::Arc;

use dynaplan_core::Problem;
use dynaplan_gnn::{FusedGnnTe, GnnTeConfig, GraphInput};
use dynaplan_roadmap::{Connection, GeneratorConfig, ProblemGenerator, problem_seed};
use dynaplan_robot::{ArmLibrary, Environment};
use dynaplan_train::{Demonstration, TrainConfig, TrainError, Trainer, demonstrations};

fn problems(n: usize) -> Vec<Problem> {
    let lib = Arc::new(ArmLibrary::new());
    let env = Environment::load("2arms", &lib).unwrap();
    let g = ProblemGenerator::new(
        env,
        GeneratorConfig {
            samples: 40,
            connection: Connection::Knn { k: 6 },
            ..GeneratorConfig::default()
        },
        lib,
    )
    .unwrap();
    let accept = dynaplan_eval::acceptance(false);
    (0..n)
        .map(|i| {
            g.generate_one(problem_seed(7, i), &accept)
                .unwrap()
                .1
                .problem
        })
        .collect()
}

fn setup() -> (GnnTeConfig, Vec<Demonstration>) {
    let ps = problems(6);
    let demos: Vec<Demonstration> = demonstrations(&ps).into_iter().flatten().collect();
    assert!(demos.len() >= 4, "SIPP solves accepted problems");
    let p = &ps[0];
    let config = GnnTeConfig::new(p.roadmap().dof(), p.checker().token_size())
        .with_horizon(p.horizon())
        .with_attention_blocks(1);
    (config, demos)
}

fn train_config() -> TrainConfig {
    TrainConfig {
        learning_rate: 3e-3,
        accumulation: 2,
        min_loops: 1,
        max_loops: 3,
        seed: 5,
    }
}

/// All weights of a trainer's model, through the fused engine's view of one input.
fn fingerprint(t: &Trainer, input: &GraphInput) -> Vec<f32> {
    let fused = FusedGnnTe::new(&t.model(), t.model_config());
    let enc = fused.encode(input, 2);
    fused.score(&enc, 0, 0)
}

#[test]
fn imitation_drives_the_loss_down_and_is_deterministic() {
    let (config, demos) = setup();
    let mut a = Trainer::new(config.clone(), train_config()).unwrap();
    let mut b = Trainer::new(config, train_config()).unwrap();
    let mut calls = 0;
    for _ in 0..8 {
        a.epoch(&demos, |done, total, loss| {
            calls += 1;
            assert!(done <= total && loss.is_finite());
        });
        b.epoch(&demos, |_, _, _| {});
    }
    assert_eq!(calls, 8 * demos.len(), "progress after every problem");
    let first = a.log()[0].mean_loss;
    let last = a.log()[7].mean_loss;
    assert!(last < 0.8 * first, "loss {first} → {last}");
    assert_eq!(a.log()[0].steps, demos.len().div_ceil(2));
    // same seed, same run
    let strip = |t: &Trainer| t.log().iter().map(|e| e.mean_loss).collect::<Vec<_>>();
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(
        fingerprint(&a, &demos[0].input),
        fingerprint(&b, &demos[0].input)
    );
}

#[test]
fn a_resumed_run_continues_exactly() {
    let (config, demos) = setup();
    let dir = std::env::temp_dir().join(format!("dynaplan-train-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model");
    let mut straight = Trainer::new(config.clone(), train_config()).unwrap();
    let mut first = Trainer::new(config, train_config()).unwrap();
    for _ in 0..2 {
        straight.epoch(&demos, |_, _, _| {});
        first.epoch(&demos, |_, _, _| {});
    }
    first.save(&path, "2arms").unwrap();
    drop(first);
    let mut resumed = Trainer::resume(&path, "2arms").unwrap();
    assert_eq!(resumed.log().len(), 2);
    for _ in 0..2 {
        straight.epoch(&demos, |_, _, _| {});
        resumed.epoch(&demos, |_, _, _| {});
    }
    let losses = |t: &Trainer| t.log().iter().map(|e| e.mean_loss).collect::<Vec<_>>();
    assert_eq!(losses(&straight), losses(&resumed));
    assert_eq!(
        fingerprint(&straight, &demos[0].input),
        fingerprint(&resumed, &demos[0].input)
    );
    // the model part is an ordinary checkpoint the planners load
    let device = dynaplan_gnn::ComputeBackend::Flex.device();
    assert!(dynaplan_gnn::load_checkpoint(&path, Some("2arms"), &device).is_ok());
    // another environment, or a missing optimiser state, is refused with a typed error
    assert!(matches!(
        Trainer::resume(&path, "kuka7"),
        Err(TrainError::Checkpoint(_))
    ));
    std::fs::remove_file(path.with_extension("optim.bpk")).unwrap();
    assert!(matches!(
        Trainer::resume(&path, "2arms"),
        Err(TrainError::Optimiser { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn configurations_that_cannot_train_are_refused() {
    let (config, _) = setup();
    for bad in [
        TrainConfig {
            accumulation: 0,
            ..train_config()
        },
        TrainConfig {
            min_loops: 4,
            max_loops: 2,
            ..train_config()
        },
        TrainConfig {
            learning_rate: f64::NAN,
            ..train_config()
        },
    ] {
        assert!(matches!(
            Trainer::new(config.clone(), bad),
            Err(TrainError::Config(_))
        ));
    }
}
