//! The kinematic model of a robot: a tree of links joined by revolute, prismatic and fixed
//! joints (a serial arm is the tree without branches), with frozen and mimic joints resolved,
//! and forward kinematics in `f64`.
//!
//! Link `0` is the root; joint `i` connects link [`KinematicChain::parent_link`]`(i)` (its
//! parent) to link `i + 1` (its child), and every parent comes before its children (for a serial
//! chain the parent of joint `i` is link `i`). The configuration `q` holds one value per *degree
//! of freedom*: the movable joints that are neither frozen nor mimic joints, in link order.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Result, RobotError};

/// How a joint moves its child link relative to the joint frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointMotion {
    /// Rotation about a unit axis by the joint value (radians).
    Revolute {
        /// Unit rotation axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Translation along a unit axis by the joint value (metres).
    Prismatic {
        /// Unit translation axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// No motion: the child is rigidly attached.
    Fixed,
}

/// Where a joint's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointValue {
    /// A fixed joint: there is no value.
    None,
    /// Degree of freedom number `i` of the configuration.
    Dof(usize),
    /// A movable joint frozen at a constant value (or a mimic of a frozen joint).
    Constant(f64),
    /// A mimic joint: `multiplier * q[dof] + offset`.
    Mimic {
        /// The leader's degree-of-freedom index.
        dof: usize,
        /// Factor applied to the leader's value.
        multiplier: f64,
        /// Offset added after the factor.
        offset: f64,
    },
}

/// The URDF type of a joint, as reported to users.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// A rotational joint with limits.
    Revolute,
    /// A rotational joint without limits.
    Continuous,
    /// A sliding joint.
    Prismatic,
    /// A rigid attachment.
    Fixed,
}

impl JointType {
    /// The URDF spelling of the type.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
        }
    }
}

/// One joint of the chain, connecting link `index` to link `index + 1`.
#[derive(Debug, Clone)]
pub struct ChainJoint {
    /// The joint's URDF name.
    pub name: String,
    /// The joint's URDF type.
    pub joint_type: JointType,
    /// Pose of the joint frame in the parent link's frame (`<origin>`).
    pub origin: Isometry3<f64>,
    /// How the joint moves.
    pub motion: JointMotion,
    /// Where its value comes from.
    pub value: JointValue,
    /// Lower and upper limits (continuous joints: `[-π, π]`; fixed joints: `[0, 0]`).
    pub limits: (f64, f64),
    /// The URDF's velocity limit (rad/s or m/s), `None` when it gives none (or zero).
    pub max_velocity: Option<f64>,
}

impl ChainJoint {
    /// The joint's transform (origin then motion) for a resolved joint value.
    pub fn transform(&self, value: f64) -> Isometry3<f64> {
        match self.motion {
            JointMotion::Fixed => self.origin,
            JointMotion::Revolute { axis } => {
                self.origin * UnitQuaternion::from_axis_angle(&axis, value)
            }
            JointMotion::Prismatic { axis } => {
                self.origin * Translation3::from(axis.into_inner() * value)
            }
        }
    }

    /// The joint value for configuration `q` (0 for fixed joints).
    #[inline]
    pub fn resolve(&self, q: &[f64]) -> f64 {
        match self.value {
            JointValue::None => 0.0,
            JointValue::Dof(i) => q[i],
            JointValue::Constant(v) => v,
            JointValue::Mimic {
                dof,
                multiplier,
                offset,
            } => multiplier * q[dof] + offset,
        }
    }
}

/// A degree of freedom of the chain: one entry of the configuration vector.
#[derive(Debug, Clone)]
pub struct Dof {
    /// Name of the joint it drives.
    pub joint_name: String,
    /// Index of that joint in [`KinematicChain::joints`].
    pub joint_index: usize,
    /// The joint's URDF type.
    pub joint_type: JointType,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s) from the URDF, if it gives one.
    pub max_velocity: Option<f64>,
}

impl Dof {
    /// Whether `value` lies within the limits (up to [`LIMIT_TOLERANCE`]).
    #[inline]
    pub fn admits(&self, value: f64) -> bool {
        value >= self.lower - LIMIT_TOLERANCE && value <= self.upper + LIMIT_TOLERANCE
    }
}

/// How far (radians or metres) a configuration value may lie outside a joint limit and still be
/// accepted: the rounding of interpolating between two values at the limit.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// A kinematic tree (a serial chain when it has no branches) with resolved degrees of freedom.
#[derive(Debug, Clone)]
pub struct KinematicChain {
    link_names: Vec<String>,
    joints: Vec<ChainJoint>,
    /// `joint_parent[i]`: the parent link of joint `i` (its child is link `i + 1`).
    joint_parent: Vec<usize>,
    dofs: Vec<Dof>,
}

impl KinematicChain {
    /// Builds a tree: joint `i` connects link `joint_parent[i]` (`≤ i`) to link `i + 1`;
    /// `joints.len() + 1 == link_names.len()`.
    pub(crate) fn new(
        link_names: Vec<String>,
        joints: Vec<ChainJoint>,
        joint_parent: Vec<usize>,
    ) -> Self {
        debug_assert_eq!(link_names.len(), joints.len() + 1);
        debug_assert!(joint_parent.iter().enumerate().all(|(i, &p)| p <= i));
        let dofs = joints
            .iter()
            .enumerate()
            .filter_map(|(i, j)| match j.value {
                JointValue::Dof(_) => Some(Dof {
                    joint_name: j.name.clone(),
                    joint_index: i,
                    joint_type: j.joint_type,
                    lower: j.limits.0,
                    upper: j.limits.1,
                    max_velocity: j.max_velocity,
                }),
                _ => None,
            })
            .collect();
        Self {
            link_names,
            joints,
            joint_parent,
            dofs,
        }
    }

    /// The parent link of joint `joint` (its child is link `joint + 1`).
    #[inline]
    pub fn parent_link(&self, joint: usize) -> usize {
        self.joint_parent[joint]
    }

    /// The parent link of every link (`None` for the root), in link order.
    pub fn link_parents(&self) -> Vec<Option<usize>> {
        std::iter::once(None)
            .chain(self.joint_parent.iter().map(|&p| Some(p)))
            .collect()
    }

    /// Whether the links form one chain without branches (joint `i` joins links `i`, `i + 1`).
    pub fn is_serial(&self) -> bool {
        self.joint_parent.iter().enumerate().all(|(i, &p)| p == i)
    }

    /// The joints between the root and link `link`, from the link up (joint `j` moves `link`
    /// exactly when it is on this path).
    pub fn joints_above(&self, link: usize) -> impl Iterator<Item = usize> + '_ {
        let mut cur = link;
        std::iter::from_fn(move || {
            if cur == 0 || cur >= self.link_names.len() {
                return None;
            }
            let joint = cur - 1;
            cur = self.joint_parent[joint];
            Some(joint)
        })
    }

    /// Whether link `descendant` lies below (or is) link `ancestor`.
    pub fn is_below(&self, descendant: usize, ancestor: usize) -> bool {
        if ancestor == 0 || descendant == ancestor {
            return descendant < self.link_names.len();
        }
        self.joints_above(descendant).any(|j| j + 1 == ancestor)
    }

    /// The velocity limits of the degrees of freedom (`None` where the URDF gives none).
    pub fn velocity_limits(&self) -> Vec<Option<f64>> {
        self.dofs.iter().map(|d| d.max_velocity).collect()
    }

    /// Number of degrees of freedom (length of a configuration).
    pub fn dof(&self) -> usize {
        self.dofs.len()
    }

    /// The degrees of freedom in configuration order.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// The joints in link order (joint `i`'s child is link `i + 1`).
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// Link names in link order, the root first.
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// Number of links (joints + 1).
    pub fn link_count(&self) -> usize {
        self.link_names.len()
    }

    /// Lower limits of the degrees of freedom.
    pub fn lower_limits(&self) -> Vec<f64> {
        self.dofs.iter().map(|d| d.lower).collect()
    }

    /// Upper limits of the degrees of freedom.
    pub fn upper_limits(&self) -> Vec<f64> {
        self.dofs.iter().map(|d| d.upper).collect()
    }

    /// Checks that `q` has one finite value per degree of freedom, each within its joint's
    /// limits (up to [`LIMIT_TOLERANCE`]).
    pub fn validate(&self, q: &[f64]) -> Result<()> {
        validate_configuration(q, self.dof())?;
        self.check_limits(q)
    }

    /// Checks that every value of `q` (of the right length) lies within its joint's limits.
    pub fn check_limits(&self, q: &[f64]) -> Result<()> {
        match self.dofs.iter().zip(q).position(|(d, &v)| !d.admits(v)) {
            None => Ok(()),
            Some(index) => {
                let d = &self.dofs[index];
                Err(RobotError::OutOfLimits {
                    index,
                    joint: d.joint_name.clone(),
                    value: q[index],
                    lower: d.lower,
                    upper: d.upper,
                })
            }
        }
    }

    /// Forward kinematics into a caller-owned buffer: the world pose of every link for `q` with
    /// the root at `base`. `out` must hold [`KinematicChain::link_count`] poses. No allocation.
    /// Kinematics is defined beyond the joint limits (inverse kinematics that ignores them
    /// needs it), so only the dimension and finiteness of `q` are checked here.
    pub fn forward_kinematics_into(
        &self,
        q: &[f64],
        base: &Isometry3<f64>,
        out: &mut [Isometry3<f64>],
    ) -> Result<()> {
        validate_configuration(q, self.dof())?;
        if out.len() != self.link_count() {
            return Err(RobotError::spec(
                "forward kinematics",
                format!(
                    "output buffer holds {} poses, the chain has {} links",
                    out.len(),
                    self.link_count()
                ),
            ));
        }
        out[0] = *base;
        for (i, joint) in self.joints.iter().enumerate() {
            out[i + 1] = out[self.joint_parent[i]] * joint.transform(joint.resolve(q));
        }
        Ok(())
    }

    /// Forward kinematics: the world pose of every link for `q` with the root at `base`.
    pub fn forward_kinematics(
        &self,
        q: &[f64],
        base: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>> {
        let mut out = vec![Isometry3::identity(); self.link_count()];
        self.forward_kinematics_into(q, base, &mut out)?;
        Ok(out)
    }
}

/// Checks that `q` has `dof` finite values, the shared rule of every configuration input.
pub fn validate_configuration(q: &[f64], dof: usize) -> Result<()> {
    if q.len() != dof {
        return Err(RobotError::Dimension {
            expected: dof,
            got: q.len(),
        });
    }
    if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(RobotError::NonFinite { index, value });
    }
    Ok(())
}
