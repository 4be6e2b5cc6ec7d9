//! The command line's forms of numbers and poses: lists of numbers separated by commas or spaces,
//! each a float or an expression (`1/19`, `-pi/2`), and poses as `"x y z qx qy qz qw"`.

use dynaplan_robot::RobotError;
use dynaplan_robot::nalgebra::Isometry3;
use dynaplan_scenario::pose::{PoseSpec, parse_scalar};

/// Parses `"x y z qx qy qz qw"` (spaces or commas), the command-line pose form.
pub fn parse_pose_xyz_quat(text: &str) -> Result<Isometry3<f64>, RobotError> {
    let values: Vec<f64> = parse_list(text)?;
    let [x, y, z, qx, qy, qz, qw] = values[..] else {
        return Err(RobotError::spec(
            "pose",
            format!(
                "`{text}` has {} numbers; expected 7: x y z qx qy qz qw",
                values.len()
            ),
        ));
    };
    PoseSpec {
        xyz: [x, y, z],
        rpy: [0.0; 3],
        quat_xyzw: Some([qx, qy, qz, qw]),
    }
    .to_isometry()
}

/// Parses a list of numbers separated by commas and/or spaces; each may be an expression.
pub fn parse_list(text: &str) -> Result<Vec<f64>, RobotError> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(parse_scalar)
        .collect()
}
