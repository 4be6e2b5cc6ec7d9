//! DAgger contracts: a round labels states the model reached with the expert's continuation,
//! is deterministic, replays exactly from its log, and mining adds exactly the failures.

mod common;

use std::collections::HashSet;

use common::{problems, setup, train_config};
use dynaplan_core::{run_planner, validate_plan};
use dynaplan_gnn::{GnnTePlanner, decisions};
use dynaplan_sipp::Sipp;
use dynaplan_train::{DaggerConfig, RoundLog, Trainer, TrainingData};

fn without_time(mut log: RoundLog) -> RoundLog {
    log.wall_s = 0.0;
    log
}

#[test]
fn a_round_adds_the_experts_continuations_and_replays_exactly() {
    let (config, _) = setup();
    let train = problems(8, 11);
    let pool = problems(12, 12);
    let mut data = TrainingData::new(&train);
    let before = data.decisions();
    let mut trainer = Trainer::new(config.clone(), train_config()).unwrap();
    trainer.epoch(data.demos(), |_, _, _| {});
    let dagger = DaggerConfig {
        rounds: 1,
        problems_per_round: 0,
        epochs_per_round: 1,
        mine_per_round: 3,
        ..DaggerConfig::default()
    };
    let model = trainer.model();
    let log = data.round(&model, &config, &dagger, &pool, 1, 9);
    assert_eq!(log.rolled_out, data.demos().len());
    assert!(
        !log.relabels.is_empty(),
        "a barely trained model leaves the expert's path"
    );
    // the same round again is the same round
    let again = data.round(&model, &config, &dagger, &pool, 1, 9);
    assert_eq!(without_time(log.clone()), without_time(again));
    for r in &log.relabels {
        let demo = &data.demos()[r.demo];
        let known: HashSet<_> = demo.decisions.iter().map(|d| (d.vertex, d.time)).collect();
        for d in &r.decisions {
            assert!(
                !known.contains(&(d.vertex, d.time)),
                "no state labelled twice"
            );
        }
        // the labels are SIPP's optimal continuation from the first labelled state
        let first = &r.decisions[0];
        let from = data.problems()[r.demo]
            .with_start(first.vertex as u32, first.time)
            .unwrap();
        let plan = run_planner(&Sipp, &from).result.unwrap();
        validate_plan(&from, &plan).unwrap();
        assert_eq!(&decisions(&demo.input, &plan).unwrap()[0], first);
    }
    // mined: pool problems the model fails on, in pool order
    let planner = GnnTePlanner::fused(&model, config.clone());
    let failing: Vec<usize> = (0..pool.len())
        .filter(|&i| run_planner(&planner, &pool[i]).result.is_err())
        .collect();
    assert_eq!(log.mined, failing.into_iter().take(3).collect::<Vec<_>>());
    let demos_before = data.demos().len();
    data.apply(&log, &pool).unwrap();
    assert_eq!(data.demos().len(), demos_before + log.mined.len());
    assert!(data.decisions() >= before + log.labels_added());
    // replaying the log on fresh data (a resumed run) gives the same data
    let mut replay = TrainingData::new(&train);
    replay.apply(&log, &pool).unwrap();
    assert_eq!(replay.decisions(), data.decisions());
    for (a, b) in replay.demos().iter().zip(data.demos()) {
        assert_eq!(a.decisions, b.decisions);
    }
    // mining does not add a pool problem twice
    let next = data.round(&model, &config, &dagger, &pool, 2, 9);
    assert!(next.mined.iter().all(|i| !log.mined.contains(i)));
    // a log that does not fit the data is refused, and nothing is added
    let mut bad = log.clone();
    bad.mined = vec![pool.len() + 5];
    assert!(replay.apply(&bad, &pool).is_err());
    assert_eq!(replay.decisions(), data.decisions());
}
