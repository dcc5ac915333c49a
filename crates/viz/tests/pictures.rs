//! The PNG files decode, have the documented sizes and show the bodies in
//! their colours; the convergence plot shows one series per round.

mod common;

use common::{decode_png, is_ink, is_moving, is_static, out_dir};
use mott_viz::convergence::round_color;
use mott_viz::{
    Layout, RenderOptions, convergence_png, example_arm_report, example_report, filmstrip_png,
    write_all,
};

#[test]
fn overlay_filmstrip_shows_static_and_moving_bodies() {
    let img = decode_png(&filmstrip_png(&example_report(), &RenderOptions::default()).unwrap());
    assert_eq!((img.width, img.height), (1400, 1000));
    let moving = img.count(is_moving);
    let statics = img.count(is_static);
    assert!(moving > 20_000, "moving bodies: {moving} pixels");
    assert!(statics > 10_000, "static bodies: {statics} pixels");
    // flat shading: several shades of each body colour
    assert!(img.distinct() > 50, "{} colours", img.distinct());
    // text was drawn (title, tick labels): dark pixels in the header band
    let header_ink = img.count_in(0, 0, 700, 60, |p| p.iter().all(|&c| c < 80));
    assert!(header_ink > 300, "no title text: {header_ink} dark pixels");
}

#[test]
fn robot_scenes_get_side_by_side_panels() {
    let report = example_arm_report();
    let img = decode_png(&filmstrip_png(&report, &RenderOptions::default()).unwrap());
    assert_eq!(
        (img.width, img.height),
        (2000, 640),
        "4 panels of 500 x 640"
    );
    // every panel shows the bodies
    for p in 0..4 {
        let (x0, x1) = (p * 500, (p + 1) * 500);
        let moving = img.count_in(x0, 80, x1, 640, is_moving);
        let statics = img.count_in(x0, 80, x1, 640, is_static);
        assert!(moving > 1500, "panel {p}: {moving} moving pixels");
        assert!(statics > 1500, "panel {p}: {statics} static pixels");
    }
    // the layout and the number of snapshots can be forced
    let options = RenderOptions {
        layout: Some(Layout::Panels),
        snapshots: Some(3),
        ..RenderOptions::default()
    };
    let img = decode_png(&filmstrip_png(&example_report(), &options).unwrap());
    assert_eq!((img.width, img.height), (1500, 640));
}

#[test]
fn smoothed_filmstrip_draws_the_smoothed_sets() {
    let options = RenderOptions {
        smoothed: true,
        mesh_subdivisions: 2,
        ..RenderOptions::default()
    };
    let exact = decode_png(&filmstrip_png(&example_report(), &RenderOptions::default()).unwrap());
    let smooth = decode_png(&filmstrip_png(&example_report(), &options).unwrap());
    let (m, s) = (smooth.count(is_moving), smooth.count(is_static));
    assert!(m > 10_000 && s > 5_000, "smoothed bodies: {m} / {s} pixels");
    // the smoothed sets are inside the polytopes: less coloured area
    assert!(
        s < exact.count(is_static),
        "smoothed static area {s} not smaller"
    );
}

#[test]
fn convergence_plot_has_one_series_per_round() {
    let report = example_report();
    assert_eq!(report.rounds, 2);
    let img = decode_png(&convergence_png(&report, &RenderOptions::default()).unwrap());
    assert_eq!((img.width, img.height), (1400, 560));
    for round in 0..2 {
        let c = round_color(round);
        let near = |p: [u8; 3]| {
            (p[0] as i32 - c.0 as i32).abs() < 30
                && (p[1] as i32 - c.1 as i32).abs() < 30
                && (p[2] as i32 - c.2 as i32).abs() < 30
        };
        // in both panels (objective left, infeasibility right)
        let left = img.count_in(0, 60, 700, 560, near);
        let right = img.count_in(700, 60, 1400, 560, near);
        assert!(
            left > 150 && right > 150,
            "round {round}: {left} / {right} pixels"
        );
    }
}

#[test]
fn convergence_plot_without_iterations_or_with_odd_values() {
    let mut report = example_report();
    report.convergence.clear();
    let img = decode_png(&convergence_png(&report, &RenderOptions::default()).unwrap());
    assert!(img.count(is_ink) > 500, "the empty plot says so in text");
    // non-positive objective (linear axis), zero and non-finite infeasibility
    let mut report = example_report();
    for (i, it) in report.convergence.iter_mut().enumerate() {
        it.objective -= 3.0;
        if i % 3 == 0 {
            it.primal_infeasibility = 0.0;
        }
        if i == 4 {
            it.primal_infeasibility = f64::NAN;
            it.objective = f64::INFINITY;
        }
    }
    let img = decode_png(&convergence_png(&report, &RenderOptions::default()).unwrap());
    assert_eq!((img.width, img.height), (1400, 560));
}

#[test]
fn write_all_writes_the_three_files() {
    let dir = out_dir("write-all").join("nested/out");
    let written = write_all(&example_report(), &dir, &RenderOptions::default()).unwrap();
    assert_eq!(written.filmstrip, dir.join("filmstrip.png"));
    assert_eq!(written.convergence, dir.join("convergence.png"));
    assert_eq!(written.viewer, dir.join("viewer.html"));
    for p in written.paths() {
        let len = std::fs::metadata(p).unwrap().len();
        assert!(len > 10_000, "{} is {len} bytes", p.display());
    }
    let png = std::fs::read(&written.filmstrip).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn single_knot_and_static_only_reports_draw() {
    // one knot, poses given once
    let mut report = example_report();
    for b in &mut report.bodies {
        b.poses.truncate(1);
    }
    for p in &mut report.pairs {
        p.clearance.truncate(1);
        p.phi.truncate(1);
        p.segment_min.clear();
    }
    let img = decode_png(&filmstrip_png(&report, &RenderOptions::default()).unwrap());
    assert!(img.count(is_moving) > 1000);
    mott_viz::viewer_html(&report, &RenderOptions::default()).unwrap();
    // no pairs at all
    report.pairs.clear();
    filmstrip_png(&report, &RenderOptions::default()).unwrap();
    mott_viz::viewer_html(&report, &RenderOptions::default()).unwrap();
}
