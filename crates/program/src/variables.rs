//! Decision variables: handles to scalar unknowns of a program, in vector
//! and matrix blocks.
//!
//! A [`Variable`] is a cheap copyable handle (an index plus the identity of
//! its program). [`Variables`] is an ordered list of handles, what Drake
//! calls a `VectorXDecisionVariable`: it can be indexed, sliced and
//! concatenated to bind a cost or constraint to any subset of unknowns.
//! [`MatrixVariables`] is a row-major matrix of handles.
//!
//! ```
//! use mott_program::{MathematicalProgram, Variables};
//! let mut prog = MathematicalProgram::new();
//! let x = prog.new_continuous_variables(3, "x");
//! let q = prog.new_continuous_variables_matrix(2, 4, "q");
//! assert_eq!(prog.variable_name(x[1]), "x(1)");
//! assert_eq!(prog.variable_name(q.get(1, 2)), "q(1,2)");
//! // The 2nd row of q together with the first two entries of x:
//! let both = Variables::concat(&[&q.row(1), &x.segment(0, 2)]);
//! assert_eq!(both.len(), 6);
//! ```

use std::ops::{Index, Range};

/// Identity of a [`crate::MathematicalProgram`], carried by its variables so
/// that a variable of one program cannot silently be used in another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ProgramId(pub(crate) u64);

/// One scalar decision variable of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Variable {
    pub(crate) index: usize,
    pub(crate) program: ProgramId,
}

impl Variable {
    /// Position of the variable in its program's decision vector.
    pub fn index(&self) -> usize {
        self.index
    }
}

/// An ordered list of decision variables (Drake's
/// `VectorXDecisionVariable`).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Variables {
    vars: Vec<Variable>,
}

impl Variables {
    /// A list of the given variables.
    pub fn new(vars: Vec<Variable>) -> Self {
        Self { vars }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// True when the list is empty.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    /// The `i`-th variable, if any.
    pub fn get(&self, i: usize) -> Option<Variable> {
        self.vars.get(i).copied()
    }

    /// `len` variables starting at `start` (Eigen's `segment`).
    ///
    /// # Panics
    /// When the range is out of bounds, like slice indexing.
    pub fn segment(&self, start: usize, len: usize) -> Variables {
        self.slice(start..start + len)
    }

    /// The variables in `range`.
    ///
    /// # Panics
    /// When the range is out of bounds, like slice indexing.
    pub fn slice(&self, range: Range<usize>) -> Variables {
        Variables::new(self.vars[range].to_vec())
    }

    /// The first `n` variables.
    pub fn head(&self, n: usize) -> Variables {
        self.slice(0..n)
    }

    /// The last `n` variables.
    pub fn tail(&self, n: usize) -> Variables {
        self.slice(self.len() - n..self.len())
    }

    /// The variables of all `parts`, in order.
    pub fn concat(parts: &[&Variables]) -> Variables {
        Variables::new(parts.iter().flat_map(|p| p.vars.iter().copied()).collect())
    }

    /// Iterates over the variables.
    pub fn iter(&self) -> impl Iterator<Item = Variable> + '_ {
        self.vars.iter().copied()
    }

    /// The variables as a slice.
    pub fn as_slice(&self) -> &[Variable] {
        &self.vars
    }
}

impl Index<usize> for Variables {
    type Output = Variable;
    fn index(&self, i: usize) -> &Variable {
        &self.vars[i]
    }
}

impl From<Variable> for Variables {
    fn from(v: Variable) -> Self {
        Variables::new(vec![v])
    }
}

impl From<&[Variable]> for Variables {
    fn from(v: &[Variable]) -> Self {
        Variables::new(v.to_vec())
    }
}

impl From<Vec<Variable>> for Variables {
    fn from(v: Vec<Variable>) -> Self {
        Variables::new(v)
    }
}

impl FromIterator<Variable> for Variables {
    fn from_iter<I: IntoIterator<Item = Variable>>(iter: I) -> Self {
        Variables::new(iter.into_iter().collect())
    }
}

impl<'a> IntoIterator for &'a Variables {
    type Item = Variable;
    type IntoIter = std::iter::Copied<std::slice::Iter<'a, Variable>>;
    fn into_iter(self) -> Self::IntoIter {
        self.vars.iter().copied()
    }
}

/// A matrix of decision variables, stored row-major (Drake's
/// `MatrixXDecisionVariable`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MatrixVariables {
    rows: usize,
    cols: usize,
    vars: Variables,
}

impl MatrixVariables {
    pub(crate) fn new(rows: usize, cols: usize, vars: Variables) -> Self {
        debug_assert_eq!(rows * cols, vars.len());
        Self { rows, cols, vars }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The variable at `(row, col)`.
    ///
    /// # Panics
    /// When out of bounds.
    pub fn get(&self, row: usize, col: usize) -> Variable {
        assert!(
            row < self.rows && col < self.cols,
            "({row}, {col}) outside {}x{}",
            self.rows,
            self.cols
        );
        self.vars[row * self.cols + col]
    }

    /// Row `r` as a vector of variables.
    pub fn row(&self, r: usize) -> Variables {
        self.vars.segment(r * self.cols, self.cols)
    }

    /// Column `c` as a vector of variables.
    pub fn col(&self, c: usize) -> Variables {
        (0..self.rows).map(|r| self.get(r, c)).collect()
    }

    /// All variables, row by row.
    pub fn as_vector(&self) -> &Variables {
        &self.vars
    }
}
