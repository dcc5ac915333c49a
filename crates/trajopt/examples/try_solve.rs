use mott_trajopt::scene::SceneLoader;
use mott_trajopt::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let method = Method::from_name(args.get(2).map(|s| s.as_str()).unwrap_or("mott")).unwrap();
    let smoothing = match args.get(3).map(|s| s.as_str()) {
        Some("paper") => mott_geometry::Smoothing::Paper,
        _ => mott_geometry::Smoothing::OneSided,
    };
    let loader = SceneLoader::new().model_dir("models");
    let scene = loader
        .load_file(std::path::Path::new(path))
        .unwrap()
        .with_smoothing(smoothing);
    let mut opts = SolveOptions {
        method,
        ..Default::default()
    };
    opts.safe = args.get(4).map(|s| s != "unsafe").unwrap_or(true);
    if let Ok(pl) = std::env::var("PL") {
        opts.ipopt.print_level = pl.parse().unwrap();
    }
    if let Ok(mi) = std::env::var("MAXIT") {
        opts.ipopt.max_iter = mi.parse().unwrap();
    }
    if std::env::var("LBFGS").is_ok() {
        opts.ipopt.hessian = mott_program::HessianApproximation::LimitedMemory;
    }
    if let Ok(mu) = std::env::var("MU") {
        opts.ipopt.mu_strategy = Some(if mu == "monotone" {
            mott_program::MuStrategy::Monotone
        } else {
            mott_program::MuStrategy::Adaptive
        });
    }
    if let Ok(o) = std::env::var("OPTS") {
        for kv in o.split(',') {
            let (k, v) = kv.split_once('=').unwrap();
            let val: mott_program::OptionValue = if let Ok(i) = v.parse::<i64>() {
                i.into()
            } else if let Ok(f) = v.parse::<f64>() {
                f.into()
            } else {
                v.into()
            };
            opts.ipopt_options.push((k.to_string(), val));
        }
    }
    if let Ok(w) = std::env::var("ELASTIC") {
        opts.elastic = if w == "none" {
            None
        } else {
            Some(w.parse().unwrap())
        };
    }
    let out = solve(&scene, &opts, &mut |e| {
        if let ProgressEvent::Verified {
            round,
            min_clearance,
            safe,
        } = e
        {
            eprintln!("round {round}: min {min_clearance:.5} safe {safe}")
        }
    })
    .unwrap();
    let r = &out.report;
    println!(
        "{} {} success={} status={} ms={:.1} iters={} rounds={} cost={:.4} min_exact={:.5} min_knot={:.5}",
        r.scene,
        r.method,
        r.success,
        r.status,
        r.solve_ms,
        r.iterations,
        r.rounds,
        r.cost,
        r.min_exact_clearance,
        r.min_knot_clearance
    );
    if let Some(f) = &r.failure {
        println!("failure: {f}");
    }
    let d = out.result.details();
    println!(
        "wall {:?} eval {:?} times {:?} calls {:?}",
        d.wall_time, d.eval_time, d.eval_times, d.eval_calls
    );
    if std::env::var("DUMP").is_ok() {
        for rep in out.result.constraint_reports() {
            if rep.violation() > 1e-6 {
                println!("{}: viol {:.3e}", rep.name, rep.violation());
                println!(
                    "   values {:?}",
                    rep.values
                        .iter()
                        .map(|v| format!("{v:.2e}"))
                        .collect::<Vec<_>>()
                );
            }
        }
        for (t, q) in r.trajectory.iter().enumerate() {
            println!(
                "q{t}: {:?}",
                q.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>()
            );
        }
        for p in &r.pairs {
            println!(
                "phi {:?}",
                p.phi.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>()
            );
            println!(
                "exact {:?}",
                p.clearance
                    .iter()
                    .map(|v| format!("{v:.3}"))
                    .collect::<Vec<_>>()
            );
        }
    }
}
