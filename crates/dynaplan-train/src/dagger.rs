//! DAgger and hard-problem mining: the training data grows with the states the learned planner
//! actually reaches.
//!
//! A **DAgger round** rolls the current model out (GnnTE without backtracking) on training
//! problems, stops at a step drawn uniformly from the states it walked, `(v, t)`, asks SIPP for
//! the optimal continuation from `v` at step `t` (`Problem::with_start`), and adds those
//! decisions to the problem's demonstration (decisions at a `(vertex, step)` the demonstration
//! already labels are not repeated). The network input of a problem does not depend on its
//! start, so the labels join the same encoded graph and cost no extra Stage 1 in training.
//!
//! **Hard-problem mining** adds, from a pool of extra problems, ones the current model fails on
//! (and SIPP solves) as new demonstrations.
//!
//! What a round added is kept as a [`RoundLog`] (in the checkpoint), so that a resumed run
//! rebuilds exactly the same training data without re-running the rounds.

use std::collections::HashSet;
use std::time::Instant;

use dynaplan_core::{Problem, run_planner};
use dynaplan_gnn::{Decision, GnnTe, GnnTeConfig, GnnTePlanner, StepRules};
use dynaplan_sipp::Sipp;
use rand::rngs::ChaCha8Rng;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::demonstration::{Demonstration, LabelScheme, demonstration_labelled};

/// How the DAgger phase runs (after the behaviour-cloning epochs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DaggerConfig {
    /// Rounds of (roll out, relabel, mine, train).
    pub rounds: usize,
    /// Training problems rolled out per round, drawn at random (0: all of them).
    pub problems_per_round: usize,
    /// Epochs trained after each round.
    pub epochs_per_round: usize,
    /// Most pool problems the model fails on added per round (hard-problem mining).
    pub mine_per_round: usize,
    /// Which of the expert's steps label the demonstrations, the relabelled states and the
    /// mined problems: recorded with the run's schedule (a resume with another is refused).
    /// The labelling itself follows the scheme the [`TrainingData`] was made with
    /// ([`TrainingData::labelled`]); give both the same.
    #[serde(default)]
    pub labels: LabelScheme,
}

impl Default for DaggerConfig {
    fn default() -> Self {
        DaggerConfig {
            rounds: 0,
            problems_per_round: 0,
            epochs_per_round: 2,
            mine_per_round: 0,
            labels: LabelScheme::PerStep,
        }
    }
}

/// What a run does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Train one more epoch.
    Epoch,
    /// Run DAgger round `n` (from 1).
    Round(usize),
    /// The schedule is complete.
    Done,
}

impl DaggerConfig {
    /// The next step of a run with `bc_epochs` behaviour-cloning epochs followed by this
    /// config's rounds, after `epochs` epochs and `rounds` rounds.
    pub fn next_step(&self, bc_epochs: usize, epochs: usize, rounds: usize) -> Step {
        if epochs < bc_epochs {
            Step::Epoch
        } else if rounds < self.rounds && epochs >= bc_epochs + rounds * self.epochs_per_round {
            Step::Round(rounds + 1)
        } else if epochs < self.total_epochs(bc_epochs) {
            Step::Epoch
        } else {
            Step::Done
        }
    }

    /// Epochs of the whole run: `bc_epochs` plus `epochs_per_round` per round.
    pub fn total_epochs(&self, bc_epochs: usize) -> usize {
        bc_epochs + self.rounds * self.epochs_per_round
    }
}

/// The expert labels one round added to one demonstration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Relabel {
    /// Index of the demonstration in the training data.
    pub demo: usize,
    /// The expert's decisions from the state the rollout stopped at.
    pub decisions: Vec<Decision>,
}

/// What one DAgger round did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundLog {
    /// Round number, from 1.
    pub round: usize,
    /// Training problems rolled out.
    pub rolled_out: usize,
    /// Of those, problems the model solved.
    pub policy_solved: usize,
    /// Labels added to existing demonstrations.
    pub relabels: Vec<Relabel>,
    /// Pool problems added as new demonstrations (indices into the pool, in order).
    pub mined: Vec<usize>,
    /// Wall time of the round in seconds.
    pub wall_s: f64,
}

impl RoundLog {
    /// Expert decisions the round added (relabels and mined demonstrations not counted).
    pub fn labels_added(&self) -> usize {
        self.relabels.iter().map(|r| r.decisions.len()).sum()
    }
}

/// The demonstrations training runs on, with the problems they came from.
#[derive(Debug, Default)]
pub struct TrainingData {
    problems: Vec<Problem>,
    demos: Vec<Demonstration>,
    /// Pool indices already added by mining.
    mined: HashSet<usize>,
    /// How the expert's plans are labelled.
    labels: LabelScheme,
}

impl TrainingData {
    /// SIPP's demonstrations of `problems` (problems SIPP does not solve are left out),
    /// labelled [`LabelScheme::PerStep`].
    pub fn new(problems: &[Problem]) -> TrainingData {
        TrainingData::labelled(problems, LabelScheme::PerStep)
    }

    /// [`TrainingData::new`] labelled by `labels` (DAgger's rounds and mining label the same
    /// way).
    pub fn labelled(problems: &[Problem], labels: LabelScheme) -> TrainingData {
        let demos = crate::demonstration::demonstrations_labelled(problems, labels);
        let (problems, demos) = problems
            .iter()
            .zip(demos)
            .filter_map(|(p, d)| Some((p.fork(), d?)))
            .unzip();
        TrainingData {
            problems,
            demos,
            mined: HashSet::new(),
            labels,
        }
    }

    /// The demonstrations, in training order.
    pub fn demos(&self) -> &[Demonstration] {
        &self.demos
    }

    /// The problem of each demonstration.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Expert decisions over all demonstrations.
    pub fn decisions(&self) -> usize {
        self.demos.iter().map(|d| d.decisions.len()).sum()
    }

    /// Adds what `round` added (relabels and mined pool problems) again, e.g. after a resume.
    /// Fails if the round refers to a demonstration or pool problem that is not there.
    pub fn apply(&mut self, round: &RoundLog, pool: &[Problem]) -> Result<(), String> {
        for r in &round.relabels {
            let demo = self.demos.get_mut(r.demo).ok_or_else(|| {
                format!(
                    "round {} relabels demonstration {} of {}",
                    round.round,
                    r.demo,
                    self.problems.len()
                )
            })?;
            merge(demo, &r.decisions);
        }
        for &i in &round.mined {
            let problem = pool.get(i).ok_or_else(|| {
                format!(
                    "round {} mined pool problem {i} of {}",
                    round.round,
                    pool.len()
                )
            })?;
            let demo = demonstration_labelled(problem, self.labels).ok_or_else(|| {
                format!(
                    "round {}: SIPP does not solve pool problem {i}",
                    round.round
                )
            })?;
            self.problems.push(problem.fork());
            self.demos.push(demo);
            self.mined.insert(i);
        }
        Ok(())
    }

    /// Runs DAgger round `round` with `model` and mines `pool`, without changing the data
    /// (apply the result with [`TrainingData::apply`]). Random choices come from
    /// `(seed, round)` only; the rollouts run in parallel.
    pub fn round(
        &self,
        model: &GnnTe,
        model_config: &GnnTeConfig,
        config: &DaggerConfig,
        pool: &[Problem],
        round: usize,
        seed: u64,
    ) -> RoundLog {
        let start = Instant::now();
        let planner = GnnTePlanner::fused(model, model_config.clone());
        let round_seed = seed ^ 0xDA66_E500_0000_0000 ^ (round as u64).wrapping_mul(0x2545_F491);
        let mut chosen: Vec<usize> = (0..self.demos.len()).collect();
        chosen.shuffle(&mut ChaCha8Rng::seed_from_u64(round_seed));
        if config.problems_per_round > 0 {
            chosen.truncate(config.problems_per_round);
        }
        chosen.sort_unstable();
        let outcomes: Vec<(bool, Option<Relabel>)> = chosen
            .par_iter()
            .map(|&i| {
                let mut rng = ChaCha8Rng::seed_from_u64(round_seed ^ (i as u64 + 1));
                self.relabel(&planner, i, &mut rng)
            })
            .collect();
        let policy_solved = outcomes.iter().filter(|o| o.0).count();
        let relabels = outcomes.into_iter().filter_map(|o| o.1).collect();
        let mined = self.mine(&planner, pool, config.mine_per_round);
        RoundLog {
            round,
            rolled_out: chosen.len(),
            policy_solved,
            relabels,
            mined,
            wall_s: start.elapsed().as_secs_f64(),
        }
    }

    /// Rolls `planner` out on demonstration `i`'s problem and asks SIPP from a random state of
    /// the rollout → (the rollout reached the goal, the new labels if any).
    fn relabel(
        &self,
        planner: &GnnTePlanner,
        i: usize,
        rng: &mut ChaCha8Rng,
    ) -> (bool, Option<Relabel>) {
        let problem = &self.problems[i];
        let (out, states) = planner.trace(problem);
        let solved = out.result.is_ok();
        let states: Vec<_> = states
            .into_iter()
            .filter(|s| s.vertex != problem.goal())
            .collect();
        if states.is_empty() {
            return (solved, None);
        }
        let pick = rng.random_range(0..states.len());
        let at = states[pick];
        let Ok(from) = problem.with_start(at.vertex, at.time) else {
            return (solved, None);
        };
        let Ok(plan) = run_planner(&Sipp, &from).result else {
            return (solved, None);
        };
        let demo = &self.demos[i];
        let known: HashSet<(usize, usize)> =
            demo.decisions.iter().map(|d| (d.vertex, d.time)).collect();
        // the rollout's rule state where it stopped (it does not backtrack in a round)
        let rules = (self.labels == LabelScheme::Followable)
            .then(|| StepRules::after(demo.input.vertices, &states[..=pick]));
        let new: Vec<Decision> = self
            .labels
            .label(&demo.input, &plan, rules)
            .unwrap_or_default()
            .into_iter()
            .filter(|d| !known.contains(&(d.vertex, d.time)))
            .collect();
        let relabel = (!new.is_empty()).then_some(Relabel {
            demo: i,
            decisions: new,
        });
        (solved, relabel)
    }

    /// The first `want` pool problems (in pool order, not mined before) that `planner` fails
    /// on and SIPP solves.
    fn mine(&self, planner: &GnnTePlanner, pool: &[Problem], want: usize) -> Vec<usize> {
        if want == 0 {
            return Vec::new();
        }
        let fresh: Vec<usize> = (0..pool.len())
            .filter(|i| !self.mined.contains(i))
            .collect();
        let mut found = Vec::new();
        for chunk in fresh.chunks(64) {
            let failed: Vec<usize> = chunk
                .par_iter()
                .copied()
                .filter(|&i| {
                    run_planner(planner, &pool[i]).result.is_err()
                        && demonstration_labelled(&pool[i], self.labels).is_some()
                })
                .collect();
            found.extend(failed);
            if found.len() >= want {
                break;
            }
        }
        found.truncate(want);
        found
    }
}

/// Adds `new` decisions to `demo`, skipping `(vertex, step)` pairs it labels already.
fn merge(demo: &mut Demonstration, new: &[Decision]) {
    let known: HashSet<(usize, usize)> =
        demo.decisions.iter().map(|d| (d.vertex, d.time)).collect();
    demo.decisions.extend(
        new.iter()
            .filter(|d| !known.contains(&(d.vertex, d.time)))
            .cloned(),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_is_cloning_then_rounds_each_followed_by_its_epochs() {
        let c = DaggerConfig {
            rounds: 2,
            epochs_per_round: 3,
            ..DaggerConfig::default()
        };
        let mut steps = Vec::new();
        let (mut epochs, mut rounds) = (0, 0);
        loop {
            match c.next_step(2, epochs, rounds) {
                Step::Done => break,
                Step::Epoch => epochs += 1,
                Step::Round(r) => {
                    assert_eq!(r, rounds + 1);
                    rounds = r;
                }
            }
            steps.push((epochs, rounds));
        }
        let expected = [
            (1, 0),
            (2, 0),
            (2, 1),
            (3, 1),
            (4, 1),
            (5, 1),
            (5, 2),
            (6, 2),
            (7, 2),
            (8, 2),
        ];
        assert_eq!(steps, expected);
        assert_eq!(c.total_epochs(2), 8);
        // no rounds: plain behaviour cloning
        assert_eq!(DaggerConfig::default().next_step(2, 2, 0), Step::Done);
    }
}
