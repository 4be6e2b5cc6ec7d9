//! The followable labels (issue #17): only the steps the learned planner's rules allow become
//! labels, each against the slots they allow there; an n-step wait keeps one wait; DAgger's
//! relabels start in the rollout's own rule state; the masked loss ignores forbidden slots.

mod common;

use dynaplan_core::{Plan, Waypoint};
use dynaplan_gnn::{
    GraphInput, GraphTensors, StepRules, decisions, followable_decisions, imitation_loss,
};
use dynaplan_train::{DaggerConfig, LabelScheme, Trainer, TrainingData};

fn at(vertex: u32, time: usize) -> Waypoint {
    Waypoint { vertex, time }
}

/// A vertex path `s → a → (wait 3) → b → a → c` on the problem's roadmap: s, a, b, c with the
/// edges s–a, a–b, b–a, a–c.
fn plan_with_a_long_wait_and_a_revisit(input: &GraphInput, start: u32) -> (Plan, [u32; 4]) {
    let next = |v: u32, not: &[u32]| -> u32 {
        (0..input.slots)
            .map(|s| v as usize * input.slots + s)
            .filter(|&i| input.valid[i])
            .map(|i| input.neighbors[i] as u32)
            .find(|u| *u != v && !not.contains(u))
            .unwrap()
    };
    let s = start;
    let a = next(s, &[]);
    let b = next(a, &[s]);
    let c = next(a, &[s, b]);
    let plan = Plan::new(vec![
        at(s, 0),
        at(a, 2),
        at(a, 5),
        at(b, 7),
        at(a, 9),
        at(c, 11),
    ]);
    (plan, [s, a, b, c])
}

#[test]
fn an_n_step_wait_keeps_one_wait_and_a_revisit_is_left_out() {
    let ps = common::problems(1, 3);
    let input = GraphInput::from_problem(&ps[0]).unwrap();
    let (plan, [s, a, b, c]) = plan_with_a_long_wait_and_a_revisit(&input, ps[0].start());
    // per step: s→a, three waits, a→b, b→a, a→c
    let all = decisions(&input, &plan).unwrap();
    assert_eq!(all.len(), 7);
    assert!(all.iter().all(|d| d.masked.is_empty()));
    let ok = followable_decisions(&input, &plan, StepRules::at_start(input.vertices, s)).unwrap();
    let steps: Vec<(usize, usize)> = ok.iter().map(|d| (d.vertex, d.time)).collect();
    // s→a; the first wait; a→b at step 5 (the wait masked); b→a is a revisit: left out; a→c
    // at step 9 with its back-step to b and the visited s masked
    assert_eq!(
        steps,
        [
            (s as usize, 0),
            (a as usize, 2),
            (a as usize, 5),
            (a as usize, 9)
        ]
    );
    let wait = input.slot_of(a, a).unwrap() as u16;
    assert!(!ok[1].masked.contains(&wait));
    assert!(
        ok[2].masked.contains(&wait),
        "a second wait in a row is forbidden"
    );
    let to = |v: u32, u: u32| input.slot_of(v, u).unwrap() as u16;
    assert!(
        ok[2].masked.contains(&to(a, s)),
        "no return to the previous vertex"
    );
    assert!(ok[3].masked.contains(&to(a, b)) && ok[3].masked.contains(&to(a, s)));
    for d in &ok {
        assert!(
            !d.masked.contains(&(d.slot as u16)),
            "a label is never masked"
        );
    }
    assert_eq!(ok[3].slot, input.slot_of(a, c).unwrap());
    // replaying a rollout's states gives the same rule state as stepping through them
    let mut rules = StepRules::at_start(input.vertices, s);
    rules.take(s, a);
    rules.take(a, a);
    assert_eq!(
        rules,
        StepRules::after(input.vertices, &[at(s, 0), at(a, 2), at(a, 3)])
    );
    assert!(!rules.allows(a, a) && !rules.allows(a, s) && rules.allows(a, b));
}

#[test]
fn the_masked_loss_ignores_forbidden_slots() {
    let (config, _) = common::setup();
    let ps = common::problems(1, 3);
    let input = GraphInput::from_problem(&ps[0]).unwrap();
    let (plan, [s, ..]) = plan_with_a_long_wait_and_a_revisit(&input, ps[0].start());
    let trainer = Trainer::new(config.clone(), common::train_config()).unwrap();
    let model = trainer.model();
    let device = dynaplan_gnn::ComputeBackend::Flex.device();
    let g = GraphTensors::new(&input, config.width, config.te_base, &device);
    let encoding = model.encode(&g, &config, 2);
    let first = followable_decisions(&input, &plan, StepRules::at_start(input.vertices, s))
        .unwrap()
        .remove(0);
    let plain = dynaplan_gnn::Decision {
        masked: Vec::new(),
        ..first.clone()
    };
    let loss = |d| -> f32 { imitation_loss(&model, &config, &encoding, &[d]).into_scalar() };
    // masking every slot but the label's leaves nothing to lose
    let mut only = plain.clone();
    only.masked = (0..input.slots as u16)
        .filter(|&k| k as usize != plain.slot)
        .collect();
    assert!(loss(only) < 1e-4);
    // masking some competitors lowers the loss; masking nothing is plain cross-entropy
    let (l_plain, l_masked) = (loss(plain), loss(first.clone()));
    if first.masked.is_empty() {
        assert_eq!(l_plain, l_masked);
    } else {
        assert!(l_masked < l_plain, "{l_masked} vs {l_plain}");
    }
}

#[test]
fn dagger_relabels_follow_the_rules_from_the_rollouts_state() {
    let (config, _) = common::setup();
    let train = common::problems(8, 11);
    let mut data = TrainingData::labelled(&train, LabelScheme::Followable);
    let per_step = TrainingData::new(&train);
    // fewer labels: the waits after the first and any revisit are left out
    assert!(data.decisions() <= per_step.decisions());
    let mut trainer = Trainer::new(config.clone(), common::train_config()).unwrap();
    trainer.epoch(data.demos(), |_, _, _| {});
    let dagger = DaggerConfig {
        rounds: 1,
        epochs_per_round: 1,
        labels: LabelScheme::Followable,
        ..DaggerConfig::default()
    };
    let log = data.round(&trainer.model(), &config, &dagger, &[], 1, 9);
    assert!(!log.relabels.is_empty());
    for r in &log.relabels {
        let input = &data.demos()[r.demo].input;
        for d in &r.decisions {
            assert!(!d.masked.contains(&(d.slot as u16)));
            assert!(d.slot < input.slots);
        }
    }
    // a relabel's first decision starts where the rollout stopped: mid-rollout, its previous
    // vertex at least is forbidden there
    assert!(
        log.relabels
            .iter()
            .any(|r| !r.decisions[0].masked.is_empty()),
        "some relabel starts in a state whose rules forbid something"
    );
    data.apply(&log, &[]).unwrap();
    // the scheme names parse back
    for s in [LabelScheme::PerStep, LabelScheme::Followable] {
        assert_eq!(s.name().parse::<LabelScheme>().unwrap(), s);
    }
    assert!("every-step".parse::<LabelScheme>().is_err());
}
