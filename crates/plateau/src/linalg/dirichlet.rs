//! The one solve path for Dirichlet-type problems: minimise $\tfrac12 \sum_c x_c^\top A x_c - b^\top x$
//! over maps $x: V \to \mathbb R^d$ ($d = 1..3$ components sharing one symmetric PSD matrix $A$,
//! e.g. the cotan Laplacian of Polthier eq. (2.7)) subject to per-vertex conditions.
//!
//! Each vertex is [`Condition::Free`] (natural/Neumann boundary), [`Condition::Fixed`]
//! (Dirichlet), [`Condition::OnLine`] (a boundary vertex sliding on a straight line) or
//! [`Condition::InPlane`] (free boundary on a mirror plane) — the boundary conditions of Polthier
//! Definition 21. A constrained vertex is parametrised as $x_v = c_v + B_v y_v$ with $B_v$ a d×k
//! orthonormal basis (k = 0 fixed, 1 line, d−1 plane, d free), and the energy is minimised over
//! $y$: $K y = B^\top (b - A c)$ with $K = B^\top (A \otimes I_d) B$ (assembled sparsely). When all
//! vertices are `Free` or `Fixed` the components decouple: $A_{ff} X_f = B_f - A_{fc} X_c$, one
//! factorisation shared by d right-hand sides (compare geometry-central's `blockDecomposeSquare`
//! and libigl's `min_quad_with_fixed`).
//!
//! [`DirichletSolver`] is built once from the pattern of $A$ and the conditions and keeps the
//! symbolic factorisation; each [`DirichletSolver::solve`] with new values on the same pattern (the
//! next Pinkall–Polthier step) only refactors numerically. A reduced system of
//! [`DirichletOptions::split_min`] unknowns or more (20k by default) is split across a vertex
//! separator into two halves factored and solved on two threads (one level of nested dissection;
//! the Pinkall–Polthier step at 100k vertices 1.3–1.5× faster, at 200k 1.9×, on the 2-core
//! benchmark machine). [`NeumannSolver`] handles the singular
//! pure Neumann problem on closed surfaces: the space of Wardetzky §2.1 with $\int u = 0$.

use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Mat, MatRef};
use glam::DVec3;

use super::cholesky::{check_finite, CholeskyOptions, Renumbered};
use super::nested_dissection::dissection;
use super::split::{renumber_dissected, Analysis, Factor};
use super::{check_rhs, square, sym_lower_mul_add, SolveError};

/// The condition on one vertex of a (vector-valued) Dirichlet problem (Polthier Definition 21).
///
/// For `dim` < 3 components only the first `dim` coordinates of the vectors are used; a scalar
/// problem uses `Free` and `Fixed` (see [`Condition::fixed_scalar`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Condition {
    /// No constraint; a free boundary vertex gets the natural (Neumann) condition.
    Free,
    /// Dirichlet: the value is prescribed.
    Fixed(DVec3),
    /// The vertex may slide along the line $\{point + t\,direction\}$; at the solution the energy
    /// gradient is orthogonal to the line.
    OnLine {
        /// A point of the line.
        point: DVec3,
        /// Its direction (any nonzero length).
        direction: DVec3,
    },
    /// The vertex may move in the plane through `point` with normal `normal` (a mirror plane); at
    /// the solution the energy gradient is parallel to the normal.
    InPlane {
        /// A point of the plane.
        point: DVec3,
        /// Its normal (any nonzero length).
        normal: DVec3,
    },
}

impl Condition {
    /// `Fixed` for a scalar problem: value `v` in the first component.
    pub fn fixed_scalar(v: f64) -> Self {
        Condition::Fixed(DVec3::new(v, 0.0, 0.0))
    }
}

/// Options of a [`DirichletSolver`].
#[derive(Clone, Debug, PartialEq)]
pub struct DirichletOptions {
    /// Options of the sparse Cholesky factorisation of the reduced system.
    pub cholesky: CholeskyOptions,
    /// Use the coupled tangent-coordinate system even when every condition is `Free`/`Fixed`
    /// (for testing that both paths agree).
    pub force_coupled: bool,
    /// Reuse the last numeric factorisation as a preconditioner for the next matrix on the same
    /// pattern instead of refactoring (see [`FactorReuse`]); `None` refactors on every solve.
    pub reuse: Option<FactorReuse>,
    /// Reduced systems with at least this many unknowns are split across a vertex separator
    /// into two halves factored and solved in parallel (one level of nested dissection, see
    /// `linalg::split`; each half is factored supernodally on one thread, whatever `cholesky`
    /// says);
    /// `None` never splits. The result is the same up to rounding and does not depend on the
    /// number of threads.
    pub split_min: Option<usize>,
    /// Vertex positions (one per vertex) for the split: with them the separator is the first
    /// cut of a geometric nested dissection of the vertex graph
    /// ([`nested_dissection`](super::nested_dissection::nested_dissection)) and each half keeps
    /// the dissection's order; without them (or if that cut is unusable) it is a level of a
    /// breadth-first level structure and each half is ordered by AMD. On the 100k-vertex
    /// Pinkall–Polthier benchmark cylinder the dissection's halves take fewer flops and a
    /// fraction of the analysis time (`benches/results/2026-12-22-pp-step-dissection.md`).
    pub split_points: Option<Vec<DVec3>>,
}

/// The default [`DirichletOptions::split_min`]: below it one factorisation on one thread is
/// about as fast (with a separator from a level structure, AMD halves).
pub const SPLIT_MIN_UNKNOWNS: usize = 20_000;

/// [`DirichletOptions::split_min`] for a split at a nested dissection's cut
/// ([`DirichletOptions::split_points`]), whose analysis costs little: a Pinkall–Polthier step on
/// the 10k-vertex benchmark cylinder took 4.1–5.3 ms split against 6.8–7.1 ms whole
/// (2026-12-22).
pub const DISSECTION_SPLIT_MIN_UNKNOWNS: usize = 5_000;

impl Default for DirichletOptions {
    fn default() -> Self {
        DirichletOptions {
            cholesky: CholeskyOptions::default(),
            force_coupled: false,
            reuse: None,
            split_min: Some(SPLIT_MIN_UNKNOWNS),
            split_points: None,
        }
    }
}

/// Solving a matrix by conjugate gradients preconditioned with the exact factorisation of a
/// nearby one (an earlier Pinkall–Polthier iterate): when $K_{new} = K_{old} + E$ with $E$ small,
/// the preconditioned operator $K_{old}^{-1} K_{new}$ is within $\|K_{old}^{-1}E\|$ of the
/// identity and CG gains that factor per iteration, so a few triangular solves replace a numeric
/// factorisation. If the residual has not fallen to `tolerance` within `max_iterations`, the
/// matrix is refactored and solved directly, so the result is always to the given accuracy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FactorReuse {
    /// Required relative residual $\|b - K y\|_2 / \|b\|_2$ per right-hand side (recomputed
    /// at the end, not the recursive one).
    pub tolerance: f64,
    /// Iterations allowed before refactoring. When a solve needed more than half of them, the
    /// next one refactors directly (the preconditioner has drifted too far to pay off).
    pub max_iterations: usize,
}

impl Default for FactorReuse {
    fn default() -> Self {
        FactorReuse {
            tolerance: 1e-13,
            max_iterations: 8,
        }
    }
}

/// How the last [`DirichletSolver::solve`] was done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolveStats {
    /// Whether the matrix was factored numerically.
    pub factored: bool,
    /// Preconditioned CG iterations (0 when solved directly).
    pub cg_iterations: usize,
}

/// Pattern fingerprint of the whole stored matrix: the reduced values are gathered by position.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Fingerprint {
    col_ptr: Vec<usize>,
    hash: u64,
}

impl Fingerprint {
    fn of(p: SymbolicSparseColMatRef<'_, usize>) -> Self {
        let mut col_ptr = Vec::with_capacity(p.ncols() + 1);
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for j in 0..p.ncols() {
            col_ptr.push(p.col_range(j).start);
            for &i in p.row_idx_of_col_raw(j) {
                h = (h ^ i as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
            h = (h ^ u64::MAX).wrapping_mul(0x0000_0100_0000_01b3);
        }
        col_ptr.push(p.col_range(p.ncols().saturating_sub(1)).end);
        Fingerprint { col_ptr, hash: h }
    }
}

/// The entries of A between free and fixed vertices (see `DirichletSolver::coupling`).
#[derive(Debug, Default)]
struct Coupling {
    scatter: Vec<(usize, usize, usize)>,
    gather: Vec<(usize, usize, usize)>,
}

/// Value source of a reduced entry that has no stored counterpart in A (a missing diagonal).
const NO_SOURCE: usize = usize::MAX;

/// Solver for $\min \tfrac12 \sum_c x_c^\top A x_c - b^\top x$ under per-vertex [`Condition`]s,
/// keeping the symbolic factorisation of the reduced system across solves.
///
/// Shapes: A is n×n symmetric PSD (only its lower triangle is read), b and the solution are n×d.
#[derive(Debug)]
pub struct DirichletSolver {
    n: usize,
    dim: usize,
    decoupled: bool,
    /// First reduced DOF of each vertex in the vertex numbering (meaningful only where
    /// `k[v] > 0`).
    offset: Vec<usize>,
    /// Row of K of each DOF of the vertex numbering (K is built in the elimination order).
    dof_at: Vec<usize>,
    /// Reduced DOFs per vertex (decoupled: 0 or 1 with d right-hand sides).
    k: Vec<u8>,
    /// Tangent basis rows B_vᵀ (coupled path only), `basis[v][a]` ∈ R^d padded to 3.
    basis: Vec<[[f64; 3]; 3]>,
    /// c_v: fixed values, line/plane points, zero for free vertices; n×d.
    origin: Mat<f64>,
    /// Whether any vertex has a nonzero origin (skips b − A c otherwise).
    has_origin: bool,
    /// Vertex of each reduced DOF (to report failed pivots in the numbering of A).
    dof_vertex: Vec<usize>,
    /// Decoupled path: the stored lower-triangle entries of A that couple a free vertex to a
    /// fixed one, as (reduced DOF, position in A's values, fixed vertex): in `scatter` those below
    /// the free vertex's diagonal, in `gather` those below the fixed one's, grouped by DOF. The
    /// reduced right-hand side is $b_f - A_{f,c}\,c$ (c vanishes at free vertices), so only
    /// these entries of A are read for it, in the order of a lower-triangle product.
    coupling: Coupling,
    pattern: Fingerprint,
    k_pattern: SymbolicSparseColMat<usize>,
    src: Vec<usize>,
    coef: Vec<f64>,
    k_values: Vec<f64>,
    symbolic: Option<Analysis>,
    factor: Option<Factor>,
    reuse: Option<FactorReuse>,
    last: SolveStats,
}

fn orthonormal_complement(n: DVec3) -> [DVec3; 2] {
    let n = n.normalize();
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        DVec3::X
    } else if n.y.abs() <= n.z.abs() {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let t1 = n.cross(a).normalize();
    [t1, n.cross(t1)]
}

fn truncate(v: DVec3, dim: usize) -> DVec3 {
    DVec3::new(
        v.x,
        if dim > 1 { v.y } else { 0.0 },
        if dim > 2 { v.z } else { 0.0 },
    )
}

/// The reduced system (`natural`: `k[v]` consecutive unknowns from `offset[v]` at vertex v)
/// split at the first cut of a nested dissection of `pattern`'s vertex graph by
/// [`DirichletOptions::split_points`], if the options ask for a split of its size, give the
/// points, and the cut is usable; `None` otherwise.
///
/// # Errors
/// [`SolveError::DimensionMismatch`] if the points are not one per vertex,
/// [`SolveError::NonFinite`] for a non-finite point; those of the analysis.
fn dissected_split(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    natural: SymbolicSparseColMatRef<'_, usize>,
    offset: &[usize],
    k: &[u8],
    options: &DirichletOptions,
) -> Result<Option<Renumbered<Analysis>>, SolveError> {
    let m = natural.nrows();
    let (Some(points), true) = (
        &options.split_points,
        options.split_min.is_some_and(|min| m >= min && m >= 2),
    ) else {
        return Ok(None);
    };
    let k: Vec<usize> = k.iter().map(|&kv| usize::from(kv)).collect();
    let (fwd, sizes) = dissection(pattern, points)?.unknowns(offset, &k);
    renumber_dissected(natural, fwd, sizes)
}

impl DirichletSolver {
    /// Builds the solver for matrices with sparsity `pattern` (n×n, the lower triangle is used),
    /// one condition per vertex, and `dim` ∈ 1..=3 components; computes the symbolic
    /// factorisation of the reduced system.
    ///
    /// # Errors
    /// [`SolveError::DimensionMismatch`] if `conditions.len() != n`, the pattern is not square or
    /// `dim` ∉ 1..=3; [`SolveError::NonFinite`] for a NaN/∞ in a condition;
    /// [`SolveError::InvalidCondition`] for a zero direction/normal; resource errors of
    /// [`SymbolicCholesky::new`](super::SymbolicCholesky::new).
    pub fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        conditions: &[Condition],
        dim: usize,
        options: &DirichletOptions,
    ) -> Result<Self, SolveError> {
        let n = square(pattern.nrows(), pattern.ncols())?;
        if conditions.len() != n {
            return Err(SolveError::DimensionMismatch {
                what: "conditions",
                expected: n,
                got: conditions.len(),
            });
        }
        if !(1..=3).contains(&dim) {
            return Err(SolveError::DimensionMismatch {
                what: "components (1..=3)",
                expected: 3,
                got: dim,
            });
        }
        let decoupled = !options.force_coupled
            && conditions
                .iter()
                .all(|c| matches!(c, Condition::Free | Condition::Fixed(_)));

        let mut k = vec![0u8; n];
        let mut basis = if decoupled {
            Vec::new()
        } else {
            vec![[[0.0; 3]; 3]; n]
        };
        let mut origin = Mat::<f64>::zeros(n, dim);
        let mut has_origin = false;
        for (v, c) in conditions.iter().enumerate() {
            let finite = |p: DVec3| -> Result<DVec3, SolveError> {
                let p = truncate(p, dim);
                if p.is_finite() {
                    Ok(p)
                } else {
                    Err(SolveError::NonFinite {
                        what: "condition",
                        row: v,
                        col: 0,
                    })
                }
            };
            let (c0, tangents): (DVec3, Vec<DVec3>) = match *c {
                Condition::Free => (DVec3::ZERO, [DVec3::X, DVec3::Y, DVec3::Z][..dim].to_vec()),
                Condition::Fixed(p) => (finite(p)?, Vec::new()),
                Condition::OnLine { point, direction } => {
                    let d = finite(direction)?;
                    if d.length_squared() == 0.0 {
                        return Err(SolveError::InvalidCondition {
                            vertex: v,
                            reason: "zero line direction",
                        });
                    }
                    (finite(point)?, vec![d.normalize()])
                }
                Condition::InPlane { point, normal } => {
                    let nrm = finite(normal)?;
                    if nrm.length_squared() == 0.0 {
                        return Err(SolveError::InvalidCondition {
                            vertex: v,
                            reason: "zero plane normal",
                        });
                    }
                    let t = match dim {
                        1 => Vec::new(),
                        2 => {
                            let u = nrm.normalize();
                            vec![DVec3::new(-u.y, u.x, 0.0)]
                        }
                        _ => orthonormal_complement(nrm).to_vec(),
                    };
                    (finite(point)?, t)
                }
            };
            for comp in 0..dim {
                origin[(v, comp)] = c0[comp];
            }
            has_origin |= c0 != DVec3::ZERO;
            if decoupled {
                k[v] = u8::from(!tangents.is_empty());
            } else {
                k[v] = tangents.len() as u8;
                for (a, t) in tangents.iter().enumerate() {
                    basis[v][a] = t.to_array();
                }
            }
        }

        let mut offset = vec![usize::MAX; n];
        let mut dof_vertex = Vec::new();
        for v in 0..n {
            if k[v] > 0 {
                offset[v] = dof_vertex.len();
                for _ in 0..k[v] {
                    dof_vertex.push(v);
                }
            }
        }
        let m = dof_vertex.len();

        // Reduced pattern, column by column (lower triangle, sorted rows).
        let mut col_ptr = Vec::with_capacity(m + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        let mut src = Vec::new();
        let mut coef = Vec::new();
        let mut entries: Vec<(usize, usize)> = Vec::new();
        for j in 0..n {
            if k[j] == 0 {
                continue;
            }
            entries.clear();
            let range = pattern.col_range(j);
            for (pos, &i) in range.zip(pattern.row_idx_of_col_raw(j)) {
                if i >= j && k[i] > 0 {
                    entries.push((i, pos));
                }
            }
            entries.sort_unstable();
            if entries.first().is_none_or(|&(i, _)| i != j) {
                entries.insert(0, (j, NO_SOURCE));
            }
            for b in 0..k[j] as usize {
                for &(i, pos) in &entries {
                    if i == j {
                        // B_jᵀB_j = I: only the diagonal of the diagonal block is nonzero.
                        row_idx.push(offset[j] + b);
                        src.push(pos);
                        if !decoupled {
                            coef.push(1.0);
                        }
                        continue;
                    }
                    for a in 0..k[i] as usize {
                        row_idx.push(offset[i] + a);
                        src.push(pos);
                        if !decoupled {
                            let (bi, bj) = (basis[i][a], basis[j][b]);
                            coef.push(bi[0] * bj[0] + bi[1] * bj[1] + bi[2] * bj[2]);
                        }
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }

        // The DOFs are renumbered in the elimination order once, here, and K is built in that
        // numbering (see `Renumbered`); `dof_at` maps a DOF of the vertex numbering (`offset`)
        // to its row of K.
        let natural = SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row_idx);
        let (k_pattern, dof_at, symbolic) = if m > 0 {
            let r = match dissected_split(pattern, natural.as_ref(), &offset, &k, options)? {
                Some(r) => r,
                None => Analysis::renumber(natural.as_ref(), &options.cholesky, options.split_min)?,
            };
            src = r.entries_to_new(&src);
            if !decoupled {
                coef = r.entries_to_new(&coef);
            }
            dof_vertex = r.rows_to_new(&dof_vertex);
            (r.pattern, r.new_of, Some(r.symbolic))
        } else {
            (natural, Vec::new(), None)
        };
        let mut coupling = Coupling::default();
        if decoupled && has_origin {
            for j in 0..n {
                let range = pattern.col_range(j);
                for (pos, &i) in range.zip(pattern.row_idx_of_col_raw(j)) {
                    if i > j && k[i] > 0 && k[j] == 0 {
                        coupling.scatter.push((dof_at[offset[i]], pos, j));
                    } else if i > j && k[j] > 0 && k[i] == 0 {
                        coupling.gather.push((dof_at[offset[j]], pos, i));
                    }
                }
            }
        }
        let nnz = src.len();
        Ok(DirichletSolver {
            n,
            dim,
            decoupled,
            offset,
            dof_at,
            k,
            basis,
            origin,
            has_origin,
            dof_vertex,
            coupling,
            pattern: Fingerprint::of(pattern),
            k_pattern,
            src,
            coef,
            k_values: vec![0.0; nnz],
            symbolic,
            factor: None,
            reuse: options.reuse,
            last: SolveStats::default(),
        })
    }

    /// Whether the fast path is in use: all conditions `Free`/`Fixed`, one factorisation of
    /// $A_{ff}$ shared by the d components.
    pub fn is_decoupled(&self) -> bool {
        self.decoupled
    }

    /// Number of unknowns of the reduced system (free vertices in the decoupled path; Σ k_v in the
    /// coupled one).
    pub fn n_reduced(&self) -> usize {
        self.dof_vertex.len()
    }

    /// The number of unknowns of the separator when the reduced system is split in two halves
    /// (see [`DirichletOptions::split_min`]), `None` when it is factored whole.
    pub fn separator_len(&self) -> Option<usize> {
        self.symbolic.as_ref().and_then(Analysis::separator)
    }

    /// How the last solve went: factored or preconditioned CG with how many iterations.
    pub fn last_solve(&self) -> SolveStats {
        self.last
    }

    /// Number of components d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Solves $\min_x \tfrac12 \sum_c x_c^\top A x_c - b^\top x$ under the conditions, for the
    /// values of `a` (n×n, the analysed pattern); `b` is n×d (zero for a harmonic map). Refactors
    /// numerically only. Returns the full n×d solution, constrained vertices included.
    ///
    /// # Errors
    /// Bad input: [`SolveError::DimensionMismatch`], [`SolveError::PatternMismatch`],
    /// [`SolveError::NonFinite`]. Numerical failure: [`SolveError::NotPositiveDefinite`] naming
    /// the vertex (row of A) whose pivot failed, e.g. a component of the mesh with no constrained
    /// vertex. Resource failure: [`SolveError::OutOfMemory`].
    ///
    /// A singular PSD reduced system (e.g. a Laplacian component with no constrained vertex) is
    /// not reliably reported: rounding can leave a tiny positive last pivot, giving an arbitrary
    /// null-space component. Use [`NeumannSolver`] for that case.
    pub fn solve(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
        b: MatRef<'_, f64>,
    ) -> Result<Mat<f64>, SolveError> {
        let (n, d) = (self.n, self.dim);
        if a.nrows() != n || a.ncols() != n {
            return Err(SolveError::DimensionMismatch {
                what: "matrix",
                expected: n,
                got: if a.nrows() != n { a.nrows() } else { a.ncols() },
            });
        }
        if b.nrows() != n || b.ncols() != d {
            return Err(SolveError::DimensionMismatch {
                what: if b.nrows() != n {
                    "rhs rows"
                } else {
                    "rhs columns"
                },
                expected: if b.nrows() != n { n } else { d },
                got: if b.nrows() != n { b.nrows() } else { b.ncols() },
            });
        }
        if Fingerprint::of(a.symbolic()) != self.pattern {
            return Err(SolveError::PatternMismatch);
        }
        self.solve_analysed(a, b)
    }

    /// [`DirichletSolver::solve`] without the pattern check, for a caller that built this solver
    /// and `a` from one sparsity pattern it owns and never changes (hashing the pattern costs
    /// about 1 ms per solve at 100k vertices). Dimensions, values and the right-hand side are
    /// still checked.
    pub(crate) fn solve_analysed(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
        b: MatRef<'_, f64>,
    ) -> Result<Mat<f64>, SolveError> {
        let (n, d) = (self.n, self.dim);
        if a.nrows() != n || a.ncols() != n || b.nrows() != n || b.ncols() != d {
            return Err(SolveError::DimensionMismatch {
                what: "matrix or rhs",
                expected: n,
                got: if a.nrows() != n { a.nrows() } else { b.nrows() },
            });
        }
        check_finite(a)?;
        check_rhs(b, n)?;

        let mut x = self.origin.clone();
        let m = self.dof_vertex.len();
        if m == 0 {
            return Ok(x);
        }

        let av = a.val();
        for (p, kv) in self.k_values.iter_mut().enumerate() {
            let s = self.src[p];
            let v = if s == NO_SOURCE { 0.0 } else { av[s] };
            *kv = if self.decoupled { v } else { v * self.coef[p] };
        }
        let kmat = SparseColMatRef::new(self.k_pattern.as_ref(), &self.k_values);
        let map_err = |e: SolveError, dof_vertex: &[usize]| match e {
            SolveError::NotPositiveDefinite { column } => SolveError::NotPositiveDefinite {
                column: dof_vertex.get(column).copied().unwrap_or(column),
            },
            e => e,
        };
        // The reduced right-hand side: Bᵀ(b − A c), one column per component when decoupled.
        let cols = if self.decoupled { d } else { 1 };
        let mut y = Mat::<f64>::zeros(m, cols);
        if self.decoupled {
            // b_f − A_{f,c} c: c is zero at free vertices, so only the coupling entries count.
            for (dof, &v) in self.dof_vertex.iter().enumerate() {
                for c in 0..d {
                    y[(dof, c)] = b[(v, c)];
                }
            }
            for &(dof, pos, j) in &self.coupling.scatter {
                for c in 0..d {
                    y[(dof, c)] -= av[pos] * self.origin[(j, c)];
                }
            }
            for group in self.coupling.gather.chunk_by(|a, b| a.0 == b.0) {
                let dof = group[0].0;
                for c in 0..d {
                    let acc: f64 = group
                        .iter()
                        .fold(0.0, |acc, &(_, pos, i)| acc + av[pos] * self.origin[(i, c)]);
                    y[(dof, c)] -= acc;
                }
            }
        } else {
            // r = b − A c
            let mut r = b.to_owned();
            if self.has_origin {
                sym_lower_mul_add(a, self.origin.as_ref(), r.as_mut(), -1.0);
            }
            for v in 0..n {
                for a in 0..self.k[v] as usize {
                    let t = self.basis[v][a];
                    y[(self.dof_at[self.offset[v] + a], 0)] =
                        (0..d).map(|c| t[c] * r[(v, c)]).sum();
                }
            }
        }

        let mut solved = None;
        if let (Some(reuse), Some(f)) = (self.reuse, self.factor.as_ref()) {
            let drifted = !self.last.factored && self.last.cg_iterations > reuse.max_iterations / 2;
            if !drifted {
                solved = preconditioned_cg(kmat, f, y.as_ref(), &reuse)?;
            }
        }
        match solved {
            Some((sol, iterations)) => {
                y = sol;
                self.last = SolveStats {
                    factored: false,
                    cg_iterations: iterations,
                };
            }
            None => {
                match &mut self.factor {
                    // K is built on the analysed pattern from values already checked finite.
                    Some(f) => f
                        .refactor_analysed(kmat)
                        .map_err(|e| map_err(e, &self.dof_vertex))?,
                    None => {
                        let symbolic = self.symbolic.as_ref().expect("m > 0 has a symbolic factor");
                        self.factor = Some(
                            Factor::new(symbolic, kmat)
                                .map_err(|e| map_err(e, &self.dof_vertex))?,
                        );
                    }
                }
                let factor = self.factor.as_ref().expect("just factored");
                factor.solve_in_place(y.as_mut())?;
                self.last = SolveStats {
                    factored: true,
                    cg_iterations: 0,
                };
            }
        }

        if self.decoupled {
            for (dof, &v) in self.dof_vertex.iter().enumerate() {
                for c in 0..d {
                    x[(v, c)] = y[(dof, c)];
                }
            }
        } else {
            for v in 0..n {
                for a in 0..self.k[v] as usize {
                    let t = self.basis[v][a];
                    let ya = y[(self.dof_at[self.offset[v] + a], 0)];
                    for c in 0..d {
                        x[(v, c)] += t[c] * ya;
                    }
                }
            }
        }
        Ok(x)
    }
}

/// Conjugate gradients on $K y = b$ (every column of `b`) preconditioned by `p`, the factorisation
/// of a nearby matrix on the same pattern, started from $y_0 = P^{-1} b$. Returns the solution and
/// the iteration count if every column's recomputed relative residual is at most
/// `reuse.tolerance` within `reuse.max_iterations`, otherwise `None`.
fn preconditioned_cg(
    k: SparseColMatRef<'_, usize, f64>,
    p: &Factor,
    b: MatRef<'_, f64>,
    reuse: &FactorReuse,
) -> Result<Option<(Mat<f64>, usize)>, SolveError> {
    let (m, cols) = (b.nrows(), b.ncols());
    let norm = |a: MatRef<'_, f64>, c: usize| (0..m).map(|i| a[(i, c)] * a[(i, c)]).sum::<f64>();
    let target: Vec<f64> = (0..cols)
        .map(|c| reuse.tolerance * reuse.tolerance * norm(b, c))
        .collect();
    let residual = |y: &Mat<f64>| -> Mat<f64> {
        let mut r = b.to_owned();
        sym_lower_mul_add(k, y.as_ref(), r.as_mut(), -1.0);
        r
    };
    let mut y = b.to_owned();
    p.solve_in_place(y.as_mut())?;
    let mut r = residual(&y);
    let done = |r: &Mat<f64>| (0..cols).all(|c| norm(r.as_ref(), c) <= target[c]);
    if done(&r) {
        return Ok(Some((y, 0)));
    }
    let mut z = r.clone();
    p.solve_in_place(z.as_mut())?;
    let mut dir = z.clone();
    let dot = |a: &Mat<f64>, b: &Mat<f64>, c: usize| (0..m).map(|i| a[(i, c)] * b[(i, c)]).sum();
    let mut rz: Vec<f64> = (0..cols).map(|c| dot(&r, &z, c)).collect();
    for iteration in 1..=reuse.max_iterations {
        let mut q = Mat::<f64>::zeros(m, cols);
        sym_lower_mul_add(k, dir.as_ref(), q.as_mut(), 1.0);
        for c in 0..cols {
            if norm(r.as_ref(), c) <= target[c] {
                continue;
            }
            let pq: f64 = dot(&dir, &q, c);
            if pq.is_nan() || pq <= 0.0 {
                return Ok(None);
            }
            let alpha = rz[c] / pq;
            for i in 0..m {
                y[(i, c)] += alpha * dir[(i, c)];
                r[(i, c)] -= alpha * q[(i, c)];
            }
        }
        if done(&r) {
            let true_r = residual(&y);
            if done(&true_r) {
                return Ok(Some((y, iteration)));
            }
            r = true_r;
        }
        z.copy_from(&r);
        p.solve_in_place(z.as_mut())?;
        for c in 0..cols {
            let rz_new: f64 = dot(&r, &z, c);
            let beta = if rz[c] > 0.0 { rz_new / rz[c] } else { 0.0 };
            rz[c] = rz_new;
            for i in 0..m {
                dir[(i, c)] = z[(i, c)] + beta * dir[(i, c)];
            }
        }
    }
    Ok(None)
}

/// Solver for the pure Neumann problem $A x = b$ with A symmetric PSD whose null space is the
/// constants on each connected component of its graph (the cotan Laplacian of a closed surface),
/// normalised to mass-weighted mean zero: the space $\{u \in H^1 : \int u = 0\}$ of Wardetzky §2.1.
///
/// One vertex per component is pinned, which leaves an SPD system; the pinned rows then hold
/// automatically when b is compatible ($\sum_{i \in C} b_i = 0$ on every component C).
#[derive(Debug)]
pub struct NeumannSolver {
    inner: DirichletSolver,
    component: Vec<usize>,
    n_components: usize,
    tolerance: f64,
}

fn components(pattern: SymbolicSparseColMatRef<'_, usize>) -> (Vec<usize>, usize) {
    let n = pattern.ncols();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            if i < n {
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                if ri != rj {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut comp = vec![0; n];
    let mut count = 0;
    for (v, c) in comp.iter_mut().enumerate() {
        let r = find(&mut parent, v);
        if label[r] == usize::MAX {
            label[r] = count;
            count += 1;
        }
        *c = label[r];
    }
    (comp, count)
}

impl NeumannSolver {
    /// Default relative tolerance of the compatibility check $|\sum b| \le \text{tol} \sum |b|$.
    pub const DEFAULT_TOLERANCE: f64 = 1e-10;

    /// Builds the solver for matrices with sparsity `pattern` (n×n) and `dim` components; pins the
    /// first vertex of each connected component of the pattern's graph.
    ///
    /// # Errors
    /// As [`DirichletSolver::new`].
    pub fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        dim: usize,
        options: &DirichletOptions,
    ) -> Result<Self, SolveError> {
        let n = square(pattern.nrows(), pattern.ncols())?;
        let (component, n_components) = components(pattern);
        let mut conditions = vec![Condition::Free; n];
        let mut pinned = vec![false; n_components];
        for v in 0..n {
            if !pinned[component[v]] {
                pinned[component[v]] = true;
                conditions[v] = Condition::Fixed(DVec3::ZERO);
            }
        }
        Ok(NeumannSolver {
            inner: DirichletSolver::new(pattern, &conditions, dim, options)?,
            component,
            n_components,
            tolerance: Self::DEFAULT_TOLERANCE,
        })
    }

    /// Sets the relative tolerance of the compatibility check.
    pub fn set_tolerance(&mut self, tolerance: f64) {
        self.tolerance = tolerance;
    }

    /// Number of connected components (dimension of the null space per component of x).
    pub fn n_components(&self) -> usize {
        self.n_components
    }

    /// Solves $A x = b$ (A n×n PSD, b n×d) with $\sum_i m_i x_i = 0$ on every connected component,
    /// `mass` being per-vertex weights $m_i > 0$ (e.g. lumped masses).
    ///
    /// # Errors
    /// [`SolveError::Incompatible`] if on some component $|\sum b_i| > \text{tol} \sum |b_i|$ for a
    /// column; [`SolveError::DimensionMismatch`] for a mass vector of the wrong length;
    /// [`SolveError::NonFinite`] for a non-finite or non-positive mass; otherwise as
    /// [`DirichletSolver::solve`].
    pub fn solve(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
        b: MatRef<'_, f64>,
        mass: &[f64],
    ) -> Result<Mat<f64>, SolveError> {
        let n = self.inner.n;
        if mass.len() != n {
            return Err(SolveError::DimensionMismatch {
                what: "mass",
                expected: n,
                got: mass.len(),
            });
        }
        if let Some(i) = mass.iter().position(|m| !(m.is_finite() && *m > 0.0)) {
            return Err(SolveError::NonFinite {
                what: "mass",
                row: i,
                col: 0,
            });
        }
        if b.nrows() == n && b.ncols() == self.inner.dim {
            for c in 0..b.ncols() {
                let mut sum = vec![0.0; self.n_components];
                let mut abs = vec![0.0; self.n_components];
                for i in 0..n {
                    sum[self.component[i]] += b[(i, c)];
                    abs[self.component[i]] += b[(i, c)].abs();
                }
                for (s, t) in sum.iter().zip(&abs) {
                    if s.abs() > self.tolerance * t {
                        return Err(SolveError::Incompatible {
                            residual: s.abs() / t,
                        });
                    }
                }
            }
        }
        let mut x = self.inner.solve(a, b)?;
        for c in 0..x.ncols() {
            let mut mx = vec![0.0; self.n_components];
            let mut m = vec![0.0; self.n_components];
            for i in 0..n {
                mx[self.component[i]] += mass[i] * x[(i, c)];
                m[self.component[i]] += mass[i];
            }
            for i in 0..n {
                x[(i, c)] -= mx[self.component[i]] / m[self.component[i]];
            }
        }
        Ok(x)
    }
}
