//! Load a URDF (here the shipped LBR iiwa with mesh collision geometry), freeze two joints,
//! compute forward kinematics, and measure the distance between two placed copies.
//!
//! Run: `cargo run --release --example load_urdf [-- path/to/robot.urdf]`

use dynaplan::robot::{UrdfOptions, load_arm};
use dynaplan::scenario::fixtures::fixture;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(Into::into)
        .unwrap_or_else(|| fixture("robots/iiwa_description/urdf/iiwa7_mesh.urdf"));

    // `package://iiwa_description/...` is found by searching above the URDF; for your own robot
    // add `options.packages.insert("my_description", "/path/to/my_description")`.
    let mut options = UrdfOptions::default();
    if path.ends_with("iiwa7_mesh.urdf") {
        // Kuka-5DoF: hold the last two joints at zero
        options.frozen.insert("iiwa_joint_6".into(), 0.0);
        options.frozen.insert("iiwa_joint_7".into(), 0.0);
    }
    let arm = load_arm(&path, &options)?;
    println!(
        "{}: {} degrees of freedom, {} collision shapes",
        arm.name(),
        arm.dof(),
        arm.shape_count()
    );

    // forward kinematics: the world pose of every link
    let q = vec![0.3; arm.dof()];
    let poses = arm.forward_kinematics(&q, &Isometry3::identity())?;
    for (name, pose) in arm.chain().link_names().iter().zip(&poses) {
        let p = pose.translation.vector;
        println!("  {name:<14} ({:+.3}, {:+.3}, {:+.3})", p.x, p.y, p.z);
    }

    // distance between two copies, the second 0.8 m away and turned to face the first
    let other = Isometry3::from_parts(
        Translation3::new(0.8, 0.0, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI),
    );
    let d = arm.distance_to_arm(&Isometry3::identity(), &q, &arm, &other, &q)?;
    println!("distance between the two copies: {d:.4} m");
    Ok(())
}
