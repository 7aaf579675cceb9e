//! The generalised symmetric eigenproblem $L u = \lambda M u$ ($L$ symmetric, $M$ symmetric
//! positive definite: the full P1 mass matrix of Polthier eq. (2.9) or a lumped, diagonal one) for
//! the `k` eigenvalues nearest a shift σ, by shift-invert Lanczos with thick (Krylov–Schur)
//! restarts.
//!
//! **Method.** The operator $\mathrm{OP} = (L - \sigma M)^{-1} M$ is self-adjoint in the
//! $M$-inner product $\langle x, y\rangle_M = x^\top M y$, and $L u = \lambda M u$ if and only if
//! $\mathrm{OP}\,u = \theta u$ with $\theta = 1/(\lambda - \sigma)$: the eigenvalues nearest σ
//! become the largest in modulus. $L - \sigma M$ is factored once — by the sparse Cholesky
//! factorisation when it is positive definite (σ below the spectrum, e.g. σ slightly negative for
//! a stiffness matrix), by the sparse $LDL^\top$ factorisation otherwise ([`super::ldlt`]), whose
//! inertia also gives the number of eigenvalues below σ (Sylvester). From
//! [`EigenOptions::split_min`] unknowns on, both are split across a separator into two halves
//! factored and solved on two threads (`linalg::split`, `linalg::split_ldlt`): on the converged
//! 200k-vertex catenoid a Lanczos step (solve and reorthogonalisation) took about 30 ms against
//! 49 ms whole, and `plateau index` 3.92 against 4.67 s (medians of 4 alternating runs, same
//! output to the last digit). A Krylov basis $V$ is built
//! $M$-orthonormal with full reorthogonalisation (classical Gram–Schmidt, applied twice), so that
//! $\mathrm{OP}\,V_m = V_m T_m + v_{m+1} b^\top$ with $T_m$ symmetric. Ritz pairs of $T_m$ are
//! tested by their estimates $|b^\top y|$; then the decomposition is truncated to the
//! $p = k + \lfloor (m-k)/2\rfloor$ Ritz vectors nearest σ (the Krylov–Schur restart, which keeps
//! $T_p$ diagonal with an arrow row $b$) and expanded again. A single Krylov vector sees only
//! one copy of an exactly multiple eigenvalue (icosahedral symmetry makes l(l+1) exactly
//! multiple on an icosphere), so a converged set is verified (**Completeness**, below).
//!
//! **Completeness.** When σ lies below the spectrum (the Cholesky factorisation succeeded, so
//! the wanted eigenvalues are the k lowest), an inertia count certifies the set first: with
//! j ≥ k converged Ritz values $\tilde\lambda_1 \le \dots \le \tilde\lambda_j$ and a
//! converged $\tilde\lambda_{j+1}$ at least 1e-3 (relative to $\tilde\lambda_j - \sigma$)
//! above $\tilde\lambda_j$, $L - \tau M$ with τ halfway between them is factored by
//! $LDL^\top$ on the same ordering. By Sylvester's law (and Haynsworth's formula under
//! constraints) it has as many negative eigenvalues as there are eigenvalues below τ; j
//! orthonormal Ritz vectors with small residuals account for j of them, so a count of exactly j
//! leaves none unfound below τ. Otherwise — no such gap, another count, a pivot ratio below
//! 1e-12 — the converged vectors are locked (zero coupling) and the space is expanded from a
//! fresh random direction orthogonal to them; the set is returned only if no Ritz value comes
//! nearer σ than its k-th. On the converged 200k-vertex catenoid the count (one factorisation,
//! ~0.3 s) replaced the expansion's 20 solves (~0.6 s): `plateau index` 3.41 → 2.69 s (medians
//! of 5 alternating runs, same output); at 10k and 50k the catenoid's sixth eigenvalue is double
//! with its copy not yet converged, and the expansion verifies as before. Which case a run meets
//! depends on σ: with the index's σ at the bottom of its bracket (`minimal::index`, the search's
//! factor kept) it is the other way round at 10k and 200k (certified at 10k; at 200k the
//! expansion, 46 solves against 36).
//!
//! **Constraints.** With linear constraints $C^\top u = 0$ (C of full column rank k, made
//! orthonormal here) the problem is $L u - \lambda M u \in \operatorname{range} C$, $C^\top u = 0$:
//! the eigenvalues of the restriction to $\ker C^\top$, which interlace the unconstrained ones.
//! Its shift-invert operator is the bordered solve
//! $x = (A^{-1} - Z S^{-1} Z^\top)\,M v$ with $A = L - \sigma M$, $Z = A^{-1} C$ and the k×k
//! matrix $S = C^\top Z$; x satisfies $C^\top x = 0$, and the operator is again self-adjoint in
//! the M-inner product on $\ker C^\top$. Residuals are measured after projecting out range C.
//! The number of constrained eigenvalues below σ follows from Haynsworth's inertia formula for
//! the bordered matrix $\begin{pmatrix} A & C\\ C^\top & 0\end{pmatrix}$, whose inertia is both
//! $\operatorname{In}(A) + \operatorname{In}(-S)$ and $\operatorname{In}(A|_{\ker C^\top}) + (k, k, 0)$:
//! $n_-(A|_{\ker C^\top}) = n_-(A) - n_-(S)$ when S is nonsingular.
//!
//! **Convergence** is declared on the residual of the original problem, for every returned pair,
//! $$\eta = \frac{\|L u - \lambda M u\|_2}{(\|L\|_1 + |\lambda|\,\|M\|_1)\,\|u\|_2} \le \texttt{tolerance},$$
//! the normwise backward error of the pair; the eigenvalue error of a symmetric problem is of
//! the order of η² relative to the gap. Eigenvectors are returned $M$-orthonormal,
//! $U^\top M U = I$.

use faer::linalg::matmul::matmul;
use std::sync::Arc;

use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

use super::cholesky::Renumbered;
use super::nested_dissection::dissection;
use super::split;
use super::split_ldlt::LdltFactor;
use super::{square, sym_lower_mul_add_slice, CholeskyOptions, SolveError};

/// The mass matrix $M$ of the generalised problem.
#[derive(Clone, Copy, Debug)]
pub enum Mass<'a> {
    /// A sparse symmetric positive definite matrix (e.g. the full P1 mass matrix, Polthier
    /// eq. (2.9)); only its lower triangle is read.
    Full(SparseColMatRef<'a, usize, f64>),
    /// A diagonal mass matrix given by its positive diagonal (a lumped mass).
    Lumped(&'a [f64]),
}

/// How $L - \sigma M$ is factored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum ShiftFactorization {
    /// Cholesky when $L - \sigma M$ is positive definite, $LDL^\top$ when the Cholesky
    /// factorisation meets a non-positive pivot.
    #[default]
    Auto,
    /// Sparse Cholesky $LL^\top$ only (σ must lie below the spectrum).
    Cholesky,
    /// Sparse $LDL^\top$ (any σ that is not an eigenvalue).
    Ldlt,
}

/// Settings of [`eigs_shift_invert`].
#[derive(Clone, Debug, PartialEq)]
pub struct EigenOptions {
    /// Number of eigenpairs wanted, 1 ≤ k ≤ n.
    pub k: usize,
    /// The shift σ: the eigenvalues nearest σ are computed. It must not be an eigenvalue.
    pub sigma: f64,
    /// Largest backward error η of a returned pair (see the module docs), in [1e-15, 1).
    pub tolerance: f64,
    /// Largest number of thick restarts before [`EigenError::NotConverged`].
    pub max_restarts: usize,
    /// Dimension m of the Krylov space, k < m ≤ n; default max(2k + 1, k + 20), capped at n.
    pub krylov_dim: Option<usize>,
    /// Seed of the pseudo-random starting vector (the result is reproducible).
    pub seed: u64,
    /// Factorisation of $L - \sigma M$.
    pub factorization: ShiftFactorization,
    /// Ordering, supernodal threshold and parallelism of the factorisation.
    pub cholesky: CholeskyOptions,
    /// From this many unknowns on, $L - \sigma M$ is split across a separator into two halves
    /// factored and solved on two threads (`linalg::split`, `linalg::split_ldlt`; the halves
    /// ordered by AMD); `None` factors it whole with `cholesky`'s ordering.
    pub split_min: Option<usize>,
    /// Linear constraints $c_i^\top u = 0$ (each of length n, linearly independent, fewer than
    /// n): the eigenproblem restricted to the subspace they cut out, $P(L - \lambda M)u = 0$
    /// with P the orthogonal projection onto it (module docs). Empty: unconstrained.
    pub constraints: Vec<Vec<f64>>,
}

impl Default for EigenOptions {
    /// Six eigenpairs nearest σ = 0 to a backward error of 1e-10.
    fn default() -> Self {
        EigenOptions {
            k: 6,
            sigma: 0.0,
            tolerance: 1e-10,
            max_restarts: 300,
            krylov_dim: None,
            seed: 0x5eed,
            factorization: ShiftFactorization::Auto,
            cholesky: CholeskyOptions::default(),
            split_min: Some(super::dirichlet::SPLIT_MIN_UNKNOWNS),
            constraints: Vec::new(),
        }
    }
}

/// The result of [`eigs_shift_invert`]: k eigenpairs sorted by increasing eigenvalue.
#[derive(Clone, Debug)]
pub struct Eigenpairs {
    /// Eigenvalues λ, ascending.
    pub values: Vec<f64>,
    /// Eigenvectors as the columns of an n×k matrix, $M$-orthonormal ($U^\top M U = I$), in the
    /// order of `values`.
    pub vectors: Mat<f64>,
    /// Backward error η of each pair (module docs), in the order of `values`.
    pub residuals: Vec<f64>,
    /// Number of thick restarts performed.
    pub restarts: usize,
    /// Number of solves with the factorisation of $L - \sigma M$.
    pub solves: usize,
    /// The factorisation that was used: [`ShiftFactorization::Cholesky`] or
    /// [`ShiftFactorization::Ldlt`].
    pub factorization: ShiftFactorization,
    /// Number of eigenvalues below σ, counted by Sylvester's law of inertia on the factorisation
    /// (0 when the Cholesky factorisation succeeded); with constraints, of the constrained
    /// problem (Haynsworth's inertia formula, module docs).
    pub below_shift: usize,
    /// Whether the set was certified complete by an inertia count at a shift in the gap above
    /// it (module docs, **Completeness**) rather than by expanding a fresh direction.
    pub verified_by_inertia: bool,
}

/// Why [`eigs_shift_invert`] failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EigenError {
    /// The number of wanted eigenpairs is not in 1..=n.
    #[error("{k} eigenpairs requested of a problem of dimension {n}; need 1 ≤ k ≤ n")]
    InvalidCount {
        /// Requested count.
        k: usize,
        /// Problem dimension.
        n: usize,
    },
    /// An option is outside its domain.
    #[error("option {name} = {value} is invalid: {reason}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The domain it must lie in.
        reason: &'static str,
    },
    /// A lumped mass entry is not positive and finite, or the full mass matrix gave a
    /// non-positive $x^\top M x$: $M$ is not positive definite.
    #[error("the mass matrix is not positive definite (row {row})")]
    MassNotPositive {
        /// The row of the offending lumped entry (for a full matrix: 0).
        row: usize,
    },
    /// The dense eigenproblem of the projected matrix did not converge.
    #[error("the projected {dim}×{dim} eigenproblem did not converge")]
    RitzFailed {
        /// Dimension of the projected problem.
        dim: usize,
    },
    /// The restart limit was reached before every wanted pair met the tolerance.
    #[error(
        "shift-invert Lanczos did not converge: {converged} of {wanted} eigenpairs within \
         tolerance {tolerance:e} after {restarts} restarts ({solves} solves); worst backward \
         error {worst_residual:e}"
    )]
    NotConverged {
        /// Pairs (nearest σ first) whose residual met the tolerance.
        converged: usize,
        /// Pairs wanted.
        wanted: usize,
        /// Restarts performed.
        restarts: usize,
        /// Solves performed.
        solves: usize,
        /// The largest residual among the wanted pairs at the last check.
        worst_residual: f64,
        /// The requested tolerance.
        tolerance: f64,
    },
    /// The $LDL^\top$ factorisation of $L - \sigma M$ met an exactly zero pivot. faer pivots only
    /// on the diagonal, so this happens when σ is an eigenvalue and may happen for a σ that makes
    /// a diagonal entry vanish (σ = 1 on a graph Laplacian with degree-1 vertices): move σ.
    #[error("L − σM has a zero pivot in its LDLᵀ factorisation at σ = {sigma}; move the shift")]
    ZeroPivot {
        /// The shift.
        sigma: f64,
    },
    /// Factoring $L - \sigma M$ or solving with it failed (a non-positive pivot in Cholesky
    /// mode, σ exactly an eigenvalue, bad dimensions or values).
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// A Krylov vector whose M-norm after orthogonalisation fell below this fraction of its norm
/// before is taken as an invariant subspace (lucky breakdown): what is left is round-off, and a
/// fresh random direction replaces it with zero coupling.
const BREAKDOWN: f64 = 1e-14;

/// A factorisation of $L - \sigma M$ in the elimination order of its analysis.
enum Factor {
    Llt(split::Factor<f64>),
    Ldlt(LdltFactor),
}

/// The lower-triangle pattern of $L - \sigma M$ renumbered and analysed (split or whole:
/// [`split::Analysis::renumber`]), kept with the pattern it was made for, so that
/// factorisations at several shifts share one ordering (the Morse index factors $H$, then
/// $H - \sigma M$ at the shifts of its search, then at the final σ in the eigensolver).
#[derive(Debug)]
pub(crate) struct ShiftAnalysis {
    pattern: SymbolicSparseColMat<usize>,
    renumbered: Renumbered<split::Analysis>,
}

impl ShiftAnalysis {
    /// Analyses the lower-triangle `pattern` (diagonal stored): split across a separator from
    /// `split_min` unknowns on, otherwise whole with `options`' ordering.
    ///
    /// # Errors
    /// As [`split::Analysis::renumber`].
    pub(crate) fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        options: &CholeskyOptions,
        split_min: Option<usize>,
    ) -> Result<Arc<Self>, SolveError> {
        Self::with_cut(pattern, options, None, split_min)
    }

    /// [`ShiftAnalysis::new`] with the separator and the halves' orderings of a geometric
    /// nested dissection of `pattern`'s graph ([`dissection`], one point per unknown), when
    /// its first cut is usable; as [`ShiftAnalysis::new`] otherwise.
    ///
    /// # Errors
    /// As [`dissection`] (`points` of the wrong length or not finite) and
    /// [`split::analyse`].
    pub(crate) fn dissected(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        points: &[glam::DVec3],
        options: &CholeskyOptions,
        split_min: Option<usize>,
    ) -> Result<Arc<Self>, SolveError> {
        let n = pattern.nrows();
        let cut = if split_min.is_some_and(|min| n >= min && n >= 2) {
            let d = dissection(pattern, points)?;
            Some(split::Cut {
                fwd: d.order,
                sizes: d.top,
            })
        } else {
            None
        };
        Self::with_cut(pattern, options, cut, split_min)
    }

    fn with_cut(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        options: &CholeskyOptions,
        cut: Option<split::Cut>,
        split_min: Option<usize>,
    ) -> Result<Arc<Self>, SolveError> {
        Ok(Arc::new(ShiftAnalysis {
            pattern: pattern.to_owned().map_err(|_| SolveError::OutOfMemory)?,
            renumbered: split::analyse(pattern, options, cut, split_min)?,
        }))
    }

    /// Whether `pattern` is the analysed one.
    fn is_for(&self, pattern: SymbolicSparseColMatRef<'_, usize>) -> bool {
        let own = self.pattern.as_ref();
        own.nrows() == pattern.nrows()
            && own.col_ptr() == pattern.col_ptr()
            && own.row_idx() == pattern.row_idx()
    }

    /// Whether the factorisations on it are split into two halves.
    #[cfg(test)]
    pub(crate) fn is_split(&self) -> bool {
        self.renumbered.symbolic.separator().is_some()
    }
}

/// A factorisation of $L - \sigma M$ on a [`ShiftAnalysis`]; its solves take and return vectors
/// in the original numbering.
pub(crate) struct ShiftedFactor {
    analysis: Arc<ShiftAnalysis>,
    factor: Factor,
}

impl ShiftedFactor {
    /// Factors the lower triangle `a` (finite values, diagonal stored, on `analysis`' pattern)
    /// as `how` says: Cholesky ([`SolveError::NotPositiveDefinite`] if it is not positive
    /// definite), $LDL^\top$ ([`SolveError::Singular`] for a zero pivot), or Cholesky falling
    /// back to $LDL^\top$.
    ///
    /// # Errors
    /// Those above; [`SolveError::DimensionMismatch`] if `a`'s pattern is not the analysed one.
    pub(crate) fn new(
        analysis: &Arc<ShiftAnalysis>,
        a: SparseColMatRef<'_, usize, f64>,
        how: ShiftFactorization,
    ) -> Result<Self, SolveError> {
        if !analysis.is_for(a.symbolic()) {
            return Err(SolveError::DimensionMismatch {
                what: "entries of the analysed pattern",
                expected: analysis.pattern.compute_nnz(),
                got: a.compute_nnz(),
            });
        }
        let r = &analysis.renumbered;
        let values = r.entries_to_new(a.val());
        let renumbered = SparseColMatRef::new(r.pattern.as_ref(), &values);
        let ldlt = || LdltFactor::new(&r.symbolic, renumbered).map(Factor::Ldlt);
        let factor = match how {
            ShiftFactorization::Ldlt => ldlt()?,
            ShiftFactorization::Cholesky => {
                Factor::Llt(split::Factor::new(&r.symbolic, renumbered)?)
            }
            ShiftFactorization::Auto => match split::Factor::new(&r.symbolic, renumbered) {
                Ok(f) => Factor::Llt(f),
                Err(SolveError::NotPositiveDefinite { .. }) => ldlt()?,
                Err(e) => return Err(e),
            },
        };
        Ok(ShiftedFactor {
            analysis: analysis.clone(),
            factor,
        })
    }

    /// Which factorisation it is: [`ShiftFactorization::Cholesky`] or
    /// [`ShiftFactorization::Ldlt`].
    fn kind(&self) -> ShiftFactorization {
        match self.factor {
            Factor::Llt(_) => ShiftFactorization::Cholesky,
            Factor::Ldlt(_) => ShiftFactorization::Ldlt,
        }
    }

    /// The number of negative pivots (0 for Cholesky): by Sylvester's law of inertia, the
    /// number of negative eigenvalues of $L - \sigma M$.
    pub(crate) fn negative_pivots(&self) -> usize {
        match &self.factor {
            Factor::Llt(_) => 0,
            Factor::Ldlt(f) => f.inertia().negative,
        }
    }

    /// The smallest over the largest modulus of the pivots of an $LDL^\top$ factorisation
    /// ([`LdltFactor::pivot_ratio`]); `None` for Cholesky.
    pub(crate) fn pivot_ratio(&self) -> Option<f64> {
        match &self.factor {
            Factor::Llt(_) => None,
            Factor::Ldlt(f) => Some(f.pivot_ratio()),
        }
    }

    /// Solves $(L - \sigma M) X = B$ in place for every column of `x`.
    pub(crate) fn solve(&self, mut x: MatMut<'_, f64>) -> Result<(), SolveError> {
        let new_of = &self.analysis.renumbered.new_of;
        let n = new_of.len();
        if x.nrows() != n {
            return Err(SolveError::DimensionMismatch {
                what: "rhs rows",
                expected: n,
                got: x.nrows(),
            });
        }
        let mut y = Mat::<f64>::zeros(n, x.ncols());
        for j in 0..x.ncols() {
            for (i, &r) in new_of.iter().enumerate() {
                y[(r, j)] = x[(i, j)];
            }
        }
        match &self.factor {
            Factor::Llt(f) => f.solve_in_place(y.as_mut())?,
            Factor::Ldlt(f) => f.solve_in_place(y.as_mut())?,
        }
        for j in 0..x.ncols() {
            for (i, &r) in new_of.iter().enumerate() {
                x[(i, j)] = y[(r, j)];
            }
        }
        Ok(())
    }
}

/// Relative gap between consecutive Ritz values that [`inertia_certifies`] places its shift in:
/// far wider than the Ritz values' uncertainty (relative √tolerance), so that the count at the
/// shift does not depend on them, and far from any eigenvalue, where an $LDL^\top$
/// factorisation's inertia is reliable.
const CERTIFICATE_GAP: f64 = 1e-3;

/// Pivot ratios below this make [`inertia_certifies`] distrust the count (a nearly singular
/// $L - \tau M$, or pivot growth).
const CERTIFICATE_PIVOT_RATIO: f64 = 1e-12;

/// Whether an inertia count certifies that no eigenvalue below the k-th of the converged set
/// was missed (module docs, **Completeness**), for σ below the spectrum (every θ positive).
///
/// `nearest` holds the current Ritz values θ (largest first) with whether each passed its Ritz
/// estimate. With j ≥ k the first index whose λ̃ = σ + 1/θ lies [`CERTIFICATE_GAP`] above its
/// predecessor's, the first j + 1 all passed (an unconverged λ̃ overestimates its eigenvalue,
/// which may lie below the gap), and τ halfway between the j-th and (j + 1)-th λ̃,
/// the set is complete if $L - \tau M$, restricted to the constraints, has exactly j negative
/// eigenvalues (Sylvester, with Haynsworth's formula as for `below_shift`). Any failure (no such
/// gap, a factorisation or bordered solve that fails, a tiny pivot ratio, another count) says
/// no, and the caller verifies by expansion instead.
fn inertia_certifies(
    l: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    analysis: &Arc<ShiftAnalysis>,
    constraints: &[Vec<f64>],
    sigma: f64,
    nearest: &[(f64, bool)],
    k: usize,
) -> bool {
    let lambda: Vec<f64> = nearest
        .iter()
        .take_while(|(theta, _)| *theta > 0.0)
        .map(|(theta, _)| sigma + 1.0 / theta)
        .collect();
    let passed = nearest.iter().take_while(|(_, ok)| *ok).count();
    let Some(j) = (k..lambda.len().min(passed))
        .find(|&j| lambda[j] - lambda[j - 1] >= CERTIFICATE_GAP * (lambda[j - 1] - sigma))
    else {
        return false;
    };
    let tau = 0.5 * (lambda[j - 1] + lambda[j]);
    let count = || -> Result<usize, EigenError> {
        let a = shifted_lower(l, mass, tau)?;
        let f = ShiftedFactor::new(analysis, a.as_ref(), ShiftFactorization::Ldlt)?;
        if f.pivot_ratio()
            .is_none_or(|r| r.is_nan() || r < CERTIFICATE_PIVOT_RATIO)
        {
            return Err(SolveError::Singular.into());
        }
        let bordered = Bordered::new(|x| f.solve(x), constraints.to_vec(), l.nrows())?;
        bordered.restricted_negative(f.negative_pivots())
    };
    count().is_ok_and(|c| c == j)
}

/// The constraints $c_i$ made orthonormal (Gram–Schmidt, twice), each checked for length n and
/// finiteness.
pub(crate) fn orthonormal_constraints(
    c: &[Vec<f64>],
    n: usize,
) -> Result<Vec<Vec<f64>>, EigenError> {
    if c.len() >= n.max(1) {
        return Err(EigenError::InvalidOption {
            name: "constraints",
            value: c.len() as f64,
            reason: "there must be fewer constraints than unknowns",
        });
    }
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(c.len());
    for ci in c {
        if ci.len() != n {
            return Err(SolveError::DimensionMismatch {
                what: "constraint",
                expected: n,
                got: ci.len(),
            }
            .into());
        }
        let norm0 = dot(ci, ci).sqrt();
        if !(norm0.is_finite() && norm0 > 0.0) {
            return Err(EigenError::InvalidOption {
                name: "constraints",
                value: norm0,
                reason: "each constraint must be a nonzero finite vector",
            });
        }
        let mut x = ci.clone();
        for _ in 0..2 {
            for qj in &q {
                let a = dot(qj, &x);
                x.iter_mut().zip(qj).for_each(|(xi, qi)| *xi -= a * qi);
            }
        }
        let norm = dot(&x, &x).sqrt();
        if norm <= 1e-10 * norm0 {
            return Err(EigenError::InvalidOption {
                name: "constraints",
                value: norm / norm0,
                reason: "the constraints must be linearly independent",
            });
        }
        x.iter_mut().for_each(|xi| *xi /= norm);
        q.push(x);
    }
    Ok(q)
}

/// The projections of the constrained problem (module docs): C orthonormal, $Z = A^{-1}C$ and
/// $S^{-1}$.
pub(crate) struct Bordered {
    c: Vec<Vec<f64>>,
    z: Vec<Vec<f64>>,
    s_inv: Mat<f64>,
    /// $n_-(S)$, for Haynsworth's formula: $n_-(A|_{\ker C^\top}) = n_-(A) - n_-(S)$.
    negative_schur: usize,
}

impl Bordered {
    /// From orthonormal constraints `c` and a solve with A; [`SolveError::Singular`] if S is
    /// singular to working precision.
    pub(crate) fn new(
        solve: impl Fn(MatMut<'_, f64>) -> Result<(), SolveError>,
        c: Vec<Vec<f64>>,
        n: usize,
    ) -> Result<Bordered, EigenError> {
        let k = c.len();
        let mut z = Vec::with_capacity(k);
        for ci in &c {
            let mut x = Mat::<f64>::from_fn(n, 1, |i, _| ci[i]);
            solve(x.as_mut())?;
            z.push(col(&x, 0).to_vec());
        }
        let s = Mat::<f64>::from_fn(k, k, |i, j| 0.5 * (dot(&c[i], &z[j]) + dot(&c[j], &z[i])));
        let (s_inv, negative_schur) = if k == 0 {
            (Mat::zeros(0, 0), 0)
        } else {
            let eig = s
                .self_adjoint_eigen(Side::Lower)
                .map_err(|_| EigenError::RitzFailed { dim: k })?;
            let values: Vec<f64> = (0..k).map(|i| eig.S()[i]).collect();
            let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if values.iter().any(|v| v.abs() <= 1e-13 * scale) || scale == 0.0 {
                return Err(SolveError::Singular.into());
            }
            let u = eig.U();
            let inv = Mat::<f64>::from_fn(k, k, |i, j| {
                (0..k).map(|l| u[(i, l)] * u[(j, l)] / values[l]).sum()
            });
            (inv, values.iter().filter(|&&v| v < 0.0).count())
        };
        Ok(Bordered {
            c,
            z,
            s_inv,
            negative_schur,
        })
    }

    /// Haynsworth's count $n_-(A|_{\ker C^\top}) = n_-(A) - n_-(S)$ from the number `negative`
    /// of A's negative eigenvalues; [`SolveError::Singular`] if $n_-(S)$ exceeds it, which no
    /// exact inertia allows (A or S is then too near singular for the counts to be trusted).
    pub(crate) fn restricted_negative(&self, negative: usize) -> Result<usize, EigenError> {
        negative
            .checked_sub(self.negative_schur)
            .ok_or_else(|| SolveError::Singular.into())
    }

    /// $x \leftarrow x - Z S^{-1} C^\top x$: a solve with A becomes the bordered solve, and
    /// $C^\top x = 0$ after it.
    fn project_solution(&self, x: &mut [f64]) {
        let k = self.c.len();
        if k == 0 {
            return;
        }
        let y: Vec<f64> = self.c.iter().map(|ci| dot(ci, x)).collect();
        for (l, zl) in self.z.iter().enumerate() {
            let a: f64 = (0..k).map(|j| self.s_inv[(l, j)] * y[j]).sum();
            x.iter_mut().zip(zl).for_each(|(xi, zi)| *xi -= a * zi);
        }
    }

    /// $x \leftarrow (I - CC^\top)x$, the orthogonal projection onto $\ker C^\top$.
    fn project_orthogonal(&self, x: &mut [f64]) {
        for ci in &self.c {
            let a = dot(ci, x);
            x.iter_mut().zip(ci).for_each(|(xi, c)| *xi -= a * c);
        }
    }
}

/// SplitMix64: a small seeded generator for the starting vector.
struct SplitMix(u64);

impl SplitMix {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn col(m: &Mat<f64>, j: usize) -> &[f64] {
    m.col(j).try_as_col_major().expect("contiguous").as_slice()
}

fn col_mut(m: &mut Mat<f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("contiguous")
        .as_slice_mut()
}

fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

impl Mass<'_> {
    fn n(&self) -> usize {
        match self {
            Mass::Full(m) => m.nrows(),
            Mass::Lumped(d) => d.len(),
        }
    }

    /// y = M x.
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        match self {
            Mass::Full(m) => {
                y.fill(0.0);
                sym_lower_mul_add_slice(*m, x, y, 1.0);
            }
            Mass::Lumped(d) => {
                for ((yi, xi), di) in y.iter_mut().zip(x).zip(d.iter()) {
                    *yi = di * xi;
                }
            }
        }
    }

    fn norm1(&self) -> f64 {
        match self {
            Mass::Full(m) => sym_lower_norm1(*m),
            Mass::Lumped(d) => d.iter().fold(0.0, |a, b| a.max(b.abs())),
        }
    }
}

/// $\|A\|_1$ of a symmetric matrix from its lower triangle.
fn sym_lower_norm1(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    let mut sums = vec![0.0; a.ncols()];
    for j in 0..a.ncols() {
        for (&i, &v) in a
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .zip(a.val_of_col(j))
        {
            if i > j {
                sums[j] += v.abs();
                sums[i] += v.abs();
            } else if i == j {
                sums[j] += v.abs();
            }
        }
    }
    sums.into_iter().fold(0.0, f64::max)
}

/// The lower triangle of $L - \sigma M$ on the union of both patterns.
fn shifted_lower(
    l: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    sigma: f64,
) -> Result<SparseColMat<usize, f64>, SolveError> {
    let n = l.nrows();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut values = Vec::new();
    col_ptr.push(0usize);
    let mut column: Vec<(usize, f64)> = Vec::new();
    for j in 0..n {
        column.clear();
        let lower = |a: SparseColMatRef<'_, usize, f64>, out: &mut Vec<(usize, f64)>, s: f64| {
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                if i >= j {
                    out.push((i, s * v));
                }
            }
        };
        lower(l, &mut column, 1.0);
        match mass {
            Mass::Full(m) => lower(*m, &mut column, -sigma),
            Mass::Lumped(d) => column.push((j, -sigma * d[j])),
        }
        // The diagonal is always stored, so that the factorisation can pivot on it.
        column.push((j, 0.0));
        column.sort_unstable_by_key(|e| e.0);
        let mut last = usize::MAX;
        for &(i, v) in &column {
            if i == last {
                *values.last_mut().expect("an entry was pushed") += v;
            } else {
                row_idx.push(i);
                values.push(v);
                last = i;
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    let a = SparseColMat::new(symbolic, values);
    super::cholesky::check_finite(a.as_ref())?;
    Ok(a)
}

/// The `k` eigenpairs of $L u = \lambda M u$ nearest `options.sigma`, by shift-invert Lanczos
/// with Krylov–Schur restarts (module docs). `l` is n×n symmetric, `mass` n×n symmetric positive
/// definite; only lower triangles are read.
///
/// # Errors
/// Bad input: [`EigenError::InvalidCount`], [`EigenError::InvalidOption`],
/// [`EigenError::MassNotPositive`], [`EigenError::Solve`] with a dimension mismatch or a
/// non-finite entry. Numerical failure: [`EigenError::Solve`] when $L - \sigma M$ cannot be
/// factored (not positive definite with [`ShiftFactorization::Cholesky`]),
/// [`EigenError::ZeroPivot`] (σ an eigenvalue), [`EigenError::NotConverged`] saying how many pairs met
/// the tolerance, [`EigenError::RitzFailed`].
pub fn eigs_shift_invert(
    l: SparseColMatRef<'_, usize, f64>,
    mass: Mass<'_>,
    options: &EigenOptions,
) -> Result<Eigenpairs, EigenError> {
    eigs_shift_invert_on(l, mass, options, None, None)
}

/// [`eigs_shift_invert`] factoring $L - \sigma M$ on `analysis` when it was made for that
/// matrix's pattern ([`shifted_lower`]'s: L's lower triangle, the mass's, the diagonal), on a
/// fresh analysis with `options.cholesky` and `options.split_min` otherwise. `factored`, the
/// caller's factorisation of $L - \sigma M$ (σ = `options.sigma`) on that `analysis` by
/// `options.factorization` (a Cholesky factorisation for `Auto`), is used instead of factoring
/// again; it is ignored without a matching analysis or when of another kind.
///
/// # Errors
/// As [`eigs_shift_invert`].
#[allow(non_snake_case)]
pub(crate) fn eigs_shift_invert_on(
    l: SparseColMatRef<'_, usize, f64>,
    mass: Mass<'_>,
    options: &EigenOptions,
    analysis: Option<&Arc<ShiftAnalysis>>,
    factored: Option<ShiftedFactor>,
) -> Result<Eigenpairs, EigenError> {
    let n = square(l.nrows(), l.ncols())?;
    if let Mass::Full(m) = mass {
        if m.ncols() != m.nrows() {
            return Err(SolveError::DimensionMismatch {
                what: "mass matrix columns",
                expected: m.nrows(),
                got: m.ncols(),
            }
            .into());
        }
    }
    if mass.n() != n {
        return Err(SolveError::DimensionMismatch {
            what: "mass matrix rows",
            expected: n,
            got: mass.n(),
        }
        .into());
    }
    let k = options.k;
    if k == 0 || k > n {
        return Err(EigenError::InvalidCount { k, n });
    }
    let tol = options.tolerance;
    if !(1e-15..1.0).contains(&tol) {
        return Err(EigenError::InvalidOption {
            name: "tolerance",
            value: tol,
            reason: "must lie in [1e-15, 1)",
        });
    }
    let sigma = options.sigma;
    if !sigma.is_finite() {
        return Err(EigenError::InvalidOption {
            name: "sigma",
            value: sigma,
            reason: "must be finite",
        });
    }
    let constraints = orthonormal_constraints(&options.constraints, n)?;
    // The dimension of the constrained problem.
    let dim = n - constraints.len();
    if k > dim {
        return Err(EigenError::InvalidCount { k, n: dim });
    }
    let m = options
        .krylov_dim
        .unwrap_or((2 * k + 1).max(k + 20))
        .min(dim);
    if m < k || (m == k && m < dim) {
        return Err(EigenError::InvalidOption {
            name: "krylov_dim",
            value: m as f64,
            reason: "must exceed k (or equal n)",
        });
    }
    if let Mass::Lumped(d) = mass {
        if let Some(row) = d.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(EigenError::MassNotPositive { row });
        }
    }

    // Factor L − σM once.
    let shifted = shifted_lower(l, &mass, sigma)?;
    let (analysis, factored) = match analysis {
        Some(a) if a.is_for(shifted.symbolic()) => (a.clone(), factored),
        _ => (
            ShiftAnalysis::new(shifted.symbolic(), &options.cholesky, options.split_min)?,
            None,
        ),
    };
    let factor = match factored {
        // Auto factors by Cholesky where that succeeds.
        Some(f)
            if f.kind() == options.factorization
                || (options.factorization == ShiftFactorization::Auto
                    && f.kind() == ShiftFactorization::Cholesky) =>
        {
            f
        }
        _ => match ShiftedFactor::new(&analysis, shifted.as_ref(), options.factorization) {
            Err(SolveError::Singular) => return Err(EigenError::ZeroPivot { sigma }),
            r => r?,
        },
    };
    let bordered = Bordered::new(|x| factor.solve(x), constraints, n)?;
    let factorization = factor.kind();
    let below_shift = match factorization {
        ShiftFactorization::Ldlt => bordered.restricted_negative(factor.negative_pivots())?,
        _ => 0,
    };
    let l_norm = sym_lower_norm1(l);
    let m_norm = mass.norm1();

    let mut V = Mat::<f64>::zeros(n, m + 1);
    let mut MV = Mat::<f64>::zeros(n, m + 1);
    let mut T = Mat::<f64>::zeros(m, m);
    let mut w = Mat::<f64>::zeros(n, 1);
    let mut mw = Mat::<f64>::zeros(n, 1);
    let mut rng = SplitMix(options.seed);

    // A random start (or restart) vector, M-orthogonalised against the first `j` basis vectors
    // and stored as column j. Returns false if nothing is left (the basis spans R^n).
    let mut random_column =
        |V: &mut Mat<f64>, MV: &mut Mat<f64>, j: usize| -> Result<bool, EigenError> {
            let mut x = Mat::<f64>::zeros(n, 1);
            let mut mx = Mat::<f64>::zeros(n, 1);
            for v in col_mut(&mut x, 0) {
                *v = rng.next_unit();
            }
            bordered.project_orthogonal(col_mut(&mut x, 0));
            mass.mul(col(&x, 0), col_mut(&mut mx, 0));
            let norm0 = dot(col(&x, 0), col(&mx, 0)).max(0.0).sqrt();
            if j > 0 {
                orthogonalise(V.as_ref(), &mass, j, &mut x, &mut mx, None);
            }
            let nrm2 = dot(col(&x, 0), col(&mx, 0));
            let positive = nrm2 > 0.0;
            if !positive || nrm2.sqrt() <= 1e-8 * norm0 {
                if j == 0 && !positive {
                    return Err(EigenError::MassNotPositive { row: 0 });
                }
                return Ok(false);
            }
            let s = 1.0 / nrm2.sqrt();
            for (d, v) in col_mut(V, j).iter_mut().zip(col(&x, 0)) {
                *d = v * s;
            }
            for (d, v) in col_mut(MV, j).iter_mut().zip(col(&mx, 0)) {
                *d = v * s;
            }
            Ok(true)
        };
    random_column(&mut V, &mut MV, 0)?;

    let mut p = 0; // basis vectors kept by the last restart
    let mut beta_last = 0.0;
    let mut restarts = 0;
    let mut solves = 0;
    // The Ritz estimates measure OP's residual, which overstates the backward error of the
    // original problem by orders of magnitude on mesh operators; they only gate the explicit
    // check, loosely.
    let ritz_gate = tol.sqrt();
    // A converged set waiting for its verification pass, with the k-th |θ| it had.
    let mut candidate: Option<(Eigenpairs, f64)> = None;
    let mut coeff = vec![0.0; m];
    loop {
        // Expand the decomposition from p to m vectors.
        for j in p..m {
            col_mut(&mut w, 0).copy_from_slice(col(&MV, j));
            factor.solve(w.as_mut())?; // w = (L − σM)⁻¹ M v_j
            bordered.project_solution(col_mut(&mut w, 0));
            solves += 1;
            mass.mul(col(&w, 0), col_mut(&mut mw, 0));
            let norm0 = dot(col(&w, 0), col(&mw, 0)).max(0.0).sqrt();
            coeff[..=j].fill(0.0);
            orthogonalise(
                V.as_ref(),
                &mass,
                j + 1,
                &mut w,
                &mut mw,
                Some(&mut coeff[..=j]),
            );
            for (i, &c) in coeff[..=j].iter().enumerate() {
                T[(i, j)] = c;
                T[(j, i)] = c;
            }
            let b2 = dot(col(&w, 0), col(&mw, 0));
            if b2.is_nan() {
                return Err(EigenError::MassNotPositive { row: 0 });
            }
            let beta = b2.max(0.0).sqrt();
            if beta > BREAKDOWN * norm0 {
                let s = 1.0 / beta;
                for (d, v) in col_mut(&mut V, j + 1).iter_mut().zip(col(&w, 0)) {
                    *d = v * s;
                }
                for (d, v) in col_mut(&mut MV, j + 1).iter_mut().zip(col(&mw, 0)) {
                    *d = v * s;
                }
                beta_last = beta;
            } else {
                // Invariant subspace: continue with a fresh direction, uncoupled.
                beta_last = 0.0;
                if j + 1 == dim || !random_column(&mut V, &mut MV, j + 1)? {
                    col_mut(&mut V, j + 1).fill(0.0);
                    col_mut(&mut MV, j + 1).fill(0.0);
                }
            }
            if j + 1 < m {
                T[(j + 1, j)] = beta_last;
                T[(j, j + 1)] = beta_last;
            }
        }

        // Rayleigh–Ritz on T (m×m).
        let eig = T
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| EigenError::RitzFailed { dim: m })?;
        let theta: Vec<f64> = (0..m).map(|i| eig.S()[i]).collect();
        let Y = eig.U();
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| theta[b].abs().total_cmp(&theta[a].abs()));
        if let Some((pairs, kth)) = candidate.take() {
            // Verification pass: a fresh direction, orthogonal to the locked converged vectors,
            // was expanded. If no Ritz value came nearer σ than the k-th converged one, no
            // eigenvalue was missed (a single Krylov vector sees only one copy of an exactly
            // multiple eigenvalue; the fresh direction exposes a missing copy).
            if theta[order[k - 1]].abs() <= kth * (1.0 + 1e-10) {
                return Ok(Eigenpairs {
                    restarts,
                    solves,
                    ..pairs
                });
            }
        }
        let estimate = |i: usize| (beta_last * Y[(m - 1, i)]).abs();
        let ritz_ok = order[..k]
            .iter()
            .all(|&i| estimate(i) <= ritz_gate * theta[i].abs());

        let mut worst = f64::INFINITY;
        let mut converged = order[..k]
            .iter()
            .take_while(|&&i| estimate(i) <= ritz_gate * theta[i].abs())
            .count();
        if ritz_ok {
            // Ritz vectors and the residuals of the original problem.
            let Ysel = Mat::<f64>::from_fn(m, k, |r, c| Y[(r, order[c])]);
            let mut U = Mat::<f64>::zeros(n, k);
            matmul(
                U.as_mut(),
                Accum::Replace,
                V.as_ref().subcols(0, m),
                Ysel.as_ref(),
                1.0,
                Par::Seq,
            );
            let lambda: Vec<f64> = order[..k].iter().map(|&i| sigma + 1.0 / theta[i]).collect();
            let mut res = vec![0.0; k];
            let mut r = vec![0.0; n];
            let mut mu = vec![0.0; n];
            for c in 0..k {
                let u = col(&U, c);
                mass.mul(u, &mut mu);
                r.fill(0.0);
                sym_lower_mul_add_slice(l, u, &mut r, 1.0);
                for (ri, mi) in r.iter_mut().zip(&mu) {
                    *ri -= lambda[c] * mi;
                }
                bordered.project_orthogonal(&mut r);
                let unorm = dot(u, u).sqrt();
                res[c] = dot(&r, &r).sqrt() / ((l_norm + lambda[c].abs() * m_norm) * unorm);
            }
            worst = res.iter().copied().fold(0.0, f64::max);
            converged = res.iter().take_while(|&&x| x <= tol).count();
            if res.iter().all(|&x| x <= tol) {
                let mut idx: Vec<usize> = (0..k).collect();
                idx.sort_by(|&a, &b| lambda[a].total_cmp(&lambda[b]));
                let pairs = Eigenpairs {
                    values: idx.iter().map(|&c| lambda[c]).collect(),
                    vectors: Mat::from_fn(n, k, |row, c| U[(row, idx[c])]),
                    residuals: idx.iter().map(|&c| res[c]).collect(),
                    restarts,
                    solves,
                    factorization,
                    below_shift,
                    verified_by_inertia: false,
                };
                if m == k || m == dim {
                    return Ok(pairs); // the Krylov space is all of R^n: nothing can be missing
                }
                if factorization == ShiftFactorization::Cholesky {
                    let nearest: Vec<(f64, bool)> = order
                        .iter()
                        .map(|&i| (theta[i], estimate(i) <= ritz_gate * theta[i].abs()))
                        .collect();
                    if inertia_certifies(l, &mass, &analysis, &bordered.c, sigma, &nearest, k) {
                        return Ok(Eigenpairs {
                            verified_by_inertia: true,
                            ..pairs
                        });
                    }
                }
                // Lock the k converged pairs (zero coupling) and expand from a fresh direction.
                let kth = theta[order[k - 1]].abs();
                let mut mu = Mat::<f64>::zeros(n, k);
                matmul(
                    mu.as_mut(),
                    Accum::Replace,
                    MV.as_ref().subcols(0, m),
                    Ysel.as_ref(),
                    1.0,
                    Par::Seq,
                );
                T.fill(0.0);
                for c in 0..k {
                    col_mut(&mut V, c).copy_from_slice(col(&U, c));
                    col_mut(&mut MV, c).copy_from_slice(col(&mu, c));
                    T[(c, c)] = theta[order[c]];
                }
                if random_column(&mut V, &mut MV, k)? {
                    p = k;
                    candidate = Some((pairs, kth));
                    restarts += 1;
                    continue;
                }
                return Ok(pairs);
            }
        }
        if restarts >= options.max_restarts || m == dim && beta_last == 0.0 && restarts > 0 {
            if worst.is_infinite() {
                worst = order[..k]
                    .iter()
                    .map(|&i| estimate(i) / theta[i].abs())
                    .fold(0.0, f64::max);
            }
            return Err(EigenError::NotConverged {
                converged,
                wanted: k,
                restarts,
                solves,
                worst_residual: worst,
                tolerance: tol,
            });
        }

        // Krylov–Schur restart: keep the p Ritz vectors nearest σ.
        p = (k + (m - k) / 2).min(m - 1).max(k.min(m - 1));
        let Ysel = Mat::<f64>::from_fn(m, p, |r, c| Y[(r, order[c])]);
        let mut tmp = Mat::<f64>::zeros(n, p);
        for (basis, store) in [(&mut V, 0), (&mut MV, 1)] {
            let _ = store;
            matmul(
                tmp.as_mut(),
                Accum::Replace,
                basis.as_ref().subcols(0, m),
                Ysel.as_ref(),
                1.0,
                Par::Seq,
            );
            for c in 0..p {
                col_mut(basis, c).copy_from_slice(col(&tmp, c));
            }
            let last = col(basis, m).to_vec();
            col_mut(basis, p).copy_from_slice(&last);
        }
        T.fill(0.0);
        for c in 0..p {
            T[(c, c)] = theta[order[c]];
            let b = beta_last * Y[(m - 1, order[c])];
            T[(p, c)] = b;
            T[(c, p)] = b;
        }
        if beta_last == 0.0 && !random_column(&mut V, &mut MV, p)? {
            col_mut(&mut V, p).fill(0.0);
            col_mut(&mut MV, p).fill(0.0);
        }
        restarts += 1;
    }
}

/// Classical Gram–Schmidt in the M-inner product, repeated until a pass no longer shrinks the
/// vector by more than a factor 1/√2 (the criterion of Daniel, Gragg, Kaufman and Stewart; at
/// least two passes, at most [`MAX_PASSES`]): removes from `x` its components along the first `j`
/// columns of `v`, adds the coefficients to `coeff`, and leaves `mx = M x`.
///
/// `mx` is recomputed from `x` after every pass rather than updated as `mx − (MV)c`: near an
/// invariant subspace `x` shrinks by many orders of magnitude, and the update would carry the
/// round-off of the large vector into the small one (a relative error of 1e-6 was measured).
#[allow(non_snake_case)]
fn orthogonalise(
    v: MatRef<'_, f64>,
    mass: &Mass<'_>,
    j: usize,
    x: &mut Mat<f64>,
    mx: &mut Mat<f64>,
    mut coeff: Option<&mut [f64]>,
) {
    let mut c = Mat::<f64>::zeros(j, 1);
    let mut before = dot(col(x, 0), col(mx, 0)).max(0.0).sqrt();
    for pass in 0..MAX_PASSES {
        // c = Vᵀ (M x)
        matmul(
            c.as_mut(),
            Accum::Replace,
            v.subcols(0, j).transpose(),
            mx.as_ref(),
            1.0,
            Par::Seq,
        );
        matmul(
            x.as_mut(),
            Accum::Add,
            v.subcols(0, j),
            c.as_ref(),
            -1.0,
            Par::Seq,
        );
        mass.mul(col(x, 0), col_mut(mx, 0));
        if let Some(coeff) = coeff.as_deref_mut() {
            for (a, i) in coeff.iter_mut().zip(0..j) {
                *a += c[(i, 0)];
            }
        }
        let after = dot(col(x, 0), col(mx, 0)).max(0.0).sqrt();
        if pass >= 1 && after > std::f64::consts::FRAC_1_SQRT_2 * before {
            break;
        }
        before = after;
    }
}

/// Upper bound on the Gram–Schmidt passes of [`orthogonalise`].
const MAX_PASSES: usize = 6;

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;
    use std::f64::consts::PI;

    /// Laplacian of the path graph on n vertices: eigenvalues 2 − 2cos(jπ/n), j = 0..n−1.
    fn path_laplacian(n: usize) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for i in 0..n {
            let deg = if i == 0 || i + 1 == n { 1.0 } else { 2.0 };
            t.push(Triplet::new(i, i, deg));
            if i + 1 < n {
                t.push(Triplet::new(i + 1, i, -1.0));
                t.push(Triplet::new(i, i + 1, -1.0));
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    fn path_eigenvalues(n: usize) -> Vec<f64> {
        let mut e: Vec<f64> = (0..n)
            .map(|j| 2.0 - 2.0 * (j as f64 * PI / n as f64).cos())
            .collect();
        e.sort_by(f64::total_cmp);
        e
    }

    /// max |UᵀMU − I|.
    fn m_orthonormality_defect(u: &Mat<f64>, mass: &Mass<'_>) -> f64 {
        let n = u.nrows();
        let mut mu = vec![0.0; n];
        let mut worst: f64 = 0.0;
        for a in 0..u.ncols() {
            mass.mul(col(u, a), &mut mu);
            for b in 0..u.ncols() {
                let g = dot(col(u, b), &mu);
                let e = if a == b { 1.0 } else { 0.0 };
                worst = worst.max((g - e).abs());
            }
        }
        worst
    }

    /// Laplacian of the a × b grid graph (the Cartesian product of two paths): eigenvalues
    /// (2 − 2cos(iπ/a)) + (2 − 2cos(jπ/b)).
    fn grid_laplacian(a: usize, b: usize) -> (SparseColMat<usize, f64>, Vec<f64>) {
        let id = |x: usize, y: usize| x + a * y;
        let mut t = Vec::new();
        for y in 0..b {
            for x in 0..a {
                let mut deg = 0.0;
                for (nx, ny, ok) in [(x + 1, y, x + 1 < a), (x, y + 1, y + 1 < b)] {
                    if ok {
                        t.push(Triplet::new(id(x, y), id(nx, ny), -1.0));
                        t.push(Triplet::new(id(nx, ny), id(x, y), -1.0));
                    }
                }
                deg += f64::from(u8::from(x > 0)) + f64::from(u8::from(x + 1 < a));
                deg += f64::from(u8::from(y > 0)) + f64::from(u8::from(y + 1 < b));
                t.push(Triplet::new(id(x, y), id(x, y), deg));
            }
        }
        let path = |n: usize, i: usize| 2.0 - 2.0 * (i as f64 * PI / n as f64).cos();
        let mut e: Vec<f64> = (0..a)
            .flat_map(|i| (0..b).map(move |j| path(a, i) + path(b, j)))
            .collect();
        e.sort_by(f64::total_cmp);
        (
            SparseColMat::try_new_from_triplets(a * b, a * b, &t).unwrap(),
            e,
        )
    }

    #[test]
    fn haynsworth_counts_the_restricted_negative_eigenvalues_and_refuses_an_impossible_count() {
        // A = diag(−1, 2, 3) with the constraint c = e₀: S = cᵀA⁻¹c = −1 < 0, and A restricted to
        // ker cᵀ (diag(2, 3)) has no negative eigenvalue: n₋(A) − n₋(S) = 1 − 1 = 0.
        let d = [-1.0, 2.0, 3.0];
        let solve = |mut x: MatMut<'_, f64>| {
            for (i, di) in d.iter().enumerate() {
                x[(i, 0)] /= di;
            }
            Ok(())
        };
        let b = Bordered::new(solve, vec![vec![1.0, 0.0, 0.0]], 3).unwrap();
        assert_eq!(b.negative_schur, 1);
        assert_eq!(b.restricted_negative(1).unwrap(), 0);
        // With e₁ instead, S = 1/2 > 0 and the restriction diag(−1, 3) keeps A's one.
        let b = Bordered::new(solve, vec![vec![0.0, 1.0, 0.0]], 3).unwrap();
        assert_eq!(b.restricted_negative(1).unwrap(), 1);
        // A count of A's negative eigenvalues below n₋(S) is inconsistent: an error, not a
        // wrapped or clamped count.
        let b = Bordered::new(solve, vec![vec![1.0, 0.0, 0.0]], 3).unwrap();
        assert!(matches!(
            b.restricted_negative(0),
            Err(EigenError::Solve(SolveError::Singular))
        ));
    }

    #[test]
    fn a_split_shift_invert_finds_the_grid_eigenvalues_below_and_inside_the_spectrum() {
        let (l, exact) = grid_laplacian(40, 30);
        let n = exact.len();
        let ones = vec![1.0; n];
        // Split from 1 unknown on: the factor really is split.
        let a = shifted_lower(l.as_ref(), &Mass::Lumped(&ones), 0.37).unwrap();
        let analysis = ShiftAnalysis::new(a.symbolic(), &Default::default(), Some(1)).unwrap();
        assert!(analysis.is_split());
        let f = ShiftedFactor::new(&analysis, a.as_ref(), ShiftFactorization::Auto).unwrap();
        assert_eq!(f.kind(), ShiftFactorization::Ldlt);
        for sigma in [-1e-3, 0.37] {
            let run = |split_min| {
                let options = EigenOptions {
                    k: 6,
                    sigma,
                    split_min,
                    ..Default::default()
                };
                eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &options).unwrap()
            };
            let (split, whole) = (run(Some(1)), run(None));
            // The six exact eigenvalues nearest σ.
            let mut near = exact.clone();
            near.sort_by(|x, y| (x - sigma).abs().total_cmp(&(y - sigma).abs()));
            let mut near = near[..6].to_vec();
            near.sort_by(f64::total_cmp);
            for (j, want) in near.iter().enumerate() {
                assert!(
                    (split.values[j] - want).abs() < 1e-10,
                    "σ {sigma}: λ {} vs {want}",
                    split.values[j]
                );
                assert!((split.values[j] - whole.values[j]).abs() < 1e-11);
            }
            let below = exact.iter().filter(|&&x| x < sigma).count();
            assert_eq!(split.below_shift, below, "σ {sigma}");
            assert_eq!(whole.below_shift, below);
            assert_eq!(split.factorization, whole.factorization);
            let want = if sigma < 0.0 {
                ShiftFactorization::Cholesky
            } else {
                ShiftFactorization::Ldlt
            };
            assert_eq!(split.factorization, want);
        }
    }

    #[test]
    fn the_pivot_ratio_is_bounded_by_the_condition_number_and_tiny_beside_an_eigenvalue() {
        // The 40 × 30 grid Laplacian, whose eigenvalues are known exactly. For L − σI positive
        // definite every pivot, whole or split (the halves' pivots, the eigenvalues of the
        // separator's Bunch–Kaufman blocks), lies in [λ_min, λ_max] of L − σI; beside an
        // eigenvalue the smallest pivot shrinks with the distance to it.
        let (l, exact) = grid_laplacian(40, 30);
        let n = exact.len();
        let ones = vec![1.0; n];
        let (lo, hi) = (exact[0], exact[n - 1]);
        let near = exact[n / 3];
        for split_min in [None, Some(1)] {
            let ratio = |sigma: f64| {
                let a = shifted_lower(l.as_ref(), &Mass::Lumped(&ones), sigma).unwrap();
                let analysis =
                    ShiftAnalysis::new(a.symbolic(), &Default::default(), split_min).unwrap();
                assert_eq!(analysis.is_split(), split_min.is_some());
                let f =
                    ShiftedFactor::new(&analysis, a.as_ref(), ShiftFactorization::Ldlt).unwrap();
                let below = exact.iter().filter(|&&x| x < sigma).count();
                assert_eq!(f.negative_pivots(), below, "σ {sigma}, split {split_min:?}");
                f.pivot_ratio().unwrap()
            };
            let sigma = -0.5;
            let definite = ratio(sigma);
            let bound = (lo - sigma) / (hi - sigma);
            assert!(
                definite >= bound * (1.0 - 1e-12) && definite <= 1.0,
                "{definite} against [{bound}, 1], split {split_min:?}"
            );
            // The last pivot is 1/(A⁻¹)_nn ≈ (λ − σ)/u_n², u the eigenvector: it shrinks with
            // the distance to the eigenvalue.
            let (tiny, small) = (ratio(near + 1e-9), ratio(near + 1e-6));
            assert!(tiny < 1e-5, "{tiny}, split {split_min:?}");
            assert!(small / tiny > 10.0, "{small} / {tiny}, split {split_min:?}");
        }
    }

    #[test]
    fn path_graph_bottom_of_the_spectrum() {
        let n = 300;
        let l = path_laplacian(n);
        let ones = vec![1.0; n];
        let options = EigenOptions {
            k: 8,
            sigma: -1e-3,
            ..Default::default()
        };
        let r = eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &options).unwrap();
        assert_eq!(r.factorization, ShiftFactorization::Cholesky);
        assert_eq!(r.below_shift, 0);
        let exact = path_eigenvalues(n);
        for (j, (got, want)) in r.values.iter().zip(&exact).enumerate() {
            assert!((got - want).abs() < 1e-12, "λ_{j}: {got} vs {want}");
        }
        assert!(r.residuals.iter().all(|&x| x <= 1e-10));
        assert!(m_orthonormality_defect(&r.vectors, &Mass::Lumped(&ones)) < 1e-12);
    }

    #[test]
    fn path_graph_interior_shift_uses_ldlt_and_counts_eigenvalues_below() {
        let n = 120;
        let l = path_laplacian(n);
        let ones = vec![1.0; n];
        let sigma = 1.234;
        let options = EigenOptions {
            k: 5,
            sigma,
            ..Default::default()
        };
        let r = eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &options).unwrap();
        assert_eq!(r.factorization, ShiftFactorization::Ldlt);
        let exact = path_eigenvalues(n);
        assert_eq!(r.below_shift, exact.iter().filter(|&&e| e < sigma).count());
        let mut nearest = exact.clone();
        nearest.sort_by(|a, b| (a - sigma).abs().total_cmp(&(b - sigma).abs()));
        let mut nearest = nearest[..5].to_vec();
        nearest.sort_by(f64::total_cmp);
        for (got, want) in r.values.iter().zip(&nearest) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert!(m_orthonormality_defect(&r.vectors, &Mass::Lumped(&ones)) < 1e-12);
    }

    #[test]
    fn diagonal_generalised_problem_full_and_lumped_agree() {
        // L = diag(d), M = diag(w): λ_i = d_i / w_i, eigenvectors e_i / √w_i.
        let n = 40;
        let d: Vec<f64> = (0..n).map(|i| 1.0 + (i * i) as f64).collect();
        let wts: Vec<f64> = (0..n).map(|i| 0.5 + (i % 7) as f64).collect();
        let mk = |v: &[f64]| {
            let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, v[i])).collect();
            SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
        };
        let (l, mfull) = (mk(&d), mk(&wts));
        let mut exact: Vec<f64> = (0..n).map(|i| d[i] / wts[i]).collect();
        exact.sort_by(f64::total_cmp);
        let options = EigenOptions {
            k: 6,
            sigma: 0.0,
            ..Default::default()
        };
        for mass in [Mass::Full(mfull.as_ref()), Mass::Lumped(&wts)] {
            let r = eigs_shift_invert(l.as_ref(), mass, &options).unwrap();
            for (got, want) in r.values.iter().zip(&exact) {
                assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
            }
            assert!(m_orthonormality_defect(&r.vectors, &mass) < 1e-12);
        }
    }

    #[test]
    fn one_dimensional_p1_problem_with_full_mass() {
        // P1 elements on [0, 1] with Dirichlet ends, N intervals of size h: stiffness
        // tridiag(−1, 2, −1)/h, mass h/6·tridiag(1, 4, 1). The discrete eigenvalues are exactly
        // λ_j = (6/h²)(1 − cos jπh)/(2 + cos jπh), j = 1..N−1.
        let big_n = 400;
        let h = 1.0 / big_n as f64;
        let n = big_n - 1;
        let (mut tl, mut tm) = (Vec::new(), Vec::new());
        for i in 0..n {
            tl.push(Triplet::new(i, i, 2.0 / h));
            tm.push(Triplet::new(i, i, 4.0 * h / 6.0));
            if i + 1 < n {
                tl.push(Triplet::new(i + 1, i, -1.0 / h));
                tm.push(Triplet::new(i + 1, i, h / 6.0));
            }
        }
        // Lower triangles only.
        let l = SparseColMat::try_new_from_triplets(n, n, &tl).unwrap();
        let mm = SparseColMat::try_new_from_triplets(n, n, &tm).unwrap();
        let options = EigenOptions {
            k: 10,
            sigma: -1.0,
            ..Default::default()
        };
        let r = eigs_shift_invert(l.as_ref(), Mass::Full(mm.as_ref()), &options).unwrap();
        for (j, got) in r.values.iter().enumerate() {
            let c = ((j + 1) as f64 * PI * h).cos();
            let want = 6.0 / (h * h) * (1.0 - c) / (2.0 + c);
            assert!(
                (got - want).abs() < 1e-10 * want,
                "λ_{}: {got} vs {want}",
                j + 1
            );
            // and it approximates (jπ)² from above
            assert!(*got > ((j + 1) as f64 * PI).powi(2));
        }
        assert!(m_orthonormality_defect(&r.vectors, &Mass::Full(mm.as_ref())) < 1e-12);
    }

    #[test]
    fn exactly_multiple_eigenvalues_are_all_found() {
        // L = diag(1, 1, 1, 1, 1, 2, 3, 4, ...), M = I: a single Krylov vector sees one copy of
        // the 5-fold eigenvalue 1; the verification pass must bring the other four.
        let n = 200;
        let d: Vec<f64> = (0..n)
            .map(|i| if i < 5 { 1.0 } else { (i - 3) as f64 })
            .collect();
        let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, d[i])).collect();
        let l = SparseColMat::try_new_from_triplets(n, n, &t).unwrap();
        let ones = vec![1.0; n];
        let options = EigenOptions {
            k: 7,
            sigma: 0.0,
            ..Default::default()
        };
        let r = eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &options).unwrap();
        let want = [1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 3.0];
        for (got, want) in r.values.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{:?}", r.values);
        }
        assert!(m_orthonormality_defect(&r.vectors, &Mass::Lumped(&ones)) < 1e-12);
        // The first pass's set {1, 2, …, 7} has 11 eigenvalues below its gap: the inertia count
        // refuses it, the expansion finds the copies, and the count certifies the new set.
        let shifted = shifted_lower(l.as_ref(), &Mass::Lumped(&ones), 0.0).unwrap();
        let analysis = ShiftAnalysis::new(shifted.symbolic(), &Default::default(), None).unwrap();
        let certifies = |lambda: &[f64]| {
            let nearest: Vec<(f64, bool)> = lambda.iter().map(|x| (1.0 / x, true)).collect();
            inertia_certifies(
                l.as_ref(),
                &Mass::Lumped(&ones),
                &analysis,
                &[],
                0.0,
                &nearest,
                7,
            )
        };
        assert!(!certifies(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]));
        assert!(certifies(&[1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 4.0]));
        // No usable gap above the seventh: no certificate.
        assert!(!certifies(&[1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 3.0001]));
        assert!(r.verified_by_inertia);
    }

    #[test]
    fn an_inertia_count_certifies_the_lowest_eigenvalues_with_constraints() {
        // Grid Laplacians with M = I, constrained to mean zero (the constant, λ = 0, excluded:
        // Haynsworth's formula in the count), σ below the spectrum.
        let lowest = |a: usize, b: usize| {
            let (l, exact) = grid_laplacian(a, b);
            let n = exact.len();
            let ones = vec![1.0; n];
            let options = EigenOptions {
                k: 6,
                sigma: -1e-3,
                constraints: vec![ones.clone()],
                ..Default::default()
            };
            let r = eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &options).unwrap();
            for (got, want) in r.values.iter().zip(&exact[1..]) {
                assert!((got - want).abs() < 1e-10, "{a}×{b}: {:?}", r.values);
            }
            r
        };
        // 40 × 30: the six lowest after 0 are simple, with a gap above them.
        let r = lowest(40, 30);
        assert!(r.verified_by_inertia);
        // 30 × 30: (2 − 2cos iπ/30) + (2 − 2cos jπ/30) is double for i ≠ j, and a single
        // Krylov vector sees one copy of each; both copies are found.
        let r = lowest(30, 30);
        assert!((r.values[0] - r.values[1]).abs() < 1e-10);
    }

    #[test]
    fn all_eigenpairs_of_a_tiny_problem() {
        let n = 7;
        let l = path_laplacian(n);
        let ones = vec![1.0; n];
        let options = EigenOptions {
            k: n,
            sigma: -0.5,
            ..Default::default()
        };
        let r = eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &options).unwrap();
        for (got, want) in r.values.iter().zip(path_eigenvalues(n)) {
            assert!((got - want).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_input_and_non_convergence_are_typed_errors() {
        let n = 200;
        let l = path_laplacian(n);
        let ones = vec![1.0; n];
        let base = EigenOptions::default();
        let e = |o: &EigenOptions, mass: Mass<'_>| eigs_shift_invert(l.as_ref(), mass, o);
        assert_eq!(
            e(
                &EigenOptions {
                    k: 0,
                    ..base.clone()
                },
                Mass::Lumped(&ones)
            )
            .unwrap_err(),
            EigenError::InvalidCount { k: 0, n }
        );
        let mut bad = ones.clone();
        bad[17] = -1.0;
        assert_eq!(
            e(&base, Mass::Lumped(&bad)).unwrap_err(),
            EigenError::MassNotPositive { row: 17 }
        );
        assert!(matches!(
            e(&base, Mass::Lumped(&ones[..5])).unwrap_err(),
            EigenError::Solve(SolveError::DimensionMismatch { .. })
        ));
        // σ = 0.5 lies inside the spectrum: L − σM is indefinite and Cholesky refuses it.
        let chol = EigenOptions {
            factorization: ShiftFactorization::Cholesky,
            sigma: 0.5,
            ..base.clone()
        };
        assert!(matches!(
            e(&chol, Mass::Lumped(&ones)).unwrap_err(),
            EigenError::Solve(SolveError::NotPositiveDefinite { .. })
        ));
        // σ = 1 zeroes the diagonal at the degree-1 ends: the unpivoted LDLᵀ says so.
        assert_eq!(
            e(
                &EigenOptions {
                    sigma: 1.0,
                    ..base.clone()
                },
                Mass::Lumped(&ones)
            )
            .unwrap_err(),
            EigenError::ZeroPivot { sigma: 1.0 }
        );
        // Far from σ, with a tiny Krylov space and no restarts, 20 clustered pairs cannot converge.
        let hard = EigenOptions {
            k: 20,
            sigma: 1.01,
            krylov_dim: Some(22),
            max_restarts: 0,
            ..base
        };
        match e(&hard, Mass::Lumped(&ones)).unwrap_err() {
            EigenError::NotConverged {
                wanted,
                restarts,
                worst_residual,
                ..
            } => {
                assert_eq!((wanted, restarts), (20, 0));
                assert!(worst_residual > 1e-10);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    /// The ascending eigenvalues of L with the rows and columns `removed` deleted (dense).
    fn submatrix_eigenvalues(l: &SparseColMat<usize, f64>, removed: &[usize]) -> Vec<f64> {
        let keep: Vec<usize> = (0..l.nrows()).filter(|i| !removed.contains(i)).collect();
        let dense = l.to_dense();
        let sub = Mat::<f64>::from_fn(keep.len(), keep.len(), |i, j| dense[(keep[i], keep[j])]);
        let eig = sub.self_adjoint_eigen(Side::Lower).unwrap();
        let mut e: Vec<f64> = (0..keep.len()).map(|i| eig.S()[i]).collect();
        e.sort_by(f64::total_cmp);
        e
    }

    #[test]
    fn constraints_restrict_the_spectrum_and_its_inertia() {
        let n = 200;
        let l = path_laplacian(n);
        let unit = |i: usize| {
            (0..n)
                .map(|j| f64::from(u8::from(i == j)))
                .collect::<Vec<_>>()
        };
        // u₀ = 0 (and u_{n−1} = 0): the Dirichlet problem, the matrix without those rows.
        let ones = vec![1.0; n];
        for removed in [vec![0], vec![0, n - 1]] {
            let exact = submatrix_eigenvalues(&l, &removed);
            let constraints: Vec<Vec<f64>> = removed.iter().map(|&i| unit(i)).collect();
            let r = eigs_shift_invert(
                l.as_ref(),
                Mass::Lumped(&ones),
                &EigenOptions {
                    k: 6,
                    sigma: -1e-3,
                    constraints: constraints.clone(),
                    ..Default::default()
                },
            )
            .unwrap();
            for (got, want) in r.values.iter().zip(&exact) {
                assert!((got - want).abs() < 1e-12, "{removed:?}: {got} vs {want}");
            }
            for c in &constraints {
                for j in 0..6 {
                    assert!(dot(c, col(&r.vectors, j)).abs() < 1e-12);
                }
            }
            // An interior shift: LDLᵀ, and the constrained eigenvalues below σ by Haynsworth.
            let sigma = 0.5;
            let r = eigs_shift_invert(
                l.as_ref(),
                Mass::Lumped(&ones),
                &EigenOptions {
                    k: 4,
                    sigma,
                    constraints,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(r.factorization, ShiftFactorization::Ldlt);
            let below = exact.iter().filter(|&&e| e < sigma).count();
            let unconstrained = path_eigenvalues(n).iter().filter(|&&e| e < sigma).count();
            assert_eq!(r.below_shift, below);
            assert_ne!(below, unconstrained, "the test must see the correction");
        }
        // ∫u = 0 under a non-uniform lumped mass, cᵀu = 1ᵀMu: the null vector of L is cut out
        // and the rest of the spectrum of Lu = λMu stays.
        let mass: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * (i as f64 * 0.37).sin())
            .collect();
        let all = eigs_shift_invert(
            l.as_ref(),
            Mass::Lumped(&mass),
            &EigenOptions {
                k: 7,
                sigma: -1e-3,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(all.values[0].abs() < 1e-12);
        let mean_free = eigs_shift_invert(
            l.as_ref(),
            Mass::Lumped(&mass),
            &EigenOptions {
                k: 6,
                sigma: -1e-3,
                constraints: vec![mass.clone()],
                ..Default::default()
            },
        )
        .unwrap();
        for (got, want) in mean_free.values.iter().zip(&all.values[1..]) {
            assert!((got - want).abs() < 1e-11 * want, "{got} vs {want}");
        }
        // Dependent or malformed constraints are errors.
        let twice = EigenOptions {
            constraints: vec![unit(3), unit(3)],
            ..Default::default()
        };
        assert!(matches!(
            eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &twice),
            Err(EigenError::InvalidOption {
                name: "constraints",
                ..
            })
        ));
        let short = EigenOptions {
            constraints: vec![vec![1.0; 3]],
            ..Default::default()
        };
        assert!(matches!(
            eigs_shift_invert(l.as_ref(), Mass::Lumped(&ones), &short),
            Err(EigenError::Solve(SolveError::DimensionMismatch { .. }))
        ));
    }
}
