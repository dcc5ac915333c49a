//! Reliability of trajectory solves (issue 7): faults come back as a
//! report with the status, the last iterate and its exact verification,
//! never as a panic; bad options are errors that name the option; and
//! eight threads solving different scenes at once, on the interior-point
//! and the Ipopt backend, get exactly the serial results.

use mott::trajopt::scene::{Scene, SceneLoader};
use mott::trajopt::{ActiveSet, Backend, SolveOptions, SolveOutcome, TrajoptError, solve};

fn loader() -> SceneLoader {
    let mut l = SceneLoader::new();
    for (n, t) in mott::bundled::MODELS {
        l = l.bundled_model(*n, *t);
    }
    l
}

fn bundled(name: &str) -> Scene {
    loader()
        .load_str(
            mott::bundled::scene(name).unwrap(),
            &format!("<bundled:{name}>"),
            None,
        )
        .unwrap()
}

/// A coarse copy of a bundled scene with `knots` knots, its step limits
/// widened just enough that the goal stays reachable.
fn coarse(name: &str, knots: usize) -> Scene {
    let mut s = bundled(name);
    let needed = s.steps_needed().into_iter().fold(0.0, f64::max);
    let widen = needed / (knots - 1) as f64 * 1.05;
    if widen > 1.0 {
        for l in &mut s.step_limits {
            *l *= widen;
        }
    }
    s.with_knots(knots).unwrap()
}

/// A box that must cross a wall 10 m wide: no trajectory is free.
fn wall() -> Scene {
    let text = r#"{"format": 1, "name": "wall", "knots": 6, "rho": 3,
      "limits": {"dlin": 0.25, "dang": 0.3},
      "bodies": [
        {"name": "box", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
         "start": [-0.5, 0, 0, 0, 0, 0], "goal": [0.5, 0, 0, 0, 0, 0]},
        {"name": "wall", "kind": "static", "shape": {"box": [0.05, 5, 5]}, "pose": [0, 0, 0, 0, 0, 0]}],
      "pairs": [["box", "wall"]]}"#;
    loader().load_str(text, "<wall>", None).unwrap()
}

fn run(scene: &Scene, options: &SolveOptions) -> Result<SolveOutcome, TrajoptError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        solve(scene, options, &mut |_| {})
    }))
    .unwrap_or_else(|_| panic!("the solve of {} panicked", scene.name))
}

/// What every outcome must carry, success or not.
fn check_outcome(label: &str, scene: &Scene, o: &SolveOutcome) {
    let r = &o.report;
    assert!(!r.status.is_empty(), "{label}");
    assert_eq!(r.status, o.result.solution_result().to_string(), "{label}");
    assert_eq!(r.trajectory.len(), scene.knots, "{label}");
    for q in &r.trajectory {
        assert_eq!(q.len(), scene.num_variables(), "{label}");
        assert!(q.iter().all(|v| v.is_finite()), "{label}: {q:?}");
    }
    assert_eq!(r.trajectory[0], scene.start, "{label}: the start is fixed");
    assert_eq!(
        r.trajectory[scene.knots - 1],
        scene.goal,
        "{label}: the goal is fixed"
    );
    // The verification is of the returned trajectory.
    let v = &o.verification;
    assert_eq!(v.clearance.len(), scene.pairs.len(), "{label}");
    for (p, c) in v.clearance.iter().enumerate() {
        assert_eq!(c.len(), scene.knots, "{label}");
        for (t, q) in r.trajectory.iter().enumerate() {
            let exact = scene.exact_clearances(q).unwrap()[p];
            assert!((exact - c[t]).abs() < 1e-9, "{label}: pair {p} knot {t}");
        }
    }
    assert_eq!(
        v.segment_min.iter().map(Vec::len).sum::<usize>(),
        scene.pairs.len() * (scene.knots - 1)
    );
    assert_eq!(
        r.min_exact_clearance.to_bits(),
        v.min_overall().to_bits(),
        "{label}"
    );
    assert_eq!(r.pairs.len(), scene.pairs.len(), "{label}");
    if r.success {
        assert!(r.failure.is_none(), "{label}");
        assert!(
            !r.safe || v.is_safe(),
            "{label}: a safe success must be certified"
        );
    } else {
        let why = r.failure.as_deref().unwrap_or("");
        assert!(!why.is_empty(), "{label}: a failure without a reason");
    }
    // The report is saved and read back (non-finite numbers as null).
    let text = serde_json::to_string(r).unwrap();
    let back = mott::viz::parse_report(&text, "<report>").unwrap();
    assert_eq!(back.status, r.status);
    assert_eq!(back.trajectory, r.trajectory);
}

#[test]
fn iteration_limits_come_back_with_the_iterate_and_its_verification() {
    let scene = coarse("freebody", 8);
    for backend in [Backend::InteriorPoint, Backend::Ipopt] {
        let mut options = SolveOptions {
            backend,
            ..SolveOptions::default()
        };
        options.interior_point.max_iter = 3;
        options.ipopt.max_iter = 3;
        let label = format!("freebody, 3 iterations, {backend:?}");
        let o = run(&scene, &options).unwrap();
        check_outcome(&label, &scene, &o);
        assert!(!o.report.success, "{label}");
        assert_eq!(o.report.status, "IterationLimit", "{label}");
        let why = o.report.failure.unwrap();
        assert!(
            why.contains("Maximum_Iterations_Exceeded"),
            "{label}: {why}"
        );
        // The iterate moved: not the straight line any more.
        assert_ne!(o.report.trajectory, scene.straight_line(), "{label}");
    }
}

#[test]
fn infeasible_scenes_come_back_with_a_negative_verified_clearance() {
    let scene = wall();
    for backend in [Backend::InteriorPoint, Backend::Ipopt] {
        for (elastic, safe) in [(None, true), (None, false), (Some(100.0), true)] {
            let options = SolveOptions {
                backend,
                elastic,
                safe,
                ..SolveOptions::default()
            };
            let label = format!("wall, {backend:?}, elastic {elastic:?}, safe {safe}");
            let o = run(&scene, &options).unwrap();
            check_outcome(&label, &scene, &o);
            assert!(!o.report.success, "{label}");
            // The box crosses the wall somewhere: the exact verification
            // says so, whatever the solver's status.
            assert!(o.report.min_exact_clearance < 0.0, "{label}");
            assert!(!o.verification.is_safe(), "{label}");
            if elastic.is_none() {
                assert_eq!(o.report.status, "InfeasibleConstraints", "{label}");
                let why = o.report.failure.unwrap();
                assert!(
                    why.contains("Infeasible_Problem_Detected") && why.contains("violated"),
                    "{label}: {why}"
                );
            }
        }
    }
}

#[test]
fn evaluation_failures_come_back_with_the_status() {
    // A start far outside anything sensible: the cost overflows at once.
    let scene = coarse("freebody", 8);
    let options = SolveOptions {
        initial_guess: Some(vec![vec![1e200; scene.num_variables()]; scene.knots]),
        ..SolveOptions::default()
    };
    let o = run(&scene, &options).unwrap();
    assert!(!o.report.success);
    assert_eq!(o.report.status, "InvalidNumberDetected");
    let why = o.report.failure.unwrap();
    assert!(
        why.contains("failed evaluation") && why.contains("not finite"),
        "{why}"
    );
    assert_eq!(o.report.trajectory.len(), scene.knots);
}

#[test]
fn bad_options_are_errors_that_name_the_option() {
    let scene = coarse("freebody", 8);
    let cases: Vec<(SolveOptions, &str)> = vec![
        (
            {
                let mut o = SolveOptions::default();
                o.safe_settings.max_rounds = 0;
                o
            },
            "invalid option `safe_settings`",
        ),
        (
            SolveOptions {
                cold_mu: Some(-1.0),
                ..SolveOptions::default()
            },
            "invalid option `cold_mu`: must be positive and finite, got -1",
        ),
        (
            {
                let mut o = SolveOptions::default();
                o.safe_settings.hard_round_max_iter = Some(0);
                o
            },
            "invalid option `safe_settings`: hard_round_max_iter must be at least 1",
        ),
        (
            SolveOptions {
                curvature_floor: f64::NAN,
                ..SolveOptions::default()
            },
            "invalid option `curvature_floor`: must be >= 0, got NaN",
        ),
        (
            SolveOptions {
                elastic: Some(-1.0),
                ..SolveOptions::default()
            },
            "invalid option `elastic`: must be positive, got -1",
        ),
        (
            SolveOptions {
                initial_guess: Some(vec![vec![f64::NAN; 12]; 8]),
                ..SolveOptions::default()
            },
            "invalid option `initial_guess`: has a NaN or an infinity",
        ),
        (
            SolveOptions {
                initial_guess: Some(vec![vec![0.0; 5]; 8]),
                ..SolveOptions::default()
            },
            "invalid option `initial_guess`: knot 0 has 5 values, the scene has 12 variables",
        ),
        (
            {
                let mut o = SolveOptions::default();
                o.interior_point.tol = -1.0;
                o
            },
            "solver: InteriorPoint: invalid option `tol`: must be positive and finite, got -1",
        ),
        (
            SolveOptions {
                backend: Backend::Ipopt,
                ipopt_options: vec![("nonsense".into(), 1.0.into())],
                ..SolveOptions::default()
            },
            "solver: Ipopt: invalid option `nonsense`",
        ),
    ];
    for (options, needle) in cases {
        let e = run(&scene, &options)
            .err()
            .unwrap_or_else(|| panic!("`{needle}` was accepted"));
        assert!(e.to_string().contains(needle), "`{needle}` not in `{e}`");
    }
}

/// A flat hull (8 points, 4 cm thick) whose paper smoothing at rho 1 is
/// empty: the scene loads (it is a valid polytope), the solve says why
/// it cannot start and what to do.
#[test]
fn an_empty_smoothed_set_is_an_error_naming_the_body() {
    let text = r#"{"format": 1, "name": "thin", "knots": 6, "rho": 1,
      "limits": {"dlin": 0.5, "dang": 0.5},
      "bodies": [
        {"name": "chip", "kind": "free",
         "shape": {"hull": [[-0.078, -0.047, 0.015], [0.067, -0.035, 0.002], [0.059, -0.022, 0.013], [-0.062, 0.098, 0.019],
                            [-0.068, 0.065, -0.001], [-0.033, 0.032, -0.005], [-0.024, -0.027, -0.019], [-0.082, -0.056, 0.002]]},
         "start": [-1, 0, 0, 0, 0, 0], "goal": [1, 0, 0, 0, 0, 0]},
        {"name": "post", "kind": "static", "shape": {"box": [0.1, 0.1, 0.1]}, "pose": [0, 1, 0, 0, 0, 0]}],
      "pairs": [["chip", "post"]]}"#;
    let scene = loader().load_str(text, "<thin>", None).unwrap();
    let e = run(&scene, &SolveOptions::default()).unwrap_err();
    assert!(matches!(e, TrajoptError::Body { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with("body `chip`: smoothed set is empty: paper smoothing at rho 1"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("raise rho or use the other smoothing"),
        "{e}"
    );
    // As the message says: at rho 2 it solves.
    let o = run(&scene.with_rho(2).unwrap(), &SolveOptions::default()).unwrap();
    assert!(!o.report.status.is_empty());
}

/// An initial guess of the wrong shape (knots or variables) is an
/// `InvalidOption` error naming `initial_guess`, not a panic.
#[test]
fn an_initial_guess_of_the_wrong_shape_is_an_error() {
    let scene = coarse("freebody", 8);
    let nq = scene.num_variables();
    let mut row_short = vec![vec![0.0; nq]; 8];
    row_short[3].pop();
    for (guess, expected) in [
        (
            vec![vec![0.0; nq]; 3],
            "has 3 configurations, the scene has 8 knots".to_owned(),
        ),
        (
            row_short,
            format!("knot 3 has {} values, the scene has {nq} variables", nq - 1),
        ),
    ] {
        let options = SolveOptions {
            initial_guess: Some(guess),
            ..SolveOptions::default()
        };
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            solve(&scene, &options, &mut |_| {})
        }))
        .expect("solve panicked");
        match r {
            Err(TrajoptError::InvalidOption { name, message }) => {
                assert_eq!(name, "initial_guess");
                assert_eq!(message, expected);
            }
            Err(e) => panic!("wrong error: {e}"),
            Ok(_) => panic!("a wrong-shaped guess was accepted"),
        }
    }
}

/// A non-positive or non-finite active distance, or one without the safe
/// mode, is an `InvalidOption` error naming `safe_settings`, before any
/// solve.
#[test]
fn a_bad_active_distance_is_an_error() {
    let scene = coarse("freebody", 6);
    let mut cases: Vec<(SolveOptions, &str)> = [0.0, -0.1, f64::NAN, f64::INFINITY]
        .into_iter()
        .map(|d| {
            let mut options = SolveOptions::default();
            options.safe_settings.active_set = ActiveSet::Within(d);
            (options, "distance must be positive")
        })
        .collect();
    // Without the safe mode nothing would add the pairs it leaves out.
    let mut unsafe_mode = SolveOptions {
        safe: false,
        ..SolveOptions::default()
    };
    unsafe_mode.safe_settings.active_set = ActiveSet::Within(0.1);
    cases.push((unsafe_mode, "needs the safe mode"));
    for (options, expected) in cases {
        match solve(&scene, &options, &mut |_| {}) {
            Err(TrajoptError::InvalidOption { name, message }) => {
                assert_eq!(name, "safe_settings");
                assert!(message.contains(expected), "{message}");
            }
            Err(e) => panic!("wrong error: {e}"),
            Ok(_) => panic!("{:?} was accepted", options.safe_settings),
        }
    }
}

// ---------------------------------------------------------------------------
// Concurrency.

/// The jobs: different coarse scenes on both backends.
fn job(i: usize) -> (Scene, SolveOptions) {
    let (name, knots, backend) = [
        ("freebody", 6, Backend::InteriorPoint),
        ("freebody", 8, Backend::InteriorPoint),
        ("bookshelf", 6, Backend::InteriorPoint),
        ("bookshelf", 8, Backend::InteriorPoint),
        ("drone", 8, Backend::InteriorPoint),
        ("freebody", 6, Backend::Ipopt),
        ("freebody", 8, Backend::Ipopt),
        ("bookshelf", 8, Backend::Ipopt),
    ][i];
    let options = SolveOptions {
        backend,
        ..SolveOptions::default()
    };
    (coarse(name, knots), options)
}

/// What must be equal between a serial and a concurrent solve: every
/// number of the report but the time, bit for bit.
fn fingerprint(o: &SolveOutcome) -> String {
    let mut r = o.report.clone();
    r.solve_ms = 0.0;
    let bits = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{:016x}", x.to_bits()))
            .collect::<Vec<_>>()
            .join(",")
    };
    format!(
        "{} {} it {} rounds {} cost {:016x} clear {:016x}\ntrajectory {}\nclearances {}",
        r.success,
        r.status,
        r.iterations,
        r.rounds,
        r.cost.to_bits(),
        r.min_exact_clearance.to_bits(),
        bits(&r.trajectory.concat()),
        bits(&o.verification.clearance.concat())
    )
}

#[test]
fn eight_threads_solving_different_scenes_match_the_serial_solves() {
    let jobs: Vec<(Scene, SolveOptions)> = (0..8).map(job).collect();
    let serial: Vec<String> = jobs
        .iter()
        .map(|(s, o)| fingerprint(&run(s, o).unwrap()))
        .collect();
    let handles: Vec<_> = jobs
        .into_iter()
        .enumerate()
        .map(|(i, (s, o))| std::thread::spawn(move || (i, fingerprint(&run(&s, &o).unwrap()))))
        .collect();
    for h in handles {
        let (i, got) = h.join().expect("a solving thread crashed");
        assert_eq!(got, serial[i], "job {i} differs from its serial solve");
    }
}
