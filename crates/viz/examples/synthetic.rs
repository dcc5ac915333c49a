//! Draw the two synthetic reports of `mott_viz` (two boxes swapping places;
//! a two-link arm) into a directory:
//! `cargo run -p mott-viz --example synthetic -- OUT_DIR`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "viz-synthetic".into());
    let out = std::path::Path::new(&out);
    for (name, report) in [
        ("boxes", mott_viz::example_report()),
        ("arm", mott_viz::example_arm_report()),
    ] {
        let dir = out.join(name);
        let written = mott_viz::write_all(&report, &dir, &mott_viz::RenderOptions::default())?;
        std::fs::write(
            dir.join("result.json"),
            serde_json::to_string_pretty(&report)?,
        )?;
        for p in written.paths() {
            println!("{}", p.display());
        }
    }
    Ok(())
}
