//! What a drawing shows of a robot and of a rigid shape: a robot as one line through its link
//! origins (a branching robot's line runs down each branch and back), a shape as the wire frame
//! of a box around it.

use dynaplan_robot::nalgebra::{Isometry3, Point3, Vector3};
use dynaplan_robot::{Arm, MovingShape, RobotError, ShapeGeometry};

/// The origins of `arm`'s link frames at `q`, placed at `base`, in the order a single line
/// draws the tree: depth first, back up after every branch but the last (a serial arm's links
/// in order, ending at its tip).
pub fn arm_line(
    arm: &Arm,
    q: &[f64],
    base: &Isometry3<f64>,
) -> Result<Vec<Point3<f64>>, RobotError> {
    let poses = arm.forward_kinematics(q, base)?;
    let origin = |l: usize| Point3::from(poses[l].translation.vector);
    let parents = arm.chain().link_parents();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); parents.len()];
    for (link, parent) in parents.iter().enumerate() {
        if let Some(p) = parent {
            children[*p].push(link);
        }
    }
    let mut out = Vec::with_capacity(2 * poses.len());
    fn walk(l: usize, children: &[Vec<usize>], out: &mut Vec<usize>) {
        out.push(l);
        let n = children[l].len();
        for (i, &c) in children[l].iter().enumerate() {
            walk(c, children, out);
            if i + 1 < n {
                out.push(l);
            }
        }
    }
    let mut order = Vec::new();
    if !poses.is_empty() {
        walk(0, &children, &mut order);
    }
    out.extend(order.into_iter().map(origin));
    Ok(out)
}

/// The eight corners of a box around `geometry` at `pose` (corner `i` has bit `k` set for the
/// positive side on axis `k`): the box itself, or the box around a ball, capsule, cylinder or
/// a mesh's bounding sphere.
pub fn shape_corners(geometry: &ShapeGeometry, pose: &Isometry3<f64>) -> [Point3<f64>; 8] {
    let (centre, half) = geometry.bounding_box();
    std::array::from_fn(|i| {
        let s = |k: usize| if i >> k & 1 == 1 { half[k] } else { -half[k] };
        pose * Point3::from(centre + Vector3::new(s(0), s(1), s(2)))
    })
}

/// Corner order of one line through all twelve edges of a box (three retraced).
const BOX_LINE: [usize; 16] = [0, 1, 3, 2, 0, 4, 5, 1, 5, 7, 3, 7, 6, 2, 6, 4];

/// A moving shape at step `t` as one line along its box's edges.
pub fn shape_line(shape: &MovingShape, t: usize) -> Vec<Point3<f64>> {
    let corners = shape_corners(&shape.geometry, &shape.pose_at(t as f64));
    BOX_LINE.iter().map(|&i| corners[i]).collect()
}
