//! Loading a serial arm from URDF (through urdf-rs): choosing the chain, resolving joint types,
//! limits, frozen and mimic joints, and reading each link's `<collision>` elements.
//!
//! Tags urdf-rs does not model (`<gazebo>`, `<transmission>`, `<safety_controller>`,
//! `<self_collision_checking>`, ...) are ignored.

mod joints;
mod mesh;
mod resolve;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

pub use resolve::PackageMap;

use crate::arm::Arm;
use crate::chain::KinematicChain;
use crate::error::{Result, RobotError};
use crate::geometry::{LinkShape, MeshMode, ShapeGeometry};

/// How to turn a URDF into an [`Arm`].
#[derive(Debug, Clone, Default)]
pub struct UrdfOptions {
    /// Directories of the packages named by `package://` URIs.
    pub packages: PackageMap,
    /// How meshes become collision shapes (convex hulls by default).
    pub mesh_mode: MeshMode,
    /// The robot's first link (default: the tree's root).
    pub root_link: Option<String>,
    /// Keep only the serial chain from the root to this link (default: the whole tree below
    /// the root, every link colliding, branches such as both gripper fingers included).
    pub tip_link: Option<String>,
    /// Movable joints to hold at a constant value (they stop being degrees of freedom).
    pub frozen: BTreeMap<String, f64>,
    /// The planning joints, when not every movable joint: the degrees of freedom are these (in
    /// link order), and every other movable, non-mimic joint is held at its `frozen` value or,
    /// without one, at the value within its limits nearest zero.
    pub planning_joints: Option<Vec<String>>,
    /// Let every revolute joint range over `[−2π, 2π]` whatever the URDF's limits say, as
    /// pybullet does (it does not enforce URDF limits, and the GNN-TE authors' iiwa problems
    /// leave them). Prismatic joints keep their limits.
    pub ignore_limits: bool,
}

/// Loads an arm from a URDF file. Relative mesh paths are resolved against the file's directory.
///
/// # Examples
///
/// ```
/// use dynaplan_robot::{UrdfOptions, load_arm};
/// use dynaplan_scenario::fixtures::fixture;
///
/// let urdf = fixture("robots/kuka_iiwa/model_capsules.urdf");
/// let iiwa = load_arm(&urdf, &UrdfOptions::default())?;
/// assert_eq!(iiwa.dof(), 7);
/// // the same arm with joint A7 frozen at 0.5 rad: six degrees of freedom
/// let options = UrdfOptions { frozen: [("lbr_iiwa_joint_7".to_string(), 0.5)].into(), ..Default::default() };
/// assert_eq!(load_arm(&urdf, &options)?.dof(), 6);
/// assert!(load_arm("no/such.urdf", &UrdfOptions::default()).is_err());
/// # Ok::<(), dynaplan_robot::RobotError>(())
/// ```
pub fn load_arm(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Arm> {
    let path = path.as_ref();
    let text = crate::limits::read_text(path, crate::limits::MAX_TEXT_BYTES)
        .map_err(|e| RobotError::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut arm = build(&text, Some(path), dir, options)?;
    arm.set_source(path.to_path_buf());
    Ok(arm)
}

/// Loads an arm from URDF text; relative mesh paths are resolved against `base_dir`.
pub fn load_arm_from_str(text: &str, base_dir: &Path, options: &UrdfOptions) -> Result<Arm> {
    build(text, None, base_dir, options)
}

/// The deepest element nesting a URDF may have. Real URDFs nest a handful of levels; the XML
/// parser behind urdf-rs recurses once per level, so a hostile file nested tens of thousands
/// deep would overflow the stack instead of failing.
pub const MAX_XML_DEPTH: usize = 64;

/// The deepest element nesting of XML `text` (comments, CDATA, declarations and processing
/// instructions skipped; self-closing elements count one level), or `None` past `limit`.
pub(crate) fn xml_depth(text: &str, limit: usize) -> Option<usize> {
    let b = text.as_bytes();
    let (mut i, mut depth, mut deepest) = (0, 0usize, 0usize);
    let skip_to = |from: usize, end: &[u8]| {
        b[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(b.len(), |p| from + p + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_to(i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            let end = skip_to(i + 1, b">");
            let self_closing = end >= 2 && b[end - 2] == b'/';
            deepest = deepest.max(depth + 1);
            if deepest > limit {
                return None;
            }
            if !self_closing {
                depth += 1;
            }
            i = end;
        }
    }
    Some(deepest)
}

fn build(text: &str, source: Option<&Path>, dir: &Path, options: &UrdfOptions) -> Result<Arm> {
    if xml_depth(text, MAX_XML_DEPTH).is_none() {
        return Err(RobotError::UrdfSyntax {
            source_path: source.map(Path::to_path_buf),
            source: format!("elements are nested more than {MAX_XML_DEPTH} deep").into(),
        });
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::UrdfSyntax {
        source_path: source.map(Path::to_path_buf),
        source: Box::new(e),
    })?;
    let chain = select_chain(&robot, options)?;
    let joints = joints::resolve_joints(&robot, &chain.joints, options)?;
    let mut mesh_cache: HashMap<(PathBuf, [u64; 3]), ShapeGeometry> = HashMap::new();
    let mut link_shapes = Vec::with_capacity(chain.links.len());
    for &li in &chain.links {
        link_shapes.push(link_collision(
            &robot.links[li],
            dir,
            options,
            &mut mesh_cache,
        )?);
    }
    let link_names = chain
        .links
        .iter()
        .map(|&i| robot.links[i].name.clone())
        .collect();
    let kin = KinematicChain::new(link_names, joints, chain.parents);
    Ok(Arm::new(robot.name.clone(), kin, link_shapes))
}

/// The chosen links in link order (parents first), the joint above each non-root link
/// (`joints[i]` is the joint above `links[i + 1]`), and each joint's parent position in `links`.
struct ChainIndices {
    links: Vec<usize>,
    joints: Vec<usize>,
    parents: Vec<usize>,
}

fn select_chain(robot: &urdf_rs::Robot, options: &UrdfOptions) -> Result<ChainIndices> {
    if robot.links.is_empty() {
        return Err(RobotError::KinematicTree("the URDF defines no link".into()));
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(RobotError::KinematicTree(format!(
                "link `{}` is defined twice",
                l.name
            )));
        }
    }
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let parent =
            *link_index
                .get(j.parent.link.as_str())
                .ok_or_else(|| RobotError::MissingLink {
                    joint: j.name.clone(),
                    role: "parent",
                    link: j.parent.link.clone(),
                })?;
        let child =
            *link_index
                .get(j.child.link.as_str())
                .ok_or_else(|| RobotError::MissingLink {
                    joint: j.name.clone(),
                    role: "child",
                    link: j.child.link.clone(),
                })?;
        if let Some(other) = parent_joint[child] {
            return Err(RobotError::KinematicTree(format!(
                "link `{}` is the child of two joints (`{}` and `{}`)",
                j.child.link, robot.joints[other].name, j.name
            )));
        }
        parent_joint[child] = Some(ji);
        children[parent].push(ji);
    }
    let root = match &options.root_link {
        Some(name) => *link_index.get(name.as_str()).ok_or_else(|| {
            RobotError::KinematicTree(format!("root link `{name}` is not defined"))
        })?,
        None => {
            let roots: Vec<usize> = (0..robot.links.len())
                .filter(|&i| parent_joint[i].is_none())
                .collect();
            match roots.as_slice() {
                [r] => *r,
                [] => {
                    return Err(RobotError::KinematicTree(
                        "every link has a parent: the joints form a cycle".into(),
                    ));
                }
                many => {
                    return Err(RobotError::KinematicTree(format!(
                        "{} links have no parent ({}); the URDF is not one tree",
                        many.len(),
                        names(robot, many)
                    )));
                }
            }
        }
    };
    let child_of = |ji: usize| link_index[robot.joints[ji].child.link.as_str()];
    let (links, joints, parents) = match &options.tip_link {
        Some(name) => {
            let tip = *link_index.get(name.as_str()).ok_or_else(|| {
                RobotError::KinematicTree(format!("tip link `{name}` is not defined"))
            })?;
            let mut links = vec![tip];
            let mut joints = Vec::new();
            let mut cur = tip;
            while cur != root {
                let Some(ji) = parent_joint[cur] else {
                    return Err(RobotError::KinematicTree(format!(
                        "tip link `{}` is not below root link `{}`",
                        robot.links[tip].name, robot.links[root].name
                    )));
                };
                joints.push(ji);
                cur = link_index[robot.joints[ji].parent.link.as_str()];
                if links.len() > robot.links.len() {
                    return Err(RobotError::KinematicTree("the joints form a cycle".into()));
                }
                links.push(cur);
            }
            links.reverse();
            joints.reverse();
            let parents = (0..joints.len()).collect();
            (links, joints, parents)
        }
        None => {
            // the whole tree below the root, depth first (children in URDF joint order)
            let mut order: Vec<(usize, Option<usize>)> = Vec::new(); // (link, joint above it)
            let mut stack = vec![(root, None)];
            let mut seen = vec![false; robot.links.len()];
            while let Some((l, ji)) = stack.pop() {
                if std::mem::replace(&mut seen[l], true) {
                    return Err(RobotError::KinematicTree("the joints form a cycle".into()));
                }
                order.push((l, ji));
                for &cj in children[l].iter().rev() {
                    stack.push((child_of(cj), Some(cj)));
                }
            }
            // links fixed to the root first (in that order), then the moving ones: the world
            // settles the links that never move once
            let mut moving = vec![false; robot.links.len()];
            for &(l, ji) in &order {
                if let Some(ji) = ji {
                    let j = &robot.joints[ji];
                    let parent = link_index[j.parent.link.as_str()];
                    let held = options.frozen.contains_key(&j.name)
                        || (j.mimic.is_none()
                            && options
                                .planning_joints
                                .as_ref()
                                .is_some_and(|names| !names.contains(&j.name)));
                    moving[l] =
                        moving[parent] || (j.joint_type != urdf_rs::JointType::Fixed && !held);
                }
            }
            let order: Vec<(usize, Option<usize>)> = order
                .iter()
                .filter(|(l, _)| !moving[*l])
                .chain(order.iter().filter(|(l, _)| moving[*l]))
                .copied()
                .collect();
            let mut position = vec![usize::MAX; robot.links.len()];
            for (i, &(l, _)) in order.iter().enumerate() {
                position[l] = i;
            }
            let links = order.iter().map(|&(l, _)| l).collect();
            let joints: Vec<usize> = order.iter().filter_map(|&(_, j)| j).collect();
            let parents = joints
                .iter()
                .map(|&ji| position[link_index[robot.joints[ji].parent.link.as_str()]])
                .collect();
            (links, joints, parents)
        }
    };
    Ok(ChainIndices {
        links,
        joints,
        parents,
    })
}

fn names(robot: &urdf_rs::Robot, links: &[usize]) -> String {
    links
        .iter()
        .map(|&i| format!("`{}`", robot.links[i].name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The pose as an isometry, `None` when a value is not finite or an offset exceeds
/// [`crate::limits::MAX_EXTENT`].
pub(super) fn pose_to_isometry(pose: &urdf_rs::Pose) -> Option<Isometry3<f64>> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    if [x, y, z, r, p, yaw].iter().any(|v| !v.is_finite())
        || ![x, y, z].iter().all(|v| crate::limits::within_extent(*v))
    {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    ))
}

/// Why an origin was refused by [`pose_to_isometry`].
pub(super) const ORIGIN_REFUSED: &str =
    "origin holds a value that is not finite or an offset beyond 100 m";

type MeshCache = HashMap<(PathBuf, [u64; 3]), ShapeGeometry>;

fn link_collision(
    link: &urdf_rs::Link,
    dir: &Path,
    options: &UrdfOptions,
    cache: &mut MeshCache,
) -> Result<Vec<LinkShape>> {
    let bad = |reason: String| RobotError::InvalidGeometry {
        link: link.name.clone(),
        reason,
    };
    let positive = |what: &str, v: f64| -> Result<f64> {
        if !(v.is_finite() && v > 0.0) {
            Err(bad(format!("{what} {v} must be a positive number")))
        } else if v > crate::limits::MAX_EXTENT {
            Err(bad(format!(
                "{what} {v} m is beyond the limit of {} m",
                crate::limits::MAX_EXTENT
            )))
        } else {
            Ok(v)
        }
    };
    let mut shapes = Vec::with_capacity(link.collision.len());
    for c in &link.collision {
        let origin = pose_to_isometry(&c.origin).ok_or_else(|| bad(ORIGIN_REFUSED.into()))?;
        let geometry = match &c.geometry {
            urdf_rs::Geometry::Sphere { radius } => ShapeGeometry::Sphere {
                radius: positive("sphere radius", *radius)?,
            },
            urdf_rs::Geometry::Capsule { radius, length } => {
                if !length.is_finite() || *length < 0.0 {
                    return Err(bad(format!("capsule length {length} must be ≥ 0")));
                }
                if *length > crate::limits::MAX_EXTENT {
                    return Err(bad(format!(
                        "capsule length {length} m is beyond the limit of {} m",
                        crate::limits::MAX_EXTENT
                    )));
                }
                ShapeGeometry::Capsule {
                    radius: positive("capsule radius", *radius)?,
                    half_length: 0.5 * length,
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => ShapeGeometry::Cylinder {
                radius: positive("cylinder radius", *radius)?,
                half_length: 0.5 * positive("cylinder length", *length)?,
            },
            urdf_rs::Geometry::Box { size } => {
                let [x, y, z] = size.0;
                ShapeGeometry::Box {
                    half_extents: Vector3::new(
                        0.5 * positive("box size x", x)?,
                        0.5 * positive("box size y", y)?,
                        0.5 * positive("box size z", z)?,
                    ),
                }
            }
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let path = options.packages.resolve(filename, dir, &link.name)?;
                if !path.is_file() {
                    return Err(RobotError::MissingMesh {
                        link: link.name.clone(),
                        uri: filename.clone(),
                        resolved: path,
                    });
                }
                let scale = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
                let key = (path.clone(), scale.map(f64::to_bits));
                match cache.get(&key) {
                    Some(g) => g.clone(),
                    None => {
                        let g =
                            mesh::load_mesh_geometry(&path, scale, options.mesh_mode, &link.name)?;
                        cache.insert(key, g.clone());
                        g
                    }
                }
            }
        };
        shapes.push(LinkShape { origin, geometry });
    }
    Ok(shapes)
}
