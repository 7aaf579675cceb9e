//! The sparse $LDL^\top$ factorisation of a symmetric, possibly indefinite matrix split across a
//! vertex separator into two halves factored and solved on two threads: the indefinite
//! counterpart of [`split`](super::split)'s Cholesky factorisation, on the same analysis.
//!
//! Number the unknowns $(P_0, P_1, S)$ with no entry coupling $P_0$ and $P_1$. Half i factors
//! the principal submatrix $K_i$ of A on $P_i \cup S$ by the sparse $LDL^\top$ of
//! [`Ldlt`] (diagonal pivots in the analysis' order):
//!
//! $$K_i = \begin{pmatrix} L_i & \\ L_{Si} & M_i \end{pmatrix}
//!   \begin{pmatrix} D_i & \\ & E_i \end{pmatrix}
//!   \begin{pmatrix} L_i & \\ L_{Si} & M_i \end{pmatrix}^{\top},\qquad
//!   M_i E_i M_i^\top = A_{SS} - L_{Si} D_i L_{Si}^\top ,$$
//!
//! with unit lower triangular $L_i$, $M_i$, and with $A_{SS}$ replaced by $c\,I$ in $K_i$:
//! $M_i E_i M_i^\top = cI - W_i$, $W_i = L_{Si} D_i L_{Si}^\top$. The Schur complement of the
//! separator is then $\Sigma = A_{SS} - W_0 - W_1 = A_{SS} - 2cI + M_0E_0M_0^\top + M_1E_1M_1^\top$,
//! an |S|×|S| symmetric matrix factored densely by Bunch–Kaufman ($LBL^\top$ with 1×1 and 2×2
//! pivots). So the separator, where the whole matrix's unpivoted elimination would take its last
//! and least controlled pivots, is eliminated with pivoting.
//!
//! **Why c I.** With $A_{SS}$ itself in the halves (as the Cholesky split has it), each half's
//! trailing block $A_{SS} - W_i$ is an indefinite matrix that no pivot of the whole factorisation
//! sees, eliminated without pivoting: on the CMC Newton systems of a cube relaxing to a sphere
//! its pivots grew, and Newton stalled at a gradient ratio of 5e-9 where the unsplit
//! factorisation converged quadratically. With c above the largest eigenvalue of $W_i$ the
//! trailing block is positive definite, its elimination stable, and the cancellation in Σ costs
//! about $\varepsilon c$. c starts at [`TRAILING_SHIFT`] times the largest entry of A and grows
//! by that factor while a trailing pivot is not positive.
//!
//! **Inertia.** By Haynsworth's additivity of inertia over a Schur complement, the inertia of A
//! is that of $D_0$, plus that of $D_1$, plus that of Σ (the signs of its 1×1 pivots and of the
//! eigenvalues of its 2×2 ones).
//!
//! **Solve.** Each half runs its unit lower substitution on $(b_i, 0)$, which leaves $z_i$ in its
//! own rows and $-M_i^{-1}L_{Si}z_i$ in the separator's; then
//! $\Sigma x_S = b_S + M_0 y_0 + M_1 y_1$ (y the separator rows); then each half scales its own
//! rows by $D_i^{-1}$, puts $M_i^\top x_S$ in the separator rows and runs its unit upper
//! substitution, which returns $x_i = L_i^{-\top}(D_i^{-1}z_i - L_{Si}^\top x_S)$.
//!
//! A zero pivot in a half is reported as singular, like one of the whole factorisation.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::lblt as bunch_kaufman;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{matmul as triangular_matmul, BlockStructure};
use faer::linalg::triangular_solve::{
    solve_unit_lower_triangular_in_place, solve_unit_upper_triangular_in_place,
};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Col, Conj, Mat, MatMut, MatRef, Par, Spec};

use super::ldlt::{pivot_ratio, Inertia, Ldlt};
use super::split::{
    check_square, read_trailing, solve_split, Analysis, HalfAnalysis, SplitAnalysis, SplitSolve,
};
use super::SolveError;

/// The separator block of each half is $c\,I$ with c this many times the largest entry of A,
/// and grows by the same factor while a half's trailing block $cI - W_i$ is not positive
/// definite (module docs). On the cube at volume 1 with n = 64 (74k DOFs), c = max|a| needed a
/// second factorisation 21 times in 52 and 100·max|a| twice; with c = max|a| the Newton runs had
/// stalled at a gradient ratio of 5e-9 with A_SS itself in the halves.
const TRAILING_SHIFT: f64 = 100.0;

/// Refactorisations of the halves with a larger c, at most, before the last one is used as it is.
const TRAILING_RETRIES: usize = 3;

/// A numeric $LDL^\top$ factorisation on an [`Analysis`]: one sparse [`Ldlt`], or two halves
/// and a separator ([`SplitLdlt`]).
#[derive(Debug)]
pub(crate) enum LdltFactor {
    Whole(Ldlt),
    Split(Box<SplitLdlt>),
}

impl LdltFactor {
    /// Factors `a`, given on the analysed (renumbered) pattern.
    ///
    /// # Errors
    /// As [`Ldlt::factor`]: [`SolveError::Singular`] for a zero pivot, in a half or in the
    /// separator's Schur complement.
    pub(crate) fn new(
        analysis: &Analysis,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        match analysis {
            Analysis::Whole(s) => Ldlt::factor(s, a).map(LdltFactor::Whole),
            Analysis::Split(s) => SplitLdlt::factor(s, a).map(|f| LdltFactor::Split(Box::new(f))),
        }
    }

    /// Numeric refactorisation of `a` on the analysed pattern.
    ///
    /// # Errors
    /// As [`LdltFactor::new`]; afterwards the factorisation is unusable until a refactor
    /// succeeds.
    pub(crate) fn refactor(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), SolveError> {
        match self {
            LdltFactor::Whole(f) => f.refactor(a),
            LdltFactor::Split(f) => f.refactor(a),
        }
    }

    /// The inertia of the factored matrix.
    pub(crate) fn inertia(&self) -> Inertia {
        match self {
            LdltFactor::Whole(f) => f.inertia(),
            LdltFactor::Split(f) => f.inertia,
        }
    }

    /// $\min|p|/\max|p|$ over the pivots (for a split factorisation including the eigenvalues
    /// of the separator's Bunch–Kaufman pivots): tiny when A is nearly singular.
    pub(crate) fn pivot_ratio(&self) -> f64 {
        match self {
            LdltFactor::Whole(f) => f.pivot_ratio(),
            LdltFactor::Split(f) => f.pivot_ratio(),
        }
    }

    /// Solves $A X = B$ in place for every column of `rhs`.
    ///
    /// # Errors
    /// As [`Ldlt::solve_in_place`].
    pub(crate) fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        match self {
            LdltFactor::Whole(f) => f.solve_in_place(rhs),
            LdltFactor::Split(f) => f.solve_in_place(rhs),
        }
    }
}

/// One half's numeric factor: $K_i$'s values, its sparse $LDL^\top$, the trailing block and its
/// product.
#[derive(Debug)]
struct HalfLdlt {
    values: Vec<f64>,
    ldlt: Option<Ldlt>,
    /// $M_i$ below its diagonal and $E_i$ on it (the layout of the sparse factor), |S|×|S|.
    trail: Mat<f64>,
    /// $M_i E_i M_i^\top$ (lower triangle).
    update: Mat<f64>,
    /// $D_i$, the pivots of the half's own rows.
    pivots: Vec<f64>,
}

/// Unit lower triangular substitution $x \leftarrow L^{-1}x$ with the L of a supernodal
/// $LDL^\top$ factor.
fn unit_lower_solve(f: SupernodalLdltRef<'_, usize, f64>, mut x: MatMut<'_, f64>) {
    let k = x.ncols();
    for s in 0..f.symbolic().n_supernodes() {
        let node = f.supernode(s);
        let (start, val, below) = (node.start(), node.val(), node.pattern());
        let width = val.ncols();
        let (top, bottom) = val.split_at_row(width);
        solve_unit_lower_triangular_in_place(top, x.as_mut().subrows_mut(start, width), Par::Seq);
        if below.is_empty() {
            continue;
        }
        let mut tmp = Mat::<f64>::zeros(below.len(), k);
        matmul(
            tmp.as_mut(),
            Accum::Replace,
            bottom,
            x.as_ref().subrows(start, width),
            1.0,
            Par::Seq,
        );
        for j in 0..k {
            for (t, &i) in below.iter().enumerate() {
                x[(i, j)] -= tmp[(t, j)];
            }
        }
    }
}

/// Unit upper triangular substitution $x \leftarrow L^{-\top}x$ with the L of a supernodal
/// $LDL^\top$ factor.
fn unit_upper_solve(f: SupernodalLdltRef<'_, usize, f64>, mut x: MatMut<'_, f64>) {
    let k = x.ncols();
    for s in (0..f.symbolic().n_supernodes()).rev() {
        let node = f.supernode(s);
        let (start, val, below) = (node.start(), node.val(), node.pattern());
        let width = val.ncols();
        let (top, bottom) = val.split_at_row(width);
        if !below.is_empty() {
            let tmp = Mat::<f64>::from_fn(below.len(), k, |t, j| x[(below[t], j)]);
            matmul(
                x.as_mut().subrows_mut(start, width),
                Accum::Add,
                bottom.transpose(),
                tmp.as_ref(),
                -1.0,
                Par::Seq,
            );
        }
        solve_unit_upper_triangular_in_place(
            top.transpose(),
            x.as_mut().subrows_mut(start, width),
            Par::Seq,
        );
    }
}

impl HalfLdlt {
    fn new(ns: usize) -> Self {
        HalfLdlt {
            values: Vec::new(),
            ldlt: None,
            trail: Mat::zeros(ns, ns),
            update: Mat::zeros(ns, ns),
            pivots: Vec::new(),
        }
    }

    fn factored(&self) -> SupernodalLdltRef<'_, usize, f64> {
        self.ldlt
            .as_ref()
            .and_then(Ldlt::supernodal)
            .expect("a factored half, supernodal by analysis")
    }

    /// Factors $K_i$ from the whole matrix's values `a` and forms $M_i E_i M_i^\top$.
    fn factor(&mut self, h: &HalfAnalysis, a: &[f64], shift: f64) -> Result<(), SolveError> {
        self.values.clear();
        self.values.extend(h.src.iter().map(|&p| a[p]));
        // The separator block of K_i is c·I instead of A_SS.
        let p = h.pattern.as_ref();
        for j in h.len..p.ncols() {
            for (pos, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                self.values[pos] = if i == j { shift } else { 0.0 };
            }
        }
        let k = SparseColMatRef::new(h.pattern.as_ref(), &self.values);
        match &mut self.ldlt {
            Some(f) => f.refactor(k)?,
            None => self.ldlt = Some(Ldlt::factor(&h.symbolic, k)?),
        }
        let f = self
            .ldlt
            .as_ref()
            .and_then(Ldlt::supernodal)
            .expect("a factored half, supernodal by analysis");
        read_trailing(
            f.symbolic().supernode_end(),
            |s| f.supernode(s),
            h.len,
            self.trail.as_mut(),
        );
        let ns = self.trail.nrows();
        // M_i E_i, lower triangular with E_i on its diagonal.
        let scaled = Mat::<f64>::from_fn(ns, ns, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Less => 0.0,
            std::cmp::Ordering::Equal => self.trail[(j, j)],
            std::cmp::Ordering::Greater => self.trail[(i, j)] * self.trail[(j, j)],
        });
        triangular_matmul(
            self.update.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Replace,
            scaled.as_ref(),
            BlockStructure::TriangularLower,
            self.trail.transpose(),
            BlockStructure::UnitTriangularUpper,
            1.0,
            Par::Seq,
        );
        let mut pivots = self.ldlt.as_ref().map(Ldlt::pivots).unwrap_or_default();
        pivots.truncate(h.len);
        self.pivots = pivots;
        Ok(())
    }

    /// Unit lower substitution of $K_i$ on $(b_i, 0)$: returns the rows and $M_i y_i$.
    fn forward(&self, h: &HalfAnalysis, b: MatRef<'_, f64>) -> (Mat<f64>, Mat<f64>) {
        let ns = self.trail.nrows();
        let k = b.ncols();
        let mut r = Mat::<f64>::from_fn(h.len + ns, k, |i, j| {
            if i < h.len {
                b[(h.offset + i, j)]
            } else {
                0.0
            }
        });
        unit_lower_solve(self.factored(), r.as_mut());
        let mut my = Mat::<f64>::zeros(ns, k);
        triangular_matmul(
            my.as_mut(),
            BlockStructure::Rectangular,
            Accum::Replace,
            self.trail.as_ref(),
            BlockStructure::UnitTriangularLower,
            r.as_ref().subrows(h.len, ns),
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
        (r, my)
    }

    /// Scales the half's rows of `r` by $D_i^{-1}$, puts $M_i^\top x_S$ in its separator rows and
    /// runs the unit upper substitution; writes $x_i$ into `out`'s rows of $P_i$.
    fn backward(
        &self,
        h: &HalfAnalysis,
        mut r: Mat<f64>,
        xs: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        let ns = self.trail.nrows();
        let k = r.ncols();
        for j in 0..k {
            for (i, d) in self.pivots.iter().enumerate() {
                r[(i, j)] /= d;
            }
        }
        triangular_matmul(
            r.as_mut().subrows_mut(h.len, ns),
            BlockStructure::Rectangular,
            Accum::Replace,
            self.trail.transpose(),
            BlockStructure::UnitTriangularUpper,
            xs,
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
        unit_upper_solve(self.factored(), r.as_mut());
        for j in 0..k {
            for i in 0..h.len {
                out[(i, j)] = r[(i, j)];
            }
        }
    }
}

/// An $LDL^\top$ factorisation on a [`SplitAnalysis`]: two sparse halves and the Bunch–Kaufman
/// factorisation of the separator's Schur complement.
#[derive(Debug)]
pub(crate) struct SplitLdlt {
    analysis: Arc<SplitAnalysis>,
    halves: [HalfLdlt; 2],
    /// The $LBL^\top$ factors of Σ: L below the diagonal, B's diagonal on it.
    schur: Mat<f64>,
    /// The subdiagonal of B (nonzero where a 2×2 pivot starts).
    subdiagonal: Col<f64>,
    /// The eigenvalues of Σ's pivots ([`block_eigenvalues`]).
    schur_pivots: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    inertia: Inertia,
    /// The c of the last factorisation.
    shift: f64,
    failed: Option<SolveError>,
}

/// The eigenvalues of B, block diagonal with the 1×1 and 2×2 pivots of a Bunch–Kaufman
/// factorisation (`diagonal`, and `subdiagonal` nonzero at the first row of a 2×2 pivot): each
/// 1×1 pivot, and $(a + c)/2 \pm \sqrt{((a - c)/2)^2 + s^2}$ for a 2×2 pivot
/// $\begin{pmatrix} a & s\\ s & c\end{pmatrix}$ (of opposite signs exactly when $ac < s^2$).
fn block_eigenvalues(diagonal: impl Fn(usize) -> f64, subdiagonal: &Col<f64>) -> Vec<f64> {
    let n = subdiagonal.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let s = subdiagonal[i];
        if s != 0.0 && i + 1 < n {
            let (a, c) = (diagonal(i), diagonal(i + 1));
            let (mean, radius) = (0.5 * (a + c), (0.5 * (a - c)).hypot(s));
            out.push(mean - radius);
            out.push(mean + radius);
            i += 2;
        } else {
            out.push(diagonal(i));
            i += 1;
        }
    }
    out
}

impl SplitLdlt {
    fn factor(
        analysis: &Arc<SplitAnalysis>,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        let ns = analysis.sizes[2];
        let mut f = SplitLdlt {
            analysis: analysis.clone(),
            halves: [HalfLdlt::new(ns), HalfLdlt::new(ns)],
            schur: Mat::zeros(ns, ns),
            subdiagonal: Col::zeros(ns),
            schur_pivots: Vec::new(),
            perm: vec![0; ns],
            perm_inv: vec![0; ns],
            inertia: Inertia {
                negative: 0,
                zero: 0,
                positive: 0,
            },
            shift: 0.0,
            failed: None,
        };
        f.refactor(a)?;
        Ok(f)
    }

    fn refactor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        let r = self.refactor_inner(a);
        self.failed = r.as_ref().err().cloned();
        r
    }

    fn refactor_inner(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        let an = &*self.analysis;
        let [n0, n1, ns] = an.sizes;
        check_square(a, n0 + n1 + ns)?;
        let v = a.val();
        let largest = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut shift = TRAILING_SHIFT * largest.max(f64::MIN_POSITIVE);
        let mut tries = 0;
        loop {
            let [f0, f1] = &mut self.halves;
            let (r0, r1) = rayon::join(
                || f0.factor(&an.halves[0], v, shift),
                || f1.factor(&an.halves[1], v, shift),
            );
            r0?;
            r1?;
            let definite = self
                .halves
                .iter()
                .all(|h| (0..ns).all(|i| h.trail[(i, i)] > 0.0));
            tries += 1;
            if definite || tries > TRAILING_RETRIES {
                break;
            }
            shift *= TRAILING_SHIFT;
        }
        self.shift = shift;
        // Σ = A_SS − W₀ − W₁ with W_i = cI − M_iE_iM_iᵀ (lower triangle).
        let (u0, u1) = (&self.halves[0].update, &self.halves[1].update);
        for j in 0..ns {
            for i in j..ns {
                self.schur[(i, j)] = u0[(i, j)] + u1[(i, j)];
            }
            self.schur[(j, j)] -= 2.0 * shift;
        }
        for &(pos, i, j) in &an.separator {
            self.schur[(i, j)] += v[pos];
        }
        let params: Spec<bunch_kaufman::factor::LbltParams, f64> = Spec::default();
        let req =
            bunch_kaufman::factor::cholesky_in_place_scratch::<usize, f64>(ns, Par::Seq, params);
        let mut mem = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        bunch_kaufman::factor::cholesky_in_place(
            self.schur.as_mut(),
            self.subdiagonal.as_diagonal_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut mem),
            params,
        );
        let schur = &self.schur;
        self.schur_pivots = block_eigenvalues(|i| schur[(i, i)], &self.subdiagonal);
        if Inertia::of(self.schur_pivots.iter().copied()).zero > 0
            || (0..ns).any(|i| !schur[(i, i)].is_finite())
        {
            return Err(SolveError::Singular);
        }
        self.inertia = Inertia::of(self.pivots());
        Ok(())
    }

    /// The pivots: $D_0$'s, $D_1$'s, and the eigenvalues of Σ's 1×1 and 2×2 Bunch–Kaufman
    /// pivots, whose signs are the inertia of A (module docs).
    fn pivots(&self) -> impl Iterator<Item = f64> + '_ {
        self.halves
            .iter()
            .flat_map(|h| h.pivots.iter().copied())
            .chain(self.schur_pivots.iter().copied())
    }

    /// $\min|p|/\max|p|$ over the [pivots](Self::pivots): how far the factorisation was from
    /// breaking down, as [`Ldlt::pivot_ratio`] for the whole one (the values differ, as the
    /// elimination orders do).
    fn pivot_ratio(&self) -> f64 {
        pivot_ratio(self.pivots())
    }

    fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        solve_split(vec![(self as &dyn SplitSolve<f64>, rhs)])
    }
}

impl SplitSolve<f64> for SplitLdlt {
    fn sizes(&self) -> [usize; 3] {
        self.analysis.sizes
    }

    fn ready(&self) -> Result<(), SolveError> {
        self.failed.clone().map_or(Ok(()), Err)
    }

    fn forward(&self, i: usize, b: MatRef<'_, f64>) -> (Mat<f64>, Mat<f64>) {
        self.halves[i].forward(&self.analysis.halves[i], b)
    }

    fn separator(&self, mut xs: MatMut<'_, f64>) -> Result<(), SolveError> {
        let ns = self.analysis.sizes[2];
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, ns);
        let req =
            bunch_kaufman::solve::solve_in_place_scratch::<usize, f64>(ns, xs.ncols(), Par::Seq);
        let mut mem = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        bunch_kaufman::solve::solve_in_place_with_conj(
            self.schur.as_ref(),
            self.schur.diagonal(),
            self.subdiagonal.as_diagonal(),
            Conj::No,
            perm,
            xs.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        Ok(())
    }

    fn backward(&self, i: usize, rows: Mat<f64>, xs: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        self.halves[i].backward(&self.analysis.halves[i], rows, xs, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::nested_dissection::dissection;
    use crate::linalg::split::renumber_dissected;
    use crate::linalg::split::tests::{grid, lower_pattern};
    use crate::linalg::symmetric_adjacency;

    /// The graph Laplacian of the lower-triangle `pattern` minus σ I, in the pattern's order:
    /// indefinite for σ inside its spectrum.
    fn shifted(pattern: &faer::sparse::SymbolicSparseColMat<usize>, sigma: f64) -> Vec<f64> {
        let (ptr, _) = symmetric_adjacency(pattern.as_ref());
        (0..pattern.ncols())
            .flat_map(|j| {
                let degree = (ptr[j + 1] - ptr[j]) as f64;
                pattern
                    .row_idx_of_col_raw(j)
                    .iter()
                    .map(move |&i| if i == j { degree - sigma } else { -1.0 })
            })
            .collect()
    }

    /// A triangulated nx × ny grid's lower-triangle pattern, its geometric nested dissection
    /// and the pattern renumbered and analysed split at the dissection's first cut.
    fn split_grid(
        nx: usize,
        ny: usize,
    ) -> (
        usize,
        faer::sparse::SymbolicSparseColMat<usize>,
        crate::linalg::nested_dissection::Dissection,
        crate::linalg::cholesky::Renumbered<Analysis>,
    ) {
        let (n, edges) = grid(nx, ny);
        let pattern = lower_pattern(n, &edges);
        let points: Vec<glam::DVec3> = (0..n)
            .map(|v| glam::DVec3::new((v % nx) as f64, (v / nx) as f64, 0.0))
            .collect();
        let d = dissection(pattern.as_ref(), &points).unwrap();
        let r = renumber_dissected(pattern.as_ref(), d.order.clone(), d.top)
            .unwrap()
            .expect("a usable cut");
        (n, pattern, d, r)
    }

    #[test]
    fn the_split_ldlt_of_an_indefinite_matrix_solves_and_counts_its_negative_eigenvalues() {
        // A triangulated 40 × 30 grid's graph Laplacian shifted into its spectrum, split at the
        // first cut of a geometric nested dissection.
        let (nx, ny) = (40, 30);
        let (n, pattern, _, r) = split_grid(nx, ny);
        assert!(matches!(r.symbolic, Analysis::Split(_)));
        for sigma in [0.37, 2.5, 5.9] {
            let values = r.entries_to_new(&shifted(&pattern, sigma));
            let a = SparseColMatRef::new(r.pattern.as_ref(), &values);
            let dense = a.to_dense();
            let full =
                Mat::<f64>::from_fn(
                    n,
                    n,
                    |i, j| if i >= j { dense[(i, j)] } else { dense[(j, i)] },
                );
            // The negative eigenvalues of the dense matrix.
            let eig = full.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
            let negative = eig.iter().filter(|&&e| e < 0.0).count();
            assert!(negative > 0 && negative < n, "σ = {sigma}: {negative}");
            assert!(
                eig.iter().all(|e| e.abs() > 1e-8),
                "σ = {sigma} near an eigenvalue"
            );

            let f = LdltFactor::new(&r.symbolic, a).unwrap();
            assert!(matches!(f, LdltFactor::Split(_)));
            let inertia = f.inertia();
            assert_eq!(
                (inertia.negative, inertia.zero, inertia.positive),
                (negative, 0, n - negative),
                "σ = {sigma}"
            );
            // Two right-hand sides at once.
            let b = Mat::<f64>::from_fn(n, 2, |i, j| ((i * 7 + 3 * j) % 11) as f64 - 5.0);
            let mut x = b.clone();
            f.solve_in_place(x.as_mut()).unwrap();
            let ax = &full * &x;
            let residual = (0..n)
                .flat_map(|i| (0..2).map(move |j| (i, j)))
                .map(|(i, j)| (ax[(i, j)] - b[(i, j)]).abs())
                .fold(0.0, f64::max);
            assert!(residual < 1e-10, "σ = {sigma}: residual {residual:e}");
        }
    }

    #[test]
    fn a_refactored_split_ldlt_takes_the_new_values_and_a_wrong_size_is_an_error() {
        let (nx, ny) = (24, 20);
        let (n, pattern, _, r) = split_grid(nx, ny);
        let first = r.entries_to_new(&shifted(&pattern, -0.5));
        let mut f = LdltFactor::new(
            &r.symbolic,
            SparseColMatRef::new(r.pattern.as_ref(), &first),
        )
        .unwrap();
        // L + 0.5 I is positive definite.
        assert_eq!(f.inertia().negative, 0);
        let second = r.entries_to_new(&shifted(&pattern, 3.3));
        let a = SparseColMatRef::new(r.pattern.as_ref(), &second);
        f.refactor(a).unwrap();
        // The same count as the whole factorisation of the same matrix.
        let whole = crate::linalg::cholesky::Renumbered::new(
            pattern.as_ref(),
            &crate::linalg::CholeskyOptions::default(),
        )
        .unwrap();
        let unsplit = Ldlt::factor(
            &whole.symbolic,
            SparseColMatRef::new(
                whole.pattern.as_ref(),
                &whole.entries_to_new(&shifted(&pattern, 3.3)),
            ),
        )
        .unwrap();
        assert_eq!(f.inertia(), unsplit.inertia());
        assert!(f.inertia().negative > 0);
        let mut short = Mat::<f64>::zeros(n - 1, 1);
        assert!(matches!(
            f.solve_in_place(short.as_mut()),
            Err(SolveError::DimensionMismatch { .. })
        ));
    }

    #[test]
    fn a_half_with_a_nearly_singular_block_still_gives_the_inertia_and_the_solution() {
        // σ 1e-6 below an eigenvalue of the first half's own block A₀₀: W₀ = A_S0 A₀₀⁻¹ A_0S has
        // an eigenvalue some 10⁶ times larger than the entries of A, so the trailing blocks need
        // c raised (`TRAILING_SHIFT`) before they are positive definite.
        let (nx, ny) = (16, 12);
        let (n, pattern, d, r) = split_grid(nx, ny);
        let dense_of = |values: &[f64]| {
            let a = SparseColMatRef::new(r.pattern.as_ref(), values).to_dense();
            Mat::<f64>::from_fn(n, n, |i, j| if i >= j { a[(i, j)] } else { a[(j, i)] })
        };
        let n0 = d.top[0];
        let base = dense_of(&r.entries_to_new(&shifted(&pattern, 0.0)));
        let block = Mat::<f64>::from_fn(n0, n0, |i, j| base[(i, j)]);
        let eig = block.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let sigma = eig[n0 / 3] - 1e-6;
        let values = r.entries_to_new(&shifted(&pattern, sigma));
        let full = dense_of(&values);
        let whole_eig = full.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let negative = whole_eig.iter().filter(|&&e| e < 0.0).count();
        let f = LdltFactor::new(
            &r.symbolic,
            SparseColMatRef::new(r.pattern.as_ref(), &values),
        )
        .unwrap();
        let LdltFactor::Split(split) = &f else {
            panic!("not split")
        };
        let largest = values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // c had to grow past its first value.
        assert!(split.shift > TRAILING_SHIFT * largest, "{:e}", split.shift);
        assert_eq!(f.inertia().negative, negative);
        let b = Mat::<f64>::from_fn(n, 1, |i, _| ((i * 5) % 7) as f64 - 3.0);
        let mut x = b.clone();
        f.solve_in_place(x.as_mut()).unwrap();
        let ax = &full * &x;
        let xmax = (0..n).fold(0.0f64, |m, i| m.max(x[(i, 0)].abs()));
        let residual = (0..n).fold(0.0f64, |m, i| m.max((ax[(i, 0)] - b[(i, 0)]).abs()));
        // Backward error: the residual against |A| |x|, as for any LDLᵀ.
        assert!(
            residual < 1e-9 * largest * xmax,
            "residual {residual:e}, |x| {xmax:e}"
        );
    }
}
