//! Line charts as SVG (plotters), for the experiment's figures.

use plotters::prelude::*;

/// One line: a name, its (x, y) points and, optionally, an error bar per
/// point: how far it reaches below and above (± an sd, or a quartile range).
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub errors: Vec<(f64, f64)>,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            errors: Vec::new(),
        }
    }
}

/// An SVG line chart of `series`; the axes fit the data.
pub fn line_chart(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> String {
    let mut svg = String::new();
    // Every point with its error bar's ends, so the axes fit the bars too.
    let points = || {
        series.iter().flat_map(|s| {
            s.points.iter().enumerate().flat_map(|(k, &(x, y))| {
                let (below, above) = s.errors.get(k).copied().unwrap_or((0.0, 0.0));
                [(x, y - below), (x, y + above)]
            })
        })
    };
    let (mut x0, mut x1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| {
        (a.min(x), b.max(x))
    });
    let (mut y0, mut y1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, y)| {
        (a.min(y), b.max(y))
    });
    if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) {
        (x0, x1) = (x0.min(0.0) - 0.5, x1.max(0.0) + 0.5);
    }
    if y0.partial_cmp(&y1) != Some(std::cmp::Ordering::Less) {
        (y0, y1) = (y0.min(0.0) - 0.5, y1.max(0.0) + 0.5);
    }
    let pad = (y1 - y0) * 0.05;
    if let Err(e) = draw(
        &mut svg,
        title,
        x_label,
        y_label,
        series,
        (x0, x1),
        (y0 - pad, y1 + pad),
    ) {
        return format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><text x=\"10\" y=\"20\">plot failed: {e}</text></svg>"
        );
    }
    svg
}

fn draw(
    svg: &mut String,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (760, 460)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        chart.draw_series(
            s.points
                .iter()
                .zip(&s.errors)
                .filter(|(_, e)| e.0 > 0.0 || e.1 > 0.0)
                .map(|(&(x, y), &(below, above))| {
                    ErrorBar::new_vertical(x, y - below, y, y + above, color.stroke_width(1), 6)
                }),
        )?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()?;
    root.present()?;
    Ok(())
}
