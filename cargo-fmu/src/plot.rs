//! `cargo fmu simulate --plot FILE.png`: each numeric output of a run over time, a panel each,
//! drawn by plotters with an embedded font (DejaVu Sans), so the picture is the same bytes on
//! every machine.

use fmu_host::simulation::Run;
use plotters::prelude::*;
use std::path::Path;

/// Height of one output's panel, px.
const PANEL: u32 = 170;
/// Width of the picture, px.
const WIDTH: u32 = 960;

/// Draws the numeric columns of `run` (Booleans as 0 and 1; text and bytes left out) into the
/// PNG `file`.
pub(crate) fn plot(run: &Run, file: &Path) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("--plot {}: {e}", file.display());
    if run.time.len() < 2 {
        return Err(fail(&"a plot needs at least two rows"));
    }
    let numeric: Vec<usize> = (0..run.names.len())
        .filter(|&k| run.columns[k].number(0).is_some())
        .collect();
    if numeric.is_empty() {
        return Err(fail(&"the run has no numeric output to plot"));
    }
    embedded_font().map_err(|e| fail(&e))?;
    let height = PANEL * numeric.len() as u32;
    let root = BitMapBackend::new(file, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let (t0, t1) = (run.time[0], run.time[run.time.len() - 1]);
    for (area, &k) in root.split_evenly((numeric.len(), 1)).iter().zip(&numeric) {
        let column = &run.columns[k];
        let points: Vec<(f64, f64)> = run
            .time
            .iter()
            .enumerate()
            .filter_map(|(row, &t)| Some((t, column.number(row)?)))
            .filter(|(_, y)| y.is_finite())
            .collect();
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, y)| {
                (lo.min(y), hi.max(y))
            });
        // A constant output gets a band around its value; any other a margin of 5 %.
        let pad = if hi > lo {
            0.05 * (hi - lo)
        } else {
            lo.abs().max(1.0) * 0.5
        };
        let (lo, hi) = if lo.is_finite() {
            (lo - pad, hi + pad)
        } else {
            (-1.0, 1.0)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .caption(
                format!("{}: {}", run.model, run.names[k]),
                ("sans-serif", 16),
            )
            .x_label_area_size(30)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| fail(&e))?;
        chart
            .draw_series(LineSeries::new(points, BLUE.stroke_width(2)))
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}

/// Registers the embedded DejaVu Sans as plotters' sans-serif, which every picture of the
/// packager is drawn with (the same bytes on every machine, whatever fonts it has).
pub(crate) fn embedded_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the embedded font does not load".to_string())
}
