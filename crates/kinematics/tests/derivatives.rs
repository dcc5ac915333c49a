//! The closed-form Jacobians and second-derivative contractions of the fast
//! path against central finite differences (to 1e-7) and against the exact
//! derivatives that num-dual's hyper-dual numbers carry through the generic
//! forward kinematics (to 1e-10), on a model with every kind of joint
//! (general axes, prismatic, continuous, mimic joints on the same chain as
//! their master, fixed joints, several roots, a free body) and on the
//! dual-arm model.

use mott_kinematics::{
    Collision, JointSpec, Limits, Model, ModelBuilder, Transform, Workspace, load_urdf,
};
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Matrix6xX, Point3, Vector3};
use num_dual::HyperDual64;

const DUAL_PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/dual_panda.urdf");

/// Every joint kind, mimics with multipliers and offsets, general axes.
fn zoo() -> Model {
    let mut b = ModelBuilder::new();
    for l in [
        "world",
        "a",
        "b",
        "c",
        "d",
        "e",
        "f",
        "g",
        "other_root",
        "h",
    ] {
        b.add_link(l);
    }
    let t = |xyz: [f64; 3], rpy: [f64; 3]| Transform::from_xyz_rpy(xyz, rpy);
    let lim = Limits::new(-3.0, 3.0, 1.0);
    b.add_joint(JointSpec::revolute(
        "j_a",
        "world",
        "a",
        t([0.1, 0.2, 0.3], [0.3, -0.2, 0.5]),
        Vector3::new(1.0, 2.0, -0.5),
        lim,
    ));
    b.add_joint(JointSpec::prismatic(
        "j_b",
        "a",
        "b",
        t([0.0, 0.4, 0.1], [0.0, 0.7, 0.0]),
        Vector3::new(0.3, -1.0, 0.2),
        lim,
    ));
    b.add_joint(JointSpec::fixed(
        "j_c",
        "b",
        "c",
        t([0.2, 0.0, -0.1], [1.0, 0.2, -0.4]),
    ));
    // Mimics j_a on the same chain: q[j_a] appears twice in the chain of c and below.
    b.add_joint(
        JointSpec::revolute(
            "j_d",
            "c",
            "d",
            t([0.3, 0.1, 0.0], [-0.5, 0.0, 0.9]),
            Vector3::y(),
            lim,
        )
        .mimic("j_a", -1.7, 0.3),
    );
    b.add_joint(JointSpec::continuous(
        "j_e",
        "d",
        "e",
        t([0.0, 0.0, 0.25], [0.0; 3]),
        -Vector3::x(),
    ));
    // A prismatic mimic of the prismatic j_b, and a mimic of a mimic.
    b.add_joint(
        JointSpec::prismatic(
            "j_f",
            "e",
            "f",
            t([0.1, -0.2, 0.0], [0.2; 3]),
            Vector3::z(),
            lim,
        )
        .mimic("j_b", 0.6, -0.05),
    );
    b.add_joint(
        JointSpec::revolute(
            "j_g",
            "f",
            "g",
            t([0.0, 0.15, 0.05], [0.0, 0.0, 0.3]),
            -Vector3::z(),
            lim,
        )
        .mimic("j_d", 2.0, 0.1),
    );
    b.add_joint(JointSpec::revolute(
        "j_h",
        "other_root",
        "h",
        t([0.0, 0.0, 0.1], [0.0; 3]),
        Vector3::new(0.0, 1.0, 1.0),
        lim,
    ));
    b.set_root_pose("other_root", t([1.0, -1.0, 0.5], [0.1, 0.2, 0.3]))
        .unwrap();
    b.add_free_body(
        "box",
        "g",
        vec![Collision::cuboid_at(Vector3::zeros(), Vector3::repeat(0.1))],
    );
    b.build().unwrap()
}

fn dual_panda() -> Model {
    load_urdf(DUAL_PANDA).unwrap()
}

/// Deterministic pseudo-random numbers in [-1, 1].
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn vec3(&mut self) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next())
    }
}

fn configs(model: &Model, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut r = Lcg(seed);
    (0..count)
        .map(|_| {
            model
                .variables()
                .iter()
                .map(|v| {
                    let (lo, hi) = (v.lower.max(-2.0), v.upper.min(2.0));
                    lo + (hi - lo) * 0.5 * (r.next() + 1.0)
                })
                .collect()
        })
        .collect()
}

fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        s[(2, 1)] - s[(1, 2)],
        s[(0, 2)] - s[(2, 0)],
        s[(1, 0)] - s[(0, 1)],
    ) * 0.5
}

/// Hyper-dual joint vector with eps1 on variable a, eps2 on variable b.
fn hyper(q: &[f64], a: usize, b: usize) -> Vec<HyperDual64> {
    q.iter()
        .enumerate()
        .map(|(i, &x)| {
            let mut h = HyperDual64::from_re(x);
            if i == a {
                h.eps1 = 1.0;
            }
            if i == b {
                h.eps2 = 1.0;
            }
            h
        })
        .collect()
}

fn lift_point(p: &Point3<f64>) -> Point3<HyperDual64> {
    p.map(HyperDual64::from_re)
}

fn check_model(model: &Model, count: usize, seed: u64) {
    let n = model.num_variables();
    let mut ws = Workspace::new(model);
    let mut rng = Lcg(seed ^ 0x9e37);
    let h = 1e-6;
    let mut frame = Matrix6xX::zeros(n);
    let mut pj = Matrix3xX::zeros(n);
    let mut dj = Matrix3xX::zeros(n);
    let mut pj_plus = Matrix3xX::zeros(n);
    let mut pj_minus = Matrix3xX::zeros(n);
    let mut ph = DMatrix::zeros(n, n);
    let mut dh = DMatrix::zeros(n, n);
    for q in configs(model, count, seed) {
        model.update(&mut ws, &q).unwrap();
        let poses = model.forward_kinematics(&q).unwrap();
        // The fast path and the generic path agree.
        for (a, b) in ws.poses().iter().zip(&poses) {
            assert!((a.rotation - b.rotation).amax() < 1e-15);
            assert!((a.translation - b.translation).amax() < 1e-15);
        }
        let plus_minus: Vec<(Vec<Transform>, Vec<Transform>)> = (0..n)
            .map(|a| {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[a] += h;
                qm[a] -= h;
                (
                    model.forward_kinematics(&qp).unwrap(),
                    model.forward_kinematics(&qm).unwrap(),
                )
            })
            .collect();
        // Exact derivatives by hyper-duals, one FK per pair (a, b).
        let duals: Vec<Vec<Vec<Transform<HyperDual64>>>> = (0..n)
            .map(|a| {
                (0..n)
                    .map(|b| model.forward_kinematics(&hyper(&q, a, b)).unwrap())
                    .collect()
            })
            .collect();
        for link in 0..model.num_links() {
            let p = Point3::from(rng.vec3() * 0.3);
            let d = rng.vec3();
            let lambda = rng.vec3();
            model.frame_jacobian(&ws, link, &mut frame).unwrap();
            model.point_jacobian(&ws, link, &p, &mut pj).unwrap();
            model.direction_jacobian(&ws, link, &d, &mut dj).unwrap();
            model
                .point_hessian_contraction(&ws, link, &p, &lambda, &mut ph)
                .unwrap();
            model
                .direction_hessian_contraction(&ws, link, &d, &lambda, &mut dh)
                .unwrap();
            let r = poses[link].rotation;
            for a in 0..n {
                let (fp, fm) = (&plus_minus[a].0[link], &plus_minus[a].1[link]);
                // Finite differences.
                let dt = (fp.translation - fm.translation) / (2.0 * h);
                let dr = (fp.rotation - fm.rotation) / (2.0 * h);
                let omega = vee(&(dr * r.transpose()));
                let dx = (fp.transform_point(&p) - fm.transform_point(&p)) / (2.0 * h);
                let dd = (fp.rotation * d - fm.rotation * d) / (2.0 * h);
                let tol = 1e-7;
                let ctx = format!(
                    "{} link {} var {a}",
                    model.source(),
                    model.links()[link].name
                );
                assert!(
                    (frame.fixed_view::<3, 1>(0, a) - omega).amax() < tol,
                    "omega {ctx}"
                );
                assert!(
                    (frame.fixed_view::<3, 1>(3, a) - dt).amax() < tol,
                    "v {ctx}"
                );
                assert!((pj.column(a) - dx).amax() < tol, "point {ctx}");
                assert!((dj.column(a) - dd).amax() < tol, "dir {ctx}");
                // Exact first derivatives.
                let t = &duals[a][a][link];
                let x = t.transform_point(&lift_point(&p));
                let dxe = Vector3::new(x.x.eps1, x.y.eps1, x.z.eps1);
                assert!((pj.column(a) - dxe).amax() < 1e-12, "point exact {ctx}");
                let dte = t.translation.map(|v| v.eps1);
                assert!(
                    (frame.fixed_view::<3, 1>(3, a) - dte).amax() < 1e-12,
                    "v exact {ctx}"
                );
                let dre = t.rotation.map(|v| v.eps1);
                assert!(
                    (frame.fixed_view::<3, 1>(0, a) - vee(&(dre * r.transpose()))).amax() < 1e-12,
                    "omega exact {ctx}"
                );
                // Second derivatives: exact, and finite differences of the Jacobian.
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[a] += h;
                qm[a] -= h;
                let mut wp = Workspace::new(model);
                let mut wm = Workspace::new(model);
                model.update(&mut wp, &qp).unwrap();
                model.update(&mut wm, &qm).unwrap();
                model.point_jacobian(&wp, link, &p, &mut pj_plus).unwrap();
                model.point_jacobian(&wm, link, &p, &mut pj_minus).unwrap();
                for b in 0..n {
                    let t = &duals[a][b][link];
                    let x = t.transform_point(&lift_point(&p));
                    let hx = Vector3::new(x.x.eps1eps2, x.y.eps1eps2, x.z.eps1eps2);
                    assert!(
                        (ph[(a, b)] - lambda.dot(&hx)).abs() < 1e-10,
                        "point hess {ctx} {b}"
                    );
                    let dl = t.rotation * d.map(HyperDual64::from_re);
                    let hd = dl.map(|v| v.eps1eps2);
                    assert!(
                        (dh[(a, b)] - lambda.dot(&hd)).abs() < 1e-10,
                        "dir hess {ctx} {b}"
                    );
                    let fd = lambda.dot(&((pj_plus.column(b) - pj_minus.column(b)) / (2.0 * h)));
                    assert!((ph[(a, b)] - fd).abs() < 1e-7, "point hess fd {ctx} {b}");
                }
            }
            assert!((&ph - ph.transpose()).amax() < 1e-14);
        }
    }
}

#[test]
fn zoo_derivatives_match_finite_differences_and_duals() {
    let m = zoo();
    // Mimic of a mimic: j_g = 2 * (-1.7 * q_a + 0.3) + 0.1.
    let g = &m.joints()[m.joint_id("j_g").unwrap()];
    let d = g.drive.unwrap();
    assert_eq!(m.variables()[d.variable].name, "j_a");
    assert!((d.multiplier + 3.4).abs() < 1e-15 && (d.offset - 0.7).abs() < 1e-15);
    assert_eq!(m.num_variables(), 4 + 6);
    check_model(&m, 4, 7);
}

#[test]
fn dual_panda_derivatives_match_finite_differences_and_duals() {
    check_model(&dual_panda(), 2, 11);
}

#[test]
fn jacobian_buffers_of_the_wrong_size_are_errors() {
    let m = dual_panda();
    let mut ws = Workspace::new(&m);
    assert!(m.update(&mut ws, &[0.0; 3]).is_err());
    m.update(&mut ws, &[0.0; 14]).unwrap();
    let mut bad = Matrix6xX::zeros(13);
    let err = m.frame_jacobian(&ws, 3, &mut bad).unwrap_err();
    assert!(err.to_string().contains("6x14"), "{err}");
    let mut bad = DMatrix::zeros(14, 13);
    assert!(
        m.point_hessian_contraction(&ws, 3, &Point3::origin(), &Vector3::x(), &mut bad)
            .is_err()
    );
}

#[test]
fn chain_joints_expose_axes_origins_and_multipliers() {
    let m = zoo();
    let mut ws = Workspace::new(&m);
    let q = configs(&m, 1, 3).remove(0);
    m.update(&mut ws, &q).unwrap();
    let g = m.link_id("g").unwrap();
    let chain: Vec<_> = m.chain_joints(&ws, g).collect();
    let names: Vec<&str> = chain
        .iter()
        .map(|c| m.joints()[c.joint].name.as_str())
        .collect();
    assert_eq!(names, ["j_a", "j_b", "j_d", "j_e", "j_f", "j_g"]);
    assert_eq!(chain[2].multiplier, -1.7);
    assert_eq!(chain[2].variable, chain[0].variable);
    for c in &chain {
        assert!((c.axis.norm() - 1.0).abs() < 1e-14);
    }
    assert_eq!(m.chain_variables(g), vec![0, 1, 2]);
}

#[test]
fn bad_link_ids_and_foreign_workspaces_are_errors_not_panics() {
    let m = dual_panda();
    let other = zoo();
    let mut ws = Workspace::new(&m);
    m.update(&mut ws, &[0.0; 14]).unwrap();
    let mut jac = Matrix6xX::zeros(14);
    assert!(m.frame_jacobian(&ws, 99, &mut jac).is_err());
    let foreign = Workspace::new(&other);
    assert!(m.frame_jacobian(&foreign, 1, &mut jac).is_err());
    let mut pj = Matrix3xX::zeros(14);
    assert!(
        m.point_jacobian(&ws, 99, &Point3::origin(), &mut pj)
            .is_err()
    );
    assert!(
        m.direction_jacobian(&foreign, 1, &Vector3::x(), &mut pj)
            .is_err()
    );
    let mut h = DMatrix::zeros(14, 14);
    assert!(
        m.direction_hessian_contraction(&ws, 99, &Vector3::x(), &Vector3::x(), &mut h)
            .is_err()
    );
    assert!(m.link_pose(&[0.0; 14], 99).is_err());
    assert!(m.forward_kinematics(&[0.0; 13]).is_err());
}
