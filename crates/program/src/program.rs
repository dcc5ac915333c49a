//! [`MathematicalProgram`]: decision variables, costs and constraints.
//!
//! A program is
//!
//! ```text
//!   minimize    sum_c cost_c(x_c)
//!   subject to  lb_k <= g_k(x_k) <= ub_k   for every constraint binding k
//! ```
//!
//! where every cost and constraint is *bound* to its own list of variables
//! `x_c`, `x_k` (a binding). Linear and quadratic terms are stored as
//! coefficients and differentiated structurally; generic terms are
//! [`Evaluator`]s (hand-written, or [`crate::AutoDiff`] for a function
//! written once over a generic scalar). Bounding-box constraints become the
//! variable bounds the solvers see.

use crate::error::ProgramError;
use crate::evaluator::{EvalError, Evaluator};
use crate::solvers::{OptionValue, SolverId, SolverOptions};
use crate::sparse::SparseMatrix;
use crate::variables::{MatrixVariables, ProgramId, Variable, Variables};
use nalgebra::DVector;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_PROGRAM_ID: AtomicU64 = AtomicU64::new(1);

/// Whether a binding is a cost or a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BindingKind {
    /// A term of the objective.
    Cost,
    /// A (vector) constraint.
    Constraint,
}

/// A handle to a cost or constraint added to a program (Drake's
/// `Binding<...>`). Use it to name the binding, to read its dual values
/// from a result, or to evaluate it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Binding {
    pub(crate) kind: BindingKind,
    pub(crate) index: usize,
    pub(crate) program: ProgramId,
}

impl Binding {
    /// Cost or constraint.
    pub fn kind(&self) -> BindingKind {
        self.kind
    }
    /// Position among the program's costs (or constraints).
    pub fn index(&self) -> usize {
        self.index
    }
}

/// Bounds given either as one value for every row or as one value per row.
pub trait BoundArg {
    /// The bounds for `n` rows, or the number of values given when that is
    /// not `n`.
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize>;
}

impl BoundArg for f64 {
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize> {
        Ok(vec![*self; n])
    }
}

impl BoundArg for [f64] {
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize> {
        if self.len() == n {
            Ok(self.to_vec())
        } else {
            Err(self.len())
        }
    }
}

impl<const N: usize> BoundArg for [f64; N] {
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize> {
        self.as_slice().to_bounds(n)
    }
}

impl BoundArg for Vec<f64> {
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize> {
        self.as_slice().to_bounds(n)
    }
}

impl BoundArg for DVector<f64> {
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize> {
        self.as_slice().to_bounds(n)
    }
}

impl<B: BoundArg + ?Sized> BoundArg for &B {
    fn to_bounds(&self, n: usize) -> Result<Vec<f64>, usize> {
        (**self).to_bounds(n)
    }
}

/// The terms of a cost, in the binding's local variable indices.
#[derive(Clone)]
pub(crate) enum CostTerm {
    /// `a^T x + b`.
    Linear { a: Vec<f64>, b: f64 },
    /// `0.5 x^T Q x + b^T x + c`, `Q` as its lower triangle.
    Quadratic {
        q_lower: Vec<(usize, usize, f64)>,
        b: Vec<f64>,
        c: f64,
    },
    /// A scalar evaluator.
    Generic(Arc<dyn Evaluator>),
}

/// The terms of a constraint, in the binding's local variable indices.
#[derive(Clone)]
pub(crate) enum ConstraintTerm {
    /// `lb <= x <= ub`.
    BoundingBox,
    /// `lb <= A x <= ub`.
    Linear { a: SparseMatrix },
    /// `lb <= f(x) <= ub`.
    Generic(Arc<dyn Evaluator>),
}

#[derive(Clone)]
pub(crate) struct Cost {
    pub(crate) vars: Vec<usize>,
    pub(crate) term: CostTerm,
    pub(crate) name: String,
}

#[derive(Clone)]
pub(crate) struct Constraint {
    pub(crate) vars: Vec<usize>,
    pub(crate) term: ConstraintTerm,
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) name: String,
}

impl Constraint {
    /// Number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.lower.len()
    }
}

/// A nonlinear program: decision variables, costs, constraints, an initial
/// guess and solver options. The Rust counterpart of Drake's
/// `MathematicalProgram`.
///
/// ```
/// use mott_program::{MathematicalProgram, IpoptSolver, Solver, SparseMatrix};
/// // minimize (x0 - 1)^2 + (x1 - 2)^2  subject to  x0 + x1 = 1
/// let mut prog = MathematicalProgram::new();
/// let x = prog.new_continuous_variables(2, "x");
/// let q = SparseMatrix::from_triplets(2, 2, &[(0, 0, 2.0), (1, 1, 2.0)]).unwrap();
/// prog.add_quadratic_cost(&q, &[-2.0, -4.0], 5.0, &x).unwrap();
/// let a = SparseMatrix::from_triplets(1, 2, &[(0, 0, 1.0), (0, 1, 1.0)]).unwrap();
/// prog.add_linear_equality_constraint(&a, &[1.0], &x).unwrap();
/// let result = IpoptSolver::new().solve(&prog).unwrap();
/// assert!(result.is_success());
/// let xs = result.get_solution(&x);
/// assert!((xs[0] - 0.0).abs() < 1e-6 && (xs[1] - 1.0).abs() < 1e-6);
/// ```
#[derive(Clone)]
pub struct MathematicalProgram {
    id: ProgramId,
    var_names: Vec<String>,
    initial_guess: Vec<f64>,
    pub(crate) costs: Vec<Cost>,
    pub(crate) constraints: Vec<Constraint>,
    options: SolverOptions,
    parallel_evaluation: bool,
}

impl Default for MathematicalProgram {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for MathematicalProgram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MathematicalProgram")
            .field("num_vars", &self.num_vars())
            .field(
                "costs",
                &self
                    .costs
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>(),
            )
            .field(
                "constraints",
                &self
                    .constraints
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl MathematicalProgram {
    /// An empty program.
    pub fn new() -> Self {
        Self {
            id: ProgramId(NEXT_PROGRAM_ID.fetch_add(1, Ordering::Relaxed)),
            var_names: Vec::new(),
            initial_guess: Vec::new(),
            costs: Vec::new(),
            constraints: Vec::new(),
            options: SolverOptions::default(),
            parallel_evaluation: true,
        }
    }

    // ----- variables -----------------------------------------------------

    /// Adds `n` continuous variables named `name(0)` .. `name(n-1)`.
    pub fn new_continuous_variables(&mut self, n: usize, name: &str) -> Variables {
        (0..n)
            .map(|i| self.push_variable(format!("{name}({i})")))
            .collect()
    }

    /// Adds a `rows x cols` matrix of variables named `name(r,c)`.
    pub fn new_continuous_variables_matrix(
        &mut self,
        rows: usize,
        cols: usize,
        name: &str,
    ) -> MatrixVariables {
        let vars = (0..rows * cols)
            .map(|k| self.push_variable(format!("{name}({},{})", k / cols, k % cols)))
            .collect();
        MatrixVariables::new(rows, cols, vars)
    }

    fn push_variable(&mut self, name: String) -> Variable {
        let v = Variable {
            index: self.var_names.len(),
            program: self.id,
        };
        self.var_names.push(name);
        self.initial_guess.push(f64::NAN);
        v
    }

    /// Number of decision variables.
    pub fn num_vars(&self) -> usize {
        self.var_names.len()
    }

    /// All decision variables, in order.
    pub fn decision_variables(&self) -> Variables {
        (0..self.num_vars())
            .map(|index| Variable {
                index,
                program: self.id,
            })
            .collect()
    }

    /// The name of a variable (`x(3)`, `q(1,2)`), or `"<foreign>"` for a
    /// variable of another program.
    pub fn variable_name(&self, v: Variable) -> &str {
        if v.program == self.id {
            &self.var_names[v.index]
        } else {
            "<foreign>"
        }
    }

    /// Total number of constraint rows, bounding boxes excluded.
    pub fn num_constraint_rows(&self) -> usize {
        self.constraints
            .iter()
            .filter(|c| !matches!(c.term, ConstraintTerm::BoundingBox))
            .map(Constraint::rows)
            .sum()
    }

    // ----- costs -----------------------------------------------------------

    /// Adds the cost `a^T vars + b`.
    pub fn add_linear_cost(
        &mut self,
        a: &[f64],
        b: f64,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let name = self.default_name(BindingKind::Cost, "linear cost");
        let vars = self.check_vars(&name, vars)?;
        check_len(&name, "linear coefficients", vars.len(), a.len())?;
        check_finite(&name, "linear coefficient", a)?;
        check_finite(&name, "constant term", &[b])?;
        Ok(self.push_cost(Cost {
            vars,
            term: CostTerm::Linear { a: a.to_vec(), b },
            name,
        }))
    }

    /// Adds the cost `0.5 x^T Q x + b^T x + c` over `vars`. `Q` is
    /// symmetrized (`(Q + Q^T) / 2`) and kept sparse.
    pub fn add_quadratic_cost(
        &mut self,
        q: &SparseMatrix,
        b: &[f64],
        c: f64,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let name = self.default_name(BindingKind::Cost, "quadratic cost");
        let vars = self.check_vars(&name, vars)?;
        let n = vars.len();
        if q.rows() != n || q.cols() != n {
            return Err(ProgramError::InvalidData {
                binding: name,
                reason: format!("Q is {}x{}, expected {n}x{n}", q.rows(), q.cols()),
            });
        }
        check_len(&name, "linear coefficients", n, b.len())?;
        check_finite(&name, "linear coefficient", b)?;
        check_finite(&name, "constant term", &[c])?;
        let term = CostTerm::Quadratic {
            q_lower: q.symmetric_lower(),
            b: b.to_vec(),
            c,
        };
        Ok(self.push_cost(Cost { vars, term, name }))
    }

    /// Adds a generic scalar cost: an evaluator with one output, either
    /// hand-written or [`crate::AutoDiff`].
    pub fn add_cost<E: Evaluator + 'static>(
        &mut self,
        f: E,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        self.add_cost_shared(Arc::new(f), vars)
    }

    /// Like [`MathematicalProgram::add_cost`], for an evaluator shared with
    /// other bindings.
    pub fn add_cost_shared(
        &mut self,
        f: Arc<dyn Evaluator>,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let name = self.default_name(BindingKind::Cost, "cost");
        let vars = self.check_vars(&name, vars)?;
        check_len(&name, "outputs of a cost", 1, f.num_outputs())?;
        check_evaluator(&name, f.as_ref(), vars.len())?;
        Ok(self.push_cost(Cost {
            vars,
            term: CostTerm::Generic(f),
            name,
        }))
    }

    // ----- constraints -------------------------------------------------------

    /// Adds `lb <= vars <= ub` (bounds may be infinite). These become the
    /// variable bounds the solver sees; several boxes on one variable
    /// intersect.
    pub fn add_bounding_box_constraint(
        &mut self,
        lb: impl BoundArg,
        ub: impl BoundArg,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let name = self.default_name(BindingKind::Constraint, "bounding box");
        let vars = self.check_vars(&name, vars)?;
        let (lower, upper) = bounds(&name, &lb, &ub, vars.len())?;
        Ok(self.push_constraint(Constraint {
            vars,
            term: ConstraintTerm::BoundingBox,
            lower,
            upper,
            name,
        }))
    }

    /// Adds `lb <= A vars <= ub` with a sparse `A`.
    pub fn add_linear_constraint(
        &mut self,
        a: &SparseMatrix,
        lb: impl BoundArg,
        ub: impl BoundArg,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let name = self.default_name(BindingKind::Constraint, "linear constraint");
        let vars = self.check_vars(&name, vars)?;
        check_len(&name, "columns of A", vars.len(), a.cols())?;
        let (lower, upper) = bounds(&name, &lb, &ub, a.rows())?;
        let term = ConstraintTerm::Linear { a: a.clone() };
        Ok(self.push_constraint(Constraint {
            vars,
            term,
            lower,
            upper,
            name,
        }))
    }

    /// Adds `A vars = b` with a sparse `A`.
    pub fn add_linear_equality_constraint(
        &mut self,
        a: &SparseMatrix,
        b: impl BoundArg,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let binding = self.add_linear_constraint(a, &b, &b, vars)?;
        let name = self.default_name_at(BindingKind::Constraint, "linear equality", binding.index);
        self.constraints[binding.index].name = name;
        Ok(binding)
    }

    /// Adds `lb <= f(vars) <= ub` for a generic vector function (equality
    /// where `lb == ub`): a hand-written [`Evaluator`] or
    /// [`crate::AutoDiff`].
    pub fn add_constraint<E: Evaluator + 'static>(
        &mut self,
        f: E,
        lb: impl BoundArg,
        ub: impl BoundArg,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        self.add_constraint_shared(Arc::new(f), lb, ub, vars)
    }

    /// Like [`MathematicalProgram::add_constraint`], for an evaluator shared
    /// with other bindings.
    pub fn add_constraint_shared(
        &mut self,
        f: Arc<dyn Evaluator>,
        lb: impl BoundArg,
        ub: impl BoundArg,
        vars: &Variables,
    ) -> Result<Binding, ProgramError> {
        let name = self.default_name(BindingKind::Constraint, "constraint");
        let vars = self.check_vars(&name, vars)?;
        check_evaluator(&name, f.as_ref(), vars.len())?;
        let (lower, upper) = bounds(&name, &lb, &ub, f.num_outputs())?;
        Ok(self.push_constraint(Constraint {
            vars,
            term: ConstraintTerm::Generic(f),
            lower,
            upper,
            name,
        }))
    }

    // ----- names -----------------------------------------------------------

    /// Names a binding; the name appears in reports and errors.
    pub fn set_description(
        &mut self,
        binding: &Binding,
        name: impl Into<String>,
    ) -> Result<(), ProgramError> {
        self.check_binding(binding)?;
        let name = name.into();
        match binding.kind {
            BindingKind::Cost => self.costs[binding.index].name = name,
            BindingKind::Constraint => self.constraints[binding.index].name = name,
        }
        Ok(())
    }

    /// The name of a binding.
    pub fn description(&self, binding: &Binding) -> Result<&str, ProgramError> {
        self.check_binding(binding)?;
        Ok(match binding.kind {
            BindingKind::Cost => &self.costs[binding.index].name,
            BindingKind::Constraint => &self.constraints[binding.index].name,
        })
    }

    /// Handles to every cost, in the order they were added.
    pub fn costs(&self) -> Vec<Binding> {
        (0..self.costs.len())
            .map(|index| Binding {
                kind: BindingKind::Cost,
                index,
                program: self.id,
            })
            .collect()
    }

    /// Handles to every constraint, in the order they were added.
    pub fn constraints(&self) -> Vec<Binding> {
        (0..self.constraints.len())
            .map(|index| Binding {
                kind: BindingKind::Constraint,
                index,
                program: self.id,
            })
            .collect()
    }

    /// The variables a binding is bound to.
    pub fn binding_variables(&self, binding: &Binding) -> Result<Variables, ProgramError> {
        self.check_binding(binding)?;
        let vars = match binding.kind {
            BindingKind::Cost => &self.costs[binding.index].vars,
            BindingKind::Constraint => &self.constraints[binding.index].vars,
        };
        Ok(vars
            .iter()
            .map(|&index| Variable {
                index,
                program: self.id,
            })
            .collect())
    }

    /// The lower and upper bounds of a constraint binding's rows.
    pub fn constraint_bounds(&self, binding: &Binding) -> Result<(&[f64], &[f64]), ProgramError> {
        self.check_binding(binding)?;
        if binding.kind != BindingKind::Constraint {
            return Err(ProgramError::UnknownBinding {
                index: binding.index,
            });
        }
        let c = &self.constraints[binding.index];
        Ok((&c.lower, &c.upper))
    }

    /// Replaces the bounds of a constraint binding (Drake's
    /// `UpdateLowerBound` / `set_bounds`), for example to tighten a margin
    /// between solves. The bounds are validated like those of an add.
    pub fn update_constraint_bounds(
        &mut self,
        binding: &Binding,
        lb: impl BoundArg,
        ub: impl BoundArg,
    ) -> Result<(), ProgramError> {
        self.check_binding(binding)?;
        if binding.kind != BindingKind::Constraint {
            return Err(ProgramError::UnknownBinding {
                index: binding.index,
            });
        }
        let c = &self.constraints[binding.index];
        let (lower, upper) = bounds(&c.name, &lb, &ub, c.rows())?;
        let c = &mut self.constraints[binding.index];
        c.lower = lower;
        c.upper = upper;
        Ok(())
    }

    // ----- initial guess and options --------------------------------------

    /// Sets the initial guess of `vars`. Variables without a guess start at
    /// zero, moved into their bounds.
    pub fn set_initial_guess(
        &mut self,
        vars: &Variables,
        values: &[f64],
    ) -> Result<(), ProgramError> {
        let name = "initial guess".to_owned();
        let idx = self.check_vars(&name, vars)?;
        check_len(&name, "values", idx.len(), values.len())?;
        for (k, (&i, &v)) in idx.iter().zip(values).enumerate() {
            if !v.is_finite() {
                return Err(ProgramError::NonFinite {
                    binding: name,
                    what: "initial guess",
                    index: k,
                });
            }
            self.initial_guess[i] = v;
        }
        Ok(())
    }

    /// The initial guess of every variable (`NaN` where none was set).
    pub fn initial_guess(&self) -> &[f64] {
        &self.initial_guess
    }

    /// Sets an option of one solver, by the solver's own name for it
    /// (Ipopt: `"tol"`, `"max_iter"`, `"mu_strategy"`, ...; NLopt:
    /// `"xtol_rel"`, `"maxeval"`, ...). Applied over the solver's settings.
    pub fn set_solver_option(
        &mut self,
        solver: SolverId,
        name: &str,
        value: impl Into<OptionValue>,
    ) {
        self.options.set(solver, name, value.into());
    }

    /// The options set for a solver, in the order they were set.
    pub fn solver_options(&self, solver: SolverId) -> &[(String, OptionValue)] {
        self.options.get(solver)
    }

    /// Lets the solvers evaluate the constraint bindings on two threads
    /// (the default: `true`): the calling thread and the evaluations' own
    /// second thread, shared by every solve of the process and kept awake
    /// while evaluations are handed to it. The values are bitwise those of
    /// a sequential evaluation (each binding writes its own buffer and the
    /// global sums are taken in binding order), so this changes speed
    /// only. Programs with little work per evaluation are evaluated
    /// sequentially anyway (see [`crate::assembly`]); so is every program
    /// on a one-core machine or with `RAYON_NUM_THREADS=1`.
    pub fn set_parallel_evaluation(&mut self, on: bool) {
        self.parallel_evaluation = on;
    }

    /// Whether the constraint bindings may be evaluated on two threads
    /// ([`MathematicalProgram::set_parallel_evaluation`]).
    pub fn parallel_evaluation(&self) -> bool {
        self.parallel_evaluation
    }

    // ----- evaluation --------------------------------------------------------

    /// The name of the first binding (the costs first) whose evaluator
    /// has no second derivatives ([`Evaluator::hessian_sparsity`] is
    /// `None`), if any.
    pub(crate) fn first_without_hessian(&self) -> Option<&str> {
        let costs = self.costs.iter().filter_map(|c| match &c.term {
            CostTerm::Generic(f) => Some((f, c.name.as_str())),
            _ => None,
        });
        let constraints = self.constraints.iter().filter_map(|c| match &c.term {
            ConstraintTerm::Generic(f) => Some((f, c.name.as_str())),
            _ => None,
        });
        costs
            .chain(constraints)
            .find(|(f, _)| f.hessian_sparsity().is_none())
            .map(|(_, name)| name)
    }

    /// Evaluates a binding at a full decision vector `x` (for a cost: its
    /// value; for a constraint: its rows).
    pub fn evaluate_binding(&self, binding: &Binding, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.check_binding(binding)
            .map_err(|e| EvalError::new(e.to_string()))?;
        if x.len() != self.num_vars() {
            return Err(EvalError::new(format!(
                "x has {} entries, the program {}",
                x.len(),
                self.num_vars()
            )));
        }
        match binding.kind {
            BindingKind::Cost => {
                let c = &self.costs[binding.index];
                let xl: Vec<f64> = c.vars.iter().map(|&i| x[i]).collect();
                Ok(vec![eval_cost_term(&c.term, &xl)?])
            }
            BindingKind::Constraint => {
                let c = &self.constraints[binding.index];
                let xl: Vec<f64> = c.vars.iter().map(|&i| x[i]).collect();
                let mut y = vec![0.0; c.rows()];
                eval_constraint_term(&c.term, &xl, &mut y)?;
                Ok(y)
            }
        }
    }

    // ----- internals ---------------------------------------------------------

    pub(crate) fn id(&self) -> ProgramId {
        self.id
    }

    fn default_name(&self, kind: BindingKind, what: &str) -> String {
        let index = match kind {
            BindingKind::Cost => self.costs.len(),
            BindingKind::Constraint => self.constraints.len(),
        };
        self.default_name_at(kind, what, index)
    }

    fn default_name_at(&self, _kind: BindingKind, what: &str, index: usize) -> String {
        format!("{what} #{index}")
    }

    fn check_vars(&self, binding: &str, vars: &Variables) -> Result<Vec<usize>, ProgramError> {
        vars.iter()
            .map(|v| {
                if v.program == self.id && v.index < self.num_vars() {
                    Ok(v.index)
                } else {
                    Err(ProgramError::ForeignVariable {
                        binding: binding.to_owned(),
                        index: v.index,
                    })
                }
            })
            .collect()
    }

    fn check_binding(&self, b: &Binding) -> Result<(), ProgramError> {
        let len = match b.kind {
            BindingKind::Cost => self.costs.len(),
            BindingKind::Constraint => self.constraints.len(),
        };
        if b.program != self.id || b.index >= len {
            return Err(ProgramError::UnknownBinding { index: b.index });
        }
        Ok(())
    }

    fn push_cost(&mut self, c: Cost) -> Binding {
        self.costs.push(c);
        Binding {
            kind: BindingKind::Cost,
            index: self.costs.len() - 1,
            program: self.id,
        }
    }

    fn push_constraint(&mut self, c: Constraint) -> Binding {
        self.constraints.push(c);
        Binding {
            kind: BindingKind::Constraint,
            index: self.constraints.len() - 1,
            program: self.id,
        }
    }
}

/// Value of a cost term at its local variables.
pub(crate) fn eval_cost_term(term: &CostTerm, x: &[f64]) -> Result<f64, EvalError> {
    Ok(match term {
        CostTerm::Linear { a, b } => a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>() + b,
        CostTerm::Quadratic { q_lower, b, c } => {
            let mut v = *c + b.iter().zip(x).map(|(b, x)| b * x).sum::<f64>();
            for &(i, j, q) in q_lower {
                v += if i == j {
                    0.5 * q * x[i] * x[i]
                } else {
                    q * x[i] * x[j]
                };
            }
            v
        }
        CostTerm::Generic(f) => {
            let mut y = [0.0];
            f.eval(x, &mut y)?;
            y[0]
        }
    })
}

/// Rows of a constraint term at its local variables.
pub(crate) fn eval_constraint_term(
    term: &ConstraintTerm,
    x: &[f64],
    y: &mut [f64],
) -> Result<(), EvalError> {
    match term {
        ConstraintTerm::BoundingBox => y.copy_from_slice(x),
        ConstraintTerm::Linear { a } => {
            y.iter_mut().for_each(|v| *v = 0.0);
            for &(r, c, v) in a.entries() {
                y[r] += v * x[c];
            }
        }
        ConstraintTerm::Generic(f) => f.eval(x, y)?,
    }
    Ok(())
}

fn check_len(
    binding: &str,
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ProgramError> {
    if expected == found {
        Ok(())
    } else {
        Err(ProgramError::DimensionMismatch {
            binding: binding.to_owned(),
            what,
            expected,
            found,
        })
    }
}

fn check_finite(binding: &str, what: &'static str, v: &[f64]) -> Result<(), ProgramError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(ProgramError::NonFinite {
            binding: binding.to_owned(),
            what,
            index,
        }),
    }
}

fn bounds(
    binding: &str,
    lb: &impl BoundArg,
    ub: &impl BoundArg,
    n: usize,
) -> Result<(Vec<f64>, Vec<f64>), ProgramError> {
    let lower = lb
        .to_bounds(n)
        .map_err(|found| ProgramError::DimensionMismatch {
            binding: binding.to_owned(),
            what: "lower bound",
            expected: n,
            found,
        })?;
    let upper = ub
        .to_bounds(n)
        .map_err(|found| ProgramError::DimensionMismatch {
            binding: binding.to_owned(),
            what: "upper bound",
            expected: n,
            found,
        })?;
    for (row, (&l, &u)) in lower.iter().zip(&upper).enumerate() {
        if l.is_nan() {
            return Err(ProgramError::NonFinite {
                binding: binding.to_owned(),
                what: "lower bound",
                index: row,
            });
        }
        if u.is_nan() {
            return Err(ProgramError::NonFinite {
                binding: binding.to_owned(),
                what: "upper bound",
                index: row,
            });
        }
        if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
            return Err(ProgramError::InvertedBounds {
                binding: binding.to_owned(),
                row,
                lower: l,
                upper: u,
            });
        }
    }
    Ok((lower, upper))
}

/// Validates an evaluator's sizes and declared patterns.
fn check_evaluator(binding: &str, f: &dyn Evaluator, nvars: usize) -> Result<(), ProgramError> {
    check_len(binding, "variables", f.num_inputs(), nvars)?;
    let (m, n) = (f.num_outputs(), f.num_inputs());
    let invalid = |which: &'static str, reason: String| ProgramError::InvalidSparsity {
        binding: binding.to_owned(),
        which,
        reason,
    };
    let mut jac = f.jacobian_sparsity();
    if let Some(&(r, c)) = jac.iter().find(|&&(r, c)| r >= m || c >= n) {
        return Err(invalid(
            "Jacobian",
            format!("entry ({r}, {c}) is outside {m}x{n}"),
        ));
    }
    jac.sort_unstable();
    if let Some(w) = jac.windows(2).find(|w| w[0] == w[1]) {
        return Err(invalid(
            "Jacobian",
            format!("entry {:?} appears twice", w[0]),
        ));
    }
    if let Some(mut hess) = f.hessian_sparsity() {
        if let Some(&(r, c)) = hess.iter().find(|&&(r, c)| r >= n || c >= n) {
            return Err(invalid(
                "Hessian",
                format!("entry ({r}, {c}) is outside {n}x{n}"),
            ));
        }
        if let Some(&(r, c)) = hess.iter().find(|&&(r, c)| r < c) {
            return Err(invalid(
                "Hessian",
                format!("entry ({r}, {c}) is above the diagonal (give the lower triangle)"),
            ));
        }
        hess.sort_unstable();
        if let Some(w) = hess.windows(2).find(|w| w[0] == w[1]) {
            return Err(invalid(
                "Hessian",
                format!("entry {:?} appears twice", w[0]),
            ));
        }
    }
    Ok(())
}
