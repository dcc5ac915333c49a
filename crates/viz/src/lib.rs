//! Pictures of a trajectory solve, from its [`SolveReport`] alone.
//!
//! - [`filmstrip`]: `filmstrip.png`, snapshots of the trajectory with the
//!   exact bodies drawn shaded (the paper's Fig. 4 and Fig. 5);
//! - [`convergence`]: `convergence.png`, objective and primal infeasibility
//!   per iteration on log scales, one series per safe-mode round;
//! - [`viewer`]: `viewer.html`, one self-contained page (no network) with
//!   the scene in 3D, a time slider, the smoothed sets and the clearances;
//! - [`progress`]: the command line's live progress line and batch bar.
//!
//! [`write_all`] writes the three files; `mott solve --out DIR` and `mott
//! render RESULT.json --out DIR` call it. Text is drawn with a bundled font
//! (DejaVu Sans), so nothing depends on fontconfig or on system fonts.
//!
//! ```
//! use mott_viz::{RenderOptions, write_all};
//! # fn report() -> mott_trajopt::SolveReport { mott_viz::example_report() }
//! let report = report(); // a SolveReport, e.g. read with mott_viz::read_report
//! let dir = std::env::temp_dir().join(format!("mott-viz-doc-{}", std::process::id()));
//! let written = write_all(&report, &dir, &RenderOptions::default())?;
//! assert!(written.filmstrip.exists() && written.convergence.exists() && written.viewer.exists());
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), mott_viz::VizError>(())
//! ```

#![forbid(unsafe_code)]

pub mod camera;
pub mod convergence;
mod draw;
pub mod error;
mod example;
pub mod filmstrip;
pub mod mesh;
pub mod progress;
pub mod scene;
pub mod viewer;

pub use camera::Camera;
pub use convergence::{convergence_png, write_convergence};
pub use draw::{BACKGROUND, MOVING_COLOR, STATIC_COLOR};
pub use error::{Result, VizError};
pub use example::{example_arm_report, example_report};
pub use filmstrip::{Layout, filmstrip_png, write_filmstrip};
pub use progress::{BatchProgress, Progress};
pub use viewer::{viewer_html, write_viewer};

use mott_trajopt::SolveReport;
use std::path::{Path, PathBuf};

/// `docs/viewer.md`, whose Rust blocks are compiled as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/viewer.md")]
pub struct ViewerDocs;

/// How to draw. `Default` is what `mott solve --out` and `mott render` use.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Draw the smoothed sets in the filmstrip (with the exact polytopes
    /// as outlines), and open the viewer with them shown.
    pub smoothed: bool,
    /// Filmstrip layout; `None`: panels for robots, overlay otherwise.
    pub layout: Option<Layout>,
    /// Number of knots shown in the filmstrip; `None`: 6 overlaid or 4 panels.
    pub snapshots: Option<usize>,
    /// The view; `None`: chosen from the scene ([`Camera::auto`]).
    pub camera: Option<Camera>,
    /// Icosphere subdivisions of the smoothed-set meshes (3: 1280 triangles
    /// per body).
    pub mesh_subdivisions: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            smoothed: false,
            layout: None,
            snapshots: None,
            camera: None,
            mesh_subdivisions: 3,
        }
    }
}

/// The files [`write_all`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// `DIR/filmstrip.png`.
    pub filmstrip: PathBuf,
    /// `DIR/convergence.png`.
    pub convergence: PathBuf,
    /// `DIR/viewer.html`.
    pub viewer: PathBuf,
}

impl Written {
    /// The three paths, in the order above.
    pub fn paths(&self) -> [&Path; 3] {
        [&self.filmstrip, &self.convergence, &self.viewer]
    }
}

/// Write `filmstrip.png`, `convergence.png` and `viewer.html` into
/// `out_dir` (created if missing).
///
/// Errors: [`VizError::InvalidReport`] for an inconsistent report,
/// [`VizError::Io`] if the directory or a file cannot be written,
/// [`VizError::Render`] / [`VizError::Smoothing`] if drawing fails.
pub fn write_all(report: &SolveReport, out_dir: &Path, options: &RenderOptions) -> Result<Written> {
    std::fs::create_dir_all(out_dir).map_err(|source| VizError::Io {
        action: "creating directory",
        path: out_dir.to_path_buf(),
        source,
    })?;
    let written = Written {
        filmstrip: out_dir.join("filmstrip.png"),
        convergence: out_dir.join("convergence.png"),
        viewer: out_dir.join("viewer.html"),
    };
    write_filmstrip(report, &written.filmstrip, options)?;
    write_convergence(report, &written.convergence, options)?;
    write_viewer(report, &written.viewer, options)?;
    Ok(written)
}

/// Parse a report from JSON text; `source_name` names it in errors.
///
/// JSON has no NaN: serde_json writes a non-finite number as `null` (a
/// report has them, e.g. `phi` at a fixed knot), and a plain
/// deserialization then refuses the file. So a `null` where the schema has
/// a number is read back as NaN (see [`lenient`]).
///
/// Errors: [`VizError::Json`] with the line and column.
pub fn parse_report(text: &str, source_name: &str) -> Result<SolveReport> {
    match serde_json::from_str(text) {
        Ok(r) => Ok(r),
        Err(strict) => {
            let value: serde_json::Value =
                serde_json::from_str(text).map_err(|e| VizError::json(source_name, &e))?;
            lenient::from_value(value).map_err(|_| VizError::json(source_name, &strict))
        }
    }
}

pub mod lenient {
    //! Reading reports whose non-finite numbers were written as `null`.
    //!
    //! Every `null` that stands for a number (an element of an array, or
    //! the value of a numeric field of the schema) is replaced by a
    //! sentinel before deserialization and turned into NaN after it; other
    //! `null`s (`failure`, and fields added later) stay as they are.

    use mott_trajopt::SolveReport;
    use serde_json::Value;

    /// Stands for NaN during deserialization.
    const SENTINEL: f64 = f64::MAX;

    /// Object fields of the schema that hold a number.
    const NUMERIC_FIELDS: &[&str] = &[
        "solve_ms",
        "cost",
        "min_exact_clearance",
        "min_knot_clearance",
        "inset",
        "objective",
        "primal_infeasibility",
        "dual_infeasibility",
    ];

    fn mark(v: &mut Value, in_array: bool, key: Option<&str>) {
        match v {
            Value::Null if in_array || key.is_some_and(|k| NUMERIC_FIELDS.contains(&k)) => {
                *v = Value::from(SENTINEL);
            }
            Value::Array(items) => items.iter_mut().for_each(|x| mark(x, true, None)),
            Value::Object(map) => map.iter_mut().for_each(|(k, x)| mark(x, false, Some(k))),
            _ => {}
        }
    }

    fn unmark(x: &mut f64) {
        if *x == SENTINEL {
            *x = f64::NAN;
        }
    }

    /// Deserialize a report, reading `null` numbers as NaN.
    pub fn from_value(mut value: Value) -> Result<SolveReport, serde_json::Error> {
        mark(&mut value, false, None);
        let mut r: SolveReport = serde_json::from_value(value)?;
        for x in [
            &mut r.solve_ms,
            &mut r.cost,
            &mut r.min_exact_clearance,
            &mut r.min_knot_clearance,
        ] {
            unmark(x);
        }
        r.trajectory.iter_mut().flatten().for_each(unmark);
        for b in &mut r.bodies {
            b.vertices.iter_mut().flatten().for_each(unmark);
            unmark(&mut b.inset);
            for p in &mut b.poses {
                p.translation.iter_mut().for_each(unmark);
                p.rotation.iter_mut().flatten().for_each(unmark);
            }
        }
        for p in &mut r.pairs {
            p.clearance
                .iter_mut()
                .chain(&mut p.phi)
                .chain(&mut p.segment_min)
                .for_each(unmark);
        }
        for it in &mut r.convergence {
            unmark(&mut it.objective);
            unmark(&mut it.primal_infeasibility);
            unmark(&mut it.dual_infeasibility);
        }
        Ok(r)
    }
}

/// Read a report (`result.json`) from a file.
///
/// Errors: [`VizError::Io`], [`VizError::Json`].
pub fn read_report(path: &Path) -> Result<SolveReport> {
    let text = std::fs::read_to_string(path).map_err(|source| VizError::Io {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })?;
    parse_report(&text, &path.display().to_string())
}

/// Write bytes to a file.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| VizError::Io {
        action: "writing",
        path: path.to_path_buf(),
        source,
    })
}

/// Encode RGB8 pixels as a PNG.
pub(crate) fn encode_png(w: u32, h: u32, rgb: &[u8], artifact: &'static str) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc
            .write_header()
            .map_err(|e| VizError::render(artifact, e))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| VizError::render(artifact, e))?;
        writer.finish().map_err(|e| VizError::render(artifact, e))?;
    }
    Ok(out)
}
