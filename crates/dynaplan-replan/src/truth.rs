//! The simulator of the truth: a world whose obstacle arms deviate from their predictions, and
//! the revised predictions a planner receives.

use dynaplan_robot::{ObstacleArm, RobotError, World};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

use crate::deviation::{Deviation, DeviationKind, Limits};

/// The world as planned for (its obstacle arms' nominal trajectories) and as it happens.
#[derive(Clone)]
pub struct Truth {
    /// The world of the first prediction.
    nominal: World,
    /// Each arm's nominal trajectory and limits.
    arms: Vec<(Vec<Vec<f64>>, Limits)>,
    /// Each arm's deviation.
    deviations: Vec<Deviation>,
    /// Extra clearance (metres) around every predicted arm.
    margin: f64,
    /// Whether predictions carry their error as a spread, and how many steps ahead it grows
    /// (`Some(None)`: as far as it reaches).
    spread: Option<Option<usize>>,
}

/// The most draws of a new goal that keeps clear of the ego's base ([`Truth::draw`]).
pub const NEW_GOAL_DRAWS: u64 = 32;

/// Configurations of the ego [`hits_ego_base`] samples for one that is free.
const ROOM_SAMPLES: usize = 256;

/// Whether obstacle arm `arm` of `world` on `trajectory` (the others on theirs) leaves the ego
/// no room at some step from `from` on: runs into its links that never move
/// ([`World::ego_base_hit`]), or touches every one of [`ROOM_SAMPLES`] configurations drawn
/// over the ego's limits (an arm parked in the robot's base column, say). A world refusing
/// the trajectory counts as leaving no room.
fn hits_ego_base(world: &World, arm: usize, trajectory: &[Vec<f64>], from: usize) -> bool {
    let mut all: Vec<Vec<Vec<f64>>> = world
        .obstacles()
        .iter()
        .map(|o| o.trajectory.clone())
        .collect();
    all[arm] = trajectory.to_vec();
    let Ok(w) = world.with_obstacle_trajectories(&all) else {
        return true;
    };
    let end = w.horizon();
    if from >= end {
        return false;
    }
    if (from..end).any(|t| w.ego_base_hit(t)) {
        return true;
    }
    // the steps at which some sampled configuration is free
    let mut rng = ChaCha8Rng::seed_from_u64(0x0e90_ba5e);
    let dofs = w.ego().chain().dofs();
    let mut room = vec![false; end - from];
    let mut free = Vec::new();
    for _ in 0..ROOM_SAMPLES {
        let q: Vec<f64> = dofs
            .iter()
            .map(|d| rng.random_range(d.lower..=d.upper))
            .collect();
        if w.free_steps(&q, from..end, &mut free).is_err() {
            return true;
        }
        for (r, f) in room.iter_mut().zip(&free) {
            *r |= *f;
        }
        if room.iter().all(|r| *r) {
            return false;
        }
    }
    true
}

/// Arm `arm`'s seed of a truth drawn from `seed`.
fn arm_seed(seed: u64, arm: usize) -> u64 {
    let mut z = seed ^ (arm as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Truth {
    /// Every obstacle arm of `world` deviating by `kind`, drawn from `seed` (each arm its own
    /// draw). The world's moving rigid shapes keep to their keyframes. A new goal is drawn
    /// again (up to [`NEW_GOAL_DRAWS`] times) while its motion would run the arm into the
    /// ego's base ([`World::ego_base_hit`]): a task no cell gives an arm, and a collision no
    /// motion of the robot could avoid.
    pub fn draw(world: &World, kind: DeviationKind, seed: u64) -> Truth {
        let arms: Vec<(Vec<Vec<f64>>, Limits)> = world
            .obstacles()
            .iter()
            .map(|o| {
                let limits = o
                    .arm
                    .chain()
                    .dofs()
                    .iter()
                    .map(|d| (d.lower, d.upper))
                    .collect();
                (o.trajectory.clone(), limits)
            })
            .collect();
        let deviations = arms
            .iter()
            .enumerate()
            .map(|(i, (nominal, limits))| {
                let draw = |attempt: u64| {
                    let s = arm_seed(seed, i) ^ attempt.wrapping_mul(0xd1b5_4a32_d192_ed03);
                    Deviation::draw(kind, s, nominal, limits, world.horizon())
                };
                if kind != DeviationKind::NewGoal {
                    return draw(0);
                }
                (0..NEW_GOAL_DRAWS)
                    .map(draw)
                    .find(|d| {
                        let from = match d {
                            Deviation::NewGoal { at, .. } => *at,
                            _ => 0,
                        };
                        !hits_ego_base(world, i, &d.truth(nominal, limits), from)
                    })
                    .unwrap_or_else(|| draw(0))
            })
            .collect();
        Truth {
            nominal: world.fork(),
            arms,
            deviations,
            margin: 0.0,
            spread: None,
        }
    }

    /// The same truth whose predictions keep `metres` more clearance around every arm (a
    /// margin for a prediction's error; the truth itself is judged without it).
    pub fn with_margin(mut self, metres: f64) -> Truth {
        self.margin = metres;
        self
    }

    /// The same truth whose predictions are sets: each arm known to within the error its
    /// prediction knows it has ([`Deviation::spread`]: a random walk's reachable box), grown
    /// for at most `lookahead` steps ahead (`None`: all the way), kept clear of
    /// ([`World::with_predicted_arms`]).
    pub fn with_spread(mut self, lookahead: Option<usize>) -> Truth {
        self.spread = Some(lookahead);
        self
    }

    /// Whether its predictions add anything to the trajectories they predict (a margin, sets):
    /// then even the first prediction differs from the nominal world.
    pub fn shapes_predictions(&self) -> bool {
        self.margin > 0.0 || self.spread.is_some()
    }

    /// The deviations drawn.
    pub fn deviations(&self) -> &[Deviation] {
        &self.deviations
    }

    /// The world as first predicted.
    pub fn nominal(&self) -> &World {
        &self.nominal
    }

    /// Every arm's true trajectory.
    pub fn true_trajectories(&self) -> Vec<Vec<Vec<f64>>> {
        self.arms
            .iter()
            .zip(&self.deviations)
            .map(|((nominal, limits), d)| d.truth(nominal, limits))
            .collect()
    }

    /// The world as it happens.
    pub fn true_world(&self) -> Result<World, RobotError> {
        self.nominal
            .with_obstacle_trajectories(&self.true_trajectories())
    }

    /// Every arm's trajectory as predicted at step `r`: the truth up to `r`, then the best
    /// guess of the rest.
    pub fn predicted_trajectories(&self, r: usize) -> Vec<Vec<Vec<f64>>> {
        self.arms
            .iter()
            .zip(&self.deviations)
            .map(|((nominal, limits), d)| d.prediction(r, nominal, limits))
            .collect()
    }

    /// The world as predicted at step `r`: every arm on its predicted trajectory, and a copy
    /// of it on each alternative it may follow ([`Deviation::alternatives`]), every one with
    /// the truth's margin ([`Truth::with_margin`]) and, where asked ([`Truth::with_spread`]),
    /// its prediction's spread.
    pub fn predicted_world(&self, r: usize) -> Result<World, RobotError> {
        let own = self.nominal.obstacles();
        let mut arms: Vec<ObstacleArm> = own
            .iter()
            .zip(self.predicted_trajectories(r))
            .map(|(o, trajectory)| ObstacleArm {
                trajectory,
                ..o.clone()
            })
            .collect();
        for ((o, (nominal, limits)), d) in own.iter().zip(&self.arms).zip(&self.deviations) {
            for trajectory in d.alternatives(r, nominal, limits) {
                arms.push(ObstacleArm {
                    trajectory,
                    ..o.clone()
                });
            }
        }
        let spreads = match self.spread {
            None => Vec::new(),
            Some(lookahead) => self
                .spreads(r, lookahead)
                .into_iter()
                .enumerate()
                .filter_map(|(i, s)| Some((i, s?)))
                .collect(),
        };
        self.nominal.with_predicted_arms(arms, spreads, self.margin)
    }

    /// How far off each arm's prediction made at step `r` can be at each of its steps
    /// ([`Deviation::spread`], grown for at most `lookahead` steps ahead), `None` for an arm
    /// whose prediction carries no such error.
    pub fn spreads(&self, r: usize, lookahead: Option<usize>) -> Vec<Option<Vec<f64>>> {
        self.arms
            .iter()
            .zip(&self.deviations)
            .map(|((nominal, _), d)| d.spread(r, nominal.len(), lookahead))
            .collect()
    }

    /// The steps at which some arm's prediction changes without a scheduled revision, sorted.
    pub fn events(&self) -> Vec<usize> {
        let mut e: Vec<usize> = self.deviations.iter().flat_map(Deviation::events).collect();
        e.sort_unstable();
        e.dedup();
        e
    }
}
