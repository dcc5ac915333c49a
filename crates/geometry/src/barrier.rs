//! Slow but certain convex routines on one smooth body: support point,
//! projection, and the deepest point.
//!
//! They are the reference the fast solvers are checked against. Each is a
//! log-barrier method: minimize `t f0(x) - ln(-g(x))` by damped Newton for
//! `t = 10^k / size`, each solve warm-started from the previous one and
//! kept strictly inside (`g < 0`) by backtracking; the objective error is
//! at most `1/t` (one constraint), so the final gap is `1e-11 size`. A few
//! Newton steps on the KKT system then polish the result (accepted only if
//! they lower the residual). No assumption but convexity of `g` and a
//! strictly interior start ([`SmoothConvex::interior_point`]).
//!
//! ```
//! use mott_geometry::{Sphere, barrier};
//! use nalgebra::{Point3, Vector3};
//! let s = Sphere::new(Point3::new(1.0, 0.0, 0.0), 0.5)?;
//! let (x, h) = barrier::support(&s, &Vector3::new(0.0, 1.0, 0.0))?;
//! assert!((h - 0.5).abs() < 1e-10 && (x - Vector3::new(1.0, 0.5, 0.0)).norm() < 1e-6);
//! let (p, d) = barrier::project(&s, &Vector3::new(3.0, 0.0, 0.0))?;
//! assert!((d - 1.5).abs() < 1e-10 && (p.x - 1.5).abs() < 1e-6);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::convex::SmoothConvex;
use crate::error::{GeometryError, Result};
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// Newton decrement (squared, halved) below which a centering step stops.
const CENTER_TOL: f64 = 1e-13;

fn solve_spd(h: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>> {
    if let Some(ch) = h.cholesky() {
        return Some(ch.solve(r));
    }
    let mut d = *h;
    let bump = 1e-12 * h.diagonal().amax().max(1e-300);
    for i in 0..3 {
        d[(i, i)] += bump;
    }
    d.cholesky()
        .map(|ch| ch.solve(r))
        .or_else(|| h.lu().solve(r))
}

/// Minimizes `f0` over `{g <= 0}` by the barrier method from `x0` (`g(x0) < 0`).
/// Returns the minimizer and the final `t`.
pub(crate) fn barrier_minimize<B, F>(
    body: &B,
    f0: F,
    x0: Vector3<f64>,
) -> Result<(Vector3<f64>, f64)>
where
    B: SmoothConvex + ?Sized,
    F: Fn(&Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>),
{
    let size = body.size().max(1e-300);
    if body.value(&x0) >= 0.0 {
        return Err(GeometryError::NoConvergence {
            solver: "barrier method",
            reason: "the start point is not strictly inside the body".into(),
        });
    }
    let mut x = x0;
    let mut t = 1.0 / size;
    let t_final = 1e11 / size;
    let phi = |x: &Vector3<f64>, t: f64| -> f64 {
        let g = body.value(x);
        if g >= 0.0 {
            f64::INFINITY
        } else {
            t * f0(x).0 - (-g).ln()
        }
    };
    loop {
        for _ in 0..300 {
            let (g, dg, hg) = body.evaluate(&x);
            let (_, df, hf) = f0(&x);
            let grad = df * t - dg / g;
            let hess = hf * t + dg * dg.transpose() / (g * g) - hg / g;
            let Some(mut dx) = solve_spd(&hess, &(-grad)) else {
                break;
            };
            // a (near) singular Hessian, e.g. at the apex of a gauge: cap the step
            if dx.norm() > 0.5 * size {
                dx *= 0.5 * size / dx.norm();
            }
            let dec = -grad.dot(&dx);
            if !(dec.is_finite()) || dec * 0.5 < CENTER_TOL {
                break;
            }
            let p0 = phi(&x, t);
            let mut s = 1.0;
            let mut moved = false;
            for _ in 0..60 {
                let xn = x + dx * s;
                if phi(&xn, t) <= p0 - 0.25 * s * dec {
                    x = xn;
                    moved = true;
                    break;
                }
                s *= 0.5;
            }
            if !moved {
                break;
            }
        }
        if t >= t_final {
            break;
        }
        t *= 10.0;
    }
    Ok((x, t))
}

/// The support point of `body` in direction `n` (body frame) and the
/// support value `h(n) = max {n . x : g(x) <= 0}`.
///
/// Fast path: Newton's method on the KKT system `grad g(x) = lambda n`,
/// `g(x) = 0` from `start` (or from the surface point between the interior
/// point and [`SmoothConvex::support_hint`]); a KKT point with `lambda > 0`
/// of a convex problem is its global maximum, so the result is accepted
/// only when the KKT residual is at round-off level. Otherwise the barrier
/// method decides.
pub fn support_from<B: SmoothConvex + ?Sized>(
    body: &B,
    n: &Vector3<f64>,
    start: Option<Vector3<f64>>,
) -> Result<(Vector3<f64>, f64)> {
    if let Some(x) = kkt_support(body, n, start) {
        return Ok((x, n.dot(&x)));
    }
    let u = n / n.norm().max(1e-300);
    let c = body.interior_point().coords;
    let ray = surface_toward(body, &(c + u * (2.0 * body.size())));
    for s in [None, Some(ray)] {
        if let Some(x) = kkt_support(body, n, s) {
            return Ok((x, n.dot(&x)));
        }
    }
    // last resort: the barrier method, then a verified KKT polish
    let (xb, _) = support_barrier(body, n)?;
    match kkt_support(body, n, Some(xb)) {
        Some(x) => Ok((x, n.dot(&x))),
        None => Err(GeometryError::NoConvergence {
            solver: "support point",
            reason: format!("no KKT point verified for direction {:?}", [n.x, n.y, n.z]),
        }),
    }
}

/// [`support_from`] without a warm start.
pub fn support<B: SmoothConvex + ?Sized>(
    body: &B,
    n: &Vector3<f64>,
) -> Result<(Vector3<f64>, f64)> {
    support_from(body, n, None)
}

/// A point of the surface on the segment from the interior point to `p`
/// (`p` itself if it is inside).
pub(crate) fn surface_toward<B: SmoothConvex + ?Sized>(body: &B, p: &Vector3<f64>) -> Vector3<f64> {
    surface_toward_steps(body, p, 40)
}

/// [`surface_toward`] with at most `steps` Newton steps along the segment.
/// `g` is convex along it, negative at the interior point and positive at
/// `p`, so Newton from `p` decreases monotonically to the surface (the
/// tangent of a convex function lies below it: no overshoot).
pub(crate) fn surface_toward_steps<B: SmoothConvex + ?Sized>(
    body: &B,
    p: &Vector3<f64>,
    steps: usize,
) -> Vector3<f64> {
    let c = body.interior_point().coords;
    let mut s = 1.0;
    for _ in 0..steps {
        let x = c + (p - c) * s;
        let (g, dg, _) = body.evaluate(&x);
        if g <= 0.0 {
            break;
        }
        let d = dg.dot(&(p - c));
        if d <= 0.0 {
            break;
        }
        let sn = s - g / d;
        if !(sn > 0.0 && sn < s) {
            break;
        }
        let done = s - sn < 1e-13 * s;
        s = sn;
        if done {
            break;
        }
    }
    c + (p - c) * s
}

fn kkt_support<B: SmoothConvex + ?Sized>(
    body: &B,
    n: &Vector3<f64>,
    start: Option<Vector3<f64>>,
) -> Option<Vector3<f64>> {
    let size = body.size().max(1e-300);
    let nn = n.norm();
    if nn.is_nan() || nn <= 0.0 {
        return None;
    }
    let u = n / nn;
    let mut x = match start {
        Some(s) if s.iter().all(|v| v.is_finite()) => s,
        _ => surface_toward(body, &body.support_hint(&u).coords),
    };
    let (_, dg, _) = body.evaluate(&x);
    let mut lam = dg.dot(&u).max(1e-3 * dg.norm());
    let resid = |x: &Vector3<f64>, lam: f64| -> (Vector4<f64>, f64) {
        let (g, dg, _) = body.evaluate(x);
        let r = dg - u * lam;
        let v = Vector4::new(r.x, r.y, r.z, g / size);
        (v, v.norm_squared())
    };
    let (mut r, mut m) = resid(&x, lam);
    for _ in 0..60 {
        let (_, dg, hg) = body.evaluate(&x);
        if m < 1e-30 * dg.norm_squared().max(1e-300) {
            break;
        }
        let mut a = Matrix4::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&hg);
        for i in 0..3 {
            a[(i, 3)] = -u[i];
            a[(3, i)] = dg[i] / size;
        }
        let d = a.lu().solve(&(-r))?;
        let mut s = 1.0;
        let mut ok = false;
        for _ in 0..30 {
            let xn = x + Vector3::new(d[0], d[1], d[2]) * s;
            let ln = lam + d[3] * s;
            let (rn, mn) = resid(&xn, ln);
            if mn < (1.0 - 1e-4 * s) * m {
                x = xn;
                lam = ln;
                r = rn;
                m = mn;
                ok = true;
                break;
            }
            s *= 0.5;
        }
        if !ok {
            break;
        }
    }
    let (g, dg, _) = body.evaluate(&x);
    let ok = lam > 0.0
        && g.abs() <= 1e-12 * size
        && (dg - u * lam).norm() <= 1e-10 * dg.norm()
        && x.iter().all(|v| v.is_finite());
    ok.then_some(x)
}

/// The support point by the barrier method alone (slow, certain).
pub fn support_barrier<B: SmoothConvex + ?Sized>(
    body: &B,
    n: &Vector3<f64>,
) -> Result<(Vector3<f64>, f64)> {
    let nn = *n;
    // start between the interior point and the surface (off a gauge's apex)
    let c = body.interior_point().coords;
    let u = nn / nn.norm().max(1e-300);
    let x0 = (c + surface_toward(body, &body.support_hint(&u).coords)) * 0.5;
    let x0 = if body.value(&x0) < 0.0 { x0 } else { c };
    let (mut x, _) = barrier_minimize(body, |x| (-nn.dot(x), -nn, Matrix3::zeros()), x0)?;
    // KKT polish: grad g(x) = lambda n, g(x) = 0
    let (g0, dg0, _) = body.evaluate(&x);
    let mut lam = dg0.dot(&nn) / nn.norm_squared().max(1e-300);
    let res = |x: &Vector3<f64>, lam: f64| -> (Vector4<f64>, f64) {
        let (g, dg, _) = body.evaluate(x);
        let r = dg - nn * lam;
        let v = Vector4::new(r.x, r.y, r.z, g);
        (v, v.norm())
    };
    let mut best = res(&x, lam).1;
    let _ = g0;
    for _ in 0..8 {
        let (g, dg, hg) = body.evaluate(&x);
        let r = dg - nn * lam;
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hg);
        for i in 0..3 {
            m[(i, 3)] = -nn[i];
            m[(3, i)] = dg[i];
        }
        let Some(d) = m.lu().solve(&(-Vector4::new(r.x, r.y, r.z, g))) else {
            break;
        };
        let xn = x + Vector3::new(d[0], d[1], d[2]);
        let ln = lam + d[3];
        let rn = res(&xn, ln).1;
        if rn < best {
            x = xn;
            lam = ln;
            best = rn;
        } else {
            break;
        }
    }
    Ok((x, nn.dot(&x)))
}

/// The point of `body` nearest to `v` and its distance (`0` and `v` itself
/// when `v` is inside).
pub fn project<B: SmoothConvex + ?Sized>(
    body: &B,
    v: &Vector3<f64>,
) -> Result<(Vector3<f64>, f64)> {
    if body.value(v) <= 0.0 {
        return Ok((*v, 0.0));
    }
    // fast path: Newton on the KKT system from the surface point toward v,
    // accepted with a KKT certificate (global for a convex body)
    if let Some(x) = kkt_project(body, v, surface_toward(body, v)) {
        return Ok((x, (x - v).norm()));
    }
    let (xb, _) = project_barrier(body, v)?;
    match kkt_project(body, v, xb) {
        Some(x) => Ok((x, (x - v).norm())),
        None => Err(GeometryError::NoConvergence {
            solver: "projection",
            reason: format!("no KKT point verified for the point {:?}", [v.x, v.y, v.z]),
        }),
    }
}

/// Newton on `x - v + mu grad g(x) = 0, g(x) = 0` from `x0`; `Some` only
/// with a certificate (`mu >= 0`, residuals at round-off level).
fn kkt_project<B: SmoothConvex + ?Sized>(
    body: &B,
    v: &Vector3<f64>,
    x0: Vector3<f64>,
) -> Option<Vector3<f64>> {
    let size = body.size().max(1e-300);
    let mut x = x0;
    let (_, dg0, _) = body.evaluate(&x);
    let mut mu = ((v - x).dot(&dg0) / dg0.norm_squared().max(1e-300)).max(0.0);
    let resid = |x: &Vector3<f64>, mu: f64| -> (Vector4<f64>, f64) {
        let (g, dg, _) = body.evaluate(x);
        let r = x - v + dg * mu;
        let q = Vector4::new(r.x, r.y, r.z, g);
        (q, q.norm_squared())
    };
    let (mut r, mut m) = resid(&x, mu);
    for _ in 0..60 {
        if m < 1e-32 * size * size {
            break;
        }
        let (_, dg, hg) = body.evaluate(&x);
        let mut a = Matrix4::zeros();
        a.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() + hg * mu));
        for i in 0..3 {
            a[(i, 3)] = dg[i];
            a[(3, i)] = dg[i];
        }
        let d = a.lu().solve(&(-r))?;
        let mut st = 1.0;
        let mut ok = false;
        for _ in 0..30 {
            let xn = x + Vector3::new(d[0], d[1], d[2]) * st;
            let mn = mu + d[3] * st;
            let (rn, mm) = resid(&xn, mn);
            if mm < (1.0 - 1e-4 * st) * m {
                x = xn;
                mu = mn;
                r = rn;
                m = mm;
                ok = true;
                break;
            }
            st *= 0.5;
        }
        if !ok {
            break;
        }
    }
    let (g, dg, _) = body.evaluate(&x);
    let dist = (x - v).norm();
    let ok = mu >= 0.0
        && g.abs() <= 1e-12 * size
        && (x - v + dg * mu).norm() <= 1e-10 * dist.max(1e-12 * size)
        && x.iter().all(|c| c.is_finite());
    ok.then_some(x)
}

/// The projection by the barrier method (slow; polished by Newton).
fn project_barrier<B: SmoothConvex + ?Sized>(
    body: &B,
    v: &Vector3<f64>,
) -> Result<(Vector3<f64>, f64)> {
    let vv = *v;
    let (mut x, _) = barrier_minimize(
        body,
        |x| {
            let d = x - vv;
            (0.5 * d.norm_squared(), d, Matrix3::identity())
        },
        body.interior_point().coords,
    )?;
    // KKT polish: x - v + mu grad g = 0, g = 0
    let (_, dg0, _) = body.evaluate(&x);
    let mut mu = (vv - x).dot(&dg0) / dg0.norm_squared().max(1e-300);
    let res = |x: &Vector3<f64>, mu: f64| -> f64 {
        let (g, dg, _) = body.evaluate(x);
        let r = x - vv + dg * mu;
        Vector4::new(r.x, r.y, r.z, g).norm()
    };
    let mut best = res(&x, mu);
    for _ in 0..8 {
        let (g, dg, hg) = body.evaluate(&x);
        let r = x - vv + dg * mu;
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() + hg * mu));
        for i in 0..3 {
            m[(i, 3)] = dg[i];
            m[(3, i)] = dg[i];
        }
        let Some(d) = m.lu().solve(&(-Vector4::new(r.x, r.y, r.z, g))) else {
            break;
        };
        let xn = x + Vector3::new(d[0], d[1], d[2]);
        let mn = mu + d[3];
        let rn = res(&xn, mn);
        if rn < best && mn >= 0.0 {
            x = xn;
            mu = mn;
            best = rn;
        } else {
            break;
        }
    }
    Ok((x, (x - vv).norm()))
}
