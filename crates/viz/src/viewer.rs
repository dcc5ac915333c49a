//! `viewer.html`: one self-contained page, no network. The report is
//! embedded as JSON (`<script type="application/json" id="mott-data">`),
//! together with triangle meshes of the smoothed sets computed here
//! ([`crate::mesh`]), the scene's bounding box, the minimum clearance per
//! knot and the automatic camera. A small Canvas 2D renderer written for
//! this page (`src/viewer/viewer.js`, inlined) draws the scene with
//! depth-sorted flat-shaded polygons: orbit, pan and zoom with the mouse, a
//! time slider and a play button, exact bodies and (toggle) smoothed sets,
//! a plot of the minimum clearance per knot, the pair clearances of the
//! current knot colour-coded. The page sets `data-status="ok"` on `<body>`
//! once it has drawn (or `"error"` with the message in `#status`).

use crate::RenderOptions;
use crate::camera::Camera;
use crate::error::{Result, VizError};
use crate::mesh::{Mesh, parse_smoothing, smoothed_mesh};
use crate::scene::Scene;
use mott_trajopt::SolveReport;
use serde::Serialize;

const ARTIFACT: &str = "viewer.html";
const TEMPLATE: &str = include_str!("viewer/viewer.html");
const CSS: &str = include_str!("viewer/viewer.css");
const JS: &str = include_str!("viewer/viewer.js");

#[derive(Serialize)]
struct CameraJson {
    azimuth: f64,
    elevation: f64,
}

#[derive(Serialize)]
struct BoundsJson {
    lo: [f64; 3],
    hi: [f64; 3],
}

#[derive(Serialize)]
struct LegendJson {
    label: String,
    color: [u8; 3],
}

/// Everything the page reads.
#[derive(Serialize)]
struct ViewerData<'a> {
    generator: String,
    report: &'a SolveReport,
    knots: usize,
    bounds: BoundsJson,
    camera: CameraJson,
    min_clearance: Vec<f64>,
    colors: Vec<[u8; 3]>,
    legend: Vec<LegendJson>,
    smoothed: Vec<Option<Mesh>>,
    smoothed_error: Option<String>,
    show_smoothed: bool,
}

/// Round to a micrometre: plenty for drawing, and a smaller page.
fn round_mesh(mut m: Mesh) -> Mesh {
    for v in &mut m.vertices {
        for c in v.iter_mut() {
            *c = (*c * 1e6).round() / 1e6;
        }
    }
    m
}

/// Escape text for HTML element content and attribute values.
fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The viewer page as a string.
///
/// The smoothed sets are meshed at `options.mesh_subdivisions`; a body
/// whose smoothing cannot be built is shown without one (the page says
/// why) rather than failing the whole page.
pub fn viewer_html(report: &SolveReport, options: &RenderOptions) -> Result<String> {
    let scene = Scene::from_report(report)?;
    let bounds = scene.bounds();
    let camera = options.camera.unwrap_or_else(|| Camera::auto(&scene));
    let mut errors: Vec<String> = Vec::new();
    let smoothed: Vec<Option<Mesh>> = match parse_smoothing(&report.smoothing) {
        Some(smoothing) => scene
            .bodies
            .iter()
            .map(
                |b| match smoothed_mesh(b, report.rho, smoothing, options.mesh_subdivisions) {
                    Ok(m) => Some(round_mesh(m)),
                    Err(e) => {
                        errors.push(e.to_string());
                        None
                    }
                },
            )
            .collect(),
        None => {
            errors.push(format!("unknown smoothing '{}'", report.smoothing));
            vec![None; scene.bodies.len()]
        }
    };
    let (ramps, groups) = crate::draw::body_ramps(&scene);
    let data = ViewerData {
        generator: format!("mott-viz {}", env!("CARGO_PKG_VERSION")),
        report,
        knots: scene.knots,
        bounds: BoundsJson {
            lo: bounds.lo.into(),
            hi: bounds.hi.into(),
        },
        camera: CameraJson {
            azimuth: camera.azimuth,
            elevation: camera.elevation,
        },
        min_clearance: scene.min_clearance_per_knot(),
        colors: ramps.iter().map(|(_, c)| [c.0, c.1, c.2]).collect(),
        legend: groups
            .iter()
            .map(|(label, i)| {
                let c = ramps[*i].1;
                LegendJson {
                    label: label.clone(),
                    color: [c.0, c.1, c.2],
                }
            })
            .collect(),
        smoothed,
        smoothed_error: if errors.is_empty() {
            None
        } else {
            Some(errors.join("; "))
        },
        show_smoothed: options.smoothed,
    };
    let json = serde_json::to_string(&data).map_err(|e| VizError::render(ARTIFACT, e))?;
    // `<` only occurs inside JSON strings, where `\u003c` means the same:
    // the data can then never close its <script> element.
    let json = json.replace('<', "\\u003c");
    let title = escape_html(&format!("{} — mott viewer", report.scene));
    let mut out = String::with_capacity(TEMPLATE.len() + CSS.len() + JS.len() + json.len());
    // fill the placeholders in order; inserted text is never rescanned
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        let Some(len) = rest[start..].find("}}") else {
            break;
        };
        out.push_str(&rest[..start]);
        match &rest[start + 2..start + len] {
            "TITLE" => out.push_str(&title),
            "CSS" => out.push_str(CSS),
            "JS" => out.push_str(JS),
            "DATA" => out.push_str(&json),
            other => {
                return Err(VizError::render(
                    ARTIFACT,
                    format!("unknown placeholder {other}"),
                ));
            }
        }
        rest = &rest[start + len + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Write the viewer page to `path`.
pub fn write_viewer(
    report: &SolveReport,
    path: &std::path::Path,
    options: &RenderOptions,
) -> Result<()> {
    let html = viewer_html(report, options)?;
    crate::write_file(path, html.as_bytes())
}
