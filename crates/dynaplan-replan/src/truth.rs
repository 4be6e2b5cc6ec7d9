//! The simulator of the truth: a world whose obstacle arms deviate from their predictions, and
//! the revised predictions a planner receives.

use dynaplan_robot::{ObstacleArm, RobotError, World};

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

/// Arm `arm`'s seed of a truth drawn from `seed`.
fn arm_seed(seed: u64, arm: usize) -> u64 {
    let mut z = seed ^ (arm as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Truth {
    /// Every obstacle arm of `world` deviating by `kind`, drawn from `seed` (each arm its own
    /// draw). The world's moving rigid shapes keep to their keyframes.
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
                Deviation::draw(kind, arm_seed(seed, i), nominal, limits, world.horizon())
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
            Some(lookahead) => arms
                .iter()
                .zip(&self.deviations)
                .enumerate()
                .filter_map(|(i, (a, d))| Some((i, d.spread(r, a.trajectory.len(), lookahead)?)))
                .collect(),
        };
        self.nominal.with_predicted_arms(arms, spreads, self.margin)
    }

    /// The steps at which some arm's prediction changes without a scheduled revision, sorted.
    pub fn events(&self) -> Vec<usize> {
        let mut e: Vec<usize> = self.deviations.iter().flat_map(Deviation::events).collect();
        e.sort_unstable();
        e.dedup();
        e
    }
}
