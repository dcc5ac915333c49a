//! The knot evaluators' derivatives against finite differences, and their
//! declared sparsity against dense evaluation: free bodies, a revolute chain
//! with offsets and a mimic joint, a static body; both MOTT forms. And the
//! evaluators' Hessian convexification against an independent dense
//! computation of the reduced Hessians.

use mott_geometry::{Polytope, SmoothPolytope, Smoothing};
use mott_kinematics::{Collision, JointSpec, Limits, Model, ModelBuilder, Transform};
use mott_program::Evaluator;
use mott_program::derivative_check::{DerivativeReport, check_derivatives};
use mott_trajopt::bodies::BodyShape;
use mott_trajopt::{CollisionBody, KnotMott, MottForm};
use nalgebra::Vector3;
use std::sync::Arc;

fn model() -> Model {
    let mut b = ModelBuilder::new();
    b.add_link("world");
    b.add_free_body("box", "world", vec![]);
    b.add_link("l1");
    b.add_link("l2");
    b.add_link("l3");
    b.add_link("tip");
    let lim = Limits::new(-3.0, 3.0, 1.0);
    b.add_joint(JointSpec::revolute(
        "j1",
        "world",
        "l1",
        Transform::from_xyz_rpy([0.3, -0.2, 0.1], [0.2, -0.4, 0.1]),
        Vector3::z(),
        lim,
    ));
    b.add_joint(JointSpec::revolute(
        "j2",
        "l1",
        "l2",
        Transform::from_xyz_rpy([0.0, 0.0, 0.4], [-std::f64::consts::FRAC_PI_2, 0.0, 0.0]),
        Vector3::new(0.3, 0.5, 0.8).normalize(),
        lim,
    ));
    b.add_joint(
        JointSpec::revolute(
            "j3",
            "l2",
            "l3",
            Transform::from_xyz_rpy([0.2, 0.1, 0.0], [0.0, 0.3, 0.0]),
            Vector3::y(),
            lim,
        )
        .mimic("j2", 0.7, 0.1),
    );
    b.add_joint(JointSpec::prismatic(
        "slide",
        "l3",
        "tip",
        Transform::from_xyz_rpy([0.1, 0.0, 0.2], [0.0, 0.0, 0.5]),
        Vector3::x(),
        lim,
    ));
    b.add_link("post");
    b.add_joint(JointSpec::fixed(
        "post_fix",
        "world",
        "post",
        Transform::from_xyz_rpy([1.0, 0.5, 0.0], [0.0, 0.0, 0.3]),
    ));
    let _ = Collision::cuboid_at(Vector3::zeros(), Vector3::new(0.1, 0.1, 0.1));
    b.build().unwrap()
}

fn body(
    model: &Model,
    name: &str,
    link: &str,
    h: [f64; 3],
    c: [f64; 3],
    rho: u32,
    s: Smoothing,
) -> CollisionBody {
    let poly = Polytope::cuboid_at(Vector3::from(c), Vector3::from(h)).unwrap();
    let shape = SmoothPolytope::new(&poly, rho, s).unwrap();
    CollisionBody {
        name: name.into(),
        link: model.link_id(link).unwrap(),
        inset: shape.inset().unwrap(),
        shape: Arc::new(BodyShape::new(shape, 0.1, false)),
    }
}

/// The test bodies: a free box, a block on link `l3`, a small cube on the
/// tip (with `tip`) and a static post, in that order.
fn bodies(m: &Model, s: Smoothing, tip: bool) -> Arc<Vec<CollisionBody>> {
    let mut v = vec![
        body(m, "box", "box", [0.1, 0.06, 0.04], [0.0, 0.0, 0.0], 3, s),
        body(
            m,
            "arm",
            "l3",
            [0.05, 0.08, 0.12],
            [0.02, -0.01, 0.05],
            2,
            s,
        ),
    ];
    if tip {
        v.push(body(
            m,
            "tip",
            "tip",
            [0.04, 0.04, 0.04],
            [0.01, 0.0, 0.0],
            4,
            s,
        ));
    }
    v.push(body(
        m,
        "post",
        "post",
        [0.1, 0.1, 0.5],
        [0.0, 0.0, 0.5],
        3,
        s,
    ));
    Arc::new(v)
}

fn point(model: &Model, ev: &KnotMott, form: MottForm, seed: u64) -> Vec<f64> {
    // A deterministic pseudo-random point: q anywhere, u near the surfaces,
    // a not unit, l positive.
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rnd = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let nq = model.num_variables();
    let mut x: Vec<f64> = (0..ev.num_inputs()).map(|_| 0.3 * rnd()).collect();
    for v in x.iter_mut().take(nq) {
        *v *= 3.0;
    }
    for p in 0..ev.pairs().count() {
        let o = ev.unknowns_offset(p);
        for k in 0..6 {
            x[o + k] = 0.08 * rnd();
        }
        if form == MottForm::Full {
            x[o + 10] = 1.0 + 0.5 * rnd();
            x[o + 11] = 1.0 + 0.5 * rnd();
        }
    }
    x
}

fn check(form: MottForm, smoothing: Smoothing) {
    let m = Arc::new(model());
    let bodies = bodies(&m, smoothing, true);
    let pairs = [(0, 1), (1, 2), (0, 3), (2, 3), (3, 1)];
    let ev = KnotMott::new(m.clone(), bodies, &pairs, form);
    assert_eq!(ev.num_outputs(), pairs.len() * form.rows());
    for seed in 0..4 {
        let x = point(&m, &ev, form, seed);
        let lambda: Vec<f64> = (0..ev.num_outputs())
            .map(|k| ((k * 7 + seed as usize) % 11) as f64 / 5.0 - 1.0)
            .collect();
        let r = check_derivatives(&ev, &x, &lambda).unwrap();
        let what = format!("{form:?} {smoothing:?} seed {seed}");
        // The unit normal of the literal form is the most curved function
        // here: its Richardson-extrapolated differences agree to ~2e-6 (and
        // converge to the analytic value as the step shrinks).
        let tol = if form == MottForm::Literal {
            1e-5
        } else {
            1e-6
        };
        assert_derivatives(&r, 1e-6, tol, &what);
    }
}

/// Asserts that a derivative check passed: the Jacobian's largest error
/// below `jac_tol`, the Hessian's (which must have been checked) below
/// `hess_tol`; `what` names the case in the failure message.
fn assert_derivatives(r: &DerivativeReport, jac_tol: f64, hess_tol: f64, what: &str) {
    let j = r.worst_jacobian_entry;
    assert!(
        r.max_jacobian_error < jac_tol,
        "{what}: Jacobian error {} at {j:?}: {} vs {}",
        r.max_jacobian_error,
        r.jacobian[j],
        r.jacobian_fd[j]
    );
    let he = r.max_hessian_error.expect("the Hessian was checked");
    assert!(
        he < hess_tol,
        "{what}: Hessian error {he} at {:?}",
        r.worst_hessian_entry
    );
}

#[test]
fn full_form_paper_smoothing() {
    check(MottForm::Full, Smoothing::Paper);
}

#[test]
fn full_form_one_sided_smoothing() {
    check(MottForm::Full, Smoothing::OneSided);
}

#[test]
fn literal_form() {
    check(MottForm::Literal, Smoothing::Paper);
}

/// The minimum-scaling evaluator: gradient and active-set Hessian.
#[test]
fn dcol_derivatives() {
    use mott_trajopt::KnotDcol;
    let m = Arc::new(model());
    let s = Smoothing::Paper;
    let bodies = bodies(&m, s, true);
    let pairs = [(0, 1), (1, 2), (0, 3), (2, 3), (3, 1)];
    let ev = KnotDcol::new(m.clone(), bodies, &pairs);
    for seed in 0..4 {
        let x = point(
            &m,
            &KnotMott::new(m.clone(), Arc::new(vec![]), &[], MottForm::Full),
            MottForm::Full,
            seed,
        );
        let lambda: Vec<f64> = (0..pairs.len()).map(|k| 0.5 + k as f64 * 0.3).collect();
        let r = check_derivatives(&ev, &x[..ev.num_inputs()], &lambda).unwrap();
        assert_derivatives(&r, 1e-6, 1e-5, &format!("seed {seed}"));
    }
}

/// The minimum-scaling evaluator where the LP is degenerate (the free box
/// turned like the post, one face parallel to the post's: the LP's
/// solution set is a face, its value has a kink in the rotations) and
/// nearly so, with and without elastic slacks: the central point is smooth
/// there and its derivatives match finite differences.
#[test]
fn dcol_derivatives_at_parallel_faces() {
    use mott_trajopt::KnotDcol;
    let m = Arc::new(model());
    let bodies = bodies(&m, Smoothing::OneSided, false);
    let pairs = [(0, 2)]; // box - post
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    // 0.25 m from the post's axis along its x, at mid height: faces 5 cm apart.
    let (px, py) = (1.0 + 0.25 * c, 0.5 + 0.25 * s);
    use mott_geometry::central_scaling::Barrier;
    for (barrier, elastic, tilt) in
        [Barrier::Relative, Barrier::Absolute]
            .into_iter()
            .flat_map(|b| {
                [(false, 0.0), (true, 0.0), (false, 1e-4), (true, -3e-3)].map(|(e, t)| (b, e, t))
            })
    {
        let ev = KnotDcol::with_elastic(m.clone(), bodies.clone(), &pairs, elastic)
            .with_barrier(barrier);
        let mut x = vec![px, py, 0.5, tilt, 0.0, 0.3, 0.1, -0.2, 0.05];
        if elastic {
            x.push(0.02);
        }
        // A lower bound of the LP's scaling, within the gap (m = 12):
        // m mu (absolute), a factor exp(-m mu) (relative).
        let mut y = [0.0];
        ev.eval(&x, &mut y).unwrap();
        let len = ev.pair_length(0).unwrap();
        assert!((len - 0.14).abs() < 1e-12, "inradii 0.04 + 0.1, got {len}");
        let phi = (y[0] - if elastic { x[9] } else { 0.0 }) / len;
        let (alpha, _) = mott_geometry::min_scaling::min_scaling_lp(
            bodies[0].polytope(),
            &mott_geometry::Pose::from_xyz_rpy(x[0], x[1], x[2], x[3], x[4], x[5]),
            bodies[2].polytope(),
            &mott_geometry::Pose::from_xyz_rpy(1.0, 0.5, 0.0, 0.0, 0.0, 0.3),
        )
        .unwrap();
        let lowest = match barrier {
            Barrier::Absolute => alpha - 12.0 * ev.mu(),
            Barrier::Relative => alpha * (-12.0 * ev.mu()).exp(),
        };
        assert!(
            phi <= alpha - 1.0 && phi >= lowest - 1.0 - 1e-12,
            "{barrier:?}: {phi} vs {}",
            alpha - 1.0
        );
        let r = check_derivatives(&ev, &x, &[0.8]).unwrap();
        assert_derivatives(&r, 1e-6, 1e-5, &format!("{barrier:?} tilt {tilt}"));
    }
    assert!(
        KnotDcol::new(m.clone(), bodies.clone(), &pairs)
            .with_mu(0.0)
            .is_err()
    );
    assert!(
        KnotDcol::new(m.clone(), bodies, &pairs)
            .with_mu(f64::NAN)
            .is_err()
    );
}

/// The bi-level MOTT offsets: implicit gradient and Hessian of `phi(q)`
/// against finite differences of the dedicated solver's `phi`.
#[test]
fn reduced_mott_derivatives() {
    use mott_trajopt::KnotMottReduced;
    let m = Arc::new(model());
    let s = Smoothing::OneSided;
    let bodies = bodies(&m, s, false);
    let pairs = [(0, 1), (0, 2), (2, 1)];
    let ev = KnotMottReduced::new(m.clone(), bodies, &pairs, true);
    let nq = m.num_variables();
    // Configurations with the bodies apart and overlapping.
    for q in [
        vec![0.6, 0.2, 0.3, 0.1, -0.2, 0.3, 0.2, -0.3, 0.05],
        vec![1.0, 0.5, 0.4, 0.0, 0.3, -0.2, 0.5, 0.1, 0.0],
        vec![0.2, 0.0, 0.3, 0.4, 0.1, 0.2, -0.4, 0.6, 0.1],
    ] {
        assert_eq!(q.len(), nq);
        let mut x = q.clone();
        x.extend([0.01, 0.02, 0.03]);
        let lambda = [1.3, -0.7, 0.4];
        let r = check_derivatives(&ev, &x, &lambda).unwrap();
        assert_derivatives(&r, 1e-6, 1e-5, "bi-level MOTT offsets");
    }
}

/// The bi-level evaluator warm-starts a new configuration from the first
/// order prediction of the last one whose Jacobian it computed (as along
/// a line search: the Jacobian at the iterate, then trial points along a
/// step). The prediction is only a start: every offset equals that of an
/// evaluator without any history, evaluated at the same configuration.
#[test]
fn reduced_mott_warm_starts_do_not_change_the_offsets() {
    use mott_program::Evaluator;
    use mott_trajopt::KnotMottReduced;
    let m = Arc::new(model());
    let bodies = bodies(&m, Smoothing::OneSided, false);
    let pairs = [(0, 1), (0, 2), (2, 1)];
    let ev = KnotMottReduced::new(m.clone(), bodies.clone(), &pairs, false);
    let q0 = [0.6, 0.2, 0.3, 0.1, -0.2, 0.3, 0.2, -0.3, 0.05];
    let step = [0.3, -0.2, 0.1, 0.2, 0.1, -0.3, 0.2, 0.4, -0.05];
    let mut y = [0.0; 3];
    let mut jv = vec![0.0; ev.jacobian_sparsity().len()];
    ev.eval(&q0, &mut y).unwrap();
    ev.jacobian(&q0, &mut jv).unwrap();
    for alpha in [1.0, 0.5, 0.25, 0.125] {
        let q: Vec<f64> = q0.iter().zip(&step).map(|(a, d)| a + alpha * d).collect();
        ev.eval(&q, &mut y).unwrap();
        let fresh = KnotMottReduced::new(m.clone(), bodies.clone(), &pairs, false);
        let mut y_fresh = [0.0; 3];
        fresh.eval(&q, &mut y_fresh).unwrap();
        for (a, b) in y.iter().zip(&y_fresh) {
            assert!((a - b).abs() < 1e-9, "alpha {alpha}: {a} against {b}");
        }
    }
}

/// A knot evaluator seen between two knots: chain rule of the
/// interpolation, for the three knot evaluators.
#[test]
fn interpolated_derivatives() {
    use mott_program::Evaluator;
    use mott_trajopt::interpolated::Interpolated;
    use mott_trajopt::{KnotDcol, KnotMottReduced};
    let m = Arc::new(model());
    let s = Smoothing::Paper;
    let bodies = bodies(&m, s, false);
    let pairs = [(0, 1), (0, 2), (2, 1)];
    let nq = m.num_variables();
    let q0 = vec![0.6, 0.2, 0.3, 0.1, -0.2, 0.3, 0.2, -0.3, 0.05];
    let q1 = vec![0.9, 0.3, 0.35, 0.0, -0.1, 0.2, 0.3, -0.2, 0.1];
    let inners: Vec<(Arc<dyn Evaluator>, usize)> = vec![
        (
            Arc::new(KnotMott::new(
                m.clone(),
                bodies.clone(),
                &pairs,
                MottForm::Full,
            )),
            36,
        ),
        (
            Arc::new(KnotDcol::new(m.clone(), bodies.clone(), &pairs)),
            0,
        ),
        (
            Arc::new(KnotMottReduced::new(
                m.clone(),
                bodies.clone(),
                &pairs,
                false,
            )),
            0,
        ),
    ];
    for (inner, nrest) in inners {
        let ev = Interpolated::new(inner.clone(), nq, 0.3);
        let mut x: Vec<f64> = q0.iter().chain(&q1).copied().collect();
        // Unknowns of the MOTT evaluator: the static solutions at q(0.3).
        if nrest > 0 {
            let q: Vec<f64> = q0.iter().zip(&q1).map(|(a, b)| 0.7 * a + 0.3 * b).collect();
            let mut xi = q.clone();
            xi.extend((0..nrest).map(|k| match k % 12 {
                0..=5 => 0.03,
                6 => 1.0,
                9 => 0.1,
                10 | 11 => 1.0,
                _ => 0.0,
            }));
            x.extend_from_slice(&xi[nq..]);
        }
        let lambda: Vec<f64> = (0..ev.num_outputs())
            .map(|k| 0.5 + 0.1 * k as f64)
            .collect();
        let r = check_derivatives(&ev, &x, &lambda).unwrap();
        assert_derivatives(&r, 1e-6, 1e-5, "interpolated knot evaluator");
    }
}

/// The MOTT unknowns as auxiliary unknowns: `solve_auxiliary` puts them on
/// the MOTT conditions at any configuration (from rough values, and again
/// after the configuration moved), and `auxiliary_multipliers` solves
/// `J_z^T y = -r` with the evaluator's own Jacobian (which also checks that
/// the geometry's 12 x 12 Jacobian it uses is the evaluator's `J_z`); the
/// same through the interpolation wrapper.
#[test]
fn auxiliary_unknowns_solve_and_adjoint() {
    use mott_trajopt::interpolated::Interpolated;
    let m = Arc::new(model());
    let bodies = bodies(&m, Smoothing::OneSided, false);
    let pairs = [(0, 1), (0, 2), (2, 1)];
    let nq = m.num_variables();
    let plain = KnotMott::new(m.clone(), bodies.clone(), &pairs, MottForm::Full);
    assert!(plain.auxiliary_inputs().is_empty());
    let literal = KnotMott::new(m.clone(), bodies.clone(), &pairs, MottForm::Literal);
    assert!(literal.with_auxiliary(true).auxiliary_inputs().is_empty());
    let ev = KnotMott::new(m.clone(), bodies.clone(), &pairs, MottForm::Full).with_auxiliary(true);
    assert_eq!(
        ev.auxiliary_inputs(),
        (nq..ev.num_inputs()).collect::<Vec<_>>()
    );

    let residual = |ev: &dyn Evaluator, x: &[f64]| {
        let mut y = vec![0.0; ev.num_outputs()];
        ev.eval(x, &mut y).unwrap();
        y.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    };
    let q = [0.6, 0.2, 0.3, 0.1, -0.2, 0.3, 0.2, -0.3, 0.05];
    let mut x: Vec<f64> = q.to_vec();
    for _ in &pairs {
        x.extend([
            0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 1.0, 0.0, 0.0, 0.1, 1.0, 1.0,
        ]);
    }
    assert!(residual(&ev, &x) > 1e-2);
    assert!(ev.solve_auxiliary(&mut x).unwrap());
    assert_eq!(&x[..nq], &q, "the configuration is not an auxiliary input");
    assert!(residual(&ev, &x) < 1e-10, "{}", residual(&ev, &x));
    // The configuration moves: Newton from the old unknowns.
    for v in x.iter_mut().take(nq) {
        *v += 0.02;
    }
    assert!(residual(&ev, &x) > 1e-4);
    ev.solve_auxiliary(&mut x).unwrap();
    assert!(residual(&ev, &x) < 1e-10, "{}", residual(&ev, &x));

    // The adjoint multipliers against the evaluator's Jacobian.
    let check_adjoint = |ev: &dyn Evaluator, x: &[f64]| {
        let aux = ev.auxiliary_inputs();
        let r: Vec<f64> = (0..aux.len()).map(|k| ((k * 5) % 7) as f64 - 3.0).collect();
        let mut y = vec![0.0; ev.num_outputs()];
        assert!(ev.auxiliary_multipliers(x, &r, &mut y).unwrap());
        let mut jac = vec![0.0; ev.jacobian_sparsity().len()];
        ev.jacobian(x, &mut jac).unwrap();
        let mut jty = vec![0.0; ev.num_inputs()];
        for (&(row, col), v) in ev.jacobian_sparsity().iter().zip(&jac) {
            jty[col] += v * y[row];
        }
        for (k, &i) in aux.iter().enumerate() {
            assert!(
                (jty[i] + r[k]).abs() < 1e-9 * (1.0 + r[k].abs()),
                "input {i}: J^T y = {} against -r = {}",
                jty[i],
                -r[k]
            );
        }
    };
    check_adjoint(&ev, &x);

    // Through the interpolation: `q(0.3)` between two configurations.
    let inner: Arc<dyn Evaluator> = Arc::new(
        KnotMott::new(m.clone(), bodies.clone(), &pairs, MottForm::Full).with_auxiliary(true),
    );
    let between = Interpolated::new(inner.clone(), nq, 0.3);
    assert_eq!(
        between.auxiliary_inputs(),
        (2 * nq..between.num_inputs()).collect::<Vec<_>>()
    );
    let q1: Vec<f64> = q.iter().map(|v| v + 0.1).collect();
    let mut xb: Vec<f64> = q.iter().chain(&q1).copied().collect();
    xb.extend_from_slice(&x[nq..]);
    assert!(between.solve_auxiliary(&mut xb).unwrap());
    assert!(residual(&between, &xb) < 1e-10);
    check_adjoint(&between, &xb);
}

/// The lower-triangle values `v` of `ev`'s Hessian pattern as a dense
/// symmetric matrix.
fn dense_symmetric(ev: &dyn Evaluator, v: &[f64]) -> nalgebra::DMatrix<f64> {
    let n = ev.num_inputs();
    let mut h = nalgebra::DMatrix::zeros(n, n);
    for (&(r, c), &x) in ev.hessian_sparsity().unwrap().iter().zip(v) {
        h[(r, c)] += x;
        if r != c {
            h[(c, r)] += x;
        }
    }
    h
}

/// `V diag(min(d, 0)) V^T`: the negative part of a symmetric matrix.
fn negative_of(r: &nalgebra::DMatrix<f64>) -> nalgebra::DMatrix<f64> {
    let e = r.clone().symmetric_eigen();
    let d = e.eigenvalues.map(|v| v.min(0.0));
    &e.eigenvectors * nalgebra::DMatrix::from_diagonal(&d) * e.eigenvectors.transpose()
}

/// The Hessian convexification of the full-rank MOTT evaluator: with the
/// unknowns on the MOTT conditions and the adjoint multipliers of some
/// weights on `phi`, the term is `-(negative part)` of each pair's reduced
/// Hessian `R = Z^T H Z` (computed here densely from the evaluator's
/// Jacobian and Hessian), so that `R + C` is its positive part; the
/// exact Hessian is unchanged by the wider pattern; the bi-level evaluator's
/// Hessian at the same configuration is the same `R`, and its
/// convexification the same term; through the interpolation the term is
/// `A^T C A`.
#[test]
fn hessian_convexification_is_the_negative_part_of_the_reduced_hessian() {
    use mott_trajopt::KnotMottReduced;
    use mott_trajopt::interpolated::Interpolated;
    use nalgebra::DMatrix;
    let m = Arc::new(model());
    let bodies = bodies(&m, Smoothing::OneSided, false);
    let nq = m.num_variables();
    let q = [0.6, 0.2, 0.3, 0.1, -0.2, 0.3, 0.2, -0.3, 0.05];
    // One pair at a time: (box, arm) moves both, (box, post) one body.
    let mut checked_negative = 0;
    for pair in [(0, 1), (0, 2), (2, 1)] {
        for weight in [1.5, -0.8] {
            let plain = KnotMott::new(m.clone(), bodies.clone(), &[pair], MottForm::Full)
                .with_auxiliary(true);
            let ev = KnotMott::new(m.clone(), bodies.clone(), &[pair], MottForm::Full)
                .with_auxiliary(true)
                .with_convexification(true);
            assert!(!plain.has_hessian_convexification());
            assert!(ev.has_hessian_convexification());
            let mut x: Vec<f64> = q.to_vec();
            x.extend([
                0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 1.0, 0.0, 0.0, 0.1, 1.0, 1.0,
            ]);
            ev.solve_auxiliary(&mut x).unwrap();
            // The adjoint multipliers of `weight * phi`.
            let mut r = vec![0.0; 12];
            r[MottForm::PHI] = weight;
            let mut lambda = vec![0.0; 12];
            assert!(ev.auxiliary_multipliers(&x, &r, &mut lambda).unwrap());

            let mut hv = vec![0.0; ev.hessian_sparsity().unwrap().len()];
            ev.hessian(&x, &lambda, &mut hv).unwrap();
            let mut cv = vec![0.0; hv.len()];
            ev.hessian_convexification(&x, &lambda, &mut cv).unwrap();
            let mut pv = vec![0.0; plain.hessian_sparsity().unwrap().len()];
            plain.hessian(&x, &lambda, &mut pv).unwrap();
            let (h, c) = (dense_symmetric(&ev, &hv), dense_symmetric(&ev, &cv));
            assert!(
                (&h - dense_symmetric(&plain, &pv)).amax() < 1e-14,
                "the wider pattern changed the exact Hessian"
            );
            // Z = [I; -J_z^-1 J_q] over (q, z), from the dense Jacobian.
            let mut jv = vec![0.0; ev.jacobian_sparsity().len()];
            ev.jacobian(&x, &mut jv).unwrap();
            let mut jac = DMatrix::zeros(12, ev.num_inputs());
            for (&(row, col), &v) in ev.jacobian_sparsity().iter().zip(&jv) {
                jac[(row, col)] = v;
            }
            let jz = jac.columns(nq, 12).clone_owned();
            let dz = -jz.lu().solve(&jac.columns(0, nq).clone_owned()).unwrap();
            let mut z = DMatrix::zeros(nq + 12, nq);
            z.view_mut((0, 0), (nq, nq)).fill_with_identity();
            z.view_mut((nq, 0), (12, nq)).copy_from(&dz);
            let red = z.transpose() * &h * &z;
            let want = -negative_of(&red);
            let scale = 1.0 + red.amax();
            let what = format!("pair {pair:?}, weight {weight}");
            assert!(
                (c.view((0, 0), (nq, nq)) - &want).amax() < 1e-9 * scale,
                "{what}: the term is not the negative part of R"
            );
            assert!(
                c.columns(nq, 12).amax() == 0.0,
                "{what}: a term outside q-q"
            );
            let fixed = &red + c.view((0, 0), (nq, nq));
            let min = fixed.clone().symmetric_eigen().eigenvalues.min();
            assert!(min > -1e-9 * scale, "{what}: R + C has eigenvalue {min}");
            if red.clone().symmetric_eigen().eigenvalues.min() < -1e-6 * scale {
                checked_negative += 1;
            }

            // The bi-level evaluator: its Hessian of `weight * phi(q)` is
            // R, and its convexification the same term.
            let bi = KnotMottReduced::new(m.clone(), bodies.clone(), &[pair], false)
                .with_convexification(true);
            let mut bv = vec![0.0; bi.hessian_sparsity().unwrap().len()];
            bi.hessian(&q, &[weight], &mut bv).unwrap();
            let bh = dense_symmetric(&bi, &bv);
            assert!(
                (&bh - &red).amax() < 1e-7 * scale,
                "{what}: bi-level Hessian {bh} against R {red}"
            );
            let mut bc = vec![0.0; bv.len()];
            bi.hessian_convexification(&q, &[weight], &mut bc).unwrap();
            assert!(
                (dense_symmetric(&bi, &bc) - &want).amax() < 1e-7 * scale,
                "{what}: bi-level convexification"
            );

            // Between two knots: A^T C A with A = [(1 - s) I, s I] on q.
            let s = 0.3;
            let inner: Arc<dyn Evaluator> = Arc::new(ev);
            let between = Interpolated::new(inner, nq, s);
            assert!(between.has_hessian_convexification());
            let mut xb: Vec<f64> = q.iter().chain(q.iter()).copied().collect();
            xb.extend_from_slice(&x[nq..]);
            let mut ib = vec![0.0; between.hessian_sparsity().unwrap().len()];
            between
                .hessian_convexification(&xb, &lambda, &mut ib)
                .unwrap();
            let mut a = DMatrix::zeros(nq, 2 * nq);
            a.view_mut((0, 0), (nq, nq)).fill_diagonal(1.0 - s);
            a.view_mut((0, nq), (nq, nq)).fill_diagonal(s);
            let mapped = a.transpose() * c.view((0, 0), (nq, nq)) * &a;
            let got = dense_symmetric(&between, &ib);
            assert!(
                (got.view((0, 0), (2 * nq, 2 * nq)) - mapped).amax() < 1e-12 * scale,
                "{what}: interpolated convexification"
            );
        }
    }
    assert!(
        checked_negative >= 3,
        "only {checked_negative} indefinite cases"
    );
}

/// The adjoint multipliers reuse the Jacobian `J_z` that the auxiliary
/// solve left, and only at its inputs: at the solved point they are bitwise
/// those of an evaluator that computes `J_z` afresh; after the
/// configuration or one unknown moved (no new solve), too (a stale `J_z`
/// would give other multipliers: checked by breaking the comparison of the
/// inputs).
#[test]
fn adjoint_multipliers_reuse_the_auxiliary_solves_jacobian_only_at_its_inputs() {
    let m = Arc::new(model());
    let bodies = bodies(&m, Smoothing::OneSided, false);
    let pairs = [(0, 1), (0, 2), (2, 1)];
    let nq = m.num_variables();
    let new =
        || KnotMott::new(m.clone(), bodies.clone(), &pairs, MottForm::Full).with_auxiliary(true);
    let (ev, fresh) = (new(), new());
    let mut x: Vec<f64> = vec![0.6, 0.2, 0.3, 0.1, -0.2, 0.3, 0.2, -0.3, 0.05];
    for _ in &pairs {
        x.extend([
            0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 1.0, 0.0, 0.0, 0.1, 1.0, 1.0,
        ]);
    }
    // From rough unknowns the solve falls back to the cold query (which
    // leaves no Jacobian); after a small move Newton refines them.
    assert!(ev.solve_auxiliary(&mut x).unwrap());
    for v in x.iter_mut().take(nq) {
        *v += 0.02;
    }
    assert!(ev.solve_auxiliary(&mut x).unwrap());
    let r: Vec<f64> = (0..ev.auxiliary_inputs().len())
        .map(|k| ((k * 5) % 7) as f64 - 3.0)
        .collect();
    let multipliers = |ev: &KnotMott, x: &[f64]| {
        let mut y = vec![0.0; ev.num_outputs()];
        assert!(ev.auxiliary_multipliers(x, &r, &mut y).unwrap());
        y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(multipliers(&ev, &x), multipliers(&fresh, &x));
    let mut moved_q = x.clone();
    for v in moved_q.iter_mut().take(nq) {
        *v += 1e-3;
    }
    assert_eq!(multipliers(&ev, &moved_q), multipliers(&fresh, &moved_q));
    assert_ne!(multipliers(&ev, &moved_q), multipliers(&ev, &x));
    let mut moved_z = x.clone();
    moved_z[nq + 12 + 9] += 1e-3;
    assert_eq!(multipliers(&ev, &moved_z), multipliers(&fresh, &moved_z));
    assert_ne!(multipliers(&ev, &moved_z), multipliers(&ev, &x));
}
