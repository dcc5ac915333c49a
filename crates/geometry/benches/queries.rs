//! Per-pair timings on the static scene: the dedicated MOTT query, the
//! minimum-scaling LP (dedicated simplex and clarabel, and with its
//! derivatives), the Ipopt MOTT query, and the ground truth.
//!
//! `cargo bench -p mott-geometry --bench queries` prints a table: for each
//! method, the median over pairs of the per-pair median of `REPS` runs, and
//! the mean over pairs.

use mott_geometry::min_scaling::{
    min_scaling, min_scaling_clarabel, min_scaling_lp, min_scaling_with,
};
use mott_geometry::scene::StaticScene;
use mott_geometry::{MottSolver, SmoothPolytope, Smoothing, polytope_distance, program};
use std::hint::black_box;
use std::time::Instant;

const REPS: usize = 15;

fn time_us(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut v: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn summary(name: &str, v: &mut [f64]) {
    v.sort_by(f64::total_cmp);
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{name:<44} median {:>9.2} us   mean {:>9.2} us   max {:>9.1} us   ({} pairs)",
        v[v.len() / 2],
        mean,
        v[v.len() - 1],
        v.len()
    );
}

fn main() {
    let scene = StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))
    .expect("scene");
    let quick = std::env::args().any(|a| a == "--quick");
    let reps = if quick { 3 } else { REPS };
    let solver = MottSolver::default();
    let mut gjk = Vec::new();
    let (mut lp, mut clar, mut deriv, mut grad) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for [a, b] in &scene.pairs {
        gjk.push(time_us(
            || {
                drop(black_box(polytope_distance(
                    &a.polytope,
                    &a.pose,
                    &b.polytope,
                    &b.pose,
                )))
            },
            reps,
        ));
        lp.push(time_us(
            || {
                drop(black_box(min_scaling_lp(
                    &a.polytope,
                    &a.pose,
                    &b.polytope,
                    &b.pose,
                )))
            },
            reps,
        ));
        clar.push(time_us(
            || {
                drop(black_box(min_scaling_clarabel(
                    &a.polytope,
                    &a.pose,
                    &b.polytope,
                    &b.pose,
                )))
            },
            reps,
        ));
        let (qi, qj) = (a.pose.to_coordinates(), b.pose.to_coordinates());
        deriv.push(time_us(
            || drop(black_box(min_scaling(&a.polytope, &qi, &b.polytope, &qj))),
            reps,
        ));
        grad.push(time_us(
            || {
                drop(black_box(min_scaling_with(
                    &a.polytope,
                    &qi,
                    &b.polytope,
                    &qj,
                    false,
                )))
            },
            reps,
        ));
    }
    summary("exact polytope distance (parry GJK/EPA)", &mut gjk);
    summary("min scaling LP, dedicated simplex", &mut lp);
    summary("min scaling LP, clarabel", &mut clar);
    summary("min scaling + gradient (12 coords)", &mut grad);
    summary("min scaling + gradient + Hessian (12 coords)", &mut deriv);
    for rho in [1u32, 3, 5, 9] {
        for sm in [Smoothing::Paper, Smoothing::OneSided] {
            let mut fast = Vec::new();
            let mut warm = Vec::new();
            let mut ipopt = Vec::new();
            for (p, [a, b]) in scene.pairs.iter().enumerate() {
                let (Ok(si), Ok(sj)) = (
                    SmoothPolytope::new(&a.polytope, rho, sm),
                    SmoothPolytope::new(&b.polytope, rho, sm),
                ) else {
                    continue;
                };
                fast.push(time_us(
                    || drop(black_box(solver.query(&si, &a.pose, &sj, &b.pose))),
                    reps,
                ));
                let sol = solver.query(&si, &a.pose, &sj, &b.pose).expect("solve");
                warm.push(time_us(
                    || {
                        drop(black_box(solver.solve(
                            &si,
                            &a.pose,
                            &sj,
                            &b.pose,
                            Some(&sol),
                        )))
                    },
                    reps,
                ));
                if sm == Smoothing::Paper && (!quick || p % 10 == 0) {
                    ipopt.push(time_us(
                        || {
                            drop(black_box(program::ipopt_query(
                                &si, &a.pose, &sj, &b.pose, false,
                            )))
                        },
                        1,
                    ));
                }
            }
            summary(
                &format!("rho {rho} {:<9} dedicated MOTT (GJK start)", sm.name()),
                &mut fast,
            );
            summary(
                &format!("rho {rho} {:<9} dedicated MOTT (warm start)", sm.name()),
                &mut warm,
            );
            if sm == Smoothing::Paper && rho == 3 {
                let (mut lit, mut ok, mut n) = (Vec::new(), 0, 0);
                for (p, [a, b]) in scene.pairs.iter().enumerate() {
                    if quick && p % 10 != 0 {
                        continue;
                    }
                    let si = SmoothPolytope::new(&a.polytope, rho, sm).expect("smooth");
                    let sj = SmoothPolytope::new(&b.polytope, rho, sm).expect("smooth");
                    let fast = solver.query(&si, &a.pose, &sj, &b.pose).expect("solve");
                    let t = Instant::now();
                    let r = program::ipopt_query(&si, &a.pose, &sj, &b.pose, true);
                    lit.push(t.elapsed().as_secs_f64() * 1e6);
                    n += 1;
                    if r.is_ok_and(|s| (s.phi - fast.phi).abs() < 1e-6) {
                        ok += 1;
                    }
                }
                summary(
                    &format!("rho 3 paper     Ipopt MOTT (literal), {ok}/{n} right"),
                    &mut lit,
                );
            }
            if !ipopt.is_empty() {
                summary(
                    &format!("rho {rho} {:<9} Ipopt MOTT (full rank)", sm.name()),
                    &mut ipopt,
                );
            }
        }
    }
}
