//! Trajectory solves of the shipped scenes, verified on the exact bodies,
//! and the methods compared on a simple scene.
//!
//! The scenes are those of `scenes/` (the paper's numbers,
//! `../shared/spec/scenes.md`); every solve runs in safe mode, whose success
//! means the exact polytopes are certified apart at the knots and between
//! them (conservative advancement).

use mott::bundled::load_scene;
use mott::trajopt::scene::{Scene, SceneLoader};
use mott::trajopt::{ActiveSet, Backend, Method, Sets, SolveOptions, SolveOutcome, Start, solve};

fn run(scene: &Scene, options: &SolveOptions) -> SolveOutcome {
    solve(scene, options, &mut |_| {}).expect("the solve runs")
}

/// What every successful safe solve must satisfy.
fn check_safe(o: &SolveOutcome, scene: &Scene) {
    let r = &o.report;
    assert!(r.success, "{}: {:?}", r.scene, r.failure);
    assert!(o.verification.is_safe());
    assert!(r.min_exact_clearance >= 0.0, "{}", r.min_exact_clearance);
    assert_eq!(r.trajectory.len(), scene.knots);
    assert_eq!(r.trajectory[0], scene.start, "start fixed");
    assert_eq!(r.trajectory[scene.knots - 1], scene.goal, "goal fixed");
    // Velocity limits hold between consecutive knots.
    for w in r.trajectory.windows(2) {
        for (k, (a, b)) in w[0].iter().zip(&w[1]).enumerate() {
            assert!(
                (b - a).abs() <= scene.step_limits[k] * (1.0 + 1e-6) + 1e-9,
                "{} step {k}",
                r.scene
            );
        }
    }
    // The reported clearances are the exact ones, recomputed here.
    for (t, q) in r.trajectory.iter().enumerate() {
        let c = scene.exact_clearances(q).unwrap();
        for (p, pair) in r.pairs.iter().enumerate() {
            assert!((pair.clearance[t] - c[p]).abs() < 1e-9);
            assert!(c[p] > 0.0, "{} knot {t} pair {}", r.scene, pair.name);
        }
    }
    // The report survives its JSON round trip (NaN offsets at the ends).
    let text = serde_json::to_string(r).unwrap();
    let back = mott::trajopt::SolveReport::from_json(&text).unwrap();
    assert_eq!(back.trajectory, r.trajectory);
}

#[test]
fn freebody_is_solved_safely() {
    let scene = load_scene("freebody").unwrap();
    let o = run(&scene, &SolveOptions::default());
    check_safe(&o, &scene);
    // The default active set (`auto`: 0.1 m in safe mode).
    assert_eq!(o.report.active_distance, Some(ActiveSet::AUTO_DISTANCE));
    // The boxes swap places: they had to go around each other.
    assert!(o.report.cost > 20.84, "{}", o.report.cost);
}

/// The two free boxes of freebody overlap on the straight line at its
/// fastest timing on three segments; with a sub-knot at the middle of each
/// from the start (`SafeSettings::crossing_subknots`, the default) the
/// first solve is certified. Without them it leaves those segments
/// overlapping and a repair round adds sub-knots there.
#[test]
fn crossing_sub_knots_certify_freebody_in_one_solve() {
    let scene = load_scene("freebody").unwrap();
    let o = run(&scene, &SolveOptions::default());
    check_safe(&o, &scene);
    assert_eq!(o.report.rounds, 1);
    assert!(o.report.outer_sets);
    let fast = scene.fastest_straight_line();
    let overlaps = |t: usize| scene.exact_clearances(&fast[t]).unwrap()[0] < 0.0;
    let expected: Vec<usize> = (0..scene.knots - 1)
        .filter(|&t| overlaps(t) || overlaps(t + 1))
        .collect();
    assert_eq!(expected.len(), 3, "{expected:?}");
    let segments: Vec<usize> = o.subknots.iter().map(|k| k.segment).collect();
    assert_eq!(segments, expected);
    assert!(o.subknots.iter().all(|k| k.s == 0.5 && k.pair == 0));
    let mut off = SolveOptions::default();
    off.safe_settings.crossing_subknots = false;
    let o = run(&scene, &off);
    check_safe(&o, &scene);
    assert_eq!(o.report.rounds, 2);
    assert!(o.subknots.iter().any(|k| k.s != 0.5));
}

/// With convexified Hessians (`SolveOptions::convexify`) freebody is
/// certified as well, in fewer iterations than by default (36 against 47
/// when this was written: its first round's indefinite Hessians no longer
/// need a large `delta_w`; docs/trajectory.md, "Convexified Hessians"),
/// and so is freebody with `mott-bilevel`.
#[test]
fn freebody_is_solved_safely_with_convexified_hessians() {
    let scene = load_scene("freebody").unwrap();
    let plain = run(&scene, &SolveOptions::default());
    let options = SolveOptions {
        convexify: true,
        ..SolveOptions::default()
    };
    assert!(options.convexification());
    let o = run(&scene, &options);
    check_safe(&o, &scene);
    assert!(
        o.report.iterations < plain.report.iterations,
        "{} iterations against {}",
        o.report.iterations,
        plain.report.iterations
    );
    let bilevel = SolveOptions {
        method: Method::MottBilevel,
        ..options.clone()
    };
    assert!(bilevel.convexification());
    check_safe(&run(&scene, &bilevel), &scene);
    // Not for the methods whose evaluators have none.
    for method in [Method::MottLiteral, Method::Dcol] {
        assert!(
            !SolveOptions {
                method,
                ..options.clone()
            }
            .convexification()
        );
    }
}

#[test]
fn drone_is_solved_safely() {
    let scene = load_scene("drone").unwrap();
    let o = run(&scene, &SolveOptions::default());
    check_safe(&o, &scene);
    // The default active set leaves pairs out.
    assert_eq!(o.report.active_distance, Some(ActiveSet::AUTO_DISTANCE));
}

/// Every pair at every knot (the default active set is `auto`, which
/// leaves pairs out on dual_arm).
#[test]
fn dual_arm_with_every_pair_is_solved_safely() {
    let scene = load_scene("dual_arm").unwrap();
    let mut options = SolveOptions::default();
    options.safe_settings.active_set = ActiveSet::All;
    let o = run(&scene, &options);
    check_safe(&o, &scene);
    assert_eq!(o.report.active_distance, None);
    assert!(o.subknots.iter().all(|k| k.s > 0.0));
}

/// With the active set (the default `auto`), the pairs far apart at the straight line get no
/// constraint there: the program is smaller, the certificate the same.
#[test]
fn dual_arm_is_solved_safely_with_the_default_active_set() {
    let scene = load_scene("dual_arm").unwrap();
    let o = run(&scene, &SolveOptions::default());
    check_safe(&o, &scene);
    assert!(o.report.outer_sets);
    assert_eq!(o.report.active_distance, Some(ActiveSet::AUTO_DISTANCE));
    // Some interior pair-knots never had a constraint (their offset is
    // not reported), and every other one has its offset: those near on
    // the straight line, at its timing or at the fastest one, and those
    // the repair added.
    let clearances = |line: Vec<Vec<f64>>| -> Vec<Vec<f64>> {
        line.iter()
            .map(|q| scene.exact_clearances(q).unwrap())
            .collect()
    };
    let at_start = clearances(scene.straight_line());
    let at_fastest = clearances(scene.fastest_straight_line());
    let mut left_out = 0;
    let mut only_fastest = 0;
    for (p, pair) in o.report.pairs.iter().enumerate() {
        for (t, c) in at_start.iter().enumerate().take(scene.knots - 1).skip(1) {
            let near_fastest = at_fastest[t][p] < ActiveSet::AUTO_DISTANCE;
            let near_at_start = c[p] < ActiveSet::AUTO_DISTANCE || near_fastest;
            only_fastest += usize::from(near_fastest && c[p] >= ActiveSet::AUTO_DISTANCE);
            let added = o
                .subknots
                .iter()
                .any(|k| k.s == 0.0 && k.pair == p && k.segment == t);
            assert_eq!(
                pair.phi[t].is_finite(),
                near_at_start || added,
                "{} knot {t}",
                pair.name
            );
            left_out += usize::from(!pair.phi[t].is_finite());
        }
    }
    assert!(left_out > 100, "{left_out} pair-knots left out");
    assert!(only_fastest > 0, "the fastest timing adds no pair-knot");
}

/// With the active set, an elastic first solve that drives left-out pairs
/// into overlap is solved again from the start with them (dual_arm
/// variant 19 of the sweep, with inner sets: without the restart, 10
/// solves and 1373 iterations; the outer sets, its default, overlap
/// elsewhere).
#[test]
fn an_active_set_that_missed_overlaps_restarts_the_first_solve() {
    let text = include_str!("data/dual_arm_variant_19.json");
    let scene = mott::bundled::scene_loader()
        .load_str(text, "dual_arm_variant_19.json", None)
        .unwrap();
    // The active set from the straight line's knots only, the one that
    // misses here (with the fastest timing too, the first solve takes
    // another path: 196 iterations in 7 solves, measured 2026-12-16).
    let mut options = SolveOptions {
        sets: Sets::Inner,
        ..SolveOptions::default()
    };
    options.safe_settings.active_fastest_timing = false;
    let o = run(&scene, &options);
    check_safe(&o, &scene);
    assert_eq!(o.report.active_distance, Some(0.1));
    assert!(o.subknots.iter().any(|k| k.s == 0.0));
    // Iterations are deterministic: 155 in 4 solves with the restart.
    assert!(o.report.rounds <= 6, "{} solves", o.report.rounds);
    assert!(
        o.report.iterations < 400,
        "{} iterations",
        o.report.iterations
    );
}

#[test]
fn dual_arm_bilevel_is_solved_safely() {
    let scene = load_scene("dual_arm").unwrap();
    let options = SolveOptions {
        method: Method::MottBilevel,
        ..Default::default()
    };
    check_safe(&run(&scene, &options), &scene);
}

/// The bi-level baseline (the minimum scaling's central point) keeps the
/// exact boxes apart too: freebody in 2 solves, drone in 3 (measured
/// 2026-12-15; before the central point it failed with "restoration
/// failed" on every scene). Bookshelf (10 solves, 15 s) and dual_arm run in
/// the bench.
#[test]
fn freebody_and_drone_dcol_are_solved_safely() {
    let options = SolveOptions {
        method: Method::Dcol,
        ..Default::default()
    };
    for name in ["freebody", "drone"] {
        let scene = load_scene(name).unwrap();
        check_safe(&run(&scene, &options), &scene);
    }
}

/// The book goes down between the bookends with the single-level MOTT
/// conditions too. At the goal the outer sets of the book and the shelf
/// overlap (a narrow endpoint), so the first solve starts at the fastest
/// timing, with outer sets, and is certified (42 iterations); from the
/// straight line `Sets::Auto` keeps inner sets.
#[test]
fn bookshelf_is_solved_safely() {
    let scene = load_scene("bookshelf").unwrap();
    let o = run(&scene, &SolveOptions::default());
    check_safe(&o, &scene);
    assert!(o.report.outer_sets);
    assert_eq!(o.report.start, "fastest");
    assert_eq!(o.report.rounds, 1);
    let options = SolveOptions::default();
    assert_eq!(
        Start::Auto.resolve(&scene, &options).unwrap(),
        Start::FastestTiming
    );
    assert!(Sets::Auto.outer(&scene, &options).unwrap());
    let line = SolveOptions {
        start: Start::StraightLine,
        ..SolveOptions::default()
    };
    assert!(!Sets::Auto.outer(&scene, &line).unwrap());
    assert!(Sets::Outer.outer(&scene, &line).unwrap());
}

/// Without a narrow endpoint `Start::Auto` is the straight line.
#[test]
fn the_automatic_start_is_the_line_without_a_narrow_endpoint() {
    for name in ["freebody", "drone", "dual_arm"] {
        let scene = load_scene(name).unwrap();
        let options = SolveOptions::default();
        assert_eq!(
            Start::Auto.resolve(&scene, &options).unwrap(),
            Start::StraightLine,
            "{name}"
        );
    }
}

/// `Sets::Auto` chooses outer sets for `mott` in safe mode where the ends
/// are clear under them, and inner ones for the other methods and without
/// the safe mode.
#[test]
fn automatic_sets_are_outer_only_for_safe_mott() {
    let scene = load_scene("freebody").unwrap();
    let outer = |options: &SolveOptions| Sets::Auto.outer(&scene, options).unwrap();
    assert!(outer(&SolveOptions::default()));
    for method in [Method::MottBilevel, Method::Dcol, Method::MottLiteral] {
        assert!(!outer(&SolveOptions {
            method,
            ..Default::default()
        }));
    }
    assert!(!outer(&SolveOptions {
        safe: false,
        ..Default::default()
    }));
    let mut linear = SolveOptions::default();
    linear.interior_point.solve_auxiliary = false;
    assert!(!outer(&linear));
}

/// The book goes down between the bookends (2 cm each side, about the sum
/// of the two bodies' smoothing insets). Solved since the sub-knot margins
/// are the local insets and a failed hard repair round is retried
/// elastically (8 solves).
#[test]
fn bookshelf_bilevel_is_solved_safely() {
    let scene = load_scene("bookshelf").unwrap();
    let options = SolveOptions {
        method: Method::MottBilevel,
        ..Default::default()
    };
    check_safe(&run(&scene, &options), &scene);
}

/// A box passes a post that its straight line clips.
fn simple_scene() -> Scene {
    let text = r#"{
      "format": 1, "name": "simple", "knots": 12, "rho": 3, "smoothing": "one-sided",
      "limits": {"dlin": 0.3, "dang": 0.3},
      "bodies": [
        {"name": "mover", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
         "start": [-1.0, 0.15, 0, 0, 0, 0], "goal": [1.0, 0.15, 0, 0, 0, 0]},
        {"name": "post", "kind": "static", "shape": {"box": [0.1, 0.1, 0.5]}, "pose": [0, 0, 0, 0, 0, 0]}
      ],
      "pairs": [["mover", "post"]]
    }"#;
    SceneLoader::new().load_str(text, "<simple>", None).unwrap()
}

/// The single-level and the bi-level statements of the MOTT conditions are
/// the same program: they reach the same trajectory. The minimum-scaling
/// baseline, on the exact polytopes, reaches a close one.
#[test]
fn methods_agree_on_a_simple_scene() {
    let scene = simple_scene();
    let line = scene.straight_line();
    assert!(
        line.iter()
            .any(|q| scene.exact_clearances(q).unwrap()[0] < 0.0),
        "the straight line collides"
    );
    let unsafe_opts = |method, backend| SolveOptions {
        method,
        backend,
        safe: false,
        ..Default::default()
    };
    let single = run(&scene, &unsafe_opts(Method::Mott, Backend::InteriorPoint)).report;
    let bilevel = run(
        &scene,
        &unsafe_opts(Method::MottBilevel, Backend::InteriorPoint),
    )
    .report;
    let ipopt = run(&scene, &unsafe_opts(Method::Mott, Backend::Ipopt)).report;
    let dcol = run(&scene, &unsafe_opts(Method::Dcol, Backend::Ipopt)).report;
    for r in [&single, &bilevel, &ipopt] {
        assert!(r.success, "{}: {:?}", r.method, r.failure);
    }
    let gap = |a: &mott::trajopt::SolveReport, b: &mott::trajopt::SolveReport| {
        a.trajectory
            .iter()
            .flatten()
            .zip(b.trajectory.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(gap(&single, &bilevel) < 1e-4, "{}", gap(&single, &bilevel));
    assert!(gap(&single, &ipopt) < 1e-4, "{}", gap(&single, &ipopt));
    assert!((single.cost - bilevel.cost).abs() < 1e-6);
    // The baseline keeps the exact boxes apart at the knots (its constraint
    // is a lower bound of the scaling, so phi >= 0 proves it) and pays about
    // the same detour. The MOTT solution lets the smoothed sets' insets
    // overlap (-7.9 mm); where the mover passes the post's corner the
    // exact boxes need 5.1 cm more sideways at one knot (measured, cost
    // +0.03 %).
    assert!(gap(&single, &dcol) < 0.06, "{}", gap(&single, &dcol));
    assert!(
        (dcol.cost - single.cost).abs() < 1e-3 * single.cost,
        "{} vs {}",
        dcol.cost,
        single.cost
    );
    assert!(
        dcol.min_knot_clearance > -1e-6,
        "{}",
        dcol.min_knot_clearance
    );
}

/// A solve that cannot succeed still returns its last iterate, its exact
/// verification and the reason.
#[test]
fn a_failed_solve_reports_why() {
    let scene = simple_scene();
    let mut options = SolveOptions::default();
    options.interior_point.max_iter = 3;
    let r = run(&scene, &options).report;
    assert!(!r.success);
    let why = r.failure.as_deref().unwrap_or_default();
    assert!(why.contains("Maximum_Iterations_Exceeded"), "{why}");
    assert_eq!(r.trajectory.len(), scene.knots);
    assert!(r.min_exact_clearance.is_finite());
}

/// Without the safe mode, success still means the program's condition
/// `phi >= margin` holds: an elastic solution that leaves an offset below
/// its margin (here, a wall too large to go around) is a failure that says
/// by how much.
#[test]
fn an_unsafe_solve_with_violated_offsets_fails() {
    let text = r#"{
      "format": 1, "name": "wall", "knots": 8, "rho": 3, "smoothing": "one-sided",
      "limits": {"dlin": 0.3, "dang": 0.3},
      "bodies": [
        {"name": "mover", "kind": "free", "shape": {"box": [0.1, 0.1, 0.1]},
         "start": [-1.0, 0, 0, 0, 0, 0], "goal": [1.0, 0, 0, 0, 0, 0]},
        {"name": "wall", "kind": "static", "shape": {"box": [0.1, 5.0, 5.0]}, "pose": [0, 0, 0, 0, 0, 0]}
      ],
      "pairs": [["mover", "wall"]]
    }"#;
    let scene = SceneLoader::new().load_str(text, "<wall>", None).unwrap();
    for method in [Method::Mott, Method::MottBilevel] {
        let options = SolveOptions {
            method,
            safe: false,
            ..Default::default()
        };
        let r = run(&scene, &options).report;
        assert!(!r.success, "{}", r.method);
        let why = r.failure.as_deref().unwrap_or_default();
        assert!(why.contains("below their margins"), "{}: {why}", r.method);
        assert!(r.min_knot_clearance < 0.0);
    }
}

/// A first attempt that is not certified is retried from the other start,
/// and the certified retry is returned with both attempts counted
/// (measured 2026-12-15):
/// - with the MOTT unknowns solved at every trial point and no
///   continuation: a drone variant, with inner sets and every pair at every
///   knot, is not certified after 15 rounds, and the retry through the
///   curvature stage is (with the default active set the first attempt is
///   certified, in 205 iterations);
/// - with the unknowns stepped linearly (`solve_auxiliary` off): dual_arm
///   with inner sets and 4 rounds, whose attempt through the default
///   continuation is not certified in them, and whose retry without it is.
///   (Until the eighth session this case was the drone variant too: its
///   attempt through the continuation failed after 12 solves and the
///   retry was certified; since the reference distance's saddle-free
///   ascents both fail there, a rounding-level change.)
#[test]
fn a_failed_continuation_is_retried_without_it() {
    let text = include_str!("data/drone_variant_49.json");
    let scene = SceneLoader::new()
        .load_str(text, "drone_variant_49.json", None)
        .unwrap();
    let mut every_pair = SolveOptions {
        sets: Sets::Inner,
        ..SolveOptions::default()
    };
    every_pair.safe_settings.active_set = ActiveSet::All;
    // The barrier parameter of the cold solves before the tenth session:
    // with the default 0.3 the first attempt is certified.
    every_pair.cold_mu = Some(0.1);
    let auxiliary = run(&scene, &every_pair);
    check_safe(&auxiliary, &scene);
    let first = auxiliary
        .report
        .first_attempt_failure
        .as_deref()
        .unwrap_or("");
    // Since the fourteenth session its last round is an elastic retry that
    // comes back to the round before: the attempt ends as stalled.
    assert!(
        first.contains("not certified") || first.contains("stalled"),
        "{first}"
    );

    let scene = load_scene("dual_arm").unwrap();
    let mut options = SolveOptions {
        sets: Sets::Inner,
        ..SolveOptions::default()
    };
    options.safe_settings.max_rounds = 4;
    options.interior_point.solve_auxiliary = false;
    // The active set from the start's knots only: with the fastest timing
    // too (the default since the tenth session) the retry is not
    // certified in 4 rounds either.
    options.safe_settings.active_fastest_timing = false;
    options.cold_mu = Some(0.1);
    // The KKT refinement before the sixteenth session: with Ipopt's 1e-10
    // (the default since) the retry is not certified in 4 rounds either.
    options.interior_point.residual_ratio_max = 1e-12;
    let o = run(&scene, &options);
    check_safe(&o, &scene);
    let first = o.report.first_attempt_failure.as_deref().unwrap_or("");
    assert!(first.contains("not certified"), "{first}");
    // Both attempts are counted: the first alone took 5 solves (the
    // stage and 4 rounds).
    assert!(o.report.rounds > 5, "{}", o.report.rounds);
    // The log holds both attempts: every round's iterations and its start.
    assert_eq!(
        o.report.convergence.len(),
        o.report.iterations + o.report.rounds
    );
}

/// A first attempt whose repair stalls ends early: variant 62 of `mott
/// sweep --seed 2` (inner sets, an end near an obstacle) came back to
/// -39.8 mm after every failed hard round and its elastic retry, four
/// times, until its 15 rounds ran out (2632 iterations in 21 solves with
/// the retry). Since the fourteenth session the attempt stops at the first
/// such return, and the retry through the curvature stage certifies the
/// same trajectory (1627 iterations in 15 solves).
#[test]
fn a_stalled_repair_ends_the_attempt_early() {
    let text = include_str!("data/drone_seed2_variant_62.json");
    let scene = SceneLoader::new()
        .load_str(text, "drone_seed2_variant_62.json", None)
        .unwrap();
    let o = run(&scene, &SolveOptions::default());
    check_safe(&o, &scene);
    let first = o.report.first_attempt_failure.as_deref().unwrap_or("");
    assert!(first.contains("stalled"), "{first}");
    // The number of rounds of the first attempt, from its failure text.
    let rounds: usize = first
        .split("stalled after ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the failure names its rounds");
    assert!(rounds < 15, "{first}");
}

/// The iteration limit of the hard repair rounds applies to them only:
/// freebody's first solve (elastic, 31 iterations) keeps the solver's
/// limit; its repair round (hard, 16 iterations) stops at a limit of 5
/// and is solved again elastic from the first solve's trajectory. (Without
/// the crossing sub-knots, which by default make the first solve
/// certified, so that there is no repair round.)
#[test]
fn hard_repair_rounds_have_their_own_iteration_limit() {
    let scene = load_scene("freebody").unwrap();
    let mut base = SolveOptions::default();
    base.safe_settings.crossing_subknots = false;
    let per_round = |o: &SolveOutcome| {
        let rounds = o.report.rounds;
        (0..rounds)
            .map(|k| {
                let log = &o.report.convergence;
                log.iter().filter(|i| i.round == k).count() - 1
            })
            .collect::<Vec<usize>>()
    };
    let default = run(&scene, &base);
    let mut capped = base.clone();
    capped.safe_settings.hard_round_max_iter = Some(5);
    let low = run(&scene, &capped);
    let (d, l) = (per_round(&default), per_round(&low));
    // The first solve is the same; the repair round stops at 5.
    assert!(d[0] > 5 && d[1] > 5, "{d:?}");
    assert_eq!(l[0], d[0], "{l:?}");
    assert_eq!(l[1], 5, "{l:?}");
    // Then an elastic retry of that round (no limit of its own).
    assert!(l.len() > 2, "{l:?}");
    // Without a limit of its own the round runs as by default, also
    // with the unknowns stepped linearly (where the limit never applies).
    capped.safe_settings.hard_round_max_iter = None;
    assert_eq!(per_round(&run(&scene, &capped)), d);
    let mut linear = base.clone();
    linear.interior_point.solve_auxiliary = false;
    linear.safe_settings.hard_round_max_iter = Some(5);
    let linear_rounds = per_round(&run(&scene, &linear));
    assert!(
        linear_rounds[1..].iter().any(|&k| k > 5),
        "{linear_rounds:?}"
    );
}

/// The cold solves start at `cold_mu`: by default 0.3 for the MOTT
/// methods and the backend's `mu_init` for the others, and the value
/// reaches the first solve (its iterates change, from the same start).
#[test]
fn the_cold_solves_start_at_their_barrier_parameter() {
    let default = SolveOptions::default();
    assert_eq!(default.cold_start_mu(), mott::trajopt::solve::MOTT_COLD_MU);
    for (method, mu) in [
        (Method::MottBilevel, mott::trajopt::solve::MOTT_COLD_MU),
        (Method::Dcol, default.interior_point.mu_init),
        (Method::MottLiteral, default.interior_point.mu_init),
    ] {
        let o = SolveOptions {
            method,
            ..default.clone()
        };
        assert_eq!(o.cold_start_mu(), mu, "{method:?}");
        let set = SolveOptions {
            cold_mu: Some(0.7),
            ..o
        };
        assert_eq!(set.cold_start_mu(), 0.7);
    }
    let scene = load_scene("freebody").unwrap();
    let first_steps = |o: &SolveOutcome| -> Vec<f64> {
        o.report
            .convergence
            .iter()
            .filter(|i| i.round == 0)
            .take(3)
            .map(|i| i.objective)
            .collect()
    };
    let at = |mu: f64| {
        run(
            &scene,
            &SolveOptions {
                cold_mu: Some(mu),
                ..SolveOptions::default()
            },
        )
    };
    let (low, high) = (at(0.1), at(0.3));
    // The same start, other steps.
    assert_eq!(first_steps(&low)[0], first_steps(&high)[0]);
    assert_ne!(first_steps(&low)[1..], first_steps(&high)[1..]);
    // The default is 0.3.
    assert_eq!(
        first_steps(&run(&scene, &SolveOptions::default())),
        first_steps(&high)
    );
}

/// When the retry fails too, the first attempt's result is returned, with
/// the failures named and every attempt counted.
#[test]
fn a_failed_retry_reports_both_attempts() {
    let scene = load_scene("freebody").unwrap();
    let mut options = SolveOptions {
        sets: Sets::Inner,
        ..SolveOptions::default()
    };
    options.safe_settings.max_rounds = 1;
    let o = run(&scene, &options);
    let r = &o.report;
    assert!(!r.success);
    assert!(!r.outer_sets);
    let failure = r.failure.as_deref().unwrap_or("");
    assert!(
        failure.contains("solved again through the continuation"),
        "{failure}"
    );
    assert!(r.first_attempt_failure.is_some());
    // One round without a continuation (the default with the auxiliary
    // solve), then the curvature stage and one round.
    assert_eq!(r.rounds, 3);
    assert_eq!(r.convergence.len(), r.iterations + r.rounds);
    // By default freebody gets outer sets: one round with them, one with
    // inner sets, then the curvature stage and one round (inner). (The
    // crossing sub-knots would certify the round with outer sets.)
    let mut auto = SolveOptions::default();
    auto.safe_settings.max_rounds = 1;
    auto.safe_settings.crossing_subknots = false;
    let r = run(&scene, &auto).report;
    assert!(!r.success && r.outer_sets);
    let failure = r.failure.as_deref().unwrap_or("");
    let inner = failure.find("solved again with inner sets");
    let stage = failure.find("solved again through the continuation");
    assert!(inner.is_some() && inner < stage, "{failure}");
    assert_eq!(r.rounds, 4);
    assert_eq!(r.convergence.len(), r.iterations + r.rounds);
    // Without the retry: the one round.
    options.retry_without_continuation = false;
    let o = run(&scene, &options);
    assert_eq!(o.report.rounds, 1);
    assert!(o.report.first_attempt_failure.is_none());
    // With the unknowns stepped linearly the default has the stage: the
    // stage and one round, then one round without it.
    let mut linear = SolveOptions {
        sets: Sets::Inner,
        ..SolveOptions::default()
    };
    linear.safe_settings.max_rounds = 1;
    linear.interior_point.solve_auxiliary = false;
    let r = run(&scene, &linear).report;
    assert!(!r.success);
    let failure = r.failure.as_deref().unwrap_or("");
    assert!(
        failure.contains("solved again without the continuation"),
        "{failure}"
    );
    assert_eq!(r.rounds, 3);
}
