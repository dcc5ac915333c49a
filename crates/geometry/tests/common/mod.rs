//! Shared helpers of the integration tests.
#![allow(dead_code)]

use mott_geometry::scene::StaticScene;
use nalgebra::{Matrix3, Vector3};

/// The shipped static scene.
pub fn scene() -> StaticScene {
    StaticScene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/static.json"
    ))
    .expect("static scene loads")
}

/// Central finite-difference gradient of `f`.
pub fn fd_gradient(f: impl Fn(&Vector3<f64>) -> f64, x: &Vector3<f64>, h: f64) -> Vector3<f64> {
    let mut g = Vector3::zeros();
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = h;
        g[k] = (f(&(x + e)) - f(&(x - e))) / (2.0 * h);
    }
    g
}

/// Central finite-difference Jacobian of a vector function (columns).
pub fn fd_jacobian_3(
    f: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    x: &Vector3<f64>,
    h: f64,
) -> Matrix3<f64> {
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = h;
        j.set_column(k, &((f(&(x + e)) - f(&(x - e))) / (2.0 * h)));
    }
    j
}
