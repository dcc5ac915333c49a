//! The viewer tested as a person would see it: the page is loaded in
//! Debian's headless chromium, which takes a screenshot and dumps the DOM.
//! The tests check that the scene was drawn (bodies in their colours on
//! the canvas, many shades), that the page reported success in its status
//! marker, and that the browser logged no script error.
//!
//! Chromium is required: without it these tests fail and say how to get
//! it (`make deps`, which installs the Debian package `chromium`).

mod common;

use common::{Image, decode_png, is_moving, is_static, out_dir};
use mott_viz::{RenderOptions, example_arm_report, example_report, viewer_html};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 900;

fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("MOTT_CHROMIUM") {
        return PathBuf::from(p);
    }
    for p in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(p).exists() {
            return PathBuf::from(p);
        }
    }
    panic!(
        "chromium not found (looked for /usr/bin/chromium and $MOTT_CHROMIUM): \
         the viewer tests need a real browser; run `make deps`, which installs \
         the Debian package `chromium`"
    );
}

/// What one headless run produced.
struct Run {
    stdout: String,
    stderr: String,
}

/// Run headless chromium on a file with extra arguments, with a deadline.
fn run_chromium(page: &Path, fragment: &str, extra: &[String], profile: &Path) -> Run {
    let url = format!("file://{}{fragment}", page.display());
    let mut cmd = Command::new(chromium());
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-extensions",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=1",
        "--virtual-time-budget=4000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .arg(format!("--window-size={WIDTH},{HEIGHT}"))
    .args(extra)
    .arg(&url)
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    let mut child = cmd.spawn().unwrap_or_else(|e| {
        panic!(
            "cannot start chromium ({e}); run `make deps` to install the Debian package `chromium`"
        )
    });
    // drain the pipes on threads so that chromium never blocks on them
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).ok();
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let start = Instant::now();
    loop {
        match child.try_wait().expect("waiting for chromium") {
            Some(_) => break,
            None if start.elapsed() > Duration::from_secs(90) => {
                child.kill().ok();
                child.wait().ok();
                panic!("chromium did not finish within 90 s on {url}");
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    }
    Run {
        stdout: t_out.join().unwrap_or_default(),
        stderr: t_err.join().unwrap_or_default(),
    }
}

/// Script errors in chromium's log: uncaught exceptions and console
/// errors raised by the page.
fn script_errors(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.contains("Uncaught") || (l.contains("CONSOLE") && l.contains("mott viewer")))
        .map(str::to_string)
        .collect()
}

/// Load a page: screenshot, DOM, and the errors of both runs.
struct Loaded {
    shot: Image,
    dom: String,
    errors: Vec<String>,
}

fn load(dir: &Path, html: &str) -> Loaded {
    let page = dir.join("viewer.html");
    std::fs::write(&page, html).expect("write page");
    let shot_path = dir.join("screenshot.png");
    let a = run_chromium(
        &page,
        "",
        &[format!("--screenshot={}", shot_path.display())],
        &dir.join("profile-a"),
    );
    let bytes = std::fs::read(&shot_path)
        .unwrap_or_else(|e| panic!("chromium wrote no screenshot ({e}); its log:\n{}", a.stderr));
    let b = run_chromium(
        &page,
        "",
        &["--dump-dom".to_string()],
        &dir.join("profile-b"),
    );
    let mut errors = script_errors(&a.stderr);
    errors.extend(script_errors(&b.stderr));
    Loaded {
        shot: decode_png(&bytes),
        dom: b.stdout,
        errors,
    }
}

/// The `data-status` of `<body>` and the text of `#status`.
fn status(dom: &str) -> (String, String) {
    let attr = dom
        .split("data-status=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap_or("")
        .to_string();
    let text = dom
        .split("id=\"status\"")
        .nth(1)
        .and_then(|s| s.split('>').nth(1))
        .and_then(|s| s.split('<').next())
        .unwrap_or("")
        .to_string();
    (attr, text)
}

/// The 3D canvas is the left part of the page, under the header and above
/// the controls: count there.
fn canvas_counts(img: &Image) -> (usize, usize, usize) {
    let (x1, y0, y1) = (WIDTH - 380, 80, HEIGHT - 170);
    let moving = img.count_in(0, y0, x1, y1, is_moving);
    let statics = img.count_in(0, y0, x1, y1, is_static);
    let mut colours = std::collections::HashSet::new();
    for y in y0..y1 {
        for x in 0..x1 {
            colours.insert(img.pixels[(y * img.width + x) as usize]);
        }
    }
    (moving, statics, colours.len())
}

#[test]
fn viewer_draws_the_scene_in_chromium() {
    let dir = out_dir("browser-boxes");
    let html = viewer_html(&example_report(), &RenderOptions::default()).expect("viewer");
    let page = load(&dir, &html);
    assert!(
        page.errors.is_empty(),
        "script errors in chromium's log:\n{}",
        page.errors.join("\n")
    );
    let (attr, text) = status(&page.dom);
    assert_eq!(
        attr, "ok",
        "the page did not report success: status '{attr}', '{text}'"
    );
    assert!(text.contains("polygons drawn"), "status text: {text}");
    assert_eq!((page.shot.width, page.shot.height), (WIDTH, HEIGHT));
    let (moving, statics, colours) = canvas_counts(&page.shot);
    assert!(
        moving > 3000,
        "moving bodies barely drawn: {moving} red pixels"
    );
    assert!(
        statics > 3000,
        "static bodies barely drawn: {statics} green pixels"
    );
    assert!(
        colours > 40,
        "the canvas has only {colours} colours (no shading?)"
    );
    // the page shows the clearance of the first knot and the pair table
    assert!(
        page.dom.contains("min clearance"),
        "no clearance text in the DOM"
    );
    assert!(page.dom.contains("a-b"), "no pair table in the DOM");
}

#[test]
fn viewer_shows_smoothed_sets_and_robot_links() {
    let dir = out_dir("browser-arm-smoothed");
    let options = RenderOptions {
        smoothed: true,
        ..RenderOptions::default()
    };
    let html = viewer_html(&example_arm_report(), &options).expect("viewer");
    let page = load(&dir, &html);
    assert!(
        page.errors.is_empty(),
        "script errors:\n{}",
        page.errors.join("\n")
    );
    let (attr, text) = status(&page.dom);
    assert_eq!(attr, "ok", "status '{attr}', '{text}'");
    // smoothed sets are drawn as many triangles: far more polygons than the
    // 3 boxes' 18 faces
    let drawn: usize = text
        .split_whitespace()
        .find_map(|w| w.parse().ok())
        .unwrap_or(0);
    assert!(
        drawn > 300,
        "only {drawn} polygons drawn with the smoothed sets on ({text})"
    );
    // the smoothed sets blend the body colour with blue
    let blended = page.shot.count_in(0, 70, WIDTH - 380, HEIGHT - 170, |p| {
        let [r, g, b] = p.map(i32::from);
        b > 70 && r > 70 && g < r && (b - g) > 10
    });
    assert!(
        blended > 1000,
        "smoothed sets not visible: {blended} pixels"
    );
}

#[test]
fn a_broken_page_is_caught() {
    // the harness itself: a page whose data is wrong must be reported as an
    // error by the status marker and by the log check
    let dir = out_dir("browser-broken");
    let html = viewer_html(&example_report(), &RenderOptions::default()).expect("viewer");
    let broken = html.replacen("\"bodies\":[", "\"bodies\":7,\"was_bodies\":[", 1);
    assert_ne!(broken, html, "could not break the page");
    let page = load(&dir, &broken);
    let (attr, text) = status(&page.dom);
    assert_eq!(attr, "error", "a broken page reported '{attr}' ({text})");
    assert!(text.contains("script error"), "status text: {text}");
    assert!(!page.errors.is_empty(), "the log check missed the error");
}

/// The value of an attribute of `<body>` in a dumped DOM.
fn body_attr(dom: &str, name: &str) -> String {
    let body = dom
        .split("<body")
        .nth(1)
        .and_then(|s| s.split('>').next())
        .unwrap_or("");
    body.split(&format!("{name}=\""))
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap_or("")
        .to_string()
}

#[test]
fn the_controls_respond_like_they_should() {
    // `#selftest` drives the page with synthetic events (drag, wheel,
    // double-click, slider, arrow key, smoothed-set toggle, pair click,
    // play) and records what did not react; the virtual time budget then
    // lets the playback run to the last knot
    let dir = out_dir("browser-selftest");
    let report = example_report();
    let html = viewer_html(&report, &RenderOptions::default()).expect("viewer");
    let page = dir.join("viewer.html");
    std::fs::write(&page, &html).expect("write page");
    let run = run_chromium(
        &page,
        "#selftest",
        &["--dump-dom".to_string()],
        &dir.join("profile"),
    );
    let errors = script_errors(&run.stderr);
    assert!(errors.is_empty(), "script errors:\n{}", errors.join("\n"));
    assert_eq!(body_attr(&run.stdout, "data-selftest"), "pass");
    assert_eq!(body_attr(&run.stdout, "data-status"), "ok");
    let last = report.bodies[0].poses.len() - 1;
    assert_eq!(
        body_attr(&run.stdout, "data-knot"),
        last.to_string(),
        "playback did not reach the last knot"
    );
    assert!(
        run.stdout.contains(&format!("knot {last} / {last}")),
        "the knot label did not follow"
    );

    // the address sets the state: knot 5 with the smoothed sets
    let run = run_chromium(
        &page,
        "#knot=5&smooth=1&pair=1",
        &["--dump-dom".to_string()],
        &dir.join("profile-2"),
    );
    assert_eq!(body_attr(&run.stdout, "data-knot"), "5");
    let (attr, text) = status(&run.stdout);
    assert_eq!(attr, "ok", "{text}");
    let drawn: usize = text
        .split_whitespace()
        .find_map(|w| w.parse().ok())
        .unwrap_or(0);
    assert!(
        drawn > 300,
        "smoothed sets not drawn from the address: {text}"
    );
}
