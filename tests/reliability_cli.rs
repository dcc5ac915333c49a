//! The `mott` command line on bad input and failed solves (issue 7): exit
//! status 0 for success, 1 for an error or an unsolved scene (with one
//! `mott: error: ...` line on stderr that says what and where), 2 for a
//! command line that does not parse (clap's usage message); never a
//! panic, never a silent failure.

use std::path::PathBuf;
use std::process::{Command, Output};

fn mott(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mott"))
        .args(args)
        .env_remove("MOTT_PACKAGE_PATH")
        .output()
        .expect("run mott")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit status 1 and an error line containing every needle.
fn fails_with(args: &[&str], needles: &[&str]) -> String {
    let o = mott(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("mott: error: "))
        .unwrap_or_else(|| panic!("{args:?}: no error line in {err}"));
    for n in needles {
        assert!(line.contains(n), "{args:?}: `{n}` not in `{line}`");
    }
    line.to_owned()
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mott-rel-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const WALL: &str = r#"{"format": 1, "name": "wall", "knots": 6, "rho": 3,
  "limits": {"dlin": 0.25, "dang": 0.3},
  "bodies": [
    {"name": "box", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
     "start": [-0.5, 0, 0, 0, 0, 0], "goal": [0.5, 0, 0, 0, 0, 0]},
    {"name": "wall", "kind": "static", "shape": {"box": [0.05, 5, 5]}, "pose": [0, 0, 0, 0, 0, 0]}],
  "pairs": [["box", "wall"]]}"#;

#[test]
fn usage_errors_exit_with_2() {
    for args in [
        &[][..],
        &["solve"][..],
        &["solve", "freebody", "--no-such-flag"][..],
        &["solve", "freebody", "--knots", "many"][..],
        &["solve", "freebody", "--method", "teleport"][..],
        &["frobnicate"][..],
        &["sweep", "--drone", "-3"][..],
        &["solve", "freebody", "--backend", "cplex"][..],
        &["solve", "freebody", "--hessian", "bfgs"][..],
        &["solve", "freebody", "--active-distance", "0"][..],
        &["solve", "freebody", "--active-distance=-0.1"][..],
        &["sweep", "--drone", "1", "--active-distance", "near"][..],
        &["solve", "freebody", "--sets", "both"][..],
        &["solve", "freebody", "--outer", "--sets", "inner"][..],
        &["solve", "freebody", "--start", "curve"][..],
    ] {
        let o = mott(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains("Usage:") || err.contains("error:"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let o = mott(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("sweep"), "{}", stdout(&o));
}

#[test]
fn bad_scenes_exit_with_1_and_say_where() {
    fails_with(
        &["solve", "no_such_scene"],
        &["no scene file `no_such_scene` and no bundled scene of that name (bundled: "],
    );
    let bad = temp("syntax.json", "{\n  \"format\": 1,\n  \"name\": \"x\",,\n}");
    fails_with(
        &["solve", bad.to_str().unwrap()],
        &["syntax.json:3:15: invalid JSON"],
    );
    let unknown = temp(
        "unknown.json",
        &WALL.replace("\"rho\": 3", "\"rho\": 3, \"speed\": 2"),
    );
    fails_with(
        &["solve", unknown.to_str().unwrap()],
        &["unknown.json:1:", "speed: unknown field `speed`"],
    );
    let flat = temp(
        "flat.json",
        &WALL.replace("[0.1, 0.1, 0.1]", "[0.1, 0.0, 0.1]"),
    );
    fails_with(
        &["solve", flat.to_str().unwrap()],
        &[
            "flat.json: bodies[0].shape: body `box`: invalid shape: invalid parameter: box half-extent 1 is 0",
        ],
    );
    let pair = temp(
        "pair.json",
        &WALL.replace("[\"box\", \"wall\"]", "[\"box\", \"door\"]"),
    );
    fails_with(
        &["solve", pair.to_str().unwrap()],
        &["pairs[0][1]: there is no body or group named `door` (known: "],
    );
    let hit = temp(
        "hit.json",
        &WALL.replace("[0.5, 0, 0, 0, 0, 0]", "[0.02, 0, 0, 0, 0, 0]"),
    );
    fails_with(
        &["solve", hit.to_str().unwrap()],
        &["the goal is in collision: bodies `box` and `wall` penetrate by"],
    );
    fails_with(
        &["solve", "freebody", "--knots", "2"],
        &["<bundled:freebody>: knots: 2 knots"],
    );
    fails_with(
        &["solve", "freebody", "--knots", "5"],
        &["the goal is unreachable: coordinate `a.x`"],
    );
    fails_with(
        &["solve", "freebody", "--rho", "0"],
        &["<bundled:freebody>: rho: 0"],
    );
}

#[test]
fn an_unsolved_scene_exits_with_1_after_printing_its_report() {
    let wall = temp("wall.json", WALL);
    let path = wall.to_str().unwrap();
    let o = mott(&["solve", path, "--quiet", "--elastic", "0"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("FAILED (InfeasibleConstraints)"), "{out}");
    assert!(out.contains("Infeasible_Problem_Detected"), "{out}");
    assert!(
        stderr(&o).contains("mott: error: wall was not solved"),
        "{}",
        stderr(&o)
    );
    // With --json the report is on stdout, with its status and reason.
    let o = mott(&["solve", path, "--json", "--elastic", "0"]);
    assert_eq!(o.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("a JSON report");
    assert_eq!(report["success"], false);
    assert_eq!(report["status"], "InfeasibleConstraints");
    assert!(report["failure"].as_str().unwrap().contains("violated"));
    assert!(report["min_exact_clearance"].as_f64().unwrap() < 0.0);
}

#[test]
fn other_commands_on_bad_input() {
    fails_with(
        &["solve", "freebody", "--hessian", "limited-memory"],
        &["--hessian limited-memory needs --backend ipopt"],
    );
    fails_with(
        &[
            "render",
            "/nonexistent/result.json",
            "--out",
            "/tmp/mott-rel-cli-out",
        ],
        &["reading /nonexistent/result.json: No such file or directory"],
    );
    let bad = temp("result.json", "{\"scene\": \"x\",\n \"method\": 3}");
    fails_with(
        &[
            "render",
            bad.to_str().unwrap(),
            "--out",
            "/tmp/mott-rel-cli-out",
        ],
        &["result.json: bad report JSON"],
    );
    fails_with(
        &["fk", "/nonexistent/robot.urdf"],
        &["cannot read URDF file /nonexistent/robot.urdf"],
    );
    let urdf = temp("r.urdf", "<robot name=\"x\"><link name=\"a\"></robot>");
    fails_with(
        &["fk", urdf.to_str().unwrap()],
        &["malformed URDF", "r.urdf"],
    );
    fails_with(
        &[
            "fk",
            "dual_panda",
            "--q",
            "1,2,3,4,5,6,7,8,9,10,11,12,13,14,15",
        ],
        &["15 joint values given"],
    );
    fails_with(
        &["static", "--scene", "/nonexistent/static.json"],
        &["/nonexistent/static.json"],
    );
    fails_with(
        &["sweep", "--radius", "-1"],
        &["--radius must be >= 0, got -1"],
    );
    fails_with(
        &["sweep", "--joint-spread", "NaN"],
        &["--joint-spread must be >= 0, got NaN"],
    );
    fails_with(
        &["sweep", "--shift", "-0.1"],
        &["--shift must be >= 0, got -0.1"],
    );
    fails_with(
        &["sweep", "--book-shift", "-0.1"],
        &["--book-shift must be >= 0, got -0.1"],
    );
    fails_with(
        &["sweep", "--book-yaw", "inf"],
        &["--book-yaw must be >= 0, got inf"],
    );
    fails_with(
        &["bench", "freebody", "--runs", "0"],
        &["--runs must be at least 1"],
    );
    // An empty sweep runs and says so.
    let o = mott(&[
        "sweep",
        "--freebody",
        "0",
        "--bookshelf",
        "0",
        "--drone",
        "0",
        "--dual-arm",
        "0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["summaries"], serde_json::json!([]));
}

/// The JSON report of a `mott` command that must succeed (exit 0).
fn solved_report(args: &[&str]) -> serde_json::Value {
    let o = mott(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("a JSON report")
}

#[test]
fn sequential_evaluation_gives_the_same_report() {
    // `--sequential` only changes where the evaluations run: the
    // trajectory, the iterations and the cost are bitwise the same.
    let base = ["solve", "freebody", "--json", "--method", "mott-bilevel"];
    let two = solved_report(&base);
    let one = solved_report(&[&base[..], &["--sequential"]].concat());
    for key in ["success", "iterations", "rounds", "cost", "trajectory"] {
        assert_eq!(two[key], one[key], "{key}");
    }
}

#[test]
fn no_retry_is_accepted_and_a_first_attempt_success_has_no_retry() {
    // The default `mott` solve of freebody succeeds on its first attempt:
    // `first_attempt_failure` is null with and without `--no-retry`, and
    // the reports agree.
    let retry = solved_report(&["solve", "freebody", "--json"]);
    let no_retry = solved_report(&["solve", "freebody", "--json", "--no-retry"]);
    assert!(retry["first_attempt_failure"].is_null());
    assert!(no_retry["first_attempt_failure"].is_null());
    for key in ["success", "iterations", "rounds", "cost", "trajectory"] {
        assert_eq!(retry[key], no_retry[key], "{key}");
    }
}

#[test]
fn the_report_names_the_active_distance_used() {
    // `auto` (the default) is 0.1 m in safe mode and every pair without
    // it; `all` is every pair (`null`); a distance is reported as given,
    // and 0.1 m is the same solve as `auto`.
    let auto = solved_report(&["solve", "freebody", "--json"]);
    let all = solved_report(&["solve", "freebody", "--json", "--active-distance", "all"]);
    let unsafe_auto = solved_report(&["solve", "freebody", "--json", "--unsafe"]);
    assert_eq!(auto["active_distance"], serde_json::json!(0.1));
    assert!(all["active_distance"].is_null());
    assert!(unsafe_auto["active_distance"].is_null());
    let within = solved_report(&["solve", "freebody", "--json", "--active-distance", "0.1"]);
    assert_eq!(within["active_distance"], serde_json::json!(0.1));
    for key in ["iterations", "rounds", "cost", "trajectory"] {
        assert_eq!(auto[key], within[key], "{key}");
    }
    // Every pair at every knot has an offset; the active set leaves some
    // of freebody's far knots without one.
    let offsets = |r: &serde_json::Value| {
        r["pairs"][0]["phi"]
            .as_array()
            .map_or(0, |v| v.iter().filter(|x| !x.is_null()).count())
    };
    assert_eq!(offsets(&all), 18);
    assert!(offsets(&auto) < 18, "{}", offsets(&auto));
    let other = solved_report(&["solve", "freebody", "--json", "--active-distance", "0.3"]);
    assert_eq!(other["active_distance"], serde_json::json!(0.3));
}

#[test]
fn the_report_names_the_sets_used() {
    // freebody's ends are clear under the outer sets: `auto` (the default)
    // and `outer` solve the same program; `inner` another one.
    let auto = solved_report(&["solve", "freebody", "--json"]);
    let outer = solved_report(&["solve", "freebody", "--json", "--outer"]);
    let inner = solved_report(&["solve", "freebody", "--json", "--sets", "inner"]);
    assert_eq!(auto["outer_sets"], serde_json::json!(true));
    assert_eq!(outer["outer_sets"], serde_json::json!(true));
    assert_eq!(inner["outer_sets"], serde_json::json!(false));
    assert_eq!(auto["trajectory"], outer["trajectory"]);
    assert_ne!(auto["trajectory"], inner["trajectory"]);
}

#[test]
fn the_report_names_the_start_used() {
    // freebody has no narrow endpoint: `auto` (the default) starts from
    // the straight line; `fastest` from its fastest timing, another path
    // to the same certified kind of answer.
    let auto = solved_report(&["solve", "freebody", "--json"]);
    let line = solved_report(&["solve", "freebody", "--json", "--start", "line"]);
    let fastest = solved_report(&["solve", "freebody", "--json", "--start", "fastest"]);
    assert_eq!(auto["start"], serde_json::json!("line"));
    assert_eq!(line["start"], serde_json::json!("line"));
    assert_eq!(fastest["start"], serde_json::json!("fastest"));
    assert_eq!(auto["trajectory"], line["trajectory"]);
    assert_ne!(auto["iterations"], fastest["iterations"]);
}

#[test]
fn the_bench_warms_up_untimed_and_says_how_often() {
    // `--warmup-ms 0`: no warm-up; a positive time: at least one untimed
    // solve of the first scene and method, the same count in every
    // element, and the timed runs as asked.
    let args = [
        "bench",
        "freebody",
        "--methods",
        "mott",
        "--runs",
        "1",
        "--json",
    ];
    let none = solved_report(&[&args[..], &["--warmup-ms", "0"]].concat());
    assert_eq!(none[0]["warmup_solves"], serde_json::json!(0));
    let warm = solved_report(&[&args[..], &["--warmup-ms", "1"]].concat());
    assert_eq!(warm[0]["warmup_solves"], serde_json::json!(1));
    assert_eq!(warm[0]["times_ms"].as_array().map(Vec::len), Some(1));
    for key in ["success", "iterations", "cost"] {
        assert_eq!(none[0][key], warm[0][key], "{key}");
    }
}

#[test]
fn print_level_shows_the_solvers_log() {
    // One header and one line per iteration of every solve on stdout,
    // before the summary; the iteration count is the report's.
    let json = solved_report(&["solve", "freebody", "--json"]);
    let iterations = json["iterations"].as_u64().unwrap() as usize;
    let rounds = json["rounds"].as_u64().unwrap() as usize;
    let o = mott(&["solve", "freebody", "--print-level", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let headers = out.lines().filter(|l| l.starts_with("iter ")).count();
    assert_eq!(headers, rounds, "{out}");
    // Iteration 0 of every solve and each iteration after it.
    let lines = out
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<usize>().is_ok())
        })
        .count();
    assert_eq!(lines, iterations + rounds, "{out}");
    assert!(out.contains("solved"), "{out}");
    // Not with `--json` (both on stdout), and a level the backend does not
    // have is an error that names the option.
    let o = mott(&["solve", "freebody", "--print-level", "1", "--json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    fails_with(
        &["solve", "freebody", "--print-level", "7"],
        &["print_level", "0..=3"],
    );
}

#[test]
fn a_closed_stdout_ends_the_solvers_log_quietly() {
    // `mott solve ... --print-level 1 | head -1`: the solver's log lines
    // after the pipe closes are dropped; no panic, the solve ends as usual.
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mott"))
        .args(["solve", "bookshelf", "--print-level", "3"])
        .env_remove("MOTT_PACKAGE_PATH")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run mott");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("iter "), "{first}");
    // The reader is dropped here: stdout is closed.
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.code(), Some(0), "{err}");
}
