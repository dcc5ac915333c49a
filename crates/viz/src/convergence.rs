//! `convergence.png`: the objective and the primal infeasibility at every
//! solver iteration, on log scales, one series per safe-mode round.
//!
//! The x axis counts iterations over all rounds (round `r` starts where
//! round `r - 1` ended), so the rounds follow each other left to right.
//! The objective is on a log scale when every value is positive, otherwise
//! linear (said in the panel's title); infeasibilities of exactly zero are
//! drawn at the bottom of the axis.

use crate::draw::{self, BLACK_RGB, text};
use crate::error::{Result, VizError};
use crate::{RenderOptions, encode_png};
use mott_trajopt::SolveReport;
use mott_trajopt::report::IterationJson;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

const ARTIFACT: &str = "convergence.png";

/// Colours of the rounds, in order (then repeated).
const ROUND_COLORS: [RGBColor; 6] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
];

/// The colour of round `r`.
pub fn round_color(r: usize) -> RGBColor {
    ROUND_COLORS[r % ROUND_COLORS.len()]
}

/// Render the convergence plot as PNG bytes.
pub fn convergence_png(report: &SolveReport, options: &RenderOptions) -> Result<Vec<u8>> {
    let (w, h, rgb) = convergence_rgb(report, options)?;
    encode_png(w, h, &rgb, ARTIFACT)
}

/// Render the convergence plot to `path`.
pub fn write_convergence(
    report: &SolveReport,
    path: &std::path::Path,
    options: &RenderOptions,
) -> Result<()> {
    let bytes = convergence_png(report, options)?;
    crate::write_file(path, &bytes)
}

/// One round's points: (global iteration, value).
type Series = Vec<(usize, Vec<(f64, f64)>)>;

/// Split the log into rounds with a global x coordinate.
fn series(log: &[IterationJson], value: impl Fn(&IterationJson) -> f64) -> Series {
    let mut out: Series = Vec::new();
    let mut offset = 0usize;
    let mut last_round = None;
    let mut last_x = 0usize;
    for it in log {
        if last_round != Some(it.round) {
            if last_round.is_some() {
                offset = last_x + 1;
            }
            last_round = Some(it.round);
            out.push((it.round, Vec::new()));
        }
        let x = offset + it.iteration;
        last_x = last_x.max(x);
        let v = value(it);
        if v.is_finite() {
            if let Some(s) = out.last_mut() {
                s.1.push((x as f64, v));
            }
        }
    }
    out
}

/// Render the convergence plot as `(width, height, RGB8 pixels)`.
pub fn convergence_rgb(
    report: &SolveReport,
    _options: &RenderOptions,
) -> Result<(u32, u32, Vec<u8>)> {
    draw::ensure_font()?;
    let (w, h) = (1400u32, 560u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&draw::BACKGROUND)
            .map_err(|e| VizError::render(ARTIFACT, e))?;
        let title = format!(
            "{} — {}: {} iterations in {} round{}, {} ({:.0} ms)",
            report.scene,
            report.method,
            report.iterations,
            report.rounds,
            if report.rounds == 1 { "" } else { "s" },
            report.status,
            report.solve_ms
        );
        text(
            &root,
            &title,
            (20, 12),
            20.0,
            HPos::Left,
            VPos::Top,
            BLACK_RGB,
        )
        .map_err(|e| VizError::render(ARTIFACT, e))?;
        let body = root.margin(46, 0, 0, 0);
        let panels = body.split_evenly((1, 2));
        let objective = series(&report.convergence, |i| i.objective);
        let primal = series(&report.convergence, |i| i.primal_infeasibility);
        let positive = objective.iter().all(|s| s.1.iter().all(|p| p.1 > 0.0));
        let obj_title = if positive {
            "objective"
        } else {
            "objective (linear: not all positive)"
        };
        plot(&panels[0], obj_title, &objective, positive)
            .map_err(|e| VizError::render(ARTIFACT, e))?;
        plot(&panels[1], "primal infeasibility", &primal, true)
            .map_err(|e| VizError::render(ARTIFACT, e))?;
        root.present().map_err(|e| VizError::render(ARTIFACT, e))?;
    }
    Ok((w, h, buf))
}

fn plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    data: &Series,
    log: bool,
) -> Result<(), String> {
    let pts = || data.iter().flat_map(|s| s.1.iter());
    let n = pts().count();
    let x_max = pts().map(|p| p.0).fold(0.0f64, f64::max).max(1.0);
    let font = draw::font(15.0);
    if n == 0 {
        let (w, h) = area.dim_in_pixel();
        text(
            area,
            title,
            (w as i32 / 2, 20),
            17.0,
            HPos::Center,
            VPos::Top,
            BLACK_RGB,
        )?;
        text(
            area,
            "no iterations recorded",
            (w as i32 / 2, h as i32 / 2),
            16.0,
            HPos::Center,
            VPos::Center,
            RGBColor(0x80, 0x80, 0x80),
        )?;
        return Ok(());
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(title, ("sans-serif", 17.0))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(78);
    if log {
        let positive: Vec<f64> = pts().map(|p| p.1).filter(|v| *v > 0.0).collect();
        let hi = positive.iter().copied().fold(f64::MIN_POSITIVE, f64::max);
        let lo_data = positive.iter().copied().fold(f64::INFINITY, f64::min);
        let lo = if lo_data.is_finite() {
            lo_data
        } else {
            hi * 1e-6
        };
        // whole decades, at least one
        let (lo, hi) = (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)),
        );
        let mut chart = builder
            .build_cartesian_2d(0f64..x_max, (lo..hi).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("iteration (all rounds)")
            .label_style(font.clone())
            .axis_desc_style(font.clone())
            .y_label_formatter(&|v| fmt_log(*v))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(|e| e.to_string())?;
        draw_rounds(&mut chart, data, |y| y.max(lo))?;
        chart
            .configure_series_labels()
            .label_font(font.clone())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    } else {
        let lo = pts().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = pts().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo).abs() * 0.05).max(1e-9);
        let mut chart = builder
            .build_cartesian_2d(0f64..x_max, (lo - pad)..(hi + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("iteration (all rounds)")
            .label_style(font.clone())
            .axis_desc_style(font.clone())
            .y_label_formatter(&|v| format!("{v:.3e}"))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(|e| e.to_string())?;
        draw_rounds(&mut chart, data, |y| y)?;
        chart
            .configure_series_labels()
            .label_font(font)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Draw each round's series: segment by segment (plotters' wide
/// polylines put miter spikes at sharp turns and divide by zero on
/// segments shorter than a pixel), dots at the iterations when there are
/// few, and a legend entry.
fn draw_rounds<DB, CT>(
    chart: &mut ChartContext<'_, DB, CT>,
    data: &Series,
    map_y: impl Fn(f64) -> f64,
) -> Result<(), String>
where
    DB: DrawingBackend,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let total: usize = data.iter().map(|s| s.1.len()).sum();
    for (round, s) in data {
        let c = round_color(*round);
        let pts: Vec<(f64, f64)> = s.iter().map(|&(x, y)| (x, map_y(y))).collect();
        let mut segments = Vec::new();
        for w in pts.windows(2) {
            let spec = chart.as_coord_spec();
            if spec.translate(&w[0]) != spec.translate(&w[1]) {
                segments.push(PathElement::new(vec![w[0], w[1]], c.stroke_width(2)));
            }
        }
        chart.draw_series(segments).map_err(|e| e.to_string())?;
        let dots: Vec<Circle<(f64, f64), i32>> = if total <= 150 {
            pts.iter().map(|p| Circle::new(*p, 2, c.filled())).collect()
        } else {
            Vec::new()
        };
        chart
            .draw_series(dots)
            .map_err(|e| e.to_string())?
            .label(format!("round {round}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    Ok(())
}

/// A log-axis label: plain decimals between 0.001 and 10^5, `1e-6` style
/// outside.
fn fmt_log(v: f64) -> String {
    if v > 0.0 && (1e-3..1e5).contains(&v) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}
