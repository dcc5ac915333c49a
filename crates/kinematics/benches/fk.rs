//! Forward kinematics and Jacobians of the dual-arm model (criterion).
//!
//! `cargo bench -p mott-kinematics --bench fk`

use criterion::{Criterion, criterion_group, criterion_main};
use mott_kinematics::{JointSpec, Model, ModelBuilder, Transform, Workspace, load_urdf};
use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use std::hint::black_box;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/dual_panda.urdf");

const Q: [f64; 14] = [
    0.4182, 0.0569, 0.0, -2.1431, 0.0, 1.7530, 0.7850, //
    -0.4182, 0.0569, 0.0, -2.1431, 0.0, 1.7530, 0.7850,
];

/// The left arm alone: a 7-joint Panda (link0 .. hand).
fn single_arm(dual: &Model) -> Model {
    let mut b = ModelBuilder::new();
    for l in dual.links().iter().filter(|l| l.name.starts_with("left_")) {
        b.add_link_with(&l.name, l.collisions.clone());
    }
    for j in dual
        .joints()
        .iter()
        .filter(|j| j.name.starts_with("left_joint") || j.name == "left_hand_joint")
    {
        b.add_joint(JointSpec {
            name: j.name.clone(),
            kind: j.kind,
            parent: dual.links()[j.parent].name.clone(),
            child: dual.links()[j.child].name.clone(),
            origin: j.origin,
            axis: j.axis,
            limits: j.limits,
            actuation: mott_kinematics::Actuation::Own,
        });
    }
    b.build_single_root().unwrap()
}

fn bench(c: &mut Criterion) {
    let dual = load_urdf(MODEL).unwrap();
    let n = dual.num_variables();
    let mut ws = Workspace::new(&dual);
    let mut jacs: Vec<Matrix6xX<f64>> =
        (0..dual.num_links()).map(|_| Matrix6xX::zeros(n)).collect();

    c.bench_function("dual_arm: FK (update)", |b| {
        b.iter(|| dual.update(&mut ws, black_box(&Q)).unwrap())
    });
    c.bench_function("dual_arm: FK + frame Jacobians of all links", |b| {
        b.iter(|| {
            dual.update(&mut ws, black_box(&Q)).unwrap();
            for (l, jac) in jacs.iter_mut().enumerate() {
                dual.frame_jacobian(&ws, l, jac).unwrap();
            }
        })
    });
    let mut poses = vec![Transform::identity(); dual.num_links()];
    c.bench_function("dual_arm: generic FK, T = f64", |b| {
        b.iter(|| {
            dual.forward_kinematics_into(black_box(&Q[..]), &mut poses)
                .unwrap()
        })
    });
    let hand = dual.link_id("left_hand").unwrap();
    let mut h = DMatrix::zeros(n, n);
    let p = Point3::new(0.0, 0.05, 0.03);
    let lambda = Vector3::new(0.3, -0.2, 0.9);
    c.bench_function("dual_arm: point Hessian contraction (hand)", |b| {
        b.iter(|| {
            dual.point_hessian_contraction(&ws, hand, black_box(&p), &lambda, &mut h)
                .unwrap()
        })
    });

    let arm = single_arm(&dual);
    let mut ws1 = Workspace::new(&arm);
    let q1 = &Q[..7];
    c.bench_function("one Panda arm: FK (update)", |b| {
        b.iter(|| arm.update(&mut ws1, black_box(q1)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
