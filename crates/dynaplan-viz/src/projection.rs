//! From 3-D to the page: a view is an orthographic projection onto two orthonormal axes.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

/// An orthographic view: page x along `right`, page y (up) along `up`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Label of the view.
    pub name: &'static str,
    /// World direction drawn to the right.
    pub right: Vector3<f64>,
    /// World direction drawn upwards.
    pub up: Vector3<f64>,
}

impl View {
    /// The front view: x to the right, z up.
    pub fn front() -> View {
        View {
            name: "front (x right, z up)",
            right: Vector3::x(),
            up: Vector3::z(),
        }
    }

    /// The top view: x to the right, y up.
    pub fn top() -> View {
        View {
            name: "top (x right, y up)",
            right: Vector3::x(),
            up: Vector3::y(),
        }
    }

    /// `p` on the page (y up).
    pub fn project(&self, p: &Point3<f64>) -> [f64; 2] {
        [p.coords.dot(&self.right), p.coords.dot(&self.up)]
    }
}

/// The views that show arms whose link origins over time are `groups` (one group per arm, the
/// ego first): one view in the ego's plane when the ego moves in a plane (a planar arm; the
/// obstacles are drawn projected onto that plane), else the front and the top view.
pub fn views_for(groups: &[Vec<Point3<f64>>]) -> Vec<View> {
    let Some(normal) = groups.first().and_then(|g| plane_normal(g)) else {
        return vec![View::front(), View::top()];
    };
    // in-plane axes: pick the axis nearest the world's z as "up" so that arms stand upright
    let mut up = Vector3::z() - normal * normal.dot(&Vector3::z());
    if up.norm() < 1e-6 {
        up = Vector3::y() - normal * normal.dot(&Vector3::y());
    }
    let up = up.normalize();
    let right = up.cross(&normal).normalize();
    vec![View {
        name: "the arms' plane",
        right,
        up,
    }]
}

/// The normal of the plane `points` span, if they span one (and not a line or all of space).
fn plane_normal(points: &[Point3<f64>]) -> Option<Vector3<f64>> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n;
    let covariance = points.iter().fold(Matrix3::zeros(), |s, p| {
        let d = p.coords - mean;
        s + d * d.transpose()
    }) / n;
    let eigen = SymmetricEigen::new(covariance);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let [largest, middle, smallest] = order.map(|i| eigen.eigenvalues[i]);
    (largest > 0.0 && middle > 1e-9 * largest && smallest <= 1e-12 * largest)
        .then(|| eigen.eigenvectors.column(order[2]).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_in_a_plane_get_one_view_in_that_plane() {
        // the x-z plane, slightly tilted about z
        let points: Vec<Point3<f64>> = (0..20)
            .map(|i| {
                let (a, b) = (i as f64 * 0.1, (i * 7 % 5) as f64 * 0.2);
                Point3::new(a, 0.0, b)
            })
            .collect();
        // a second arm in a parallel plane
        let other: Vec<Point3<f64>> = points.iter().map(|p| p + Vector3::y() * 0.7).collect();
        let views = views_for(&[points.clone(), other]);
        assert_eq!(views.len(), 1);
        let v = views[0];
        assert!(v.up.dot(&Vector3::z()).abs() > 0.999, "{:?}", v.up);
        assert!(v.right.dot(&Vector3::x()).abs() > 0.999, "{:?}", v.right);
        // distances within the plane are kept
        let [x0, y0] = v.project(&points[1]);
        let [x1, y1] = v.project(&points[4]);
        let page = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
        assert!((page - (points[4] - points[1]).norm()).abs() < 1e-9);
    }

    #[test]
    fn points_in_space_get_the_front_and_the_top_view() {
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        let names: Vec<_> = views_for(&[points.to_vec()])
            .iter()
            .map(|v| v.name)
            .collect();
        assert_eq!(names, ["front (x right, z up)", "top (x right, y up)"]);
    }
}
