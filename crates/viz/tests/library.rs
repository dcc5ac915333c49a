//! The library's pieces: report checks and errors, the viewer page's
//! content, smoothed-set meshes, the camera, snapshots and progress.

mod common;

use mott_geometry::{Polytope, SmoothConvex, SmoothPolytope, Smoothing};
use mott_trajopt::report::BodyKindJson;
use mott_viz::camera::Camera;
use mott_viz::filmstrip::snapshot_knots;
use mott_viz::mesh::{icosphere, smoothed_mesh};
use mott_viz::progress::{BatchProgress, Progress, iteration_line};
use mott_viz::scene::Scene;
use mott_viz::{
    RenderOptions, VizError, example_arm_report, example_report, filmstrip_png, parse_report,
    read_report, viewer_html, write_all,
};
use nalgebra::{Point3, Vector3};
use std::time::Duration;

// ---------- bad input is an error, never a panic ----------

#[test]
fn bad_json_names_the_line() {
    let text = "{\n  \"scene\": \"x\",\n  \"method\": 3\n}";
    match parse_report(text, "result.json") {
        Err(VizError::Json {
            line, source_name, ..
        }) => {
            assert_eq!(line, 3);
            assert_eq!(source_name, "result.json");
        }
        other => panic!("expected a JSON error, got {other:?}"),
    }
    let err = parse_report("not json", "r.json").unwrap_err();
    assert!(err.to_string().contains("line 1"), "{err}");
}

#[test]
fn missing_file_and_unwritable_directory_are_io_errors() {
    let err = read_report(std::path::Path::new("/nonexistent/result.json")).unwrap_err();
    assert!(
        matches!(
            err,
            VizError::Io {
                action: "reading",
                ..
            }
        ),
        "{err}"
    );
    let dir = common::out_dir("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let err = write_all(
        &example_report(),
        &file.join("sub"),
        &RenderOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, VizError::Io { .. }), "{err}");
}

#[test]
fn inconsistent_reports_are_rejected_with_the_reason() {
    type Breaker = Box<dyn Fn(&mut mott_trajopt::SolveReport)>;
    let cases: Vec<(&str, Breaker)> = vec![
        ("no bodies", Box::new(|r| r.bodies.clear())),
        ("vertex 9 of 8", Box::new(|r| r.bodies[0].faces[0][0] = 9)),
        ("at least 3", Box::new(|r| r.bodies[0].faces[1].truncate(2))),
        (
            "not finite",
            Box::new(|r| r.bodies[1].vertices[2][1] = f64::NAN),
        ),
        ("expected 12", Box::new(|r| r.bodies[0].poses.truncate(5))),
        ("names body 7", Box::new(|r| r.pairs[0].body_b = 7)),
        (
            "pose at knot 3 is not finite",
            Box::new(|r| r.bodies[0].poses[3].translation[0] = f64::INFINITY),
        ),
        ("no faces", Box::new(|r| r.bodies[2].faces.clear())),
        ("at least 4", Box::new(|r| r.bodies[2].vertices.truncate(3))),
    ];
    for (expect, break_it) in cases {
        let mut r = example_report();
        break_it(&mut r);
        let options = RenderOptions::default();
        for result in [
            filmstrip_png(&r, &options).map(|_| ()),
            viewer_html(&r, &options).map(|_| ()),
        ] {
            match result {
                Err(VizError::InvalidReport(m)) => {
                    assert!(m.contains(expect), "'{m}' should say '{expect}'")
                }
                other => panic!("{expect}: expected InvalidReport, got {other:?}"),
            }
        }
    }
}

#[test]
fn a_smoothing_that_cannot_be_built_fails_the_filmstrip_but_not_the_viewer() {
    let mut r = example_report();
    r.rho = 0;
    let smoothed = RenderOptions {
        smoothed: true,
        ..RenderOptions::default()
    };
    let err = filmstrip_png(&r, &smoothed).unwrap_err();
    assert!(matches!(err, VizError::Smoothing { .. }), "{err}");
    // the exact filmstrip does not need the smoothing
    filmstrip_png(&r, &RenderOptions::default()).unwrap();
    let html = viewer_html(&r, &smoothed).unwrap();
    assert!(
        html.contains("\"smoothed_error\":\""),
        "the page explains the missing meshes"
    );
    r.rho = 3;
    r.smoothing = "cubic".into();
    let err = filmstrip_png(&r, &smoothed).unwrap_err();
    assert!(
        err.to_string().contains("unknown smoothing 'cubic'"),
        "{err}"
    );
    assert!(
        viewer_html(&r, &smoothed)
            .unwrap()
            .contains("unknown smoothing")
    );
}

// ---------- the viewer page ----------

/// The JSON embedded in a page.
fn embedded(html: &str) -> serde_json::Value {
    let start = html.find("id=\"mott-data\">").expect("data element") + "id=\"mott-data\">".len();
    let end = start + html[start..].find("</script>").expect("end of data");
    serde_json::from_str(&html[start..end]).expect("embedded JSON")
}

#[test]
fn the_page_is_self_contained_and_embeds_the_report() {
    let report = example_report();
    let html = viewer_html(&report, &RenderOptions::default()).unwrap();
    let lower = html.to_lowercase();
    for needle in [
        "http://",
        "https://",
        "src=",
        "<link",
        "@import",
        "url(",
        "fetch(",
        "xmlhttprequest",
    ] {
        assert!(
            !lower.contains(needle),
            "the page refers to something outside: {needle}"
        );
    }
    assert_eq!(
        lower.matches("<script").count(),
        2,
        "one data element, one inline script"
    );
    let data = embedded(&html);
    let back: mott_trajopt::SolveReport = serde_json::from_value(data["report"].clone()).unwrap();
    assert_eq!(back, report, "the embedded report is the report");
    assert_eq!(data["knots"], 12);
    // one smoothed mesh per body, level 3: 642 vertices, 1280 triangles
    let meshes = data["smoothed"].as_array().unwrap();
    assert_eq!(meshes.len(), report.bodies.len());
    for m in meshes {
        assert_eq!(m["vertices"].as_array().unwrap().len(), 642);
        assert_eq!(m["triangles"].as_array().unwrap().len(), 1280);
    }
    let min = data["min_clearance"].as_array().unwrap();
    assert_eq!(min.len(), 12);
    let expect = report
        .pairs
        .iter()
        .map(|p| p.clearance[0])
        .fold(f64::INFINITY, f64::min);
    assert!((min[0].as_f64().unwrap() - expect).abs() < 1e-12);
    assert_eq!(data["show_smoothed"], false);
}

#[test]
fn names_cannot_break_out_of_the_page() {
    let mut report = example_report();
    report.scene = "</script><script>alert(1)</script> & <b>".into();
    report.bodies[0].name = "<!-- a".into();
    let html = viewer_html(&report, &RenderOptions::default()).unwrap();
    assert_eq!(
        html.matches("</script>").count(),
        2,
        "only the page's own script ends"
    );
    assert!(!html.contains("<b>"));
    let data = embedded(&html);
    assert_eq!(data["report"]["scene"], report.scene.as_str());
    assert_eq!(data["report"]["bodies"][0]["name"], "<!-- a");
}

#[test]
fn non_finite_numbers_become_null_in_the_page() {
    let mut report = example_report();
    report.pairs[0].clearance[2] = f64::NAN;
    report.min_exact_clearance = f64::NEG_INFINITY;
    let html = viewer_html(&report, &RenderOptions::default()).unwrap();
    let data = embedded(&html);
    assert!(data["report"]["pairs"][0]["clearance"][2].is_null());
}

// ---------- smoothed-set meshes ----------

#[test]
fn icosphere_counts_and_orientation() {
    for level in 0..4u32 {
        let m = icosphere(level);
        assert_eq!(m.vertices.len(), 10 * 4usize.pow(level) + 2);
        assert_eq!(m.triangles.len(), 20 * 4usize.pow(level));
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| Vector3::from(m.vertices[i]));
            assert!(
                (b - a).cross(&(c - a)).dot(&a) > 0.0,
                "triangle {t:?} faces inwards"
            );
        }
        for v in &m.vertices {
            assert!((Vector3::from(*v).norm() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn smoothed_mesh_lies_on_the_smoothed_surface_inside_the_polytope() {
    let report = example_report();
    let scene = Scene::from_report(&report).unwrap();
    for smoothing in [Smoothing::Paper, Smoothing::OneSided] {
        for body in &scene.bodies {
            let mesh = smoothed_mesh(body, 3, smoothing, 2).unwrap();
            let pts: Vec<Point3<f64>> = body.vertices.iter().map(|v| Point3::from(*v)).collect();
            let poly = Polytope::from_vertices(&pts).unwrap();
            let smooth = SmoothPolytope::new(&poly, 3, smoothing).unwrap();
            for v in &mesh.vertices {
                let p = Vector3::from(*v);
                assert!(
                    smooth.value(&p).abs() < 1e-6,
                    "g = {} at {p:?}",
                    smooth.value(&p)
                );
                assert!(
                    poly.contains(&Point3::from(p), 1e-9),
                    "{p:?} outside the polytope"
                );
            }
        }
    }
    // the paper's smoothing moves a unit cube's face centre to 2^(-1/(2 rho)):
    // the mesh reaches at most that far along the axes
    let mut r = example_report();
    let s = 1.0;
    r.bodies[0].vertices = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -s } else { s },
                if i & 2 == 0 { -s } else { s },
                if i & 4 == 0 { -s } else { s },
            ]
        })
        .collect();
    let scene = Scene::from_report(&r).unwrap();
    let mesh = smoothed_mesh(&scene.bodies[0], 3, Smoothing::Paper, 3).unwrap();
    let reach = mesh
        .vertices
        .iter()
        .map(|v| v[0])
        .fold(f64::NEG_INFINITY, f64::max);
    let face = 2f64.powf(-1.0 / 6.0);
    assert!(
        reach <= face + 1e-9 && reach > face - 0.02,
        "reach {reach}, face {face}"
    );
}

// ---------- camera, snapshots, scene ----------

#[test]
fn camera_axes_are_orthonormal_and_right_handed() {
    for (az, el) in [(0.3, 0.2), (-2.0, 0.9), (1.0, -0.4)] {
        let c = Camera {
            azimuth: az,
            elevation: el,
        };
        let (r, u, t) = (c.right(), c.up(), c.toward());
        for v in [r, u, t] {
            assert!((v.norm() - 1.0).abs() < 1e-12);
        }
        assert!(r.dot(&u).abs() < 1e-12 && r.dot(&t).abs() < 1e-12 && u.dot(&t).abs() < 1e-12);
        assert!((r.cross(&u) - t).norm() < 1e-12);
        assert!(u.z > 0.0 || el.cos() < 1e-9);
    }
}

#[test]
fn the_automatic_view_is_oblique() {
    for report in [example_report(), example_arm_report()] {
        let scene = Scene::from_report(&report).unwrap();
        let cam = Camera::auto(&scene);
        let deg = cam.azimuth.to_degrees().rem_euclid(90.0);
        assert!(
            (20.0..=70.0).contains(&deg),
            "azimuth {} too close to an axis",
            cam.azimuth.to_degrees()
        );
        assert!(cam.elevation > 0.2 && cam.elevation < 0.8);
    }
}

#[test]
fn snapshots_include_the_ends_without_repeats() {
    assert_eq!(snapshot_knots(20, 6), vec![0, 4, 8, 11, 15, 19]);
    assert_eq!(snapshot_knots(3, 6), vec![0, 1, 2]);
    assert_eq!(snapshot_knots(1, 4), vec![0]);
    assert_eq!(snapshot_knots(10, 1), vec![9]);
    assert!(snapshot_knots(0, 4).is_empty());
}

#[test]
fn scene_bounds_and_minimum_clearance() {
    let report = example_report();
    let scene = Scene::from_report(&report).unwrap();
    assert_eq!(scene.knots, 12);
    assert!(!scene.has_robot());
    assert!(
        Scene::from_report(&example_arm_report())
            .unwrap()
            .has_robot()
    );
    let b = scene.bounds();
    // box a starts at x = -0.8 with half-length 0.2
    assert!((b.lo.x - (-1.0)).abs() < 1e-9, "{:?}", b.lo);
    let min = scene.min_clearance_per_knot();
    assert_eq!(min.len(), 12);
    for (k, m) in min.iter().enumerate() {
        let expect = report
            .pairs
            .iter()
            .map(|p| p.clearance[k])
            .fold(f64::INFINITY, f64::min);
        assert_eq!(*m, expect);
    }
    assert_eq!(scene.bodies[2].kind, BodyKindJson::Static);
    assert!(!scene.bodies[2].is_moving());
}

#[test]
fn faces_are_reordered_counter_clockwise() {
    // a report whose faces list their vertices in a scrambled order
    let mut report = example_report();
    for f in &mut report.bodies[0].faces {
        f.reverse();
        f.swap(0, 1);
    }
    let scene = Scene::from_report(&report).unwrap();
    let body = &scene.bodies[0];
    let c = body.centroid();
    for f in &body.faces {
        let p: Vec<Vector3<f64>> = f.iter().map(|&i| body.vertices[i]).collect();
        // every consecutive triple turns the same way, outward
        for i in 0..p.len() {
            let (a, b, d) = (p[i], p[(i + 1) % p.len()], p[(i + 2) % p.len()]);
            let n = (b - a).cross(&(d - b));
            assert!(
                n.dot(&(a - c)) > 0.0,
                "face {f:?} not counter-clockwise from outside"
            );
        }
    }
}

// ---------- progress ----------

#[test]
fn quiet_reporters_draw_nothing_and_do_not_fail() {
    let p = Progress::new(true);
    assert!(p.is_hidden());
    p.set_label("scene");
    for i in 0..100 {
        p.on_iteration(
            i / 50,
            i,
            1.0 / (i + 1) as f64,
            1e-3,
            Duration::from_millis(i as u64),
        );
    }
    p.println("a line");
    p.finish();
    let b = BatchProgress::new(3, "bench", true);
    assert!(b.is_hidden());
    b.set_message("one");
    b.inc("one");
    b.inc("two");
    assert_eq!(b.position(), 2);
    b.finish();
}

#[test]
fn not_a_terminal_means_quiet() {
    // the test harness captures stderr: no terminal
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        assert!(Progress::new(false).is_hidden());
        assert!(BatchProgress::new(1, "x", false).is_hidden());
    }
}

#[test]
fn the_live_line_reads_well() {
    let line = iteration_line(1, 42, 1.2345, 3.1e-6, Duration::from_millis(1240));
    assert_eq!(
        line,
        "round 1  iter   42  obj 1.2345e0  inf_pr 3.1e-6  1.24 s"
    );
}

#[derive(Debug, Clone, Default)]
struct Capture(std::sync::Arc<std::sync::Mutex<String>>);

impl indicatif::TermLike for Capture {
    fn width(&self) -> u16 {
        120
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.0.lock().unwrap().push_str(&format!("{s}\n"));
        Ok(())
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        self.0.lock().unwrap().push_str(s);
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn on_a_terminal_the_line_and_the_bar_are_drawn() {
    let term = Capture::default();
    let p = Progress::with_target(indicatif::ProgressDrawTarget::term_like(Box::new(
        term.clone(),
    )));
    assert!(!p.is_hidden());
    p.set_label("bookshelf");
    p.on_iteration(0, 7, 2.5, 1e-3, Duration::from_millis(300));
    std::thread::sleep(Duration::from_millis(250));
    p.finish();
    let out = term.0.lock().unwrap().clone();
    assert!(
        out.contains("bookshelf  round 0  iter    7  obj 2.5000e0  inf_pr 1.0e-3"),
        "drew: {out:?}"
    );

    let term = Capture::default();
    let b = BatchProgress::with_target(
        4,
        "bench",
        indicatif::ProgressDrawTarget::term_like(Box::new(term.clone())),
    );
    b.inc("freebody");
    std::thread::sleep(Duration::from_millis(150));
    b.inc("drone");
    b.println("row");
    b.finish();
    let out = term.0.lock().unwrap().clone();
    assert!(out.contains("bench") && out.contains("/4"), "drew: {out:?}");
    assert!(out.contains("row"), "println went missing: {out:?}");
}

#[test]
fn a_saved_report_with_non_finite_numbers_reads_back() {
    // serde_json writes NaN as null; reading must give NaN again
    let mut report = example_report();
    report.pairs[0].phi[0] = f64::NAN;
    report.convergence[1].dual_infeasibility = f64::NAN;
    report.bodies[0].inset = f64::NAN;
    report.cost = f64::INFINITY;
    let text = serde_json::to_string_pretty(&report).unwrap();
    assert!(text.contains("null"));
    let back = parse_report(&text, "result.json").expect("lenient read");
    assert!(back.pairs[0].phi[0].is_nan());
    assert!(back.convergence[1].dual_infeasibility.is_nan());
    assert!(back.bodies[0].inset.is_nan());
    assert!(back.cost.is_nan());
    assert_eq!(back.pairs[0].phi[1], report.pairs[0].phi[1]);
    assert_eq!(back.failure, None, "a null that is not a number stays null");
    // a real type error is still reported, with its line
    let bad = text.replacen("\"rho\": 3", "\"rho\": \"three\"", 1);
    match parse_report(&bad, "result.json") {
        Err(VizError::Json { line, .. }) => assert!(line > 1),
        other => panic!("expected a JSON error, got {other:?}"),
    }
}
