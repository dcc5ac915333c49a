//! Cost of one evaluation of the MOTT conditions' Hessian (all pairs of one
//! knot, `KnotMott::hessian`, the call the trajectory solvers make per
//! iteration and knot) on the paper's scenes, both forms.
//!
//! `cargo bench -p mott-trajopt --bench hessian` prints, per scene and form,
//! the median over `BATCHES` batches of the time per call, at the middle
//! knot of the straight line, every pair's unknowns at the bodies'
//! interior points, all multipliers 1 (the cost does not depend on the
//! values: no branch depends on them).

use mott_geometry::SmoothConvex;
use mott_program::Evaluator;
use mott_trajopt::problem::{CURVATURE_FLOOR, collision_bodies};
use mott_trajopt::scene::SceneLoader;
use mott_trajopt::{KnotMott, MottForm};
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

const BATCHES: usize = 15;

fn main() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let loader = SceneLoader::new().model_dir(format!("{root}/models"));
    let quick = std::env::args().any(|a| a == "--quick");
    let calls = if quick { 20 } else { 200 };
    for name in ["freebody", "drone", "dual_arm"] {
        let scene = loader
            .load_file(format!("{root}/scenes/{name}.json").as_ref())
            .expect("scene");
        let bodies = Arc::new(collision_bodies(&scene, CURVATURE_FLOOR, false).expect("bodies"));
        let model = Arc::new(scene.model.clone());
        let line = scene.straight_line();
        let q = &line[line.len() / 2];
        for form in [MottForm::Full, MottForm::Literal] {
            let ev = KnotMott::new(model.clone(), bodies.clone(), &scene.pairs, form);
            let mut x = q.clone();
            for &(a, b) in &scene.pairs {
                let mut z = vec![0.0; form.unknowns()];
                let (ua, ub) = (
                    bodies[a].shape.interior_point(),
                    bodies[b].shape.interior_point(),
                );
                z[..3].copy_from_slice(ua.coords.as_slice());
                z[3..6].copy_from_slice(ub.coords.as_slice());
                z[6] = 1.0;
                z[MottForm::PHI] = 0.1;
                for v in z.iter_mut().skip(MottForm::PHI + 1) {
                    *v = 1.0;
                }
                x.extend(z);
            }
            assert_eq!(x.len(), ev.num_inputs());
            let lambda = vec![1.0; ev.num_outputs()];
            let nnz = ev.hessian_sparsity().expect("sparse Hessian").len();
            let mut values = vec![0.0; nnz];
            let mut t: Vec<f64> = (0..BATCHES)
                .map(|_| {
                    let start = Instant::now();
                    for _ in 0..calls {
                        ev.hessian(black_box(&x), &lambda, &mut values)
                            .expect("Hessian");
                        black_box(&values);
                    }
                    start.elapsed().as_secs_f64() * 1e6 / calls as f64
                })
                .collect();
            t.sort_by(f64::total_cmp);
            println!(
                "{name:<9} {:<8} {:>3} pairs  Hessian {:>8.1} us per call ({:.2} us per pair)",
                format!("{form:?}"),
                scene.pairs.len(),
                t[BATCHES / 2],
                t[BATCHES / 2] / scene.pairs.len() as f64
            );
        }
    }
}
