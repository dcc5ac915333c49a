//! `filmstrip.png`: snapshots of the trajectory, drawn shaded.
//!
//! Two layouts, as in the paper's figures: [`Layout::Overlay`] (Fig. 4,
//! the book and the drone) draws the static bodies once and the moving
//! bodies at a few knots in one picture, light at the start and dark at
//! the goal, with the path of their centres; [`Layout::Panels`] (Fig. 5,
//! the arms) draws the whole scene at a few knots side by side. The
//! automatic choice is panels when the scene has robot links. Static
//! bodies are green, moving bodies red, with flat shading from a fixed
//! light and the painter's algorithm; the floor grid is labelled in metres.

use crate::camera::Camera;
use crate::draw::{self, Axes, BLACK_RGB, Look, Projector, STATIC_COLOR, instance, mix, text};
use crate::error::{Result, VizError};
use crate::mesh::{Mesh, parse_smoothing, smoothed_mesh};
use crate::scene::Scene;
use crate::{RenderOptions, encode_png};
use mott_trajopt::SolveReport;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

const ARTIFACT: &str = "filmstrip.png";

/// How the snapshots are arranged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// All snapshots in one picture (the paper's Fig. 4).
    Overlay,
    /// One panel per snapshot, side by side (the paper's Fig. 5).
    Panels,
}

/// `n` knots spread evenly over `0..knots`, always with the first and the
/// last, without repeats.
pub fn snapshot_knots(knots: usize, n: usize) -> Vec<usize> {
    if knots == 0 {
        return Vec::new();
    }
    let n = n.clamp(1, knots);
    if n == 1 {
        return vec![knots - 1];
    }
    let mut out: Vec<usize> = (0..n)
        .map(|i| ((i as f64) * (knots - 1) as f64 / (n - 1) as f64).round() as usize)
        .collect();
    out.dedup();
    out
}

/// The smoothed meshes of every body (when asked), or an error.
pub(crate) fn meshes(report: &SolveReport, scene: &Scene, subdivisions: u32) -> Result<Vec<Mesh>> {
    let smoothing = parse_smoothing(&report.smoothing).ok_or_else(|| {
        VizError::InvalidReport(format!(
            "unknown smoothing '{}' (expected 'paper' or 'one-sided')",
            report.smoothing
        ))
    })?;
    scene
        .bodies
        .iter()
        .map(|b| smoothed_mesh(b, report.rho, smoothing, subdivisions))
        .collect()
}

/// Render the filmstrip as PNG bytes.
pub fn filmstrip_png(report: &SolveReport, options: &RenderOptions) -> Result<Vec<u8>> {
    let (w, h, rgb) = filmstrip_rgb(report, options)?;
    encode_png(w, h, &rgb, ARTIFACT)
}

/// Render the filmstrip to `path`.
pub fn write_filmstrip(
    report: &SolveReport,
    path: &std::path::Path,
    options: &RenderOptions,
) -> Result<()> {
    let bytes = filmstrip_png(report, options)?;
    crate::write_file(path, &bytes)
}

/// Render the filmstrip as `(width, height, RGB8 pixels)`.
pub fn filmstrip_rgb(report: &SolveReport, options: &RenderOptions) -> Result<(u32, u32, Vec<u8>)> {
    draw::ensure_font()?;
    let scene = Scene::from_report(report)?;
    let layout = options.layout.unwrap_or(if scene.has_robot() {
        Layout::Panels
    } else {
        Layout::Overlay
    });
    let smoothed = if options.smoothed {
        Some(meshes(report, &scene, options.mesh_subdivisions)?)
    } else {
        None
    };
    let camera = options.camera.unwrap_or_else(|| Camera::auto(&scene));
    let n = options.snapshots.unwrap_or(match layout {
        Layout::Overlay => 6,
        Layout::Panels => 4,
    });
    let knots = snapshot_knots(scene.knots, n);
    let header = 78u32;
    let (w, h) = match layout {
        Layout::Overlay => (1400u32, 1000u32),
        Layout::Panels => (500 * knots.len().max(1) as u32, 640u32),
    };
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&draw::BACKGROUND)
            .map_err(|e| VizError::render(ARTIFACT, e))?;
        draw_header(&root, report, &scene, &knots, layout, w)
            .map_err(|e| VizError::render(ARTIFACT, e))?;
        let bounds = scene.bounds();
        let body = root.margin(header, 0, 0, 0);
        match layout {
            Layout::Overlay => {
                let proj = Projector::fit(
                    camera,
                    &bounds,
                    (90.0, 40.0, w as f64 - 90.0, (h - header) as f64 - 60.0),
                );
                draw_knots(&body, &proj, &scene, &knots, smoothed.as_deref(), true)
                    .map_err(|e| VizError::render(ARTIFACT, e))?;
            }
            Layout::Panels => {
                let panels = body.split_evenly((1, knots.len().max(1)));
                let min = scene.min_clearance_per_knot();
                for (panel, &k) in panels.iter().zip(&knots) {
                    let (pw, ph) = panel.dim_in_pixel();
                    let proj = Projector::fit(
                        camera,
                        &bounds,
                        (60.0, 70.0, pw as f64 - 60.0, ph as f64 - 60.0),
                    );
                    let title = format!("knot {k} of {}", scene.knots - 1);
                    text(
                        panel,
                        &title,
                        (pw as i32 / 2, 10),
                        17.0,
                        HPos::Center,
                        VPos::Top,
                        BLACK_RGB,
                    )
                    .map_err(|e| VizError::render(ARTIFACT, e))?;
                    let sub = match min.get(k) {
                        Some(c) if c.is_finite() => format!("min clearance {}", fmt_len(*c)),
                        _ => "no pairs".to_string(),
                    };
                    let colour = clearance_color(min.get(k).copied().unwrap_or(f64::NAN));
                    text(
                        panel,
                        &sub,
                        (pw as i32 / 2, 32),
                        14.0,
                        HPos::Center,
                        VPos::Top,
                        colour,
                    )
                    .map_err(|e| VizError::render(ARTIFACT, e))?;
                    draw_knots(panel, &proj, &scene, &[k], smoothed.as_deref(), false)
                        .map_err(|e| VizError::render(ARTIFACT, e))?;
                }
            }
        }
        root.present().map_err(|e| VizError::render(ARTIFACT, e))?;
    }
    Ok((w, h, buf))
}

/// A length for people: mm below 1 cm, cm below 1 m, m above.
pub(crate) fn fmt_len(m: f64) -> String {
    if !m.is_finite() {
        "n/a".into()
    } else if m.abs() < 0.01 {
        format!("{:.2} mm", m * 1e3)
    } else if m.abs() < 1.0 {
        format!("{:.2} cm", m * 1e2)
    } else {
        format!("{m:.3} m")
    }
}

/// Red for penetration, amber under 1 cm, green above.
pub(crate) fn clearance_color(c: f64) -> RGBColor {
    if c.is_nan() {
        RGBColor(0x60, 0x60, 0x60)
    } else if c < 0.0 {
        RGBColor(0xc6, 0x28, 0x28)
    } else if c < 0.01 {
        RGBColor(0xc7, 0x7c, 0x02)
    } else {
        RGBColor(0x2e, 0x7d, 0x32)
    }
}

fn draw_header<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    report: &SolveReport,
    scene: &Scene,
    knots: &[usize],
    layout: Layout,
    w: u32,
) -> Result<(), String> {
    let verdict = if report.success { "success" } else { "FAILED" };
    let sets = if report.outer_sets {
        ", outer sets"
    } else {
        ""
    };
    let title = format!(
        "{} — {}, rho {}, {} smoothing{sets} — {verdict}",
        report.scene, report.method, report.rho, report.smoothing
    );
    text(
        root,
        &title,
        (20, 12),
        22.0,
        HPos::Left,
        VPos::Top,
        BLACK_RGB,
    )?;
    let shown = knots
        .iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let sub = format!(
        "min exact clearance {} (at knots {}) · {} knots, {} shown: {shown}",
        fmt_len(report.min_exact_clearance),
        fmt_len(report.min_knot_clearance),
        scene.knots,
        if layout == Layout::Overlay {
            "overlaid"
        } else {
            "panels"
        },
    );
    text(
        root,
        &sub,
        (20, 44),
        15.0,
        HPos::Left,
        VPos::Top,
        clearance_color(report.min_exact_clearance),
    )?;
    // legend
    let x = w as i32 - 330;
    let swatch = |x: i32, c: RGBColor| {
        root.draw(&Rectangle::new([(x, 16), (x + 18, 30)], c.filled()))
            .map_err(|e| e.to_string())
    };
    swatch(x, STATIC_COLOR)?;
    text(
        root,
        "static",
        (x + 24, 23),
        15.0,
        HPos::Left,
        VPos::Center,
        BLACK_RGB,
    )?;
    // one entry per moving body or robot (at most 4), with its colours
    let (ramps, groups) = draw::body_ramps(scene);
    let named = groups.len() > 1 && groups.len() <= 4;
    for (row, (label, i)) in groups.iter().take(if named { 4 } else { 1 }).enumerate() {
        let y = row as i32 * 20;
        let (a, b) = ramps[*i];
        if layout == Layout::Overlay {
            root.draw(&Rectangle::new(
                [(x + 90, 16 + y), (x + 108, 30 + y)],
                a.filled(),
            ))
            .map_err(|e| e.to_string())?;
        }
        root.draw(&Rectangle::new(
            [(x + 110, 16 + y), (x + 128, 30 + y)],
            b.filled(),
        ))
        .map_err(|e| e.to_string())?;
        let what = if named { label.as_str() } else { "moving" };
        let label = if layout == Layout::Overlay {
            format!("{what}: start → goal")
        } else {
            what.to_string()
        };
        text(
            root,
            &label,
            (x + 134, 23 + y),
            15.0,
            HPos::Left,
            VPos::Center,
            BLACK_RGB,
        )?;
    }
    Ok(())
}

/// The floor, the static bodies once and the moving bodies at `knots`.
fn draw_knots<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    proj: &Projector,
    scene: &Scene,
    knots: &[usize],
    smoothed: Option<&[Mesh]>,
    ramp: bool,
) -> Result<(), String> {
    let axes = Axes::new(&scene.bounds());
    axes.floor(area, proj)?;
    let mut items = Vec::new();
    let look = if smoothed.is_some() {
        Look::Smoothed
    } else {
        Look::Exact
    };
    let (ramps, _) = draw::body_ramps(scene);
    for (bi, body) in scene.bodies.iter().enumerate() {
        let mesh = smoothed.and_then(|m| m.get(bi));
        let (start, goal) = ramps[bi];
        if body.is_moving() {
            for (i, &k) in knots.iter().enumerate() {
                let t = if ramp && knots.len() > 1 {
                    i as f64 / (knots.len() - 1) as f64
                } else {
                    1.0
                };
                let colour = mix(start, goal, t);
                items.push(instance(proj, body, k, colour, look, mesh));
            }
        } else {
            items.push(instance(
                proj,
                body,
                knots.first().copied().unwrap_or(0),
                goal,
                look,
                mesh,
            ));
        }
    }
    draw::paint(area, items, &proj.camera.toward())?;
    if ramp {
        // the path of each moving body's centre over every knot
        let ink = RGBColor(0x40, 0x10, 0x10);
        for body in scene.bodies.iter().filter(|b| b.is_moving()) {
            let c = body.centroid();
            let pts: Vec<(i32, i32)> = (0..scene.knots)
                .map(|k| proj.px(&body.pose(k).apply(&c)))
                .collect();
            area.draw(&PathElement::new(pts.clone(), ink.stroke_width(1)))
                .map_err(|e| e.to_string())?;
            for p in pts {
                area.draw(&Circle::new(p, 2, ink.filled()))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    axes.labels(area, proj)
}
