//! Concurrent solves: 8 threads solving different problems at once, with
//! results equal to the serial ones. (Two Ipopt 3.11 solves at once crash
//! MUMPS unless the backend serializes them; the interior-point backend
//! has no lock, so its solves really run at the same time, also while
//! Ipopt and NLopt solves run.)

mod conformance;

use mott_program::*;
use std::thread;

fn solve(i: usize) -> (String, Vec<f64>, f64) {
    let problems = conformance::all();
    let p = &problems[i % problems.len()];
    let r = if i >= 24 {
        InteriorPointSolver::new().solve(&p.prog).unwrap()
    } else if i % 4 == 3 {
        NloptSolver::new(NloptAlgorithm::AugLag(LocalAlgorithm::Lbfgs))
            .solve(&p.prog)
            .unwrap()
    } else {
        IpoptSolver::new().solve(&p.prog).unwrap()
    };
    (p.name.to_owned(), r.x().to_vec(), r.optimal_cost())
}

#[test]
fn eight_threads_match_serial() {
    // Jobs 0..24: Ipopt and NLopt; 24..48: the interior-point backend.
    let jobs: Vec<usize> = (0..48).collect();
    let serial: Vec<_> = jobs.iter().map(|&i| solve(i)).collect();
    for _round in 0..3 {
        let handles: Vec<_> = (0..8)
            .map(|t| {
                let mine: Vec<usize> = jobs.iter().copied().filter(|i| i % 8 == t).collect();
                thread::spawn(move || mine.into_iter().map(|i| (i, solve(i))).collect::<Vec<_>>())
            })
            .collect();
        for h in handles {
            for (i, got) in h.join().expect("a solver thread crashed") {
                assert_eq!(got, serial[i], "job {i} differs from the serial solve");
            }
        }
    }
}
