//! Smooth inner approximations of polytopes (paper section "Smooth
//! Approximations of Polyhedra").
//!
//! A polytope is `{x : y = A x - b <= 0}`. With `ybar_k = max over the
//! polytope of -y_k` (its width along facet normal `k`, one LP per facet,
//! paper section "Choosing bounds for the superquadric", see [`ybar`]) the
//! paper's smoothing is the superquadric
//!
//! ```text
//!     Paper:     s_k = 2 y_k / ybar_k + 1   (in [-1, 1] on the polytope)
//!                || s ||_{2 rho}^{2 rho} = sum_k s_k^{2 rho} <= 1
//! ```
//!
//! Because `s` reaches `-1` on the far side, the opposite facet counts as
//! much as the near one: a box face moves in by the factor `2^(-1/(2 rho))`.
//! The second smoothing of this crate is one-sided, with a steeper exponent:
//!
//! ```text
//!     OneSided:  t_k = 1 + y_k / ybar_k     (in [0, 1] on the polytope)
//!                || t ||_N^N = sum_k t_k^N <= 1,   N = 6 rho + 2
//! ```
//!
//! Far facets contribute about nothing (`t` is near 0 on the far side), so
//! faces barely move (a box face by 0.4 % of its half-width at rho 1). The
//! corners are what costs: `m` facets meeting at a vertex pull it in by
//! about `ybar log(m) / N` along each normal, against the paper's
//! `ybar log(2 m) / (4 rho)`; with `t` one-sided the exponent must be at
//! least about `5 rho` to halve that, and `6 rho + 2` halves the paper's
//! median error on the static pairs at every rho 1..9 (the `+ 2` is for
//! rho 1). The price is a steeper surface: `d t^N / dy = (6 rho + 2) / ybar`
//! at a face against the paper's `4 rho / ybar`, i.e. curvature about
//! 1.5-2 times the paper's at equal rho. Both sets are inside the polytope
//! (outside it some `y_k > 0`, so that term alone exceeds 1), convex (a
//! norm of an affine map) and strictly convex (the facet normals span
//! space), with infinitely smooth boundaries.
//!
//! `g`: the raw `sum s^(2 rho) - 1` is badly scaled at high rho (its
//! gradient is `~2 rho` on the surface and grows like `|s|^(2 rho - 1)`
//! off it), so the [`SmoothConvex`] implementation returns the
//! better-conditioned function with the same zero set
//!
//! ```text
//!     g(x) = L (|| s(x) ||_N - 1),   L = min_k ybar_k / 2 (Paper) or min_k ybar_k (OneSided)
//! ```
//!
//! (`N` the exponent), which is convex, positively 1-homogeneous in `s`
//! and about a signed distance in metres near the faces. The raw form is
//! [`SmoothPolytope::raw_value`].
//!
//! **Derivatives in closed form.** Write `t_k(x) = c_k . x + d_k` for either
//! smoothing (`t = s` for the paper's), `f = || t ||_N = (sum_k t_k^N)^(1/N)`
//! and `u_k = t_k / f` (`|u_k| <= 1`). Then `g = L (f - 1)` and
//!
//! ```text
//!     grad f   = sum_k u_k^(N-1) c_k
//!     Hess f   = (N-1)/f (S - grad f grad f^T),   S = sum_k u_k^(N-2) c_k c_k^T
//! ```
//!
//! The MOTT Hessians need the third derivative of `g` contracted with a
//! vector `v` (the derivative of `Hess g` along `v`, a symmetric 3 x 3
//! matrix, [`GenericShape::third_contraction`]). Along `v`,
//! `D_v f = grad f . v`, `D_v u_k = (c_k . v - u_k grad f . v) / f` and
//! `D_v grad f = Hess f v`, so with `W(v) = sum_k u_k^(N-3) (c_k . v) c_k c_k^T`
//!
//! ```text
//!     D_v S      = (N-2)/f (W(v) - (grad f . v) S)
//!     D_v Hess f = (N-1)/f (D_v S - (Hess f v) grad f^T - grad f (Hess f v)^T)
//!                  - (grad f . v)/f Hess f
//! ```
//!
//! (for `N = 2` the `D_v S` term vanishes). Every quantity is computed from
//! `u_k`, obtained as `(t_k / m) / || t / m ||_N` with `m = max_k |t_k|`,
//! so that no power of a large `|t_k|` overflows at high exponents: one
//! pass over the facets ([`SmoothPolytope::evaluate_third`]) instead of the
//! six hyper-dual evaluations of `grad g` of the generic path
//! ([`crate::convex::third_contraction_ad`], kept as the reference of the
//! tests).
//!
//! The approximation error is known: [`SmoothPolytope::face_insets`] (how
//! far each facet's support plane moves in), [`SmoothPolytope::vertex_insets`]
//! (distance of each vertex to the smoothed set) and
//! [`SmoothPolytope::inset`], their maximum `h` over the vertices: the
//! distance to the smoothed set is convex, so its maximum over the
//! polytope is at a vertex and every point of the polytope is within `h`
//! of the smoothed set (the Hausdorff distance). Two bodies whose smoothed
//! sets are `phi >= h_i + h_j` apart are clear.
//!
//! ```
//! use mott_geometry::{Polytope, SmoothConvex, SmoothPolytope, Smoothing};
//! use nalgebra::Vector3;
//! let cube = Polytope::cuboid(Vector3::new(1.0, 1.0, 1.0))?;
//! let paper = SmoothPolytope::new(&cube, 3, Smoothing::Paper)?;
//! // the paper's face moves in by 2^(-1/6)
//! let f = 2f64.powf(-1.0 / 6.0);
//! assert!(paper.value(&Vector3::new(f, 0.0, 0.0)).abs() < 1e-12);
//! let one = SmoothPolytope::new(&cube, 3, Smoothing::OneSided)?;
//! assert!(one.face_insets()?[0] < 1e-4);
//! assert!(one.inset()? < paper.inset()?);
//! # Ok::<(), mott_geometry::GeometryError>(())
//! ```

use crate::barrier;
use crate::convex::{GenericShape, SmoothConvex};
use crate::error::{GeometryError, Result};
use crate::lp::solve_lp;
use crate::polytope::Polytope;
use nalgebra::{Matrix3, Point3, Vector3};

/// Which smooth inner approximation of a polytope.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum Smoothing {
    /// The paper's `sum (2 y / ybar + 1)^(2 rho) <= 1`.
    #[default]
    Paper,
    /// This crate's one-sided `sum (1 + y / ybar)^(6 rho + 2) <= 1`.
    OneSided,
}

/// The one-sided smoothing's exponent is this times `rho`, plus 2.
pub const ONE_SIDED_EXPONENT_PER_RHO: u32 = 6;

impl Smoothing {
    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            Smoothing::Paper => "paper",
            Smoothing::OneSided => "one-sided",
        }
    }

    /// The exponent `N` of `sum t_k^N <= 1` at `rho`.
    pub fn exponent(self, rho: u32) -> u32 {
        match self {
            Smoothing::Paper => 2 * rho,
            Smoothing::OneSided => ONE_SIDED_EXPONENT_PER_RHO * rho + 2,
        }
    }
}

/// `ybar_k = b_k - min {a_k . x : A x <= b}` for every facet, one LP each
/// (clarabel).
pub fn ybar(poly: &Polytope) -> Result<Vec<f64>> {
    let g: Vec<Vec<f64>> = poly.normals().iter().map(|a| vec![a.x, a.y, a.z]).collect();
    let h = poly.offsets().to_vec();
    let mut out = Vec::with_capacity(g.len());
    for (k, a) in poly.normals().iter().enumerate() {
        let lp = solve_lp(
            &[a.x, a.y, a.z],
            &g,
            &h,
            &[],
            &[],
            &format!("ybar of facet {k}"),
        )?;
        out.push(poly.offsets()[k] - lp.value);
    }
    Ok(out)
}

/// `ybar` by vertex enumeration (`b_k - min_v a_k . v`), to check [`ybar`].
pub fn ybar_by_vertices(poly: &Polytope) -> Vec<f64> {
    poly.normals()
        .iter()
        .zip(poly.offsets())
        .map(|(a, b)| {
            b - poly
                .vertices()
                .iter()
                .map(|v| a.dot(&v.coords))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// A polytope smoothed into a strictly convex set with a smooth boundary.
#[derive(Debug, Clone)]
pub struct SmoothPolytope {
    polytope: Polytope,
    rho: u32,
    smoothing: Smoothing,
    ybar: Vec<f64>,
    /// `t_k(x) = coef_k . x + cst_k`.
    coef: Vec<Vector3<f64>>,
    cst: Vec<f64>,
    exponent: i32,
    scale: f64,
    deepest: Point3<f64>,
    min_norm: f64,
    size: f64,
}

impl SmoothPolytope {
    /// Smooths `poly` (body frame) with exponent parameter `rho >= 1`,
    /// computing `ybar` by LP.
    ///
    /// Errors: [`GeometryError::InvalidParameter`] (`rho` 0 or above 1000),
    /// [`GeometryError::Lp`], [`GeometryError::EmptySmoothedSet`].
    pub fn new(poly: &Polytope, rho: u32, smoothing: Smoothing) -> Result<SmoothPolytope> {
        let yb = ybar(poly)?;
        Self::with_ybar(poly, yb, rho, smoothing)
    }

    /// As [`SmoothPolytope::new`] with precomputed bounds (one per facet).
    pub fn with_ybar(
        poly: &Polytope,
        ybar: Vec<f64>,
        rho: u32,
        smoothing: Smoothing,
    ) -> Result<SmoothPolytope> {
        if rho == 0 || rho > 1000 {
            return Err(GeometryError::InvalidParameter {
                what: format!("rho is {rho}, must be an integer in 1..=1000"),
            });
        }
        if ybar.len() != poly.num_facets() {
            return Err(GeometryError::SizeMismatch {
                what: format!(
                    "{} ybar values for {} facets",
                    ybar.len(),
                    poly.num_facets()
                ),
            });
        }
        for (k, &v) in ybar.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(GeometryError::InvalidParameter {
                    what: format!("ybar[{k}] is {v}, must be positive and finite"),
                });
            }
        }
        let (coef, cst): (Vec<Vector3<f64>>, Vec<f64>) = poly
            .normals()
            .iter()
            .zip(poly.offsets())
            .zip(&ybar)
            .map(|((a, &b), &yb)| match smoothing {
                Smoothing::Paper => (a * (2.0 / yb), 1.0 - 2.0 * b / yb),
                Smoothing::OneSided => (a / yb, 1.0 - b / yb),
            })
            .unzip();
        let ymin = ybar.iter().copied().fold(f64::INFINITY, f64::min);
        let scale = match smoothing {
            Smoothing::Paper => ymin / 2.0,
            Smoothing::OneSided => ymin,
        };
        let mut sp = SmoothPolytope {
            polytope: poly.clone(),
            rho,
            smoothing,
            ybar,
            coef,
            cst,
            exponent: smoothing.exponent(rho) as i32,
            scale,
            deepest: poly.interior_point(),
            min_norm: f64::INFINITY,
            size: poly.radius(),
        };
        let (x, f) = sp.minimize_norm(poly.interior_point().coords);
        sp.deepest = Point3::from(x);
        sp.min_norm = f;
        if f.is_nan() || f >= 1.0 - 1e-9 {
            return Err(GeometryError::EmptySmoothedSet {
                smoothing: smoothing.name(),
                rho,
                min_value: scale * (f - 1.0),
            });
        }
        sp.size = poly
            .vertices()
            .iter()
            .fold(0.0f64, |m, v| m.max((v - sp.deepest).norm()));
        Ok(sp)
    }

    /// The facet slacks `t_k(x)` at `x` (in `buf` when there are at most
    /// [`SLACK_STACK`] facets) and `f = || t(x) ||_N`, summed as
    /// `m (sum_k (t_k / m)^N)^(1/N)` with `m = max_k |t_k|` so that high
    /// exponents do not overflow; `f = 0` when every `t_k` is 0.
    #[inline]
    fn slacks<'a>(
        &'a self,
        x: &'a Vector3<f64>,
        buf: &'a mut [f64; SLACK_STACK],
    ) -> (Slacks<'a>, f64) {
        let cached = self.coef.len() <= SLACK_STACK;
        let mut m = 0.0f64;
        for (k, (c, d)) in self.coef.iter().zip(&self.cst).enumerate() {
            let t = c.dot(x) + d;
            if cached {
                buf[k] = t;
            }
            m = m.max(t.abs());
        }
        let slacks = Slacks {
            poly: self,
            x,
            buf,
            cached,
        };
        if m == 0.0 {
            return (slacks, 0.0);
        }
        let inv_m = 1.0 / m;
        let mut sum = 0.0;
        for k in 0..self.coef.len() {
            sum += powi(slacks.get(k) * inv_m, self.exponent);
        }
        (slacks, m * sum.powf(1.0 / self.exponent as f64))
    }

    /// `|| t(x) ||_N`, its gradient and Hessian (the core of `g`).
    #[inline]
    fn norm_eval(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let n = self.exponent;
        let mut buf = [0.0; SLACK_STACK];
        let (slacks, f) = self.slacks(x, &mut buf);
        if f == 0.0 {
            return (0.0, Vector3::zeros(), Matrix3::zeros());
        }
        let t_of = |k: usize| slacks.get(k);
        let inv_f = 1.0 / f;
        let mut grad = Vector3::zeros();
        let mut hess = Matrix3::zeros();
        for (k, c) in self.coef.iter().enumerate() {
            let q = t_of(k) * inv_f;
            let v = powi(q, n - 2);
            let w = v * q;
            grad += c * w;
            // symmetric rank-one update, upper triangle
            for a in 0..3 {
                let ca = c[a] * v;
                for b in a..3 {
                    hess[(a, b)] += ca * c[b];
                }
            }
        }
        for a in 0..3 {
            for b in a..3 {
                let h = (hess[(a, b)] - grad[a] * grad[b]) * ((n - 1) as f64 * inv_f);
                hess[(a, b)] = h;
                hess[(b, a)] = h;
            }
        }
        (f, grad, hess)
    }

    /// `|| t(x) ||_N`, its gradient, its Hessian and the derivative of the
    /// Hessian along `v` (module docs, "Derivatives in closed form").
    #[inline]
    fn norm_eval3(
        &self,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> (f64, Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let n = self.exponent;
        let mut buf = [0.0; SLACK_STACK];
        let (slacks, f) = self.slacks(x, &mut buf);
        if f == 0.0 {
            return (0.0, Vector3::zeros(), Matrix3::zeros(), Matrix3::zeros());
        }
        let t_of = |k: usize| slacks.get(k);
        let inv_f = 1.0 / f;
        let mut grad = Vector3::zeros();
        // upper triangles of S and W(v)
        let mut s = Matrix3::<f64>::zeros();
        let mut w = Matrix3::<f64>::zeros();
        for (k, c) in self.coef.iter().enumerate() {
            let q = t_of(k) * inv_f;
            // the same operations as `norm_eval` for grad and S, so that
            // the value, gradient and Hessian agree to the last bit
            let p2 = powi(q, n - 2);
            let p3 = if n > 2 {
                powi(q, n - 3) * c.dot(v)
            } else {
                0.0
            };
            grad += c * (p2 * q);
            for a in 0..3 {
                let (ca, wa) = (c[a] * p2, c[a] * p3);
                for b in a..3 {
                    s[(a, b)] += ca * c[b];
                    w[(a, b)] += wa * c[b];
                }
            }
        }
        let gv = grad.dot(v);
        let n1 = (n - 1) as f64 * inv_f;
        let n2 = (n - 2) as f64 * inv_f;
        let mut hess = Matrix3::<f64>::zeros();
        for a in 0..3 {
            for b in a..3 {
                let h = (s[(a, b)] - grad[a] * grad[b]) * n1;
                hess[(a, b)] = h;
                hess[(b, a)] = h;
            }
        }
        let hv = hess * v;
        let mut third = Matrix3::<f64>::zeros();
        for a in 0..3 {
            for b in a..3 {
                let ds = (w[(a, b)] - gv * s[(a, b)]) * n2;
                let t = (ds - hv[a] * grad[b] - grad[a] * hv[b]) * n1 - gv * inv_f * hess[(a, b)];
                third[(a, b)] = t;
                third[(b, a)] = t;
            }
        }
        (f, grad, hess, third)
    }

    /// `g(x)`, `grad g`, `Hess g` and the third derivative of `g` contracted
    /// with `v` ([`GenericShape::third_contraction`]), in closed form and one
    /// pass over the facets (module docs, "Derivatives in closed form").
    pub fn evaluate_third(
        &self,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> (f64, Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let (f, g, h, t) = self.norm_eval3(x, v);
        let l = self.scale;
        (l * (f - 1.0), g * l, h * l, t * l)
    }

    /// Damped Newton on the convex `|| t(x) ||_N` from `x0`.
    fn minimize_norm(&self, x0: Vector3<f64>) -> (Vector3<f64>, f64) {
        let mut x = x0;
        let (mut f, _, _) = self.norm_eval(&x);
        for _ in 0..200 {
            let (_, gr, h) = self.norm_eval(&x);
            let mut dx = match h.cholesky() {
                Some(ch) => -ch.solve(&gr),
                None => -gr * self.scale * self.scale,
            };
            let cap = 0.5 * self.polytope.radius();
            if dx.norm() > cap {
                dx *= cap / dx.norm();
            }
            let dec = -gr.dot(&dx);
            if dec.is_nan() || dec <= 1e-15 {
                break;
            }
            let mut s = 1.0;
            let mut moved = false;
            for _ in 0..50 {
                let xn = x + dx * s;
                let fnew = self.norm_eval(&xn).0;
                if fnew <= f - 0.25 * s * dec {
                    x = xn;
                    f = fnew;
                    moved = true;
                    break;
                }
                s *= 0.5;
            }
            if !moved {
                break;
            }
        }
        (x, f)
    }

    /// The raw superquadric `sum_k t_k(x)^N - 1` (same zero set as `g`).
    pub fn raw_value(&self, x: &Vector3<f64>) -> f64 {
        self.coef
            .iter()
            .zip(&self.cst)
            .map(|(c, d)| powi(c.dot(x) + d, self.exponent))
            .sum::<f64>()
            - 1.0
    }

    /// The polytope (body frame).
    pub fn polytope(&self) -> &Polytope {
        &self.polytope
    }

    /// The exponent parameter.
    pub fn rho(&self) -> u32 {
        self.rho
    }

    /// Which smoothing.
    pub fn smoothing(&self) -> Smoothing {
        self.smoothing
    }

    /// The bounds `ybar`, one per facet.
    pub fn ybar(&self) -> &[f64] {
        &self.ybar
    }

    /// The scale `L` of `g = L (||t||_N - 1)`.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The minimum of `g` (at the deepest point, [`SmoothConvex::interior_point`]).
    pub fn min_value(&self) -> f64 {
        self.scale * (self.min_norm - 1.0)
    }

    /// For each facet `k`, `b_k - max {a_k . x : x smoothed}`: how far its
    /// support plane moves in.
    pub fn face_insets(&self) -> Result<Vec<f64>> {
        self.polytope
            .normals()
            .iter()
            .zip(self.polytope.offsets())
            .map(|(a, b)| barrier::support(self, a).map(|(_, h)| (b - h).max(0.0)))
            .collect()
    }

    /// For each vertex, its distance to the smoothed set.
    pub fn vertex_insets(&self) -> Result<Vec<f64>> {
        self.polytope
            .vertices()
            .iter()
            .map(|v| barrier::project(self, &v.coords).map(|(_, d)| d))
            .collect()
    }

    /// `h`: the largest vertex inset, the Hausdorff distance from the
    /// polytope to the smoothed set.
    pub fn inset(&self) -> Result<f64> {
        Ok(self.vertex_insets()?.into_iter().fold(0.0, f64::max))
    }
}

/// Facets whose slacks [`Slacks`] keeps on the stack; beyond, they are
/// recomputed when read.
const SLACK_STACK: usize = 64;

/// The facet slacks `t_k = c_k . x + d_k` of a smoothed polytope at one
/// point ([`SmoothPolytope::slacks`]).
struct Slacks<'a> {
    poly: &'a SmoothPolytope,
    x: &'a Vector3<f64>,
    /// The caller's stack buffer, filled when `cached`.
    buf: &'a [f64; SLACK_STACK],
    cached: bool,
}

impl Slacks<'_> {
    /// `t_k`.
    #[inline]
    fn get(&self, k: usize) -> f64 {
        if self.cached {
            self.buf[k]
        } else {
            self.poly.coef[k].dot(self.x) + self.poly.cst[k]
        }
    }
}

impl SmoothConvex for SmoothPolytope {
    #[inline]
    fn evaluate(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let (f, g, h) = self.norm_eval(x);
        (self.scale * (f - 1.0), g * self.scale, h * self.scale)
    }
    fn interior_point(&self) -> Point3<f64> {
        self.deepest
    }
    fn size(&self) -> f64 {
        self.size
    }
    fn support_hint(&self, n: &Vector3<f64>) -> Point3<f64> {
        self.polytope.support(n).0
    }
}

impl SmoothPolytope {
    /// `(|| t ||_N, grad)` over `T`, scaled by the (constant) largest `|t_k|`
    /// of the real parts.
    fn norm_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> (T, Vector3<T>) {
        let n = self.exponent;
        let xr = x.map(|v| v.to_subset().unwrap_or(f64::NAN));
        let m = self
            .coef
            .iter()
            .zip(&self.cst)
            .fold(0.0f64, |m, (c, d)| m.max((c.dot(&xr) + d).abs()))
            .max(1e-300);
        let tm = |k: usize| -> T {
            let c = self.coef[k].map(|v| T::from(v));
            (c.dot(x) + T::from(self.cst[k])) / T::from(m)
        };
        let mut s = T::zero();
        for k in 0..self.coef.len() {
            s += tm(k).powi(n);
        }
        let fm = s.powf(T::from(1.0 / n as f64));
        let mut g = Vector3::zeros();
        for k in 0..self.coef.len() {
            let q = tm(k) / fm;
            g += self.coef[k].map(|v| T::from(v)) * q.powi(n - 1);
        }
        (fm * T::from(m), g)
    }
}

impl GenericShape for SmoothPolytope {
    fn value_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> T {
        (self.norm_t(x).0 - T::one()) * T::from(self.scale)
    }
    fn gradient_t<T: nalgebra::RealField + Copy + From<f64>>(&self, x: &Vector3<T>) -> Vector3<T> {
        self.norm_t(x).1 * T::from(self.scale)
    }
    /// The closed form of the module docs ([`SmoothPolytope::evaluate_third`]).
    fn third_contraction(&self, x: &Vector3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
        self.evaluate_third(x, v).3
    }
}

/// `x^n` by repeated squaring, inlined: the operations of the `powi`
/// library call (`__powidf2`) in its order, so bitwise its result
/// (tested), without a call per facet and derivative in the hot loops.
#[inline(always)]
fn powi(mut x: f64, n: i32) -> f64 {
    let mut p = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if p & 1 != 0 {
            r *= x;
        }
        p >>= 1;
        if p == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { 1.0 / r } else { r }
}

#[cfg(test)]
mod tests {
    #[test]
    fn inlined_powi_is_bitwise_the_library_call() {
        let mut seed = 3u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
        };
        let special = [0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, f64::INFINITY, f64::NAN];
        // a runtime exponent, so that `powi` stays the library call
        let exponents: Vec<i32> = std::hint::black_box((-12..=40).collect());
        for &n in &exponents {
            for k in 0..200 {
                let x = special.get(k).copied().unwrap_or_else(&mut next);
                let (ours, lib) = (super::powi(x, n), x.powi(n));
                assert!(
                    ours.to_bits() == lib.to_bits() || (ours.is_nan() && lib.is_nan()),
                    "{x}^{n}: {ours} against {lib}"
                );
            }
        }
    }
}
