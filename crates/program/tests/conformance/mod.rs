//! The shared conformance suite, in the style of Drake's solver tests: one
//! set of problems with published optima that every backend runs.
//!
//! Each [`Problem`] builds a program and knows its optimum. Sources: Hock &
//! Schittkowski, "Test Examples for Nonlinear Programming Codes" (1981), for
//! the HS problems; the Rosenbrock function free and constrained to the
//! unit disk (the MATLAB `fmincon` example, x* = (0.7864, 0.6177),
//! f* = 0.0457); a sparse QP whose optimum is built in from its KKT
//! conditions.

#![allow(dead_code)]

use mott_program::*;

/// A test problem and its published optimum.
pub struct Problem {
    pub name: &'static str,
    pub prog: MathematicalProgram,
    pub x: Variables,
    pub x_star: Vec<f64>,
    pub f_star: f64,
    pub has_equalities: bool,
    pub has_inequalities: bool,
}

/// Checks a result against the problem's optimum, with constraints
/// satisfied to 1e-6.
pub fn check(p: &Problem, r: &MathematicalProgramResult, x_tol: f64, f_tol: f64) {
    check_with(p, r, x_tol, f_tol, 1e-6)
}

/// Like [`check`] with a feasibility tolerance.
pub fn check_with(p: &Problem, r: &MathematicalProgramResult, x_tol: f64, f_tol: f64, feas: f64) {
    assert!(
        r.is_success(),
        "{}: {:?} ({})",
        p.name,
        r.solution_result(),
        r.failure_reason().unwrap_or_default()
    );
    let x = r.get_solution(&p.x);
    for (i, (&xi, &xs)) in x.iter().zip(&p.x_star).enumerate() {
        assert!(
            (xi - xs).abs() <= x_tol * xs.abs().max(1.0),
            "{}: x[{i}] = {xi}, published {xs}",
            p.name
        );
    }
    let f = r.optimal_cost();
    assert!(
        (f - p.f_star).abs() <= f_tol * p.f_star.abs().max(1.0),
        "{}: f = {f}, published {}",
        p.name,
        p.f_star
    );
    assert!(
        r.infeasible_constraints(feas).is_empty(),
        "{}: violated {:?}",
        p.name,
        r.infeasible_constraints(feas)
    );
}

macro_rules! function {
    ($name:ident, $n:expr, $m:expr, |$x:ident, $y:ident| $body:block) => {
        pub struct $name;
        impl DifferentiableFunction for $name {
            fn num_inputs(&self) -> usize {
                $n
            }
            fn num_outputs(&self) -> usize {
                $m
            }
            fn eval<T: Scalar>(&self, $x: &[T], $y: &mut [T]) $body
        }
    };
}

const INF: f64 = f64::INFINITY;

function!(Hs071Cost, 4, 1, |x, y| {
    y[0] = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
});
function!(Hs071Cons, 4, 2, |x, y| {
    y[0] = x[0] * x[1] * x[2] * x[3];
    y[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
});

/// HS071 with automatic derivatives. f* = 17.0140173.
pub fn hs071() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    prog.add_cost(AutoDiff::new(Hs071Cost), &x).unwrap();
    prog.add_constraint(AutoDiff::new(Hs071Cons), [25.0, 40.0], [INF, 40.0], &x)
        .unwrap();
    prog.add_bounding_box_constraint(1.0, 5.0, &x).unwrap();
    prog.set_initial_guess(&x, &[1.0, 5.0, 5.0, 1.0]).unwrap();
    Problem {
        name: "hs071",
        prog,
        x,
        x_star: vec![1.0, 4.742_999_63, 3.821_149_98, 1.379_408_29],
        f_star: 17.014_017_3,
        has_equalities: true,
        has_inequalities: true,
    }
}

/// HS071's constraints with hand-written sparse Jacobian and Hessian.
pub struct Hs071Handwritten;

impl Evaluator for Hs071Handwritten {
    fn num_inputs(&self) -> usize {
        4
    }
    fn num_outputs(&self) -> usize {
        2
    }
    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(lower_triangle_pattern(4))
    }
    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = x[0] * x[1] * x[2] * x[3];
        y[1] = x.iter().map(|v| v * v).sum();
        Ok(())
    }
    fn jacobian(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        // Dense row-major: row 0 = product rule, row 1 = 2x.
        v[0] = x[1] * x[2] * x[3];
        v[1] = x[0] * x[2] * x[3];
        v[2] = x[0] * x[1] * x[3];
        v[3] = x[0] * x[1] * x[2];
        for i in 0..4 {
            v[4 + i] = 2.0 * x[i];
        }
        Ok(())
    }
    fn hessian(&self, x: &[f64], l: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        // Lower triangle, row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) ...
        let mut k = 0;
        for r in 0..4 {
            for c in 0..=r {
                v[k] = if r == c {
                    2.0 * l[1]
                } else {
                    let others: f64 = (0..4).filter(|&i| i != r && i != c).map(|i| x[i]).product();
                    l[0] * others
                };
                k += 1;
            }
        }
        Ok(())
    }
}

/// HS071 with a hand-written constraint evaluator.
pub fn hs071_handwritten() -> Problem {
    let mut p = hs071();
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    prog.add_cost(AutoDiff::new(Hs071Cost), &x).unwrap();
    prog.add_constraint(Hs071Handwritten, [25.0, 40.0], [INF, 40.0], &x)
        .unwrap();
    prog.add_bounding_box_constraint(1.0, 5.0, &x).unwrap();
    prog.set_initial_guess(&x, &[1.0, 5.0, 5.0, 1.0]).unwrap();
    p.name = "hs071_handwritten";
    p.prog = prog;
    p.x = x;
    p
}

function!(Rosenbrock, 2, 1, |x, y| {
    let a = x[0] - 1.0;
    let b = x[1] - x[0] * x[0];
    y[0] = a * a + b * b * 100.0;
});
function!(DiskSq, 2, 1, |x, y| {
    y[0] = x[0] * x[0] + x[1] * x[1];
});

/// Rosenbrock from (-1.2, 1): x* = (1, 1), f* = 0.
pub fn rosenbrock() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_cost(AutoDiff::new(Rosenbrock), &x).unwrap();
    prog.set_initial_guess(&x, &[-1.2, 1.0]).unwrap();
    Problem {
        name: "rosenbrock",
        prog,
        x,
        x_star: vec![1.0, 1.0],
        f_star: 0.0,
        has_equalities: false,
        has_inequalities: false,
    }
}

/// Rosenbrock inside the unit disk: x* = (0.7864152, 0.6176983),
/// f* = 0.0456748.
pub fn rosenbrock_disk() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_cost(AutoDiff::new(Rosenbrock), &x).unwrap();
    prog.add_constraint(AutoDiff::new(DiskSq), -INF, 1.0, &x)
        .unwrap();
    prog.set_initial_guess(&x, &[0.0, 0.0]).unwrap();
    Problem {
        name: "rosenbrock_disk",
        prog,
        x,
        x_star: vec![0.786_415_154, 0.617_698_313],
        f_star: 0.045_674_808_7,
        has_equalities: false,
        has_inequalities: true,
    }
}

/// A sparse QP, `min 0.5 x^T Q x + c^T x  s.t.  A x = b, 0 <= x <= 10`,
/// Q tridiagonal positive definite, A sparse, built so that a chosen `x*`
/// (some entries on each bound) satisfies the KKT conditions with strict
/// complementarity; Q positive definite makes it the unique optimum.
pub fn sparse_qp() -> Problem {
    let n = 60;
    let me = 12;
    // x*: every 7th entry at 0, every 11th at 10, the rest inside.
    let x_star: Vec<f64> = (0..n)
        .map(|i| {
            if i % 7 == 3 {
                0.0
            } else if i % 11 == 5 {
                10.0
            } else {
                1.0 + (i as f64 * 0.37).sin().abs() * 7.0
            }
        })
        .collect();
    let mut q = Vec::new();
    for i in 0..n {
        q.push((i, i, 4.0 + (i % 3) as f64));
        if i + 1 < n {
            q.push((i, i + 1, -1.0));
            q.push((i + 1, i, -1.0));
        }
    }
    let q = SparseMatrix::from_triplets(n, n, &q).unwrap();
    let mut a = Vec::new();
    for r in 0..me {
        for k in 0..4 {
            let c = (r * 5 + k * 13) % n;
            a.push((r, c, 1.0 + ((r + k) % 3) as f64 * 0.5));
        }
    }
    let a = SparseMatrix::from_triplets(me, n, &a).unwrap();
    let (qd, ad) = (q.to_dense(), a.to_dense());
    let xs = nalgebra::DVector::from_vec(x_star.clone());
    let lambda = nalgebra::DVector::from_fn(me, |r, _| ((r as f64) * 0.7).cos());
    // Bound multipliers: positive on the active bounds only.
    let z_l = nalgebra::DVector::from_fn(n, |i, _| if x_star[i] == 0.0 { 1.5 } else { 0.0 });
    let z_u = nalgebra::DVector::from_fn(n, |i, _| if x_star[i] == 10.0 { 2.5 } else { 0.0 });
    // Stationarity: Q x + c + A^T lambda - z_L + z_U = 0.
    let c = -(&qd * &xs) - ad.transpose() * &lambda + &z_l - &z_u;
    let b = &ad * &xs;
    let f_star = 0.5 * xs.dot(&(&qd * &xs)) + c.dot(&xs);

    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(n, "x");
    prog.add_quadratic_cost(&q, c.as_slice(), 0.0, &x).unwrap();
    prog.add_linear_equality_constraint(&a, b.as_slice(), &x)
        .unwrap();
    prog.add_bounding_box_constraint(0.0, 10.0, &x).unwrap();
    Problem {
        name: "sparse_qp",
        prog,
        x,
        x_star,
        f_star,
        has_equalities: true,
        has_inequalities: false,
    }
}

function!(Hs006Cost, 2, 1, |x, y| {
    let a = x[0] - 1.0;
    y[0] = a * a;
});
function!(Hs006Con, 2, 1, |x, y| {
    y[0] = (x[1] - x[0] * x[0]) * 10.0;
});

/// HS006: x* = (1, 1), f* = 0.
pub fn hs006() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_cost(AutoDiff::new(Hs006Cost), &x).unwrap();
    prog.add_constraint(AutoDiff::new(Hs006Con), 0.0, 0.0, &x)
        .unwrap();
    prog.set_initial_guess(&x, &[-1.2, 1.0]).unwrap();
    Problem {
        name: "hs006",
        prog,
        x,
        x_star: vec![1.0, 1.0],
        f_star: 0.0,
        has_equalities: true,
        has_inequalities: false,
    }
}

function!(Hs007Cost, 2, 1, |x, y| {
    y[0] = (x[0] * x[0] + 1.0).ln() - x[1];
});
function!(Hs007Con, 2, 1, |x, y| {
    let a = x[0] * x[0] + 1.0;
    y[0] = a * a + x[1] * x[1] - 4.0;
});

/// HS007: x* = (0, sqrt 3), f* = -sqrt 3.
pub fn hs007() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(2, "x");
    prog.add_cost(AutoDiff::new(Hs007Cost), &x).unwrap();
    prog.add_constraint(AutoDiff::new(Hs007Con), 0.0, 0.0, &x)
        .unwrap();
    prog.set_initial_guess(&x, &[2.0, 2.0]).unwrap();
    let s3 = 3f64.sqrt();
    Problem {
        name: "hs007",
        prog,
        x,
        x_star: vec![0.0, s3],
        f_star: -s3,
        has_equalities: true,
        has_inequalities: false,
    }
}

/// HS028: min (x0 + x1)^2 + (x1 + x2)^2 s.t. x0 + 2 x1 + 3 x2 = 1;
/// x* = (0.5, -0.5, 0.5), f* = 0. Quadratic cost and linear equality,
/// both structural.
pub fn hs028() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(3, "x");
    // 0.5 x^T Q x with Q = 2 [[1,1,0],[1,2,1],[0,1,1]].
    let q = SparseMatrix::from_triplets(
        3,
        3,
        &[
            (0, 0, 2.0),
            (0, 1, 2.0),
            (1, 0, 2.0),
            (1, 1, 4.0),
            (1, 2, 2.0),
            (2, 1, 2.0),
            (2, 2, 2.0),
        ],
    )
    .unwrap();
    prog.add_quadratic_cost(&q, &[0.0; 3], 0.0, &x).unwrap();
    let a = SparseMatrix::from_triplets(1, 3, &[(0, 0, 1.0), (0, 1, 2.0), (0, 2, 3.0)]).unwrap();
    prog.add_linear_equality_constraint(&a, 1.0, &x).unwrap();
    prog.set_initial_guess(&x, &[-4.0, 1.0, 1.0]).unwrap();
    Problem {
        name: "hs028",
        prog,
        x,
        x_star: vec![0.5, -0.5, 0.5],
        f_star: 0.0,
        has_equalities: true,
        has_inequalities: false,
    }
}

/// HS035: a QP with one linear inequality and x >= 0;
/// x* = (4/3, 7/9, 4/9), f* = 1/9.
pub fn hs035() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(3, "x");
    // 9 - 8x0 - 6x1 - 4x2 + 2x0^2 + 2x1^2 + x2^2 + 2x0x1 + 2x0x2
    let q = SparseMatrix::from_triplets(
        3,
        3,
        &[
            (0, 0, 4.0),
            (1, 1, 4.0),
            (2, 2, 2.0),
            (0, 1, 2.0),
            (1, 0, 2.0),
            (0, 2, 2.0),
            (2, 0, 2.0),
        ],
    )
    .unwrap();
    prog.add_quadratic_cost(&q, &[-8.0, -6.0, -4.0], 9.0, &x)
        .unwrap();
    let a = SparseMatrix::from_triplets(1, 3, &[(0, 0, 1.0), (0, 1, 1.0), (0, 2, 2.0)]).unwrap();
    prog.add_linear_constraint(&a, -INF, 3.0, &x).unwrap();
    prog.add_bounding_box_constraint(0.0, INF, &x).unwrap();
    prog.set_initial_guess(&x, &[0.5, 0.5, 0.5]).unwrap();
    Problem {
        name: "hs035",
        prog,
        x,
        x_star: vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0],
        f_star: 1.0 / 9.0,
        has_equalities: false,
        has_inequalities: true,
    }
}

function!(Hs040Cost, 4, 1, |x, y| {
    y[0] = -(x[0] * x[1] * x[2] * x[3]);
});
function!(Hs040Cons, 4, 3, |x, y| {
    y[0] = x[0] * x[0] * x[0] + x[1] * x[1] - 1.0;
    y[1] = x[0] * x[0] * x[3] - x[2];
    y[2] = x[3] * x[3] - x[1];
});

/// HS040: three nonlinear equalities;
/// x* = (2^-1/3, 2^-1/2, 2^-11/12, 2^-1/4), f* = -0.25.
pub fn hs040() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    prog.add_cost(AutoDiff::new(Hs040Cost), &x).unwrap();
    prog.add_constraint(AutoDiff::new(Hs040Cons), 0.0, 0.0, &x)
        .unwrap();
    prog.set_initial_guess(&x, &[0.8; 4]).unwrap();
    let p = |e: f64| 2f64.powf(e);
    Problem {
        name: "hs040",
        prog,
        x,
        x_star: vec![p(-1.0 / 3.0), p(-0.5), p(-11.0 / 12.0), p(-0.25)],
        f_star: -0.25,
        has_equalities: true,
        has_inequalities: false,
    }
}

/// HS076: a QP with three linear inequalities and x >= 0;
/// x* = (0.2727273, 2.090909, 0, 0.5454545), f* = -4.681818.
pub fn hs076() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(4, "x");
    // x0^2 + 0.5x1^2 + x2^2 + 0.5x3^2 - x0x2 + x2x3 - x0 - 3x1 + x2 - x3
    let q = SparseMatrix::from_triplets(
        4,
        4,
        &[
            (0, 0, 2.0),
            (1, 1, 1.0),
            (2, 2, 2.0),
            (3, 3, 1.0),
            (0, 2, -1.0),
            (2, 0, -1.0),
            (2, 3, 1.0),
            (3, 2, 1.0),
        ],
    )
    .unwrap();
    prog.add_quadratic_cost(&q, &[-1.0, -3.0, 1.0, -1.0], 0.0, &x)
        .unwrap();
    let a = SparseMatrix::from_dense(&nalgebra::DMatrix::from_row_slice(
        3,
        4,
        &[1.0, 2.0, 1.0, 1.0, 3.0, 1.0, 2.0, -1.0, 0.0, 1.0, 4.0, 0.0],
    ))
    .unwrap();
    prog.add_linear_constraint(&a, [-INF, -INF, 1.5], [5.0, 4.0, INF], &x)
        .unwrap();
    prog.add_bounding_box_constraint(0.0, INF, &x).unwrap();
    prog.set_initial_guess(&x, &[0.5; 4]).unwrap();
    Problem {
        name: "hs076",
        prog,
        x,
        x_star: vec![0.272_727_3, 2.090_909, 0.0, 0.545_454_5],
        f_star: -4.681_818_181,
        has_equalities: false,
        has_inequalities: true,
    }
}

function!(Hs100Cost, 7, 1, |x, y| {
    let sq = |v: T| v * v;
    y[0] = sq(x[0] - 10.0)
        + sq(x[1] - 12.0) * 5.0
        + sq(sq(x[2]))
        + sq(x[3] - 11.0) * 3.0
        + sq(x[4]).powi(3) * 10.0
        + sq(x[5]) * 7.0
        + sq(sq(x[6]))
        - x[5] * x[6] * 4.0
        - x[5] * 10.0
        - x[6] * 8.0;
});
function!(Hs100Cons, 7, 4, |x, y| {
    let sq = |v: T| v * v;
    y[0] = -(sq(x[0]) * 2.0) - sq(sq(x[1])) * 3.0 - x[2] - sq(x[3]) * 4.0 - x[4] * 5.0 + 127.0;
    y[1] = -(x[0] * 7.0) - x[1] * 3.0 - sq(x[2]) * 10.0 - x[3] + x[4] + 282.0;
    y[2] = -(x[0] * 23.0) - sq(x[1]) - sq(x[5]) * 6.0 + x[6] * 8.0 + 196.0;
    y[3] = -(sq(x[0]) * 4.0) - sq(x[1]) + x[0] * x[1] * 3.0 - sq(x[2]) * 2.0 - x[5] * 5.0
        + x[6] * 11.0;
});

/// HS100: four nonlinear inequalities in 7 variables; f* = 680.6300573.
pub fn hs100() -> Problem {
    let mut prog = MathematicalProgram::new();
    let x = prog.new_continuous_variables(7, "x");
    prog.add_cost(AutoDiff::new(Hs100Cost), &x).unwrap();
    prog.add_constraint(AutoDiff::new(Hs100Cons), 0.0, INF, &x)
        .unwrap();
    prog.set_initial_guess(&x, &[1.0, 2.0, 0.0, 4.0, 0.0, 1.0, 1.0])
        .unwrap();
    Problem {
        name: "hs100",
        prog,
        x,
        x_star: vec![
            2.330_499,
            1.951_372,
            -0.477_541_4,
            4.365_726,
            -0.624_487_0,
            1.038_131,
            1.594_227,
        ],
        f_star: 680.630_057_3,
        has_equalities: false,
        has_inequalities: true,
    }
}

/// Every problem of the suite.
pub fn all() -> Vec<Problem> {
    vec![
        hs071(),
        hs071_handwritten(),
        rosenbrock(),
        rosenbrock_disk(),
        sparse_qp(),
        hs006(),
        hs007(),
        hs028(),
        hs035(),
        hs040(),
        hs076(),
        hs100(),
    ]
}
