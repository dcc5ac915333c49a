//! The program of `docs/tutorial.md`: a custom trajectory problem built with
//! the `program` API, step by step. Every code block of the tutorial is a
//! region of this file between `// ANCHOR: name` and `// ANCHOR_END: name`
//! (a test checks that they match), and the test suite runs `main`.
//!
//! A round robot of radius 0.2 m drives like a unicycle (it can only move
//! where it points) from (0, 0) to (4, 0) in 25 knots, around a disc
//! obstacle that the straight line crosses.
//!
//! Run: `cargo run --release --example tutorial`.

// ANCHOR: imports
use mott_program::{
    AutoDiff, DifferentiableFunction, IpoptSolver, MathematicalProgram, Scalar, SparseMatrix,
    Variables,
};
// ANCHOR_END: imports

// ANCHOR: problem
/// Knots of the trajectory (`t = 0 .. KNOTS - 1`).
const KNOTS: usize = 25;
/// The configuration of a knot: `[x, y, heading]`.
const START: [f64; 3] = [0.0, 0.0, 0.0];
const GOAL: [f64; 3] = [4.0, 0.0, 0.0];
/// Largest change per knot of x and y (m) and of the heading (rad).
const DLIN: f64 = 0.3;
const DANG: f64 = 0.4;
/// The robot's radius and the obstacle, a disc (m).
const ROBOT_RADIUS: f64 = 0.2;
const OBSTACLE_CENTER: [f64; 2] = [2.0, 0.1];
const OBSTACLE_RADIUS: f64 = 0.6;
// ANCHOR_END: problem

// ANCHOR: obstacle
/// Squared distance from the robot's centre to the obstacle's centre, for
/// one knot: inputs `[x, y]`, one output. Written once over a generic
/// scalar, so the program differentiates it exactly (first and second
/// derivatives) with dual numbers.
struct DiscClearance {
    center: [f64; 2],
}

impl DifferentiableFunction for DiscClearance {
    fn num_inputs(&self) -> usize {
        2
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
        let dx = x[0] - self.center[0];
        let dy = x[1] - self.center[1];
        y[0] = dx * dx + dy * dy;
    }
}
// ANCHOR_END: obstacle

// ANCHOR: unicycle
/// The unicycle couples two knots: the step from knot t to knot t + 1 is
/// along the heading of knot t. Inputs `[x_t, y_t, heading_t, x_t+1,
/// y_t+1]`, one output that must be zero:
/// `(x_t+1 - x_t) sin(heading_t) - (y_t+1 - y_t) cos(heading_t)`.
struct Unicycle;

impl DifferentiableFunction for Unicycle {
    fn num_inputs(&self) -> usize {
        5
    }
    fn num_outputs(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, x: &[T], y: &mut [T]) {
        let (dx, dy) = (x[3] - x[0], x[4] - x[1]);
        y[0] = dx * x[2].sin() - dy * x[2].cos();
    }
}
// ANCHOR_END: unicycle

/// Build the program, solve it with Ipopt, check the result (public so
/// that the test suite can run it).
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    // ANCHOR: variables
    let mut prog = MathematicalProgram::new();
    // one row per knot: q(t, 0) = x, q(t, 1) = y, q(t, 2) = heading
    let q = prog.new_continuous_variables_matrix(KNOTS, 3, "q");
    // ANCHOR_END: variables

    // ANCHOR: boundary
    // the first and the last knot are fixed: a box with equal bounds
    prog.add_bounding_box_constraint(START, START, &q.row(0))?;
    prog.add_bounding_box_constraint(GOAL, GOAL, &q.row(KNOTS - 1))?;
    // ANCHOR_END: boundary

    // ANCHOR: cost
    // sum over knots of |q_t - q_goal|^2 = 0.5 q^T (2 I) q - 2 q_goal^T q + |q_goal|^2
    let two_i = SparseMatrix::from_triplets(3, 3, &[(0, 0, 2.0), (1, 1, 2.0), (2, 2, 2.0)])?;
    let b: Vec<f64> = GOAL.iter().map(|g| -2.0 * g).collect();
    let c: f64 = GOAL.iter().map(|g| g * g).sum();
    for t in 0..KNOTS {
        prog.add_quadratic_cost(&two_i, &b, c, &q.row(t))?;
    }
    // ANCHOR_END: cost

    // ANCHOR: smooth
    // a little smoothness: w |q_t+1 - q_t|^2 per step, a quadratic cost over
    // the six variables [q_t, q_t+1] with Q = 2 w [[I, -I], [-I, I]]
    let w = 0.5;
    let mut triplets = Vec::new();
    for k in 0..3 {
        triplets.extend([(k, k, 2.0 * w), (k + 3, k + 3, 2.0 * w)]);
        triplets.extend([(k, k + 3, -2.0 * w), (k + 3, k, -2.0 * w)]);
    }
    let smooth = SparseMatrix::from_triplets(6, 6, &triplets)?;
    for t in 0..KNOTS - 1 {
        let pair = Variables::concat(&[&q.row(t), &q.row(t + 1)]);
        prog.add_quadratic_cost(&smooth, &[0.0; 6], 0.0, &pair)?;
    }
    // ANCHOR_END: smooth

    // ANCHOR: velocity
    // -d <= q_t+1 - q_t <= d, as one sparse linear constraint per step over
    // the six variables [q_t, q_t+1]
    let step = SparseMatrix::from_triplets(
        3,
        6,
        &[
            (0, 0, -1.0),
            (0, 3, 1.0),
            (1, 1, -1.0),
            (1, 4, 1.0),
            (2, 2, -1.0),
            (2, 5, 1.0),
        ],
    )?;
    let limit = [DLIN, DLIN, DANG];
    let minus_limit = limit.map(|d| -d);
    for t in 0..KNOTS - 1 {
        let pair = Variables::concat(&[&q.row(t), &q.row(t + 1)]);
        let binding = prog.add_linear_constraint(&step, minus_limit, limit, &pair)?;
        prog.set_description(&binding, format!("velocity limit {t}"))?;
    }
    // ANCHOR_END: velocity

    // ANCHOR: bind-obstacle
    // |p_t - c|^2 >= (R + r)^2 at every knot
    let keep_out = (OBSTACLE_RADIUS + ROBOT_RADIUS).powi(2);
    for t in 0..KNOTS {
        let xy = q.row(t).head(2);
        let f = AutoDiff::new(DiscClearance {
            center: OBSTACLE_CENTER,
        });
        let binding = prog.add_constraint(f, [keep_out], [f64::INFINITY], &xy)?;
        prog.set_description(&binding, format!("clear of the disc at knot {t}"))?;
    }
    // ANCHOR_END: bind-obstacle

    // ANCHOR: bind-unicycle
    for t in 0..KNOTS - 1 {
        let vars = Variables::concat(&[&q.row(t), &q.row(t + 1).head(2)]);
        let binding = prog.add_constraint(AutoDiff::new(Unicycle), [0.0], [0.0], &vars)?;
        prog.set_description(&binding, format!("unicycle step {t}"))?;
    }
    // ANCHOR_END: bind-unicycle

    // ANCHOR: guess
    // the straight line from start to goal: it crosses the obstacle, the
    // solver has to find the way around
    for t in 0..KNOTS {
        let s = t as f64 / (KNOTS - 1) as f64;
        let guess: Vec<f64> = (0..3)
            .map(|k| START[k] + s * (GOAL[k] - START[k]))
            .collect();
        prog.set_initial_guess(&q.row(t), &guess)?;
    }
    // ANCHOR_END: guess

    // ANCHOR: solve
    let solver = IpoptSolver::new();
    let result = solver.solve_with_callback(&prog, &mut |info| {
        if info.iteration % 10 == 0 {
            println!(
                "iter {:>3}  objective {:>10.4}  infeasibility {:.1e}",
                info.iteration, info.objective, info.primal_infeasibility
            );
        }
        true // keep going; false stops the solve
    })?;
    println!(
        "{} after {} iterations, {:.1} ms, cost {:.4}",
        result.solution_result(),
        result.details().iterations,
        result.details().wall_time.as_secs_f64() * 1e3,
        result.optimal_cost()
    );
    if !result.is_success() {
        return Err(format!(
            "not solved: {}",
            result.failure_reason().unwrap_or_default()
        )
        .into());
    }
    // ANCHOR_END: solve

    // ANCHOR: check
    // the solution as a KNOTS x 3 matrix; every constraint holds to 1e-6
    let traj = result.get_solution_matrix(&q);
    let violated = result.infeasible_constraints(1e-6);
    assert!(violated.is_empty(), "violated: {violated:?}");
    let mut closest = f64::INFINITY;
    for t in 0..KNOTS {
        let (x, y) = (traj[(t, 0)], traj[(t, 1)]);
        let gap =
            (x - OBSTACLE_CENTER[0]).hypot(y - OBSTACLE_CENTER[1]) - OBSTACLE_RADIUS - ROBOT_RADIUS;
        closest = closest.min(gap);
        println!(
            "t {t:>2}  x {x:>6.3}  y {y:>6.3}  heading {:>6.3}  clearance {gap:>6.3}",
            traj[(t, 2)]
        );
    }
    assert!(closest > -1e-6, "the robot touches the obstacle: {closest}");
    println!("closest approach to the obstacle: {closest:.4} m");
    // ANCHOR_END: check
    Ok(())
}
