//! Solves the `drone` scene of `scenes/drone.json` (see `../shared/spec/scenes.md`)
//! in safe mode with the MOTT conditions, and prints a summary.
//!
//! Run: `cargo run --release --example drone [OUT_DIR]`; with `OUT_DIR` it
//! also writes `result.json`, `filmstrip.png`, `convergence.png` and
//! `viewer.html` there.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).map(std::path::PathBuf::from);
    let report = mott::run_example("drone", out.as_deref())?;
    if report.success {
        Ok(())
    } else {
        Err("not solved".into())
    }
}
