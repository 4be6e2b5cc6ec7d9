//! The drawing: one panel per snapshot time and view, all panels at one scale.

use std::fmt::Write as _;

use dynaplan_core::{Plan, Roadmap};
use dynaplan_robot::{RobotError, World};
use nalgebra::{Point3, Rotation3, Vector3};

use crate::projection::{View, views_for};
use crate::timeline::{Snapshot, Timeline};

/// Why a plan cannot be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The plan has no waypoint.
    #[error("the plan is empty")]
    EmptyPlan,
    /// A configuration of the plan or an obstacle does not fit its arm.
    #[error(transparent)]
    Robot(#[from] RobotError),
}

/// How to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Snapshots at evenly spaced steps from the start to the arrival (at least 2).
    pub snapshots: usize,
    /// Width and height of one panel in pixels.
    pub panel_px: f64,
    /// A title line above the panels.
    pub title: String,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            snapshots: 6,
            panel_px: 220.0,
            title: String::new(),
        }
    }
}

/// The eight corners of each cuboid, then of the box around each static shape.
fn cuboid_corners(world: &World) -> Vec<[Point3<f64>; 8]> {
    world
        .cuboids()
        .iter()
        .map(|c| {
            let r = Rotation3::from_euler_angles(c.rpy[0], c.rpy[1], c.rpy[2]);
            let centre = Vector3::from(c.center);
            let h = c.half_extents;
            std::array::from_fn(|i| {
                let s = |bit: usize, k: usize| if i >> bit & 1 == 1 { h[k] } else { -h[k] };
                Point3::from(centre + r * Vector3::new(s(0, 0), s(1, 1), s(2, 2)))
            })
        })
        .chain(
            world
                .shapes()
                .iter()
                .filter(|m| !m.moves())
                .map(|m| crate::outline::shape_corners(&m.geometry, &m.pose_at(0.0))),
        )
        .collect()
}

/// Page coordinates of a view: world → pixels inside a panel at `(ox, oy)`.
pub(crate) struct Frame {
    min: [f64; 2],
    scale: f64,
    margin: f64,
    height: f64,
}

impl Frame {
    pub(crate) fn px(&self, view: &View, p: &Point3<f64>, ox: f64, oy: f64) -> (f64, f64) {
        let [x, y] = view.project(p);
        (
            ox + self.margin + (x - self.min[0]) * self.scale,
            oy + self.height - self.margin - (y - self.min[1]) * self.scale,
        )
    }
}

fn polyline(out: &mut String, points: &[(f64, f64)], class: &str) {
    let pts: Vec<String> = points
        .iter()
        .map(|(x, y)| format!("{x:.1},{y:.1}"))
        .collect();
    let _ = writeln!(
        out,
        r#"<polyline class="{class}" points="{}"/>"#,
        pts.join(" ")
    );
}

/// Everything a picture needs: every step of the plan, the views and the cuboids.
pub(crate) struct Scene {
    /// The plan's first step.
    pub start: usize,
    /// Each step from the start to the arrival.
    pub steps: Vec<Snapshot>,
    /// The views to draw.
    pub views: Vec<View>,
    /// Corners of each cuboid.
    pub cuboids: Vec<[Point3<f64>; 8]>,
}

impl Scene {
    pub(crate) fn new(world: &World, roadmap: &Roadmap, plan: &Plan) -> Result<Scene, RenderError> {
        if plan.waypoints.is_empty() {
            return Err(RenderError::EmptyPlan);
        }
        let timeline = Timeline::new(world, roadmap, plan);
        let (start, end) = timeline.span();
        let steps: Vec<Snapshot> = (start..=end)
            .map(|t| timeline.at(t))
            .collect::<Result<_, _>>()?;
        let mut groups = vec![steps.iter().flat_map(|s| s.ego.iter().copied()).collect()];
        for i in 0..steps[0].obstacles.len() {
            groups.push(
                steps
                    .iter()
                    .flat_map(|s| s.obstacles[i].iter().copied())
                    .collect(),
            );
        }
        Ok(Scene {
            start,
            views: views_for(&groups),
            cuboids: cuboid_corners(world),
            steps,
        })
    }

    /// The pixel frame of `view` for panels of `size` pixels: every arm point over the plan
    /// and every cuboid corner fits.
    pub(crate) fn frame(&self, view: &View, size: f64) -> Frame {
        let all: Vec<[f64; 2]> = self
            .steps
            .iter()
            .flat_map(|s| s.ego.iter().chain(s.obstacles.iter().flatten()))
            .chain(self.cuboids.iter().flatten())
            .map(|p| view.project(p))
            .collect();
        let lo = |k: usize| all.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
        let hi = |k: usize| all.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
        let span = (hi(0) - lo(0)).max(hi(1) - lo(1)).max(1e-9);
        let margin = 10.0;
        Frame {
            min: [lo(0), lo(1)],
            scale: (size - 2.0 * margin) / span,
            margin,
            height: size,
        }
    }
}

/// An SVG picture of `plan` on `roadmap` in `world`: a row of snapshots per view.
pub fn render_svg(
    world: &World,
    roadmap: &Roadmap,
    plan: &Plan,
    options: &RenderOptions,
) -> Result<String, RenderError> {
    let scene = Scene::new(world, roadmap, plan)?;
    let (start, steps, views, cuboids) = (scene.start, &scene.steps, &scene.views, &scene.cuboids);
    let end = start + steps.len() - 1;
    let n = options.snapshots.max(2);
    let times: Vec<usize> = (0..n)
        .map(|i| start + (end - start) * i / (n - 1))
        .collect();
    let size = options.panel_px;
    let title_h = 28.0;
    let label_h = 18.0;
    let width = size * n as f64;
    let height = title_h + (size + label_h) * views.len() as f64;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}">"#
    );
    out.push_str(
        "<style>.ego{fill:none;stroke:#222;stroke-width:3;stroke-linejoin:round}\
         .obstacle{fill:none;stroke:#1f5fbf;stroke-width:3;stroke-linejoin:round}\
         .trace{fill:none;stroke:#d33;stroke-width:1;stroke-dasharray:3 2}\
         .cuboid{fill:none;stroke:#888;stroke-width:1}\
         text{font-family:sans-serif;font-size:12px}</style>\n",
    );
    let _ = writeln!(
        out,
        r#"<text x="6" y="18" font-size="14">{}</text>"#,
        escape(&options.title)
    );
    for (row, view) in views.iter().enumerate() {
        let frame = scene.frame(view, size);
        let oy = title_h + row as f64 * (size + label_h);
        for (col, &t) in times.iter().enumerate() {
            let ox = col as f64 * size;
            let snap = &steps[t - start];
            let _ = writeln!(
                out,
                r#"<g class="snapshot" data-time="{t}" data-view="{}">"#,
                view.name
            );
            let _ = writeln!(
                out,
                r##"<rect x="{ox:.1}" y="{oy:.1}" width="{size:.1}" height="{size:.1}" fill="none" stroke="#ccc"/>"##
            );
            for corners in cuboids {
                for (a, b) in CUBE_EDGES {
                    let p = [
                        frame.px(view, &corners[a], ox, oy),
                        frame.px(view, &corners[b], ox, oy),
                    ];
                    polyline(&mut out, &p, "cuboid");
                }
            }
            let trace: Vec<(f64, f64)> = steps[..=t - start]
                .iter()
                .filter_map(|s| s.ego.last())
                .map(|p| frame.px(view, p, ox, oy))
                .collect();
            polyline(&mut out, &trace, "trace");
            for obstacle in &snap.obstacles {
                let p: Vec<_> = obstacle.iter().map(|p| frame.px(view, p, ox, oy)).collect();
                polyline(&mut out, &p, "obstacle");
            }
            let ego: Vec<_> = snap.ego.iter().map(|p| frame.px(view, p, ox, oy)).collect();
            polyline(&mut out, &ego, "ego");
            if let Some((x, y)) = ego.last() {
                let _ = writeln!(
                    out,
                    r##"<circle class="tip" cx="{x:.1}" cy="{y:.1}" r="4" fill="#d33"/>"##
                );
            }
            let _ = writeln!(
                out,
                r#"<text x="{:.1}" y="{:.1}">t = {t}{}</text>"#,
                ox + 6.0,
                oy + size + 13.0,
                if col == 0 {
                    format!(" ({})", view.name)
                } else {
                    String::new()
                }
            );
            out.push_str("</g>\n");
        }
    }
    out.push_str("</svg>\n");
    Ok(out)
}

/// Corner pairs of a cube's twelve edges (corner `i` has bit k set for +half-extent on axis k).
pub(crate) const CUBE_EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// `text` safe inside an SVG text element.
pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
