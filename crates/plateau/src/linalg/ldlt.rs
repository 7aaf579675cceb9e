//! Sparse $LDL^\top$ factorisation $P A P^\top = L D L^\top$ of a symmetric (possibly indefinite)
//! matrix on the same symbolic analysis as the Cholesky factorisation ([`SymbolicCholesky`]), and
//! the inertia it reveals.
//!
//! faer 0.24's sparse $LDL^\top$ pivots only on the diagonal, in the fill-reducing order of the
//! analysis (no Bunch–Kaufman pivoting across supernodes; its "intranode" $LBL^\top$ pivots only
//! inside a supernode). For the matrices factored here — a shifted stiffness matrix
//! $L - \sigma M$ and the normal Hessian of the area at a critical surface — this is the classical
//! approach of shift-invert eigensolvers and of spectrum slicing: when the factorisation completes,
//! Sylvester's law of inertia gives the number of negative, zero and positive eigenvalues of $A$
//! as the signs of $D$. A pivot that is exactly zero is reported as
//! [`SolveError::Singular`]; [`Ldlt::pivot_ratio`] tells how close the factorisation came to
//! breaking down (a tiny ratio means the shift is nearly an eigenvalue).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::{LdltError, LdltRegularization};
use faer::sparse::linalg::cholesky as fc;
use faer::sparse::SparseColMatRef;
use faer::{Conj, MatMut, Side, Spec};

use super::cholesky::factor_values;
use super::{check_rhs, SolveError, SymbolicCholesky};

/// The inertia of a symmetric matrix: how many of its eigenvalues are negative, zero and positive
/// (Sylvester's law of inertia, read off the pivots of an $LDL^\top$ factorisation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Inertia {
    /// Number of negative eigenvalues.
    pub negative: usize,
    /// Number of zero eigenvalues (pivots exactly zero; a completed factorisation has none).
    pub zero: usize,
    /// Number of positive eigenvalues.
    pub positive: usize,
}

impl Inertia {
    /// The signs of `pivots` (a NaN counts as zero).
    pub(crate) fn of(pivots: impl IntoIterator<Item = f64>) -> Inertia {
        let mut inertia = Inertia {
            negative: 0,
            zero: 0,
            positive: 0,
        };
        for d in pivots {
            if d < 0.0 {
                inertia.negative += 1;
            } else if d > 0.0 {
                inertia.positive += 1;
            } else {
                inertia.zero += 1;
            }
        }
        inertia
    }
}

/// $\min|p| / \max|p|$ over `pivots` (0 if all vanish).
pub(crate) fn pivot_ratio(pivots: impl IntoIterator<Item = f64>) -> f64 {
    let (min, max) = pivots
        .into_iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
            (lo.min(p.abs()), hi.max(p.abs()))
        });
    if max > 0.0 {
        min / max
    } else {
        0.0
    }
}

/// A numeric sparse $LDL^\top$ factorisation built on a [`SymbolicCholesky`]. Shape n×n; only the
/// lower triangle of the matrix is read.
pub struct Ldlt {
    symbolic: SymbolicCholesky,
    values: Vec<f64>,
    workspace: MemBuffer,
    failed: Option<SolveError>,
}

impl std::fmt::Debug for Ldlt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ldlt")
            .field("symbolic", &self.symbolic)
            .field("failed", &self.failed)
            .finish_non_exhaustive()
    }
}

impl Ldlt {
    /// Factors the symmetric matrix `a` (same pattern as the analysis).
    ///
    /// # Errors
    /// Bad input: [`SolveError::DimensionMismatch`], [`SolveError::PatternMismatch`],
    /// [`SolveError::NonFinite`]. Numerical failure: [`SolveError::Singular`] for an exactly zero
    /// pivot. Resource failure: [`SolveError::OutOfMemory`].
    pub fn factor(
        symbolic: &SymbolicCholesky,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        let values = factor_values(symbolic)?;
        let req = symbolic
            .faer_symbolic()
            .factorize_numeric_ldlt_scratch::<f64>(symbolic.par(), Spec::default());
        let workspace = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        let mut ldlt = Ldlt {
            symbolic: symbolic.clone(),
            values,
            workspace,
            failed: None,
        };
        ldlt.refactor(a)?;
        Ok(ldlt)
    }

    /// Numeric refactorisation with new values on the analysed pattern (no allocation).
    ///
    /// # Errors
    /// As [`Ldlt::factor`]; afterwards the factorisation is unusable until a refactor succeeds.
    pub fn refactor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        let r = self.refactor_inner(a);
        self.failed = r.as_ref().err().cloned();
        r
    }

    fn refactor_inner(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        self.symbolic.check_matrix(a)?;
        let sym = self.symbolic.faer_symbolic();
        let r = sym.factorize_numeric_ldlt(
            &mut self.values,
            a,
            Side::Lower,
            LdltRegularization::default(),
            self.symbolic.par(),
            MemStack::new(&mut self.workspace),
            Spec::default(),
        );
        match r {
            Ok(_) => {}
            Err(LdltError::ZeroPivot { .. }) => return Err(SolveError::Singular),
        }
        // faer stops at an exactly zero pivot but lets ±0 through as a value in some paths;
        // a non-finite pivot means overflow from a near-zero one.
        if self.pivots().iter().any(|d| *d == 0.0 || !d.is_finite()) {
            return Err(SolveError::Singular);
        }
        Ok(())
    }

    /// The supernodal factor (unit lower L with D on its diagonal), if the analysis is
    /// supernodal and the last factorisation succeeded.
    pub(crate) fn supernodal(&self) -> Option<fc::supernodal::SupernodalLdltRef<'_, usize, f64>> {
        match (self.symbolic.faer_symbolic().raw(), &self.failed) {
            (fc::SymbolicCholeskyRaw::Supernodal(s), None) => {
                Some(fc::supernodal::SupernodalLdltRef::new(s, &self.values))
            }
            _ => None,
        }
    }

    /// The diagonal D of the factorisation, in the permuted (elimination) order.
    pub fn pivots(&self) -> Vec<f64> {
        let sym = self.symbolic.faer_symbolic();
        let mut d = Vec::with_capacity(self.symbolic.n());
        match sym.raw() {
            fc::SymbolicCholeskyRaw::Simplicial(s) => {
                // Each column of the simplicial factor starts with its diagonal entry, which holds D.
                for &start in &s.col_ptr()[..s.nrows()] {
                    d.push(self.values[start]);
                }
            }
            fc::SymbolicCholeskyRaw::Supernodal(s) => {
                let f = fc::supernodal::SupernodalLdltRef::new(s, &self.values);
                for k in 0..s.n_supernodes() {
                    let node = f.supernode(k).val();
                    for j in 0..node.ncols() {
                        d.push(node[(j, j)]);
                    }
                }
            }
        }
        d
    }

    /// The inertia of the factored matrix (Sylvester's law of inertia: the signs of D).
    pub fn inertia(&self) -> Inertia {
        Inertia::of(self.pivots())
    }

    /// $\min_i |D_{ii}| / \max_i |D_{ii}|$: how far the factorisation was from breaking down
    /// (1 for a multiple of the identity, tiny when the matrix is nearly singular).
    pub fn pivot_ratio(&self) -> f64 {
        pivot_ratio(self.pivots())
    }

    /// Solves $A X = B$ in place for all columns of `rhs` (n×k).
    ///
    /// # Errors
    /// [`SolveError::DimensionMismatch`] if `rhs` does not have n rows, [`SolveError::NonFinite`]
    /// for a NaN/∞ in `rhs`, the error of the last factorisation if it failed, and
    /// [`SolveError::OutOfMemory`].
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let n = self.symbolic.n();
        check_rhs(rhs.as_ref(), n)?;
        if n == 0 || rhs.ncols() == 0 {
            return Ok(());
        }
        let sym = self.symbolic.faer_symbolic();
        let par = self.symbolic.par();
        let req: StackReq = sym.solve_in_place_scratch::<f64>(rhs.ncols(), par);
        let mut mem = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        let ldlt = fc::LdltRef::new(sym, &self.values);
        ldlt.solve_in_place_with_conj(Conj::No, rhs, par, MemStack::new(&mut mem));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{CholeskyOptions, SupernodalThreshold};
    use faer::sparse::{SparseColMat, Triplet};
    use faer::Mat;

    /// The tridiagonal matrix tridiag(-1, 2, -1) - s·I of size n: eigenvalues
    /// 2 - 2cos(kπ/(n+1)) - s, k = 1..n.
    fn shifted_tridiag(n: usize, s: f64) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for i in 0..n {
            t.push(Triplet::new(i, i, 2.0 - s));
            if i + 1 < n {
                t.push(Triplet::new(i + 1, i, -1.0));
                t.push(Triplet::new(i, i + 1, -1.0));
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    #[test]
    fn inertia_counts_eigenvalues_below_the_shift_and_solves() {
        let n = 50;
        for supernodal in [
            SupernodalThreshold::FORCE_SIMPLICIAL,
            SupernodalThreshold::FORCE_SUPERNODAL,
        ] {
            let opts = CholeskyOptions {
                supernodal,
                ..Default::default()
            };
            for s in [-0.1, 0.3, 1.7, 3.5] {
                let a = shifted_tridiag(n, s);
                let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
                let f = Ldlt::factor(&sym, a.as_ref()).unwrap();
                let expected = (1..=n)
                    .filter(|&k| {
                        2.0 - 2.0 * (k as f64 * std::f64::consts::PI / (n as f64 + 1.0)).cos() < s
                    })
                    .count();
                let inertia = f.inertia();
                assert_eq!(inertia.negative, expected, "shift {s}");
                assert_eq!(inertia.positive, n - expected, "shift {s}");
                // Solve A x = b for x = (1, 2, ..., n) and compare.
                let x: Vec<f64> = (0..n).map(|i| (i + 1) as f64).collect();
                let mut b = Mat::<f64>::zeros(n, 1);
                for i in 0..n {
                    let mut v = (2.0 - s) * x[i];
                    if i > 0 {
                        v -= x[i - 1];
                    }
                    if i + 1 < n {
                        v -= x[i + 1];
                    }
                    b[(i, 0)] = v;
                }
                f.solve_in_place(b.as_mut()).unwrap();
                for i in 0..n {
                    assert!(
                        (b[(i, 0)] - x[i]).abs() < 1e-8 * n as f64,
                        "shift {s} row {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn an_exactly_singular_matrix_is_an_error() {
        // tridiag(-1, 2, -1) with zero row sums at the ends: the path-graph Laplacian, singular.
        let n = 6;
        let mut t = Vec::new();
        for i in 0..n {
            let deg = if i == 0 || i + 1 == n { 1.0 } else { 2.0 };
            t.push(Triplet::new(i, i, deg));
            if i + 1 < n {
                t.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        let a = SparseColMat::try_new_from_triplets(n, n, &t).unwrap();
        let opts = CholeskyOptions {
            ordering: crate::linalg::SymmetricOrdering::Identity,
            ..Default::default()
        };
        let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
        assert_eq!(
            Ldlt::factor(&sym, a.as_ref()).unwrap_err(),
            SolveError::Singular
        );
    }
}
