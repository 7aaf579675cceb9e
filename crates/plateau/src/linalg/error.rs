//! The error type of the linear-algebra layer, [`SolveError`].
//!
//! Variants are grouped as faer's `LltError` and pmp's `InvalidInputException`/`SolverException`
//! are: bad input (dimensions, non-finite values, invalid conditions, a pattern that differs from
//! the analysed one), numerical failure (not positive definite, singular, not converged,
//! incompatible right-hand side), and resource failure (out of memory, index overflow).

/// Why a linear solve failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    // ---- bad input ----
    /// Two operands do not fit together (e.g. a right-hand side with the wrong number of rows).
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which operand has the wrong size.
        what: &'static str,
        /// The size that was expected.
        expected: usize,
        /// The size that was given.
        got: usize,
    },
    /// An input contains NaN or ±∞.
    #[error("non-finite value in {what} at row {row}, column {col}")]
    NonFinite {
        /// Which operand holds the value (`"matrix"`, `"rhs"`, `"condition"`, ...).
        what: &'static str,
        /// Row of the value (for a vector or a condition: its index).
        row: usize,
        /// Column of the value (0 for a vector).
        col: usize,
    },
    /// A matrix handed to a numeric refactorisation does not have the sparsity pattern the
    /// symbolic analysis was done for.
    #[error("the matrix does not have the sparsity pattern of the symbolic analysis")]
    PatternMismatch,
    /// A boundary condition is degenerate (zero line direction or plane normal) or does not fit
    /// the number of components.
    #[error("invalid condition at vertex {vertex}: {reason}")]
    InvalidCondition {
        /// The vertex (row of the matrix) carrying the condition.
        vertex: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A custom fill-reducing ordering is not a permutation of `0..n`.
    #[error("the custom ordering is not a permutation of 0..{n}")]
    InvalidOrdering {
        /// The matrix dimension.
        n: usize,
    },

    // ---- numerical failure ----
    /// The Cholesky factorisation met a non-positive pivot: the matrix (or its restriction to the
    /// free degrees of freedom) is not positive definite.
    #[error("matrix is not positive definite: non-positive pivot at column {column}")]
    NotPositiveDefinite {
        /// The column of the input matrix (in its original numbering) whose pivot failed.
        column: usize,
    },
    /// The matrix is singular (e.g. a zero diagonal entry in a preconditioner).
    #[error("matrix is singular")]
    Singular,
    /// An iterative method stopped at its iteration cap before reaching the tolerance.
    #[error(
        "not converged after {iterations} iterations: residual {residual:e} > tolerance {tolerance:e}"
    )]
    NotConverged {
        /// Iterations performed.
        iterations: usize,
        /// Final (relative) residual or gradient norm.
        residual: f64,
        /// The requested tolerance.
        tolerance: f64,
    },
    /// A singular system's right-hand side is not orthogonal to the null space (pure Neumann
    /// problem whose loads do not sum to zero), so no solution exists.
    #[error("right-hand side incompatible with the null space: relative residual {residual:e}")]
    Incompatible {
        /// |Σ bᵢ| / Σ |bᵢ| over the offending component.
        residual: f64,
    },

    // ---- resource failure ----
    /// A workspace could not be allocated.
    #[error("out of memory while allocating solver workspace")]
    OutOfMemory,
    /// The factor has more entries than the index type can address.
    #[error("index overflow: the factor is too large")]
    IndexOverflow,
}

impl From<faer::sparse::FaerError> for SolveError {
    fn from(e: faer::sparse::FaerError) -> Self {
        match e {
            faer::sparse::FaerError::IndexOverflow => SolveError::IndexOverflow,
            _ => SolveError::OutOfMemory,
        }
    }
}
