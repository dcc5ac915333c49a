//! Scratch: approximation error of the smoothings on the static scene.
use mott_geometry::*;
fn main() -> Result<()> {
    let scene = scene::StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))?;
    let factor: Vec<String> = std::env::args().skip(1).collect();
    let rhos: Vec<u32> = factor.iter().map(|s| s.parse().unwrap()).collect();
    let exact: Vec<SignedDistance> = scene
        .pairs
        .iter()
        .map(|[a, b]| polytope_distance(&a.polytope, &a.pose, &b.polytope, &b.pose).unwrap())
        .collect();
    println!(
        "non-penetrating: {}",
        exact.iter().filter(|e| e.phi > 0.0).count()
    );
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
    for &rho in &rhos {
        for sm in [Smoothing::Paper, Smoothing::OneSided] {
            let t0 = std::time::Instant::now();
            let mut errs = Vec::new();
            let mut empty = 0;
            let mut gap = 0.0f64;
            for (p, [a, b]) in scene.pairs.iter().enumerate() {
                let (Ok(si), Ok(sj)) = (
                    SmoothPolytope::with_ybar(&a.polytope, ybars[p][0].clone(), rho, sm),
                    SmoothPolytope::with_ybar(&b.polytope, ybars[p][1].clone(), rho, sm),
                ) else {
                    empty += 1;
                    continue;
                };
                if exact[p].phi <= 0.0 {
                    continue;
                }
                let r = reference::smooth_distance(&si, &a.pose, &sj, &b.pose, &[exact[p].normal])?;
                gap = gap.max((r.point_j - r.point_i).norm() - r.phi);
                errs.push(100.0 * (r.phi - exact[p].phi) / exact[p].phi);
            }
            let mut s = errs.clone();
            s.sort_by(f64::total_cmp);
            let mean = errs.iter().sum::<f64>() / errs.len() as f64;
            println!(
                "rho {rho} {:>9}: empty {empty} n {} median {:.2} mean {:.2} min {:.3} gap {:.1e} ({:.1}s)",
                sm.name(),
                errs.len(),
                s[s.len() / 2],
                mean,
                s[0],
                gap,
                t0.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
