//! A smooth minimum scaling of two polytopes: the central-path point of
//! the minimum-scaling LP at a fixed barrier parameter, with its exact
//! first and second derivatives (implicit function theorem).
//!
//! Body `B` (facet rows `a_k . u <= b_k` in its frame, centre `c` = its
//! interior point, `bt_k = b_k - a_k . c > 0`) at rotation `R` and world
//! centre `p` scaled by `alpha` is `{x : s_k >= 0}` with the slacks
//!
//! ```text
//!   s_k(z, theta) = n_k . (p - x) + alpha bt_k,    n_k = R a_k,   z = (x, alpha)
//! ```
//!
//! The minimum scaling `alpha*` is the LP `min alpha s.t. s_k >= 0` over the
//! facets of both bodies. Its value is not differentiable where the active
//! set changes (two parallel faces in contact: a kink in every rotation that
//! tilts one of them). With a fixed barrier parameter `mu > 0` the
//! *central point*
//!
//! ```text
//!   z_mu = argmin  f(z) = alpha - mu sum_k ln s_k(z)
//! ```
//!
//! is unique (the barrier Hessian `H = mu sum_k sigma_k sigma_k^T / s_k^2`,
//! `sigma_k = d s_k / d z = (-n_k, bt_k)`, is positive definite since the
//! rows span `R^4`) and an analytic function of the poses. At it the
//! multipliers `lambda_k = mu / s_k` are dual feasible with duality gap
//! `sum_k lambda_k s_k = m mu` (`m` rows), so
//!
//! ```text
//!   alpha_mu - m mu  <=  alpha*  <=  alpha_mu.
//! ```
//!
//! [`central_scaling`] returns the lower bound `alpha_lb = alpha_mu - m mu`:
//! a smooth function whose `alpha_lb >= 1` still proves that the exact
//! polytopes do not overlap, and that is at most `m mu` below the LP value.
//!
//! **Solve.** The LP is solved by the dedicated simplex
//! ([`crate::small_lp`]); Newton's method on `f` starts from its vertex
//! with `alpha` raised by `m mu` (strictly inside) and is damped
//! (feasibility and Armijo backtracking) until the self-concordant Newton
//! decrement `lambda^2 / mu` is below `1e-14`, then takes one more full
//! step (the decrement after it is at rounding level).
//!
//! **Relative barrier** ([`Barrier::Relative`]). The slacks of the central
//! point above are about `mu bt_k` whatever the scaling, so its smoothing
//! width in a rotation (lever arm about `alpha` times the body size)
//! shrinks like `mu / alpha`. In the perspective variables
//! `y = (w, t) = (x / alpha, 1 / alpha)` (`alpha > 0`) the rows are affine,
//! `s_k / alpha = bt_k + t n_k . p - n_k . w`, and the LP is
//! `max ln t s.t. s_k / alpha >= 0` (the same optimum, `t* = 1 / alpha*`).
//! Its central point
//!
//! ```text
//!   y_mu = argmax  F(y) = ln t + mu sum_k ln (s_k / alpha)
//! ```
//!
//! is unique (`F` strictly concave: `ln t` is concave and the rows span
//! `R^4`) and, in `z`, the unique stationary point of
//!
//! ```text
//!   f(z) = -F = (1 + m mu) ln alpha - mu sum_k ln s_k(z)
//! ```
//!
//! (`z -> y` is a diffeomorphism of `alpha > 0`; at the stationary point
//! `grad2_z f = J^T grad2_y (-F) J` is positive definite). Bound: with
//! `lambda_k = mu / (s_k / alpha) >= 0` the Lagrangian
//! `L(y, lambda) = ln t + sum lambda_k s_k / alpha` is concave in `y` and
//! stationary at `y_mu`, so the dual function is
//! `sup_y L = ln t_mu + m mu`, and weak duality gives `ln t* <= ln t_mu + m mu`:
//!
//! ```text
//!   alpha_mu exp(-m mu)  <=  alpha*  <=  alpha_mu,
//! ```
//!
//! and [`central_scaling_with`] returns `alpha_lb = alpha_mu exp(-m mu)`.
//! Stationarity in `alpha` gives `sum_k lambda_k bt_k = (1 + m mu) / alpha`
//! with `lambda_k = mu / s_k`, so the slacks are now about `mu alpha bt_k`:
//! the width in a rotation no longer shrinks with `alpha`. Newton's method
//! runs in `y` (about the midpoint of the centres), damped as above on the
//! self-concordant `-F / mu`, from the LP vertex with `alpha` raised by
//! `m mu`. The derivatives are those below with `f`'s extra term: `H`
//! gains `-(1 + m mu) / alpha^2` in its `alpha-alpha` entry (which changes
//! `dz / dtheta` and `v`), and `d2 alpha / dtheta2` gains
//! `-2 (1 + m mu) v_alpha (d alpha / dtheta)(d alpha / dtheta)^T / alpha^3`
//! (the third derivative of the logarithm along the total derivative);
//! both are then scaled by `exp(-m mu)`.
//!
//! **Derivatives.** The parameters are `theta = (r_1, r_2, r_3, p)` of each
//! body (the columns of `R` and the world centre; 24 for the pair), so that
//! `n_k = sum_j a_kj r_j` and `s_k` is bilinear in `theta` and `z`. With
//! `G = grad_z f = e_4 - mu sum sigma_k / s_k = 0`, the implicit function
//! theorem gives
//!
//! ```text
//!   dz/dtheta = -H^{-1} G_theta,    G_theta = mu sum_k [sigma_k tau_k^T / s_k^2 - (d sigma_k/d theta) / s_k]
//! ```
//!
//! (`tau_k = d s_k / d theta`: `a_kj (p - x)` on `r_j`, `n_k` on `p`), and
//! `d alpha / d theta` is its last row. Differentiating `G(z(theta), theta) = 0`
//! once more and contracting with `v = H^{-1} e_4` gives, with the total
//! derivatives `sh_k = tau_k + (dz/dtheta)^T sigma_k`, `c_k = sigma_k . v`,
//! `ch_k = d c_k / d theta` (`-a_kj v_x` on `r_j`) and
//! `Q_k = sum_j a_kj (P_j^T M + M^T P_j)` (`P_j` picks the `r_j` block of
//! the row's body, `M = P_p - dx/dtheta`),
//!
//! ```text
//!   d2 alpha / dtheta2 = mu sum_k [ 2 c_k sh_k sh_k^T / s_k^3 - (ch_k sh_k^T + sh_k ch_k^T + c_k Q_k) / s_k^2 ].
//! ```
//!
//! Both are checked against finite differences in the tests, for both
//! barriers.

use crate::error::{GeometryError, Result};
use crate::polytope::Polytope;
use crate::small_lp::solve_small_lp;
use nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector3, Vector4};

/// Most Newton iterations of the centring.
const MAX_NEWTON: usize = 200;

/// One body of a [`central_scaling`] query: its polytope, rotation and
/// world centre (the image of [`Polytope::interior_point`]).
#[derive(Debug, Clone, Copy)]
pub struct ScaledBody<'a> {
    /// The polytope in its body frame.
    pub polytope: &'a Polytope,
    /// The body's rotation (body to world).
    pub rotation: Matrix3<f64>,
    /// The world position of the polytope's interior point.
    pub centre: Vector3<f64>,
}

/// The result of [`central_scaling`].
#[derive(Debug, Clone, PartialEq)]
pub struct CentralScaling {
    /// The smooth lower bound `alpha_mu - m mu` of the minimum scaling.
    pub alpha: f64,
    /// The central point `z_mu = (x, alpha_mu)`.
    pub z: Vector4<f64>,
    /// `alpha_mu - alpha`: the duality gap `m mu` ([`Barrier::Absolute`]),
    /// `alpha_mu (1 - exp(-m mu))` ([`Barrier::Relative`]).
    pub gap: f64,
    /// Newton iterations of the centring.
    pub iterations: usize,
    /// `d alpha / d theta`, `theta = (r_1, r_2, r_3, p)` of body a, then of body b.
    pub gradient: SVector<f64, 24>,
    /// `d2 alpha / d theta2` (when asked for).
    pub hessian: Option<SMatrix<f64, 24, 24>>,
}

struct Row {
    /// Which body (0 = a, 1 = b).
    body: usize,
    /// Body-frame normal.
    a: Vector3<f64>,
    /// World normal.
    n: Vector3<f64>,
    bt: f64,
}

fn rows(a: &ScaledBody, b: &ScaledBody) -> Result<Vec<Row>> {
    let mut out = Vec::with_capacity(a.polytope.num_facets() + b.polytope.num_facets());
    for (body, sb) in [a, b].into_iter().enumerate() {
        let c = sb.polytope.interior_point().coords;
        for (k, (an, off)) in sb
            .polytope
            .normals()
            .iter()
            .zip(sb.polytope.offsets())
            .enumerate()
        {
            let bt = off - an.dot(&c);
            if !(bt > 0.0 && bt.is_finite()) {
                return Err(GeometryError::InvalidParameter {
                    what: format!(
                        "body {body} facet {k}: the centre is not strictly inside (b - a.c = {bt:e})"
                    ),
                });
            }
            out.push(Row {
                body,
                a: *an,
                n: sb.rotation * an,
                bt,
            });
        }
    }
    Ok(out)
}

fn slack(r: &Row, centres: &[Vector3<f64>; 2], z: &Vector4<f64>) -> f64 {
    let x = Vector3::new(z[0], z[1], z[2]);
    r.n.dot(&(centres[r.body] - x)) + z[3] * r.bt
}

fn sigma(r: &Row) -> Vector4<f64> {
    Vector4::new(-r.n.x, -r.n.y, -r.n.z, r.bt)
}

/// The barrier objective `f(z)` (`+inf` outside).
fn objective(rs: &[Row], centres: &[Vector3<f64>; 2], z: &Vector4<f64>, mu: f64) -> f64 {
    let mut f = z[3];
    for r in rs {
        let s = slack(r, centres, z);
        if s <= 0.0 {
            return f64::INFINITY;
        }
        f -= mu * s.ln();
    }
    f
}

/// Which barrier problem defines the central point (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Barrier {
    /// `min alpha - mu sum ln s_k`; lower bound `alpha_mu - m mu`.
    #[default]
    Absolute,
    /// `min (1 + m mu) ln alpha - mu sum ln s_k` (the central point of
    /// `max ln t` in the perspective variables `t = 1 / alpha`); lower
    /// bound `alpha_mu exp(-m mu)`.
    Relative,
}

/// The central point of the minimum-scaling LP of `a` and `b` at barrier
/// parameter `mu`, the smooth lower bound `alpha_mu - m mu` of the minimum
/// scaling and its derivatives (see the module docs). `warm`: a previous
/// central point to start from, used if strictly inside.
pub fn central_scaling(
    a: &ScaledBody,
    b: &ScaledBody,
    mu: f64,
    warm: Option<&Vector4<f64>>,
    hessian: bool,
) -> Result<CentralScaling> {
    central_scaling_with(a, b, mu, Barrier::Absolute, warm, hessian)
}

/// [`central_scaling`] with the barrier problem `barrier`: for
/// [`Barrier::Relative`] the lower bound is `alpha_mu exp(-m mu)`.
pub fn central_scaling_with(
    a: &ScaledBody,
    b: &ScaledBody,
    mu: f64,
    barrier: Barrier,
    warm: Option<&Vector4<f64>>,
    hessian: bool,
) -> Result<CentralScaling> {
    if !(mu > 0.0 && mu.is_finite()) {
        return Err(GeometryError::InvalidParameter {
            what: format!("barrier parameter mu must be positive and finite, got {mu}"),
        });
    }
    for (i, sb) in [a, b].iter().enumerate() {
        if sb
            .rotation
            .iter()
            .chain(sb.centre.iter())
            .any(|v| !v.is_finite())
        {
            return Err(GeometryError::NonFinite {
                what: format!("pose of body {i}"),
                value: f64::NAN,
            });
        }
    }
    let rs = rows(a, b)?;
    let m = rs.len();
    let centres = [a.centre, b.centre];
    let gap = m as f64 * mu;
    if barrier == Barrier::Relative {
        return relative(&rs, &centres, mu, warm, hessian);
    }
    let inside = |z: &Vector4<f64>| rs.iter().all(|r| slack(r, &centres, z) > 0.0);
    let z = match warm.filter(|w| inside(w)) {
        Some(w) => *w,
        None => start(&rs, &centres, gap),
    };
    let (z, iterations) = damped_newton(
        z,
        mu,
        inside,
        |z| objective(&rs, &centres, z, mu),
        |z| grad_hess(&rs, &centres, z, mu),
    )?;
    let (gradient, hess) = derivatives(&rs, &centres, &z, mu, None, hessian)?;
    Ok(CentralScaling {
        alpha: z[3] - gap,
        z,
        gap,
        iterations,
        gradient,
        hessian: hess,
    })
}

/// The [`Barrier::Relative`] central point. Newton's method runs in the
/// perspective variables `y = (w, t) = ((x - o) / alpha, 1 / alpha)`
/// (`o` the midpoint of the centres), where the rows are affine,
/// `s_k / alpha = bt_k + t n_k . (p - o) - n_k . w`, and the objective
/// `-ln t - mu sum ln (s_k / alpha)` is strictly convex and, over `mu`,
/// self-concordant.
fn relative(
    rs: &[Row],
    centres: &[Vector3<f64>; 2],
    mu: f64,
    warm: Option<&Vector4<f64>>,
    hessian: bool,
) -> Result<CentralScaling> {
    let m = rs.len() as f64;
    let o = 0.5 * (centres[0] + centres[1]);
    // rho_k . y + bt_k = s_k / alpha.
    let rho: Vec<Vector4<f64>> = rs
        .iter()
        .map(|r| {
            let np = r.n.dot(&(centres[r.body] - o));
            Vector4::new(-r.n.x, -r.n.y, -r.n.z, np)
        })
        .collect();
    let shat = |y: &Vector4<f64>, k: usize| rs[k].bt + rho[k].dot(y);
    let inside = |y: &Vector4<f64>| y[3] > 0.0 && (0..rs.len()).all(|k| shat(y, k) > 0.0);
    let phi = |y: &Vector4<f64>| {
        if !inside(y) {
            return f64::INFINITY;
        }
        let mut f = -y[3].ln();
        for k in 0..rs.len() {
            f -= mu * shat(y, k).ln();
        }
        f
    };
    let to_y = |z: &Vector4<f64>| {
        let x = Vector3::new(z[0], z[1], z[2]) - o;
        Vector4::new(x.x / z[3], x.y / z[3], x.z / z[3], 1.0 / z[3])
    };
    let y = match warm.filter(|w| w[3] > 0.0).map(to_y).filter(inside) {
        Some(y) => y,
        None => {
            let mut z = start(rs, centres, m * mu);
            z[3] = z[3].max(1e-9);
            to_y(&z)
        }
    };
    let (y, iterations) = damped_newton(y, mu, inside, phi, |y| {
        let mut g = Vector4::new(0.0, 0.0, 0.0, -1.0 / y[3]);
        let mut h = Matrix4::zeros();
        h[(3, 3)] = 1.0 / (y[3] * y[3]);
        for (k, rk) in rho.iter().enumerate() {
            let s = shat(y, k);
            g -= (mu / s) * rk;
            h += (mu / (s * s)) * rk * rk.transpose();
        }
        (g, h)
    })?;
    let alpha_mu = 1.0 / y[3];
    let z = Vector4::new(
        y[0] * alpha_mu + o.x,
        y[1] * alpha_mu + o.y,
        y[2] * alpha_mu + o.z,
        alpha_mu,
    );
    let (gradient, hess) = derivatives(rs, centres, &z, mu, Some(1.0 + m * mu), hessian)?;
    let factor = (-m * mu).exp();
    Ok(CentralScaling {
        alpha: factor * alpha_mu,
        z,
        gap: alpha_mu - factor * alpha_mu,
        iterations,
        gradient: factor * gradient,
        hessian: hess.map(|h| factor * h),
    })
}

/// Damped Newton's method on a barrier objective `f` (self-concordant
/// after division by `mu`) from the strictly feasible `x`: the Newton
/// step of `grad_hess` (gradient and Hessian of `f`), a full step while
/// the self-concordant decrement `lambda^2 / mu` is below 0.04 (it stays
/// inside), else Armijo backtracking on `f` (infinite outside); once the
/// decrement is below `1e-14`, one more full step (quadratic convergence:
/// the decrement after it is at rounding level). Returns the point and
/// the Newton iterations.
fn damped_newton(
    mut x: Vector4<f64>,
    mu: f64,
    inside: impl Fn(&Vector4<f64>) -> bool,
    f: impl Fn(&Vector4<f64>) -> f64,
    grad_hess: impl Fn(&Vector4<f64>) -> (Vector4<f64>, Matrix4<f64>),
) -> Result<(Vector4<f64>, usize)> {
    if !inside(&x) {
        return Err(GeometryError::NoConvergence {
            solver: "central minimum scaling",
            reason: "no strictly feasible start".into(),
        });
    }
    let mut iterations = 0;
    let mut converged = false;
    while iterations < MAX_NEWTON {
        let (g, h) = grad_hess(&x);
        let Some(dx) = solve4(&h, &(-g)) else {
            break;
        };
        let dec = -g.dot(&dx); // lambda^2 (of f, not f / mu)
        if !dec.is_finite() {
            break;
        }
        if dec / mu < 1e-14 {
            let xt = x + dx;
            if inside(&xt) {
                x = xt;
            }
            converged = true;
            break;
        }
        iterations += 1;
        let f0 = f(&x);
        let full = dec / mu < 0.04; // lambda_sc < 0.2: the full step stays inside
        let mut t = 1.0;
        loop {
            let xt = x + t * dx;
            let ft = f(&xt);
            if ft.is_finite() && (full || ft <= f0 - 0.25 * t * dec) {
                x = xt;
                break;
            }
            t *= 0.5;
            if t < 1e-20 {
                break;
            }
        }
        if t < 1e-20 {
            // No decrease possible: at rounding level of the optimum.
            converged = dec / mu < 1e-12;
            break;
        }
    }
    if !converged {
        return Err(GeometryError::NoConvergence {
            solver: "central minimum scaling",
            reason: format!("Newton's method did not converge in {iterations} iterations"),
        });
    }
    Ok((x, iterations))
}

/// A strictly feasible start: the LP vertex with `alpha` raised by `gap`,
/// or, without an LP solution, the midpoint of the centres with a large
/// enough `alpha`.
fn start(rs: &[Row], centres: &[Vector3<f64>; 2], gap: f64) -> Vector4<f64> {
    let g: Vec<Vector4<f64>> = rs.iter().map(|r| -sigma(r)).collect();
    let h: Vec<f64> = rs.iter().map(|r| r.n.dot(&centres[r.body])).collect();
    if let Some(sol) = solve_small_lp(&Vector4::new(0.0, 0.0, 0.0, 1.0), &g, &h) {
        let mut z = sol.z;
        z[3] += gap.max(1e-12 * (1.0 + z[3].abs()));
        let smin = rs
            .iter()
            .map(|r| slack(r, centres, &z))
            .fold(f64::INFINITY, f64::min);
        if smin > 0.0 {
            return z;
        }
    }
    let x = 0.5 * (centres[0] + centres[1]);
    let mut alpha: f64 = 0.0;
    for r in rs {
        alpha = alpha.max(r.n.dot(&(x - centres[r.body])) / r.bt);
    }
    Vector4::new(x.x, x.y, x.z, alpha + 1.0 + gap)
}

fn grad_hess(
    rs: &[Row],
    centres: &[Vector3<f64>; 2],
    z: &Vector4<f64>,
    mu: f64,
) -> (Vector4<f64>, Matrix4<f64>) {
    let mut g = Vector4::new(0.0, 0.0, 0.0, 1.0);
    let mut h = Matrix4::zeros();
    for r in rs {
        let s = slack(r, centres, z);
        let sg = sigma(r);
        g -= (mu / s) * sg;
        h += (mu / (s * s)) * sg * sg.transpose();
    }
    (g, h)
}

fn solve4(h: &Matrix4<f64>, r: &Vector4<f64>) -> Option<Vector4<f64>> {
    h.cholesky()
        .map(|c| c.solve(r))
        .or_else(|| h.lu().solve(r))
        .filter(|v| v.iter().all(|x| x.is_finite()))
}

type Grad = SVector<f64, 24>;
type Hess = SMatrix<f64, 24, 24>;

/// Offset of body `body`'s block `r_j` (`j` in 0..3) or `p` (`j = 3`) in `theta`.
fn off(body: usize, j: usize) -> usize {
    12 * body + 3 * j
}

fn derivatives(
    rs: &[Row],
    centres: &[Vector3<f64>; 2],
    z: &Vector4<f64>,
    mu: f64,
    log_coef: Option<f64>,
    want_hessian: bool,
) -> Result<(Grad, Option<Hess>)> {
    let x = Vector3::new(z[0], z[1], z[2]);
    let mut h = Matrix4::zeros();
    if let Some(c) = log_coef {
        // f = c ln alpha - mu sum ln s_k: d2 (c ln alpha) / d alpha2.
        h[(3, 3)] -= c / (z[3] * z[3]);
    }
    let mut g_theta = SMatrix::<f64, 4, 24>::zeros();
    let mut s_all = Vec::with_capacity(rs.len());
    let mut tau_all: Vec<Grad> = Vec::with_capacity(rs.len());
    for r in rs {
        let s = slack(r, centres, z);
        let sg = sigma(r);
        h += (mu / (s * s)) * sg * sg.transpose();
        let d = centres[r.body] - x;
        let mut tau = Grad::zeros();
        for j in 0..3 {
            tau.fixed_rows_mut::<3>(off(r.body, j))
                .copy_from(&(r.a[j] * d));
        }
        tau.fixed_rows_mut::<3>(off(r.body, 3)).copy_from(&r.n);
        g_theta += (mu / (s * s)) * sg * tau.transpose();
        // - (d sigma / d theta) / s: sigma_x = -n = -sum_j a_j r_j.
        for j in 0..3 {
            for i in 0..3 {
                g_theta[(i, off(r.body, j) + i)] += mu * r.a[j] / s;
            }
        }
        s_all.push(s);
        tau_all.push(tau);
    }
    let chol = h.cholesky().ok_or_else(|| GeometryError::NoConvergence {
        solver: "central minimum scaling",
        reason: "the barrier Hessian is singular".into(),
    })?;
    let dz = -chol.solve(&g_theta); // 4 x 24
    let gradient: Grad = dz.row(3).transpose();
    if !want_hessian {
        return Ok((gradient, None));
    }
    let v = chol.solve(&Vector4::new(0.0, 0.0, 0.0, 1.0));
    let vx = Vector3::new(v[0], v[1], v[2]);
    let dx = dz.fixed_rows::<3>(0).into_owned(); // 3 x 24
    let mut hess = Hess::zeros();
    for (k, r) in rs.iter().enumerate() {
        let s = s_all[k];
        let sg = sigma(r);
        let sh: Grad = tau_all[k] + dz.transpose() * sg;
        let c = sg.dot(&v);
        let mut ch = Grad::zeros();
        for j in 0..3 {
            ch.fixed_rows_mut::<3>(off(r.body, j))
                .copy_from(&(-r.a[j] * vx));
        }
        // Q = sum_j a_j (P_j^T M + M^T P_j), M = P_p - dx/dtheta.
        let mut mmat = -dx;
        for i in 0..3 {
            mmat[(i, off(r.body, 3) + i)] += 1.0;
        }
        let mut q = Hess::zeros();
        for j in 0..3 {
            if r.a[j] == 0.0 {
                continue;
            }
            let o = off(r.body, j);
            // P_j^T M: rows o..o+3 get a_j M.
            for i in 0..3 {
                for col in 0..24 {
                    let val = r.a[j] * mmat[(i, col)];
                    q[(o + i, col)] += val;
                    q[(col, o + i)] += val;
                }
            }
        }
        // hess += w sh sh^T - b (S + S^T + c Q) with S = sh ch^T, element
        // by element in the order of the matrix expression (the same
        // rounding), without its 24 x 24 temporaries.
        let wsh = (2.0 * mu * c / (s * s * s)) * sh;
        let b = mu / (s * s);
        for col in 0..24 {
            for row in 0..24 {
                let sym = sh[row] * ch[col] + sh[col] * ch[row];
                hess[(row, col)] += wsh[row] * sh[col] - b * (sym + c * q[(row, col)]);
            }
        }
    }
    if let Some(c) = log_coef {
        // The third derivative of c ln alpha along the total d alpha / d theta.
        let al = z[3];
        hess -= (2.0 * c * v[3] / (al * al * al)) * gradient * gradient.transpose();
    }
    Ok((gradient, Some(hess)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::rpy_rotation;

    fn body<'a>(p: &'a Polytope, q: &[f64; 6]) -> ScaledBody<'a> {
        let r = rpy_rotation(q[3], q[4], q[5]);
        let t = Vector3::new(q[0], q[1], q[2]);
        ScaledBody {
            polytope: p,
            rotation: r,
            centre: r * p.interior_point().coords + t,
        }
    }

    fn theta(a: &ScaledBody, b: &ScaledBody) -> Grad {
        let mut t = Grad::zeros();
        for (i, sb) in [a, b].iter().enumerate() {
            for j in 0..3 {
                t.fixed_rows_mut::<3>(off(i, j))
                    .copy_from(&sb.rotation.column(j));
            }
            t.fixed_rows_mut::<3>(off(i, 3)).copy_from(&sb.centre);
        }
        t
    }

    fn from_theta<'a>(pa: &'a Polytope, pb: &'a Polytope, t: &Grad) -> [ScaledBody<'a>; 2] {
        let mk = |p: &'a Polytope, i: usize| {
            let r = Matrix3::from_columns(&[
                t.fixed_rows::<3>(off(i, 0)).into_owned(),
                t.fixed_rows::<3>(off(i, 1)).into_owned(),
                t.fixed_rows::<3>(off(i, 2)).into_owned(),
            ]);
            ScaledBody {
                polytope: p,
                rotation: r,
                centre: t.fixed_rows::<3>(off(i, 3)).into_owned(),
            }
        };
        [mk(pa, 0), mk(pb, 1)]
    }

    #[test]
    fn bounds_the_lp_value_and_matches_finite_differences() {
        let pa = Polytope::cuboid(Vector3::new(0.2, 0.1, 0.1)).unwrap();
        let pb = Polytope::from_vertices(&[
            nalgebra::Point3::new(-0.2, -0.4, -0.4),
            nalgebra::Point3::new(0.1, 0.4, -0.3),
            nalgebra::Point3::new(-0.3, 0.2, 0.6),
            nalgebra::Point3::new(0.2, -0.1, 0.4),
        ])
        .unwrap();
        let cases = [
            ([0.0; 6], [0.6, 0.05, 0.0, 0.0, 0.0, 0.0]), // parallel faces (degenerate LP)
            (
                [0.0, 0.0, 0.0, 0.1, -0.2, 0.3],
                [0.3, 0.2, -0.1, 0.4, 0.1, -0.2],
            ),
            (
                [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
                [0.15, 0.02, 0.01, 0.2, 0.0, 0.1],
            ), // overlapping
        ];
        for (barrier, mu, tol) in [
            (Barrier::Absolute, 1e-3, 1e-5),
            (Barrier::Absolute, 1e-2, 1e-6),
            (Barrier::Relative, 1e-3, 1e-5),
            (Barrier::Relative, 1e-2, 1e-6),
        ] {
            for (qa, qb) in &cases {
                let (a, b) = (body(&pa, qa), body(&pb, qb));
                let r = central_scaling_with(&a, &b, mu, barrier, None, true).unwrap();
                let lp = crate::min_scaling::min_scaling_lp(
                    &pa,
                    &crate::pose::Pose::from_xyz_rpy(qa[0], qa[1], qa[2], qa[3], qa[4], qa[5]),
                    &pb,
                    &crate::pose::Pose::from_xyz_rpy(qb[0], qb[1], qb[2], qb[3], qb[4], qb[5]),
                );
                if let Ok((alpha_lp, _)) = lp {
                    assert!(r.alpha <= alpha_lp + 1e-12, "{} > {alpha_lp}", r.alpha);
                    assert!(r.alpha + r.gap >= alpha_lp - 1e-12);
                }
                let t0 = theta(&a, &b);
                let f = |t: &Grad| {
                    let [a, b] = from_theta(&pa, &pb, t);
                    central_scaling_with(&a, &b, mu, barrier, None, false).unwrap()
                };
                let hs = r.hessian.unwrap();
                let scale = hs.amax().max(1.0);
                for i in 0..24 {
                    let e = 1e-6;
                    let mut tp = t0;
                    tp[i] += e;
                    let mut tm = t0;
                    tm[i] -= e;
                    let (fp, fm) = (f(&tp), f(&tm));
                    let fd = (fp.alpha - fm.alpha) / (2.0 * e);
                    assert!(
                        (fd - r.gradient[i]).abs() < 1e-6 * r.gradient.amax().max(1.0),
                        "{barrier:?} mu {mu} grad {i}: {fd} vs {}",
                        r.gradient[i]
                    );
                    let fdh = (fp.gradient - fm.gradient) / (2.0 * e);
                    for j in 0..24 {
                        assert!(
                            (fdh[j] - hs[(i, j)]).abs() < tol * scale,
                            "{barrier:?} mu {mu} hess {i},{j}: {} vs {} (scale {scale})",
                            fdh[j],
                            hs[(i, j)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn rejects_bad_input() {
        let pa = Polytope::cuboid(Vector3::new(0.2, 0.1, 0.1)).unwrap();
        let a = body(&pa, &[0.0; 6]);
        let mut b = body(&pa, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(central_scaling(&a, &b, 0.0, None, false).is_err());
        b.centre.x = f64::NAN;
        assert!(central_scaling(&a, &b, 1e-3, None, false).is_err());
    }
}
