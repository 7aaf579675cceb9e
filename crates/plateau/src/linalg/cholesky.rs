//! Sparse Cholesky factorisation $A = P^\top L L^\top P$ of a symmetric positive definite matrix,
//! with the symbolic analysis (fill-reducing ordering, elimination tree, supernodes) kept apart
//! from the numeric factorisation.
//!
//! The sparsity pattern of a stiffness matrix depends only on the mesh, so the Pinkall–Polthier
//! iteration (Polthier §2.4, §3.4) analyses once per connectivity ([`SymbolicCholesky::new`]) and
//! refactors numerically for every new set of cotangent weights ([`Cholesky::refactor`], which
//! reuses the factor buffer and the workspace and allocates nothing).
//!
//! Backend: faer's low-level `sparse::linalg::cholesky` API. It was chosen over the high-level
//! `solvers::{SymbolicLlt, Llt}` because it lets the factor values and the numeric workspace be
//! kept between refactorisations and takes the parallelism as an argument instead of reading the
//! global setting; see `benches/results/2026-12-13-solver.md` for the measured difference. Only
//! the lower triangle of the matrix is read.
//!
//! Callers that refactor one pattern many times (the Dirichlet solver, Newton's blocks, the CMC
//! system) renumber it once into its elimination order (`Renumbered`) and factor it under the
//! identity, which faer then neither permutes per factorisation nor per solve. Factors of 4 MiB or
//! more ask for transparent huge pages (Linux), since every solve streams through them twice.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky as fc;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

use super::{check_rhs, square, SolveError};

/// The fill-reducing ordering used by the symbolic analysis.
///
/// Mirrors faer's `SymmetricOrdering` but owns its permutation, so the analysis does not borrow.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum SymmetricOrdering {
    /// Approximate minimum degree (faer's built-in AMD).
    #[default]
    Amd,
    /// No reordering.
    Identity,
    /// A caller-supplied permutation, e.g. a nested-dissection ordering of the mesh
    /// ([`super::nested_dissection`]). `fwd[i]` is the old index of new row `i` (the convention
    /// of faer and of scikit-sparse's `Factor.P()`).
    Custom(Vec<usize>),
}

/// Options of the symbolic analysis and of every factorisation built from it.
#[derive(Clone, Debug, PartialEq)]
pub struct CholeskyOptions {
    /// Fill-reducing ordering.
    pub ordering: SymmetricOrdering,
    /// When to use the supernodal (blocked) rather than the simplicial factorisation. faer's
    /// `AUTO` picks simplicial for mesh Laplacians of ~10k vertices where supernodal is about
    /// twice as fast, so the default forces supernodal.
    pub supernodal: SupernodalThreshold,
    /// Parallelism of the numeric factorisation and the solves. `Par::Seq` by default: on the
    /// 2-core benchmark machine the rayon-parallel supernodal solve was several times slower.
    pub par: Par,
}

impl Default for CholeskyOptions {
    fn default() -> Self {
        CholeskyOptions {
            ordering: SymmetricOrdering::Amd,
            supernodal: SupernodalThreshold::FORCE_SUPERNODAL,
            par: Par::Seq,
        }
    }
}

#[derive(Debug)]
struct SymbolicInner {
    faer: fc::SymbolicCholesky<usize>,
    n: usize,
    /// Column pointers of the analysed lower-triangle pattern.
    col_ptr: Vec<usize>,
    /// Fingerprint of the analysed lower-triangle row indices.
    row_hash: u64,
    par: Par,
}

/// The symbolic analysis of a sparse Cholesky factorisation: ordering, elimination tree and
/// supernodal structure of $L$ for a given n×n pattern. Cheap to clone (shared).
#[derive(Clone, Debug)]
pub struct SymbolicCholesky {
    inner: Arc<SymbolicInner>,
}

/// Lower-triangle pattern summary used to check that a refactorised matrix matches the analysis.
fn lower_pattern(pattern: SymbolicSparseColMatRef<'_, usize>) -> (Vec<usize>, u64) {
    let n = pattern.ncols();
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut count = 0;
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            if i >= j {
                count += 1;
                h = (h ^ (i as u64)).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        h = (h ^ u64::MAX).wrapping_mul(0x0000_0100_0000_01b3);
        col_ptr.push(count);
    }
    (col_ptr, h)
}

impl SymbolicCholesky {
    /// Analyses the lower triangle of an n×n symmetric `pattern`: computes the fill-reducing
    /// ordering and the symbolic factor.
    ///
    /// # Errors
    /// [`SolveError::DimensionMismatch`] if the pattern is not square,
    /// [`SolveError::InvalidOrdering`] for a custom ordering that is not a permutation of `0..n`,
    /// [`SolveError::OutOfMemory`] / [`SolveError::IndexOverflow`] for resource failure.
    pub fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        options: &CholeskyOptions,
    ) -> Result<Self, SolveError> {
        let n = square(pattern.nrows(), pattern.ncols())?;
        let params = fc::CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: options.supernodal,
            ..Default::default()
        };
        let inv;
        let faer = match &options.ordering {
            SymmetricOrdering::Amd => fc::factorize_symbolic_cholesky(
                pattern,
                Side::Lower,
                fc::SymmetricOrdering::Amd,
                params,
            )?,
            // A lower-triangular pattern is factored as it is, with no permutation to apply to
            // the matrix on every refactorisation nor to the right-hand sides on every solve.
            // faer's unpermuted analysis reads the upper triangle whatever the side, so it is
            // given the transpose; the numeric factorisation reads the lower one as stored.
            SymmetricOrdering::Identity if is_lower(pattern) => fc::factorize_symbolic_cholesky(
                transpose(pattern).as_ref(),
                Side::Upper,
                fc::SymmetricOrdering::Identity,
                params,
            )?,
            // Otherwise the identity is passed as an explicit permutation: faer's unpermuted
            // simplicial path transposes the whole matrix instead of selecting the lower
            // triangle, which breaks full symmetric storage.
            SymmetricOrdering::Identity | SymmetricOrdering::Custom(_) => {
                let identity: Vec<usize>;
                let fwd = match &options.ordering {
                    SymmetricOrdering::Custom(fwd) => fwd,
                    _ => {
                        identity = (0..n).collect();
                        &identity
                    }
                };
                inv = inverse_permutation(fwd, n)?;
                let perm = PermRef::new_checked(fwd, &inv, n);
                fc::factorize_symbolic_cholesky(
                    pattern,
                    Side::Lower,
                    fc::SymmetricOrdering::Custom(perm),
                    params,
                )?
            }
        };
        let (col_ptr, row_hash) = lower_pattern(pattern);
        Ok(SymbolicCholesky {
            inner: Arc::new(SymbolicInner {
                faer,
                n,
                col_ptr,
                row_hash,
                par: options.par,
            }),
        })
    }

    /// Dimension n of the analysed matrix.
    pub fn n(&self) -> usize {
        self.inner.n
    }

    /// Number of stored values of the factor $L$ (explicit zeros inside supernodes included).
    pub fn factor_len(&self) -> usize {
        self.inner.faer.len_val()
    }

    /// The multiplications of a numeric factorisation, $\sum_j c_j^2$ over the columns j of $L$
    /// with $c_j$ entries below the diagonal (explicit zeros of supernodes included).
    pub(crate) fn flops(&self) -> f64 {
        let square = |c: usize| (c as f64) * (c as f64);
        match self.inner.faer.raw() {
            fc::SymbolicCholeskyRaw::Supernodal(s) => (0..s.n_supernodes())
                .map(|k| {
                    let width = s.supernode_end()[k] - s.supernode_begin()[k];
                    let below = s.nnz_per_super()[k];
                    (0..width)
                        .map(|c| square(width - c - 1 + below))
                        .sum::<f64>()
                })
                .sum(),
            fc::SymbolicCholeskyRaw::Simplicial(s) => s
                .col_ptr()
                .windows(2)
                .map(|w| square((w[1] - w[0]).saturating_sub(1)))
                .sum(),
        }
    }

    /// Whether the supernodal (blocked) factorisation was selected.
    pub fn is_supernodal(&self) -> bool {
        matches!(
            self.inner.faer.raw(),
            fc::SymbolicCholeskyRaw::Supernodal(_)
        )
    }

    /// The fill-reducing permutation in use (`fwd[i]` = old index of new row `i`), if any.
    pub fn permutation(&self) -> Option<&[usize]> {
        self.inner.faer.perm().map(|p| p.arrays().0)
    }

    /// faer's symbolic factor, for the LDLᵀ factorisation built on the same analysis.
    pub(crate) fn faer_symbolic(&self) -> &fc::SymbolicCholesky<usize> {
        &self.inner.faer
    }

    /// The parallelism chosen at analysis time.
    pub(crate) fn par(&self) -> Par {
        self.inner.par
    }

    pub(crate) fn check_matrix(
        &self,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), SolveError> {
        let n = self.inner.n;
        if a.nrows() != n || a.ncols() != n {
            return Err(SolveError::DimensionMismatch {
                what: "matrix",
                expected: n,
                got: if a.nrows() != n { a.nrows() } else { a.ncols() },
            });
        }
        let (col_ptr, h) = lower_pattern(a.symbolic());
        if col_ptr != self.inner.col_ptr || h != self.inner.row_hash {
            return Err(SolveError::PatternMismatch);
        }
        check_finite(a)
    }
}

/// Returns `NonFinite` for the first NaN/∞ stored in `a` (either triangle: a non-finite value
/// anywhere in the input is reported even where it would not be read).
pub(crate) fn check_finite(a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
    for j in 0..a.ncols() {
        for (&i, &v) in a
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .zip(a.val_of_col(j))
        {
            if !v.is_finite() {
                return Err(SolveError::NonFinite {
                    what: "matrix",
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Whether `pattern` stores nothing above the diagonal.
fn is_lower(pattern: SymbolicSparseColMatRef<'_, usize>) -> bool {
    (0..pattern.ncols()).all(|j| pattern.row_idx_of_col_raw(j).iter().all(|&i| i >= j))
}

/// The transpose of a square pattern, with sorted row indices.
fn transpose(pattern: SymbolicSparseColMatRef<'_, usize>) -> SymbolicSparseColMat<usize> {
    let n = pattern.ncols();
    let mut col_ptr = vec![0usize; n + 1];
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            col_ptr[i + 1] += 1;
        }
    }
    for i in 0..n {
        col_ptr[i + 1] += col_ptr[i];
    }
    let mut next = col_ptr.clone();
    let mut row_idx = vec![0usize; col_ptr[n]];
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            row_idx[next[i]] = j;
            next[i] += 1;
        }
    }
    SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx)
}

/// The lower-triangle pattern $P A P^\top$ of the lower-triangle pattern `a` under the
/// renumbering `new_of` (old index → new), with sorted rows, and for each of its entries the
/// position of the entry of `a` it comes from.
fn permute_lower(
    a: SymbolicSparseColMatRef<'_, usize>,
    new_of: &[usize],
) -> (SymbolicSparseColMat<usize>, Vec<usize>) {
    let m = a.ncols();
    let mut col_ptr = vec![0usize; m + 1];
    for j in 0..m {
        for &i in a.row_idx_of_col_raw(j) {
            col_ptr[new_of[i].min(new_of[j]) + 1] += 1;
        }
    }
    for c in 0..m {
        col_ptr[c + 1] += col_ptr[c];
    }
    // Rows and their source positions in two arrays, sorted column by column in place: an array
    // of pairs for the whole pattern (16 bytes an entry, read only to be split) cost more in
    // fresh pages (about 3.3 µs a page on the benchmark VM,
    // `benches/results/2026-12-24-allocator-cold.md`) than its sort, and sorting every column
    // through a scratch of pairs took 1.27–1.72 ms against 1.24–1.37 ms in place on the 10k
    // catenoid's normal block.
    let mut next = col_ptr.clone();
    let mut row_idx = vec![0usize; col_ptr[m]];
    let mut slots = vec![0usize; col_ptr[m]];
    for j in 0..m {
        for (pos, &i) in a.col_range(j).zip(a.row_idx_of_col_raw(j)) {
            let (r, c) = (new_of[i].max(new_of[j]), new_of[i].min(new_of[j]));
            (row_idx[next[c]], slots[next[c]]) = (r, pos);
            next[c] += 1;
        }
    }
    let mut pairs = Vec::new();
    for c in 0..m {
        let range = col_ptr[c]..col_ptr[c + 1];
        let (rows, from) = (&mut row_idx[range.clone()], &mut slots[range]);
        if rows.len() <= SORT_BY_INSERTION {
            // Rows are distinct: insertion sort of both arrays by row.
            for k in 1..rows.len() {
                let (r, p) = (rows[k], from[k]);
                let mut i = k;
                while i > 0 && rows[i - 1] > r {
                    (rows[i], from[i]) = (rows[i - 1], from[i - 1]);
                    i -= 1;
                }
                (rows[i], from[i]) = (r, p);
            }
        } else {
            pairs.clear();
            pairs.extend(rows.iter().copied().zip(from.iter().copied()));
            pairs.sort_unstable();
            for ((r, p), (row, slot)) in pairs.iter().zip(rows.iter_mut().zip(from.iter_mut())) {
                (*row, *slot) = (*r, *p);
            }
        }
    }
    (
        SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row_idx),
        slots,
    )
}

/// Columns of at most this many entries are sorted in place by [`permute_lower`] (a surface's
/// columns hold its vertex degrees, 3–8 entries, or three times that with 3×3 blocks).
const SORT_BY_INSERTION: usize = 32;

/// A symmetric pattern renumbered once into the elimination order of its ordering, with the
/// symbolic factorisation of the renumbered matrix under the identity: a caller that refactors
/// many times on one pattern writes entry p of its own matrix to position `dest[p]` of the
/// renumbered one and moves row i of its right-hand sides to row `new_of[i]`, so that no
/// numeric factorisation permutes the matrix and no solve the right-hand sides (faer does both
/// on every call otherwise: 2.7% of a Pinkall–Polthier step at 100k vertices, 7% of a flip-heavy
/// helicoid run's Newton steps).
#[derive(Clone, Debug)]
pub(crate) struct Renumbered<A = SymbolicCholesky> {
    /// The analysis of `pattern`.
    pub(crate) symbolic: A,
    /// The renumbered lower-triangle pattern, rows sorted.
    pub(crate) pattern: SymbolicSparseColMat<usize>,
    /// Position in `pattern` of each stored entry of the original pattern.
    pub(crate) dest: Vec<usize>,
    /// New index of each original row.
    pub(crate) new_of: Vec<usize>,
}

impl Renumbered {
    /// Renumbers the lower-triangle `pattern` by `options.ordering` (AMD computed here, a custom
    /// permutation checked, the identity kept) and analyses the result with the other options.
    ///
    /// # Errors
    /// As [`SymbolicCholesky::new`].
    pub(crate) fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        options: &CholeskyOptions,
    ) -> Result<Self, SolveError> {
        let n = pattern.nrows();
        let fwd = match &options.ordering {
            SymmetricOrdering::Amd => amd_order(pattern)?,
            SymmetricOrdering::Custom(fwd) => fwd.clone(),
            SymmetricOrdering::Identity => (0..n).collect(),
        };
        Renumbered::with_order(pattern, fwd, |p| {
            SymbolicCholesky::new(
                p,
                &CholeskyOptions {
                    ordering: SymmetricOrdering::Identity,
                    ..options.clone()
                },
            )
        })
    }
}

impl<A> Renumbered<A> {
    /// The same renumbering with the analysis mapped by `f`.
    pub(crate) fn map<B>(self, f: impl FnOnce(A) -> B) -> Renumbered<B> {
        Renumbered {
            symbolic: f(self.symbolic),
            pattern: self.pattern,
            dest: self.dest,
            new_of: self.new_of,
        }
    }

    /// Renumbers the lower-triangle `pattern` by `fwd` (`fwd[i]` = old index of new row `i`,
    /// checked) and analyses the result with `analyse`.
    ///
    /// # Errors
    /// [`SolveError::InvalidOrdering`] if `fwd` is not a permutation, and those of `analyse`.
    pub(crate) fn with_order(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        fwd: Vec<usize>,
        analyse: impl FnOnce(SymbolicSparseColMatRef<'_, usize>) -> Result<A, SolveError>,
    ) -> Result<Self, SolveError> {
        let new_of = inverse_permutation(&fwd, pattern.nrows())?;
        let (renumbered, slots) = permute_lower(pattern, &new_of);
        // dest[slots[q]] = q: the inverse of `slots`.
        let mut dest = vec![0; slots.len()];
        for (q, &p) in slots.iter().enumerate() {
            dest[p] = q;
        }
        Ok(Renumbered {
            symbolic: analyse(renumbered.as_ref())?,
            pattern: renumbered,
            dest,
            new_of,
        })
    }

    /// Per-entry data of the original pattern (`v[p]` for its entry p) in the order of the
    /// renumbered one.
    pub(crate) fn entries_to_new<T: Copy + Default>(&self, v: &[T]) -> Vec<T> {
        scatter(v, &self.dest)
    }

    /// Per-row data of the original numbering (a right-hand side) in the renumbered one.
    pub(crate) fn rows_to_new<T: Copy + Default>(&self, v: &[T]) -> Vec<T> {
        scatter(v, &self.new_of)
    }

    /// Per-row data of the renumbered numbering (a solution) back in the original one.
    pub(crate) fn rows_from_new<T: Copy>(&self, v: &[T]) -> Vec<T> {
        self.new_of.iter().map(|&r| v[r]).collect()
    }
}

/// `out[to[i]] = v[i]`.
fn scatter<T: Copy + Default>(v: &[T], to: &[usize]) -> Vec<T> {
    let mut out = vec![T::default(); v.len()];
    for (&x, &t) in v.iter().zip(to) {
        out[t] = x;
    }
    out
}

/// The approximate-minimum-degree ordering (faer's, with its default control) of the symmetric
/// pattern $P + P^\top$ of the square `pattern` (either triangle, or both, may be stored), as
/// `fwd` with `fwd[i]` the old index of new row `i`: the ordering [`SymmetricOrdering::Amd`]
/// uses, for callers that number their unknowns in it themselves.
///
/// # Errors
/// [`SolveError::DimensionMismatch`] if the pattern is not square,
/// [`SolveError::OutOfMemory`] / [`SolveError::IndexOverflow`] for resource failure.
pub(crate) fn amd_order(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<Vec<usize>, SolveError> {
    let n = square(pattern.nrows(), pattern.ncols())?;
    let (mut fwd, mut inv) = (vec![0usize; n], vec![0usize; n]);
    let req =
        faer::sparse::linalg::amd::order_maybe_unsorted_scratch::<usize>(n, pattern.compute_nnz());
    let mut mem = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
    faer::sparse::linalg::amd::order_maybe_unsorted(
        &mut fwd,
        &mut inv,
        pattern,
        faer::sparse::linalg::amd::Control::default(),
        MemStack::new(&mut mem),
    )?;
    Ok(fwd)
}

pub(crate) fn inverse_permutation(fwd: &[usize], n: usize) -> Result<Vec<usize>, SolveError> {
    if fwd.len() != n {
        return Err(SolveError::InvalidOrdering { n });
    }
    let mut inv = vec![usize::MAX; n];
    for (new, &old) in fwd.iter().enumerate() {
        if old >= n || inv[old] != usize::MAX {
            return Err(SolveError::InvalidOrdering { n });
        }
        inv[old] = new;
    }
    Ok(inv)
}

/// The floating-point type of a numeric factor: `f64`, or `f32` for a preconditioner (half the
/// memory traffic, relative accuracy about 6e-8 · cond(A)). Matrices and right-hand sides are
/// always `f64`; an `f32` factor converts them.
pub trait FactorScalar:
    faer::traits::ComplexField
    + Copy
    + Default
    + Send
    + Sync
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::SubAssign
    + 'static
{
    /// `x` rounded to this type.
    fn from_f64(x: f64) -> Self;
    /// This value as `f64`.
    fn to_f64(self) -> f64;
    /// Whether a matrix is rounded into a buffer of this type before its factorisation
    /// ([`FactorScalar::native`]).
    const ROUNDED: bool;
    /// `a` with its values in this type: `a` itself for `f64`, else rounded into `buf`.
    fn native<'a>(
        a: SparseColMatRef<'a, usize, f64>,
        buf: &'a mut Vec<Self>,
    ) -> SparseColMatRef<'a, usize, Self>;
    /// Solves with `llt` in place on `rhs` (through a copy in this type unless `f64`).
    fn solve(
        llt: fc::LltRef<'_, usize, Self>,
        rhs: MatMut<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    );
}

impl FactorScalar for f64 {
    const ROUNDED: bool = false;
    fn from_f64(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn native<'a>(
        a: SparseColMatRef<'a, usize, f64>,
        _: &'a mut Vec<f64>,
    ) -> SparseColMatRef<'a, usize, f64> {
        a
    }
    fn solve(
        llt: fc::LltRef<'_, usize, f64>,
        rhs: MatMut<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        llt.solve_in_place_with_conj(Conj::No, rhs, par, stack);
    }
}

impl FactorScalar for f32 {
    const ROUNDED: bool = true;
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn native<'a>(
        a: SparseColMatRef<'a, usize, f64>,
        buf: &'a mut Vec<f32>,
    ) -> SparseColMatRef<'a, usize, f32> {
        buf.clear();
        buf.extend(a.val().iter().map(|&x| f32::from_f64(x)));
        SparseColMatRef::new(a.symbolic(), buf)
    }
    fn solve(
        llt: fc::LltRef<'_, usize, f32>,
        mut rhs: MatMut<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        let (n, k) = (rhs.nrows(), rhs.ncols());
        let mut x = faer::Mat::<f32>::from_fn(n, k, |i, j| rhs[(i, j)] as f32);
        llt.solve_in_place_with_conj(Conj::No, x.as_mut(), par, stack);
        for j in 0..k {
            for i in 0..n {
                rhs[(i, j)] = f64::from(x[(i, j)]);
            }
        }
    }
}

/// The buffers of a numeric factorisation on a [`SymbolicCholesky`] (the factor, the matrix
/// rounded to `T`, the workspace), allocated and written once, so that a caller can have their
/// pages mapped ahead of the first factorisation, on a thread with time to spare
/// ([`Cholesky::factor_in_storage`]). A fresh page costs far more than the stores into it: on the
/// benchmark machine a first factorisation of the 200k-vertex catenoid's tangential block spent
/// 108–168 ms of its 400 ms per half in the allocation of a 93 MB factor, a refactorisation
/// none.
pub(crate) struct FactorStorage<T: FactorScalar> {
    values: Vec<T>,
    matrix: Vec<T>,
    workspace: MemBuffer,
}

impl<T: FactorScalar> std::fmt::Debug for FactorStorage<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FactorStorage")
            .field("factor_len", &self.values.len())
            .field("workspace_bytes", &self.workspace.len())
            .finish_non_exhaustive()
    }
}

impl<T: FactorScalar> FactorStorage<T> {
    /// Allocates and writes the buffers.
    ///
    /// # Errors
    /// [`SolveError::OutOfMemory`].
    pub(crate) fn new(symbolic: &SymbolicCholesky) -> Result<Self, SolveError> {
        let values = zeroed(symbolic.factor_len())?;
        let matrix = if T::ROUNDED {
            zeroed(*symbolic.inner.col_ptr.last().unwrap_or(&0))?
        } else {
            Vec::new()
        };
        let req = symbolic
            .inner
            .faer
            .factorize_numeric_llt_scratch::<T>(symbolic.inner.par, Spec::default());
        let mut workspace = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        workspace.fill(std::mem::MaybeUninit::new(0));
        Ok(FactorStorage {
            values,
            matrix,
            workspace,
        })
    }
}

/// A numeric sparse Cholesky factorisation $P A P^\top = L L^\top$ built on a
/// [`SymbolicCholesky`], stored in precision `T` (see [`FactorScalar`]). Shape n×n; the matrix
/// must be symmetric positive definite, and only its lower triangle is read.
pub struct Cholesky<T: FactorScalar = f64> {
    symbolic: SymbolicCholesky,
    values: Vec<T>,
    /// The matrix values rounded to `T` (empty for `f64`, which reads the input directly).
    matrix: Vec<T>,
    workspace: MemBuffer,
    /// `None` while the factor is valid; the error of the last failed factorisation otherwise.
    failed: Option<SolveError>,
}

impl<T: FactorScalar> std::fmt::Debug for Cholesky<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cholesky")
            .field("symbolic", &self.symbolic)
            .field("factor_len", &self.values.len())
            .field("failed", &self.failed)
            .finish_non_exhaustive()
    }
}

impl Cholesky {
    /// Factors `a` (n×n, symmetric positive definite, same pattern as the analysis).
    ///
    /// # Errors
    /// Bad input: [`SolveError::DimensionMismatch`], [`SolveError::PatternMismatch`],
    /// [`SolveError::NonFinite`]. Numerical failure: [`SolveError::NotPositiveDefinite`] with the
    /// original column of the failed pivot. Resource failure: [`SolveError::OutOfMemory`].
    pub fn factor(
        symbolic: &SymbolicCholesky,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        Cholesky::factor_in(symbolic, a)
    }
}

impl Cholesky<f32> {
    /// [`Cholesky::factor`] with the factor stored in single precision (a preconditioner).
    ///
    /// # Errors
    /// As [`Cholesky::factor`].
    pub fn factor_single(
        symbolic: &SymbolicCholesky,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        Cholesky::factor_in(symbolic, a)
    }
}

impl<T: FactorScalar> Cholesky<T> {
    /// [`Cholesky::factor`] in precision `T`.
    pub(crate) fn factor_in(
        symbolic: &SymbolicCholesky,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        Self::factor_in_storage(symbolic, FactorStorage::new(symbolic)?, a)
    }

    /// [`Cholesky::factor_in`] into buffers allocated ahead of time ([`FactorStorage`]).
    pub(crate) fn factor_in_storage(
        symbolic: &SymbolicCholesky,
        storage: FactorStorage<T>,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        let FactorStorage {
            values,
            matrix,
            workspace,
        } = storage;
        let mut chol = Cholesky {
            symbolic: symbolic.clone(),
            values,
            matrix,
            workspace,
            failed: None,
        };
        chol.refactor(a)?;
        Ok(chol)
    }

    /// Numeric refactorisation with new values on the analysed pattern, reusing the factor buffer
    /// and the workspace (no allocation).
    ///
    /// After an error the factorisation is unusable until a later refactor succeeds; `solve`
    /// returns the same error meanwhile.
    ///
    /// # Errors
    /// As [`Cholesky::factor`].
    pub fn refactor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        let r = self.refactor_inner(a);
        self.failed = r.as_ref().err().cloned();
        r
    }

    /// [`Cholesky::refactor`] without the pattern and finiteness checks, for a caller that built
    /// `a` on the analysed pattern from values it has checked (they cost about 1 ms at 100k
    /// unknowns). Dimensions are still checked.
    pub(crate) fn refactor_analysed(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), SolveError> {
        let n = self.symbolic.inner.n;
        let r = if a.nrows() != n || a.ncols() != n {
            Err(SolveError::DimensionMismatch {
                what: "matrix",
                expected: n,
                got: a.nrows(),
            })
        } else {
            self.factor_numeric(a)
        };
        self.failed = r.as_ref().err().cloned();
        r
    }

    fn refactor_inner(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        self.symbolic.check_matrix(a)?;
        self.factor_numeric(a)
    }

    fn factor_numeric(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        let inner = &self.symbolic.inner;
        let stack = MemStack::new(&mut self.workspace);
        let r = inner.faer.factorize_numeric_llt(
            &mut self.values,
            T::native(a, &mut self.matrix),
            Side::Lower,
            LltRegularization::default(),
            inner.par,
            stack,
            Spec::default(),
        );
        match r {
            Ok(_) => Ok(()),
            Err(LltError::NonPositivePivot { index }) => {
                let column = match inner.faer.perm() {
                    Some(p) => p.arrays().0.get(index).copied().unwrap_or(index),
                    None => index,
                };
                Err(SolveError::NotPositiveDefinite { column })
            }
        }
    }

    /// The supernodal factor, if the analysis chose the supernodal factorisation and the last
    /// factorisation succeeded.
    pub(crate) fn supernodal(&self) -> Option<fc::supernodal::SupernodalLltRef<'_, usize, T>> {
        match (self.symbolic.inner.faer.raw(), &self.failed) {
            (fc::SymbolicCholeskyRaw::Supernodal(s), None) => {
                Some(fc::supernodal::SupernodalLltRef::new(s, &self.values))
            }
            _ => None,
        }
    }

    /// The symbolic analysis this factorisation is built on.
    pub fn symbolic(&self) -> &SymbolicCholesky {
        &self.symbolic
    }

    /// Solves $A X = B$ in place for all columns of `rhs` (n×k) at once.
    ///
    /// # Errors
    /// [`SolveError::DimensionMismatch`] if `rhs` does not have n rows, [`SolveError::NonFinite`]
    /// for a NaN/∞ in `rhs`, the error of the last factorisation if it failed, and
    /// [`SolveError::OutOfMemory`].
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let inner = &self.symbolic.inner;
        check_rhs(rhs.as_ref(), inner.n)?;
        if inner.n == 0 || rhs.ncols() == 0 {
            return Ok(());
        }
        let req = inner
            .faer
            .solve_in_place_scratch::<T>(rhs.ncols(), inner.par);
        let mut mem = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        let llt = fc::LltRef::new(&inner.faer, &self.values);
        T::solve(llt, rhs, inner.par, MemStack::new(&mut mem));
        Ok(())
    }
}

/// A zeroed buffer for the numeric factor of `symbolic`, or [`SolveError::OutOfMemory`] instead
/// of an abort when it cannot be allocated.
pub(crate) fn factor_values(symbolic: &SymbolicCholesky) -> Result<Vec<f64>, SolveError> {
    zeroed(symbolic.factor_len())
}

/// Buffers at least this large are backed by transparent huge pages where the system offers
/// them on request.
const HUGE_PAGE_MIN_BYTES: usize = 4 << 20;

/// Asks the kernel to back the reserved, not yet touched, capacity of `v` with 2 MiB pages
/// (`madvise(MADV_HUGEPAGE)`; Linux only, advisory, and a no-op when transparent huge pages are
/// off). A factor is streamed through twice per solve and written once per factorisation; with
/// 4 KiB pages (the default where THP is `madvise`-only, as on the benchmark machine) the
/// Pinkall–Polthier step at 100k vertices took 67.6 ms, with huge pages 62.7 ms (medians of 4
/// interleaved runs, `benches/results/2026-12-20-pp-step-renumbered.md`).
fn advise_huge_pages<T>(v: &Vec<T>) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 1 << 21;
        let bytes = v.capacity() * std::mem::size_of::<T>();
        if bytes < HUGE_PAGE_MIN_BYTES {
            return;
        }
        let start = v.as_ptr() as usize;
        let aligned = start.next_multiple_of(HUGE);
        let end = start + bytes;
        if aligned < end {
            // SAFETY: the range lies within `v`'s allocation, and MADV_HUGEPAGE only changes how
            // the kernel backs it, never its contents or validity; its result is advisory and
            // ignored.
            unsafe {
                libc::madvise(
                    aligned as *mut libc::c_void,
                    end - aligned,
                    libc::MADV_HUGEPAGE,
                );
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = v;
}

/// `len` zeros, written (so that their pages are mapped) and with huge pages advised for large
/// buffers, or [`SolveError::OutOfMemory`] instead of an abort.
pub(crate) fn zeroed<T: Copy + Default>(len: usize) -> Result<Vec<T>, SolveError> {
    let mut values = Vec::new();
    values
        .try_reserve_exact(len)
        .map_err(|_| SolveError::OutOfMemory)?;
    advise_huge_pages(&values);
    values.resize(len, T::default());
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lower triangle of an n×n pattern with the entries `(row, col)`, row ≥ col, and the
    /// diagonal.
    fn lower(n: usize, entries: impl Fn(usize, usize) -> bool) -> SymbolicSparseColMat<usize> {
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for j in 0..n {
            row_idx.extend((j..n).filter(|&i| i == j || entries(i, j)));
            col_ptr.push(row_idx.len());
        }
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx)
    }

    #[test]
    fn flops_count_the_squares_of_the_column_counts() {
        let n = 12;
        for supernodal in [
            SupernodalThreshold::FORCE_SUPERNODAL,
            SupernodalThreshold::FORCE_SIMPLICIAL,
        ] {
            let options = CholeskyOptions {
                ordering: SymmetricOrdering::Identity,
                supernodal,
                par: Par::Seq,
            };
            // Dense: column j has n − 1 − j entries below the diagonal, Σ (n−1−j)² = (n−1)n(2n−1)/6.
            let dense = SymbolicCholesky::new(lower(n, |_, _| true).as_ref(), &options).unwrap();
            assert_eq!(dense.flops(), ((n - 1) * n * (2 * n - 1) / 6) as f64);
            // Tridiagonal: no fill, one entry below each diagonal but the last; faer's relaxed
            // supernodes may store (and multiply) explicit zeros, up to the dense count.
            let tri =
                SymbolicCholesky::new(lower(n, |i, j| i == j + 1).as_ref(), &options).unwrap();
            if tri.is_supernodal() {
                assert!((n - 1) as f64 <= tri.flops() && tri.flops() <= dense.flops());
            } else {
                assert_eq!(tri.flops(), (n - 1) as f64);
            }
        }
    }
}
