//! The MOTT conditions of every collision pair at one knot, as one
//! hand-written [`Evaluator`] with exact sparse Jacobian and Hessian.
//!
//! For a pair of bodies `a`, `b` on links with rotations `R_a(q)`, `R_b(q)`
//! and body-frame contact points `u_a`, `u_b`:
//!
//! **Full-rank form** (`mott`), unknowns `z = (u_a, u_b, a, phi, l_a, l_b)`:
//!
//! ```text
//!   R_a grad g_a(u_a) - l_a a = 0        R_b grad g_b(u_b) + l_b a = 0
//!   (|a|^2 - 1) / 2 = 0                  X_b(u_b) - X_a(u_a) - phi a = 0
//!   g_a(u_a) = 0                         g_b(u_b) = 0
//! ```
//!
//! 12 equations on 12 unknowns, non-singular at a solution (`l_a, l_b > 0`
//! are bounds of the program). **Literal form** (`mott-literal`, the
//! paper's trajectory program with body-frame points),
//! `z = (u_a, u_b, a, phi)`:
//!
//! ```text
//!   a = R_a n_a(u_a)     a = -R_b n_b(u_b)     X_b - X_a = phi a     g_a = g_b = 0
//! ```
//!
//! with unit normals `n = grad g / |grad g|`: 11 equations on 10 unknowns,
//! rank deficient (`|a| = 1` twice). Either way `phi >= margin` is a bound
//! on the variable `phi`.
//!
//! One evaluator covers all pairs of a knot, so that forward kinematics is
//! done once per evaluation (and cached between the value, Jacobian and
//! Hessian calls at the same `q`). Its inputs are `[q, z_0, z_1, ...]`.
//! Derivatives with respect to `q` come from the closed-form kinematic
//! Jacobians and Hessian contractions of [`mott_kinematics`]; the mixed
//! `q`-`u` terms from the joint axes: for a revolute joint `k` with world
//! axis `w_k` (multiplier `m_k`) and a world weight `mu`,
//! `d2 (mu . R d(u)) / dq_k du = m_k (mu x w_k)^T R dd/du`, and the same
//! with `dd/du = I` for points.
//!
//! **Hessian convexification** ([`KnotMott::with_convexification`], full
//! form). Along the solutions `z(q)` of a pair's conditions `F = 0`, the
//! Hessian of `l . F` is the reduced `R = Z^T H Z`, `Z = [I; dz/dq]`,
//! `dz/dq = -J_z^-1 J_q`; with the adjoint multipliers it is
//! `lambda_phi` times the Hessian of `phi(q)`, which has negative
//! curvature (the distance of convex sets is convex in their translation,
//! and `lambda_phi` enters the Lagrangian with the sign that flips it).
//! The evaluator's term `C = V diag(max(-d, 0)) V^T` (`R = V diag(d)
//! V^T`) on the pair's `q`-`q` block makes `R + C` the positive part of
//! `R`, so that the interior-point backend need not shift every direction
//! by `delta_w` (docs/trajectory.md, "Convexified Hessians").

use crate::bodies::{
    BodyShape, CollisionBody, DirectionField, FieldAt, field_and_contraction, field_at, field_from,
};
use mott_geometry::SmoothConvex;
use mott_geometry::mott::FullUnknowns;
use mott_kinematics::{JointKind, LinkId, Model, Workspace};
use mott_program::{EvalError, Evaluator};
use nalgebra::{DMatrix, DMatrixView, Matrix3, Matrix3xX, Point3, SMatrix, SVector, Vector3};
use std::cell::Cell;
use std::sync::{Arc, Mutex};

/// Which statement of the MOTT conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MottForm {
    /// The square, full-rank form (12 unknowns, 12 equations).
    Full,
    /// The paper's literal equations (10 unknowns, 11 equations).
    Literal,
}

impl MottForm {
    /// Unknowns per pair.
    pub fn unknowns(self) -> usize {
        match self {
            MottForm::Full => 12,
            MottForm::Literal => 10,
        }
    }

    /// Equations per pair.
    pub fn rows(self) -> usize {
        match self {
            MottForm::Full => 12,
            MottForm::Literal => 11,
        }
    }

    /// Index of `phi` within a pair's unknowns.
    pub const PHI: usize = 9;

    fn field(self) -> DirectionField {
        match self {
            MottForm::Full => DirectionField::Gradient,
            MottForm::Literal => DirectionField::UnitNormal,
        }
    }
}

/// Index ranges of a pair's unknowns.
const UA: usize = 0;
const UB: usize = 3;
const A: usize = 6;
const PHI: usize = 9;
const LA: usize = 10;
const LB: usize = 11;

/// Layout of one pair inside the knot evaluator.
#[derive(Debug, Clone)]
struct PairLayout {
    a: usize,
    b: usize,
    /// Sorted union of the variables that move either body.
    q: Vec<usize>,
    /// Block column of each variable of `q`, indexed by model variable.
    /// (usize::MAX where absent.)
    q_col: Vec<usize>,
    /// Block entries of the Jacobian (row, col), col < q.len() for `q`.
    jac: Vec<(usize, usize)>,
    /// Block entries of the lower triangle of the Hessian.
    hess: Vec<(usize, usize)>,
    /// Slot in the evaluator's Hessian pattern of each block entry (pairs
    /// that share joint variables share `q`-`q` slots).
    hess_slots: Vec<usize>,
    /// The slots of the lower `q`-`q` block, row by row (with the
    /// convexification; empty without).
    qq_slots: Vec<usize>,
}

/// The pairs' exact Hessian blocks of the last [`Evaluator::hessian`]
/// call and its inputs, for [`Evaluator::hessian_convexification`] at the
/// same point (with the convexification).
struct SavedBlocks {
    x: Vec<f64>,
    lambda: Vec<f64>,
    /// Per pair, its lower block (`q` and unknowns).
    blocks: Vec<DMatrix<f64>>,
    /// Per pair, whether `blocks` holds it (not when its multipliers were
    /// zero).
    valid: Vec<bool>,
}

struct Scratch {
    ws: Workspace,
    q: Vec<f64>,
    fresh: bool,
    jac3: Matrix3xX<f64>,
    hess_n: DMatrix<f64>,
    block_jac: DMatrix<f64>,
    block_hess: DMatrix<f64>,
    saved: SavedBlocks,
}

/// The MOTT conditions of some pairs at one knot. See the module docs.
pub struct KnotMott {
    model: Arc<Model>,
    bodies: Arc<Vec<CollisionBody>>,
    form: MottForm,
    nq: usize,
    pairs: Vec<PairLayout>,
    jac_pattern: Vec<(usize, usize)>,
    hess_pattern: Vec<(usize, usize)>,
    /// The pairs' unknowns are auxiliary unknowns
    /// ([`KnotMott::with_auxiliary`]).
    auxiliary: bool,
    /// It offers a Hessian convexification
    /// ([`KnotMott::with_convexification`]).
    convexify: bool,
    scratch: Mutex<Scratch>,
    /// The Jacobians `J_z` of the last auxiliary solve
    /// ([`Evaluator::solve_auxiliary`]), for the adjoint multipliers at the
    /// same point.
    solved: Mutex<SolvedJacobians>,
}

/// The configuration of the last auxiliary solve and, per pair, what its
/// Newton iteration left (`None` where a fallback query answered). Inputs
/// are compared bit for bit.
struct SolvedJacobians {
    q: Vec<f64>,
    pairs: Vec<Option<SolvedPair>>,
}

/// One pair's auxiliary solve.
#[derive(Clone)]
struct SolvedPair {
    /// The unknowns it returned.
    z: [f64; 12],
    /// `J_z` there: the Jacobian of the pair's full-rank equations in its
    /// unknowns.
    jz: SMatrix<f64, 12, 12>,
    /// Both bodies' `(g, grad g, Hess g)` at the contact points of `z`,
    /// from the same Newton iteration (bitwise what an evaluation there
    /// gives): the value and Jacobian evaluations at the solver's point
    /// take them instead of evaluating the bodies again.
    bodies: Option<[mott_geometry::Evaluation; 2]>,
}

impl SolvedJacobians {
    /// Pair `p`'s solve, if the last one left it at configuration `q` and
    /// unknowns `z`.
    fn at(&self, q: &[f64], p: usize, z: &[f64]) -> Option<&SolvedPair> {
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        match &self.pairs[p] {
            Some(solved) if same(&self.q, q) && same(&solved.z, z) => Some(solved),
            _ => None,
        }
    }

    /// Pair `p`'s two fields at configuration `q` and unknowns `z`, if the
    /// last solve left them there.
    fn fields(&self, q: &[f64], p: usize, z: &[f64]) -> Option<(FieldAt, FieldAt)> {
        let [a, b] = self.at(q, p, z)?.bodies?;
        let field = DirectionField::Gradient;
        Some((field_from(a, field), field_from(b, field)))
    }
}

/// A body's shape that remembers its last evaluation: the auxiliary
/// solve's Newton iteration ends with an evaluation at the solution's
/// contact point, which the evaluations at the same point after it reuse
/// ([`SolvedPair::bodies`]).
struct Remembering<'a> {
    shape: &'a BodyShape,
    last: Cell<Option<(Vector3<f64>, mott_geometry::Evaluation)>>,
}

impl<'a> Remembering<'a> {
    fn new(shape: &'a BodyShape) -> Self {
        Self {
            shape,
            last: Cell::new(None),
        }
    }

    /// The last evaluation, if it was at `u` (bit for bit).
    fn at(&self, u: &Vector3<f64>) -> Option<mott_geometry::Evaluation> {
        let same = |a: &Vector3<f64>| a.iter().zip(u).all(|(x, y)| x.to_bits() == y.to_bits());
        self.last.get().filter(|(v, _)| same(v)).map(|(_, e)| e)
    }
}

impl SmoothConvex for Remembering<'_> {
    fn evaluate(&self, x: &Vector3<f64>) -> mott_geometry::Evaluation {
        let e = self.shape.evaluate(x);
        self.last.set(Some((*x, e)));
        e
    }
    fn interior_point(&self) -> Point3<f64> {
        self.shape.interior_point()
    }
    fn size(&self) -> f64 {
        self.shape.size()
    }
    fn support_hint(&self, n: &Vector3<f64>) -> Point3<f64> {
        self.shape.support_hint(n)
    }
}

fn moving_vars(model: &Model, link: LinkId) -> Vec<usize> {
    let mut v = model.chain_variables(link);
    v.sort_unstable();
    v.dedup();
    v
}

impl KnotMott {
    /// The evaluator for `pairs` (indices into `bodies`).
    pub fn new(
        model: Arc<Model>,
        bodies: Arc<Vec<CollisionBody>>,
        pairs: &[(usize, usize)],
        form: MottForm,
    ) -> Self {
        Self::build(model, bodies, pairs, form, false)
    }

    /// With `on` (and the full-rank form), the evaluator offers a Hessian
    /// convexification ([`Evaluator::hessian_convexification`]): per pair,
    /// the term that makes its reduced Hessian positive semidefinite. Its
    /// Hessian pattern then has the whole `q`-`q` block of every pair (the
    /// term couples the two bodies' variables).
    pub fn with_convexification(self, on: bool) -> Self {
        let on = on && self.form == MottForm::Full;
        if on == self.convexify {
            return self;
        }
        let pairs: Vec<(usize, usize)> = self.pairs().collect();
        Self::build(self.model, self.bodies, &pairs, self.form, on).with_auxiliary(self.auxiliary)
    }

    fn build(
        model: Arc<Model>,
        bodies: Arc<Vec<CollisionBody>>,
        pairs: &[(usize, usize)],
        form: MottForm,
        convexify: bool,
    ) -> Self {
        let nq = model.num_variables();
        let (nz, nr) = (form.unknowns(), form.rows());
        let mut layouts = Vec::with_capacity(pairs.len());
        let mut jac_pattern = Vec::new();
        let mut hess_entries: Vec<Vec<(usize, usize)>> = Vec::new();
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let qa = moving_vars(&model, bodies[a].link);
            let qb = moving_vars(&model, bodies[b].link);
            let mut q: Vec<usize> = qa.iter().chain(&qb).copied().collect();
            q.sort_unstable();
            q.dedup();
            let mut q_col = vec![usize::MAX; nq];
            for (c, &v) in q.iter().enumerate() {
                q_col[v] = c;
            }
            let (jac, hess) = block_structure(form, &qa, &qb, &q_col, q.len(), convexify);
            let map_col = |c: usize| {
                if c < q.len() {
                    q[c]
                } else {
                    nq + p * nz + (c - q.len())
                }
            };
            jac_pattern.extend(jac.iter().map(|&(r, c)| (p * nr + r, map_col(c))));
            hess_entries.push(
                hess.iter()
                    .map(|&(r, c)| {
                        let (gr, gc) = (map_col(r), map_col(c));
                        (gr.max(gc), gr.min(gc))
                    })
                    .collect(),
            );
            layouts.push(PairLayout {
                a,
                b,
                q,
                q_col,
                jac,
                hess,
                hess_slots: Vec::new(),
                qq_slots: Vec::new(),
            });
        }
        let mut hess_pattern: Vec<(usize, usize)> =
            hess_entries.iter().flatten().copied().collect();
        hess_pattern.sort_unstable();
        hess_pattern.dedup();
        for (layout, entries) in layouts.iter_mut().zip(&hess_entries) {
            layout.hess_slots = entries
                .iter()
                .map(|e| {
                    hess_pattern
                        .binary_search(e)
                        .expect("entry is in the pattern")
                })
                .collect();
            if convexify {
                let nqc = layout.q.len();
                layout.qq_slots = (0..nqc)
                    .flat_map(|r| (0..=r).map(move |c| (r, c)))
                    .map(|e| {
                        let k = layout.hess.binary_search(&e).expect("q-q entry");
                        layout.hess_slots[k]
                    })
                    .collect();
            }
        }
        let max_cols = layouts.iter().map(|l| l.q.len() + nz).max().unwrap_or(nz);
        let scratch = Scratch {
            ws: Workspace::new(&model),
            q: vec![f64::NAN; nq],
            fresh: false,
            jac3: Matrix3xX::zeros(nq),
            hess_n: DMatrix::zeros(nq, nq),
            block_jac: DMatrix::zeros(nr, max_cols),
            block_hess: DMatrix::zeros(max_cols, max_cols),
            saved: SavedBlocks {
                x: Vec::new(),
                lambda: Vec::new(),
                blocks: layouts
                    .iter()
                    .map(|l| {
                        let n = if convexify { l.q.len() + nz } else { 0 };
                        DMatrix::zeros(n, n)
                    })
                    .collect(),
                valid: vec![false; layouts.len()],
            },
        };
        Self {
            model,
            bodies,
            form,
            nq,
            pairs: layouts,
            jac_pattern,
            hess_pattern,
            auxiliary: false,
            convexify,
            scratch: Mutex::new(scratch),
            solved: Mutex::new(SolvedJacobians {
                q: Vec::new(),
                pairs: vec![None; pairs.len()],
            }),
        }
    }

    /// With `on` (and the full-rank form), the pairs' unknowns are the
    /// evaluator's auxiliary unknowns ([`Evaluator::solve_auxiliary`]):
    /// the interior-point backend solves them by the MOTT query at every
    /// trial configuration and sets the equations' multipliers to the
    /// adjoint ones, so that its iterates stay on the MOTT conditions. The
    /// literal form (11 equations, 10 unknowns) has none.
    pub fn with_auxiliary(mut self, on: bool) -> Self {
        self.auxiliary = on && self.form == MottForm::Full;
        self
    }

    /// The pairs, as indices into the bodies.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.pairs.iter().map(|p| (p.a, p.b))
    }

    /// Position of pair `p`'s unknowns among the inputs.
    pub fn unknowns_offset(&self, p: usize) -> usize {
        self.nq + p * self.form.unknowns()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Scratch> {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A sparsity pattern: `(row, col)` entries.
type Pattern = Vec<(usize, usize)>;

/// `V diag(max(-d, 0)) V^T` for the symmetric `r = V diag(d) V^T`: the
/// smallest (in every unitarily invariant norm) positive semidefinite `C`
/// with `r + C` positive semidefinite.
pub(crate) fn negative_part(r: &DMatrix<f64>) -> DMatrix<f64> {
    let e = r.clone().symmetric_eigen();
    let n = r.nrows();
    let mut c = DMatrix::zeros(n, n);
    for (k, &d) in e.eigenvalues.iter().enumerate() {
        if d < 0.0 {
            let v = e.eigenvectors.column(k);
            c.ger(-d, &v, &v, 1.0);
        }
    }
    c
}

/// The structural nonzeros of one pair's Jacobian and Hessian blocks, in
/// block coordinates (columns: the pair's `q` first, then its unknowns).
fn block_structure(
    form: MottForm,
    qa: &[usize],
    qb: &[usize],
    q_col: &[usize],
    nqc: usize,
    full_qq: bool,
) -> (Pattern, Pattern) {
    let z = |k: usize| nqc + k;
    let mut jac = Vec::new();
    let rows3 =
        |jac: &mut Vec<(usize, usize)>, r0: usize, cols: &mut dyn Iterator<Item = usize>| {
            for c in cols {
                for r in r0..r0 + 3 {
                    jac.push((r, c));
                }
            }
        };
    let (e_a, e_b, e_x, e_ga) = match form {
        MottForm::Full => (0, 3, 7, 10),
        MottForm::Literal => (0, 3, 6, 9),
    };
    // Direction rows of a and b: their q, their point, a (diagonal), l.
    rows3(&mut jac, e_a, &mut qa.iter().map(|&v| q_col[v]));
    rows3(&mut jac, e_a, &mut (UA..UA + 3).map(z));
    rows3(&mut jac, e_b, &mut qb.iter().map(|&v| q_col[v]));
    rows3(&mut jac, e_b, &mut (UB..UB + 3).map(z));
    for k in 0..3 {
        jac.push((e_a + k, z(A + k)));
        jac.push((e_b + k, z(A + k)));
    }
    if form == MottForm::Full {
        for k in 0..3 {
            jac.push((e_a + k, z(LA)));
            jac.push((e_b + k, z(LB)));
            jac.push((6, z(A + k)));
        }
    }
    // Offset rows: both bodies' q, both points, a (diagonal), phi.
    rows3(&mut jac, e_x, &mut (0..nqc));
    rows3(&mut jac, e_x, &mut (UA..UA + 3).map(z));
    rows3(&mut jac, e_x, &mut (UB..UB + 3).map(z));
    for k in 0..3 {
        jac.push((e_x + k, z(A + k)));
        jac.push((e_x + k, z(PHI)));
    }
    for k in 0..3 {
        jac.push((e_ga, z(UA + k)));
        jac.push((e_ga + 1, z(UB + k)));
    }
    jac.sort_unstable();
    jac.dedup();

    let mut hess = Vec::new();
    if full_qq {
        // The whole q-q block: the convexification
        // (`KnotMott::reduced_correction`) couples the two bodies' variables.
        for r in 0..nqc {
            for c in 0..=r {
                hess.push((r, c));
            }
        }
    }
    for vars in [qa, qb] {
        for &v in vars {
            for &w in vars {
                let (r, c) = (q_col[v], q_col[w]);
                if r >= c {
                    hess.push((r, c));
                }
            }
        }
    }
    for (vars, u) in [(qa, UA), (qb, UB)] {
        for &v in vars {
            for k in 0..3 {
                hess.push((z(u + k), q_col[v]));
            }
        }
        for r in 0..3 {
            for c in 0..=r {
                hess.push((z(u + r), z(u + c)));
            }
        }
    }
    for k in 0..3 {
        hess.push((z(PHI), z(A + k)));
        if form == MottForm::Full {
            hess.push((z(A + k), z(A + k)));
            hess.push((z(LA), z(A + k)));
            hess.push((z(LB), z(A + k)));
        }
    }
    hess.sort_unstable();
    hess.dedup();
    (jac, hess)
}

/// The pair's unknowns from the input slice.
struct Unknowns {
    ua: Vector3<f64>,
    ub: Vector3<f64>,
    a: Vector3<f64>,
    phi: f64,
    la: f64,
    lb: f64,
}

fn unknowns(form: MottForm, z: &[f64]) -> Unknowns {
    let v = |k: usize| Vector3::new(z[k], z[k + 1], z[k + 2]);
    let (la, lb) = if form == MottForm::Full {
        (z[LA], z[LB])
    } else {
        (0.0, 0.0)
    };
    Unknowns {
        ua: v(UA),
        ub: v(UB),
        a: v(A),
        phi: z[PHI],
        la,
        lb,
    }
}

impl KnotMott {
    /// Runs forward kinematics at `q` unless the scratch already holds it.
    fn update(&self, s: &mut Scratch, q: &[f64]) -> Result<(), EvalError> {
        if s.fresh && s.q.as_slice() == q {
            return Ok(());
        }
        self.model
            .update(&mut s.ws, q)
            .map_err(|e| EvalError::new(e.to_string()))?;
        s.q.copy_from_slice(q);
        s.fresh = true;
        Ok(())
    }

    /// Adds `sign * J` (3 x n, model columns) into block rows `r0..r0+3`,
    /// at the pair's `q` columns.
    fn add_q_rows(
        block: &mut DMatrix<f64>,
        jac3: &Matrix3xX<f64>,
        layout: &PairLayout,
        r0: usize,
        sign: f64,
    ) {
        for (c, &v) in layout.q.iter().enumerate() {
            for k in 0..3 {
                block[(r0 + k, c)] += sign * jac3[(k, v)];
            }
        }
    }

    /// Adds the mixed `q`-`u` Hessian block of `mu . R m(u)` for body link
    /// `link`, where `m(u)` has body-frame Jacobian `dm` (identity for a
    /// point), into `block` at the rows of the unknowns `u_off`.
    fn add_mixed(
        &self,
        s: &mut Scratch,
        layout: &PairLayout,
        link: LinkId,
        mu: &Vector3<f64>,
        dm: &Matrix3<f64>,
        u_off: usize,
    ) {
        let r = s.ws.pose(link).rotation;
        let rdm = r * dm;
        let nqc = layout.q.len();
        for joint in self.model.chain_joints(&s.ws, link) {
            if joint.kind == JointKind::Prismatic {
                continue;
            }
            let row = mu.cross(&joint.axis) * joint.multiplier;
            let c = layout.q_col[joint.variable];
            let vals = rdm.transpose() * row;
            for k in 0..3 {
                s.block_hess[(nqc + u_off + k, c)] += vals[k];
            }
        }
    }

    /// Adds the `q`-`q` Hessian contraction in `s.hess_n` (model indices)
    /// into the block.
    fn add_qq(s: &mut Scratch, layout: &PairLayout) {
        for (r, &v) in layout.q.iter().enumerate() {
            for (c, &w) in layout.q.iter().enumerate() {
                s.block_hess[(r, c)] += s.hess_n[(v, w)];
            }
        }
    }
}

impl Evaluator for KnotMott {
    fn num_inputs(&self) -> usize {
        self.nq + self.pairs.len() * self.form.unknowns()
    }

    fn num_outputs(&self) -> usize {
        self.pairs.len() * self.form.rows()
    }

    fn jacobian_sparsity(&self) -> Vec<(usize, usize)> {
        self.jac_pattern.clone()
    }

    fn hessian_sparsity(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.hess_pattern.clone())
    }

    fn eval(&self, x: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        // (the auxiliary solve's cache before the scratch, in the order of
        // `solve_auxiliary`)
        let solved = self.solved.lock().unwrap_or_else(|e| e.into_inner());
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        let (nz, nr) = (self.form.unknowns(), self.form.rows());
        let field = self.form.field();
        for (p, layout) in self.pairs.iter().enumerate() {
            let zp = &x[self.unknowns_offset(p)..self.unknowns_offset(p) + nz];
            let z = unknowns(self.form, zp);
            let (ba, bb) = (&self.bodies[layout.a], &self.bodies[layout.b]);
            let (ta, tb) = (s.ws.pose(ba.link), s.ws.pose(bb.link));
            let (fa, fb) = solved.fields(&x[..self.nq], p, zp).unwrap_or_else(|| {
                (
                    field_at(&ba.shape, field, &z.ua),
                    field_at(&bb.shape, field, &z.ub),
                )
            });
            let (va, vb) = (ta.rotation * fa.d, tb.rotation * fb.d);
            let xa = ta.transform_point(&Point3::from(z.ua)).coords;
            let xb = tb.transform_point(&Point3::from(z.ub)).coords;
            let off = xb - xa - z.a * z.phi;
            let out = &mut y[p * nr..(p + 1) * nr];
            match self.form {
                MottForm::Full => {
                    let r1 = va - z.a * z.la;
                    let r2 = vb + z.a * z.lb;
                    out[0..3].copy_from_slice(r1.as_slice());
                    out[3..6].copy_from_slice(r2.as_slice());
                    out[6] = 0.5 * (z.a.norm_squared() - 1.0);
                    out[7..10].copy_from_slice(off.as_slice());
                    out[10] = fa.g;
                    out[11] = fb.g;
                }
                MottForm::Literal => {
                    let r1 = z.a - va;
                    let r2 = z.a + vb;
                    out[0..3].copy_from_slice(r1.as_slice());
                    out[3..6].copy_from_slice(r2.as_slice());
                    out[6..9].copy_from_slice(off.as_slice());
                    out[9] = fa.g;
                    out[10] = fb.g;
                }
            }
        }
        Ok(())
    }

    fn auxiliary_inputs(&self) -> Vec<usize> {
        if self.auxiliary {
            (self.nq..self.num_inputs()).collect()
        } else {
            Vec::new()
        }
    }

    /// Solves each pair's full-rank conditions for its unknowns at the
    /// configuration of `x`: Newton's method from the unknowns in `x`
    /// ([`mott_geometry::MottSolver::refine`]), else Newton from the exact
    /// polytopes' witness normal, else the larger offset of the
    /// warm-started query
    /// ([`mott_geometry::MottSolver::solve_from_unknowns`]) and the cold
    /// query ([`crate::bodies::cold_mott_query`]; the fallback is
    /// `bodies::fallback_query`); an error when all fail for some pair.
    /// Where Newton from `x` converged, its `J_z` and both bodies' last
    /// evaluations are kept for the adjoint multipliers, the values and
    /// the Jacobian at the same point.
    ///
    /// The MOTT offset is the largest stationary value of the separating
    /// function, and the warm-started query can end at a smaller one: the
    /// spurious `phi = -(gap + widths)` of two nearly flat faces, the
    /// bodies touching "from the other side" ([`crate::bodies::mott_query`]).
    /// Measured on bookshelf variant 15 of `mott sweep --seed 5`: a trial
    /// point predicted at `phi = 0.092` got `-0.194` from the warm-started
    /// query and `0.107` from the cold one; with the warm-started query
    /// alone the first solve ended infeasible (861 iterations) and the
    /// retry with inner sets took 1579 iterations in 10 solves, with the
    /// larger offset one solve certifies it in 41.
    fn solve_auxiliary(&self, x: &mut [f64]) -> Result<bool, EvalError> {
        if !self.auxiliary {
            return Ok(false);
        }
        let solver = mott_geometry::MottSolver::default();
        let nz = self.form.unknowns();
        let mut cache = self.solved.lock().unwrap_or_else(|e| e.into_inner());
        // No configuration until every pair is solved: a solve that fails
        // part-way leaves nothing to reuse.
        cache.q.clear();
        for p in 0..self.pairs.len() {
            let (ba, pa, bb, pb, z0) = self.full_pair_at(x, p)?;
            let (sa, sb) = (Remembering::new(&ba.shape), Remembering::new(&bb.shape));
            let (solved, newton) = match solver.refine_with_jacobian(&sa, &pa, &sb, &pb, z0) {
                Some((s, jz)) => {
                    let (u_a, u_b) = (&s.unknowns.u_i, &s.unknowns.u_j);
                    let bodies = sa.at(u_a).zip(sb.at(u_b)).map(|(a, b)| [a, b]);
                    (s, Some((jz, bodies)))
                }
                None => (
                    crate::bodies::fallback_query(&solver, ba, &pa, bb, &pb, z0).map_err(|e| {
                        EvalError::new(format!("MOTT unknowns of `{}`-`{}`: {e}", ba.name, bb.name))
                    })?,
                    None,
                ),
            };
            let off = self.unknowns_offset(p);
            let z: [f64; 12] = solved.unknowns.to_vector().into();
            x[off..off + nz].copy_from_slice(&z);
            cache.pairs[p] = newton.map(|(jz, bodies)| SolvedPair { z, jz, bodies });
        }
        cache.q.extend_from_slice(&x[..self.nq]);
        Ok(true)
    }

    /// Per pair, `J_z^T y_p = -r_p` with the pair's 12 x 12 block `J_z`
    /// (the Jacobian of the same equations at fixed poses,
    /// [`mott_geometry::mott::full_residual_jacobian`]). At the inputs of
    /// the last [`Evaluator::solve_auxiliary`] (the solver's accepted
    /// point) `J_z` is the one its Newton iteration left
    /// ([`mott_geometry::MottSolver::refine_with_jacobian`]), bitwise the
    /// same; elsewhere it is computed.
    fn auxiliary_multipliers(
        &self,
        x: &[f64],
        r: &[f64],
        y: &mut [f64],
    ) -> Result<bool, EvalError> {
        if !self.auxiliary {
            return Ok(false);
        }
        let (nz, nr) = (self.form.unknowns(), self.form.rows());
        let cache = self.solved.lock().unwrap_or_else(|e| e.into_inner());
        for p in 0..self.pairs.len() {
            let off = self.unknowns_offset(p);
            // The auxiliary solve at these inputs left `J_z` (bitwise the
            // one computed here otherwise).
            let jz = match cache.at(&x[..self.nq], p, &x[off..off + nz]) {
                Some(solved) => solved.jz,
                None => {
                    let (ba, pa, bb, pb, z) = self.full_pair_at(x, p)?;
                    mott_geometry::mott::full_residual_jacobian(
                        ba.shape.as_ref(),
                        &pa,
                        bb.shape.as_ref(),
                        &pb,
                        &z,
                    )
                    .1
                }
            };
            let rp = SVector::<f64, 12>::from_column_slice(&r[p * nz..(p + 1) * nz]);
            let Some(yp) = mott_geometry::dense::lu_solve_transpose(&jz, &(-rp)) else {
                return Ok(false);
            };
            y[p * nr..(p + 1) * nr].copy_from_slice(yp.as_slice());
        }
        Ok(true)
    }

    fn jacobian(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let solved = self.solved.lock().unwrap_or_else(|e| e.into_inner());
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        let nz = self.form.unknowns();
        let mut k = 0;
        for (p, layout) in self.pairs.iter().enumerate() {
            let o = self.unknowns_offset(p);
            let zp = &x[o..o + nz];
            let fields = solved.fields(&x[..self.nq], p, zp);
            self.fill_jacobian_block(s, p, zp, fields)?;
            for &(r, c) in &layout.jac {
                values[k] = s.block_jac[(r, c)];
                k += 1;
            }
        }
        Ok(())
    }

    fn hessian(&self, x: &[f64], lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        let (nz, nr) = (self.form.unknowns(), self.form.rows());
        let save = self.convexify;
        values.fill(0.0);
        for (p, layout) in self.pairs.iter().enumerate() {
            s.saved.valid[p] = false;
            let l = &lambda[p * nr..(p + 1) * nr];
            if l.iter().all(|&v| v == 0.0) {
                continue;
            }
            let o = self.unknowns_offset(p);
            self.fill_hessian_block(s, p, &x[o..o + nz], l)?;
            for (&(r, c), &slot) in layout.hess.iter().zip(&layout.hess_slots) {
                values[slot] += s.block_hess[(r, c)];
            }
            if save {
                let n = layout.q.len() + nz;
                s.saved.blocks[p].copy_from(&s.block_hess.view((0, 0), (n, n)));
                s.saved.valid[p] = true;
            }
        }
        if save {
            s.saved.x.clear();
            s.saved.x.extend_from_slice(x);
            s.saved.lambda.clear();
            s.saved.lambda.extend_from_slice(lambda);
        }
        Ok(())
    }

    fn has_hessian_convexification(&self) -> bool {
        self.convexify
    }

    /// Per pair, the term that makes its reduced Hessian positive
    /// semidefinite, on its `q`-`q` block (module docs).
    fn hessian_convexification(
        &self,
        x: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        values.fill(0.0);
        if !self.convexify {
            return Ok(());
        }
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, &x[..self.nq])?;
        let (nz, nr) = (self.form.unknowns(), self.form.rows());
        let saved = s.saved.x.as_slice() == x && s.saved.lambda.as_slice() == lambda;
        for (p, layout) in self.pairs.iter().enumerate() {
            let l = &lambda[p * nr..(p + 1) * nr];
            if l.iter().all(|&v| v == 0.0) {
                continue;
            }
            let o = self.unknowns_offset(p);
            let zp = &x[o..o + nz];
            let n = layout.q.len() + nz;
            let block = if saved && s.saved.valid[p] {
                s.saved.blocks[p].clone()
            } else {
                self.fill_hessian_block(s, p, zp, l)?;
                s.block_hess.view((0, 0), (n, n)).clone_owned()
            };
            if let Some(c) = self.reduced_correction(s, p, zp, block)? {
                let nqc = layout.q.len();
                let lower = (0..nqc).flat_map(|r| (0..=r).map(move |c| (r, c)));
                for ((r, col), &slot) in lower.zip(&layout.qq_slots) {
                    values[slot] += c[(r, col)];
                }
            }
        }
        Ok(())
    }
}

impl KnotMott {
    /// The positive semidefinite `q`-`q` term `C` that makes pair `p`'s
    /// reduced Hessian `R = Z^T H Z` positive semidefinite
    /// ([`negative_part`]), with `h` the pair's block of `l . F_p` (its
    /// lower triangle is read), `Z = [I; dz/dq]` and
    /// `dz/dq = -J_z^-1 J_q` at its unknowns `zp`. `R` is the Hessian over
    /// `q` of `l . F_p` along the solutions `z(q)` of `F_p = 0` (with the
    /// adjoint multipliers: `lambda_phi` times the Hessian of `phi(q)`).
    /// `None` when `J_z` is singular.
    fn reduced_correction(
        &self,
        s: &mut Scratch,
        p: usize,
        zp: &[f64],
        mut h: DMatrix<f64>,
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        let nqc = self.pairs[p].q.len();
        h.fill_upper_triangle_with_lower_triangle();
        self.fill_jacobian_block(s, p, zp, None)?;
        let jz = SMatrix::<f64, 12, 12>::from_fn(|r, c| s.block_jac[(r, nqc + c)]);
        let jq = s.block_jac.view((0, 0), (12, nqc)).clone_owned();
        let Some(dz) = jz.lu().solve(&jq) else {
            return Ok(None);
        };
        // H Z = H[:, q] - H[:, z] J_z^-1 J_q, R = (H Z)[q] - (J_z^-1 J_q)^T (H Z)[z].
        let mut hz = h.columns(0, nqc).clone_owned();
        hz.gemm(-1.0, &h.columns(nqc, 12), &dz, 1.0);
        let mut red = hz.rows(0, nqc).clone_owned();
        red.gemm_tr(-1.0, &dz, &hz.rows(nqc, 12), 1.0);
        Ok(Some(negative_part(&red)))
    }

    /// Fills `s.block_jac` with pair `p`'s dense Jacobian block at its
    /// unknowns `zp` (the scratch must be updated to the knot's `q`);
    /// `fields`: both bodies' fields at the contact points of `zp`, where
    /// known ([`SolvedJacobians::fields`]).
    fn fill_jacobian_block(
        &self,
        s: &mut Scratch,
        p: usize,
        zp: &[f64],
        fields: Option<(FieldAt, FieldAt)>,
    ) -> Result<(), EvalError> {
        let layout = &self.pairs[p];
        let z = unknowns(self.form, zp);
        let field = self.form.field();
        let full = self.form == MottForm::Full;
        let (e_x, e_g) = if full { (7, 10) } else { (6, 9) };
        let (ba, bb) = (&self.bodies[layout.a], &self.bodies[layout.b]);
        let (fa, fb) = fields.unwrap_or_else(|| {
            (
                field_at(&ba.shape, field, &z.ua),
                field_at(&bb.shape, field, &z.ub),
            )
        });
        let (ra, rb) = (s.ws.pose(ba.link).rotation, s.ws.pose(bb.link).rotation);
        let nqc = layout.q.len();
        let zc = |i: usize| nqc + i;
        s.block_jac.as_mut_slice().fill(0.0);
        // Direction rows (sign: full + for a and b; literal - for a, + for b).
        let (sa, sb) = if full { (1.0, 1.0) } else { (-1.0, 1.0) };
        map_err(
            self.model
                .direction_jacobian(&s.ws, ba.link, &fa.d, &mut s.jac3),
        )?;
        Self::add_q_rows(&mut s.block_jac, &s.jac3, layout, 0, sa);
        map_err(
            self.model
                .direction_jacobian(&s.ws, bb.link, &fb.d, &mut s.jac3),
        )?;
        Self::add_q_rows(&mut s.block_jac, &s.jac3, layout, 3, sb);
        let (rda, rdb) = (ra * fa.dd, rb * fb.dd);
        for r in 0..3 {
            for c in 0..3 {
                s.block_jac[(r, zc(UA + c))] = sa * rda[(r, c)];
                s.block_jac[(3 + r, zc(UB + c))] = sb * rdb[(r, c)];
            }
            if full {
                s.block_jac[(r, zc(A + r))] = -z.la;
                s.block_jac[(3 + r, zc(A + r))] = z.lb;
                s.block_jac[(r, zc(LA))] = -z.a[r];
                s.block_jac[(3 + r, zc(LB))] = z.a[r];
                s.block_jac[(6, zc(A + r))] = z.a[r];
            } else {
                s.block_jac[(r, zc(A + r))] = 1.0;
                s.block_jac[(3 + r, zc(A + r))] = 1.0;
            }
        }
        // Offset rows.
        map_err(
            self.model
                .point_jacobian(&s.ws, bb.link, &Point3::from(z.ub), &mut s.jac3),
        )?;
        Self::add_q_rows(&mut s.block_jac, &s.jac3, layout, e_x, 1.0);
        map_err(
            self.model
                .point_jacobian(&s.ws, ba.link, &Point3::from(z.ua), &mut s.jac3),
        )?;
        Self::add_q_rows(&mut s.block_jac, &s.jac3, layout, e_x, -1.0);
        for r in 0..3 {
            for c in 0..3 {
                s.block_jac[(e_x + r, zc(UA + c))] = -ra[(r, c)];
                s.block_jac[(e_x + r, zc(UB + c))] = rb[(r, c)];
            }
            s.block_jac[(e_x + r, zc(A + r))] = -z.phi;
            s.block_jac[(e_x + r, zc(PHI))] = -z.a[r];
            s.block_jac[(e_g, zc(UA + r))] = fa.grad[r];
            s.block_jac[(e_g + 1, zc(UB + r))] = fb.grad[r];
        }
        Ok(())
    }

    /// Fills `s.block_hess` (lower triangle) with pair `p`'s dense Hessian
    /// block of `l . F_p` at its unknowns `zp`.
    fn fill_hessian_block(
        &self,
        s: &mut Scratch,
        p: usize,
        zp: &[f64],
        l: &[f64],
    ) -> Result<(), EvalError> {
        let layout = &self.pairs[p];
        let z = unknowns(self.form, zp);
        let field = self.form.field();
        let full = self.form == MottForm::Full;
        let (e_x, e_g) = if full { (7, 10) } else { (6, 9) };
        let v3 = |i: usize| Vector3::new(l[i], l[i + 1], l[i + 2]);
        // World weights of the direction rows of a and b, and of the
        // offset rows.
        let (mu_a, mu_b) = if full {
            (v3(0), v3(3))
        } else {
            (-v3(0), v3(3))
        };
        let mu_x = v3(e_x);
        let (ga_w, gb_w) = (l[e_g], l[e_g + 1]);
        let (ba, bb) = (&self.bodies[layout.a], &self.bodies[layout.b]);
        let (ra, rb) = (s.ws.pose(ba.link).rotation, s.ws.pose(bb.link).rotation);
        // The fields and the third derivatives of g through them, contracted
        // with the body-frame weights (closed form).
        let (fa, ca) = field_and_contraction(&ba.shape, field, &z.ua, &(ra.transpose() * mu_a));
        let (fb, cb) = field_and_contraction(&bb.shape, field, &z.ub, &(rb.transpose() * mu_b));
        let nqc = layout.q.len();
        let zc = |i: usize| nqc + i;
        s.block_hess.as_mut_slice().fill(0.0);

        // q-q: directions and points.
        map_err(self.model.direction_hessian_contraction(
            &s.ws,
            ba.link,
            &fa.d,
            &mu_a,
            &mut s.hess_n,
        ))?;
        Self::add_qq(s, layout);
        map_err(self.model.direction_hessian_contraction(
            &s.ws,
            bb.link,
            &fb.d,
            &mu_b,
            &mut s.hess_n,
        ))?;
        Self::add_qq(s, layout);
        map_err(self.model.point_hessian_contraction(
            &s.ws,
            bb.link,
            &Point3::from(z.ub),
            &mu_x,
            &mut s.hess_n,
        ))?;
        Self::add_qq(s, layout);
        map_err(self.model.point_hessian_contraction(
            &s.ws,
            ba.link,
            &Point3::from(z.ua),
            &-mu_x,
            &mut s.hess_n,
        ))?;
        Self::add_qq(s, layout);

        // q-u: directions (through dd/du) and points (through I).
        self.add_mixed(s, layout, ba.link, &mu_a, &fa.dd, UA);
        self.add_mixed(s, layout, bb.link, &mu_b, &fb.dd, UB);
        self.add_mixed(s, layout, bb.link, &mu_x, &Matrix3::identity(), UB);
        self.add_mixed(s, layout, ba.link, &-mu_x, &Matrix3::identity(), UA);

        // u-u: third derivatives of g through the direction field, and
        // the Hessians of g.
        let ca = ca + fa.hess * ga_w;
        let cb = cb + fb.hess * gb_w;
        for r in 0..3 {
            for c in 0..3 {
                s.block_hess[(zc(UA + r), zc(UA + c))] += ca[(r, c)];
                s.block_hess[(zc(UB + r), zc(UB + c))] += cb[(r, c)];
            }
        }

        // The bilinear terms in a, phi, l.
        for r in 0..3 {
            s.block_hess[(zc(PHI), zc(A + r))] += -mu_x[r];
            if full {
                s.block_hess[(zc(A + r), zc(A + r))] += l[6];
                s.block_hess[(zc(LA), zc(A + r))] += -l[r];
                s.block_hess[(zc(LB), zc(A + r))] += l[3 + r];
            }
        }
        Ok(())
    }

    /// Calls `f` with pair `p`'s variables and its dense Jacobian block at
    /// `q` and its unknowns `zp`, for the reduced (bi-level) MOTT
    /// evaluator: `rows x (nq_p + nz)`, columns: the pair's variables then
    /// its unknowns.
    pub(crate) fn with_pair_jacobian<T>(
        &self,
        q: &[f64],
        p: usize,
        zp: &[f64],
        f: impl FnOnce(&[usize], DMatrixView<'_, f64>) -> T,
    ) -> Result<T, EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, q)?;
        let layout = &self.pairs[p];
        let cols = layout.q.len() + self.form.unknowns();
        self.fill_jacobian_block(s, p, zp, None)?;
        Ok(f(
            &layout.q,
            s.block_jac.view((0, 0), (self.form.rows(), cols)),
        ))
    }

    /// Calls `f` with the lower triangle of pair `p`'s Hessian of
    /// `l . F_p` at `q` and its unknowns `zp` (columns as in
    /// [`Self::with_pair_jacobian`]; the entries above the diagonal are
    /// not set).
    pub(crate) fn with_pair_hessian<T>(
        &self,
        q: &[f64],
        p: usize,
        zp: &[f64],
        l: &[f64],
        f: impl FnOnce(DMatrixView<'_, f64>) -> T,
    ) -> Result<T, EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, q)?;
        let cols = self.pairs[p].q.len() + self.form.unknowns();
        self.fill_hessian_block(s, p, zp, l)?;
        Ok(f(s.block_hess.view((0, 0), (cols, cols))))
    }

    /// The world poses of the two bodies of pair `p` at `q`.
    pub(crate) fn pair_poses(
        &self,
        q: &[f64],
        p: usize,
    ) -> Result<(mott_geometry::Pose, mott_geometry::Pose), EvalError> {
        let mut guard = self.lock();
        let s = &mut *guard;
        self.update(s, q)?;
        let layout = &self.pairs[p];
        let pose = |b: usize| s.ws.pose(self.bodies[b].link).to_pose();
        Ok((pose(layout.a), pose(layout.b)))
    }

    /// Pair `p` at the inputs `x` of the full-rank form: its two bodies,
    /// their world poses at the configuration, and its unknowns.
    fn full_pair_at(
        &self,
        x: &[f64],
        p: usize,
    ) -> Result<
        (
            &CollisionBody,
            mott_geometry::Pose,
            &CollisionBody,
            mott_geometry::Pose,
            FullUnknowns,
        ),
        EvalError,
    > {
        let (pa, pb) = self.pair_poses(&x[..self.nq], p)?;
        let off = self.unknowns_offset(p);
        let z = SVector::<f64, 12>::from_column_slice(&x[off..off + self.form.unknowns()]);
        let layout = &self.pairs[p];
        Ok((
            &self.bodies[layout.a],
            pa,
            &self.bodies[layout.b],
            pb,
            FullUnknowns::from_vector(&z),
        ))
    }

    /// The bodies.
    pub(crate) fn bodies(&self) -> &[CollisionBody] {
        &self.bodies
    }
}

fn map_err<T>(r: mott_kinematics::Result<T>) -> Result<T, EvalError> {
    r.map_err(|e| EvalError::new(e.to_string()))
}
