//! `dynaplan robot inspect` and `dynaplan robot distance`.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use dynaplan_robot::pose::{parse_list, parse_pose_xyz_quat};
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
    /// First link of the chain (default: the URDF's root).
    #[arg(long)]
    root: Option<String>,
    /// Last link of the chain (default: the only leaf).
    #[arg(long)]
    tip: Option<String>,
    /// Use exact triangle meshes instead of convex hulls.
    #[arg(long)]
    trimesh: bool,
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
            frozen: parse_frozen(&self.frozen)?,
        };
        Ok(load_arm(&self.urdf, &options)?)
    }
}

/// Arguments of `dynaplan robot inspect`.
#[derive(Args)]
pub struct InspectArgs {
    #[command(flatten)]
    load: LoadArgs,
    /// Configuration as comma-separated values (default: zeros).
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
}

#[derive(Serialize)]
struct LinkReport {
    name: String,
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
        None => vec![0.0; arm.dof()],
    };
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
            })
            .collect(),
        links: arm
            .chain()
            .link_names()
            .iter()
            .zip(&poses)
            .zip(arm.link_shapes())
            .map(|((name, pose), shapes)| {
                let t = pose.translation.vector;
                let r = pose.rotation.quaternion();
                LinkReport {
                    name: name.clone(),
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
    #[arg(long, allow_hyphen_values = true)]
    base_a: String,
    /// Configuration of copy A (comma-separated).
    #[arg(long, allow_hyphen_values = true)]
    q_a: String,
    /// Base pose of copy B: "x y z qx qy qz qw".
    #[arg(long, allow_hyphen_values = true)]
    base_b: String,
    /// Configuration of copy B (comma-separated).
    #[arg(long, allow_hyphen_values = true)]
    q_b: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct DistanceReport {
    distance: f64,
    in_collision: bool,
}

fn distance(args: DistanceArgs) -> CmdResult {
    let arm = args.load.load()?;
    let base_a = parse_pose_xyz_quat(&args.base_a)?;
    let base_b = parse_pose_xyz_quat(&args.base_b)?;
    let q_a = parse_list(&args.q_a)?;
    let q_b = parse_list(&args.q_b)?;
    let d = arm.distance_to_arm(&base_a, &q_a, &arm, &base_b, &q_b)?;
    let report = DistanceReport {
        distance: d,
        in_collision: d <= 0.0,
    };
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

/// Runs a robot subcommand.
pub fn run(cmd: RobotCommand) -> CmdResult {
    match cmd {
        RobotCommand::Inspect(a) => inspect(a),
        RobotCommand::Distance(a) => distance(a),
    }
}
