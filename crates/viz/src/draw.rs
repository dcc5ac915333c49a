//! Shared drawing helpers: the bundled font, colours, nice axis ticks, a
//! world-to-pixel projector and the painter's-algorithm renderer of shaded
//! polygons used by the filmstrip.

use crate::camera::Camera;
use crate::error::{Result, VizError};
use crate::mesh::Mesh;
use crate::scene::{Body, Bounds};

use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`),
/// bundled so that text needs no fontconfig and no system font.
pub(crate) const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Register the bundled font with plotters (once per process).
pub(crate) fn ensure_font() -> Result<()> {
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            plotters::style::register_font("sans-serif", style, FONT)
                .map_err(|_| "the bundled font does not load".to_string())?;
        }
        Ok(())
    })
    .clone()
    .map_err(|m| VizError::Render {
        artifact: "font",
        message: m,
    })
}

/// The colour of static bodies (the paper's green).
pub const STATIC_COLOR: RGBColor = RGBColor(0x4c, 0xa5, 0x5a);
/// The colour of moving bodies (the paper's red).
pub const MOVING_COLOR: RGBColor = RGBColor(0xd6, 0x3a, 0x2f);
/// The colour of moving bodies at the first snapshot of an overlay (the
/// last one is [`MOVING_COLOR`]).
pub const MOVING_START: RGBColor = RGBColor(0xf5, 0xb0, 0x4a);
/// Start and goal colours of the moving free bodies of an overlay, one
/// ramp per body (the first is amber to red; then blues, purples, browns),
/// so that bodies that cross each other stay apart. Robot links all use
/// the first.
pub const MOVING_RAMPS: [(RGBColor, RGBColor); 4] = [
    (MOVING_START, MOVING_COLOR),
    (RGBColor(0x9e, 0xc9, 0xf0), RGBColor(0x1f, 0x5f, 0xb4)),
    (RGBColor(0xd9, 0xb8, 0xf0), RGBColor(0x7b, 0x3f, 0xb0)),
    (RGBColor(0xe8, 0xcf, 0xa8), RGBColor(0x8c, 0x56, 0x2b)),
];

/// A body's colours at the start and at the goal of an overlay.
pub type Ramp = (RGBColor, RGBColor);

/// The colour ramp (start, goal) of every body of a scene, and the legend
/// entries `(label, body index of the group's first body)`: static bodies
/// green; free bodies one ramp each; robot links one ramp per robot, a
/// robot being the links whose names share the part before the first `_`
/// (`left_hand`, `left_link7`: `left`).
pub fn body_ramps(scene: &crate::scene::Scene) -> (Vec<Ramp>, Vec<(String, usize)>) {
    use mott_trajopt::report::BodyKindJson;
    let mut groups: Vec<String> = Vec::new();
    let mut legend = Vec::new();
    let ramps = scene
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let key = match b.kind {
                BodyKindJson::Static => return (STATIC_COLOR, STATIC_COLOR),
                BodyKindJson::Free => format!("free:{}", b.name),
                BodyKindJson::RobotLink => {
                    format!("robot:{}", b.name.split('_').next().unwrap_or(&b.name))
                }
            };
            let g = match groups.iter().position(|k| *k == key) {
                Some(g) => g,
                None => {
                    groups.push(key.clone());
                    let label = match key.split_once(':') {
                        Some(("robot", name)) => format!("{name} (robot)"),
                        Some((_, name)) => name.to_string(),
                        None => key.clone(),
                    };
                    legend.push((label, i));
                    groups.len() - 1
                }
            };
            MOVING_RAMPS[g % MOVING_RAMPS.len()]
        })
        .collect();
    (ramps, legend)
}

/// The picture background.
pub const BACKGROUND: RGBColor = RGBColor(0xff, 0xff, 0xff);

/// `a + t (b - a)` per channel.
pub(crate) fn mix(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let f = |x: u8, y: u8| {
        (x as f64 + t * (y as f64 - x as f64))
            .round()
            .clamp(0.0, 255.0) as u8
    };
    RGBColor(f(a.0, b.0), f(a.1, b.1), f(a.2, b.2))
}

/// Scale a colour's brightness.
pub(crate) fn shade(c: RGBColor, k: f64) -> RGBColor {
    let f = |x: u8| (x as f64 * k).round().clamp(0.0, 255.0) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// A step of 1, 2 or 5 times a power of ten giving about `target` ticks.
pub(crate) fn nice_step(range: f64, target: usize) -> f64 {
    let raw = (range / target.max(1) as f64).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r <= 1.0 {
        1.0
    } else if r <= 2.0 {
        2.0
    } else if r <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Multiples of `step` in `[lo, hi]`.
pub(crate) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    if last < first || last - first > 1000 {
        return Vec::new();
    }
    (first..=last).map(|i| i as f64 * step).collect()
}

/// A tick label with as many decimals as the step needs.
pub(crate) fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Maps world points to pixels: an orthographic camera, a scale and an
/// offset.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Projector {
    pub camera: Camera,
    pub scale: f64,
    /// Pixel of the screen-space origin.
    pub origin: (f64, f64),
}

impl Projector {
    /// Fit `bounds` into the pixel rectangle `(x0, y0, x1, y1)`.
    pub fn fit(camera: Camera, bounds: &Bounds, rect: (f64, f64, f64, f64)) -> Projector {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for c in bounds.corners() {
            let (x, y, _) = camera.project(&c);
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        let (w, h) = ((rect.2 - rect.0).max(1.0), (rect.3 - rect.1).max(1.0));
        let scale = (w / (hi.0 - lo.0).max(1e-9)).min(h / (hi.1 - lo.1).max(1e-9));
        let mid = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
        let centre = ((rect.0 + rect.2) / 2.0, (rect.1 + rect.3) / 2.0);
        Projector {
            camera,
            scale,
            origin: (centre.0 - scale * mid.0, centre.1 + scale * mid.1),
        }
    }

    /// Pixel (x right, y down) and depth of a world point.
    pub fn pixel(&self, p: &Vector3<f64>) -> (f64, f64, f64) {
        let (x, y, d) = self.camera.project(p);
        (
            self.origin.0 + self.scale * x,
            self.origin.1 - self.scale * y,
            d,
        )
    }

    /// Integer pixel of a world point.
    pub fn px(&self, p: &Vector3<f64>) -> (i32, i32) {
        let (x, y, _) = self.pixel(p);
        (x.round() as i32, y.round() as i32)
    }
}

/// One polygon to paint.
pub(crate) struct Face {
    pub points: Vec<(i32, i32)>,
    pub depth: f64,
    pub fill: Option<RGBColor>,
    pub outline: Option<RGBColor>,
}

/// Flat shading: ambient plus Lambert with a light above, to the left of
/// and behind the camera.
pub(crate) fn lambert(camera: &Camera, normal: &Vector3<f64>, base: RGBColor) -> RGBColor {
    let light = (camera.toward() * 0.8 + camera.up() * 0.5 - camera.right() * 0.3).normalize();
    let diffuse = normal.dot(&light).max(0.0);
    shade(base, 0.5 + 0.55 * diffuse)
}

/// Newell's normal of a polygon (unnormalized, zero if degenerate).
fn newell(points: &[Vector3<f64>]) -> Vector3<f64> {
    let mut n = Vector3::zeros();
    for i in 0..points.len() {
        let (a, b) = (points[i], points[(i + 1) % points.len()]);
        n += Vector3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n
}

/// One body at one knot, ready to paint: its visible faces (shaded) and,
/// for the ordering, the world face planes and vertices of its exact
/// polytope.
pub(crate) struct Instance {
    faces: Vec<Face>,
    planes: Vec<(Vector3<f64>, f64)>,
    vertices: Vec<Vector3<f64>>,
    depth: f64,
    rect: (f64, f64, f64, f64),
}

/// What to draw of a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Look {
    /// The exact polytope, filled, with darker edges.
    Exact,
    /// The smoothed set filled, the exact polytope's visible edges on top.
    Smoothed,
}

/// Build the instance of `body` at `knot`.
pub(crate) fn instance(
    proj: &Projector,
    body: &Body,
    knot: usize,
    base: RGBColor,
    look: Look,
    mesh: Option<&Mesh>,
) -> Instance {
    let world = body.world_vertices(knot);
    let centre = world.iter().fold(Vector3::zeros(), |s, v| s + v) / world.len().max(1) as f64;
    let mut faces = Vec::new();
    let mut planes = Vec::new();
    let edge = shade(base, 0.55);
    let mut exact = Vec::new();
    for face in &body.faces {
        let pts: Vec<Vector3<f64>> = face.iter().map(|&i| world[i]).collect();
        if let Some(n) = outward_normal(&pts, &centre) {
            planes.push((n, n.dot(&pts[0])));
            push_polygon(proj, &pts, n, base, Some(edge), &mut exact);
        }
    }
    match (look, mesh) {
        (Look::Smoothed, Some(mesh)) => {
            let pose = body.pose(knot);
            let sw: Vec<Vector3<f64>> = mesh
                .vertices
                .iter()
                .map(|v| pose.apply(&Vector3::from(*v)))
                .collect();
            let sc = sw.iter().fold(Vector3::zeros(), |s, v| s + v) / sw.len().max(1) as f64;
            for t in &mesh.triangles {
                let pts = [sw[t[0]], sw[t[1]], sw[t[2]]];
                if let Some(n) = outward_normal(&pts, &sc) {
                    push_polygon(proj, &pts, n, base, None, &mut faces);
                }
            }
            faces.sort_by(|a, b| a.depth.total_cmp(&b.depth));
            for mut f in exact {
                f.fill = None;
                f.outline = Some(RGBColor(0x30, 0x30, 0x30));
                faces.push(f);
            }
        }
        _ => faces = exact,
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for v in &world {
        let (x, y, _) = proj.pixel(v);
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    Instance {
        faces,
        planes,
        depth: proj.pixel(&centre).2,
        vertices: world,
        rect: (x0, y0, x1, y1),
    }
}

/// The unit normal of a planar polygon, pointing away from `centre`.
fn outward_normal(pts: &[Vector3<f64>], centre: &Vector3<f64>) -> Option<Vector3<f64>> {
    let n = newell(pts);
    let len = n.norm();
    if len.is_nan() || len <= 1e-300 {
        return None;
    }
    let n = n / len;
    let fc = pts.iter().fold(Vector3::zeros(), |s, v| s + v) / pts.len() as f64;
    Some(if n.dot(&(fc - centre)) < 0.0 { -n } else { n })
}

fn push_polygon(
    proj: &Projector,
    pts: &[Vector3<f64>],
    n: Vector3<f64>,
    base: RGBColor,
    outline: Option<RGBColor>,
    out: &mut Vec<Face>,
) {
    if n.dot(&proj.camera.toward()) <= 1e-9 {
        return;
    }
    let depth = pts.iter().map(|p| proj.pixel(p).2).sum::<f64>() / pts.len() as f64;
    out.push(Face {
        points: pts.iter().map(|p| proj.px(p)).collect(),
        depth,
        fill: Some(lambert(&proj.camera, &n, base)),
        outline,
    });
}

/// Whether `a` must be painted before `b` (`Some(true)`), after
/// (`Some(false)`), or either way (`None`): a face plane of one convex
/// body that has the other on its outer side decides, by which side of it
/// the camera is on.
fn before(a: &Instance, b: &Instance, toward: &Vector3<f64>) -> Option<bool> {
    let scale = 1e-9
        * (1.0
            + a.vertices
                .iter()
                .chain(&b.vertices)
                .fold(0.0f64, |m, v| m.max(v.amax())));
    for (first, second, flip) in [(a, b, false), (b, a, true)] {
        for (n, off) in &first.planes {
            let facing = n.dot(toward);
            if facing.abs() < 1e-9 {
                continue;
            }
            let outside = second.vertices.iter().all(|v| n.dot(v) >= off - scale);
            if outside {
                // `second` is beyond this face: in front when the face looks at the camera
                return Some((facing > 0.0) != flip);
            }
        }
    }
    None
}

/// The painting order of instances (far to near): a topological sort of
/// the "hides" relation between those whose pictures overlap, ties and
/// undecided pairs by depth, cycles broken at the farthest.
pub(crate) fn painting_order(items: &[Instance], toward: &Vector3<f64>) -> Vec<usize> {
    let n = items.len();
    let mut after: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut indegree = vec![0usize; n];
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = (&items[i], &items[j]);
            let overlap = a.rect.0 <= b.rect.2
                && b.rect.0 <= a.rect.2
                && a.rect.1 <= b.rect.3
                && b.rect.1 <= a.rect.3;
            if !overlap {
                continue;
            }
            let first = before(a, b, toward).unwrap_or(a.depth <= b.depth);
            let (x, y) = if first { (i, j) } else { (j, i) };
            after[x].push(y);
            indegree[y] += 1;
        }
    }
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let pick = (0..n)
            .filter(|&i| !done[i] && indegree[i] == 0)
            .min_by(|&a, &b| items[a].depth.total_cmp(&items[b].depth))
            .or_else(|| {
                (0..n)
                    .filter(|&i| !done[i])
                    .min_by(|&a, &b| items[a].depth.total_cmp(&items[b].depth))
            });
        let Some(i) = pick else { break };
        done[i] = true;
        order.push(i);
        for &j in &after[i] {
            indegree[j] = indegree[j].saturating_sub(1);
        }
    }
    order
}

/// Paint instances in [`painting_order`], each one's faces far to near.
pub(crate) fn paint<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: Vec<Instance>,
    toward: &Vector3<f64>,
) -> Result<(), String> {
    for i in painting_order(&items, toward) {
        let mut faces: Vec<&Face> = items[i].faces.iter().collect();
        faces.sort_by(|a, b| {
            // outlines last, then far to near
            (a.fill.is_none(), a.depth)
                .partial_cmp(&(b.fill.is_none(), b.depth))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        for f in faces {
            if let Some(fill) = f.fill {
                area.draw(&Polygon::new(f.points.clone(), fill.filled()))
                    .map_err(|e| e.to_string())?;
            }
            if let Some(o) = f.outline {
                let mut closed = f.points.clone();
                closed.push(f.points[0]);
                area.draw(&PathElement::new(closed, o.stroke_width(1)))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    Ok(())
}

/// A text style of the bundled font.
pub(crate) fn font(size: f64) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

/// Draw text anchored at a pixel.
pub(crate) fn text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    at: (i32, i32),
    size: f64,
    h: HPos,
    v: VPos,
    color: RGBColor,
) -> Result<(), String> {
    let style = ("sans-serif", size)
        .into_font()
        .color(&color)
        .pos(Pos::new(h, v));
    area.draw(&Text::new(s.to_string(), at, style))
        .map_err(|e| e.to_string())
}

/// The axis frame of a picture: the floor (bottom of `bounds`) with its
/// grid, drawn first, and the labels in metres, drawn last.
pub(crate) struct Axes {
    bounds: Bounds,
    step: f64,
    z_step: f64,
}

impl Axes {
    /// The frame of `bounds`.
    pub fn new(bounds: &Bounds) -> Axes {
        let size = bounds.size();
        Axes {
            bounds: *bounds,
            step: nice_step(size.x.max(size.y), 5),
            z_step: nice_step(size.z, 5),
        }
    }

    fn line<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        a: (i32, i32),
        b: (i32, i32),
        c: RGBColor,
    ) -> Result<(), String> {
        area.draw(&PathElement::new(vec![a, b], c.stroke_width(1)))
            .map_err(|e| e.to_string())
    }

    /// The leftmost floor corner on screen, the farther one on ties: the
    /// foot of the z axis.
    fn z_corner(&self, proj: &Projector) -> (f64, f64) {
        let (lo, hi) = (self.bounds.lo, self.bounds.hi);
        let corners = [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)];
        let key = |c: &(f64, f64)| {
            let (x, _, d) = proj.pixel(&Vector3::new(c.0, c.1, lo.z));
            (x / 3.0).round() * 1e6 + d
        };
        corners
            .iter()
            .copied()
            .min_by(|a, b| key(a).total_cmp(&key(b)))
            .unwrap_or((lo.x, lo.y))
    }

    /// The floor and its grid (and the z axis line).
    pub fn floor<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        proj: &Projector,
    ) -> Result<(), String> {
        let (lo, hi) = (self.bounds.lo, self.bounds.hi);
        let z0 = lo.z;
        let at = |x: f64, y: f64, z: f64| proj.px(&Vector3::new(x, y, z));
        let grid = RGBColor(0xd4, 0xd4, 0xd4);
        let edge = RGBColor(0x80, 0x80, 0x80);
        let floor = [
            at(lo.x, lo.y, z0),
            at(hi.x, lo.y, z0),
            at(hi.x, hi.y, z0),
            at(lo.x, hi.y, z0),
        ];
        area.draw(&Polygon::new(
            floor.to_vec(),
            RGBColor(0xf3, 0xf3, 0xf3).filled(),
        ))
        .map_err(|e| e.to_string())?;
        for x in ticks(lo.x, hi.x, self.step) {
            Self::line(area, at(x, lo.y, z0), at(x, hi.y, z0), grid)?;
        }
        for y in ticks(lo.y, hi.y, self.step) {
            Self::line(area, at(lo.x, y, z0), at(hi.x, y, z0), grid)?;
        }
        for i in 0..4 {
            Self::line(area, floor[i], floor[(i + 1) % 4], edge)?;
        }
        let (cx, cy) = self.z_corner(proj);
        Self::line(area, at(cx, cy, z0), at(cx, cy, hi.z), edge)?;
        for z in ticks(lo.z, hi.z, self.z_step) {
            let p = at(cx, cy, z);
            Self::line(area, p, (p.0 - 5, p.1), edge)?;
        }
        Ok(())
    }

    /// Tick labels on the two floor edges nearest the camera and on the z
    /// axis, with the axis names.
    pub fn labels<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        proj: &Projector,
    ) -> Result<(), String> {
        let b = &self.bounds;
        let (lo, hi, mid) = (b.lo, b.hi, b.center());
        let z0 = lo.z;
        let pix = |x: f64, y: f64, z: f64| {
            let (a, b, _) = proj.pixel(&Vector3::new(x, y, z));
            (a, b)
        };
        let t = proj.camera.toward();
        let y_front = if t.y > 0.0 { hi.y } else { lo.y };
        let x_front = if t.x > 0.0 { hi.x } else { lo.x };
        let floor_mid = pix(mid.x, mid.y, z0);
        // labels of an edge from p to q go out along the edge's screen normal
        let label_edge = |p: (f64, f64),
                          q: (f64, f64),
                          values: &[(f64, (f64, f64))],
                          step: f64,
                          name: &str,
                          shift: f64|
         -> Result<(), String> {
            let (ex, ey) = (q.0 - p.0, q.1 - p.1);
            let len = (ex * ex + ey * ey).sqrt().max(1e-9);
            let mut n = (-ey / len, ex / len);
            let m = ((p.0 + q.0) / 2.0, (p.1 + q.1) / 2.0);
            // the name sits between two ticks
            let f = 0.5 + shift.clamp(0.0, 0.5);
            let name_at = (p.0 + f * ex, p.1 + f * ey);
            if n.0 * (m.0 - floor_mid.0) + n.1 * (m.1 - floor_mid.1) < 0.0 {
                n = (-n.0, -n.1);
            }
            let h = if n.0 < -0.4 {
                HPos::Right
            } else if n.0 > 0.4 {
                HPos::Left
            } else {
                HPos::Center
            };
            let v = if n.1 < -0.4 {
                VPos::Bottom
            } else if n.1 > 0.4 {
                VPos::Top
            } else {
                VPos::Center
            };
            let at = |c: (f64, f64), k: f64| {
                (
                    (c.0 + k * n.0).round() as i32,
                    (c.1 + k * n.1).round() as i32,
                )
            };
            for (value, c) in values {
                text(
                    area,
                    &fmt_tick(*value, step),
                    at(*c, 9.0),
                    13.0,
                    h,
                    v,
                    BLACK_RGB,
                )?;
            }
            text(area, name, at(name_at, 30.0), 14.0, h, v, BLACK_RGB)
        };
        let xs: Vec<(f64, (f64, f64))> = ticks(lo.x, hi.x, self.step)
            .into_iter()
            .map(|x| (x, pix(x, y_front, z0)))
            .collect();
        label_edge(
            pix(lo.x, y_front, z0),
            pix(hi.x, y_front, z0),
            &xs,
            self.step,
            "x (m)",
            0.5 * self.step / (hi.x - lo.x).max(1e-9),
        )?;
        let ys: Vec<(f64, (f64, f64))> = ticks(lo.y, hi.y, self.step)
            .into_iter()
            .map(|y| (y, pix(x_front, y, z0)))
            .collect();
        label_edge(
            pix(x_front, lo.y, z0),
            pix(x_front, hi.y, z0),
            &ys,
            self.step,
            "y (m)",
            0.5 * self.step / (hi.y - lo.y).max(1e-9),
        )?;
        let (cx, cy) = self.z_corner(proj);
        let at = |x: f64, y: f64, z: f64| proj.px(&Vector3::new(x, y, z));
        for z in ticks(lo.z, hi.z, self.z_step) {
            let p = at(cx, cy, z);
            text(
                area,
                &fmt_tick(z, self.z_step),
                (p.0 - 8, p.1),
                13.0,
                HPos::Right,
                VPos::Center,
                BLACK_RGB,
            )?;
        }
        let top = at(cx, cy, hi.z);
        text(
            area,
            "z (m)",
            (top.0, top.1 - 10),
            14.0,
            HPos::Center,
            VPos::Bottom,
            BLACK_RGB,
        )?;
        Ok(())
    }
}

/// Black as an [`RGBColor`].
pub(crate) const BLACK_RGB: RGBColor = RGBColor(0, 0, 0);
