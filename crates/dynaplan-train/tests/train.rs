//! Training contracts: the loss goes down, runs are deterministic, a resumed run continues
//! exactly, bad configurations and missing state are typed errors.

mod common;

use common::{fingerprint, setup, train_config};
use dynaplan_train::{TrainConfig, TrainError, Trainer};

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
    // the fused engine cannot train
    assert!(matches!(
        Trainer::on_backend(config, train_config(), dynaplan_gnn::ComputeBackend::Fused),
        Err(TrainError::Config(_))
    ));
}
