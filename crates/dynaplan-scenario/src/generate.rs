//! Drawing planning problems for an environment preset, as the paper's reference does.
//!
//! One problem from one seed. First the obstacle bases, the obstacle trajectories, the start
//! and the goal, in one of two ways (the preset's [`ProblemDistribution`], or the config's
//! override):
//!
//! * **uniform** (the reference's planar generator): obstacle trajectories are straight
//!   joint-space lines of the preset's length (or polylines through random waypoints) sampled
//!   into `T` poses, a start free at `t = 0` and a goal the preset's distance away, free at
//!   `t = T − 1`, all drawn inside the joint limits narrowed to the preset's `sample_range`;
//! * **workspace-ik** (the reference's iiwa generator, [`crate::workspace_ik`]): the arms are
//!   coupled in the workspace by inverse kinematics so that they meet.
//!
//! Then cuboids, redrawn while they touch the start, the goal or an obstacle arm anywhere on its
//! trajectory (a cuboid that finds no place is left out); then the roadmap, whose samples are
//! rejected against the cuboids and the obstacles' last poses when the preset (or the config)
//! asks. A draw that fails, or that the caller's acceptance test rejects (the CLI keeps only
//! problems SIPP solves), is redrawn from the next attempt of the same seed.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::preset::{Environment, ProblemDistribution};
use crate::scene::ArmLibrary;
use crate::scene::straight_line;
use dynaplan_robot::limits::{MAX_STEPS, MAX_VERTICES};
use dynaplan_robot::{Cuboid, ObstacleArm, TimeModel, World};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{ProblemSetError, Result};
use crate::problem_spec::{Instance, ProblemSpec, RoadmapSpec};
use crate::workspace_ik;
use dynaplan_roadmap::connect::{Connection, connect};
use dynaplan_roadmap::sampling::JointBox;

/// The shape of obstacle trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TrajectoryShape {
    /// A straight joint-space line (the paper's).
    #[default]
    Straight,
    /// A polyline of `segments` equal-length straight pieces in random directions, traversed at
    /// constant speed.
    Waypoints {
        /// Number of pieces (at least 1).
        segments: usize,
    },
}

/// Settings of problem generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorConfig {
    /// Roadmap samples besides the start and the goal (paper: 1000).
    pub samples: usize,
    /// How roadmap vertices are connected (paper: 50 nearest neighbours).
    pub connection: Connection,
    /// Reject roadmap samples that touch a static cuboid (also when the preset asks).
    pub reject_static: bool,
    /// Reject roadmap samples that touch an obstacle arm at its last pose (also when the preset
    /// asks).
    pub reject_final_obstacles: bool,
    /// Draw starts, goals and trajectories this way instead of the preset's way.
    pub distribution: Option<ProblemDistribution>,
    /// Obstacle trajectory shape (uniform distribution only).
    pub trajectory: TrajectoryShape,
    /// The time model of the problems' worlds (also what acceptance plans in); `None`: the
    /// library's default.
    pub time_model: Option<TimeModel>,
    /// A clearance the problems' worlds demand (metres); `None`: none.
    pub clearance: Option<f64>,
    /// Draws per problem before generation gives up.
    pub max_attempts: u32,
    /// Tries for each random placement (a start and goal pair, a trajectory, a cuboid).
    pub placement_tries: usize,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            samples: 1000,
            connection: Connection::default(),
            reject_static: false,
            reject_final_obstacles: false,
            distribution: None,
            trajectory: TrajectoryShape::Straight,
            time_model: None,
            clearance: None,
            max_attempts: 1000,
            placement_tries: 1000,
        }
    }
}

/// What the acceptance test says of a drawn problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Keep it, recording SIPP's arrival time if known.
    Keep {
        /// SIPP's optimal arrival time.
        sipp_arrival: Option<usize>,
    },
    /// Draw again.
    Reject,
}

/// The seed of problem `index` of a set generated from `set_seed`.
pub fn problem_seed(set_seed: u64, index: usize) -> u64 {
    splitmix64(set_seed ^ splitmix64(index as u64 ^ 0x9e37_79b9_7f4a_7c15))
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Draws problems for one environment.
#[derive(Debug)]
pub struct ProblemGenerator {
    env: Environment,
    config: GeneratorConfig,
    library: Arc<ArmLibrary>,
    ego_box: JointBox,
    obstacle_boxes: Vec<JointBox>,
    distribution: ProblemDistribution,
    /// The IK link of every arm, ego first (workspace-ik only).
    ik_links: Vec<usize>,
}

impl ProblemGenerator {
    /// A generator for `env`, loading arms through `library`.
    ///
    /// # Examples
    ///
    /// ```
    /// use std::sync::Arc;
    /// use dynaplan_scenario::{ArmLibrary, Environment, GeneratorConfig, ProblemGenerator};
    ///
    /// let library = Arc::new(ArmLibrary::new());
    /// let env = Environment::load("kuka7", &library)?;
    /// let config = GeneratorConfig { samples: 0, ..GeneratorConfig::default() };
    /// let generator = ProblemGenerator::new(env.clone(), config, library.clone())?;
    /// assert_eq!(generator.env().dof(), 7);
    /// // a roadmap past the size limit is refused up front, not at the first draw
    /// let huge = GeneratorConfig { samples: 10_000_000, ..GeneratorConfig::default() };
    /// assert!(ProblemGenerator::new(env, huge, library).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        env: Environment,
        config: GeneratorConfig,
        library: Arc<ArmLibrary>,
    ) -> Result<Self> {
        if let TrajectoryShape::Waypoints { segments: 0 } = config.trajectory {
            return Err(ProblemSetError::Generation(
                "a waypoint trajectory needs at least one segment".into(),
            ));
        }
        if let TrajectoryShape::Waypoints { segments } = config.trajectory
            && segments > MAX_STEPS
        {
            return Err(ProblemSetError::Generation(format!(
                "{segments} waypoint segments is more than the limit of {MAX_STEPS}"
            )));
        }
        if config.samples > MAX_VERTICES - 2 {
            return Err(ProblemSetError::Generation(format!(
                "{} samples is more than the limit of {} (with the start and the goal)",
                config.samples,
                MAX_VERTICES - 2
            )));
        }
        config
            .connection
            .validate()
            .map_err(ProblemSetError::Generation)?;
        let distribution = config
            .distribution
            .clone()
            .unwrap_or_else(|| env.preset().problems.clone());
        let ik_links = match &distribution {
            ProblemDistribution::Uniform => Vec::new(),
            ProblemDistribution::WorkspaceIk(params) => {
                if config.trajectory != TrajectoryShape::Straight {
                    return Err(ProblemSetError::Generation(
                        "waypoint trajectories need the uniform generator (the workspace-ik one draws straight sweeps)".into(),
                    ));
                }
                workspace_ik::ik_links(&env, params)?
            }
        };
        let range = env.preset().sample_range;
        let ego_box = JointBox::of_chain(env.ego().chain()).intersect(range);
        let obstacle_boxes = env
            .obstacle_arms()
            .iter()
            .map(|a| JointBox::of_chain(a.chain()).intersect(range))
            .collect();
        Ok(ProblemGenerator {
            env,
            config,
            library,
            ego_box,
            obstacle_boxes,
            distribution,
            ik_links,
        })
    }

    /// How starts, goals and obstacle trajectories are drawn.
    pub fn distribution(&self) -> &ProblemDistribution {
        &self.distribution
    }

    /// The environment.
    pub fn env(&self) -> &Environment {
        &self.env
    }

    /// The settings.
    pub fn config(&self) -> &GeneratorConfig {
        &self.config
    }

    /// The arm library worlds are built with.
    pub fn library(&self) -> &Arc<ArmLibrary> {
        &self.library
    }

    /// Draws the problem for `seed` and `attempt`; `None` when a placement found no room.
    pub fn draw(&self, seed: u64, attempt: u32) -> Result<Option<ProblemSpec>> {
        let mut rng = ChaCha8Rng::seed_from_u64(splitmix64(
            seed.wrapping_add((attempt as u64).wrapping_mul(0xd1b5_4a32_d192_ed03)),
        ));
        let preset = self.env.preset();
        let horizon = preset.horizon;
        let tries = self.config.placement_tries;

        // obstacle arms, start and goal
        let (bases, trajectories, start, goal) = match &self.distribution {
            ProblemDistribution::Uniform => {
                let mut bases = Vec::new();
                let mut trajectories = Vec::new();
                for (i, b) in self.obstacle_boxes.iter().enumerate() {
                    bases.push(crate::env_sampling::obstacle_base(&self.env, i, &mut rng)?);
                    match self.trajectory(b, preset.trajectory_length, horizon, tries, &mut rng) {
                        Some(t) => trajectories.push(t),
                        None => return Ok(None),
                    }
                }
                let dynamic = self.env.world(&bases, &trajectories, &[])?;
                let Some((start, goal)) =
                    self.start_goal(&dynamic, preset.start_goal_distance, tries, &mut rng)?
                else {
                    return Ok(None);
                };
                (bases, trajectories, start, goal)
            }
            ProblemDistribution::WorkspaceIk(params) => {
                let Some(d) = workspace_ik::draw(&self.env, params, &self.ik_links, &mut rng)?
                else {
                    return Ok(None);
                };
                (d.bases, d.trajectories, d.start, d.goal)
            }
        };

        // cuboids
        let count = crate::env_sampling::cuboid_count(&self.env, &mut rng);
        let mut cuboids = Vec::with_capacity(count);
        for _ in 0..count {
            for _ in 0..preset.cuboids.max_tries.max(1) {
                let c = crate::env_sampling::cuboid(&self.env, &mut rng);
                if self.cuboid_is_clear(&c, &start, &goal, &bases, &trajectories)? {
                    cuboids.push(c);
                    break;
                }
            }
        }

        // roadmap
        let reject = self.sample_filter(&bases, &trajectories, &cuboids)?;
        let dof = self.env.dof();
        let mut flat = Vec::with_capacity((self.config.samples + 2) * dof);
        flat.extend_from_slice(&start);
        flat.extend_from_slice(&goal);
        let mut drawn = 0;
        let mut rejected = 0usize;
        while drawn < self.config.samples {
            let q = self.ego_box.sample(&mut rng);
            if let Some(w) = &reject
                && !w.is_free(&q, 0)?
            {
                rejected += 1;
                if rejected > 100 * self.config.samples.max(1) {
                    return Ok(None);
                }
                continue;
            }
            flat.extend_from_slice(&q);
            drawn += 1;
        }
        let edges = connect(dof, &flat, self.config.connection);
        let mut world = self.env.world_spec(&bases, &trajectories, &cuboids)?;
        world.speed = preset.speed;
        if let Some(m) = self.config.time_model {
            world.time_model = m;
        }
        if let Some(c) = self.config.clearance {
            world.clearance = c;
        }
        let mut spec = ProblemSpec {
            env: self.env.name().to_string(),
            seed,
            attempt,
            world,
            roadmap: RoadmapSpec {
                vertices: flat.chunks_exact(dof).map(<[f64]>::to_vec).collect(),
                connection: Some(self.config.connection),
                edges: Some(edges),
                sample_box: Some(
                    self.ego_box
                        .lower
                        .iter()
                        .zip(&self.ego_box.upper)
                        .map(|(lo, hi)| [*lo, *hi])
                        .collect(),
                ),
            },
            start: 0,
            goal: 1,
            start_time: 0,
            sipp_arrival: None,
            goal_test: preset.goal_test,
        };
        spec.make_portable();
        Ok(Some(spec))
    }

    /// Draws attempts of `seed` until one passes `accept`; returns it (edges dropped when the
    /// connection rule rebuilds them) with its instance.
    pub fn generate_one(
        &self,
        seed: u64,
        accept: &(dyn Fn(&Instance) -> Verdict + Sync),
    ) -> Result<(ProblemSpec, Instance)> {
        for attempt in 0..self.config.max_attempts {
            let Some(mut spec) = self.draw(seed, attempt)? else {
                continue;
            };
            let instance = spec.instantiate(&self.library)?;
            if let Verdict::Keep { sipp_arrival } = accept(&instance) {
                spec.sipp_arrival = sipp_arrival;
                if spec.roadmap.connection.is_some() {
                    spec.roadmap.edges = None;
                }
                return Ok((spec, instance));
            }
        }
        Err(ProblemSetError::Generation(format!(
            "no acceptable problem for seed {seed} in {} attempts",
            self.config.max_attempts
        )))
    }

    /// Generates problems `indices` of the set seeded `set_seed` in parallel, in index order;
    /// `progress` is called once per finished problem (from any thread).
    pub fn generate(
        &self,
        set_seed: u64,
        indices: std::ops::Range<usize>,
        accept: &(dyn Fn(&Instance) -> Verdict + Sync),
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<ProblemSpec>> {
        let done = AtomicUsize::new(0);
        indices
            .into_par_iter()
            .map(|i| {
                let r = self
                    .generate_one(problem_seed(set_seed, i), accept)
                    .map(|(s, _)| s);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                r
            })
            .collect()
    }

    /// The world roadmap samples must be free in (at step 0): the ego among the cuboids and the
    /// obstacles held at their last poses, as far as the preset and the config ask; `None` when
    /// nothing is rejected.
    fn sample_filter(
        &self,
        bases: &[nalgebra::Isometry3<f64>],
        trajectories: &[Vec<Vec<f64>>],
        cuboids: &[Cuboid],
    ) -> Result<Option<World>> {
        let asked = self.env.preset().roadmap;
        let with_cuboids = (asked.cuboids || self.config.reject_static) && !cuboids.is_empty();
        let with_obstacles = asked.final_obstacles || self.config.reject_final_obstacles;
        if !with_cuboids && !with_obstacles {
            return Ok(None);
        }
        let mut b = self
            .env
            .builder(self.env.ego().clone(), *self.env.ego_base())
            .horizon(1);
        if with_cuboids {
            for c in cuboids {
                b = b.cuboid(c.clone());
            }
        }
        if with_obstacles {
            for ((arm, base), traj) in self.env.obstacle_arms().iter().zip(bases).zip(trajectories)
            {
                if let Some(last) = traj.last() {
                    b = b.obstacle(ObstacleArm {
                        arm: arm.clone(),
                        base: *base,
                        trajectory: vec![last.clone()],
                    });
                }
            }
        }
        Ok(Some(b.build()?))
    }

    fn trajectory(
        &self,
        limits: &JointBox,
        length: f64,
        horizon: usize,
        tries: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Vec<Vec<f64>>> {
        let segments = match self.config.trajectory {
            TrajectoryShape::Straight => 1,
            TrajectoryShape::Waypoints { segments } => segments,
        };
        'outer: for _ in 0..tries {
            let mut points = vec![limits.sample(rng)];
            for _ in 0..segments {
                let last = points.last().expect("non-empty");
                match limits.sample_at_distance(last, length / segments as f64, tries, rng) {
                    Some(p) => points.push(p),
                    None => continue 'outer,
                }
            }
            return Some(if segments == 1 {
                straight_line(&points[0], &points[1], horizon)
            } else {
                resample_polyline(&points, horizon)
            });
        }
        None
    }

    fn start_goal(
        &self,
        dynamic: &World,
        distance: f64,
        tries: usize,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
        let last = dynamic.horizon() - 1;
        for _ in 0..tries {
            let start = self.ego_box.sample(rng);
            if !dynamic.is_free(&start, 0)? {
                continue;
            }
            let Some(goal) = self
                .ego_box
                .sample_at_distance(&start, distance, tries, rng)
            else {
                continue;
            };
            if dynamic.is_free(&goal, last)? {
                return Ok(Some((start, goal)));
            }
        }
        Ok(None)
    }

    fn cuboid_is_clear(
        &self,
        cuboid: &Cuboid,
        start: &[f64],
        goal: &[f64],
        bases: &[nalgebra::Isometry3<f64>],
        trajectories: &[Vec<Vec<f64>>],
    ) -> Result<bool> {
        let ego = self
            .env
            .builder(self.env.ego().clone(), *self.env.ego_base())
            .horizon(1)
            .cuboid(cuboid.clone())
            .build()?;
        if !ego.is_free(start, 0)? || !ego.is_free(goal, 0)? {
            return Ok(false);
        }
        for ((arm, base), traj) in self.env.obstacle_arms().iter().zip(bases).zip(trajectories) {
            let w = self
                .env
                .builder(arm.clone(), *base)
                .horizon(1)
                .cuboid(cuboid.clone())
                .build()?;
            for q in traj {
                if !w.is_free(q, 0)? {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }
}

/// `n` points at equal arc length along the polyline through `points` (first and last
/// included).
fn resample_polyline(points: &[Vec<f64>], n: usize) -> Vec<Vec<f64>> {
    let seg: Vec<f64> = points
        .windows(2)
        .map(|w| dynaplan_core::cspace::distance(&w[0], &w[1]))
        .collect();
    let total: f64 = seg.iter().sum();
    (0..n)
        .map(|k| {
            let mut s = if n <= 1 {
                0.0
            } else {
                total * k as f64 / (n - 1) as f64
            };
            let mut i = 0;
            while i + 1 < seg.len() && s > seg[i] {
                s -= seg[i];
                i += 1;
            }
            let f = if seg[i] > 0.0 {
                (s / seg[i]).min(1.0)
            } else {
                0.0
            };
            points[i]
                .iter()
                .zip(&points[i + 1])
                .map(|(a, b)| a + f * (b - a))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_resampling_is_even() {
        let pts = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]];
        let r = resample_polyline(&pts, 5);
        assert_eq!(r.len(), 5);
        assert_eq!(r[0], vec![0.0, 0.0]);
        assert_eq!(r[2], vec![1.0, 0.0]);
        assert_eq!(r[4], vec![1.0, 1.0]);
        assert!((r[3][1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn problem_seeds_differ() {
        let s: std::collections::BTreeSet<u64> = (0..1000).map(|i| problem_seed(7, i)).collect();
        assert_eq!(s.len(), 1000);
    }
}
