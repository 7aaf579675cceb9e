//! Sparse linear algebra: the sparse Cholesky factorisation with a reusable symbolic analysis
//! ([`cholesky`]), the single solve path for Dirichlet-type and pure Neumann problems
//! ([`dirichlet`], Polthier §2.2–2.4 and Definition 21; Wardetzky §2.1 for the mean-zero case;
//! large reduced systems are split across a vertex separator into two halves factored and solved
//! on two threads, the private `split` module),
//! iterative solvers ([`cg`]: preconditioned conjugate gradients for SPD systems and the
//! nonlinear conjugate gradients of Polthier §2.5), a geometric nested-dissection ordering
//! ([`nested_dissection`]), Matrix Market files ([`matrix_market`]), the sparse $LDL^\top$
//! factorisation with its inertia ([`ldlt`]; split across a separator like the Cholesky
//! factorisation, with the separator's Schur complement factored by Bunch–Kaufman, in the private
//! `split_ldlt` module) and the shift-invert eigensolver for $L u = \lambda M u$ ([`eigen`]).
//!
//! Matrices are faer's `SparseColMat<usize, f64>`. Symmetric matrices may be stored in full or as
//! their lower triangle: every routine here reads only entries with row ≥ column.

pub mod cg;
pub mod cholesky;
pub mod dirichlet;
pub mod eigen;
mod error;
pub mod ldlt;
pub mod matrix_market;
pub mod nested_dissection;
pub(crate) mod split;
pub(crate) mod split_ldlt;

pub use cg::{
    conjugate_gradient, nonlinear_conjugate_gradient, CgOptions, CgReport, NcgMethod, NcgOptions,
    NcgReport, Preconditioner,
};
pub use cholesky::{Cholesky, CholeskyOptions, FactorScalar, SymbolicCholesky, SymmetricOrdering};
pub use dirichlet::{
    Condition, DirichletOptions, DirichletSolver, FactorReuse, NeumannSolver, SolveStats,
};
pub use eigen::{
    eigs_shift_invert, EigenError, EigenOptions, Eigenpairs, Mass, ShiftFactorization,
};
pub use error::SolveError;
pub use faer::sparse::linalg::SupernodalThreshold;
pub use faer::Par;
pub use ldlt::{Inertia, Ldlt};

use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{MatMut, MatRef};

/// Looks up, once per process and on a thread of its own, what faer's dense kernels read on
/// their first call: the cache sizes, which its x86 matrix product reads from
/// `/sys/devices/system/cpu/*/cache` into a process-wide `OnceLock` (1.4–1.5 ms on the benchmark
/// VM). The first sparse factorisation of a solve calls those kernels for its supernodes, with its
/// other half waiting on that lock meanwhile; started when a solve starts, the reads overlap its
/// set-up instead (`benches/results/2026-12-25-first-factorisation.md`). A no-op after the first
/// call, or if no thread can be started.
pub fn warm_up() {
    static STARTED: std::sync::Once = std::sync::Once::new();
    STARTED.call_once(|| {
        let _detached = std::thread::Builder::new().spawn(|| {
            // Above faer's threshold for its small-matrix kernels (16³ multiply-adds), so the
            // product goes through the kernels that read the cache sizes.
            let a = faer::Mat::<f64>::zeros(17, 17);
            std::hint::black_box(&a * &a);
        });
    });
}

/// The order of the unknowns that follows the vertex order `order` when vertex v holds `k[v]`
/// consecutive unknowns from `offset[v]`, each vertex's kept together (its blocks are dense).
pub(crate) fn dof_order(order: &[usize], offset: &[usize], k: &[usize]) -> Vec<usize> {
    order
        .iter()
        .flat_map(|&v| offset[v]..offset[v] + k[v])
        .collect()
}

/// The first DOF of each vertex when vertex v has `k[v]` consecutive DOFs, and their number.
pub(crate) fn dof_offsets(k: &[usize]) -> (Vec<usize>, usize) {
    let mut offset = Vec::with_capacity(k.len());
    let mut n_dofs = 0;
    for &kv in k {
        offset.push(n_dofs);
        n_dofs += kv;
    }
    (offset, n_dofs)
}

/// The numbering of [`dof_pattern`] without the pattern: `(offset, number of DOFs, number of
/// stored entries)`.
pub(crate) fn dof_layout(
    vertices: SymbolicSparseColMatRef<'_, usize>,
    k: &[usize],
) -> (Vec<usize>, usize, usize) {
    let (offset, n_dofs) = dof_offsets(k);
    let mut nnz = 0;
    for j in 0..k.len() {
        for &i in vertices.row_idx_of_col_raw(j) {
            nnz += match i.cmp(&j) {
                std::cmp::Ordering::Less => 0,
                std::cmp::Ordering::Equal => k[j] * (k[j] + 1) / 2,
                std::cmp::Ordering::Greater => k[i] * k[j],
            };
        }
    }
    (offset, n_dofs, nnz)
}

/// The lower triangle of a symmetric system with `k[v]` DOFs at vertex v on the vertex adjacency
/// `vertices` (every pair of DOFs at adjacent or equal vertices coupled), the DOFs of a vertex
/// numbered consecutively from `offset[v]`; returns `(offset, pattern)`, rows sorted in each
/// column.
pub(crate) fn dof_pattern(
    vertices: SymbolicSparseColMatRef<'_, usize>,
    k: &[usize],
) -> (Vec<usize>, SymbolicSparseColMat<usize>) {
    let n = k.len();
    // Sized in advance: grown by doubling, the arrays would touch twice their pages (about
    // 3.3 µs a fresh page on the benchmark VM, `benches/results/2026-12-24-allocator-cold.md`).
    let (offset, n_dofs, nnz) = dof_layout(vertices, k);
    let mut col_ptr = Vec::with_capacity(n_dofs + 1);
    col_ptr.push(0usize);
    let mut row_idx = Vec::with_capacity(nnz);
    for j in 0..n {
        for b in 0..k[j] {
            for &i in vertices.row_idx_of_col_raw(j) {
                if i < j {
                    continue;
                }
                let first = if i == j { b } else { 0 };
                row_idx.extend((first..k[i]).map(|a| offset[i] + a));
            }
            col_ptr.push(row_idx.len());
        }
    }
    let pattern = SymbolicSparseColMat::new_checked(n_dofs, n_dofs, col_ptr, None, row_idx);
    (offset, pattern)
}

/// The dimension n of an n×n matrix, or [`SolveError::DimensionMismatch`] naming its columns.
pub(crate) fn square(nrows: usize, ncols: usize) -> Result<usize, SolveError> {
    if ncols == nrows {
        Ok(nrows)
    } else {
        Err(SolveError::DimensionMismatch {
            what: "matrix columns",
            expected: nrows,
            got: ncols,
        })
    }
}

/// Checks that the right-hand sides `rhs` have `n` rows and only finite values.
///
/// # Errors
/// [`SolveError::DimensionMismatch`] for the row count, [`SolveError::NonFinite`] naming the
/// first NaN/∞.
pub(crate) fn check_rhs(rhs: MatRef<'_, f64>, n: usize) -> Result<(), SolveError> {
    if rhs.nrows() != n {
        return Err(SolveError::DimensionMismatch {
            what: "rhs rows",
            expected: n,
            got: rhs.nrows(),
        });
    }
    for j in 0..rhs.ncols() {
        for i in 0..n {
            if !rhs[(i, j)].is_finite() {
                return Err(SolveError::NonFinite {
                    what: "rhs",
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// The symmetric adjacency of a square pattern of which either triangle (or both) is stored,
/// diagonal dropped, in compressed form `(ptr, adj)`: the neighbours of v are
/// `adj[ptr[v]..ptr[v + 1]]`. Each stored strictly-lower entry gives one edge, so a pattern
/// stored in full gives each edge once.
pub(crate) fn symmetric_adjacency(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> (Vec<usize>, Vec<usize>) {
    let n = pattern.ncols();
    let mut ptr = vec![0usize; n + 1];
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            if i > j {
                ptr[i + 1] += 1;
                ptr[j + 1] += 1;
            }
        }
    }
    for v in 0..n {
        ptr[v + 1] += ptr[v];
    }
    let mut next = ptr.clone();
    let mut adj = vec![0usize; ptr[n]];
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            if i > j {
                adj[next[i]] = j;
                next[i] += 1;
                adj[next[j]] = i;
                next[j] += 1;
            }
        }
    }
    (ptr, adj)
}

/// $Y \mathrel{+}= \alpha A X$ for a symmetric `a` (n×n) of which only the lower triangle is read;
/// `x` and `y` are n×k.
pub(crate) fn sym_lower_mul_add(
    a: SparseColMatRef<'_, usize, f64>,
    x: MatRef<'_, f64>,
    mut y: MatMut<'_, f64>,
    alpha: f64,
) {
    debug_assert_eq!(a.nrows(), x.nrows());
    debug_assert_eq!(x.nrows(), y.nrows());
    debug_assert_eq!(x.ncols(), y.ncols());
    for c in 0..x.ncols() {
        for j in 0..a.ncols() {
            let xj = x[(j, c)];
            let mut acc = 0.0;
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                if i > j {
                    y[(i, c)] += alpha * v * xj;
                    acc += v * x[(i, c)];
                } else if i == j {
                    acc += v * xj;
                }
            }
            y[(j, c)] += alpha * acc;
        }
    }
}

/// $y \mathrel{+}= \alpha A x$ on slices, lower triangle only (see [`sym_lower_mul_add`]).
pub(crate) fn sym_lower_mul_add_slice(
    a: SparseColMatRef<'_, usize, f64>,
    x: &[f64],
    y: &mut [f64],
    alpha: f64,
) {
    for j in 0..a.ncols() {
        let xj = x[j];
        let mut acc = 0.0;
        for (&i, &v) in a
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .zip(a.val_of_col(j))
        {
            if i > j {
                y[i] += alpha * v * xj;
                acc += v * x[i];
            } else if i == j {
                acc += v * xj;
            }
        }
        y[j] += alpha * acc;
    }
}
