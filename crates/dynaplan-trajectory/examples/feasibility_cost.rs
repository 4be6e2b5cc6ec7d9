//! The cost of feasibility: SIPP's plans (instant velocity changes at the speed limit) against
//! the followable, certified trajectories `time_plan` makes of them (the joints' velocity,
//! acceleration and jerk limits kept, the defaults of `DynamicLimits::defaults`), on freshly
//! drawn held-out problems in continuous time: 2arms and kuka7 (problems drawn as the sets draw
//! them, SIPP-solvable, seed 2036), and the Panda workcell (start and goal drawn among the
//! scene roadmap's vertices, seed 2036).
//!
//! Per set: how many plans kept their own schedule once smoothed, how many needed the repair
//! along their path, how many the search in the rest-to-rest model (SIPP), how many have no
//! safe timing at all; the followable arrival over the plan's
//! (mean, median, max); what the samples broke (limits at 1 kHz, obstacles at 40 instants a
//! step: both must be 0); the median time to parametrise and certify.
//!
//! Run: `cargo run --release -p dynaplan-trajectory --example feasibility_cost -- [N_2ARMS
//! [N_KUKA7 [N_PANDA]]]` (defaults 200, 100, 30)

use std::sync::Arc;
use std::time::Instant;

use dynaplan_core::{Problem, TimeModel, run_planner};
use dynaplan_robot::World;
use dynaplan_scenario::{
    ArmLibrary, Case, GeneratorConfig, WorldOverrides, fixtures::fixture, problem_seed,
};
use dynaplan_sipp::Sipp;
use dynaplan_trajectory::{Schedule, TimingConfig, TimingError, followable};

const SEED: u64 = 2036;

#[derive(Default)]
struct Tally {
    planned: usize,
    kept: usize,
    repaired: usize,
    replanned: usize,
    untimed: usize,
    ratios: Vec<f64>,
    broken_limits: usize,
    sampled_hits: usize,
    wall_ms: Vec<f64>,
}

impl Tally {
    fn add(
        &mut self,
        world: &Arc<World>,
        problem: &Problem,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let Ok(plan) = run_planner(&Sipp, problem).result else {
            return Ok(());
        };
        self.planned += 1;
        let config = TimingConfig::for_world(world, None, (None, None), problem.goal_test())?;
        let limits = config.limits.clone();
        let clock = Instant::now();
        let timing = followable(
            &plan,
            problem,
            &Arc::new(world.fork()),
            &config,
            Some(&Sipp),
        );
        self.wall_ms.push(clock.elapsed().as_secs_f64() * 1e3);
        let timing = match timing {
            Ok(t) => t,
            Err(TimingError::NoSafeTiming(_)) => {
                self.untimed += 1;
                return Ok(());
            }
            Err(e) => return Err(e.into()),
        };
        match timing.report.schedule {
            Schedule::Plan => self.kept += 1,
            Schedule::Repaired => self.repaired += 1,
            Schedule::Replanned => self.replanned += 1,
        }
        self.ratios.push(timing.report.arrival_ratio());
        let tr = &timing.trajectory;
        if tr.check_limits(&tr.sample(1e-3), &limits).is_err() {
            self.broken_limits += 1;
        }
        if tr.first_sampled_collision(world, 40)?.is_some() {
            self.sampled_hits += 1;
        }
        Ok(())
    }

    fn print(&mut self, name: &str) {
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let mean = self.ratios.iter().sum::<f64>() / self.ratios.len().max(1) as f64;
        let max = self.ratios.iter().copied().fold(f64::NAN, f64::max);
        println!(
            "{name}: {} plans: {} kept their schedule, {} repaired along the path, {} replanned \
             rest to rest, {} no safe timing; \
             arrival / plan's: mean {mean:.3}, median {:.3}, max {max:.3}; \
             broken limits {}, sampled collisions {}; time_plan median {:.2} ms",
            self.planned,
            self.kept,
            self.repaired,
            self.replanned,
            self.untimed,
            median(&mut self.ratios),
            self.broken_limits,
            self.sampled_hits,
            median(&mut self.wall_ms),
        );
    }
}

fn preset(env: &str, count: usize) -> Result<(), Box<dyn std::error::Error>> {
    // the sets' own roadmaps and draws, in continuous time
    let config = GeneratorConfig {
        time_model: Some(TimeModel::Continuous),
        ..GeneratorConfig::default()
    };
    let generator = dynaplan_testkit::generator_with(env, config);
    let mut tally = Tally::default();
    for i in 0..count {
        let instance = dynaplan_testkit::accepted(&generator, problem_seed(SEED, i), false);
        tally.add(&instance.world, &instance.problem)?;
    }
    tally.print(env);
    Ok(())
}

fn workcell(count: usize) -> Result<(), Box<dyn std::error::Error>> {
    let library = ArmLibrary::new();
    let case = Case::from_scene(
        &fixture("scenes/panda_workcell.toml"),
        &WorldOverrides::default(),
        &library,
    )?;
    let roadmap = Arc::clone(case.problem.roadmap_arc());
    let n = roadmap.len() as u64;
    let mut tally = Tally::default();
    for i in 0..count {
        let draw = problem_seed(SEED, i);
        let (start, goal) = ((draw % n) as u32, ((draw / n) % n) as u32);
        if start == goal {
            continue;
        }
        let problem = Problem::in_world(Arc::clone(&roadmap), case.world.clone(), start, goal, 0)?
            .with_goal_test(case.problem.goal_test());
        tally.add(&case.world, &problem)?;
    }
    tally.print("panda workcell");
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: usize| -> Result<usize, Box<dyn std::error::Error>> {
        Ok(match std::env::args().nth(i) {
            Some(s) => s.parse()?,
            None => default,
        })
    };
    preset("2arms", arg(1, 200)?)?;
    preset("kuka7", arg(2, 100)?)?;
    workcell(arg(3, 30)?)?;
    Ok(())
}
