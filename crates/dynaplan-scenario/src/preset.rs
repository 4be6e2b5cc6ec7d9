//! Environment presets: the paper's six environments (and any a user adds) as TOML data files
//! under `fixtures/envs/`, and the loaded [`Environment`] that builds worlds.
//!
//! A preset says which URDFs the ego and the obstacle arms are, which joints are frozen, how
//! obstacle bases and cuboids are drawn, the speed, the horizon and the lengths of obstacle
//! trajectories and start–goal pairs. Drawing from it (obstacle bases, cuboids, problems) is the
//! roadmap crate's business (`dynaplan_roadmap::env_sampling`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use crate::fixtures::fixtures_dir;
use crate::pose::{PoseSpec, de_scalar, de_scalar_array};
use crate::scene::{ArmLibrary, ArmSpec, ObstacleSpec, TrajectorySpec, WorldSpec, read_data_file};
use dynaplan_robot::Arm;
use dynaplan_robot::world::{Cuboid, ObstacleArm, World, WorldBuilder};
use dynaplan_robot::{Result, RobotError};

/// How an obstacle arm's base pose is drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BaseDistribution {
    /// Always the same pose.
    Fixed {
        /// The pose.
        pose: PoseSpec,
    },
    /// Polar placement: `r ~ U[radius]`, `a ~ U[angle]`, `x₀ ~ U[x_offset]`; the base is at
    /// `(x₀ + r cos a, r sin a, z)` with yaw `yaw_offset + a`, redrawn until `y > min_y`.
    Polar {
        /// Range of the radius.
        #[serde(deserialize_with = "de_scalar_array")]
        radius: [f64; 2],
        /// Range of the angle (radians).
        #[serde(deserialize_with = "de_scalar_array")]
        angle: [f64; 2],
        /// Range of an extra offset along x.
        #[serde(default, deserialize_with = "de_scalar_array")]
        x_offset: [f64; 2],
        /// Height of the base.
        #[serde(default, deserialize_with = "de_scalar")]
        z: f64,
        /// Redraw until the base's y exceeds this.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min_y: Option<f64>,
        /// Yaw added to the drawn angle.
        #[serde(default, deserialize_with = "de_scalar")]
        yaw_offset: f64,
    },
}

/// How static cuboids are drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CuboidDistribution {
    /// Inclusive range of the number of cuboids.
    pub count: [usize; 2],
    /// Range of each half extent.
    #[serde(deserialize_with = "de_scalar_array")]
    pub half_extent: [f64; 2],
    /// Range of each centre coordinate.
    #[serde(deserialize_with = "de_scalar_array")]
    pub center: [f64; 2],
    /// Draws per cuboid before giving up on placing it.
    #[serde(default = "default_cuboid_tries")]
    pub max_tries: usize,
}

fn default_cuboid_tries() -> usize {
    100
}

impl Default for CuboidDistribution {
    fn default() -> Self {
        Self {
            count: [0, 0],
            half_extent: [0.1, 0.2],
            center: [-0.5, 0.6],
            max_tries: default_cuboid_tries(),
        }
    }
}

/// How a preset's start, goal and obstacle trajectories are drawn (the roadmap crate's
/// generator reads this).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ProblemDistribution {
    /// Uniform in joint space: obstacle trajectories between random configurations, a start free
    /// at `t = 0`, a goal the preset's distance away free at `t = T − 1` (the reference's planar
    /// generator).
    #[default]
    Uniform,
    /// The reference's iiwa generator: the arms are coupled in the workspace by inverse
    /// kinematics so that they meet (see [`WorkspaceIk`]).
    WorkspaceIk(WorkspaceIk),
}

impl ProblemDistribution {
    /// The name used on the command line (`uniform`, `workspace-ik`).
    pub fn name(&self) -> &'static str {
        match self {
            ProblemDistribution::Uniform => "uniform",
            ProblemDistribution::WorkspaceIk(_) => "workspace-ik",
        }
    }
}

/// Parameters of the reference's iiwa generator (`generate_testcase_kuka.py`); every default is
/// the reference's.
///
/// With `(bx, by)` obstacle arm 0's base position: the obstacle's *source* target is
/// `x = U[0,1)·bx/4 + bx/2`, `y = (bx/by)(x − bx/2) + by/2`, `z` one of `source_z`; every obstacle
/// arm's source configuration puts `link` there by inverse kinematics. The ego starts by IK at
/// that point plus `U(−start_offset, start_offset)³`, free of the obstacles at their sources.
/// Obstacle `i` sweeps vertically: from its link's position `e` at the source towards
/// `(e_x, e_y, ±sweep_z)` (up when `e_z < obstacle_switch_z`; the second and later obstacles
/// the other way), the IK solution plus per-joint noise gives the direction, and the trajectory
/// is the preset's `trajectory_length` along it. The ego's goal likewise: towards
/// `(e_x, e_y, ±sweep_z)` (up when `e_z < ego_switch_z`) plus an offset of
/// `U(−goal_offset, goal_offset)³` added at every try, `start_goal_distance` along the
/// direction to the IK solution, free of the obstacles' last poses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorkspaceIk {
    /// The link whose origin inverse kinematics places (the reference: the iiwa's last link).
    pub link: String,
    /// Heights the obstacle's source target is drawn from (uniformly).
    pub source_z: Vec<f64>,
    /// Half-width of the cube around the source the ego's start target is drawn in.
    pub start_offset: f64,
    /// Tries for the ego's start.
    pub start_tries: usize,
    /// An obstacle sweeps up when its link starts below this height, else down.
    pub obstacle_switch_z: f64,
    /// The ego's goal lies up when its link starts below this height, else down.
    pub ego_switch_z: f64,
    /// Height of the vertical sweep targets (`±sweep_z`).
    pub sweep_z: f64,
    /// Half-width of the offset added to the ego's goal target at every try.
    pub goal_offset: f64,
    /// Tries for the ego's goal.
    pub goal_tries: usize,
    /// Per-joint noise `U(−n, n)` on the first obstacle's IK direction (later ones: `U(0, n)`).
    pub direction_noise: f64,
    /// The inverse kinematics it runs.
    pub ik: GeneratorIk,
}

/// The inverse kinematics of the workspace-ik generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GeneratorIk {
    /// pybullet's `calculateInverseKinematics` as the reference calls it
    /// ([`dynaplan_robot::IkMethod::pybullet`]): 20 fixed-damping steps, no joint limits, not always
    /// converged; trajectories and goals may leave the limits.
    #[default]
    Pybullet,
    /// Converged solutions inside the joint limits ([`dynaplan_robot::IkMethod::LevenbergMarquardt`]);
    /// a trajectory or goal that would leave the limits fails the draw.
    WithinLimits,
}

impl Default for WorkspaceIk {
    fn default() -> Self {
        WorkspaceIk {
            link: "lbr_iiwa_link_7".into(),
            source_z: vec![1.0, -1.0, 0.5, -0.5],
            start_offset: 0.1,
            start_tries: 100,
            obstacle_switch_z: 0.3,
            ego_switch_z: 0.4,
            sweep_z: 1.0,
            goal_offset: 0.2,
            goal_tries: 100,
            direction_noise: 0.01,
            ik: GeneratorIk::Pybullet,
        }
    }
}

/// Which roadmap samples a preset rejects (the reference rejects them on every environment but
/// 2Arms).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct RoadmapRejection {
    /// Reject samples where the ego touches a static cuboid.
    pub cuboids: bool,
    /// Reject samples where the ego touches an obstacle arm at its last pose.
    pub final_obstacles: bool,
}

/// The ego arm of a preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PresetEgo {
    /// Which arm.
    pub arm: ArmSpec,
    /// Its base pose.
    #[serde(default)]
    pub base: PoseSpec,
}

/// An obstacle arm of a preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PresetObstacle {
    /// Which arm.
    pub arm: ArmSpec,
    /// How its base is drawn.
    pub base: BaseDistribution,
}

/// An environment preset as written in `fixtures/envs/NAME.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvPreset {
    /// Short name (`2arms`, `kuka7`, ...).
    pub name: String,
    /// One line for humans.
    #[serde(default)]
    pub description: String,
    /// Horizon `T` in steps; obstacle trajectories have `T` poses.
    pub horizon: usize,
    /// Ego and obstacle speed per step (configuration-space distance).
    #[serde(deserialize_with = "de_scalar")]
    pub speed: f64,
    /// Joint-space length of an obstacle trajectory.
    #[serde(deserialize_with = "de_scalar")]
    pub trajectory_length: f64,
    /// Joint-space distance between start and goal.
    #[serde(deserialize_with = "de_scalar")]
    pub start_goal_distance: f64,
    /// The ego arm.
    pub ego: PresetEgo,
    /// The obstacle arms.
    #[serde(default)]
    pub obstacles: Vec<PresetObstacle>,
    /// The static cuboids.
    #[serde(default)]
    pub cuboids: CuboidDistribution,
    /// A joint range `[lo, hi]` that ego configurations (roadmap samples, start, goal) and
    /// obstacle trajectories are drawn in, intersected with each joint's limits (the reference
    /// draws the iiwa's joints in `[0, π]`). Default: the joint limits.
    #[serde(
        default,
        deserialize_with = "de_opt_range",
        skip_serializing_if = "Option::is_none"
    )]
    pub sample_range: Option<[f64; 2]>,
    /// How starts, goals and obstacle trajectories are drawn (default: uniform in joint space).
    #[serde(default)]
    pub problems: ProblemDistribution,
    /// Which roadmap samples are rejected (default: none).
    #[serde(default)]
    pub roadmap: RoadmapRejection,
    /// How its worlds decide contact, in generation and in every problem (default: contact
    /// only, every pair tested).
    #[serde(default, skip_serializing_if = "is_default_rule")]
    pub collision: dynaplan_robot::collision_rule::CollisionRule,
    /// The environment whose trained models serve this preset, when it is a variant of one
    /// (`kuka7-capsules` is served by `kuka7`'s); default: its own name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub models: Option<String>,
    /// When its problems' goals count as reached (default: held until the obstacles rest; the
    /// paper's six presets: `arrival`, the paper's test).
    #[serde(default, skip_serializing_if = "is_default_goal_test")]
    pub goal_test: dynaplan_robot::GoalTest,
}

fn is_default_goal_test(test: &dynaplan_robot::GoalTest) -> bool {
    *test == dynaplan_robot::GoalTest::default()
}

fn is_default_rule(rule: &dynaplan_robot::collision_rule::CollisionRule) -> bool {
    *rule == dynaplan_robot::collision_rule::CollisionRule::default()
}

#[derive(Deserialize)]
struct ScalarRange(#[serde(deserialize_with = "crate::pose::de_scalar_array")] [f64; 2]);

fn de_opt_range<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<[f64; 2]>, D::Error> {
    Ok(Option::<ScalarRange>::deserialize(d)?.map(|r| r.0))
}

impl EnvPreset {
    /// Reads a preset file; relative URDF paths are taken relative to it.
    pub fn load(path: &Path) -> Result<EnvPreset> {
        let mut p: EnvPreset = read_data_file(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        p.ego.arm.rebase(dir);
        for o in &mut p.obstacles {
            o.arm.rebase(dir);
        }
        p.validate(&path.display().to_string())?;
        Ok(p)
    }

    /// Rewrites every arm's paths with `f` (see [`ArmSpec::map_paths`]).
    pub fn map_paths(&mut self, f: &dyn Fn(&Path) -> PathBuf) {
        self.ego.arm.map_paths(f);
        for o in &mut self.obstacles {
            o.arm.map_paths(f);
        }
    }

    fn validate(&self, ctx: &str) -> Result<()> {
        let err = |r: String| Err(RobotError::spec(ctx.to_string(), r));
        self.collision.validate(ctx)?;
        if self.horizon == 0 {
            return err("horizon must be at least 1".into());
        }
        for (what, v) in [
            ("speed", self.speed),
            ("trajectory_length", self.trajectory_length),
            ("start_goal_distance", self.start_goal_distance),
        ] {
            if !(v.is_finite() && v >= 0.0) || (what == "speed" && v == 0.0) {
                return err(format!("{what} {v} must be a positive number"));
            }
        }
        if let Some([lo, hi]) = self.sample_range
            && !(lo.is_finite() && hi.is_finite() && lo <= hi)
        {
            return err(format!(
                "sample_range [{lo}, {hi}] must be finite and written [low, high]"
            ));
        }
        if let ProblemDistribution::WorkspaceIk(w) = &self.problems {
            if w.source_z.is_empty() {
                return err("problems.source_z needs at least one height".into());
            }
            let values = [
                w.start_offset,
                w.obstacle_switch_z,
                w.ego_switch_z,
                w.sweep_z,
                w.goal_offset,
                w.direction_noise,
            ];
            if w.source_z.iter().chain(&values).any(|v| !v.is_finite())
                || w.start_offset < 0.0
                || w.goal_offset < 0.0
                || w.direction_noise < 0.0
            {
                return err("problems: heights must be finite and offsets non-negative".into());
            }
            if w.start_tries == 0 || w.goal_tries == 0 {
                return err("problems: start_tries and goal_tries must be at least 1".into());
            }
            if self.obstacles.is_empty() {
                return err("the workspace-ik generator needs an obstacle arm".into());
            }
        }
        let c = &self.cuboids;
        if c.count[0] > c.count[1]
            || c.half_extent[0] > c.half_extent[1]
            || c.center[0] > c.center[1]
        {
            return err("cuboid ranges must be written [low, high]".into());
        }
        if c.half_extent[0] <= 0.0 && c.count[1] > 0 {
            return err("cuboid half extents must be positive".into());
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if let BaseDistribution::Polar {
                radius,
                angle,
                x_offset,
                ..
            } = &o.base
                && (radius[0] > radius[1] || angle[0] > angle[1] || x_offset[0] > x_offset[1])
            {
                return err(format!(
                    "obstacle {i}: base ranges must be written [low, high]"
                ));
            }
        }
        Ok(())
    }
}

/// The names of the presets shipped in `fixtures/envs/`, sorted.
pub fn known_environments() -> Vec<String> {
    presets_in(&fixtures_dir().join("envs"))
}

/// The shipped variants of the paper's presets (`fixtures/envs/variants/`: the iiwa
/// environments on fitted capsules, `kuka7-capsules`, …), sorted.
pub fn known_variants() -> Vec<String> {
    presets_in(&fixtures_dir().join("envs").join("variants"))
}

/// The stems of the `.toml` files in `dir`, sorted (none if it cannot be read).
fn presets_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(str::to_string))?
        })
        .collect();
    names.sort();
    names
}

/// The preset file for `name_or_path`: an existing file path, or a shipped preset or variant
/// name.
pub fn preset_path(name_or_path: &str) -> Result<PathBuf> {
    let as_path = Path::new(name_or_path);
    if as_path.is_file() {
        return Ok(as_path.to_path_buf());
    }
    let envs = fixtures_dir().join("envs");
    for dir in [envs.clone(), envs.join("variants")] {
        let shipped = dir.join(format!("{name_or_path}.toml"));
        if shipped.is_file() {
            return Ok(shipped);
        }
    }
    Err(RobotError::UnknownEnvironment {
        name: name_or_path.to_string(),
        known: known_environments()
            .into_iter()
            .chain(known_variants())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// The environment whose trained models serve problems of environment `name`: the preset's
/// [`EnvPreset::models`] when `name` is a shipped preset or variant that names one, else
/// `name` itself.
pub fn model_environment(name: &str) -> String {
    preset_path(name)
        .ok()
        .filter(|p| p.starts_with(fixtures_dir()))
        .and_then(|p| EnvPreset::load(&p).ok())
        .and_then(|p| p.models)
        .unwrap_or_else(|| name.to_string())
}

/// A preset with its arms loaded.
#[derive(Debug, Clone)]
pub struct Environment {
    preset: EnvPreset,
    ego: Arc<Arm>,
    ego_base: Isometry3<f64>,
    obstacle_arms: Vec<Arc<Arm>>,
}

impl Environment {
    /// Loads a shipped preset by name (or a preset file by path) and its arms.
    pub fn load(name_or_path: &str, library: &ArmLibrary) -> Result<Environment> {
        let preset = EnvPreset::load(&preset_path(name_or_path)?)?;
        Self::from_preset(preset, library)
    }

    /// Loads the arms of a preset.
    pub fn from_preset(preset: EnvPreset, library: &ArmLibrary) -> Result<Environment> {
        let ego = library.get(&preset.ego.arm)?;
        let ego_base = preset.ego.base.to_isometry()?;
        let obstacle_arms = preset
            .obstacles
            .iter()
            .map(|o| library.get(&o.arm))
            .collect::<Result<Vec<_>>>()?;
        let rule = &preset.collision;
        rule.check_arm(&ego, &format!("preset `{}`, ego", preset.name))?;
        for (i, arm) in obstacle_arms.iter().enumerate() {
            rule.check_arm(arm, &format!("preset `{}`, obstacle {i}", preset.name))?;
        }
        Ok(Environment {
            preset,
            ego,
            ego_base,
            obstacle_arms,
        })
    }

    /// The preset.
    pub fn preset(&self) -> &EnvPreset {
        &self.preset
    }

    /// The preset's name.
    pub fn name(&self) -> &str {
        &self.preset.name
    }

    /// The ego arm.
    pub fn ego(&self) -> &Arc<Arm> {
        &self.ego
    }

    /// The ego's base pose.
    pub fn ego_base(&self) -> &Isometry3<f64> {
        &self.ego_base
    }

    /// The obstacle arms, in preset order.
    pub fn obstacle_arms(&self) -> &[Arc<Arm>] {
        &self.obstacle_arms
    }

    /// The ego's degrees of freedom.
    pub fn dof(&self) -> usize {
        self.ego.dof()
    }

    /// Size of one obstacle token (3 per non-root link of every obstacle arm).
    pub fn token_size(&self) -> usize {
        self.obstacle_arms.iter().map(|a| a.token_size()).sum()
    }

    /// One base and one trajectory per obstacle arm of the preset, or an error saying how many.
    fn check_obstacles(
        &self,
        obstacle_bases: &[Isometry3<f64>],
        trajectories: &[Vec<Vec<f64>>],
    ) -> Result<()> {
        let n = self.obstacle_arms.len();
        if obstacle_bases.len() != n || trajectories.len() != n {
            return Err(RobotError::spec(
                self.name(),
                format!(
                    "{n} obstacle arms, but {} bases and {} trajectories given",
                    obstacle_bases.len(),
                    trajectories.len()
                ),
            ));
        }
        Ok(())
    }

    /// The plain-data world for given obstacle bases, trajectories and cuboids.
    pub fn world_spec(
        &self,
        obstacle_bases: &[Isometry3<f64>],
        trajectories: &[Vec<Vec<f64>>],
        cuboids: &[Cuboid],
    ) -> Result<WorldSpec> {
        self.check_obstacles(obstacle_bases, trajectories)?;
        Ok(WorldSpec {
            ego: self.preset.ego.arm.clone(),
            ego_base: self.preset.ego.base,
            obstacles: self
                .preset
                .obstacles
                .iter()
                .zip(obstacle_bases)
                .zip(trajectories)
                .map(|((o, base), traj)| ObstacleSpec {
                    arm: o.arm.clone(),
                    base: PoseSpec::from_isometry(base),
                    trajectory: TrajectorySpec::Poses(traj.clone()),
                    clearance: 0.0,
                })
                .collect(),
            cuboids: cuboids.to_vec(),
            shapes: Vec::new(),
            horizon: self.preset.horizon,
            speed: self.preset.speed,
            self_collision: Some(false),
            allowed_collisions: None,
            time_model: Default::default(),
            clearance: 0.0,
            contact_distance: self.preset.collision.contact_distance,
            ignore_static_pairs: self.preset.collision.ignore_static_pairs,
            allowed_contacts: Vec::new(),
        })
    }

    /// A world builder around `arm` at `base` (the ego, or an obstacle arm placed as one),
    /// deciding contact by the preset's rule ([`EnvPreset::collision`]), with the preset's
    /// horizon and speed.
    pub fn builder(&self, arm: Arc<Arm>, base: Isometry3<f64>) -> WorldBuilder {
        let b = WorldBuilder::new(arm)
            .ego_base(base)
            .horizon(self.preset.horizon)
            .speed(self.preset.speed);
        self.preset.collision.apply(b, 0.0)
    }

    /// Builds the world for given obstacle bases, trajectories and cuboids.
    pub fn world(
        &self,
        obstacle_bases: &[Isometry3<f64>],
        trajectories: &[Vec<Vec<f64>>],
        cuboids: &[Cuboid],
    ) -> Result<World> {
        self.check_obstacles(obstacle_bases, trajectories)?;
        let mut b = self.builder(Arc::clone(&self.ego), self.ego_base);
        for ((arm, base), traj) in self
            .obstacle_arms
            .iter()
            .zip(obstacle_bases)
            .zip(trajectories)
        {
            b = b.obstacle(ObstacleArm {
                arm: Arc::clone(arm),
                base: *base,
                trajectory: traj.clone(),
            });
        }
        for c in cuboids {
            b = b.cuboid(c.clone());
        }
        b.build()
    }
}
