//! How an obstacle arm departs from its first prediction, and what a planner would predict of
//! it at each revision.
//!
//! The first prediction is the world's own trajectory (the *nominal* one, a configuration per
//! step, held after its last). Four kinds of deviation, each drawn from a seed
//! ([`Deviation::draw`]):
//!
//! - **speed**: the arm runs its nominal path `f` times as fast, `f` uniform in `[0.7, 1.3]`
//!   (off by up to ±30%). Once it has moved, its progress tells the speed, so every revision
//!   after the first step predicts the truth.
//! - **stop**: it stops at a step drawn in the first three fifths of the horizon, for an eighth
//!   to a third of it, then goes on where it stopped. While stopped it may stay or go on at any
//!   moment: the prediction is both, the arm staying and a second copy of it going on at once
//!   (an alternative, [`Deviation::alternatives`]), revised at every step it stays (each a
//!   revision event); once it moves again the prediction is the truth.
//! - **new goal**: at a step drawn in the first three fifths of the horizon it turns to a new
//!   configuration, as far from where it is as its nominal goal (a task like the one it
//!   leaves) in a random direction, inside its joint limits, moving straight there at its
//!   nominal pace (the largest joint change per step of its trajectory) and staying. Its
//!   controller announces the new motion [`NEW_GOAL_NOTICE`] steps before it turns (a revision
//!   event): from then on the prediction is the truth. (Without notice a turn into the robot's
//!   way can leave it no escape within the step it learns of it.)
//! - **random walk**: it follows its nominal trajectory plus a random walk whose increments
//!   are uniform with a standard deviation of [`RANDOM_WALK_SIGMA`] rad per step per joint
//!   (kept inside the limits), frozen once the nominal trajectory ends. A revision knows the
//!   offset so far and predicts it constant: the prediction errs more the further ahead it
//!   reaches.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// The standard deviation of the random walk's increments (rad per step per joint).
pub const RANDOM_WALK_SIGMA: f64 = 0.015;
/// Steps between the announcement of a new goal and the turn.
pub const NEW_GOAL_NOTICE: usize = 2;
/// The range of the speed factor: off by up to ±30%.
pub const SPEED_RANGE: (f64, f64) = (0.7, 1.3);

/// The kinds of deviation, by name (`speed`, `stop`, `new-goal`, `random-walk`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DeviationKind {
    /// Faster or slower along the nominal path.
    Speed,
    /// A stop part-way, then on.
    Stop,
    /// A new goal part-way.
    NewGoal,
    /// A random walk about the nominal trajectory.
    RandomWalk,
}

impl DeviationKind {
    /// Every kind, in the order tables list them.
    pub const ALL: [DeviationKind; 4] = [
        DeviationKind::Speed,
        DeviationKind::Stop,
        DeviationKind::NewGoal,
        DeviationKind::RandomWalk,
    ];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DeviationKind::Speed => "speed",
            DeviationKind::Stop => "stop",
            DeviationKind::NewGoal => "new-goal",
            DeviationKind::RandomWalk => "random-walk",
        }
    }
}

impl std::str::FromStr for DeviationKind {
    type Err = String;
    fn from_str(s: &str) -> Result<DeviationKind, String> {
        DeviationKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!("unknown deviation `{s}` (known: speed, stop, new-goal, random-walk)")
            })
    }
}

/// One arm's deviation from its nominal trajectory, drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Deviation {
    /// The nominal path at `factor` times its speed.
    Speed {
        /// The speed factor.
        factor: f64,
    },
    /// Stopped from step `at` for `steps` steps.
    Stop {
        /// The step it stops at.
        at: usize,
        /// How long it stays stopped.
        steps: usize,
    },
    /// From step `at`, straight to `goal` at `pace` (rad per step, every joint at most).
    NewGoal {
        /// The step it turns.
        at: usize,
        /// Its new goal configuration.
        goal: Vec<f64>,
        /// Its pace.
        pace: f64,
    },
    /// The nominal trajectory plus `offsets[t]` (one per step, the walk so far).
    RandomWalk {
        /// The offset at each step of the nominal trajectory (held after).
        offsets: Vec<Vec<f64>>,
    },
}

/// The largest increment of the random walk (rad per step per joint): its increments are
/// uniform in `[−b, b]`, `b = √3 σ`.
pub fn random_walk_bound() -> f64 {
    RANDOM_WALK_SIGMA * 3f64.sqrt()
}

/// A joint's limits.
pub type Limits = Vec<(f64, f64)>;

/// `nominal` at the fractional step `s` (held before 0 and after its end).
pub(crate) fn nominal_at(nominal: &[Vec<f64>], s: f64) -> Vec<f64> {
    let last = nominal.len() - 1;
    let s = s.clamp(0.0, last as f64);
    let i = (s.floor() as usize).min(last);
    let j = (i + 1).min(last);
    let f = s - i as f64;
    nominal[i]
        .iter()
        .zip(&nominal[j])
        .map(|(a, b)| a + f * (b - a))
        .collect()
}

fn clamp_into(q: &mut [f64], limits: &Limits) {
    for (x, (lo, hi)) in q.iter_mut().zip(limits) {
        *x = x.clamp(*lo, *hi);
    }
}

/// The largest change of one joint in one step of `nominal` (at least 1e-3).
fn pace_of(nominal: &[Vec<f64>]) -> f64 {
    nominal
        .windows(2)
        .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (b - a).abs()))
        .fold(1e-3, f64::max)
}

impl Deviation {
    /// The deviation of `kind` drawn from `seed` for an arm with joint `limits` on `nominal`
    /// over a world of `horizon` steps.
    pub fn draw(
        kind: DeviationKind,
        seed: u64,
        nominal: &[Vec<f64>],
        limits: &Limits,
        horizon: usize,
    ) -> Deviation {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let h = horizon.max(5);
        // late enough for the notice of a new goal
        let part_way = |rng: &mut ChaCha8Rng| {
            let first = (h / 5).max(NEW_GOAL_NOTICE + 1);
            rng.random_range(first..=(3 * h / 5).max(first))
        };
        match kind {
            DeviationKind::Speed => Deviation::Speed {
                factor: rng.random_range(SPEED_RANGE.0..=SPEED_RANGE.1),
            },
            DeviationKind::Stop => {
                let at = part_way(&mut rng);
                let steps = rng.random_range((h / 8).max(1)..=(h / 3).max(1));
                Deviation::Stop { at, steps }
            }
            DeviationKind::NewGoal => {
                let at = part_way(&mut rng);
                let last = nominal.len() - 1;
                let here = &nominal[at.min(last)];
                // a task like the one it leaves: as far from here as its nominal goal is
                let reach = here
                    .iter()
                    .zip(&nominal[last])
                    .map(|(a, b)| (b - a) * (b - a))
                    .sum::<f64>()
                    .sqrt()
                    .max(pace_of(nominal) * 5.0);
                let direction: Vec<f64> =
                    here.iter().map(|_| rng.random_range(-1.0..=1.0)).collect();
                let norm = direction
                    .iter()
                    .map(|d| d * d)
                    .sum::<f64>()
                    .sqrt()
                    .max(1e-9);
                let mut goal: Vec<f64> = here
                    .iter()
                    .zip(&direction)
                    .map(|(q, d)| q + reach * d / norm)
                    .collect();
                clamp_into(&mut goal, limits);
                Deviation::NewGoal {
                    at,
                    goal,
                    pace: pace_of(nominal),
                }
            }
            DeviationKind::RandomWalk => {
                let width = random_walk_bound();
                let dof = nominal.first().map_or(0, Vec::len);
                let mut offsets = vec![vec![0.0; dof]];
                for t in 1..nominal.len() {
                    let mut next: Vec<f64> = offsets[t - 1]
                        .iter()
                        .map(|o| o + rng.random_range(-width..=width))
                        .collect();
                    // the offset keeps the arm inside its limits
                    let mut q: Vec<f64> =
                        nominal[t].iter().zip(&next).map(|(a, o)| a + o).collect();
                    clamp_into(&mut q, limits);
                    for ((o, x), a) in next.iter_mut().zip(&q).zip(&nominal[t]) {
                        *o = x - a;
                    }
                    offsets.push(next);
                }
                Deviation::RandomWalk { offsets }
            }
        }
    }

    /// The arm's true trajectory: a configuration per step until it comes to rest.
    pub fn truth(&self, nominal: &[Vec<f64>], limits: &Limits) -> Vec<Vec<f64>> {
        let last = nominal.len() - 1;
        match self {
            Deviation::Speed { factor } => {
                let steps = ((last as f64) / factor).ceil() as usize;
                (0..=steps)
                    .map(|t| nominal_at(nominal, t as f64 * factor))
                    .collect()
            }
            Deviation::Stop { at, steps } => (0..=last + steps)
                .map(|t| {
                    let s = if t < *at {
                        t
                    } else if t < at + steps {
                        *at
                    } else {
                        t - steps
                    };
                    nominal[s.min(last)].clone()
                })
                .collect(),
            Deviation::NewGoal { at, goal, pace } => {
                let mut out: Vec<Vec<f64>> =
                    (0..=*at).map(|t| nominal[t.min(last)].clone()).collect();
                let from = out[*at].clone();
                let mut goal = goal.clone();
                clamp_into(&mut goal, limits);
                let far = from
                    .iter()
                    .zip(&goal)
                    .map(|(a, b)| (b - a).abs())
                    .fold(0.0, f64::max);
                let n = (far / pace).ceil() as usize;
                for k in 1..=n {
                    let f = k as f64 / n as f64;
                    out.push(
                        from.iter()
                            .zip(&goal)
                            .map(|(a, b)| a + f * (b - a))
                            .collect(),
                    );
                }
                out
            }
            Deviation::RandomWalk { offsets } => nominal
                .iter()
                .zip(offsets)
                .map(|(q, o)| {
                    let mut x: Vec<f64> = q.iter().zip(o).map(|(a, b)| a + b).collect();
                    clamp_into(&mut x, limits);
                    x
                })
                .collect(),
        }
    }

    /// What a planner would predict at step `r` (module docs): the truth up to `r`, then its
    /// best guess of the rest.
    pub fn prediction(&self, r: usize, nominal: &[Vec<f64>], limits: &Limits) -> Vec<Vec<f64>> {
        let truth = self.truth(nominal, limits);
        let known = |upto: usize| truth[..=upto.min(truth.len() - 1)].to_vec();
        match self {
            // the progress made tells the speed once the arm has moved
            Deviation::Speed { .. } if r == 0 => nominal.to_vec(),
            Deviation::Speed { .. } => truth,
            Deviation::Stop { at, .. } if r < *at => nominal.to_vec(),
            // stopped: it is predicted to stay
            Deviation::Stop { at, steps } if r < at + steps => known(r),
            Deviation::Stop { .. } => truth,
            Deviation::NewGoal { at, .. } if r + NEW_GOAL_NOTICE < *at => nominal.to_vec(),
            Deviation::NewGoal { .. } => truth,
            Deviation::RandomWalk { offsets } => {
                let mut out = known(r);
                let offset = &offsets[r.min(offsets.len() - 1)];
                for q in nominal.iter().skip(out.len()) {
                    let mut x: Vec<f64> = q.iter().zip(offset).map(|(a, b)| a + b).collect();
                    clamp_into(&mut x, limits);
                    out.push(x);
                }
                out
            }
        }
    }

    /// Other trajectories the arm may follow as seen at step `r`, besides [`Self::prediction`]:
    /// a planner must keep clear of them too. A stopped arm may go on at once (module docs).
    pub fn alternatives(
        &self,
        r: usize,
        nominal: &[Vec<f64>],
        limits: &Limits,
    ) -> Vec<Vec<Vec<f64>>> {
        match self {
            Deviation::Stop { at, steps } if *at <= r && r < at + steps => {
                let last = nominal.len() - 1;
                let truth = self.truth(nominal, limits);
                let mut going_on = truth[..=r.min(truth.len() - 1)].to_vec();
                going_on.extend((1..=last.saturating_sub(*at)).map(|k| nominal[at + k].clone()));
                vec![going_on]
            }
            _ => Vec::new(),
        }
    }

    /// How far off [`Self::prediction`] made at step `r` can be at each step (radians, every
    /// joint at most), for an arm whose nominal trajectory has `steps` steps: the error the
    /// prediction knows it has. For a random walk, its increments' bound times the steps
    /// ahead of `r` (none at `r` and before; frozen where the walk ends), grown for at most
    /// `lookahead` steps and held after (`None`: the whole reachable box); `None` for the
    /// kinds whose predictions carry no such error (they are revised at their events
    /// instead).
    pub fn spread(&self, r: usize, steps: usize, lookahead: Option<usize>) -> Option<Vec<f64>> {
        match self {
            Deviation::RandomWalk { .. } => {
                let width = random_walk_bound();
                let end = steps.saturating_sub(1);
                Some(
                    (0..steps)
                        .map(|t| {
                            let ahead = t.min(end).saturating_sub(r);
                            width * lookahead.map_or(ahead, |l| ahead.min(l)) as f64
                        })
                        .collect(),
                )
            }
            _ => None,
        }
    }

    /// The steps at which the prediction changes without a scheduled revision: every step of
    /// a stop (each one it has not gone on yet moves the copy that goes on at once) and the
    /// start again, a new goal.
    pub fn events(&self) -> Vec<usize> {
        match self {
            Deviation::Stop { at, steps } => (*at..=at + steps).collect(),
            Deviation::NewGoal { at, .. } => vec![at.saturating_sub(NEW_GOAL_NOTICE)],
            Deviation::Speed { .. } | Deviation::RandomWalk { .. } => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: a stop drawn after the nominal trajectory ends (a scene whose arm finishes
    /// early in a long horizon) panicked when its alternative was asked for.
    #[test]
    fn a_stop_after_the_trajectory_ends_predicts_without_panicking() {
        let nominal: Vec<Vec<f64>> = (0..10).map(|t| vec![t as f64 * 0.1, 0.0]).collect();
        let limits = vec![(-3.0, 3.0); 2];
        let stop = Deviation::Stop { at: 30, steps: 8 };
        for r in [0, 29, 30, 33, 37, 38, 50] {
            let p = stop.prediction(r, &nominal, &limits);
            let alternatives = stop.alternatives(r, &nominal, &limits);
            assert!(!p.is_empty());
            for a in alternatives {
                assert_eq!(a.last(), nominal.last(), "step {r}");
            }
        }
        // every kind, every step, over a horizon far past the trajectory
        for kind in DeviationKind::ALL {
            let d = Deviation::draw(kind, 7, &nominal, &limits, 120);
            for r in 0..130 {
                let _ = d.prediction(r, &nominal, &limits);
                let _ = d.alternatives(r, &nominal, &limits);
            }
        }
    }
}
