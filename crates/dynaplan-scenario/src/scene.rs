//! Plain-data descriptions of arms and worlds (TOML or JSON), and a library that loads each
//! distinct arm once.
//!
//! A [`WorldSpec`] names robots by URDF path (relative paths are relative to the file holding
//! the spec), with frozen joints, base poses, obstacle joint trajectories, cuboids, the speed and
//! the horizon: everything needed to rebuild a [`World`] exactly.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

use crate::pose::{PoseSpec, de_scalar};
use crate::scene_plan::ScenePlan;
use crate::shape_spec::{AllowedCollisionsSpec, ShapeSpec};
use dynaplan_robot::Arm;
pub use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::geometry::MeshMode;
use dynaplan_robot::urdf::{PackageMap, UrdfOptions, load_arm};
use dynaplan_robot::world::{Cuboid, ObstacleArm, ObstacleId, TimeModel, World, WorldBuilder};
use dynaplan_robot::{Result, RobotError};

/// Which URDF, and how to make an arm of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Path of the URDF file.
    pub urdf: PathBuf,
    /// Joints held at constant values.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub frozen: BTreeMap<String, f64>,
    /// Directories of `package://` packages.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub packages: BTreeMap<String, PathBuf>,
    /// The robot's first link (default: the URDF's root).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root_link: Option<String>,
    /// Keep only the chain from the root to this link (default: the whole tree).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
    /// The planning joints, when not every movable joint (see
    /// [`UrdfOptions::planning_joints`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planning_joints: Option<Vec<String>>,
    /// How meshes become collision shapes.
    #[serde(default, skip_serializing_if = "is_default_mesh_mode")]
    pub mesh_mode: MeshMode,
    /// Revolute joints range over `[−2π, 2π]` instead of the URDF's limits (see
    /// [`UrdfOptions::ignore_limits`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub ignore_limits: bool,
}

fn is_default_mesh_mode(m: &MeshMode) -> bool {
    *m == MeshMode::default()
}

impl ArmSpec {
    /// A spec for `urdf` with nothing frozen.
    pub fn new(urdf: impl Into<PathBuf>) -> Self {
        Self {
            urdf: urdf.into(),
            frozen: BTreeMap::new(),
            packages: BTreeMap::new(),
            root_link: None,
            tip_link: None,
            planning_joints: None,
            mesh_mode: MeshMode::default(),
            ignore_limits: false,
        }
    }

    /// The loader options this spec stands for.
    pub fn options(&self) -> UrdfOptions {
        let mut packages = PackageMap::new();
        for (k, v) in &self.packages {
            packages.insert(k.clone(), v.clone());
        }
        UrdfOptions {
            packages,
            mesh_mode: self.mesh_mode,
            root_link: self.root_link.clone(),
            tip_link: self.tip_link.clone(),
            planning_joints: self.planning_joints.clone(),
            frozen: self.frozen.clone(),
            ignore_limits: self.ignore_limits,
        }
    }

    /// Rewrites every path (the URDF and the package directories) with `f`.
    pub fn map_paths(&mut self, f: &dyn Fn(&Path) -> PathBuf) {
        self.urdf = f(&self.urdf);
        for p in self.packages.values_mut() {
            *p = f(p);
        }
    }

    /// Makes relative paths relative to `dir`.
    pub fn rebase(&mut self, dir: &Path) {
        if self.urdf.is_relative() {
            self.urdf = dir.join(&self.urdf);
        }
        for p in self.packages.values_mut() {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
    }
}

/// Loads each distinct [`ArmSpec`] once and shares the arm (thread-safe).
#[derive(Debug, Default)]
pub struct ArmLibrary {
    arms: Mutex<HashMap<String, Arc<Arm>>>,
}

impl ArmLibrary {
    /// An empty library.
    pub fn new() -> Self {
        Self::default()
    }

    /// The arm for `spec`, loading it on first use.
    pub fn get(&self, spec: &ArmSpec) -> Result<Arc<Arm>> {
        let mut key_spec = spec.clone();
        if let Ok(p) = key_spec.urdf.canonicalize() {
            key_spec.urdf = p;
        }
        let key = serde_json::to_string(&key_spec).expect("arm specs serialise");
        if let Some(arm) = self.lock().get(&key) {
            return Ok(Arc::clone(arm));
        }
        let arm = Arc::new(load_arm(&spec.urdf, &spec.options())?);
        Ok(Arc::clone(self.lock().entry(key).or_insert(arm)))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, Arc<Arm>>> {
        // a panic elsewhere cannot leave the map half-written: recover it
        self.arms.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// An obstacle arm's trajectory: explicit poses, or a straight joint-space line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
#[non_exhaustive]
pub enum TrajectorySpec {
    /// One configuration per time step.
    Poses(Vec<Vec<f64>>),
    /// `steps` poses evenly spaced from `from` to `to` (both included).
    Line {
        /// First pose (time 0).
        from: Vec<f64>,
        /// Last pose (time `steps − 1`).
        to: Vec<f64>,
        /// Number of poses.
        steps: usize,
    },
}

impl TrajectorySpec {
    /// The poses, one per time step.
    pub fn poses(&self) -> Result<Vec<Vec<f64>>> {
        match self {
            TrajectorySpec::Poses(p) => Ok(p.clone()),
            TrajectorySpec::Line { from, to, steps } => {
                if from.len() != to.len() {
                    return Err(RobotError::spec(
                        "trajectory",
                        format!("`from` has {} values, `to` {}", from.len(), to.len()),
                    ));
                }
                if *steps > dynaplan_robot::limits::MAX_STEPS {
                    return Err(RobotError::spec(
                        "trajectory",
                        format!(
                            "{steps} steps is more than the limit of {}",
                            dynaplan_robot::limits::MAX_STEPS
                        ),
                    ));
                }
                Ok(straight_line(from, to, *steps))
            }
        }
    }
}

/// One obstacle arm of a [`WorldSpec`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// The arm.
    pub arm: ArmSpec,
    /// Its base pose.
    #[serde(default)]
    pub base: PoseSpec,
    /// Its joint trajectory.
    pub trajectory: TrajectorySpec,
    /// A distance (metres) the ego must keep from this arm on top of the world's clearance.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub clearance: f64,
}

/// A contact the world allows: an ego link against a static obstacle (a shape by its name, or
/// `cuboid N`), never tested — the robot's base on its table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedContactSpec {
    /// The ego's link.
    pub link: String,
    /// The static obstacle: a shape's `name`, or `cuboid N` (N counted from 0).
    pub obstacle: String,
}

/// A concrete world as plain data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// The ego arm.
    pub ego: ArmSpec,
    /// The ego's base pose.
    #[serde(default)]
    pub ego_base: PoseSpec,
    /// Moving obstacle arms.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Static cuboids.
    #[serde(default)]
    pub cuboids: Vec<Cuboid>,
    /// Rigid obstacles of any shape, static or on pose keyframes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shapes: Vec<ShapeSpec>,
    /// Planning horizon `T` in steps.
    pub horizon: usize,
    /// Ego speed, configuration-space distance per step (a number or `"1/19"`).
    #[serde(deserialize_with = "de_scalar")]
    pub speed: f64,
    /// Whether ego self-collision is checked (with adjacent links and links touching at the
    /// default configuration allowed, unless `allowed_collisions` says otherwise). Default: on
    /// with the robot's own allow list when an SRDF lies beside its URDF (`panda.srdf` beside
    /// `panda.urdf`), off otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub self_collision: Option<bool>,
    /// The self-collision allow list; giving one turns self-collision on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allowed_collisions: Option<AllowedCollisionsSpec>,
    /// How the time between steps is treated (default: [`TimeModel::default`]).
    #[serde(default)]
    pub time_model: TimeModel,
    /// Distance (metres) the ego must keep from every obstacle (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub clearance: f64,
    /// Distance (metres) under which two shapes count as touching, part of the collision rule
    /// the world was drawn under (default 0; the paper's iiwa presets: pybullet's, see
    /// [`dynaplan_robot::CollisionRule`]). It adds to `clearance`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub contact_distance: f64,
    /// Whether pairs of shapes that never move go untested
    /// ([`WorldBuilder::ignore_static_pairs`]; default false).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub ignore_static_pairs: bool,
    /// Ego links allowed to touch named static obstacles ([`WorldBuilder::allow_contact`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub allowed_contacts: Vec<AllowedContactSpec>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl WorldSpec {
    /// Makes every relative path relative to `dir`.
    pub fn rebase(&mut self, dir: &Path) {
        self.ego.rebase(dir);
        for o in &mut self.obstacles {
            o.arm.rebase(dir);
        }
        for s in &mut self.shapes {
            s.rebase(dir);
        }
        if let Some(a) = &mut self.allowed_collisions {
            a.rebase(dir);
        }
    }

    /// Rewrites every arm's paths with `f` (see [`ArmSpec::map_paths`]).
    pub fn map_paths(&mut self, f: &dyn Fn(&Path) -> PathBuf) {
        self.ego.map_paths(f);
        for o in &mut self.obstacles {
            o.arm.map_paths(f);
        }
        for s in &mut self.shapes {
            if let crate::shape_spec::GeometrySpec::Mesh { file, .. } = &mut s.geometry {
                *file = f(file);
            }
        }
        if let Some(p) = self
            .allowed_collisions
            .as_mut()
            .and_then(|a| a.srdf.as_mut())
        {
            *p = f(p);
        }
    }

    /// The obstacle a rule names: a shape by its `name`, or `cuboid N`.
    fn obstacle_named(&self, name: &str) -> Result<ObstacleId> {
        if let Some(i) = self.shapes.iter().position(|s| s.name == name) {
            return Ok(ObstacleId::Shape(i));
        }
        if let Some(i) = name
            .strip_prefix("cuboid ")
            .and_then(|n| n.trim().parse::<usize>().ok())
            .filter(|&i| i < self.cuboids.len())
        {
            return Ok(ObstacleId::Cuboid(i));
        }
        let known: Vec<String> = self
            .shapes
            .iter()
            .map(|s| format!("`{}`", s.name))
            .chain((0..self.cuboids.len()).map(|i| format!("`cuboid {i}`")))
            .collect();
        Err(RobotError::spec(
            "allowed_contacts",
            format!(
                "no obstacle is called `{name}` (known: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ),
        ))
    }

    /// Builds the world, loading arms through `library`.
    pub fn build(&self, library: &ArmLibrary) -> Result<World> {
        if !(self.contact_distance.is_finite() && self.contact_distance >= 0.0) {
            return Err(RobotError::spec(
                "world",
                format!(
                    "contact_distance {} must be a non-negative number of metres",
                    self.contact_distance
                ),
            ));
        }
        let ego = library.get(&self.ego)?;
        let mut b = WorldBuilder::new(ego.clone())
            .ego_base(self.ego_base.to_isometry()?)
            .horizon(self.horizon)
            .speed(self.speed)
            .time_model(self.time_model)
            .clearance(self.clearance + self.contact_distance)
            .ignore_static_pairs(self.ignore_static_pairs);
        let beside = self.ego.urdf.with_extension("srdf");
        b = match (&self.allowed_collisions, self.self_collision) {
            (Some(allowed), _) => b.allowed_collisions(allowed.build(&ego)?),
            (None, Some(on)) => b.self_collision(on),
            (None, None) if beside.is_file() => {
                b.allowed_collisions(dynaplan_robot::AllowedCollisions::load_srdf(&beside)?)
            }
            (None, None) => b,
        };
        for (i, s) in self.shapes.iter().enumerate() {
            b = b.shape(s.build()?);
            if s.clearance != 0.0 {
                b = b.obstacle_clearance(ObstacleId::Shape(i), s.clearance);
            }
        }
        for c in &self.allowed_contacts {
            b = b.allow_contact(c.link.clone(), self.obstacle_named(&c.obstacle)?);
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let ctx = |e: RobotError| RobotError::spec(format!("obstacle {i}"), e.to_string());
            b = b.obstacle(ObstacleArm {
                arm: library.get(&o.arm)?,
                base: o.base.to_isometry().map_err(ctx)?,
                trajectory: o.trajectory.poses().map_err(ctx)?,
            });
            if o.clearance != 0.0 {
                b = b.obstacle_clearance(ObstacleId::Arm(i), o.clearance);
            }
        }
        for c in &self.cuboids {
            b = b.cuboid(c.clone());
        }
        b.build()
    }
}

/// Reads a TOML (`.toml`) or JSON (anything else) file into `T`, naming the file in errors.
pub fn read_data_file<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = dynaplan_robot::limits::read_text(path, dynaplan_robot::limits::MAX_TEXT_BYTES)
        .map_err(|e| RobotError::io(path, e))?;
    let ctx = path.display().to_string();
    if path.extension().is_some_and(|e| e == "toml") {
        toml::from_str(&text).map_err(|e| RobotError::spec(ctx, e.message().to_string()))
    } else {
        serde_json::from_str(&text).map_err(|e| RobotError::spec(ctx, e.to_string()))
    }
}

/// A scene file: a world plus the checks to run on it (`dynaplan scene check` runs them).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// A line saying what the scene shows.
    #[serde(default)]
    pub description: String,
    /// The world.
    pub world: WorldSpec,
    /// Checks to run.
    #[serde(default, rename = "check")]
    pub checks: Vec<SceneCheck>,
    /// What to plan (`dynaplan plan --scene`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<ScenePlan>,
}

/// One check of a scene file: a configuration over time, or a motion.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneCheck {
    /// A name for the report.
    pub name: String,
    /// The ego configuration (the start, for a motion).
    pub q: Vec<f64>,
    /// For a motion: where the ego moves to, starting at `start_time`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<Vec<f64>>,
    /// For a motion: the step it starts at.
    #[serde(default)]
    pub start_time: usize,
}

impl SceneFile {
    /// Loads a scene file (TOML or JSON), resolving paths relative to it.
    pub fn load(path: &Path) -> Result<SceneFile> {
        let mut scene: SceneFile = read_data_file(path)?;
        scene.world.rebase(path.parent().unwrap_or(Path::new(".")));
        Ok(scene)
    }
}
