//! The MOTT conditions as constraints of a `mott-program`
//! [`MathematicalProgram`], and the static query through Ipopt (the
//! paper's static experiment).
//!
//! [`FullRankMott`] and [`LiteralMott`] are [`DifferentiableFunction`]s of
//! the unknowns of [`crate::mott`] (full-rank: 12 equations on
//! `(u_i, u_j, a, phi, l_i, l_j)`; literal: 11 on `(x_i, x_j, a, phi)`),
//! written once over the scalar so that [`AutoDiff`] gives exact Jacobians
//! and Hessians (which contain third derivatives of `g`, through
//! [`GenericShape`]). [`UniquenessMott`] is the paper's uniqueness
//! condition `(c_j - c_i) . R_i grad g_i(u_i) >= 0`. [`add_mott_constraints`]
//! adds them to a program; [`ipopt_query`] builds and solves the
//! feasibility program of one pair (no cost) from the polytope witness
//! start, with `l_i, l_j >= 0` as bounds.

use crate::convex::GenericShape;
use crate::distance::polytope_distance;
use crate::error::{GeometryError, Result};
use crate::mott::FullUnknowns;
use crate::pose::Pose;
use crate::smooth::SmoothPolytope;
use crate::solver::MottSolution;
use mott_program::{
    AutoDiff, DifferentiableFunction, IpoptSettings, IpoptSolver, MathematicalProgram, Scalar,
    Solver, Variables,
};
use nalgebra::{Matrix3, Point3, Vector3};

fn mat<T: Scalar>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(|v| T::from(v))
}
fn vec3<T: Scalar>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(|v| T::from(v))
}

/// The full-rank MOTT equations of a pair with fixed poses (12 x 12).
#[derive(Debug, Clone)]
pub struct FullRankMott<A, B> {
    /// Body `i` (body frame).
    pub body_i: A,
    /// Body `j`.
    pub body_j: B,
    /// Pose of `i`.
    pub pose_i: Pose,
    /// Pose of `j`.
    pub pose_j: Pose,
}

impl<A: GenericShape + Send + Sync, B: GenericShape + Send + Sync> DifferentiableFunction
    for FullRankMott<A, B>
{
    fn num_inputs(&self) -> usize {
        12
    }
    fn num_outputs(&self) -> usize {
        12
    }
    fn eval<T: Scalar>(&self, z: &[T], y: &mut [T]) {
        let ui = Vector3::new(z[0], z[1], z[2]);
        let uj = Vector3::new(z[3], z[4], z[5]);
        let a = Vector3::new(z[6], z[7], z[8]);
        let (phi, li, lj) = (z[9], z[10], z[11]);
        let ri: Matrix3<T> = mat(self.pose_i.rotation_matrix());
        let rj: Matrix3<T> = mat(self.pose_j.rotation_matrix());
        let r1 = ri * self.body_i.gradient_t(&ui) - a * li;
        let r2 = rj * self.body_j.gradient_t(&uj) + a * lj;
        let xi = ri * ui + vec3::<T>(&self.pose_i.translation);
        let xj = rj * uj + vec3::<T>(&self.pose_j.translation);
        let r4 = xj - xi - a * phi;
        for k in 0..3 {
            y[k] = r1[k];
            y[3 + k] = r2[k];
            y[7 + k] = r4[k];
        }
        y[6] = (a.norm_squared() - T::one()) * 0.5;
        y[10] = self.body_i.value_t(&ui);
        y[11] = self.body_j.value_t(&uj);
    }
}

/// The literal MOTT equations (11 on 10 unknowns `x_i, x_j, a, phi`, world frame).
#[derive(Debug, Clone)]
pub struct LiteralMott<A, B> {
    /// Body `i` (body frame).
    pub body_i: A,
    /// Body `j`.
    pub body_j: B,
    /// Pose of `i`.
    pub pose_i: Pose,
    /// Pose of `j`.
    pub pose_j: Pose,
}

impl<A: GenericShape + Send + Sync, B: GenericShape + Send + Sync> DifferentiableFunction
    for LiteralMott<A, B>
{
    fn num_inputs(&self) -> usize {
        10
    }
    fn num_outputs(&self) -> usize {
        11
    }
    fn eval<T: Scalar>(&self, w: &[T], y: &mut [T]) {
        let xi = Vector3::new(w[0], w[1], w[2]);
        let xj = Vector3::new(w[3], w[4], w[5]);
        let a = Vector3::new(w[6], w[7], w[8]);
        let phi = w[9];
        let ri: Matrix3<T> = mat(self.pose_i.rotation_matrix());
        let rj: Matrix3<T> = mat(self.pose_j.rotation_matrix());
        let ui = ri.transpose() * (xi - vec3::<T>(&self.pose_i.translation));
        let uj = rj.transpose() * (xj - vec3::<T>(&self.pose_j.translation));
        let gi = ri * self.body_i.gradient_t(&ui);
        let gj = rj * self.body_j.gradient_t(&uj);
        let ni = gi / gi.norm();
        let nj = gj / gj.norm();
        y[0] = self.body_i.value_t(&ui);
        y[1] = self.body_j.value_t(&uj);
        let off = xj - xi - a * phi;
        for k in 0..3 {
            y[2 + k] = a[k] - ni[k];
            y[5 + k] = a[k] + nj[k];
            y[8 + k] = off[k];
        }
    }
}

/// The full-rank MOTT equations with the poses as unknowns, for
/// trajectory optimization: inputs `(q_i, q_j, z)` (24: each `q` is
/// `[x, y, z, roll, pitch, yaw]`, `R = Rz Ry Rx`, then the 12 unknowns of
/// [`FullRankMott`]), or `(q_i, z)` (18) when `fixed_j` gives body `j`'s
/// pose (a static obstacle). Outputs: the same 12 equations. Exact
/// Jacobian and Hessian through [`AutoDiff`].
#[derive(Debug, Clone)]
pub struct PosedFullRankMott<A, B> {
    /// Body `i` (body frame).
    pub body_i: A,
    /// Body `j`.
    pub body_j: B,
    /// Body `j`'s fixed pose, if it is not a variable.
    pub fixed_j: Option<Pose>,
}

impl<A: GenericShape + Send + Sync, B: GenericShape + Send + Sync> DifferentiableFunction
    for PosedFullRankMott<A, B>
{
    fn num_inputs(&self) -> usize {
        if self.fixed_j.is_some() { 18 } else { 24 }
    }
    fn num_outputs(&self) -> usize {
        12
    }
    fn eval<T: Scalar>(&self, w: &[T], y: &mut [T]) {
        let ri: Matrix3<T> = crate::pose::rpy_rotation(w[3], w[4], w[5]);
        let ti = Vector3::new(w[0], w[1], w[2]);
        let (rj, tj, off): (Matrix3<T>, Vector3<T>, usize) = match &self.fixed_j {
            Some(p) => (mat(p.rotation_matrix()), vec3(&p.translation), 6),
            None => (
                crate::pose::rpy_rotation(w[9], w[10], w[11]),
                Vector3::new(w[6], w[7], w[8]),
                12,
            ),
        };
        let z = &w[off..];
        let ui = Vector3::new(z[0], z[1], z[2]);
        let uj = Vector3::new(z[3], z[4], z[5]);
        let a = Vector3::new(z[6], z[7], z[8]);
        let (phi, li, lj) = (z[9], z[10], z[11]);
        let r1 = ri * self.body_i.gradient_t(&ui) - a * li;
        let r2 = rj * self.body_j.gradient_t(&uj) + a * lj;
        let r4 = (rj * uj + tj) - (ri * ui + ti) - a * phi;
        for k in 0..3 {
            y[k] = r1[k];
            y[3 + k] = r2[k];
            y[7 + k] = r4[k];
        }
        y[6] = (a.norm_squared() - T::one()) * 0.5;
        y[10] = self.body_i.value_t(&ui);
        y[11] = self.body_j.value_t(&uj);
    }
}

/// The uniqueness condition `(c_j - c_i) . R_i grad g_i(u_i)` on `u_i` (>= 0).
#[derive(Debug, Clone)]
pub struct UniquenessMott<A> {
    /// Body `i`.
    pub body_i: A,
    /// Pose of `i`.
    pub pose_i: Pose,
    /// `c_j - c_i`, world.
    pub centre_offset: Vector3<f64>,
}

impl<A: GenericShape + Send + Sync> DifferentiableFunction for UniquenessMott<A> {
    fn num_inputs(&self) -> usize {
        3
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, u: &[T], y: &mut [T]) {
        let ui = Vector3::new(u[0], u[1], u[2]);
        let ri: Matrix3<T> = mat(self.pose_i.rotation_matrix());
        y[0] = vec3::<T>(&self.centre_offset).dot(&(ri * self.body_i.gradient_t(&ui)));
    }
}

/// Adds the full-rank MOTT constraints of a pair on `z = (u_i, u_j, a, phi,
/// l_i, l_j)` (12 variables), `l >= 0` bounds and optionally the
/// uniqueness condition.
pub fn add_mott_constraints<A, B>(
    prog: &mut MathematicalProgram,
    z: &Variables,
    body_i: A,
    pose_i: Pose,
    body_j: B,
    pose_j: Pose,
    uniqueness: bool,
) -> Result<()>
where
    A: GenericShape + Clone + Send + Sync + 'static,
    B: GenericShape + Clone + Send + Sync + 'static,
{
    let perr = |e: mott_program::ProgramError| GeometryError::Program(e.to_string());
    let ci = pose_i.transform_point(&body_i.interior_point());
    let cj = pose_j.transform_point(&body_j.interior_point());
    let f = FullRankMott {
        body_i: body_i.clone(),
        body_j,
        pose_i,
        pose_j,
    };
    prog.add_constraint(AutoDiff::new(f), 0.0, 0.0, z)
        .map_err(perr)?;
    prog.add_bounding_box_constraint(0.0, f64::INFINITY, &z.segment(10, 2))
        .map_err(perr)?;
    if uniqueness {
        let u = UniquenessMott {
            body_i,
            pose_i,
            centre_offset: cj - ci,
        };
        prog.add_constraint(AutoDiff::new(u), 0.0, f64::INFINITY, &z.segment(0, 3))
            .map_err(perr)?;
    }
    Ok(())
}

/// The static MOTT query through Ipopt: the full-rank form (or the literal
/// one if `literal`), started from the polytope witness points pulled onto
/// the smoothed surfaces. If Ipopt fails, or (overlapping) stops at a
/// saddle of the separating-axis function rather than its maximum, it is
/// restarted from the support points along the centre line, then along
/// the witness normal (the same starts the dedicated solver uses); the
/// time of every attempt counts.
pub fn ipopt_query(
    si: &SmoothPolytope,
    pi: &Pose,
    sj: &SmoothPolytope,
    pj: &Pose,
    literal: bool,
) -> Result<MottSolution> {
    let d = polytope_distance(si.polytope(), pi, sj.polytope(), pj)?;
    let ui = crate::barrier::surface_toward(si, &pi.inverse_transform_point(&d.point_i).coords);
    let uj = crate::barrier::surface_toward(sj, &pj.inverse_transform_point(&d.point_j).coords);
    let xi = pi.transform_point(&Point3::from(ui));
    let xj = pj.transform_point(&Point3::from(uj));
    let a = d.normal;
    let mut starts = vec![FullUnknowns {
        u_i: ui,
        u_j: uj,
        a,
        phi: a.dot(&(xj - xi)),
        l_i: crate::convex::SmoothConvex::gradient(si, &ui).norm(),
        l_j: crate::convex::SmoothConvex::gradient(sj, &uj).norm(),
    }];
    let ci = pi.transform_point(&crate::convex::SmoothConvex::interior_point(si));
    let cj = pj.transform_point(&crate::convex::SmoothConvex::interior_point(sj));
    for dir in [cj - ci, d.normal] {
        if dir.norm() > 0.0 {
            if let Ok(z) = crate::solver::initial_guess(si, pi, sj, pj, &dir.normalize()) {
                starts.push(z);
            }
        }
    }
    let mut last = None;
    for z in &starts {
        match ipopt_attempt(si, pi, sj, pj, literal, z) {
            Ok(s)
                if literal
                    || s.phi >= 0.0
                    || crate::solver::is_maximum(si, pi, sj, pj, &s.unknowns) =>
            {
                return Ok(s);
            }
            Ok(_) => {
                last = Some(GeometryError::NoConvergence {
                    solver: "Ipopt (MOTT)",
                    reason: "stopped at a saddle of the separating-axis function".into(),
                })
            }
            Err(e) => last = Some(e),
        }
    }
    Err(last.expect("at least one start"))
}

/// One Ipopt solve of the MOTT program of a pair from `start`.
pub fn ipopt_attempt(
    si: &SmoothPolytope,
    pi: &Pose,
    sj: &SmoothPolytope,
    pj: &Pose,
    literal: bool,
    start: &FullUnknowns,
) -> Result<MottSolution> {
    let (ui, uj, a) = (start.u_i, start.u_j, start.a);
    let xi = pi.transform_point(&Point3::from(ui));
    let xj = pj.transform_point(&Point3::from(uj));
    let phi0 = start.phi;
    let perr = |e: mott_program::ProgramError| GeometryError::Program(e.to_string());
    let mut prog = MathematicalProgram::new();
    let settings = IpoptSettings {
        tol: 1e-10,
        constr_viol_tol: 1e-10,
        max_iter: 200,
        print_level: 0,
        ..IpoptSettings::default()
    };
    let solver = IpoptSolver::new().with_settings(settings);
    if literal {
        let w = prog.new_continuous_variables(10, "w");
        let f = LiteralMott {
            body_i: si.clone(),
            body_j: sj.clone(),
            pose_i: *pi,
            pose_j: *pj,
        };
        prog.add_constraint(AutoDiff::new(f), 0.0, 0.0, &w)
            .map_err(perr)?;
        let guess = [xi.x, xi.y, xi.z, xj.x, xj.y, xj.z, a.x, a.y, a.z, phi0];
        prog.set_initial_guess(&w, &guess[..]).map_err(perr)?;
        let r = solver
            .solve(&prog)
            .map_err(|e| GeometryError::Program(e.to_string()))?;
        if !r.is_success() {
            return Err(GeometryError::NoConvergence {
                solver: "Ipopt (literal MOTT)",
                reason: format!("{:?}", r.solution_result()),
            });
        }
        let v = r.get_solution(&w);
        let (xi, xj) = (
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        );
        let av = Vector3::new(v[6], v[7], v[8]);
        let ui = pi.inverse_transform_point(&Point3::from(xi)).coords;
        let uj = pj.inverse_transform_point(&Point3::from(xj)).coords;
        return Ok(MottSolution {
            phi: v[9],
            normal: av,
            point_i: Point3::from(xi),
            point_j: Point3::from(xj),
            unknowns: FullUnknowns {
                u_i: ui,
                u_j: uj,
                a: av,
                phi: v[9],
                l_i: 1.0,
                l_j: 1.0,
            },
            iterations: 0,
            residual: 0.0,
            fallback: false,
        });
    }
    let z = prog.new_continuous_variables(12, "z");
    add_mott_constraints(&mut prog, &z, si.clone(), *pi, sj.clone(), *pj, false)?;
    let (li, lj) = (start.l_i, start.l_j);
    let guess = [
        ui.x, ui.y, ui.z, uj.x, uj.y, uj.z, a.x, a.y, a.z, phi0, li, lj,
    ];
    prog.set_initial_guess(&z, &guess[..]).map_err(perr)?;
    let r = solver
        .solve(&prog)
        .map_err(|e| GeometryError::Program(e.to_string()))?;
    if !r.is_success() {
        return Err(GeometryError::NoConvergence {
            solver: "Ipopt (full-rank MOTT)",
            reason: format!("{:?}", r.solution_result()),
        });
    }
    let v = r.get_solution(&z);
    let mut zz = nalgebra::SVector::<f64, 12>::zeros();
    for k in 0..12 {
        zz[k] = v[k];
    }
    let u = FullUnknowns::from_vector(&zz);
    Ok(MottSolution {
        phi: u.phi,
        normal: u.a,
        point_i: pi.transform_point(&Point3::from(u.u_i)),
        point_j: pj.transform_point(&Point3::from(u.u_j)),
        unknowns: u,
        iterations: 0,
        residual: 0.0,
        fallback: false,
    })
}
