//! `dynaplan robot inspect`, `dynaplan robot distance` and `dynaplan robot ik`.

use std::path::PathBuf;

use super::numbers::{parse_list, parse_pose_xyz_quat};
use clap::{Args, Subcommand};
use dynaplan_robot::{MeshMode, PackageMap, UrdfOptions, load_arm};
use nalgebra::Isometry3;
use serde::Serialize;

use super::{CmdResult, outln, parse_frozen, print_json};

/// The robot subcommands.
#[derive(Subcommand)]
pub enum RobotCommand {
    /// Joints, limits and the world pose of every link at a configuration.
    Inspect(InspectArgs),
    /// Minimum distance between two placed copies of an arm.
    Distance(DistanceArgs),
    /// Inverse kinematics: a configuration that puts a link's origin at a position.
    Ik(IkArgs),
    /// The automatic self-collision allow list (adjacent, default, always and never-colliding
    /// link pairs, as MoveIt's setup assistant), written as SRDF.
    AllowedCollisions(AllowedCollisionsArgs),
}

/// Arguments of `dynaplan robot allowed-collisions`.
#[derive(Args)]
pub struct AllowedCollisionsArgs {
    #[command(flatten)]
    load: LoadArgs,
    /// Random configurations sampled within the limits.
    #[arg(long, default_value_t = 10_000)]
    samples: usize,
    /// Seed of the samples.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the SRDF here instead of printing it.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn allowed_collisions(args: AllowedCollisionsArgs) -> CmdResult {
    let arm = args.load.load()?;
    let config = dynaplan_robot::AllowListConfig {
        samples: args.samples,
        seed: args.seed,
        ..Default::default()
    };
    let list = dynaplan_robot::AllowedCollisions::generate(&arm, &config);
    let srdf = list.to_srdf(arm.name());
    let mut counts = std::collections::BTreeMap::new();
    for (_, _, reason) in list.iter() {
        *counts.entry(reason.as_str()).or_insert(0usize) += 1;
    }
    let summary = counts
        .iter()
        .map(|(r, n)| format!("{n} {r}"))
        .collect::<Vec<_>>()
        .join(", ");
    match &args.out {
        Some(path) => {
            super::output::write_file(path, srdf.as_bytes())?;
            outln!(
                "{} allowed pairs ({summary}) over {} samples -> {}",
                list.len(),
                args.samples,
                path.display()
            );
        }
        None => {
            print!("{srdf}");
            eprintln!("{} allowed pairs ({summary})", list.len());
        }
    }
    Ok(())
}

/// How to load the URDF (shared by the robot subcommands).
#[derive(Args)]
pub struct LoadArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// Directory of a `package://` package, as NAME=DIR (repeatable).
    #[arg(long = "package", value_name = "NAME=DIR")]
    packages: Vec<String>,
    /// Freeze a joint at a value, as JOINT=VALUE (repeatable).
    #[arg(long = "freeze", value_name = "JOINT=VALUE")]
    frozen: Vec<String>,
    /// The robot's first link (default: the URDF's root).
    #[arg(long)]
    root: Option<String>,
    /// Keep only the chain from the root to this link (default: the whole tree).
    #[arg(long)]
    tip: Option<String>,
    /// Plan only these joints, comma-separated (default: every movable joint that is neither
    /// frozen nor a mimic joint); the others are held at their --freeze value or nearest zero.
    #[arg(long, value_delimiter = ',', value_name = "JOINTS")]
    planning_joints: Option<Vec<String>>,
    /// Use exact triangle meshes instead of convex hulls.
    #[arg(long)]
    trimesh: bool,
    /// Revolute joints range over [-2pi, 2pi] whatever the URDF's limits say (as pybullet).
    #[arg(long)]
    ignore_limits: bool,
}

impl LoadArgs {
    fn load(&self) -> Result<dynaplan_robot::Arm, Box<dyn std::error::Error>> {
        let mut packages = PackageMap::new();
        for p in &self.packages {
            packages.insert_spec(p)?;
        }
        let options = UrdfOptions {
            packages,
            mesh_mode: if self.trimesh {
                MeshMode::TriMesh
            } else {
                MeshMode::ConvexHull
            },
            root_link: self.root.clone(),
            tip_link: self.tip.clone(),
            planning_joints: self.planning_joints.clone(),
            frozen: parse_frozen(&self.frozen)?,
            ignore_limits: self.ignore_limits,
        };
        Ok(load_arm(&self.urdf, &options)?)
    }
}

/// Arguments of `dynaplan robot inspect`.
#[derive(Args)]
pub struct InspectArgs {
    #[command(flatten)]
    load: LoadArgs,
    /// Configuration as comma-separated values (default: zero, or the middle of limits that
    /// exclude zero).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JointReport {
    name: String,
    #[serde(rename = "type")]
    joint_type: &'static str,
    lower: f64,
    upper: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_velocity: Option<f64>,
}

#[derive(Serialize)]
struct LinkReport {
    name: String,
    /// The parent link (`None` for the root).
    parent: Option<String>,
    position: [f64; 3],
    quaternion_xyzw: [f64; 4],
    shapes: Vec<String>,
}

#[derive(Serialize)]
struct InspectReport {
    name: String,
    dof: usize,
    joints: Vec<JointReport>,
    links: Vec<LinkReport>,
}

fn inspect(args: InspectArgs) -> CmdResult {
    let arm = args.load.load()?;
    let q = match &args.q {
        Some(text) => parse_list(text)?,
        None => arm.default_configuration(),
    };
    arm.chain().validate(&q)?;
    let poses = arm.forward_kinematics(&q, &Isometry3::identity())?;
    let report = InspectReport {
        name: arm.name().to_string(),
        dof: arm.dof(),
        joints: arm
            .chain()
            .dofs()
            .iter()
            .map(|d| JointReport {
                name: d.joint_name.clone(),
                joint_type: d.joint_type.as_str(),
                lower: d.lower,
                upper: d.upper,
                max_velocity: d.max_velocity,
            })
            .collect(),
        links: arm
            .chain()
            .link_names()
            .iter()
            .zip(&poses)
            .zip(arm.link_shapes())
            .zip(arm.chain().link_parents())
            .map(|(((name, pose), shapes), parent)| {
                let t = pose.translation.vector;
                let r = pose.rotation.quaternion();
                LinkReport {
                    name: name.clone(),
                    parent: parent.map(|p| arm.chain().link_names()[p].clone()),
                    position: [t.x, t.y, t.z],
                    quaternion_xyzw: [r.i, r.j, r.k, r.w],
                    shapes: shapes
                        .iter()
                        .map(|s| s.geometry.kind_name().to_string())
                        .collect(),
                }
            })
            .collect(),
    };
    if args.json {
        return print_json(&report);
    }
    outln!("robot `{}`: {} degrees of freedom", report.name, report.dof);
    for j in &report.joints {
        outln!(
            "  joint {:<16} {:<10} [{:.4}, {:.4}]",
            j.name,
            j.joint_type,
            j.lower,
            j.upper
        );
    }
    outln!("link poses at q = {q:?}:");
    for l in &report.links {
        outln!(
            "  {:<16} at ({:+.4}, {:+.4}, {:+.4})  shapes: {}",
            l.name,
            l.position[0],
            l.position[1],
            l.position[2],
            if l.shapes.is_empty() {
                "none".to_string()
            } else {
                l.shapes.join(", ")
            }
        );
    }
    Ok(())
}

/// Arguments of `dynaplan robot distance`.
#[derive(Args)]
pub struct DistanceArgs {
    #[command(flatten)]
    load: LoadArgs,
    /// Base pose of copy A: "x y z qx qy qz qw".
    #[arg(long, allow_hyphen_values = true, required_unless_present = "pairs")]
    base_a: Option<String>,
    /// Configuration of copy A (comma-separated).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "pairs")]
    q_a: Option<String>,
    /// Base pose of copy B: "x y z qx qy qz qw".
    #[arg(long, allow_hyphen_values = true, required_unless_present = "pairs")]
    base_b: Option<String>,
    /// Configuration of copy B (comma-separated).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "pairs")]
    q_b: Option<String>,
    /// Many placements at once: a JSON array of `{"base_a": [x, y, z, qx, qy, qz, qw], "q_a":
    /// [...], "base_b": [...], "q_b": [...]}`; prints one report per entry.
    #[arg(long, conflicts_with_all = ["base_a", "q_a", "base_b", "q_b"])]
    pairs: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct DistanceReport {
    distance: f64,
    in_collision: bool,
}

/// One entry of a `--pairs` file.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PlacedPair {
    base_a: [f64; 7],
    q_a: Vec<f64>,
    base_b: [f64; 7],
    q_b: Vec<f64>,
}

fn pose7(p: &[f64; 7]) -> Result<Isometry3<f64>, Box<dyn std::error::Error>> {
    let [x, y, z, qx, qy, qz, qw] = *p;
    Ok(dynaplan_scenario::pose::PoseSpec {
        xyz: [x, y, z],
        rpy: [0.0; 3],
        quat_xyzw: Some([qx, qy, qz, qw]),
    }
    .to_isometry()?)
}

fn pair_report(
    arm: &dynaplan_robot::Arm,
    base_a: &Isometry3<f64>,
    q_a: &[f64],
    base_b: &Isometry3<f64>,
    q_b: &[f64],
) -> Result<DistanceReport, Box<dyn std::error::Error>> {
    Ok(DistanceReport {
        distance: arm.distance_to_arm(base_a, q_a, arm, base_b, q_b)?,
        in_collision: arm.intersects_arm(base_a, q_a, arm, base_b, q_b)?,
    })
}

fn distance(args: DistanceArgs) -> CmdResult {
    let arm = args.load.load()?;
    if let Some(path) = &args.pairs {
        let pairs: Vec<PlacedPair> = super::read_json(path, "a JSON array of placed pairs")?;
        let mut reports = Vec::with_capacity(pairs.len());
        for (i, p) in pairs.iter().enumerate() {
            let r = pair_report(&arm, &pose7(&p.base_a)?, &p.q_a, &pose7(&p.base_b)?, &p.q_b)
                .map_err(|e| format!("{} entry {i}: {e}", path.display()))?;
            reports.push(r);
        }
        if args.json {
            return print_json(&reports);
        }
        for (i, r) in reports.iter().enumerate() {
            outln!(
                "{i}: distance {:.6} m, in collision: {}",
                r.distance,
                r.in_collision
            );
        }
        return Ok(());
    }
    let text = |v: &Option<String>| v.clone().unwrap_or_default();
    let base_a = parse_pose_xyz_quat(&text(&args.base_a))?;
    let base_b = parse_pose_xyz_quat(&text(&args.base_b))?;
    let q_a = parse_list(&text(&args.q_a))?;
    let q_b = parse_list(&text(&args.q_b))?;
    let report = pair_report(&arm, &base_a, &q_a, &base_b, &q_b)?;
    if args.json {
        return print_json(&report);
    }
    outln!(
        "distance {:.6} m ({})",
        report.distance,
        if report.in_collision {
            "in collision"
        } else {
            "free"
        }
    );
    Ok(())
}

/// Arguments of `dynaplan robot ik`.
#[derive(Args)]
pub struct IkArgs {
    #[command(flatten)]
    load: LoadArgs,
    /// The link whose origin is placed (default: the chain's last link).
    #[arg(long)]
    link: Option<String>,
    /// Target position in the world frame: "x,y,z".
    #[arg(long, allow_hyphen_values = true)]
    target: String,
    /// Base pose of the arm: "x y z qx qy qz qw" (default: identity).
    #[arg(long, allow_hyphen_values = true)]
    base: Option<String>,
    /// Seed configuration (comma-separated; default: zeros).
    #[arg(long, allow_hyphen_values = true)]
    seed: Option<String>,
    /// Run pybullet's calculateInverseKinematics (20 fixed-damping steps, no limits) instead of
    /// the converging solver within the limits.
    #[arg(long)]
    pybullet: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct IkReport {
    q: Vec<f64>,
    error: f64,
    iterations: usize,
    converged: bool,
}

fn ik(args: IkArgs) -> CmdResult {
    let arm = args.load.load()?;
    let link = match &args.link {
        Some(name) => arm.chain().link_index(name).ok_or_else(|| {
            format!(
                "link `{name}` is not in the chain (links: {})",
                arm.chain().link_names().join(", ")
            )
        })?,
        None => arm.chain().link_count() - 1,
    };
    let t = parse_list(&args.target)?;
    let [x, y, z] = t[..] else {
        return Err(format!("--target `{}` needs 3 numbers: x,y,z", args.target).into());
    };
    let base = match &args.base {
        Some(b) => parse_pose_xyz_quat(b)?,
        None => Isometry3::identity(),
    };
    let seed = match &args.seed {
        Some(text) => parse_list(text)?,
        None => vec![0.0; arm.dof()],
    };
    let config = if args.pybullet {
        dynaplan_robot::IkMethod::pybullet()
    } else {
        dynaplan_robot::IkConfig::default()
    };
    let s = dynaplan_robot::solve_position(
        arm.chain(),
        &base,
        link,
        &nalgebra::Point3::new(x, y, z),
        &seed,
        &config,
    )?;
    let report = IkReport {
        q: s.q,
        error: s.error,
        iterations: s.iterations,
        converged: s.converged,
    };
    if args.json {
        return print_json(&report);
    }
    outln!(
        "q = {:?}\n{} m from the target after {} iterations ({})",
        report.q,
        report.error,
        report.iterations,
        if report.converged {
            "reached"
        } else {
            "not reached"
        }
    );
    Ok(())
}

/// Runs a robot subcommand.
pub fn run(cmd: RobotCommand) -> CmdResult {
    match cmd {
        RobotCommand::Inspect(a) => inspect(a),
        RobotCommand::Distance(a) => distance(a),
        RobotCommand::Ik(a) => ik(a),
        RobotCommand::AllowedCollisions(a) => allowed_collisions(a),
    }
}
