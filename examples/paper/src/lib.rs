//! The line charts of the paper's examples (`examples/paper.rs`, `examples/damper.rs`): the
//! figures they write as PNG.

use plotters::prelude::*;
use std::error::Error;
use std::path::Path;

/// A named curve.
pub type Series = (String, Vec<(f64, f64)>);

/// Logarithmically spaced values from `lo` to `hi`.
pub fn log_space(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// One line chart with a legend; `log_x` puts the abscissa on a log scale.
pub fn line_chart(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    log_x: bool,
    series: &[Series],
) -> Result<(), Box<dyn Error>> {
    let points = series.iter().flat_map(|(_, p)| p.iter());
    let (x_min, x_max, y_min, y_max) = points.fold(
        (f64::MAX, f64::MIN, f64::MAX, 0.0f64),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70);
    // Start the ordinate at zero unless the curves live in a narrow band far from it.
    let y_low = if y_min > 0.5 * y_max {
        0.95 * y_min
    } else {
        0.0
    };
    let y_range = y_low..y_max * 1.05;
    let style = |i: usize| Palette99::pick(i).stroke_width(2);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw()?;
            for (i, (name, pts)) in series.iter().enumerate() {
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), style(i)))?
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style(i)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }};
    }
    if log_x {
        draw!(builder.build_cartesian_2d((x_min..x_max).log_scale(), y_range)?);
    } else {
        draw!(builder.build_cartesian_2d(x_min..x_max, y_range)?);
    }
    root.present()?;
    println!("  wrote {}", path.display());
    Ok(())
}
