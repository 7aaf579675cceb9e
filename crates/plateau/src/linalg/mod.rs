//! Sparse linear algebra: assembly helpers, the sparse Cholesky factorisation with a reusable
//! symbolic analysis, and the single solve path for Dirichlet-type problems.
