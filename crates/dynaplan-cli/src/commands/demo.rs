//! `dynaplan demo`: inspect a shipped robot and check a shipped scene.

use clap::Args;
use dynaplan_robot::fixtures::fixture;
use dynaplan_robot::{UrdfOptions, load_arm};
use nalgebra::Isometry3;

use super::scene::{check_scene, print_report};
use super::{CmdResult, outln};

/// Arguments of `dynaplan demo`.
#[derive(Args)]
pub struct DemoArgs {}

/// Runs the demo.
pub fn run(_args: DemoArgs) -> CmdResult {
    for urdf in [
        "robots/planar_2dof/planar_2dof.urdf",
        "robots/iiwa_description/urdf/iiwa7.urdf",
    ] {
        let path = fixture(urdf);
        let arm = load_arm(&path, &UrdfOptions::default())?;
        let poses = arm.forward_kinematics(&vec![0.0; arm.dof()], &Isometry3::identity())?;
        let tip = poses.last().expect("a chain has a link").translation.vector;
        outln!(
            "robot `{}` ({}): {} DoF, {} links, {} collision shapes, tip at q = 0: ({:.3}, {:.3}, {:.3})",
            arm.name(),
            path.display(),
            arm.dof(),
            arm.chain().link_count(),
            arm.shape_count(),
            tip.x,
            tip.y,
            tip.z
        );
    }
    for scene in ["scenes/2arms_crossing.toml", "scenes/kuka7_cuboids.toml"] {
        let path = fixture(scene);
        outln!("\nscene {}:", path.display());
        print_report(&check_scene(&path)?)?;
    }
    Ok(())
}
