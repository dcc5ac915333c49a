//! scratch
use mott_geometry::*;
fn main() -> Result<()> {
    let scene = scene::StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))?;
    let rho = 9;
    let mut v = Vec::new();
    for (p, [a, b]) in scene.pairs.iter().enumerate() {
        let si = SmoothPolytope::new(&a.polytope, rho, Smoothing::Paper)?;
        let sj = SmoothPolytope::new(&b.polytope, rho, Smoothing::Paper)?;
        let t = std::time::Instant::now();
        let s = MottSolver::default().query(&si, &a.pose, &sj, &b.pose)?;
        v.push((t.elapsed().as_secs_f64() * 1e6, p, s.iterations, s.phi));
    }
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for x in v.iter().take(6) {
        println!("{x:?}");
    }
    Ok(())
}
