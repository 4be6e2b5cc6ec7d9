//! Learning on one problem: a few Adam steps on SIPP's decisions drive the imitation loss down.
//!
//! Alone in its test binary on purpose: burn draws initial weights lazily from the device's
//! global generator, so a test sharing the process with others that initialise networks gets a
//! different initialisation on each run (one CI run diverged that way, stop 46). Here
//! [`GnnTeConfig::init_seeded`](dynaplan_gnn::GnnTeConfig::init_seeded) draws every weight
//! before the first step, so every run takes the same steps.

mod common;

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::Tensor;
use dynaplan_core::run_planner;
use dynaplan_gnn::{ComputeBackend, GraphInput, GraphTensors, decisions, imitation_loss};
use dynaplan_sipp::Sipp;

use common::{config_for, problem};

/// Counts the network's float parameters.
struct CountParams(usize);

impl ModuleVisitor for CountParams {
    fn visit_float<const D: usize>(&mut self, _: &Param<Tensor<D>>) {
        self.0 += 1;
    }
}

#[test]
fn a_few_adam_steps_on_one_problem_drive_the_imitation_loss_down() {
    let p = problem("2arms", 80, 10, 5);
    let plan = run_planner(&Sipp, &p).result.unwrap();
    let config = config_for(&p);
    let device = ComputeBackend::Flex.device().autodiff();
    let mut model = config.init_seeded(&device, 11);
    let input = GraphInput::from_problem(&p).unwrap();
    let expert = decisions(&input, &plan).unwrap();
    assert!(!expert.is_empty());
    let g = GraphTensors::new(&input, config.width, config.te_base, &device);
    let mut optim = AdamConfig::new().init();
    let mut losses = Vec::new();
    for step in 0..STEPS {
        let enc = model.encode(&g, &config, 2);
        let loss = imitation_loss(&model, &config, &enc, &expert);
        losses.push(loss.clone().into_scalar::<f32>());
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        if step == 0 {
            let mut count = CountParams(0);
            model.visit(&mut count);
            assert_eq!(grads.len(), count.0, "every parameter gets a gradient");
        }
        model = optim.step(LEARNING_RATE, model, grads);
    }
    let first = losses[0];
    let mut tail = losses[losses.len() - 10..].to_vec();
    tail.sort_by(f32::total_cmp);
    let median = (tail[4] + tail[5]) / 2.0;
    assert!(
        median < 0.5 * first,
        "loss {first} → {median} (median of the last 10): {losses:?}"
    );
}

/// Adam steps taken.
const STEPS: usize = 100;
/// Adam's step size: the trainer's default. At twice that, the loss fell as far but
/// oscillated on the way (back up to half the start); at this one, initialisations seeded
/// 1 to 6 all ended below a tenth of the start.
const LEARNING_RATE: f64 = 1e-3;
