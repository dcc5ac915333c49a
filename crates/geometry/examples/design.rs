//! Scratch: approximation error of the smoothings and the dedicated solver on the static scene.
use mott_geometry::*;
fn main() -> Result<()> {
    let scene = scene::StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))?;
    let rhos: Vec<u32> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let exact: Vec<SignedDistance> = scene
        .pairs
        .iter()
        .map(|[a, b]| polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap())
        .collect();
    let ybars: Vec<[Vec<f64>; 2]> = scene
        .pairs
        .iter()
        .map(|[a, b]| {
            [
                smooth::ybar(&a.polytope).unwrap(),
                smooth::ybar(&b.polytope).unwrap(),
            ]
        })
        .collect();
    let solver = MottSolver::default();
    for &rho in &rhos {
        for sm in [Smoothing::Paper, Smoothing::OneSided] {
            let mut errs = Vec::new();
            let (mut empty, mut fb, mut serr, mut tt, mut n, mut its) = (0, 0, 0.0f64, 0.0, 0, 0);
            for (p, [a, b]) in scene.pairs.iter().enumerate() {
                let (Ok(si), Ok(sj)) = (
                    SmoothPolytope::with_ybar(&a.polytope, ybars[p][0].clone(), rho, sm),
                    SmoothPolytope::with_ybar(&b.polytope, ybars[p][1].clone(), rho, sm),
                ) else {
                    empty += 1;
                    continue;
                };
                let r = reference::smooth_distance(&si, &a.pose, &sj, &b.pose, &[exact[p].normal])?;
                let t0 = std::time::Instant::now();
                let s = solver.query(&si, &a.pose, &sj, &b.pose)?;
                tt += t0.elapsed().as_secs_f64();
                n += 1;
                its += s.iterations;
                if s.fallback {
                    fb += 1;
                }
                if s.fallback || (s.phi - r.phi).abs() > 1e-7 {
                    println!(
                        "  pair {p} solver {} ref {} diff {:e} fb {} exact {}",
                        s.phi,
                        r.phi,
                        s.phi - r.phi,
                        s.fallback,
                        exact[p].phi
                    );
                }
                serr = serr.max((s.phi - r.phi).abs());
                if exact[p].phi <= 0.0 {
                    continue;
                }
                errs.push(100.0 * (r.phi - exact[p].phi) / exact[p].phi);
            }
            let t1 = std::time::Instant::now();
            for [a, b] in &scene.pairs {
                let _ = polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose);
            }
            let gjk = t1.elapsed().as_secs_f64() / scene.pairs.len() as f64 * 1e6;
            let mut s = errs.clone();
            s.sort_by(f64::total_cmp);
            println!(
                "rho {rho} {:>9}: empty {empty} median {:.2} | solver: fallback {fb} maxerr {serr:.1e} {:.1} us/pair, {:.1} it gjk {gjk:.1} us",
                sm.name(),
                s[s.len() / 2],
                tt / n as f64 * 1e6,
                its as f64 / n as f64
            );
        }
    }
    Ok(())
}
