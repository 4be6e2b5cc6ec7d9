//! The paper's overall-performance figure: success rate, path time ratio and collision checks
//! per planner and environment, as grouped bars (collision checks on a log scale), drawn with
//! plotters' SVG backend.

use dynaplan_eval::EvalReport;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// Why a figure cannot be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// There is nothing to draw.
    #[error("no evaluation to plot")]
    Empty,
    /// plotters failed.
    #[error("drawing the figure: {0}")]
    Drawing(String),
}

/// Bar and line colours, one per planner (cycled).
pub(crate) const COLOURS: [RGBColor; 8] = [
    RGBColor(34, 34, 34),
    RGBColor(120, 120, 120),
    RGBColor(31, 95, 191),
    RGBColor(120, 170, 230),
    RGBColor(230, 150, 40),
    RGBColor(211, 51, 51),
    RGBColor(150, 30, 30),
    RGBColor(60, 160, 80),
];

/// One metric of the figure.
struct Metric {
    title: &'static str,
    log: bool,
    value: fn(&dynaplan_eval::PlannerSummary) -> Option<f64>,
}

/// The figure for `reports` (one per environment) as an SVG document: three panels side by
/// side, one bar per planner in each environment's group. Missing values are left out.
pub fn plot_reports(reports: &[EvalReport], title: &str) -> Result<String, PlotError> {
    if reports.is_empty() {
        return Err(PlotError::Empty);
    }
    let mut planners: Vec<String> = Vec::new();
    for r in reports {
        for p in &r.order {
            if !planners.contains(p) {
                planners.push(p.clone());
            }
        }
    }
    let metrics = [
        Metric {
            title: "success rate (%)",
            log: false,
            value: |s| Some(100.0 * s.success_rate),
        },
        Metric {
            title: "path time ratio (%)",
            log: false,
            value: |s| s.path_time_ratio.map(|r| 100.0 * r),
        },
        Metric {
            title: "collision checks (mean; common successes, else own; log)",
            log: true,
            value: |s| s.collision_checks.or(s.collision_checks_own),
        },
    ];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1500, 460)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| PlotError::Drawing(e.to_string());
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 18))
            .map_err(|e| err(&e))?;
        let (top_area, legend) = root.split_vertically(400);
        let panels = top_area.split_evenly((1, 3));
        let n_env = reports.len();
        let width = 0.8 / planners.len().max(1) as f64;
        for (panel, metric) in panels.iter().zip(&metrics) {
            let values: Vec<Vec<Option<f64>>> = reports
                .iter()
                .map(|r| {
                    planners
                        .iter()
                        .map(|p| r.planners.get(p).and_then(metric.value))
                        .map(|v| v.filter(|v| v.is_finite() && (!metric.log || *v > 0.0)))
                        .collect()
                })
                .collect();
            let top = values
                .iter()
                .flatten()
                .flatten()
                .copied()
                .fold(1.0, f64::max);
            let mut chart = ChartBuilder::on(panel);
            chart
                .caption(metric.title, ("sans-serif", 14))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(55);
            let env_label = |x: &f64| {
                let i = x.floor() as usize;
                if (x - x.floor() - 0.5).abs() < 1e-6 && i < n_env {
                    reports[i].env.clone()
                } else {
                    String::new()
                }
            };
            // the bars of planner `p` in environment `e`, from `bottom`
            let bars = |bottom: f64| {
                let mut out = Vec::new();
                for (e, row) in values.iter().enumerate() {
                    for (p, v) in row.iter().enumerate() {
                        if let Some(v) = v {
                            let x0 = e as f64 + 0.1 + p as f64 * width;
                            let style = COLOURS[p % COLOURS.len()].filled();
                            out.push(Rectangle::new([(x0, bottom), (x0 + width, *v)], style));
                        }
                    }
                }
                out
            };
            if metric.log {
                let y = (1.0..top * 2.0).log_scale();
                draw_bars(&mut chart, y, n_env, &env_label, bars(1.0))?;
            } else {
                draw_bars(&mut chart, 0.0..top * 1.08, n_env, &env_label, bars(0.0))?;
            }
        }
        // the legend: one swatch per planner along the bottom
        for (p, name) in planners.iter().enumerate() {
            let x = 60 + 170 * p as i32;
            let colour = COLOURS[p % COLOURS.len()];
            legend
                .draw(&Rectangle::new([(x, 12), (x + 14, 26)], colour.filled()))
                .map_err(|e| err(&e))?;
            legend
                .draw(&Text::new(name.clone(), (x + 20, 13), ("sans-serif", 13)))
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// One panel: environments along x (labelled at their group's middle), `y` the value axis
/// (linear or log), and the bars.
fn draw_bars<DB, Y>(
    chart: &mut ChartBuilder<'_, '_, DB>,
    y: Y,
    n_env: usize,
    env_label: &dyn Fn(&f64) -> String,
    bars: Vec<Rectangle<(f64, f64)>>,
) -> Result<(), PlotError>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let err = |e: &dyn std::fmt::Display| PlotError::Drawing(e.to_string());
    let mut c = chart
        .build_cartesian_2d(0.0..n_env as f64, y)
        .map_err(|e| err(&e))?;
    c.configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * n_env + 1)
        .x_label_formatter(env_label)
        .draw()
        .map_err(|e| err(&e))?;
    c.draw_series(bars).map_err(|e| err(&e))?;
    Ok(())
}
