//! Cost curves: how a measured cost grows with the size of the work, one panel per size axis
//! (roadmap vertices, horizon, obstacles, degrees of freedom), one line per planner, both axes
//! on log scales, with the growth exponent fitted to each line.

use plotters::prelude::*;

use crate::plot::{COLOURS, PlotError};

/// One panel: a cost against one size, one series per planner.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePanel {
    /// What the panel shows.
    pub title: String,
    /// The size along x.
    pub x_label: String,
    /// The cost along y.
    pub y_label: String,
    /// `(name, points)`: each point `(size, cost)`, sizes and costs positive.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// The exponent `b` of the least-squares fit `cost ≈ a · size^b` in log–log space (the slope of
/// log cost against log size); `None` with fewer than two distinct positive sizes.
pub fn fitted_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (logs.len() >= 2 && sxx > 1e-12).then(|| sxy / sxx)
}

/// The panels as an SVG document, two a row, each line labelled with its fitted exponent.
pub fn plot_curves(panels: &[CurvePanel], title: &str) -> Result<String, PlotError> {
    if panels
        .iter()
        .all(|p| p.series.iter().all(|(_, s)| s.is_empty()))
    {
        return Err(PlotError::Empty);
    }
    let rows = panels.len().div_ceil(2);
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (1200, 40 + 420 * rows as u32)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| PlotError::Drawing(e.to_string());
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 18))
            .map_err(|e| err(&e))?;
        let areas = root.split_evenly((rows, 2));
        for (area, panel) in areas.iter().zip(panels) {
            let points = panel.series.iter().flat_map(|(_, s)| s.iter());
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for &(x, y) in points.filter(|(x, y)| *x > 0.0 && *y > 0.0) {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
            if x0 > x1 {
                continue;
            }
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 14))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(
                    (x0 / 1.2..x1 * 1.2).log_scale(),
                    (y0 / 1.5..y1 * 1.5).log_scale(),
                )
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .draw()
                .map_err(|e| err(&e))?;
            for (i, (name, series)) in panel.series.iter().enumerate() {
                let colour = COLOURS[i % COLOURS.len()];
                let label = match fitted_exponent(series) {
                    Some(b) => format!("{name} (exponent {b:.2})"),
                    None => name.clone(),
                };
                chart
                    .draw_series(LineSeries::new(
                        series.iter().copied(),
                        colour.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                    });
                chart
                    .draw_series(series.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|e| err(&e))?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_exponent_of_a_power_law_is_its_power() {
        let cubic: Vec<(f64, f64)> = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|&x| (x, 3.0 * x * x * x))
            .collect();
        assert!((fitted_exponent(&cubic).unwrap() - 3.0).abs() < 1e-9);
        let flat = [(10.0, 2.0), (100.0, 2.0)];
        assert!(fitted_exponent(&flat).unwrap().abs() < 1e-12);
        assert_eq!(fitted_exponent(&[(5.0, 1.0)]), None);
        assert_eq!(fitted_exponent(&[(5.0, 1.0), (5.0, 2.0)]), None);
    }

    #[test]
    fn a_figure_has_one_line_per_series_and_their_exponents() {
        let panel = CurvePanel {
            title: "roadmap size".into(),
            x_label: "vertices".into(),
            y_label: "ms".into(),
            series: vec![
                ("sipp".into(), vec![(1e3, 1.0), (1e4, 10.0)]),
                ("lazy-sipp".into(), vec![(1e3, 0.1), (1e4, 0.2)]),
            ],
        };
        let svg = plot_curves(&[panel], "cost").unwrap();
        assert!(svg.contains("sipp (exponent 1.00)"), "{svg}");
        assert!(svg.contains("lazy-sipp (exponent 0.30)"));
        assert!(plot_curves(&[], "nothing").is_err());
    }
}
