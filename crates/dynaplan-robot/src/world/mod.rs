//! The world over discrete time: the ego arm at its base, obstacle arms following joint
//! trajectories, static cuboids, and the counted queries every planner goes through.
//!
//! Time is an integer step `t`. Obstacle arm `i` is at pose `trajectory[min(t, Tᵢ − 1)]`: it
//! holds its last pose after its trajectory ends. Obstacle link shapes, their bounding boxes and
//! the obstacle tokens are computed once per time step when the world is built; a query only
//! places the ego's shapes and walks a two-level bounding-box hierarchy (per obstacle arm, then
//! per shape) before any narrow-phase test.

mod agreement;
mod batch;
mod contacts;
mod continuous;
mod counters;
mod motion;
mod moving;
mod rules;

use std::ops::ControlFlow;
use std::sync::Arc;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

pub use contacts::{Contact, Touched, describe_contacts};
pub use continuous::{Progress, TOLERANCE, TimeModel};
pub use counters::{CheckCounters, CheckCounts, paper_check_units};
pub use motion::MotionCheck;
pub use moving::{MovingShape, PoseKeyframe};
pub use rules::ObstacleId;
use rules::PairRules;

use crate::arm::Arm;
use crate::error::{Result, RobotError};
use crate::geometry::narrow;
use crate::geometry::placed::{ExactShape, Frame, LocalShape, PlacedShape, placed_box};
use crate::geometry::primitives::Aabb;
use crate::limits::{MAX_EXTENT, MAX_STEPS, within_extent};
use crate::self_collision::{AllowedCollisions, SelfCollisionCheck};

/// An obstacle arm: an arm at a base pose following a joint trajectory over time steps.
#[derive(Debug, Clone)]
pub struct ObstacleArm {
    /// The arm.
    pub arm: Arc<Arm>,
    /// Pose of the arm's root link in the world.
    pub base: Isometry3<f64>,
    /// Joint configuration at time steps `0..trajectory.len()`; held after the last.
    pub trajectory: Vec<Vec<f64>>,
}

impl ObstacleArm {
    /// The configuration at the fractional time `time` (steps): on the straight joint-space line
    /// between the poses at `⌊time⌋` and `⌊time⌋ + 1`, held after the trajectory ends.
    pub fn configuration_at(&self, time: f64) -> Vec<f64> {
        let t = time.max(0.0).floor();
        self.configuration_between(t as usize, time.max(0.0) - t)
    }

    /// The configuration the fraction `frac` of the way from step `t` to step `t + 1`.
    pub(crate) fn configuration_between(&self, t: usize, frac: f64) -> Vec<f64> {
        let mut q = Vec::with_capacity(self.arm.dof());
        self.configuration_between_into(t, frac, &mut q);
        q
    }

    /// [`ObstacleArm::configuration_between`] into `q` (cleared first).
    pub(crate) fn configuration_between_into(&self, t: usize, frac: f64, q: &mut Vec<f64>) {
        let last = self.trajectory.len() - 1;
        let (a, b) = (
            &self.trajectory[t.min(last)],
            &self.trajectory[(t + 1).min(last)],
        );
        q.clear();
        q.extend(a.iter().zip(b).map(|(x, y)| x + frac * (y - x)));
    }
}

/// A static box obstacle.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cuboid {
    /// Centre in world coordinates.
    pub center: [f64; 3],
    /// Half the size along the box's own axes.
    pub half_extents: [f64; 3],
    /// Roll, pitch, yaw of the box axes (zero: axis-aligned).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// A distance (metres) the ego must keep from this cuboid on top of the world's clearance.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub clearance: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Cuboid {
    /// An axis-aligned cuboid.
    pub fn axis_aligned(center: [f64; 3], half_extents: [f64; 3]) -> Cuboid {
        Cuboid {
            center,
            half_extents,
            rpy: [0.0; 3],
            clearance: 0.0,
        }
    }

    fn placed(&self) -> PlacedShape<Arc<ExactShape>> {
        let rot = UnitQuaternion::from_euler_angles(self.rpy[0], self.rpy[1], self.rpy[2])
            .to_rotation_matrix()
            .into_inner()
            .cast::<f32>();
        placed_box(
            Vector3::from(self.center).cast::<f32>(),
            rot,
            Vector3::from(self.half_extents).cast::<f32>(),
        )
    }
}

/// Shapes at one time step, grouped (one group per obstacle arm) under a bounding box each.
#[derive(Clone, Default)]
struct ShapeGroups {
    shapes: Vec<PlacedShape<Arc<ExactShape>>>,
    /// `(bounding box, start, end)` of each group in `shapes`.
    groups: Vec<(Aabb, usize, usize)>,
    /// The clearance each shape adds for its arm's spread ([`WorldBuilder::obstacle_spread`]),
    /// empty where no arm has one.
    spread: Vec<f32>,
}

impl ShapeGroups {
    fn push_group(&mut self, shapes: impl IntoIterator<Item = PlacedShape<Arc<ExactShape>>>) {
        let start = self.shapes.len();
        self.shapes.extend(shapes);
        let aabb = self.shapes[start..]
            .iter()
            .fold(Aabb::EMPTY, |acc, s| acc.merge(&s.aabb));
        if self.shapes.len() > start {
            self.groups.push((aabb, start, self.shapes.len()));
        }
    }

    /// Whether `shape` comes within `clearance` of a shape of the groups (touching counts; no
    /// clearance: overlaps one).
    #[inline]
    fn hits_within(&self, shape: &PlacedShape<&ExactShape>, clearance: f32) -> bool {
        self.hits_by(shape, clearance.max(0.0), |_| Some(clearance))
    }

    /// Whether `shape` hits some shape `i` of the groups within the clearance `rule(i)` (`None`:
    /// the pair is not tested); `widest` bounds every clearance.
    #[inline]
    fn hits_by(
        &self,
        shape: &PlacedShape<&ExactShape>,
        widest: f32,
        rule: impl Fn(usize) -> Option<f32>,
    ) -> bool {
        self.settles_hit_by(shape, widest, rule, &mut |i, c| {
            narrow::exact(shape, &self.shapes[i], c)
        })
    }

    /// [`ShapeGroups::hits_by`] with the pairs the bounds leave open handed to `open` (shape
    /// index, clearance), which says whether they hit: every pair is settled by its boxes and
    /// bounds ([`narrow::settle`]) as it comes, the open ones decided by `open` at once (parry:
    /// `hits_by`) or set aside (`open` answering no) until no cheap test finds a hit.
    #[inline]
    fn settles_hit_by(
        &self,
        shape: &PlacedShape<&ExactShape>,
        widest: f32,
        rule: impl Fn(usize) -> Option<f32>,
        open: &mut impl FnMut(usize, f32) -> bool,
    ) -> bool {
        let grown = grow_box(&shape.aabb, widest);
        self.groups.iter().any(|&(aabb, start, end)| {
            grown.overlaps(&aabb)
                && (start..end).any(|i| {
                    let o = &self.shapes[i];
                    let Some(c) = rule(i) else { return false };
                    grow_box(&shape.aabb, c).overlaps(&o.aabb)
                        && narrow::settle(shape, o, c).unwrap_or_else(|| open(i, c))
                })
        })
    }

    /// The clearance shape `i` adds for its arm's spread (zero without one).
    #[inline]
    fn spread_of(&self, i: usize) -> f32 {
        self.spread.get(i).copied().unwrap_or(0.0)
    }

    fn distance(&self, shape: &PlacedShape<&ExactShape>) -> f32 {
        self.shapes
            .iter()
            .map(|o| narrow::distance(shape, o))
            .fold(f32::INFINITY, f32::min)
    }
}

/// Writes into every slice the clearance each obstacle arm's shape adds for the arm's spread
/// ([`WorldBuilder::obstacle_spread`]: at step `t` the spread `spread[t]`, the last slice
/// standing for every later step taking the largest from there on), the largest returned.
fn fill_spreads(
    slices: &mut [ShapeGroups],
    obstacles: &[ObstacleArm],
    obstacle_shapes: &[(usize, Vec<usize>)],
    spreads: &[(usize, Vec<f64>)],
) -> f32 {
    let mut widest = 0.0f32;
    let last = slices.len() - 1;
    for &(arm, ref spread) in spreads {
        let Some(&at_end) = spread.last() else {
            continue;
        };
        let bounds = obstacles[arm].arm.motion_bounds();
        let dof = obstacles[arm].arm.dof();
        let (start, links) = &obstacle_shapes[arm];
        let tail = spread[last.min(spread.len() - 1)..]
            .iter()
            .fold(at_end, |a, &b| a.max(b));
        for (t, slice) in slices.iter_mut().enumerate() {
            let u = if t == last {
                tail
            } else {
                spread.get(t).copied().unwrap_or(at_end)
            };
            if u == 0.0 {
                continue;
            }
            if slice.spread.is_empty() {
                slice.spread = vec![0.0; slice.shapes.len()];
            }
            let box_ = vec![u; dof];
            for (m, &l) in links.iter().enumerate() {
                let grow = bounds.link_motion(l, &box_) as f32;
                let j = start + m;
                slice.spread[j] = slice.spread[j].max(grow);
                widest = widest.max(slice.spread[j]);
            }
        }
    }
    widest
}

/// `b` grown by `by` on every side.
fn grow_box(b: &Aabb, by: f32) -> Aabb {
    let g = nalgebra::Vector3::repeat(by.max(0.0));
    Aabb {
        min: b.min - g,
        max: b.max + g,
    }
}

/// The immutable part of a world, shared between counter views.
struct Scene {
    ego: Arc<Arm>,
    ego_base: Isometry3<f64>,
    ego_frame: Frame,
    obstacles: Vec<ObstacleArm>,
    cuboids: Vec<Cuboid>,
    /// The rigid obstacles as given (static and moving).
    shapes: Vec<MovingShape>,
    /// The moving ones among `shapes`, compiled: they follow the arms as movers
    /// `obstacles.len()..` of the slices and intervals.
    bodies: Vec<Body>,
    horizon: usize,
    speed: f64,
    /// The ego's shape pairs tested for self-collision, `None` when self-collision is off.
    self_check: Option<SelfCollisionCheck>,
    /// The allow list they were compiled from.
    allowed: Option<AllowedCollisions>,
    /// How the time between steps is treated.
    time_model: TimeModel,
    /// Distance (metres) the ego must keep from every obstacle.
    clearance: f64,
    /// Whether the pairs of shapes that never move are left untested
    /// ([`WorldBuilder::ignore_static_pairs`]).
    ignore_static_pairs: bool,
    /// Per-obstacle clearances and allowed contacts.
    rules: PairRules,
    /// The rules as given to the builder (for the one-step worlds made of this one).
    margins: Vec<(ObstacleId, f64)>,
    allowed_contacts: Vec<(String, ObstacleId)>,
    /// Each obstacle arm's spread, as given ([`WorldBuilder::obstacle_spread`]).
    spreads: Vec<(usize, Vec<f64>)>,
    /// Each obstacle arm's first link that moves with its configuration.
    obstacle_moving_from: Vec<usize>,
    statics: ShapeGroups,
    /// The ego's first link that moves with the configuration.
    moving_from: usize,
    /// Whether the ego's fixed links (before `moving_from`) collide at each step.
    fixed_links_hit: Vec<bool>,
    /// Obstacle shapes at each time step `0..slices.len()`.
    slices: Vec<ShapeGroups>,
    /// For each obstacle arm, where its shapes start in a slice's `shapes` (arms without shapes
    /// have none) and the link of each of its shapes.
    obstacle_shapes: Vec<(usize, Vec<usize>)>,
    /// What the obstacles sweep in each step interval `[t, t + 1]`, `t` in `0..slices.len()`.
    intervals: Vec<continuous::IntervalBoxes>,
    token_size: usize,
    /// `token_size` values per time step.
    tokens: Vec<f32>,
}

/// A moving rigid obstacle compiled for placement.
pub(crate) struct Body {
    /// Its index in [`Scene::shapes`].
    index: usize,
    local: LocalShape,
    /// The farthest point of the shape from its frame's origin (metres).
    reach: f64,
}

impl Body {
    fn compile(index: usize, shape: &MovingShape) -> Body {
        let link = crate::geometry::LinkShape {
            origin: Isometry3::identity(),
            geometry: shape.geometry.clone(),
        };
        Body {
            index,
            local: LocalShape::compile(&link),
            reach: crate::motion_bound::reach(&link),
        }
    }
}

/// The obstacles that move, numbered as the slices group them: the arms `0..arms.len()`, then
/// the moving rigid shapes.
pub(crate) struct Movers<'a> {
    pub(crate) arms: &'a [ObstacleArm],
    pub(crate) bodies: &'a [Body],
    pub(crate) shapes: &'a [MovingShape],
}

impl Movers<'_> {
    /// Number of movers.
    pub(crate) fn len(&self) -> usize {
        self.arms.len() + self.bodies.len()
    }

    /// How far each "link" of mover `k` (an arm's links; a body is one link) can move during
    /// the step interval `[t, t + 1]` (metres).
    pub(crate) fn link_bounds(&self, k: usize, t: usize) -> Vec<f32> {
        match k.checked_sub(self.arms.len()) {
            None => {
                let o = &self.arms[k];
                let last = o.trajectory.len() - 1;
                let (a, b) = (&o.trajectory[t.min(last)], &o.trajectory[(t + 1).min(last)]);
                let dq: Vec<f64> = a.iter().zip(b).map(|(x, y)| (y - x).abs()).collect();
                (0..o.arm.chain().link_count())
                    .map(|l| o.arm.motion_bounds().link_motion(l, &dq) as f32)
                    .collect()
            }
            Some(i) => {
                let (body, shape) = (&self.bodies[i], &self.shapes[self.bodies[i].index]);
                let (a, b) = (shape.pose_at(t as f64), shape.pose_at(t as f64 + 1.0));
                let moved = (b.translation.vector - a.translation.vector).norm()
                    + a.rotation.angle_to(&b.rotation) * body.reach;
                // f32 rounding of the placed shapes: a hair more
                vec![(moved * (1.0 + 1e-6)) as f32 + if moved > 0.0 { 1e-7 } else { 0.0 }]
            }
        }
    }

    /// Mover `k`'s shapes the fraction `frac` of the way from step `t` to `t + 1`, holding
    /// shared handles on their parry parts.
    pub(crate) fn place_owned(
        &self,
        k: usize,
        t: usize,
        frac: f64,
    ) -> Vec<PlacedShape<Arc<ExactShape>>> {
        match k.checked_sub(self.arms.len()) {
            None => {
                let o = &self.arms[k];
                let q = o.configuration_between(t, frac);
                o.arm
                    .placed_shapes_owned(&q, &Frame::from_isometry(&o.base))
            }
            Some(i) => {
                let body = &self.bodies[i];
                let pose = Frame::from_isometry(&self.shapes[body.index].pose_at(t as f64 + frac));
                vec![body.local.place_owned(&pose)]
            }
        }
    }

    /// Mover `k`'s shapes the fraction `frac` of the way from step `t` to `t + 1`, into `out`
    /// (cleared first); an arm's configuration goes through `q` (reused: no allocation once it
    /// has grown).
    pub(crate) fn place_into<'s>(
        &'s self,
        k: usize,
        t: usize,
        frac: f64,
        q: &mut Vec<f64>,
        out: &mut Vec<(usize, PlacedShape<&'s ExactShape>)>,
    ) {
        match k.checked_sub(self.arms.len()) {
            None => {
                let o = &self.arms[k];
                o.configuration_between_into(t, frac, q);
                o.arm
                    .place_shapes_into(q, &Frame::from_isometry(&o.base), out);
            }
            Some(i) => {
                out.clear();
                let body = &self.bodies[i];
                let pose = Frame::from_isometry(&self.shapes[body.index].pose_at(t as f64 + frac));
                out.push((0, body.local.place(&pose)));
            }
        }
    }
}

/// A world with counted collision queries. Cloning shares the counters; [`World::fork`] shares
/// the geometry with fresh counters.
#[derive(Clone)]
pub struct World {
    scene: Arc<Scene>,
    counters: Arc<CheckCounters>,
    /// Whether this is the discrete-time view of a continuous world
    /// ([`World::discrete_view`]).
    discrete_view: bool,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("ego", &self.scene.ego.name())
            .field("obstacles", &self.scene.obstacles.len())
            .field("cuboids", &self.scene.cuboids.len())
            .field("horizon", &self.scene.horizon)
            .field("speed", &self.scene.speed)
            .finish()
    }
}

/// Builds a [`World`] step by step.
#[derive(Debug, Clone)]
pub struct WorldBuilder {
    ego: Arc<Arm>,
    ego_base: Isometry3<f64>,
    obstacles: Vec<ObstacleArm>,
    cuboids: Vec<Cuboid>,
    shapes: Vec<MovingShape>,
    horizon: usize,
    speed: f64,
    self_collision: Option<AllowedCollisions>,
    time_model: TimeModel,
    clearance: f64,
    ignore_static_pairs: bool,
    margins: Vec<(ObstacleId, f64)>,
    allowed_contacts: Vec<(String, ObstacleId)>,
    spreads: Vec<(usize, Vec<f64>)>,
}

impl WorldBuilder {
    /// Starts a world around `ego` at the identity base, with the paper's horizon (40 steps) and
    /// speed (1/19 rad per step).
    ///
    /// # Examples
    ///
    /// ```
    /// use std::sync::Arc;
    /// use dynaplan_robot::{Cuboid, UrdfOptions, WorldBuilder, load_arm};
    /// use dynaplan_scenario::fixtures::fixture;
    ///
    /// let urdf = fixture("robots/planar_2dof/planar_2dof.urdf");
    /// let arm = Arc::new(load_arm(urdf, &UrdfOptions::default())?);
    /// // a box over the arm's head: upright collides, leaning far over does not
    /// let world = WorldBuilder::new(arm)
    ///     .cuboid(Cuboid::axis_aligned([0.0, 0.0, 1.5], [0.2, 0.2, 0.1]))
    ///     .horizon(10)
    ///     .build()?;
    /// assert!(!world.is_free(&[0.0, 0.0], 0)?);
    /// assert!(world.is_free(&[1.5, 0.0], 0)?);
    /// assert!(world.is_free(&[0.0], 0).is_err()); // the wrong dimension is an error
    /// # Ok::<(), dynaplan_robot::RobotError>(())
    /// ```
    pub fn new(ego: Arc<Arm>) -> Self {
        Self {
            ego,
            ego_base: Isometry3::identity(),
            obstacles: Vec::new(),
            cuboids: Vec::new(),
            shapes: Vec::new(),
            horizon: 40,
            speed: 1.0 / 19.0,
            self_collision: None,
            time_model: TimeModel::default(),
            clearance: 0.0,
            ignore_static_pairs: false,
            margins: Vec::new(),
            allowed_contacts: Vec::new(),
            spreads: Vec::new(),
        }
    }

    /// Sets the ego's base pose.
    pub fn ego_base(mut self, base: Isometry3<f64>) -> Self {
        self.ego_base = base;
        self
    }

    /// Adds an obstacle arm.
    pub fn obstacle(mut self, obstacle: ObstacleArm) -> Self {
        self.obstacles.push(obstacle);
        self
    }

    /// Adds a static cuboid.
    pub fn cuboid(mut self, cuboid: Cuboid) -> Self {
        self.cuboids.push(cuboid);
        self
    }

    /// Adds a rigid obstacle of any shape, static ([`MovingShape::fixed`]) or following pose
    /// keyframes ([`MovingShape::through`]).
    pub fn shape(mut self, shape: MovingShape) -> Self {
        self.shapes.push(shape);
        self
    }

    /// Sets the planning horizon `T` (steps `0..T`).
    pub fn horizon(mut self, horizon: usize) -> Self {
        self.horizon = horizon;
        self
    }

    /// Sets the ego's speed in configuration-space distance per step.
    pub fn speed(mut self, speed: f64) -> Self {
        self.speed = speed;
        self
    }

    /// Turns ego self-collision checking on or off (off by default, as in the paper). On, every
    /// pair of links is checked but adjacent ones and those touching at the default
    /// configuration ([`AllowedCollisions::adjacent_and_default`]); give a list with
    /// [`WorldBuilder::allowed_collisions`] instead.
    pub fn self_collision(mut self, on: bool) -> Self {
        self.self_collision = on.then(|| AllowedCollisions::adjacent_and_default(&self.ego));
        self
    }

    /// Turns ego self-collision checking on, checking every pair of links with shapes that
    /// `allowed` does not allow (an SRDF allow list, or [`AllowedCollisions::generate`]'s).
    pub fn allowed_collisions(mut self, allowed: AllowedCollisions) -> Self {
        self.self_collision = Some(allowed);
        self
    }

    /// Sets how the time between steps is treated ([`TimeModel`]).
    pub fn time_model(mut self, model: TimeModel) -> Self {
        self.time_model = model;
        self
    }

    /// Sets a distance (metres) the ego must keep from every obstacle at all times checked
    /// (zero by default: touching is a collision).
    pub fn clearance(mut self, metres: f64) -> Self {
        self.clearance = metres;
        self
    }

    /// Leaves untested the pairs of shapes neither of which ever moves: the ego's fixed links
    /// (its root and the links fixed to it) against the static obstacles and against the
    /// obstacle arms' fixed links. pybullet's contact test, which the GNN-TE authors' code
    /// collides with, never pairs two static bodies, so a cuboid through an arm's base is no
    /// collision there; the paper's presets ask for it (`ignore_static_pairs = true`). Off by
    /// default: in a robot cell a box through the robot's base is a collision (unless it is the
    /// table the robot stands on, which this also allows).
    pub fn ignore_static_pairs(mut self, on: bool) -> Self {
        self.ignore_static_pairs = on;
        self
    }

    /// Adds a distance (metres) the ego must keep from one obstacle, on top of the world's
    /// clearance (a margin around a person's arm, say, that the table does not get). A cuboid's
    /// own is its [`Cuboid::clearance`]; this adds to it.
    pub fn obstacle_clearance(mut self, obstacle: ObstacleId, metres: f64) -> Self {
        self.margins.push((obstacle, metres));
        self
    }

    /// Makes obstacle arm `arm`'s trajectory a prediction known to within `spread[t]` radians
    /// on every joint at step `t` (held after its last; at and after the world's last step the
    /// largest from there on): the arm may be at any configuration of that box around its
    /// predicted one, and the ego keeps clear of all of them — each link's clearance grown by
    /// how far the box lets that link move (the arm's motion bounds). A prediction whose error
    /// grows with how far ahead it reaches is a spread growing with `t`: a set, not a
    /// trajectory, to keep clear of.
    pub fn obstacle_spread(mut self, arm: usize, spread: Vec<f64>) -> Self {
        self.spreads.push((arm, spread));
        self
    }

    /// Allows the ego's link `link` to touch the static obstacle `obstacle` (a cuboid or a shape
    /// that does not move): the pair is never tested, as a robot's base against the table it is
    /// mounted on (SRDF's `disable_collisions`, for the world).
    pub fn allow_contact(mut self, link: impl Into<String>, obstacle: ObstacleId) -> Self {
        self.allowed_contacts.push((link.into(), obstacle));
        self
    }

    /// The per-obstacle rules, checked against the obstacles and the ego's links.
    fn pair_rules(&self, obstacle_shapes: &[(usize, Vec<usize>)]) -> Result<PairRules> {
        let world = self.clearance;
        let mut own = std::collections::HashMap::<ObstacleId, f64>::new();
        for (i, c) in self.cuboids.iter().enumerate() {
            own.insert(ObstacleId::Cuboid(i), c.clearance);
        }
        let exists = |id: ObstacleId| match id {
            ObstacleId::Arm(i) => i < self.obstacles.len(),
            ObstacleId::Cuboid(i) => i < self.cuboids.len(),
            ObstacleId::Shape(i) => i < self.shapes.len(),
        };
        let describe = |id: ObstacleId| match id {
            ObstacleId::Arm(i) => format!("obstacle arm {i}"),
            ObstacleId::Cuboid(i) => format!("cuboid {i}"),
            ObstacleId::Shape(i) => match self.shapes.get(i) {
                Some(m) => format!("shape {i} (`{}`)", m.name),
                None => format!("shape {i}"),
            },
        };
        for &(id, m) in &self.margins {
            if !exists(id) {
                return Err(RobotError::spec(
                    "world",
                    format!(
                        "a clearance is given for {}, which the world does not have",
                        describe(id)
                    ),
                ));
            }
            *own.entry(id).or_insert(0.0) += m;
        }
        for (&id, &m) in &own {
            if !(m.is_finite() && m >= 0.0 && within_extent(m)) {
                return Err(RobotError::spec(
                    describe(id),
                    format!("clearance {m} must be a non-negative number of metres"),
                ));
            }
        }
        let clear = |id: ObstacleId| (world + own.get(&id).copied().unwrap_or(0.0)) as f32;
        let static_ids: Vec<ObstacleId> = (0..self.cuboids.len())
            .map(ObstacleId::Cuboid)
            .chain(
                self.shapes
                    .iter()
                    .enumerate()
                    .filter(|(_, m)| !m.moves())
                    .map(|(i, _)| ObstacleId::Shape(i)),
            )
            .collect();
        let mut static_allowed = vec![Vec::new(); static_ids.len()];
        for (link, id) in &self.allowed_contacts {
            let Some(l) = self.ego.chain().link_names().iter().position(|k| k == link) else {
                return Err(RobotError::spec(
                    format!("allowed contact of `{link}` with {}", describe(*id)),
                    format!("`{link}` is not a link of `{}`", self.ego.name()),
                ));
            };
            let Some(i) = static_ids.iter().position(|s| s == id) else {
                let why = if exists(*id) {
                    "it moves: contacts can be allowed with static obstacles only"
                } else {
                    "the world has no such obstacle"
                };
                return Err(RobotError::spec(
                    format!("allowed contact of `{link}` with {}", describe(*id)),
                    why,
                ));
            };
            static_allowed[i].push(l);
        }
        let mover_ids: Vec<ObstacleId> = (0..self.obstacles.len())
            .map(ObstacleId::Arm)
            .chain(
                self.shapes
                    .iter()
                    .enumerate()
                    .filter(|(_, m)| m.moves())
                    .map(|(i, _)| ObstacleId::Shape(i)),
            )
            .collect();
        let mut slice_clearance = Vec::new();
        let mut slice_owner = Vec::new();
        for (k, (_, links)) in obstacle_shapes.iter().enumerate() {
            for &l in links {
                slice_clearance.push(clear(mover_ids[k]));
                slice_owner.push((k, l));
            }
        }
        let static_clearance: Vec<f32> = static_ids.iter().map(|&id| clear(id)).collect();
        let widest = static_clearance
            .iter()
            .chain(&slice_clearance)
            .fold(world as f32, |a, &b| a.max(b));
        Ok(PairRules {
            active: own.values().any(|&m| m != 0.0)
                || !self.allowed_contacts.is_empty()
                || !self.spreads.is_empty(),
            static_ids,
            static_clearance,
            static_allowed,
            mover_ids,
            slice_clearance,
            slice_owner,
            widest,
        })
    }

    /// Validates the description and precomputes every time step.
    pub fn build(self) -> Result<World> {
        self.validate()?;
        self.compile()
    }

    /// Checks the description: speed, horizon, clearance and poses finite and within the
    /// limits, every obstacle trajectory and keyframe valid and at rest from the horizon's last
    /// step on, every cuboid and shape well formed.
    fn validate(&self) -> Result<()> {
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(RobotError::spec(
                "world",
                format!("speed {} must be a positive number", self.speed),
            ));
        }
        if self.horizon == 0 {
            return Err(RobotError::spec("world", "horizon must be at least 1 step"));
        }
        if self.horizon > MAX_STEPS {
            return Err(RobotError::spec(
                "world",
                format!(
                    "horizon {} is more than the limit of {MAX_STEPS} steps",
                    self.horizon
                ),
            ));
        }
        if !pose_within_extent(&self.ego_base) {
            return Err(RobotError::spec(
                "world",
                format!("ego base lies beyond the limit of {MAX_EXTENT} m"),
            ));
        }
        if !(self.clearance.is_finite() && self.clearance >= 0.0) {
            return Err(RobotError::spec(
                "world",
                format!(
                    "clearance {} must be a non-negative number of metres",
                    self.clearance
                ),
            ));
        }
        if !iso_is_finite(&self.ego_base) {
            return Err(RobotError::spec("world", "ego base pose is not finite"));
        }
        for (arm, spread) in &self.spreads {
            let ctx = format!("spread of obstacle arm {arm}");
            if *arm >= self.obstacles.len() {
                return Err(RobotError::spec(
                    ctx,
                    format!("the world has {} obstacle arms", self.obstacles.len()),
                ));
            }
            if spread.len() > MAX_STEPS {
                return Err(RobotError::spec(
                    ctx,
                    format!(
                        "{} steps is more than the limit of {MAX_STEPS}",
                        spread.len()
                    ),
                ));
            }
            if let Some((t, x)) = spread
                .iter()
                .enumerate()
                .find(|(_, x)| !(x.is_finite() && **x >= 0.0 && within_extent(**x)))
            {
                return Err(RobotError::spec(
                    format!("{ctx}, step {t}"),
                    format!("{x} must be a non-negative number of radians"),
                ));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let ctx = format!("obstacle arm {i} (`{}`)", o.arm.name());
            if o.trajectory.is_empty() {
                return Err(RobotError::spec(ctx, "trajectory is empty"));
            }
            if o.trajectory.len() > MAX_STEPS {
                return Err(RobotError::spec(
                    ctx,
                    format!(
                        "trajectory of {} steps is more than the limit of {MAX_STEPS}",
                        o.trajectory.len()
                    ),
                ));
            }
            if !iso_is_finite(&o.base) {
                return Err(RobotError::spec(ctx, "base pose is not finite"));
            }
            if !pose_within_extent(&o.base) {
                return Err(RobotError::spec(
                    ctx,
                    format!("base lies beyond the limit of {MAX_EXTENT} m"),
                ));
            }
            for (t, q) in o.trajectory.iter().enumerate() {
                o.arm.chain().validate(q).map_err(|e| {
                    RobotError::spec(format!("{ctx}, trajectory step {t}"), e.to_string())
                })?;
            }
            // planners take the world to be at rest from the horizon's last step on
            let last = self.horizon - 1;
            if let Some(t) =
                (last + 1..o.trajectory.len()).find(|&t| o.trajectory[t] != o.trajectory[last])
            {
                return Err(RobotError::spec(
                    ctx,
                    format!(
                        "the trajectory still moves at step {t}, beyond the horizon of {} steps \
                         (steps 0..{last}): planners take the obstacles to be at rest from step \
                         {last} on; raise `horizon` to at least {}",
                        self.horizon,
                        o.trajectory.len()
                    ),
                ));
            }
        }
        for (i, c) in self.cuboids.iter().enumerate() {
            let ok = c.center.iter().chain(&c.rpy).all(|v| v.is_finite())
                && c.half_extents.iter().all(|v| v.is_finite() && *v > 0.0);
            if !ok {
                return Err(RobotError::spec(
                    format!("cuboid {i}"),
                    "centre and rotation must be finite and half extents positive",
                ));
            }
            if !c
                .center
                .iter()
                .chain(&c.half_extents)
                .all(|v| within_extent(*v))
            {
                return Err(RobotError::spec(
                    format!("cuboid {i}"),
                    format!("centre and half extents must be within {MAX_EXTENT} m"),
                ));
            }
        }
        for (i, shape) in self.shapes.iter().enumerate() {
            let ctx = format!("shape {i} (`{}`)", shape.name);
            shape.validate(&ctx)?;
            let last = self.horizon - 1;
            if let Some(k) = shape
                .keyframes
                .iter()
                .find(|k| k.step > last && k.pose != shape.pose_at(last as f64))
            {
                return Err(RobotError::spec(
                    ctx,
                    format!(
                        "keyframe at step {} lies beyond the horizon of {} steps (steps \
                         0..{last}): planners take the obstacles to be at rest from step {last} \
                         on; raise `horizon` to at least {}",
                        k.step,
                        self.horizon,
                        shape.last_step() + 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Compiles a validated description: the static shapes, the obstacles placed at every
    /// step, the swept boxes of every step interval, the per-obstacle rules, the self-collision
    /// pairs and the fixed links' collisions per step.
    fn compile(self) -> Result<World> {
        // the static shapes join the cuboids; the moving ones follow the arms
        let mut statics = ShapeGroups::default();
        statics.push_group(self.cuboids.iter().map(Cuboid::placed).chain(
            self.shapes.iter().filter(|m| !m.moves()).map(|m| {
                Body::compile(0, m)
                    .local
                    .place_owned(&Frame::from_isometry(&m.keyframes[0].pose))
            }),
        ));
        let bodies: Vec<Body> = self
            .shapes
            .iter()
            .enumerate()
            .filter(|(_, m)| m.moves())
            .map(|(i, m)| Body::compile(i, m))
            .collect();
        let steps = self
            .obstacles
            .iter()
            .map(|o| o.trajectory.len())
            .chain(bodies.iter().map(|b| self.shapes[b.index].last_step() + 1))
            .max()
            .unwrap_or(1);
        let frames: Vec<Frame> = self
            .obstacles
            .iter()
            .map(|o| Frame::from_isometry(&o.base))
            .collect();
        let mut slices = Vec::with_capacity(steps);
        let token_size: usize = self
            .obstacles
            .iter()
            .map(|o| o.arm.token_size())
            .sum::<usize>()
            + 3 * bodies.len();
        let mut tokens = Vec::with_capacity(steps * token_size);
        for t in 0..steps {
            let mut slice = ShapeGroups::default();
            for (o, frame) in self.obstacles.iter().zip(&frames) {
                let q = &o.trajectory[t.min(o.trajectory.len() - 1)];
                slice.push_group(o.arm.placed_shapes_owned(q, frame));
                o.arm.link_origins_into(q, frame, &mut tokens);
            }
            for b in &bodies {
                let pose = Frame::from_isometry(&self.shapes[b.index].pose_at(t as f64));
                slice.push_group([b.local.place_owned(&pose)]);
                tokens.extend_from_slice(&[pose.pos.x, pose.pos.y, pose.pos.z]);
            }
            slices.push(slice);
        }
        let mut at = 0;
        let obstacle_shapes: Vec<(usize, Vec<usize>)> = self
            .obstacles
            .iter()
            .map(|o| o.arm.shape_links())
            .chain(bodies.iter().map(|_| vec![0]))
            .map(|links| {
                let start = at;
                at += links.len();
                (start, links)
            })
            .collect();
        let mut rules = self.pair_rules(&obstacle_shapes)?;
        let widest_spread = fill_spreads(
            &mut slices,
            &self.obstacles,
            &obstacle_shapes,
            &self.spreads,
        );
        rules.widest += widest_spread;
        let movers = Movers {
            arms: &self.obstacles,
            bodies: &bodies,
            shapes: &self.shapes,
        };
        let intervals = (0..slices.len())
            .map(|t| continuous::IntervalBoxes::of(&movers, &obstacle_shapes, &slices, t))
            .collect();
        let self_check = self
            .self_collision
            .as_ref()
            .map(|allowed| SelfCollisionCheck::new(&self.ego, allowed))
            .transpose()?;
        // The ego's links before its first moving joint never move: settle them once per step.
        let ego_frame = Frame::from_isometry(&self.ego_base);
        let moving_from = self.ego.first_moving_link();
        let any_q = vec![0.0; self.ego.dof()];
        let ego = self.ego.clone();
        let fixed_shapes: Vec<_> = ego
            .placed_shapes(&any_q, &ego_frame)
            .into_iter()
            .filter(|(link, _)| *link < moving_from)
            .collect();
        let obstacle_moving_from: Vec<usize> = self
            .obstacles
            .iter()
            .map(|o| o.arm.first_moving_link())
            .collect();
        let c = self.clearance as f32;
        let fixed_links_hit = if self.ignore_static_pairs {
            // only the obstacles' moving links (and moving shapes) can touch the fixed links
            (0..slices.len())
                .map(|t| {
                    let movers =
                        moving_links_at(&slices[t], &obstacle_shapes, &obstacle_moving_from);
                    fixed_shapes.iter().any(|(_, s)| movers.hits_within(s, c))
                })
                .collect()
        } else {
            slices
                .iter()
                .map(|slice| {
                    fixed_shapes
                        .iter()
                        .any(|(_, s)| statics.hits_within(s, c) || slice.hits_within(s, c))
                })
                .collect()
        };
        let mut scene = Scene {
            ego_frame,
            moving_from,
            fixed_links_hit,
            ego: self.ego,
            ego_base: self.ego_base,
            obstacles: self.obstacles,
            cuboids: self.cuboids,
            shapes: self.shapes,
            bodies,
            horizon: self.horizon,
            speed: self.speed,
            self_check,
            allowed: self.self_collision,
            time_model: self.time_model,
            clearance: self.clearance,
            ignore_static_pairs: self.ignore_static_pairs,
            rules,
            margins: self.margins,
            allowed_contacts: self.allowed_contacts,
            spreads: self.spreads,
            obstacle_moving_from,
            statics,
            slices,
            obstacle_shapes,
            intervals,
            token_size,
            tokens,
        };
        if scene.rules.active {
            // the fixed links under the per-obstacle rules
            scene.fixed_links_hit = (0..scene.slices.len())
                .map(|t| {
                    fixed_shapes
                        .iter()
                        .any(|(link, shape)| scene.shape_hits(*link, shape, &scene.slices[t]))
                })
                .collect();
        }
        if scene.time_model == TimeModel::Continuous {
            for t in 0..scene.intervals.len() {
                scene.intervals[t].fixed_links_clear = continuous::fixed_links_clear(&scene, t);
            }
        }
        Ok(World {
            scene: Arc::new(scene),
            counters: Arc::new(CheckCounters::new()),
            discrete_view: false,
        })
    }
}

impl Scene {
    /// Whether the ego's shape `shape` of link `link` hits a static obstacle or an obstacle of
    /// `slice` ([`Scene::static_hits`] or [`Scene::slice_hits`]).
    fn shape_hits(
        &self,
        link: usize,
        shape: &PlacedShape<&ExactShape>,
        slice: &ShapeGroups,
    ) -> bool {
        self.static_hits(link, shape) || self.slice_hits(link, shape, slice)
    }

    /// Whether the ego's shape `shape` of link `link` hits a static obstacle: pair by pair under
    /// the per-obstacle rules (and [`Scene::pair_tested`]) where the world has any, else within
    /// the world's clearance.
    fn static_hits(&self, link: usize, shape: &PlacedShape<&ExactShape>) -> bool {
        let r = &self.rules;
        if r.active {
            self.pair_tested(link, None)
                && self
                    .statics
                    .hits_by(shape, r.widest, |i| r.static_rule(link, i))
        } else {
            self.statics.hits_within(shape, self.clearance as f32)
        }
    }

    /// Whether the ego's shape `shape` of link `link` hits an obstacle of `slice` (one step's
    /// moving obstacles), under the same rules as [`Scene::static_hits`].
    fn slice_hits(
        &self,
        link: usize,
        shape: &PlacedShape<&ExactShape>,
        slice: &ShapeGroups,
    ) -> bool {
        self.slice_settles_hit(link, shape, slice, &mut |j, c| {
            narrow::exact(shape, &slice.shapes[j], c)
        })
    }

    /// [`Scene::slice_hits`] with the pairs the bounds leave open handed to `open` (shape index
    /// in `slice`, clearance), which says whether they hit ([`ShapeGroups::settles_hit_by`]).
    fn slice_settles_hit(
        &self,
        link: usize,
        shape: &PlacedShape<&ExactShape>,
        slice: &ShapeGroups,
        open: &mut impl FnMut(usize, f32) -> bool,
    ) -> bool {
        let r = &self.rules;
        if r.active {
            slice.settles_hit_by(
                shape,
                r.widest,
                |j| {
                    let (k, l) = r.slice_owner[j];
                    self.pair_tested(link, Some((k, l)))
                        .then(|| r.slice_clearance[j] + slice.spread_of(j))
                },
                open,
            )
        } else {
            let c = self.clearance as f32;
            slice.settles_hit_by(shape, c.max(0.0), |_| Some(c), open)
        }
    }

    /// The obstacles that move, numbered as the slices group them.
    pub(crate) fn movers(&self) -> Movers<'_> {
        Movers {
            arms: &self.obstacles,
            bodies: &self.bodies,
            shapes: &self.shapes,
        }
    }

    /// Whether the ego's link `ego_link` is tested against link `link` of mover `k`
    /// (`None`: against a static shape): every pair but the static ones of a world that ignores
    /// them ([`WorldBuilder::ignore_static_pairs`]).
    pub(crate) fn pair_tested(&self, ego_link: usize, other: Option<(usize, usize)>) -> bool {
        if !self.ignore_static_pairs || ego_link >= self.moving_from {
            return true;
        }
        match other {
            None => false,
            Some((k, link)) => link >= self.obstacle_moving_from.get(k).copied().unwrap_or(0),
        }
    }

    /// The obstacle shapes of one slice with the mover and link each belongs to.
    fn slice_shapes<'s>(
        &'s self,
        slice: &'s ShapeGroups,
    ) -> impl Iterator<Item = (usize, usize, &'s PlacedShape<Arc<ExactShape>>)> + 's {
        self.obstacle_shapes
            .iter()
            .enumerate()
            .flat_map(move |(k, (start, links))| {
                links
                    .iter()
                    .enumerate()
                    .map(move |(m, &l)| (k, l, &slice.shapes[start + m]))
            })
    }
}

/// The shapes of `slice` that can move: the obstacle arms' links from their first moving one on,
/// and every moving rigid shape (movers past the arms), one group per mover.
fn moving_links_at(
    slice: &ShapeGroups,
    obstacle_shapes: &[(usize, Vec<usize>)],
    moving_from: &[usize],
) -> ShapeGroups {
    let mut out = ShapeGroups::default();
    for (k, (start, links)) in obstacle_shapes.iter().enumerate() {
        let first = moving_from.get(k).copied().unwrap_or(0);
        out.push_group(
            links
                .iter()
                .enumerate()
                .filter(|&(_, &l)| l >= first)
                .map(|(m, _)| slice.shapes[start + m].clone()),
        );
    }
    out
}

/// Whether the pose's translation is within [`MAX_EXTENT`] of the origin on every axis.
fn pose_within_extent(iso: &Isometry3<f64>) -> bool {
    iso.translation.vector.iter().all(|v| within_extent(*v))
}

fn iso_is_finite(iso: &Isometry3<f64>) -> bool {
    iso.translation.vector.iter().all(|v| v.is_finite())
        && iso.rotation.coords.iter().all(|v| v.is_finite())
}

impl World {
    /// The ego arm.
    pub fn ego(&self) -> &Arc<Arm> {
        &self.scene.ego
    }

    /// The ego's base pose.
    pub fn ego_base(&self) -> &Isometry3<f64> {
        &self.scene.ego_base
    }

    /// The ego's number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.scene.ego.dof()
    }

    /// The obstacle arms.
    pub fn obstacles(&self) -> &[ObstacleArm] {
        &self.scene.obstacles
    }

    /// The static cuboids.
    pub fn cuboids(&self) -> &[Cuboid] {
        &self.scene.cuboids
    }

    /// The rigid obstacles of any shape, static and moving, as given.
    pub fn shapes(&self) -> &[MovingShape] {
        &self.scene.shapes
    }

    /// Whether an obstacle touches the ego's links that never move (its base, and the links
    /// fixed to it) at step `t`, or, in the continuous model, during `[t, t + 1]`: then no
    /// configuration of the ego is free then, whatever a planner does. Not counted.
    pub fn ego_base_hit(&self, t: usize) -> bool {
        let s = &*self.scene;
        let i = t.min(s.fixed_links_hit.len() - 1);
        s.fixed_links_hit[i]
            || (s.time_model == TimeModel::Continuous
                && !s.intervals[t.min(s.intervals.len() - 1)].fixed_links_clear)
    }

    /// The horizon `T`: the obstacles move during steps `0..T` and rest from step `T − 1` on
    /// (plans may arrive later).
    pub fn horizon(&self) -> usize {
        self.scene.horizon
    }

    /// The ego's speed (configuration-space distance per step).
    pub fn speed(&self) -> f64 {
        self.scene.speed
    }

    /// How the time between steps is treated.
    pub fn time_model(&self) -> TimeModel {
        if self.discrete_view {
            TimeModel::Discrete
        } else {
            self.scene.time_model
        }
    }

    /// The distance (metres) the ego must keep from every obstacle.
    pub fn required_clearance(&self) -> f64 {
        self.scene.clearance
    }

    /// Whether ego self-collision is checked.
    pub fn self_collision(&self) -> bool {
        self.scene.self_check.is_some()
    }

    /// The self-collision allow list, `None` when self-collision is off.
    pub fn allowed_collisions(&self) -> Option<&AllowedCollisions> {
        self.scene.allowed.as_ref()
    }

    /// The ego among this world's static geometry only (cuboids and static shapes, with the
    /// same self-collision and clearance), for one step: where roadmap samples are filtered.
    pub fn static_world(&self) -> Result<World> {
        self.one_step(None)
    }

    /// This world frozen at the fractional time `time` (steps), as a one-step world: every
    /// obstacle arm at its configuration then, every moving shape at its pose then, the static
    /// geometry, self-collision and clearance as they are. The ground of sampled checks between
    /// steps that are independent of the continuous model's certificate.
    pub fn frozen_at(&self, time: f64) -> Result<World> {
        if !(time.is_finite() && time >= 0.0) {
            return Err(RobotError::spec(
                "time",
                format!("{time} is not a non-negative number of steps"),
            ));
        }
        self.one_step(Some(time))
    }

    /// A builder with this world's ego, settings and cuboids, over `horizon` steps: no
    /// obstacle arm, no shape, no per-obstacle rule yet.
    fn builder_alike(&self, horizon: usize) -> WorldBuilder {
        let s = &*self.scene;
        let mut b = WorldBuilder::new(s.ego.clone())
            .ego_base(s.ego_base)
            .horizon(horizon)
            .speed(s.speed)
            .clearance(s.clearance)
            .time_model(s.time_model)
            .ignore_static_pairs(s.ignore_static_pairs);
        if let Some(allowed) = &s.allowed {
            b = b.allowed_collisions(allowed.clone());
        }
        for c in &s.cuboids {
            b = b.cuboid(c.clone());
        }
        b
    }

    /// This world with its obstacle arms moving along `trajectories` instead (one per arm, in
    /// order; each a configuration per step, held after its last): a revised prediction of
    /// the same arms. Everything else — the ego, the static and moving shapes, the clearances,
    /// the time model — is kept; the horizon grows to the longest trajectory. A prediction of
    /// the wrong shape (another number of arms, a configuration of the wrong dimension, NaN,
    /// outside the arm's limits) is refused, naming the arm and the step. The arms' spreads
    /// ([`WorldBuilder::obstacle_spread`]) are kept too.
    pub fn with_obstacle_trajectories(&self, trajectories: &[Vec<Vec<f64>>]) -> Result<World> {
        let s = &*self.scene;
        if trajectories.len() != s.obstacles.len() {
            return Err(RobotError::spec(
                "prediction",
                format!(
                    "{} trajectories given for the world's {} obstacle arms",
                    trajectories.len(),
                    s.obstacles.len()
                ),
            ));
        }
        let arms = s
            .obstacles
            .iter()
            .zip(trajectories)
            .map(|(o, t)| ObstacleArm {
                arm: o.arm.clone(),
                base: o.base,
                trajectory: t.clone(),
            })
            .collect();
        self.with_predicted_arms(arms, s.spreads.clone(), 0.0)
    }

    /// Whether some obstacle arm is known only to within a spread
    /// ([`WorldBuilder::obstacle_spread`]).
    pub fn has_spreads(&self) -> bool {
        self.scene
            .spreads
            .iter()
            .any(|(_, s)| s.iter().any(|&x| x > 0.0))
    }

    /// This world with every obstacle arm on its predicted trajectory exactly (the spreads
    /// dropped, everything else kept): the best guess inside the set.
    pub fn without_spreads(&self) -> Result<World> {
        self.with_spreads_scaled(0.0)
    }

    /// This world with every spread scaled by `factor` (in `[0, 1]`: a smaller set inside the
    /// one given; zero drops them), everything else kept.
    pub fn with_spreads_scaled(&self, factor: f64) -> Result<World> {
        if !(0.0..=1.0).contains(&factor) {
            return Err(RobotError::spec(
                "spread",
                format!("a factor of {factor} is not in [0, 1]"),
            ));
        }
        let spreads = if factor == 0.0 {
            Vec::new()
        } else {
            self.scene
                .spreads
                .iter()
                .map(|(arm, s)| (*arm, s.iter().map(|x| x * factor).collect()))
                .collect()
        };
        self.with_predicted_arms(self.scene.obstacles.clone(), spreads, 0.0)
    }

    /// This world with `arms` as its obstacle arms (the first ones standing for its own, in
    /// order, so that per-arm clearances and allowed contacts keep applying to them; any
    /// further ones added without rules), everything else kept, the horizon grown to the
    /// longest trajectory, and `margin` metres more clearance around every arm (a margin for
    /// the error of a prediction): [`World::with_obstacle_trajectories`] with room for more
    /// arms (copies of a predicted arm on other trajectories it may follow, say).
    pub fn with_obstacle_arms(&self, arms: Vec<ObstacleArm>, margin: f64) -> Result<World> {
        self.with_predicted_arms(arms, Vec::new(), margin)
    }

    /// [`World::with_obstacle_arms`] with each arm `i` of `spreads` (arm, spread) known only to
    /// within its spread ([`WorldBuilder::obstacle_spread`]): a prediction as a set.
    pub fn with_predicted_arms(
        &self,
        arms: Vec<ObstacleArm>,
        spreads: Vec<(usize, Vec<f64>)>,
        margin: f64,
    ) -> Result<World> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(RobotError::spec(
                "prediction",
                format!("margin {margin} must be a non-negative number of metres"),
            ));
        }
        let s = &*self.scene;
        let longest = arms.iter().map(|a| a.trajectory.len()).max().unwrap_or(0);
        let mut b = self.builder_alike(s.horizon.max(longest));
        for m in &s.shapes {
            b = b.shape(m.clone());
        }
        for &(id, m) in &s.margins {
            b = b.obstacle_clearance(id, m);
        }
        for (link, id) in &s.allowed_contacts {
            b = b.allow_contact(link.clone(), *id);
        }
        for (i, a) in arms.into_iter().enumerate() {
            if margin > 0.0 {
                b = b.obstacle_clearance(ObstacleId::Arm(i), margin);
            }
            b = b.obstacle(a);
        }
        for (arm, spread) in spreads {
            b = b.obstacle_spread(arm, spread);
        }
        b.build()
    }

    /// The one-step world of [`World::static_world`] (`None`) or [`World::frozen_at`].
    fn one_step(&self, time: Option<f64>) -> Result<World> {
        let s = &*self.scene;
        let mut b = self.builder_alike(1);
        // the shapes kept, renumbered
        let mut kept = vec![None; s.shapes.len()];
        for (i, m) in s.shapes.iter().enumerate() {
            match time {
                None if m.moves() => continue,
                None => b = b.shape(m.clone()),
                Some(t) => {
                    b = b.shape(MovingShape::fixed(
                        m.name.clone(),
                        m.geometry.clone(),
                        m.pose_at(t),
                    ))
                }
            }
            kept[i] = Some(kept.iter().flatten().count());
        }
        let renumber = |id: ObstacleId| match id {
            ObstacleId::Shape(i) => kept[i].map(ObstacleId::Shape),
            ObstacleId::Arm(_) if time.is_none() => None,
            other => Some(other),
        };
        for &(id, m) in &s.margins {
            if let Some(id) = renumber(id) {
                b = b.obstacle_clearance(id, m);
            }
        }
        for (link, id) in &s.allowed_contacts {
            if let Some(id) = renumber(*id) {
                b = b.allow_contact(link.clone(), id);
            }
        }
        if let Some(t) = time {
            for o in &s.obstacles {
                b = b.obstacle(ObstacleArm {
                    arm: o.arm.clone(),
                    base: o.base,
                    trajectory: vec![o.configuration_at(t)],
                });
            }
        }
        b.build()
    }

    /// The ego's self-collision pairs, `None` when self-collision is off.
    pub fn self_collision_check(&self) -> Option<&SelfCollisionCheck> {
        self.scene.self_check.as_ref()
    }

    /// The counters every query of this world (and of its clones) adds to.
    pub fn counters(&self) -> &CheckCounters {
        &self.counters
    }

    /// A snapshot of the counters.
    pub fn counts(&self) -> CheckCounts {
        self.counters.snapshot()
    }

    /// The same geometry with fresh counters (for counting one planner apart from others).
    pub fn fork(&self) -> World {
        World {
            scene: Arc::clone(&self.scene),
            counters: Arc::new(CheckCounters::new()),
            discrete_view: self.discrete_view,
        }
    }

    /// The same world in the paper's discrete time model (the steps only), counting into the
    /// same counters: a cheap first search whose plan is then checked between the steps
    /// (`dynaplan_sipp::shorten` does). The world itself where it is discrete already.
    pub fn discrete_view(&self) -> World {
        World {
            scene: Arc::clone(&self.scene),
            counters: Arc::clone(&self.counters),
            discrete_view: true,
        }
    }

    /// Checks that `q` is a valid ego configuration: one finite value per degree of freedom,
    /// each within its joint's limits.
    pub fn validate(&self, q: &[f64]) -> Result<()> {
        self.scene.ego.chain().validate(q)
    }

    /// Is the ego at `q` free of collision at time step `t`? Counts one collision check.
    pub fn is_free(&self, q: &[f64], t: usize) -> Result<bool> {
        self.validate(q)?;
        self.counters.add_collision_checks(1);
        Ok(!self.collides_unchecked(q, t))
    }

    /// The collision test itself: `q` already validated, nothing counted.
    fn collides_unchecked(&self, q: &[f64], t: usize) -> bool {
        let s = &*self.scene;
        let step = t.min(s.slices.len() - 1);
        if s.fixed_links_hit[step] {
            return true;
        }
        let slice = &s.slices[step];
        let hits = |link: usize, shape: &PlacedShape<&ExactShape>| s.shape_hits(link, shape, slice);
        if let Some(check) = &s.self_check {
            return check.collides(&s.ego, q, &s.ego_frame, s.moving_from, hits);
        }
        s.ego
            .for_each_placed_shape(q, &s.ego_frame, s.moving_from, |link, shape| {
                if hits(link, &shape) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .is_break()
    }

    /// The same question as [`World::is_free`] answered by parry3d alone, pair by pair, with no
    /// bounding boxes and no specialised tests: the reference the fast path is tested against.
    /// Self-collision is not included. Counts one collision check.
    pub fn is_free_reference(&self, q: &[f64], t: usize) -> Result<bool> {
        self.validate(q)?;
        self.counters.add_collision_checks(1);
        let s = &*self.scene;
        let slice = &s.slices[t.min(s.slices.len() - 1)];
        let ego = s.ego.placed_shapes(q, &s.ego_frame);
        let hit = ego.iter().any(|(la, a)| {
            s.slice_shapes(slice)
                .filter(|&(k, l, _)| s.pair_tested(*la, Some((k, l))))
                .map(|(_, _, b)| b)
                .chain(
                    s.statics
                        .shapes
                        .iter()
                        .enumerate()
                        .filter(|&(i, _)| {
                            s.pair_tested(*la, None) && s.rules.static_rule(*la, i).is_some()
                        })
                        .map(|(_, b)| b),
                )
                .any(|b| narrow::parry_intersects(a, b))
        });
        Ok(!hit)
    }

    /// Minimum distance between the ego at `q` and every obstacle (arms at `t`, cuboids); zero
    /// when in contact. Counts one collision check. Infinite in an empty world.
    pub fn clearance(&self, q: &[f64], t: usize) -> Result<f64> {
        self.validate(q)?;
        self.counters.add_collision_checks(1);
        let s = &*self.scene;
        let slice = &s.slices[t.min(s.slices.len() - 1)];
        let mut best = f32::INFINITY;
        let _ = s
            .ego
            .for_each_placed_shape(q, &s.ego_frame, 0, |link, shape| {
                if s.pair_tested(link, None) {
                    for (i, b) in s.statics.shapes.iter().enumerate() {
                        if s.rules.static_rule(link, i).is_some() {
                            best = best.min(narrow::distance(&shape, b));
                        }
                    }
                    best = best.min(slice.distance(&shape));
                } else {
                    for (_, _, b) in s
                        .slice_shapes(slice)
                        .filter(|&(k, l, _)| s.pair_tested(link, Some((k, l))))
                    {
                        best = best.min(narrow::distance(&shape, b));
                    }
                }
                ControlFlow::Continue(())
            });
        Ok(best as f64)
    }

    /// Number of `f32` values in one obstacle token (3 per non-root obstacle link).
    pub fn token_size(&self) -> usize {
        self.scene.token_size
    }

    /// The obstacle token at time `t`: world positions of every obstacle arm's non-root link
    /// origins, concatenated over obstacle arms. Times past the trajectories are clipped.
    pub fn obstacle_tokens(&self, t: usize) -> &[f32] {
        let s = &*self.scene;
        let t = t.min(s.slices.len() - 1);
        &s.tokens[t * s.token_size..(t + 1) * s.token_size]
    }

    /// Obstacle arm `i`'s configuration at time `t` (held after its trajectory ends).
    pub fn obstacle_configuration(&self, i: usize, t: usize) -> Option<&[f64]> {
        let o = self.scene.obstacles.get(i)?;
        Some(&o.trajectory[t.min(o.trajectory.len() - 1)])
    }
}

// Worlds are shared between planner threads.
const _: () = {
    const fn is_send_sync<T: Send + Sync>() {}
    is_send_sync::<World>();
};
