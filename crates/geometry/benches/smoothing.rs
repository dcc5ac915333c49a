//! Per-call cost of the smoothed polytopes' derivatives: value, gradient and
//! Hessian ([`SmoothConvex::evaluate`]); the same plus the third derivative
//! contracted with a vector by hyper-dual numbers (the generic path,
//! [`third_contraction_ad`]); and the closed form in one pass
//! ([`SmoothPolytope::evaluate_third`]).
//!
//! `cargo bench -p mott-geometry --bench smoothing` prints, for each rho and
//! smoothing, the median over the static scene's polytopes of the per-call
//! time (median of `BATCHES` batches of `CALLS` calls at points on the
//! surface).

use mott_geometry::convex::third_contraction_ad;
use mott_geometry::scene::StaticScene;
use mott_geometry::{SmoothConvex, SmoothPolytope, Smoothing};
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Instant;

const BATCHES: usize = 15;
const CALLS: usize = 200;

/// Median over batches of the time per call (ns) of `f` over `points`.
fn per_call_ns(
    points: &[(Vector3<f64>, Vector3<f64>)],
    mut f: impl FnMut(&Vector3<f64>, &Vector3<f64>),
) -> f64 {
    let mut v: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..CALLS / points.len().max(1) {
                for (x, w) in points {
                    f(x, w);
                }
            }
            t.elapsed().as_secs_f64() * 1e9 / (CALLS / points.len().max(1) * points.len()) as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let scene = StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))
    .expect("scene");
    let quick = std::env::args().any(|a| a == "--quick");
    let step = if quick { 10 } else { 1 };
    println!(
        "{:<22} {:>14} {:>22} {:>18} {:>8}",
        "", "evaluate", "evaluate + AD third", "evaluate_third", "speed-up"
    );
    for rho in [1u32, 3, 9] {
        for sm in [Smoothing::Paper, Smoothing::OneSided] {
            let (mut ev, mut ad, mut cf) = (Vec::new(), Vec::new(), Vec::new());
            for [a, _] in scene.pairs.iter().step_by(step) {
                let Ok(s) = SmoothPolytope::new(&a.polytope, rho, sm) else {
                    continue;
                };
                let points: Vec<(Vector3<f64>, Vector3<f64>)> = (0..20)
                    .filter_map(|k| {
                        let t = k as f64 * 0.7;
                        let d = Vector3::new(t.cos(), t.sin(), (1.3 * t).cos()).normalize();
                        let (x, _) = mott_geometry::barrier::support(&s, &d).ok()?;
                        Some((x, Vector3::new(0.3, -0.5, 0.8)))
                    })
                    .collect();
                ev.push(per_call_ns(&points, |x, _| {
                    black_box(s.evaluate(black_box(x)));
                }));
                ad.push(per_call_ns(&points, |x, w| {
                    black_box(s.evaluate(black_box(x)));
                    black_box(third_contraction_ad(&s, black_box(x), w));
                }));
                cf.push(per_call_ns(&points, |x, w| {
                    black_box(s.evaluate_third(black_box(x), w));
                }));
            }
            let (e, a, c) = (median(&mut ev), median(&mut ad), median(&mut cf));
            println!(
                "rho {rho} {:<16} {:>11.0} ns {:>19.0} ns {:>15.0} ns {:>7.1}x",
                sm.name(),
                e,
                a,
                c,
                a / c
            );
        }
    }
}
