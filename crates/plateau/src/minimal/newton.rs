//! Newton's method on the discrete area functional (Polthier §3.3–3.5), the finish of the
//! Pinkall–Polthier iteration (Algorithm 55), which slows down near the minimum.
//!
//! The Hessian of $\operatorname{area} = \sum_T \tfrac12|(x_1 - x_0)\times(x_2 - x_0)|$ is
//! assembled exactly per triangle ([`area_hessian`]); its gradient is eq. (3.3). The Newton
//! system is restricted to the free degrees of freedom of Definition 47 (three per free vertex,
//! the line direction of an `OnLine` vertex, two plane directions of an `InPlane` vertex) and
//! regularised against tangential drift and indefiniteness in Levenberg–Marquardt style,
//! $(H + \mu\,L\otimes I_3)\,\delta = -\nabla\operatorname{area}$, with L the positive
//! semidefinite cotan Laplacian of the current surface (eq. (2.7)); μ grows until the sparse
//! Cholesky factorisations succeed and shrinks after full steps. A backtracking line search on
//! the area keeps the iterates monotone.
//!
//! **Normal and tangential blocks.** Each free vertex's DOFs are taken in the frame (N, T₁, T₂) of
//! its vertex normal. The system splits into a *normal block* (one scalar per free vertex, the
//! cotan Laplacian's pattern) and a *tangential block* (the rest), which near a minimal surface are
//! almost uncoupled, while the tangential block is some 10⁴ times softer (area barely changes when
//! vertices slide along the surface). Newton's phase takes *normal steps* — the normal block alone,
//! factored in single precision with its solve refined to double, as cheap as a
//! Pinkall–Polthier step, the factor kept for the next normal step while it preconditions that
//! step's matrix in a few iterations — while the gradient is mostly normal,
//! then *full steps*: conjugate gradients on the whole system preconditioned by the two blocks'
//! factorisations, each followed by chord corrections with the same factors (rounds of one
//! block-Jacobi step, taken in the frames of the surface it corrects, then normal steps; on the
//! catenoid they leave one full step to do). The tangential factor is kept from step to step
//! while it preconditions well. Near the minimum (gradient ratio ≤ `CHORD_ROUNDS_RATIO`, every
//! constrained vertex fixed, `PRINCIPAL_MIN_DOFS` free vertices or more) the tangent pairs are
//! first turned onto the eigenvectors of each
//! vertex's tangential Hessian block, in which frames the T₁ and T₂ components barely couple,
//! and the tangential block is replaced by two *principal blocks*, one per component, on the
//! normal block's pattern and analysis (`NewtonSystem::factor_principal`): each costs what the
//! normal block does, the tangential block about eight times that. They serve while the full
//! step's conjugate gradients need at most `REFACTOR_ITERATIONS` iterations (the catenoid: 2–3,
//! as with the tangential block).
//! When it does not — far from the minimum, where the tangential drift couples the blocks strongly
//! and conjugate gradients need more than `COUPLED_CG_ITERATIONS` iterations — the rest of the
//! level's full steps factor the whole system in the same frames instead (one direct solve; the
//! chord corrections' block step becomes a chord step with that factor; split across the
//! dissection's first cut on two threads as the blocks are: on the Enneper disk refined three
//! times 14.0 → 10.0 s, on the saddle disk of `benches/results/2026-12-24-coupled-split.md`
//! 7.55 → 6.54 s, same iterations). Each block's sparsity
//! pattern is fixed between connectivity changes, so its symbolic factorisation (AMD, or nested
//! dissection of the vertex graph on large blocks) is computed once per connectivity; the
//! tangential block's, the larger, runs on a second thread from the first full step that needs
//! it (expanded from the normal block's renumbered pattern when every constrained vertex is
//! fixed, `Expansion`), which also allocates and writes that block's values and the buffers of
//! its first factorisation (another thread does the same for the Hessian's 3×3 blocks during the
//! normal steps): on the benchmark machine a fresh page costs far more than the factorisation's
//! stores into it (`cholesky::FactorStorage`). A block
//! of 5k DOFs or more is split into two halves factored and solved on two threads
//! (`linalg::split`), so that the normal steps use both cores too; in the full steps each thread
//! factors and solves one half of each block (`split::factor_many`, `split::solve_many`), which
//! balances the two blocks' different sizes. The separator is the nested dissection's first
//! cut, and the halves keep its order.
//! The per-triangle Hessians are computed in parallel and added into the blocks in face order,
//! and the per-vertex passes (the conjugate gradients' products, gathers, scatters) are
//! parallel over vertices, each vertex's sum in a fixed order, so results do not depend on the
//! thread count. The measurements behind the split are in the
//! docs of the (private) `NewtonSystem`.
//!
//! **Mesh quality.** On a fixed connectivity the discrete area need not have a critical point
//! with non-degenerate triangles near the start: on the Enneper and helicoid problems of
//! `examples/problems/` a minimising sequence collapses triangles (smallest angle → 0) while the
//! gradient ratio stalls — at 4.5e-4 and 0.31 after 10⁴ Pinkall–Polthier steps, at 7.2e-4 and
//! 0.28 after 2000 Newton steps. After edge flips towards the Delaunay criterion
//! ([`delaunay_flips`](crate::geometry::delaunay_flips)) both reach 1e-11 in under 30
//! iterations (`benches/results/2026-12-14-minimal.md`). So [`solve_minimal`] flips before
//! Newton, whenever Newton crawls (three damped or regularised steps in a row) on a mesh with an
//! edge whose opposite angles exceed π by 1e-3, when Newton's line search fails, and when Newton
//! has converged onto a sliver (an angle below 5°) on such a mesh (`has_sliver`); each flip
//! keeps the vertices, so positions and conditions stay valid. No flip changes a boundary edge:
//! when the minimisation presses an interior vertex onto a boundary edge of its triangle (angle
//! there ≥ 175°), that triangle is *opened* ([`open_collapsed_triangles`]): the vertex joins
//! the boundary polygon on the edge's chord, and the solve continues on that connectivity with
//! the level's convergence test. This is checked when the level ends and when Newton crawls on
//! a Delaunay mesh.
//!
//! **Damping and line search.** Near a discrete minimal surface the tangential directions make
//! the Hessian slightly indefinite; μ is doubled (not multiplied by 10) until the factorisation
//! succeeds, so that it stays close to the smallest shift that works, and the Armijo test uses
//! the area change summed triangle by triangle from the displacement, which does not cancel
//! against the total area and stays meaningful down to changes of ~1e-13 of it.
//!
//! [`solve_minimal_schedule`] is the coarse-to-fine schedule (solve, refine 1-to-4, solve, …).

use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::Instant;

use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::MatMut;
use glam::DMat3;
use rayon::prelude::*;

use super::boundary_collapse::{collapsed_triangles, edge_condition, open_collapsed_triangles};
use super::mean_curvature::{check_positions, vertex_normals};
use super::pinkall_polthier::{
    check_degenerate, free_gradient_norm, tangent_basis, MinimalProblem, MinimalResult,
    MinimalSettings, NewtonOrdering, Phase, Run, StopReason,
};
use super::{IterationRecord, MinimalError};
use crate::fem::P1Pattern;
use crate::geometry::{self, DVec3, Positions};
use crate::linalg::cg::{operator_cg, CgEnd};
use crate::linalg::cholesky::{check_finite, Renumbered};
use crate::linalg::nested_dissection::{dissection, Dissection};
use crate::linalg::split;
use crate::linalg::{
    dof_layout, dof_offsets, dof_pattern, sym_lower_mul_add_slice, CholeskyOptions, Condition,
    FactorScalar, SolveError, SymmetricOrdering,
};
use crate::mesh::{subdivide, SurfaceMesh, VertexData, VertexId};

/// The cross-product matrix $[v]_\times$, $[v]_\times w = v \times w$.
pub(crate) fn skew(v: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, v.z, -v.y),
        DVec3::new(-v.z, 0.0, v.x),
        DVec3::new(v.y, -v.x, 0.0),
    )
}

/// The outer product $a b^\top$.
pub(crate) fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// A triangle's unit normal n, twice its area, and its edges $e_k = x_{k+2} - x_{k+1}$ (opposite
/// corner k); `None` for a degenerate or non-finite triangle.
fn triangle_frame(x: [DVec3; 3]) -> Option<(DVec3, f64, [DVec3; 3])> {
    let c = (x[1] - x[0]).cross(x[2] - x[0]);
    let two_area = c.length();
    if !(two_area > 0.0 && two_area.is_finite()) {
        return None;
    }
    let e = std::array::from_fn(|k| x[(k + 2) % 3] - x[(k + 1) % 3]);
    Some((c / two_area, two_area, e))
}

/// The 3×3 blocks $\partial^2 A/\partial x_k\partial x_j$ of the area Hessian of one triangle with
/// corners $x_0, x_1, x_2$.
///
/// With $e_k = x_{k+2} - x_{k+1}$ the edge opposite corner k, n the unit normal and A the area,
/// $\nabla_k A = \tfrac12 n\times e_k$ (Polthier eq. (3.3)); differentiating, with
/// $\partial(2An)/\partial x_j = [e_j]_\times$ and $\partial n/\partial x_j = (I - nn^\top)[e_j]_\times/(2A)$,
/// $$\frac{\partial^2 A}{\partial x_k\partial x_j} = \tfrac12 s_{kj}[n]_\times
/// \;-\; \frac{1}{4A}[e_k]_\times(I - nn^\top)[e_j]_\times,$$
/// where $s_{kj} = +1$ if $j = k+2$, $-1$ if $j = k+1$, $0$ if $j = k$ (indices mod 3).
///
/// Returned as the three diagonal blocks $\partial^2 A/\partial x_k^2$ and the three blocks
/// $\partial^2 A/\partial x_k\partial x_{k+1}$; the other three are their transposes (the
/// Hessian is symmetric, and the transpose is exact: $m(j, k) = m(k, j)^\top$ entry by entry,
/// and $s_{jk}[n]_\times = (s_{kj}[n]_\times)^\top$). Two thirds of the nine blocks is what
/// [`by_face`] moves per face.
fn triangle_hessian(x: [DVec3; 3]) -> Option<([DMat3; 3], [DMat3; 3])> {
    let (n, two_area, e) = triangle_frame(x)?;
    let u: [DVec3; 3] = std::array::from_fn(|k| e[k].cross(n));
    let nx = skew(n);
    // [e_k]×(I − nnᵀ)[e_j]× = e_j e_kᵀ − (e_k·e_j) I + (e_k × n)(e_j × n)ᵀ.
    let m = |k: usize, j: usize| {
        outer(e[j], e[k]) + outer(u[k], u[j]) - DMat3::from_diagonal(DVec3::splat(e[k].dot(e[j])))
    };
    let w = 0.5 / two_area;
    let upper: [DMat3; 3] = std::array::from_fn(|k| nx * -0.5 - m(k, (k + 1) % 3) * w);
    let diagonal: [DMat3; 3] = std::array::from_fn(|k| m(k, k) * -w);
    Some((diagonal, upper))
}

/// $a_k^\top(\partial^2 A/\partial x_k\partial x_j)\,a_j$ for the triangle's Hessian blocks of
/// [`triangle_hessian`] and one direction $a_k$ per corner, `[k][j]`, without forming the blocks:
/// with $u_k = e_k\times n$,
/// $a_k^\top M_{kj} a_j = (a_k\cdot e_j)(e_k\cdot a_j) - (e_k\cdot e_j)(a_k\cdot a_j)
/// + (a_k\cdot u_k)(u_j\cdot a_j)$ and $a_k^\top[n]_\times a_j = a_k\cdot(n\times a_j)$.
fn triangle_directional_hessian(x: [DVec3; 3], a: [DVec3; 3]) -> Option<[[f64; 3]; 3]> {
    let (n, two_area, e) = triangle_frame(x)?;
    let au: [f64; 3] = std::array::from_fn(|k| a[k].dot(e[k].cross(n)));
    let mut h = [[0.0; 3]; 3];
    for k in 0..3 {
        for j in 0..3 {
            let s = if j == (k + 2) % 3 {
                0.5
            } else if j == (k + 1) % 3 {
                -0.5
            } else {
                0.0
            };
            let m =
                a[k].dot(e[j]) * e[k].dot(a[j]) - e[k].dot(e[j]) * a[k].dot(a[j]) + au[k] * au[j];
            h[k][j] = s * a[k].dot(n.cross(a[j])) - m * (0.5 / two_area);
        }
    }
    Some(h)
}

/// The Hessian of the total area $\sum_T \operatorname{area}(T)$ with respect to the vertex
/// positions: a symmetric 3|V|×3|V| matrix stored as 3×3 blocks on the vertex adjacency pattern
/// of [`P1Pattern`] (block (i, j) for every edge ij and every diagonal).
///
/// Indefinite in general; at a fixed vertex its rows are simply not used.
#[derive(Clone, Debug)]
pub struct AreaHessian {
    pattern: Arc<P1Pattern>,
    blocks: Vec<DMat3>,
}

impl AreaHessian {
    fn zeroed(pattern: P1Pattern) -> Self {
        AreaHessian {
            blocks: vec![DMat3::ZERO; pattern.nnz()],
            pattern: Arc::new(pattern),
        }
    }

    /// Re-fills the blocks for new positions; `Err(face index)` for a face of zero area.
    fn fill(&mut self, mesh: &SurfaceMesh, pos: &Positions) -> Result<(), usize> {
        fill_blocks(&self.pattern, &mut self.blocks, mesh, pos)
    }

    /// Fills `out` (one value per slot of the pattern) with $a_i^\top H_{ij} a_j$ for one
    /// direction $a_v$ per vertex, without forming the blocks; `Err(face index)` for a face of
    /// zero area.
    fn fill_directional(
        &self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        dir: &[DVec3],
        out: &mut [f64],
    ) -> Result<(), usize> {
        fill_directional(&self.pattern, mesh, pos, dir, out)
    }

    /// The vertex adjacency pattern of the blocks.
    pub(crate) fn pattern(&self) -> &P1Pattern {
        &self.pattern
    }

    /// $a_i^\top H_{ij} a_j$ for one direction $a_v$ per vertex, one value per slot of
    /// [`AreaHessian::pattern`].
    pub(crate) fn directional(&self, dir: &[DVec3]) -> Vec<f64> {
        let p = self.pattern.symbolic();
        let mut out = vec![0.0; self.blocks.len()];
        for j in 0..p.ncols() {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                out[s] = dir[i].dot(self.blocks[s] * dir[j]);
            }
        }
        out
    }

    /// The block $\partial^2\operatorname{area}/\partial x_i\partial x_j$ (entry (α, β) is
    /// $\partial^2/\partial x_i^\alpha\partial x_j^\beta$); `None` when i and j are not adjacent
    /// (the block is zero) or out of range.
    pub fn block(&self, i: VertexId, j: VertexId) -> Option<DMat3> {
        let p = self.pattern.symbolic();
        if i.idx() >= p.nrows() || j.idx() >= p.ncols() {
            return None;
        }
        let range = p.col_range(j.idx());
        let rows = p.row_idx_of_col_raw(j.idx());
        rows.binary_search(&i.idx())
            .ok()
            .map(|k| self.blocks[range.start + k])
    }

    /// The product $H\,d$ for a displacement field d. Shape |V|.
    ///
    /// # Panics
    /// If `d` does not have one entry per vertex.
    #[track_caller]
    pub fn apply(&self, d: &VertexData<DVec3>) -> VertexData<DVec3> {
        let p = self.pattern.symbolic();
        assert_eq!(d.len(), p.ncols(), "one displacement per vertex");
        let mut out = VertexData::filled(d.len(), DVec3::ZERO);
        for j in 0..p.ncols() {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                out.as_mut_slice()[i] += self.blocks[s] * d.as_slice()[j];
            }
        }
        out
    }
}

/// [`AreaHessian::fill`] on the blocks `blocks` of `pattern`, a free function so that the
/// pattern can be read elsewhere meanwhile.
fn fill_blocks(
    pattern: &P1Pattern,
    blocks: &mut [DMat3],
    mesh: &SurfaceMesh,
    pos: &Positions,
) -> Result<(), usize> {
    blocks.fill(DMat3::ZERO);
    let diag = pattern.diagonal_slots();
    let slots = pattern.halfedge_slots();
    let triangles = mesh.triangles();
    by_face(
        triangles.len(),
        |f| triangle_hessian(triangles[f].map(|v| pos[v])),
        |f, (diagonal, upper)| {
            let t = triangles[f];
            for k in 0..3 {
                let [a, b] = slots[3 * f + k]; // halfedge k: corner k → k+1
                blocks[a as usize] += upper[k];
                blocks[b as usize] += upper[k].transpose();
                blocks[diag[t[k].idx()] as usize] += diagonal[k];
            }
        },
    )
}

/// Vertices per parallel task of the per-vertex passes of the Newton system (gathers, scatters
/// and the products of its conjugate gradients); each vertex's result depends on no chunking.
const VERTEX_CHUNK: usize = 4096;

/// Faces per batch of [`by_face`]: its buffer stays in the cache.
const FACE_BATCH: usize = 2048;

/// `scatter(f, &compute(f))` for every face f in order, the `compute`s of a batch of faces in
/// parallel (they are the expensive part) and the `scatter`s sequential (they add into shared
/// slots), so the result does not depend on the thread count; `Err(f)` for the first face whose
/// `compute` is `None`.
fn by_face<R: Send>(
    n_faces: usize,
    compute: impl Fn(usize) -> Option<R> + Sync,
    mut scatter: impl FnMut(usize, &R),
) -> Result<(), usize> {
    let mut batch: Vec<Option<R>> = Vec::with_capacity(FACE_BATCH.min(n_faces));
    for start in (0..n_faces).step_by(FACE_BATCH) {
        let end = (start + FACE_BATCH).min(n_faces);
        (start..end)
            .into_par_iter()
            .map(&compute)
            .collect_into_vec(&mut batch);
        for (f, r) in (start..end).zip(&batch) {
            scatter(f, r.as_ref().ok_or(f)?);
        }
    }
    Ok(())
}

/// Fills `out` (one value per slot of `pattern`, the P1 pattern of `mesh`) with
/// $a_i^\top(\partial^2\operatorname{area}/\partial x_i\partial x_j)\,a_j$ for one direction
/// $a_v$ per vertex, triangle by triangle ([`triangle_directional_hessian`]) without forming
/// the 3×3 blocks; `Err(face index)` for a face of zero area.
pub(crate) fn fill_directional(
    pattern: &P1Pattern,
    mesh: &SurfaceMesh,
    pos: &Positions,
    dir: &[DVec3],
    out: &mut [f64],
) -> Result<(), usize> {
    out.fill(0.0);
    let diag = pattern.diagonal_slots();
    let slots = pattern.halfedge_slots();
    let triangles = mesh.triangles();
    by_face(
        triangles.len(),
        |f| {
            let t = triangles[f];
            triangle_directional_hessian(t.map(|v| pos[v]), t.map(|v| dir[v.idx()]))
        },
        |f, h| {
            let t = triangles[f];
            for k in 0..3 {
                let k1 = (k + 1) % 3;
                let [a, b] = slots[3 * f + k];
                out[a as usize] += h[k][k1];
                out[b as usize] += h[k1][k];
                out[diag[t[k].idx()] as usize] += h[k][k];
            }
        },
    )
}

/// The exact Hessian of the discrete area at `pos` (see [`AreaHessian`]).
///
/// # Errors
/// [`MinimalError::DimensionMismatch`] / [`MinimalError::NonFinite`] for bad positions,
/// [`MinimalError::Fem`] for a face of zero area (its normal, hence the Hessian, is undefined).
pub fn area_hessian(mesh: &SurfaceMesh, pos: &Positions) -> Result<AreaHessian, MinimalError> {
    check_positions(mesh, pos)?;
    let mut h = AreaHessian::zeroed(P1Pattern::new(mesh));
    h.fill(mesh, pos)
        .map_err(|f| degenerate_face(mesh, pos, f))?;
    Ok(h)
}

/// The error for face `f` of zero area, where the area Hessian is undefined.
pub(crate) fn degenerate_face(mesh: &SurfaceMesh, pos: &Positions, f: usize) -> MinimalError {
    let face = crate::mesh::FaceId(f as u32);
    crate::fem::FemError::DegenerateFace {
        face,
        area: geometry::face_areas(mesh, pos)[face],
    }
    .into()
}

/// The exact Hessian of the oriented cone volume about `reference`,
/// $\operatorname{vol}_c = \tfrac16\sum_T\langle x_0 - c, (x_1 - c)\times(x_2 - c)\rangle$ (Polthier
/// §3.2), in the block layout of [`AreaHessian`]: from $\nabla_k\operatorname{vol} =
/// \tfrac16(x_{k+1} - c)\times(x_{k+2} - c)$ (eq. (3.5)),
/// $\partial^2\operatorname{vol}/\partial x_k\partial x_{k+1} = -\tfrac16[x_{k+2} - c]_\times$, and the
/// diagonal blocks vanish (the volume is linear in each corner).
pub(crate) fn volume_hessian(mesh: &SurfaceMesh, pos: &Positions, reference: DVec3) -> AreaHessian {
    let mut h = AreaHessian::zeroed(P1Pattern::new(mesh));
    let slots = h.pattern.halfedge_slots();
    for (f, t) in mesh.triangles().iter().enumerate() {
        for k in 0..3 {
            let block = skew(pos[t[(k + 2) % 3]] - reference) * (-1.0 / 6.0);
            let [a, b] = slots[3 * f + k]; // halfedge k: corner k → k+1, slots (k, k+1), (k+1, k)
            h.blocks[a as usize] += block;
            h.blocks[b as usize] += block.transpose();
        }
    }
    h
}

/// One diagonal block of the Newton matrix $B^\top(H + \mu L\otimes I)B$ in per-vertex frames:
/// its DOFs are the frame vectors `first[v] .. first[v] + k[v]` of every vertex v, numbered vertex
/// by vertex, with the block's fixed lower-triangle pattern, symbolic factorisation and factor.
struct Block<T: FactorScalar> {
    first: Vec<usize>,
    k: Vec<usize>,
    offset: Vec<usize>,
    n_dofs: usize,
    /// The values of the renumbered matrix (`Renumbered::pattern`).
    values: Vec<f64>,
    symbolic: Analysis<T>,
    factor: Option<split::Factor<T>>,
}

/// A block's renumbering and symbolic factorisation, possibly still running on another thread.
struct Analysis<T: FactorScalar> {
    /// The result once known; `Ok(None)` for a block without DOFs.
    /// Shared: the principal tangential blocks ([`Block::sibling`]) and the rest block's
    /// [`Expansion`] use the normal block's.
    done: Result<Option<Arc<Renumbered<split::Analysis>>>, SolveError>,
    running: Option<std::thread::JoinHandle<Result<Prepared<T>, SolveError>>>,
    /// What the thread prepared besides the analysis, until the first factorisation takes it.
    storage: Option<split::Storage<T>>,
    values: Option<Vec<f64>>,
    /// The same buffers being prepared on a thread of their own after an analysis done here
    /// ([`Block::prepare_in_background`]).
    ahead: Option<std::thread::JoinHandle<Buffers<T>>>,
}

/// The buffers of a block's values and of its first factorisation, allocated and written on
/// another thread so that the factorisation does not pay for fresh pages ([`split::Storage`]).
/// On the 200k-vertex catenoid these are 26 MB of values and 2 × 100 MB of single-precision
/// factor for the tangential block.
struct Buffers<T: FactorScalar> {
    storage: Option<split::Storage<T>>,
    values: Option<Vec<f64>>,
}

impl<T: FactorScalar> Buffers<T> {
    /// The buffers of a factorisation on `symbolic` of `n_values` values; where one cannot be
    /// allocated, the factorisation allocates its own.
    fn new(symbolic: &split::Analysis, n_values: usize) -> Self {
        Buffers {
            storage: split::Storage::new(symbolic).ok(),
            values: crate::linalg::cholesky::zeroed(n_values).ok(),
        }
    }
}

/// The result of a block's analysis on its own thread: the analysis and its [`Buffers`].
struct Prepared<T: FactorScalar> {
    analysis: Renumbered<split::Analysis>,
    buffers: Buffers<T>,
}

impl<T: FactorScalar> Prepared<T> {
    /// The analysis of `pattern` (as [`analyse`]) with buffers for `n_values` values.
    fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        options: &CholeskyOptions,
        cut: Option<split::Cut>,
        split_min: Option<usize>,
        n_values: usize,
    ) -> Result<Self, SolveError> {
        let analysis = split::analyse(pattern, options, cut, split_min)?;
        Ok(Self::with_analysis(analysis, n_values))
    }

    /// `analysis` with buffers for `n_values` values.
    fn with_analysis(analysis: Renumbered<split::Analysis>, n_values: usize) -> Self {
        let buffers = Buffers::new(&analysis.symbolic, n_values);
        Prepared { analysis, buffers }
    }
}

/// A block whose DOFs are `m` per vertex where another, already analysed, block has one (the
/// tangential block of a surface whose constrained vertices are all fixed: two frame vectors at
/// each free vertex, where the normal block has the normal): its pattern is the other's with
/// every DOF doubled, and its dissection order the other's carried over to its DOFs, so its
/// renumbered pattern is the other's renumbered pattern expanded ([`split::expanded_split`])
/// and needs neither building nor renumbering (on the 10k catenoid, measured with mimalloc as the
/// allocator, the pattern took 2–3 ms and its renumbering 3.3–4.1 ms of the tangential
/// analysis's 18–23 ms). The analysis is the same as the renumbering's, entry for entry.
struct Expansion {
    /// The other block's DOFs per vertex (0 or 1).
    k: Vec<usize>,
    /// Its renumbering and analysis.
    base: Arc<Renumbered<split::Analysis>>,
    m: usize,
}

impl Expansion {
    /// The expanded analysis of the block on the vertex adjacency `vertices`, with `dest` in the
    /// order of the block's [`dof_pattern`]; `None` where the expanded split is not usable (the
    /// caller then analyses the block itself).
    fn analyse(
        self,
        vertices: SymbolicSparseColMatRef<'_, usize>,
    ) -> Result<Option<Renumbered<split::Analysis>>, SolveError> {
        let Some((pattern, symbolic)) = split::expanded_split(&self.base, self.m)? else {
            return Ok(None);
        };
        let m = self.m;
        let base = &self.base;
        let (offset, _) = dof_offsets(&self.k);
        let (base_ptr, ptr) = (base.pattern.col_ptr(), pattern.col_ptr());
        // Entry (i, a; j, b) of the block: vertex DOFs I = new(i), J = new(j) of the base's
        // renumbering; stored at row m·max + (a or b), column m·min + (b or a). In column
        // m·C + b of the expansion come the diagonal block's m − b rows, then m rows for each
        // of base column C's rows below the diagonal, in their order: the one at base position p
        // is the (p − base_ptr[C] − 1)-th.
        let mut dest = Vec::with_capacity(base.dest.len() * m * m);
        let mut out = 0;
        for j in 0..self.k.len() {
            if self.k[j] == 0 {
                continue;
            }
            let nj = base.new_of[offset[j]];
            let start = out;
            for b in 0..m {
                out = start;
                for &i in vertices.row_idx_of_col_raw(j) {
                    if i < j || self.k[i] == 0 {
                        continue;
                    }
                    let p = base.dest[out];
                    out += 1;
                    let ni = base.new_of[offset[i]];
                    let first = if i == j { b } else { 0 };
                    for a in first..m {
                        dest.push(if ni == nj {
                            ptr[m * nj + b] + a - b
                        } else {
                            let (c, row, col) = if ni > nj { (nj, a, b) } else { (ni, b, a) };
                            ptr[m * c + col] + (m - col) + m * (p - base_ptr[c] - 1) + row
                        });
                    }
                }
            }
        }
        let new_of = base
            .new_of
            .iter()
            .flat_map(|&r| (0..m).map(move |a| m * r + a))
            .collect();
        Ok(Some(Renumbered {
            symbolic,
            pattern,
            dest,
            new_of,
        }))
    }
}

impl<T: FactorScalar> Analysis<T> {
    fn ready(symbolic: Option<Arc<Renumbered<split::Analysis>>>) -> Self {
        Analysis {
            done: Ok(symbolic),
            running: None,
            storage: None,
            values: None,
            ahead: None,
        }
    }

    /// The analysis if it has been waited for ([`Analysis::get`]).
    fn known(&self) -> Option<&Arc<Renumbered<split::Analysis>>> {
        match (&self.running, &self.done) {
            (None, Ok(Some(r))) => Some(r),
            _ => None,
        }
    }

    /// The analysis, waiting for it if it is still running (a panic there is resumed here).
    fn get(&mut self) -> Result<Option<&Arc<Renumbered<split::Analysis>>>, SolveError> {
        if let Some(handle) = self.running.take() {
            let r = handle
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            self.done = r.map(|p| {
                (self.storage, self.values) = (p.buffers.storage, p.buffers.values);
                Some(Arc::new(p.analysis))
            });
        }
        if let Some(handle) = self.ahead.take() {
            // Without them the factorisation allocates its own.
            if let Ok(b) = handle.join() {
                (self.storage, self.values) = (b.storage, b.values);
            }
        }
        self.done.as_ref().map(Option::as_ref).map_err(Clone::clone)
    }
}

impl<T: FactorScalar> Block<T> {
    /// The block's pattern and symbolic factorisation on the vertex adjacency `vertices`,
    /// ordered by the nested dissection `dissected` of the vertices (each vertex's DOFs kept
    /// together since its block is dense) when given, else by AMD. With `split_min`, the block
    /// is split into two halves factored and solved on two threads (see `linalg::split`): at the
    /// dissection's first cut, the halves in its order, from [`CUT_SPLIT_MIN_DOFS`] DOFs;
    /// without a dissection, or if its cut is not usable, across a level structure with each
    /// half ordered by AMD, from `split_min` DOFs. `None` never splits.
    fn new(
        vertices: SymbolicSparseColMatRef<'_, usize>,
        first: Vec<usize>,
        k: Vec<usize>,
        dissected: Option<&Dissection>,
        split_min: Option<usize>,
    ) -> Result<Self, MinimalError> {
        let (_, pattern) = dof_pattern(vertices, &k);
        Self::with_pattern(vertices, first, k, pattern.as_ref(), dissected, split_min)
    }

    /// [`Block::new`] with the block's [`dof_pattern`] given.
    fn with_pattern(
        vertices: SymbolicSparseColMatRef<'_, usize>,
        first: Vec<usize>,
        k: Vec<usize>,
        pattern: SymbolicSparseColMatRef<'_, usize>,
        dissected: Option<&Dissection>,
        split_min: Option<usize>,
    ) -> Result<Self, MinimalError> {
        let mut block = Self::layout(vertices, first, k);
        if let Some((options, cut)) = block.plan(dissected, split_min) {
            let analysis = split::analyse(pattern, &options, cut, split_min)?;
            block.symbolic = Analysis::ready(Some(Arc::new(analysis)));
        }
        Ok(block)
    }

    /// The [`Expansion`] of this block to a block of `k` DOFs per vertex, if its DOFs are 0 or
    /// 1 per vertex, `k` is `m` times them, and its analysis is done and split at the first cut
    /// of `dissected` in its order (as the other block's own analysis would be split, if at all:
    /// not across a level structure, whose halves AMD orders block by block).
    fn expansion(
        &self,
        k: &[usize],
        m: usize,
        dissected: Option<&Dissection>,
    ) -> Option<Expansion> {
        let base = self.symbolic.known()?;
        let matches = self.k.len() == k.len()
            && self
                .k
                .iter()
                .zip(k)
                .all(|(&one, &kv)| one <= 1 && kv == m * one);
        if !matches || base.symbolic.separator().is_none() {
            return None;
        }
        let (fwd, _) = dissected?.unknowns(&self.offset, &self.k);
        let at_cut = fwd
            .iter()
            .enumerate()
            .all(|(i, &old)| base.new_of[old] == i);
        at_cut.then(|| Expansion {
            k: self.k.clone(),
            base: Arc::clone(base),
            m,
        })
    }

    /// A block with this one's DOFs per vertex, numbering and analysis (shared), on frame vector
    /// `first` of every vertex: the principal tangential blocks ([`NewtonSystem::factor_principal`]);
    /// `None` while this block's analysis is not done here. At 10k vertices the two siblings
    /// took 1.0–1.3 ms with the analysis cloned, 0.2–0.3 ms with it shared.
    fn sibling(&self, first: usize) -> Option<Self> {
        let analysis = Arc::clone(self.symbolic.known()?);
        Some(Block {
            first: vec![first; self.k.len()],
            k: self.k.clone(),
            offset: self.offset.clone(),
            n_dofs: self.n_dofs,
            values: vec![0.0; self.values.len()],
            symbolic: Analysis::ready(Some(analysis)),
            factor: None,
        })
    }

    /// Prepares the buffers of the block's values and of its first factorisation on a thread of
    /// its own (as [`Block::new_in_background`] does with its analysis), for a block analysed
    /// here whose first factorisation waits for other work meanwhile (the normal block: the
    /// first normal step's linearisation). A no-op for a block without DOFs, or if no thread
    /// can be started.
    fn prepare_in_background(&mut self) {
        let Some(analysis) = self.symbolic.known() else {
            return;
        };
        let symbolic = analysis.symbolic.clone();
        let n_values = self.values.len();
        self.symbolic.ahead = std::thread::Builder::new()
            .spawn(move || Buffers::new(&symbolic, n_values))
            .ok();
    }

    /// [`Block::new`] with the symbolic factorisation running on its own thread until the first
    /// factorisation needs it, so that it overlaps with work on the other blocks (or done at
    /// that point if no thread can be started).
    ///
    /// With `expand`, the analysis is first tried as that block's expanded ([`Expansion`]).
    fn new_in_background(
        vertices: &Arc<P1Pattern>,
        first: Vec<usize>,
        k: Vec<usize>,
        dissected: Option<&Dissection>,
        split_min: Option<usize>,
        expand: Option<Expansion>,
    ) -> Self {
        let mut block = Self::layout(vertices.symbolic(), first, k);
        if let Some((options, cut)) = block.plan(dissected, split_min) {
            let (adjacency, on_thread, cut_on_thread, k) = (
                Arc::clone(vertices),
                options.clone(),
                cut.clone(),
                block.k.clone(),
            );
            let n_values = block.values.len();
            // The block's pattern is built there too. The split analysis runs its halves under
            // `rayon::join`. On this thread it gets a one-thread pool of its own: in the global
            // pool it would wait for a worker, and the workers may be the ones waiting for this
            // thread (`Analysis::get` inside the `rayon::join` of `NewtonSystem::factor`), a
            // deadlock with `RAYON_NUM_THREADS=1` or with concurrent solves. Without a pool it
            // analyses the block whole, which needs no other thread.
            let run = move || {
                let own = |cut, split_min| {
                    let (_, pattern) = dof_pattern(adjacency.symbolic(), &k);
                    Prepared::new(pattern.as_ref(), &on_thread, cut, split_min, n_values)
                };
                let analyse = || match expand
                    .map(|e| e.analyse(adjacency.symbolic()))
                    .transpose()?
                    .flatten()
                {
                    Some(analysis) => Ok(Prepared::with_analysis(analysis, n_values)),
                    None => own(cut_on_thread, split_min),
                };
                match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
                    Ok(pool) => pool.install(analyse),
                    Err(_) => own(None, None),
                }
            };
            block.symbolic = match std::thread::Builder::new().spawn(run) {
                Ok(handle) => Analysis {
                    done: Ok(None),
                    running: Some(handle),
                    storage: None,
                    values: None,
                    ahead: None,
                },
                Err(_) => {
                    let (_, pattern) = dof_pattern(vertices.symbolic(), &block.k);
                    Analysis {
                        done: split::analyse(pattern.as_ref(), &options, cut, split_min)
                            .map(|a| Some(Arc::new(a))),
                        running: None,
                        storage: None,
                        values: None,
                        ahead: None,
                    }
                }
            };
        }
        block
    }

    /// The analysis options for the ordering of `dissected` (AMD if `None`; see [`Block::new`])
    /// and, if the block is to be split at all (`split_min`) and has at least
    /// [`CUT_SPLIT_MIN_DOFS`] DOFs, the split at the dissection's first cut: one DOF order for
    /// both. `None` for a block without DOFs.
    fn plan(
        &self,
        dissected: Option<&Dissection>,
        split_min: Option<usize>,
    ) -> Option<(CholeskyOptions, Option<split::Cut>)> {
        if self.n_dofs == 0 {
            return None;
        }
        let (ordering, cut) = match dissected {
            Some(d) => {
                let (fwd, sizes) = d.unknowns(&self.offset, &self.k);
                let split = split_min.is_some() && self.n_dofs >= CUT_SPLIT_MIN_DOFS;
                let cut = split.then(|| split::Cut {
                    fwd: fwd.clone(),
                    sizes,
                });
                (SymmetricOrdering::Custom(fwd), cut)
            }
            None => (SymmetricOrdering::Amd, None),
        };
        let options = CholeskyOptions {
            ordering,
            ..CholeskyOptions::default()
        };
        Some((options, cut))
    }

    /// The separator's size if the block is split (and its analysis is done).
    #[cfg(test)]
    fn separator(&self) -> Option<usize> {
        self.symbolic.known().and_then(|r| r.symbolic.separator())
    }

    /// The block's numbering and pattern, not yet analysed.
    fn layout(
        vertices: SymbolicSparseColMatRef<'_, usize>,
        first: Vec<usize>,
        k: Vec<usize>,
    ) -> Self {
        let (offset, n_dofs, nnz) = dof_layout(vertices, &k);
        Block {
            first,
            k,
            offset,
            n_dofs,
            values: vec![0.0; nnz],
            symbolic: Analysis::ready(None),
            factor: None,
        }
    }

    /// Assembles the block of $B^\top(H + \mu L\otimes I)B$ and factors it; `Ok(false)` if it is
    /// not positive definite.
    fn factor(
        &mut self,
        vertices: SymbolicSparseColMatRef<'_, usize>,
        op: Operator<'_>,
        basis: &[[DVec3; 3]],
    ) -> Result<bool, MinimalError> {
        self.assemble(vertices, op, basis)?;
        self.factor_assembled()
    }

    /// Assembles the block from `column(slot, j, b)(i, a)`, the matrix entry between frame
    /// vector a of vertex i and frame vector b of vertex j (slot: the pattern position of (i, j);
    /// `column` is called once per slot and frame vector b, its result for every a), and factors
    /// it; `Ok(false)` if it is not positive definite.
    fn factor_with<E: Fn(usize, usize) -> f64>(
        &mut self,
        vertices: SymbolicSparseColMatRef<'_, usize>,
        column: impl Fn(usize, usize, usize) -> E,
    ) -> Result<bool, MinimalError> {
        self.assemble_with(vertices, column)?;
        self.factor_assembled()
    }

    /// Factors the values just assembled (a block without DOFs counts as factored).
    fn factor_assembled(&mut self) -> Result<bool, MinimalError> {
        self.job().map_or(Ok(true), |job| factor_outcome(job.run()))
    }

    /// [`Block::factor`]'s assembly without the factorisation (nothing for a block without DOFs).
    fn assemble(
        &mut self,
        vertices: SymbolicSparseColMatRef<'_, usize>,
        op: Operator<'_>,
        basis: &[[DVec3; 3]],
    ) -> Result<(), MinimalError> {
        // Entry (i, a; j, b): frame vector a of i against block (i, j) applied to vector b of j,
        // the block and its product computed once per slot and column.
        self.assemble_with(vertices, |s, j, b| {
            let column = op.block(s) * basis[j][b];
            move |i: usize, a: usize| basis[i][a].dot(column)
        })
    }

    /// Fills the block's values as [`Block::factor_with`] describes and checks them finite
    /// (nothing for a block without DOFs).
    fn assemble_with<E: Fn(usize, usize) -> f64>(
        &mut self,
        vertices: SymbolicSparseColMatRef<'_, usize>,
        column: impl Fn(usize, usize, usize) -> E,
    ) -> Result<(), MinimalError> {
        if self.symbolic.get()?.is_none() {
            return Ok(());
        }
        if let Some(values) = self.symbolic.values.take() {
            self.values = values;
        }
        let analysis = self.symbolic.known().expect("analysed above");
        let mut out = 0;
        for j in 0..self.k.len() {
            for b in 0..self.k[j] {
                for (s, &i) in vertices.col_range(j).zip(vertices.row_idx_of_col_raw(j)) {
                    if i < j || self.k[i] == 0 {
                        continue;
                    }
                    let first = if i == j { b } else { 0 };
                    let entry = column(s, j, self.first[j] + b);
                    for a in first..self.k[i] {
                        self.values[analysis.dest[out]] = entry(i, self.first[i] + a);
                        out += 1;
                    }
                }
            }
        }
        debug_assert_eq!(out, self.values.len());
        // The matrix is built on the analysed pattern: only its values need checking.
        check_finite(SparseColMatRef::new(
            analysis.pattern.as_ref(),
            &self.values,
        ))?;
        Ok(())
    }

    /// The factorisation of the assembled values (after [`Block::assemble_with`]); `None` for a
    /// block without DOFs.
    fn job(&mut self) -> Option<split::FactorJob<'_, T>> {
        let storage = self.symbolic.storage.take();
        let analysis = self.symbolic.known()?;
        Some(split::FactorJob {
            factor: &mut self.factor,
            analysis: &analysis.symbolic,
            matrix: SparseColMatRef::new(analysis.pattern.as_ref(), &self.values),
            storage,
        })
    }

    /// The last factorisation with the block's renumbering, if the block has DOFs and has been
    /// factored.
    fn factored(&self) -> Option<(&split::Factor<T>, &Renumbered<split::Analysis>)> {
        Some((self.factor.as_ref()?, self.symbolic.known()?))
    }

    /// The step δ = −F K⁻¹ Fᵀ g with this block's frame vectors F and last factorisation, zero
    /// on the DOFs of other blocks.
    fn step(
        &self,
        basis: &[[DVec3; 3]],
        g: &VertexData<DVec3>,
    ) -> Result<VertexData<DVec3>, MinimalError> {
        let delta = self.step_with(basis, g, |x| self.solve_in_place(x).map(|()| true))?;
        Ok(delta.expect("a plain solve always gives a step"))
    }

    /// [`Block::step`] with K⁻¹ applied to the relative residual `tolerance`
    /// ([`Block::solve_refined`]), with the number of refinement iterations; `None` where that
    /// refinement fails.
    fn refined_step(
        &self,
        basis: &[[DVec3; 3]],
        g: &VertexData<DVec3>,
        tolerance: f64,
    ) -> Result<Option<(VertexData<DVec3>, usize)>, MinimalError> {
        let mut iterations = 0;
        let delta = self.step_with(basis, g, |x| {
            self.solve_refined(x, tolerance).map(|r| {
                iterations = r.unwrap_or(0);
                r.is_some()
            })
        })?;
        Ok(delta.map(|d| (d, iterations)))
    }

    /// δ = −F `solve`(Fᵀ g), zero on the DOFs of other blocks; `None` if `solve` returns false.
    fn step_with(
        &self,
        basis: &[[DVec3; 3]],
        g: &VertexData<DVec3>,
        solve: impl FnOnce(&mut [f64]) -> Result<bool, SolveError>,
    ) -> Result<Option<VertexData<DVec3>>, MinimalError> {
        let mut x = vec![0.0; self.n_dofs];
        self.gather(basis, g.as_slice(), &mut x);
        x.iter_mut().for_each(|a| *a = -*a);
        if !solve(&mut x)? {
            return Ok(None);
        }
        let mut delta = VertexData::filled(g.len(), DVec3::ZERO);
        self.scatter_add(basis, &x, delta.as_mut_slice());
        Ok(Some(delta))
    }

    /// The 2-norm of what [`Block::gather`] would write, summed in DOF order (without the
    /// vector).
    fn norm_along(&self, basis: &[[DVec3; 3]], field: &[DVec3]) -> f64 {
        let mut sum = 0.0;
        for (v, &k) in self.k.iter().enumerate() {
            for a in 0..k {
                let c = basis[v][self.first[v] + a].dot(field[v]);
                sum += c * c;
            }
        }
        sum.sqrt()
    }

    /// `out[dof(v, a)] = ⟨frame vector a of v, field[v]⟩`, in parallel over chunks of
    /// [`VERTEX_CHUNK`] vertices.
    fn gather(&self, basis: &[[DVec3; 3]], field: &[DVec3], out: &mut [f64]) {
        // The DOFs of a chunk of vertices are contiguous: split `out` at the chunks' first DOFs.
        let mut parts = Vec::with_capacity(self.k.len().div_ceil(VERTEX_CHUNK));
        let mut rest = out;
        for start in (0..self.k.len()).step_by(VERTEX_CHUNK) {
            let end = (start + VERTEX_CHUNK).min(self.k.len());
            let len = (start..end).map(|v| self.k[v]).sum();
            let (part, tail) = rest.split_at_mut(len);
            parts.push((start..end, part));
            rest = tail;
        }
        parts.into_par_iter().for_each(|(vertices, part)| {
            let base = self.offset[vertices.start];
            for v in vertices {
                for a in 0..self.k[v] {
                    part[self.offset[v] - base + a] = basis[v][self.first[v] + a].dot(field[v]);
                }
            }
        });
    }

    /// `field[v] += Σ_a x[dof(v, a)] · frame vector a of v`, in parallel over chunks of
    /// [`VERTEX_CHUNK`] vertices.
    fn scatter_add(&self, basis: &[[DVec3; 3]], x: &[f64], field: &mut [DVec3]) {
        field
            .par_chunks_mut(VERTEX_CHUNK)
            .enumerate()
            .for_each(|(c, part)| {
                for (i, f) in part.iter_mut().enumerate() {
                    let v = c * VERTEX_CHUNK + i;
                    for a in 0..self.k[v] {
                        *f += x[self.offset[v] + a] * basis[v][self.first[v] + a];
                    }
                }
            });
    }

    /// `x ← K⁻¹ x` to the relative residual `tolerance`, in double precision whatever the
    /// factor's scalar: conjugate gradients on the block's assembled values preconditioned by
    /// its last factorisation (a single solve and one product when the factor is accurate
    /// enough). Returns the number of iterations, `None` (x unchanged) if they meet a direction
    /// of non-positive curvature or do not converge in [`MAX_REFINEMENTS`] iterations (the
    /// factor is then too inaccurate to trust, as where a collapsing triangle makes the block
    /// indefinite in double precision but not in single), and `Some(0)` for a block without
    /// DOFs.
    fn solve_refined(&self, x: &mut [f64], tolerance: f64) -> Result<Option<usize>, SolveError> {
        let (Some(f), Some(analysis)) = (&self.factor, self.symbolic.known()) else {
            return Ok(Some(0));
        };
        let a = SparseColMatRef::new(analysis.pattern.as_ref(), &self.values);
        let b = analysis.rows_to_new(x);
        let mut y = vec![0.0; self.n_dofs];
        let apply = |p: &[f64], q: &mut [f64]| {
            q.fill(0.0);
            sym_lower_mul_add_slice(a, p, q, 1.0);
        };
        let precondition = |r: &[f64], z: &mut [f64]| {
            z.copy_from_slice(r);
            f.solve_in_place(MatMut::from_column_major_slice_mut(z, self.n_dofs, 1))
        };
        let out = operator_cg(apply, precondition, &b, &mut y, tolerance, MAX_REFINEMENTS)?;
        if out.end != CgEnd::Converged {
            return Ok(None);
        }
        x.copy_from_slice(&analysis.rows_from_new(&y));
        Ok(Some(out.iterations))
    }

    /// `x ← K⁻¹ x` with the last factorisation.
    fn solve_in_place(&self, x: &mut [f64]) -> Result<(), SolveError> {
        let Some((f, analysis)) = self.factored() else {
            return Ok(());
        };
        let mut y = analysis.rows_to_new(x);
        f.solve_in_place(MatMut::from_column_major_slice_mut(&mut y, self.n_dofs, 1))?;
        x.copy_from_slice(&analysis.rows_from_new(&y));
        Ok(())
    }
}

/// `Ok(true)` for a factorisation that succeeded, `Ok(false)` for one that met a non-positive
/// pivot.
fn factor_outcome(r: Result<(), SolveError>) -> Result<bool, MinimalError> {
    match r {
        Ok(()) => Ok(true),
        Err(SolveError::NotPositiveDefinite { .. }) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// `x ← K⁻¹ x` for each block K and its right-hand side x, with the blocks' last
/// factorisations, on two threads with each thread taking one half of each when all are split
/// (`split::solve_many`).
fn solve_blocks<T: FactorScalar>(systems: Vec<(&Block<T>, &mut [f64])>) -> Result<(), SolveError> {
    let factored: Option<Vec<_>> = systems.iter().map(|(b, _)| b.factored()).collect();
    let Some(factored) = factored else {
        return systems
            .into_iter()
            .try_for_each(|(b, x)| b.solve_in_place(x));
    };
    let mut ys: Vec<Vec<f64>> = factored
        .iter()
        .zip(&systems)
        .map(|((_, r), (_, x))| r.rows_to_new(x))
        .collect();
    split::solve_many(
        factored
            .iter()
            .zip(&mut ys)
            .zip(&systems)
            .map(|(((f, _), y), (b, _))| (*f, MatMut::from_column_major_slice_mut(y, b.n_dofs, 1)))
            .collect(),
    )?;
    for (((_, r), y), (_, x)) in factored.iter().zip(&ys).zip(systems) {
        x.copy_from_slice(&r.rows_from_new(y));
    }
    Ok(())
}

/// `x` cut into consecutive parts of the blocks' sizes.
fn parts<'a>(blocks: &[&Block<f32>], mut x: &'a mut [f64]) -> Vec<&'a mut [f64]> {
    let mut out = Vec::with_capacity(blocks.len());
    for b in blocks {
        let (part, rest) = x.split_at_mut(b.n_dofs);
        out.push(part);
        x = rest;
    }
    out
}

/// [`Block::gather`] of each block into its consecutive part of `out` ([`parts`]).
fn gather_blocks(blocks: &[&Block<f32>], basis: &[[DVec3; 3]], field: &[DVec3], out: &mut [f64]) {
    for (b, part) in blocks.iter().zip(parts(blocks, out)) {
        b.gather(basis, field, part);
    }
}

/// [`Block::scatter_add`] of each block's consecutive part of `x` into `field`.
fn scatter_blocks(blocks: &[&Block<f32>], basis: &[[DVec3; 3]], x: &[f64], field: &mut [DVec3]) {
    let mut at = 0;
    for b in blocks {
        b.scatter_add(basis, &x[at..at + b.n_dofs], field);
        at += b.n_dofs;
    }
}

/// $H + \mu\,L\otimes I_3$ on the vertex adjacency pattern: the area Hessian's blocks and the
/// cotan stiffness values, slot by slot.
#[derive(Clone, Copy)]
struct Operator<'a> {
    hessian: &'a [DMat3],
    stiffness: &'a [f64],
    mu: f64,
}

impl Operator<'_> {
    fn block(&self, slot: usize) -> DMat3 {
        self.hessian[slot] + DMat3::from_diagonal(DVec3::splat(self.mu * self.stiffness[slot]))
    }
}

/// Sets the frame of every free vertex to (N, T₁, T₂) from its vertex normal N (the x axis
/// where the normal vanishes); constrained vertices keep theirs.
fn frame_free_vertices(basis: &mut [[DVec3; 3]], free: &[bool], normals: &VertexData<DVec3>) {
    for (v, n) in normals.as_slice().iter().enumerate() {
        if free[v] {
            let n = if *n == DVec3::ZERO { DVec3::X } else { *n };
            let t = n.any_orthonormal_vector();
            basis[v] = [n, t, n.cross(t)];
        }
    }
}

/// Sets the frame of every free vertex to (N, T₁, T₂) from its vertex normal N (the x axis where
/// the normal vanishes) with T₁ its old T₁ projected onto the new tangent plane, so that frames
/// turned onto principal directions ([`NewtonSystem::align_frames`]) stay on them as the surface
/// moves a little ([`frame_free_vertices`] where the projection vanishes).
fn carry_frames(basis: &mut [[DVec3; 3]], free: &[bool], normals: &VertexData<DVec3>) {
    for (v, n) in normals.as_slice().iter().enumerate() {
        if free[v] {
            let n = if *n == DVec3::ZERO { DVec3::X } else { *n };
            let t = basis[v][1] - n * n.dot(basis[v][1]);
            let t = t
                .try_normalize()
                .unwrap_or_else(|| n.any_orthonormal_vector());
            basis[v] = [n, t, n.cross(t)];
        }
    }
}

/// The Newton system $B^\top(H + \mu L\otimes I)B$ on the free DOFs (Definition 47), in a frame
/// that separates normal from tangential motion.
///
/// A free vertex's frame is $(N, T_1, T_2)$ with N its vertex normal; a constrained vertex keeps
/// the directions its condition allows. The *normal block* couples the N components of the free
/// vertices (one scalar per vertex, the pattern of the cotan Laplacian), the *rest block* all
/// other DOFs (two or fewer per vertex). Near a discrete minimal surface the two decouple almost
/// completely — measured on the converged 10k-vertex catenoid, the tangential Schur complement
/// $K_{tt} - K_{tn}K_{nn}^{-1}K_{nt}$ and $K_{tt}$ have the same extreme eigenvalues to five
/// digits, and conjugate gradients on the whole system preconditioned by the two blocks'
/// factorisations reach a relative residual of 1e-10 in 5 iterations — while one factorisation of
/// the whole 3|V|-DOF system costs about three times as much as the two blocks together (its dense
/// 3×3 vertex blocks against 1×1 and 2×2). The tangential block is ill-conditioned (its smallest
/// eigenvalue was 7e-7 of the normal block's largest there), which is why it is solved by a
/// factorisation and not iteratively.
struct NewtonSystem {
    hessian: AreaHessian,
    stiffness: Vec<f64>,
    basis: Vec<[DVec3; 3]>,
    free: Vec<bool>,
    /// Single precision too: the normal steps refine its solves to their tolerance in double
    /// precision ([`Block::solve_refined`], one or two iterations), and the full steps use it
    /// only to precondition and for chord steps. On the 200k catenoid a normal step's
    /// factorisation and solve took 108–123 ms against 188–192 ms in double precision, with the
    /// same gradient ratios after each step.
    normal: Block<f32>,
    /// Single precision: it only preconditions (cond ≈ 3e3 on the 10k catenoid, so its solves
    /// are accurate to ~1e-4), and half the memory traffic makes its factorisation and solves
    /// about twice as fast.
    rest: Block<f32>,
    /// The rest block's analysis while not yet started ([`NewtonSystem::start_rest`]), with the
    /// expansion of the normal block's to try first.
    rest_pending: Option<Option<Expansion>>,
    /// The principal tangential blocks: the T₁ and the T₂ components of the free vertices, each
    /// on the normal block's pattern and analysis, with the T₁–T₂ couplings left out
    /// ([`NewtonSystem::factor_principal`]); built on first use.
    principal: Option<Box<[Block<f32>; 2]>>,
    /// Whether the current full step's tangential factors are the principal blocks' (else the
    /// rest block's).
    principal_on: bool,
    /// Whether the principal blocks failed to precondition a full step of this phase (more than
    /// [`REFACTOR_ITERATIONS`] conjugate-gradient iterations, the bound to which the rest block's
    /// factor is kept): the rest block serves from then on.
    principal_failed: bool,
    /// Whether the rest block's factor may be kept as a preconditioner for the next full step.
    rest_current: bool,
    /// The same for the normal block.
    normal_current: bool,
    /// Whether the normal block's factor, from an earlier normal step, preconditions the next
    /// normal step's system (instead of a new factorisation; [`KEEP_NORMAL_ITERATIONS`]).
    normal_kept: bool,
    /// $N_i^\top H_{ij} N_j$ per pattern slot, for normal steps.
    normal_hessian: Vec<f64>,
    /// The whole system in one block (every free DOF), built on first use: far from the minimum,
    /// where normal and tangential motion are strongly coupled, it replaces the conjugate
    /// gradients of the full steps (see [`COUPLED_CG_ITERATIONS`]).
    coupled: Option<Block<f64>>,
    /// Whether `coupled` holds the factorisation of the current full step.
    coupled_current: bool,
    /// The nested dissection of the vertices that orders the blocks (`None`: AMD), kept for
    /// `coupled`.
    dissected: Option<Dissection>,
    /// Per vertex: its number of free DOFs (`tangent_basis`).
    dofs: Vec<usize>,
    /// The Hessian's blocks while they are being allocated (`hessian.blocks` is empty until
    /// the first [`NewtonSystem::linearise`]).
    blocks_ahead: Option<std::thread::JoinHandle<Vec<DMat3>>>,
}

impl NewtonSystem {
    #[cfg(test)]
    fn new(
        mesh: &SurfaceMesh,
        conditions: &[Condition],
        pos: &Positions,
        ordering: NewtonOrdering,
    ) -> Result<Self, MinimalError> {
        let pattern = Arc::new(P1Pattern::new(mesh));
        Self::with_pattern(pattern, mesh, conditions, pos, ordering)
    }

    /// The system of `mesh` with `pattern` its vertex adjacency ([`P1Pattern::new`]).
    fn with_pattern(
        pattern: Arc<P1Pattern>,
        mesh: &SurfaceMesh,
        conditions: &[Condition],
        pos: &Positions,
        ordering: NewtonOrdering,
    ) -> Result<Self, MinimalError> {
        let n = mesh.n_vertices();
        let free: Vec<bool> = conditions.iter().map(|c| *c == Condition::Free).collect();
        let basis = conditions.iter().map(|c| tangent_basis(c).1).collect();
        let vertices = pattern.symbolic();
        // Fill-reducing ordering: geometric nested dissection of the vertex graph on large
        // blocks, AMD on small ones, where it is as good and the dissection's overhead dominates
        // (benches/results/2026-12-14-minimal.md).
        let n_free = free.iter().filter(|&&f| f).count();
        let dissect = match ordering {
            NewtonOrdering::Amd => false,
            NewtonOrdering::NestedDissection => true,
            _ => n_free >= NESTED_DISSECTION_MIN_DOFS,
        };
        // The normal block's pattern does not depend on the order: built beside the dissection.
        let normal_k: Vec<usize> = free.iter().map(|&f| usize::from(f)).collect();
        let (dissected, (_, normal_pattern)) = rayon::join(
            || {
                dissect
                    .then(|| dissection(vertices, pos.as_slice()))
                    .transpose()
            },
            || dof_pattern(vertices, &normal_k),
        );
        let dissected = dissected?;
        let dofs = conditions.iter().map(|c| tangent_basis(c).0).collect();
        let rest_k: Vec<usize> = conditions
            .iter()
            .zip(&free)
            .map(|(c, &f)| if f { 2 } else { tangent_basis(c).0 })
            .collect();
        // The normal steps factor this block alone: split, it keeps both cores busy. Its
        // buffers are prepared while the first normal step linearises.
        let mut normal = Block::with_pattern(
            vertices,
            vec![0; n],
            normal_k,
            normal_pattern.as_ref(),
            dissected.as_ref(),
            Some(LEVEL_SPLIT_MIN_DOFS),
        )?;
        // The rest block is first factored at the first full step that does not take the
        // principal tangential blocks (`NewtonSystem::factor_principal`), if any: its analysis
        // (the larger one, two DOFs per free vertex) and its buffers are prepared then on their
        // own thread (`NewtonSystem::start_rest`), the analysis expanded from the normal
        // block's where it can be (`Expansion`). Both blocks are split at the dissection's
        // first cut when large (sequential below the split thresholds).
        let rest_pending = Some(normal.expansion(&rest_k, 2, dissected.as_ref()));
        let rest = Block::layout(
            vertices,
            free.iter().map(|&f| usize::from(f)).collect(),
            rest_k,
        );
        normal.prepare_in_background();
        let nnz = pattern.nnz();
        // The 3×3 blocks (72 bytes per slot: 101 MB at 200k vertices) are needed from the first
        // full step on: allocated and written on a thread of their own meanwhile, as the rest
        // block's buffers are (`Prepared`).
        let blocks_ahead = std::thread::Builder::new()
            .spawn(move || vec![DMat3::ZERO; nnz])
            .ok();
        Ok(NewtonSystem {
            stiffness: vec![0.0; nnz],
            hessian: AreaHessian {
                pattern,
                blocks: Vec::new(),
            },
            blocks_ahead,
            basis,
            free,
            normal,
            rest,
            rest_pending,
            principal: None,
            principal_on: false,
            principal_failed: false,
            rest_current: false,
            normal_current: false,
            normal_kept: false,
            normal_hessian: vec![0.0; nnz],
            coupled: None,
            coupled_current: false,
            dissected,
            dofs,
        })
    }

    /// Refills the Hessian blocks and the cotan Laplacian at `pos`.
    fn linearise(
        &mut self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        iteration: usize,
    ) -> Result<(), MinimalError> {
        if self.hessian.blocks.is_empty() {
            let nnz = self.hessian.pattern.nnz();
            self.hessian.blocks = match self.blocks_ahead.take().map(|h| h.join()) {
                Some(Ok(blocks)) => blocks,
                _ => vec![DMat3::ZERO; nnz],
            };
        }
        // The Hessian's scatter is sequential: the Laplacian's refill runs beside it.
        let AreaHessian { pattern, blocks } = &mut self.hessian;
        let pattern = &*pattern;
        let (filled, refilled) = rayon::join(
            || fill_blocks(pattern, blocks, mesh, pos),
            || pattern.stiffness_values(mesh, pos, &mut self.stiffness),
        );
        if filled.is_err() {
            // Accepted iterates are checked for degeneracy, so this names the same face.
            check_degenerate(mesh, pos, 0.0, iteration)?;
        }
        refilled?;
        Ok(())
    }

    /// For a normal step: refills only $N_i^\top H_{ij} N_j$ (with the current frames' normals)
    /// and the cotan Laplacian at `pos` — a fraction of the work of the 3×3 blocks.
    fn linearise_normal(
        &mut self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        iteration: usize,
    ) -> Result<(), MinimalError> {
        let normals: Vec<DVec3> = self.basis.iter().map(|b| b[0]).collect();
        let hessian = &self.hessian;
        let (filled, refilled) = rayon::join(
            || hessian.fill_directional(mesh, pos, &normals, &mut self.normal_hessian),
            || {
                hessian
                    .pattern
                    .stiffness_values(mesh, pos, &mut self.stiffness)
            },
        );
        if filled.is_err() {
            check_degenerate(mesh, pos, 0.0, iteration)?;
        }
        refilled?;
        Ok(())
    }

    /// Assembles the normal block from [`NewtonSystem::linearise_normal`]'s values at damping
    /// `mu` and, if `refactor`, factors it; `Ok(false)` if it is not positive definite. Without
    /// `refactor` the last factorisation stays, for [`NewtonSystem::normal_newton_step`] to
    /// precondition the new matrix with (see [`KEEP_NORMAL_ITERATIONS`]).
    fn factor_normal_only(&mut self, mu: f64, refactor: bool) -> Result<bool, MinimalError> {
        let (h, l, basis) = (&self.normal_hessian, &self.stiffness, &self.basis);
        let vertices = self.hessian.pattern.symbolic();
        let entry = |s: usize, j: usize, _| {
            move |i: usize, _| h[s] + mu * l[s] * basis[i][0].dot(basis[j][0])
        };
        if !refactor {
            self.normal.assemble_with(vertices, entry)?;
            return Ok(true);
        }
        let ok = self.normal.factor_with(vertices, entry)?;
        self.normal_current = ok;
        self.normal_kept = false;
        Ok(ok)
    }

    /// Sets the free vertices' frames to (N, T₁, T₂) at `pos`.
    fn set_frames(&mut self, mesh: &SurfaceMesh, pos: &Positions) -> Result<(), MinimalError> {
        let normals = vertex_normals(mesh, pos)?;
        frame_free_vertices(&mut self.basis, &self.free, &normals);
        Ok(())
    }

    /// The frames [`NewtonSystem::set_frames`] would set at `pos`, leaving the system's own.
    fn frames_at(
        &self,
        mesh: &SurfaceMesh,
        pos: &Positions,
    ) -> Result<Vec<[DVec3; 3]>, MinimalError> {
        let mut basis = Vec::new();
        self.frames_into(mesh, pos, &mut basis)?;
        Ok(basis)
    }

    /// [`NewtonSystem::frames_at`] written into `basis`, whose allocation is reused. In the
    /// chord corrections on the 10k catenoid a call with a new buffer (fresh pages) took
    /// 0.83–1.33 ms, one with the buffer reused 0.2–0.6 ms
    /// (`benches/results/2026-12-25-newton-startup-and-corrections.md`).
    fn frames_into(
        &self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        basis: &mut Vec<[DVec3; 3]>,
    ) -> Result<(), MinimalError> {
        let normals = vertex_normals(mesh, pos)?;
        basis.clear();
        basis.extend_from_slice(&self.basis);
        if self.principal_on {
            carry_frames(basis, &self.free, &normals);
        } else {
            frame_free_vertices(basis, &self.free, &normals);
        }
        Ok(())
    }

    /// Turns the tangent pair (T₁, T₂) of every free vertex v about its normal onto the
    /// eigenvectors of the tangential part $[T_a^\top H_{vv} T_b]_{a,b}$ of its diagonal Hessian
    /// block (T₁ along the larger eigenvalue), where the principal tangential blocks decouple
    /// ([`NewtonSystem::factor_principal`]). Needs the blocks of [`NewtonSystem::linearise`].
    fn align_frames(&mut self) {
        let diag = self.hessian.pattern.diagonal_slots();
        let blocks = &self.hessian.blocks;
        self.basis
            .par_iter_mut()
            .zip(&self.free)
            .enumerate()
            .for_each(|(v, (frame, &free))| {
                if free {
                    let h = blocks[diag[v] as usize];
                    let [n, t1, t2] = *frame;
                    let (a, b, c) = (t1.dot(h * t1), t1.dot(h * t2), t2.dot(h * t2));
                    let (sin, cos) = (0.5 * (2.0 * b).atan2(a - c)).sin_cos();
                    let t = cos * t1 + sin * t2;
                    *frame = [n, t, n.cross(t)];
                }
            });
    }

    /// The tangential blocks of the current full step: the principal pair or the rest block.
    fn tangential(&self) -> Vec<&Block<f32>> {
        match (&self.principal, self.principal_on) {
            (Some(pair), true) => pair.iter().collect(),
            _ => vec![&self.rest],
        }
    }

    /// The normal block and the tangential blocks ([`NewtonSystem::tangential`]), in the order
    /// of a full step's DOFs.
    fn blocks(&self) -> Vec<&Block<f32>> {
        let mut blocks = vec![&self.normal];
        blocks.extend(self.tangential());
        blocks
    }

    /// For a full step near the minimum: turns the frames onto the principal directions of the
    /// tangential Hessian ([`NewtonSystem::align_frames`]) and factors the normal block and the
    /// two principal tangential blocks — the T₁ and the T₂ components of the free vertices,
    /// their couplings left out — at damping `mu`, the three on the normal block's pattern and
    /// analysis and their halves on two threads (`split::factor_many`). `Ok(Some(false))` if one
    /// is not positive definite; `None` where the blocks do not apply (a constrained vertex that
    /// is not fixed gives the rest block DOFs the normal block lacks) or the normal block's
    /// analysis is not done here.
    ///
    /// In these frames the tangential block is nearly block diagonal: on the 10k, 50k and 200k
    /// catenoids, with the couplings dropped, the full steps' conjugate gradients took the same
    /// 2–3 iterations as with the rest block, and the chord corrections the same gains to three
    /// digits; in frames from [`DVec3::any_orthonormal_vector`] 12 iterations. Each principal
    /// block costs about what the normal block does, the rest block about eight times that
    /// (two DOFs per vertex).
    fn factor_principal(&mut self, mu: f64) -> Result<Option<bool>, MinimalError> {
        let pairable = self
            .rest
            .k
            .iter()
            .zip(&self.normal.k)
            .all(|(&r, &n)| r == 2 * n);
        if !pairable {
            return Ok(None);
        }
        if self.principal.is_none() {
            let (Some(t1), Some(t2)) = (self.normal.sibling(1), self.normal.sibling(2)) else {
                return Ok(None);
            };
            self.principal = Some(Box::new([t1, t2]));
        }
        self.align_frames();
        let op = Operator {
            hessian: &self.hessian.blocks,
            stiffness: &self.stiffness,
            mu,
        };
        let vertices = self.hessian.pattern.symbolic();
        let basis = &self.basis;
        let [t1, t2] = &mut **self.principal.as_mut().expect("built above");
        let (n, (a, b)) = rayon::join(
            || self.normal.assemble(vertices, op, basis),
            || {
                rayon::join(
                    || t1.assemble(vertices, op, basis),
                    || t2.assemble(vertices, op, basis),
                )
            },
        );
        n?;
        a?;
        b?;
        let jobs: Vec<_> = [self.normal.job(), t1.job(), t2.job()]
            .into_iter()
            .flatten()
            .collect();
        let mut ok = true;
        for r in split::factor_many(jobs) {
            ok &= factor_outcome(r)?;
        }
        self.normal_current = ok;
        self.normal_kept = false;
        self.rest_current = false;
        self.principal_on = ok;
        Ok(Some(ok))
    }

    fn operator(&self, mu: f64) -> Operator<'_> {
        Operator {
            hessian: &self.hessian.blocks,
            stiffness: &self.stiffness,
            mu,
        }
    }

    /// Starts the rest block's analysis on its own thread ([`Block::new_in_background`]) if it
    /// has not been started. On the catenoid problem every full step takes the principal
    /// blocks, and the rest block is never analysed: at 10k vertices its analysis and buffers
    /// took about 30 ms of CPU beside the normal steps.
    fn start_rest(&mut self) {
        if let Some(expand) = self.rest_pending.take() {
            let (first, k) = (self.rest.first.clone(), self.rest.k.clone());
            self.rest = Block::new_in_background(
                &self.hessian.pattern,
                first,
                k,
                self.dissected.as_ref(),
                Some(LEVEL_SPLIT_MIN_DOFS),
                expand,
            );
        }
    }

    /// Factors the normal block (if `normal`) and the rest block (if `rest`) at damping `mu`,
    /// the two in parallel (`split::factor_many`); `Ok(false)` if one is not positive definite.
    fn factor(&mut self, mu: f64, normal: bool, rest: bool) -> Result<bool, MinimalError> {
        if rest {
            self.start_rest();
        }
        let op = Operator {
            hessian: &self.hessian.blocks,
            stiffness: &self.stiffness,
            mu,
        };
        let vertices = self.hessian.pattern.symbolic();
        let basis = &self.basis;
        let assemble = |wanted: bool, block: &mut Block<f32>| {
            if wanted {
                block.assemble(vertices, op, basis)
            } else {
                Ok(())
            }
        };
        let (n, r) = rayon::join(
            || assemble(normal, &mut self.normal),
            || assemble(rest, &mut self.rest),
        );
        n?;
        r?;
        let (ok_n, ok_r) = match (
            normal.then(|| self.normal.job()).flatten(),
            rest.then(|| self.rest.job()).flatten(),
        ) {
            (Some(a), Some(b)) => {
                let mut r = split::factor_many(vec![a, b]).into_iter();
                let (a, b) = (r.next().expect("two jobs"), r.next().expect("two jobs"));
                (factor_outcome(a)?, factor_outcome(b)?)
            }
            (Some(a), None) => (factor_outcome(a.run())?, true),
            (None, Some(b)) => (true, factor_outcome(b.run())?),
            (None, None) => (true, true),
        };
        if normal {
            self.normal_current = ok_n;
            self.normal_kept = false;
        }
        if rest {
            self.rest_current = ok_r;
        }
        Ok(ok_n && ok_r)
    }

    /// Factors the whole system at damping `mu` (building its pattern and symbolic
    /// factorisation on first use); `Ok(false)` if it is not positive definite.
    fn factor_coupled(&mut self, mu: f64) -> Result<bool, MinimalError> {
        let vertices = self.hessian.pattern.symbolic();
        if self.coupled.is_none() {
            self.coupled = Some(Block::new(
                vertices,
                vec![0; self.dofs.len()],
                self.dofs.clone(),
                self.dissected.as_ref(),
                Some(LEVEL_SPLIT_MIN_DOFS),
            )?);
        }
        let op = Operator {
            hessian: &self.hessian.blocks,
            stiffness: &self.stiffness,
            mu,
        };
        let coupled = self.coupled.as_mut().expect("built above");
        let ok = coupled.factor(vertices, op, &self.basis)?;
        self.coupled_current = ok;
        Ok(ok)
    }

    /// The Newton step δ = −B K⁻¹ Bᵀ g with the whole system's factorisation (Newton's step if
    /// it is current, a chord step with the same matrix after it); the block-Jacobi step of the
    /// two blocks if the whole system has not been factored.
    fn coupled_step(&self, g: &VertexData<DVec3>) -> Result<VertexData<DVec3>, MinimalError> {
        match &self.coupled {
            Some(c) => c.step(&self.basis, g),
            None => self.block_step(g),
        }
    }

    /// The 2-norms of the normal and the rest components of a gradient.
    fn split_norms(&self, g: &VertexData<DVec3>) -> (f64, f64) {
        self.split_norms_in(&self.basis, g)
    }

    /// [`NewtonSystem::split_norms`] along the frames `basis`.
    fn split_norms_in(&self, basis: &[[DVec3; 3]], g: &VertexData<DVec3>) -> (f64, f64) {
        let g = g.as_slice();
        rayon::join(
            || self.normal.norm_along(basis, g),
            || self.rest.norm_along(basis, g),
        )
    }

    /// The normal chord step δ = −N K_nn⁻¹ Nᵀg on the free vertices, zero elsewhere, with the
    /// normal block's (single-precision) factor as it is.
    fn normal_step(&self, g: &VertexData<DVec3>) -> Result<VertexData<DVec3>, MinimalError> {
        self.normal.step(&self.basis, g)
    }

    /// The normal Newton step δ = −N K_nn⁻¹ Nᵀg with K_nn⁻¹ applied to the relative residual
    /// `tolerance` ([`Block::solve_refined`]); `None` if the refinement meets a direction of
    /// non-positive curvature (the block is not positive definite in double precision) or does
    /// not converge in [`MAX_REFINEMENTS`] iterations.
    fn normal_newton_step(
        &self,
        g: &VertexData<DVec3>,
        tolerance: f64,
    ) -> Result<Option<(VertexData<DVec3>, usize)>, MinimalError> {
        self.normal.refined_step(&self.basis, g, tolerance)
    }

    /// The block-Jacobi step δ = −(N K_nn⁻¹ Nᵀ + R K_rr⁻¹ Rᵀ) g with both blocks' current
    /// factors, the two solves in parallel.
    fn block_step(&self, g: &VertexData<DVec3>) -> Result<VertexData<DVec3>, MinimalError> {
        self.block_step_in(&self.basis, g)
    }

    /// The block-Jacobi step with both blocks' factors as they are, their DOFs taken along the
    /// frames `basis` (the system's, or those of a surface the factors were not made at).
    fn block_step_in(
        &self,
        basis: &[[DVec3; 3]],
        g: &VertexData<DVec3>,
    ) -> Result<VertexData<DVec3>, MinimalError> {
        let blocks = self.blocks();
        let mut xs: Vec<Vec<f64>> = blocks
            .iter()
            .map(|b| {
                let mut x = vec![0.0; b.n_dofs];
                b.gather(basis, g.as_slice(), &mut x);
                x.iter_mut().for_each(|a| *a = -*a);
                x
            })
            .collect();
        solve_blocks(
            blocks
                .iter()
                .zip(&mut xs)
                .map(|(b, x)| (*b, x.as_mut_slice()))
                .collect(),
        )?;
        let mut delta = VertexData::filled(g.len(), DVec3::ZERO);
        for (b, x) in blocks.iter().zip(&xs) {
            b.scatter_add(basis, x, delta.as_mut_slice());
        }
        Ok(delta)
    }

    /// The full Newton step δ = −B K⁻¹ Bᵀg by conjugate gradients on K preconditioned by the
    /// two blocks' factorisations, to the relative residual `tolerance` (or `max_iterations`).
    fn full_step(
        &self,
        g: &VertexData<DVec3>,
        mu: f64,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<FullStep, MinimalError> {
        let blocks = self.blocks();
        let n_dofs: usize = blocks.iter().map(|b| b.n_dofs).sum();
        let nv = g.len();
        let op = self.operator(mu);
        let p = self.hessian.pattern.symbolic();
        let mut d = vec![DVec3::ZERO; nv];
        let mut kd = vec![DVec3::ZERO; nv];
        let apply = |x: &[f64], y: &mut [f64]| {
            d.fill(DVec3::ZERO);
            scatter_blocks(&blocks, &self.basis, x, &mut d);
            // Row j of K d from column j: the pattern is symmetric and the block in slot (i, j)
            // is exactly the transpose of the one in slot (j, i) (`AreaHessian::fill` adds each
            // triangle's block and its transpose, the Laplacian is symmetric), so
            // (K d)_j = Σ_i K_ijᵀ d_i over the column, each row on its own.
            let d = &d;
            kd.par_chunks_mut(VERTEX_CHUNK)
                .enumerate()
                .for_each(|(c, part)| {
                    for (jj, out) in part.iter_mut().enumerate() {
                        let j = c * VERTEX_CHUNK + jj;
                        let mut sum = DVec3::ZERO;
                        for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                            let di = d[i];
                            if di != DVec3::ZERO {
                                let b = op.block(s);
                                sum += DVec3::new(
                                    b.x_axis.dot(di),
                                    b.y_axis.dot(di),
                                    b.z_axis.dot(di),
                                );
                            }
                        }
                        *out = sum;
                    }
                });
            gather_blocks(&blocks, &self.basis, &kd, y);
        };
        let precondition = |r: &[f64], z: &mut [f64]| -> Result<(), SolveError> {
            z.copy_from_slice(r);
            solve_blocks(blocks.iter().copied().zip(parts(&blocks, z)).collect())
        };
        let mut b = vec![0.0; n_dofs];
        gather_blocks(&blocks, &self.basis, g.as_slice(), &mut b);
        b.iter_mut().for_each(|a| *a = -*a);
        let mut x = vec![0.0; n_dofs];
        let out = operator_cg(apply, precondition, &b, &mut x, tolerance, max_iterations)?;
        if out.end == CgEnd::NegativeCurvature {
            return Ok(FullStep::NegativeCurvature);
        }
        let mut delta = VertexData::filled(nv, DVec3::ZERO);
        scatter_blocks(&blocks, &self.basis, &x, delta.as_mut_slice());
        Ok(FullStep::Direction {
            delta,
            iterations: out.iterations,
            converged: out.end == CgEnd::Converged,
        })
    }
}

/// The outcome of [`NewtonSystem::full_step`].
enum FullStep {
    /// A descent direction (every conjugate-gradient iterate of an SPD system is one).
    Direction {
        delta: VertexData<DVec3>,
        iterations: usize,
        converged: bool,
    },
    /// The damped system is not positive definite along some direction.
    NegativeCurvature,
}

/// Blocks (normal and rest) of at least this many DOFs are split at the nested dissection's first
/// cut into two halves factored and solved on two threads (`linalg::split`), the halves in the
/// dissection's order.
///
/// Measured on the catenoid problem (interleaved runs, medians):
/// - 2026-12-20, the normal block split across a level structure with AMD halves at 20k DOFs:
///   the Newton solve 10% faster at 50k and 200k vertices.
/// - 2026-12-22, at the dissection's cut instead: the 50k normal block's analysis took 27
///   against 77 ms and its halves 0.12 / 0.12 against 0.16 / 0.15 GFlop; at 200k 0.10 against
///   0.33 s and 0.98 / 0.99 against 1.37 / 1.20 GFlop. The solve: 4% (50k) and 7% (200k) faster.
/// - The rest block split at the cut as well (it had been slower split across a level
///   structure): 0.66 against 0.71 s at 50k, 3.85 against 4.0 s at 200k.
/// - This threshold lowered from 20k to 5k DOFs, the smallest blocks with a dissection
///   ([`NESTED_DISSECTION_MIN_DOFS`]): 0.12 against 0.14 s at 10k vertices, 0.078 against
///   0.094 s at 6.4k.
#[cfg(not(test))]
const CUT_SPLIT_MIN_DOFS: usize = NESTED_DISSECTION_MIN_DOFS;
/// The unit tests below split every block with a usable separator, so that their exact Newton
/// steps check the split factorisation on small meshes.
#[cfg(test)]
const CUT_SPLIT_MIN_DOFS: usize = 1;

/// Blocks without a dissection (AMD-ordered: `NewtonOrdering::Amd`) of at least this many DOFs
/// are split across a breadth-first level structure instead, each half ordered by AMD.
#[cfg(not(test))]
const LEVEL_SPLIT_MIN_DOFS: usize = crate::linalg::dirichlet::SPLIT_MIN_UNKNOWNS;
/// As [`CUT_SPLIT_MIN_DOFS`] under test.
#[cfg(test)]
const LEVEL_SPLIT_MIN_DOFS: usize = 0;

/// Systems with at least this many free vertices are ordered by nested dissection, smaller ones
/// by AMD.
const NESTED_DISSECTION_MIN_DOFS: usize = 5_000;

/// Largest damping tried before the Newton system is declared indefinite (also the largest
/// [`MinimalSettings::initial_damping`] accepted).
pub(crate) const MAX_DAMPING: f64 = 1e8;
/// Smallest damping: below it μ L is lost in round-off against H.
const MIN_DAMPING: f64 = 1e-12;
/// A step is a normal step while the normal part of the gradient exceeds this multiple of the
/// rest (and each normal step at least halves it). On the 50k catenoid 10 took 3 normal and 3
/// full steps, where 1 or 3 took 4 and 3 (measured before the chord rounds of
/// [`CHORD_ROUNDS_RATIO`], with which it takes 3 normal steps and 1 full step).
const NORMAL_STAGE_RATIO: f64 = 10.0;
/// Conjugate-gradient iterations per full step above which both blocks are refactored at the
/// next full step (their factors are otherwise kept from step to step as preconditioners).
const REFACTOR_ITERATIONS: usize = 12;
/// Conjugate-gradient iterations of a full step above which the following full steps of the
/// level factor the whole system instead (one factorisation of the 3|V|-DOF system costs about
/// as much as 10–15 conjugate-gradient iterations). On the converged-level catenoid the split
/// needs ≤ 12; after refinement on the Enneper problem, where the tangential drift couples
/// normal and tangential motion strongly, it needed 20–58 (mean 34 at level 3).
const COUPLED_CG_ITERATIONS: usize = 24;
/// Refinement iterations of a normal step ([`Block::solve_refined`]) beyond which its
/// single-precision factor counts as failed, like a failed factorisation (more damping). The
/// catenoid's normal steps need one or two.
const MAX_REFINEMENTS: usize = 20;
/// Refinement iterations of a normal step up to which its factor is kept for the next normal
/// step: that step assembles its own matrix and solves it to its tolerance by conjugate gradients
/// preconditioned with the kept factor ([`Block::solve_refined`]), so the step is still
/// Newton's, only its solve is iterative (a kept factor that needs more than
/// [`MAX_REFINEMENTS`] iterations is replaced at once). The normal block barely changes between
/// normal steps: on the catenoid problem the first step's factor solves the second and third
/// steps' systems in 3 iterations each, the fourth's (200k vertices, to a relative residual of
/// 4e-6) in 6, with the same gradient ratios after each step; a factorisation costs as much as
/// 5–7 of those iterations.
const KEEP_NORMAL_ITERATIONS: usize = 4;
/// Free vertices from which full steps near the minimum take the principal tangential blocks
/// ([`NewtonSystem::factor_principal`]) instead of the rest block. On the catenoid problem they
/// made the solve 15% faster at 10k vertices and 12% at 50k. Below, the rest block's
/// factorisation costs little, and on the flip-heavy set (`benches/flip_heavy_sweep.py --set
/// all`, 49 problems of up to a few thousand vertices) the principal blocks in every full step
/// near the minimum changed the flip sequence of 25 runs, 7767 → 8206 iterations, the area lower
/// in 9 and higher in 7 (`benches/results/2026-12-24-principal-blocks.md`).
const PRINCIPAL_MIN_DOFS: usize = 5_000;
/// Conjugate-gradient iteration cap per full step.
const MAX_CG_ITERATIONS: usize = 200;

/// The relative residual to which a full step's linear system is solved at gradient ratio `r`
/// with target ratio `tol`: r itself (which keeps Newton's convergence quadratic, the new ratio
/// being about η r + C r²), but never below 0.1 tol / r, which already puts the solve's share
/// η r of the next ratio at a tenth of the target; at most 1e-2.
fn cg_tolerance(r: f64, tol: f64) -> f64 {
    let enough = if r > 0.0 { 0.1 * tol / r } else { 1e-2 };
    r.max(enough).clamp(1e-14, 1e-2)
}

/// The relative residual to which a normal step's system is solved at gradient ratio `r` with
/// target ratio `tol`: a tenth of [`cg_tolerance`]. The normal steps converge quadratically
/// from far away, so the solve's share of the next ratio must stay below the quadratic term:
/// on the 200k catenoid [`cg_tolerance`] itself let the ratio after the third normal step rise
/// from 9.35e-3 to 1.22e-2 (and the next from 3.5e-5 to 1.8e-4), a tenth of it gives the
/// ratios of exact solves. One or two iterations there (a single-precision solve and one
/// product each).
fn normal_tolerance(r: f64, tol: f64) -> f64 {
    0.1 * cg_tolerance(r, tol)
}

/// Which steps the Newton phase takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    /// Motion along the vertex normals only (one scalar per free vertex).
    Normal,
    /// All free DOFs.
    Full,
}

/// Damped Newton steps on the area until converged, out of iterations, or the line search fails.
///
/// First *normal* steps, $\delta = -N K_{nn}^{-1} N^\top\nabla\operatorname{area}$ with fresh
/// normals each step (one scalar factorisation, as cheap as a Pinkall–Polthier step, or
/// conjugate gradients preconditioned by the last one: [`KEEP_NORMAL_ITERATIONS`]), while
/// the gradient is mostly normal; then *full* steps on all free DOFs by conjugate gradients
/// preconditioned with the normal and the tangential block (see [`NewtonSystem`]), the frames and
/// the tangential factor kept while they keep the iteration count low. The conjugate-gradient
/// tolerance is [`cg_tolerance`].
fn newton_phase(run: &mut Run<'_>, coupled: &mut bool) -> Result<NewtonEnd, MinimalError> {
    if !run.running() {
        return Ok(NewtonEnd::Done(None));
    }
    let mut damped = 0;
    let mut progress = Progress::new(run.ratio());
    let t0 = Instant::now();
    let problem = run.problem;
    let mesh = &Arc::clone(&run.mesh);
    let pattern = run
        .take_vertex_pattern()
        .unwrap_or_else(|| Arc::new(P1Pattern::new(mesh)));
    let mut sys = NewtonSystem::with_pattern(
        pattern,
        mesh,
        &problem.conditions,
        &run.m,
        run.settings.newton_ordering,
    )?;
    let mut mu = run.settings.initial_damping.max(MIN_DAMPING);
    let mut stage = Stage::Normal;
    let mut last_normal = f64::INFINITY;
    let mut stop = None;
    let result = loop {
        if !run.running() {
            break Ok(NewtonEnd::Done(stop));
        }
        let iteration = run.iterations() + 1;
        let g = run.gradient.clone();
        sys.set_frames(mesh, &run.m)?;
        let (gn, gr) = sys.split_norms(&g);
        // Normal steps while the gradient is mostly normal and they keep at least halving it.
        stage = if gn > NORMAL_STAGE_RATIO * gr
            && !(stage == Stage::Normal && gn > 0.5 * last_normal)
        {
            Stage::Normal
        } else {
            Stage::Full
        };
        last_normal = gn;
        match stage {
            Stage::Normal => sys.linearise_normal(mesh, &run.m, iteration)?,
            Stage::Full => sys.linearise(mesh, &run.m, iteration)?,
        }
        let mut indefinite = false;
        let delta = loop {
            if mu > MAX_DAMPING {
                run.newton_seconds += t0.elapsed().as_secs_f64();
                return Err(MinimalError::Indefinite { iteration, mu });
            }
            // A normal step needs the normal block at this surface; a full step refactors a
            // block only when its old factor stopped preconditioning well.
            let keep = stage == Stage::Normal && sys.normal_kept;
            // Near the minimum on large systems, the principal tangential blocks while they
            // precondition well.
            let principal = stage == Stage::Full
                && !*coupled
                && !sys.principal_failed
                && sys.normal.n_dofs >= PRINCIPAL_MIN_DOFS
                && run.ratio() <= CHORD_ROUNDS_RATIO;
            sys.principal_on = false;
            let factored = if stage == Stage::Normal {
                sys.factor_normal_only(mu, !keep)?
            } else if *coupled {
                // The normal block too, for the chord corrections' normal steps.
                sys.factor_coupled(mu)? && sys.factor(mu, true, false)?
            } else if let Some(ok) = principal
                .then(|| sys.factor_principal(mu))
                .transpose()?
                .flatten()
            {
                ok
            } else {
                let (normal, rest) = (!sys.normal_current, !sys.rest_current);
                sys.factor(mu, normal, rest)?
            };
            if !factored {
                indefinite = true;
                mu *= 2.0;
                sys.normal_current = false;
                sys.rest_current = false;
                continue;
            }
            if stage == Stage::Normal {
                // The next full step refactors the normal block at its own surface.
                sys.normal_current = false;
                let tolerance = normal_tolerance(run.ratio(), run.settings.tolerance);
                match sys.normal_newton_step(&g, tolerance)? {
                    Some((delta, iterations)) => {
                        sys.normal_kept = iterations <= KEEP_NORMAL_ITERATIONS;
                        break delta;
                    }
                    // A kept factor that no longer preconditions: factor this matrix.
                    None if keep => {
                        sys.normal_kept = false;
                        continue;
                    }
                    // Indefinite in double precision although the single-precision factor
                    // exists, or that factor too inaccurate: damp more, as for a failed
                    // factorisation.
                    None => {
                        indefinite = true;
                        mu *= 2.0;
                        continue;
                    }
                }
            }
            if *coupled {
                break sys.coupled_step(&g)?;
            }
            let tolerance = cg_tolerance(run.ratio(), run.settings.tolerance);
            match sys.full_step(&g, mu, tolerance, MAX_CG_ITERATIONS)? {
                FullStep::NegativeCurvature => {
                    indefinite = true;
                    mu *= 2.0;
                    sys.normal_current = false;
                    sys.rest_current = false;
                }
                FullStep::Direction {
                    delta,
                    iterations,
                    converged,
                } => {
                    // Keep the tangential factor for the next step while it preconditions well;
                    // principal blocks that do not, give way to the rest block.
                    let keep = converged && iterations <= REFACTOR_ITERATIONS;
                    sys.principal_failed |= sys.principal_on && !keep;
                    if !converged || iterations > COUPLED_CG_ITERATIONS {
                        *coupled = true;
                    }
                    sys.rest_current &= keep;
                    sys.normal_current &= keep;
                    break delta;
                }
            }
        };
        let normal_chord = |x: &Positions| sys.normal_step(&geometry::area_gradient(mesh, x));
        let correct: Option<Correction<'_>> = match stage {
            Stage::Full => Some(&normal_chord),
            Stage::Normal => None,
        };
        let Some((trial, t)) = line_search(run, mesh, &g, &delta, correct)? else {
            stop = Some(StopReason::LineSearchFailed);
            break Ok(NewtonEnd::Done(stop));
        };
        let (trial, gradient) = if stage == Stage::Full {
            // Rounds of corrections in the corrected surface's frames where Newton converges
            // quadratically; the single correction in the step's frames elsewhere.
            let rounds = t == 1.0 && run.ratio() <= CHORD_ROUNDS_RATIO && !sys.coupled_current;
            let (x, g) = chord_corrections(run, mesh, &sys, trial, rounds)?;
            (x, Some(g))
        } else {
            (trial, None)
        };
        let phase = match stage {
            Stage::Normal => Phase::NormalNewton,
            Stage::Full => Phase::Newton,
        };
        run.accept_with_gradient(trial, gradient, phase, None, Some(mu))?;
        let new_mu = if t == 1.0 {
            (mu * 0.1).max(MIN_DAMPING)
        } else {
            mu * 4.0
        };
        mu = new_mu;
        // Damped or regularised steps in a row (a backtracked line search, or a Hessian that
        // needed more damping to be positive definite): Newton is crawling, typically towards
        // collapsing triangles; if the connectivity is no longer Delaunay, flip first.
        damped = if t == 1.0 && !indefinite {
            0
        } else {
            damped + 1
        };
        if damped >= CRAWL_STEPS
            && run.settings.delaunay_flips
            && !run.converged()
            && !geometry::is_delaunay(mesh, &run.m, FLIP_CHECK_TOLERANCE)
        {
            break Ok(NewtonEnd::NeedsFlip);
        }
        // Crawling because a boundary triangle is collapsing onto its boundary edge, which no
        // flip removes: end the connectivity here, so that the level opens it.
        if damped >= CRAWL_STEPS
            && run.settings.delaunay_flips
            && !run.converged()
            && !collapsed_triangles(mesh, &run.m, &run.problem.conditions).is_empty()
        {
            break Ok(NewtonEnd::NeedsOpening);
        }
        // Crawling for any other reason (without flips, or with nothing left to flip or open):
        // end here with the surface rather than at the iteration limit.
        if progress.stalled_after(run.ratio()) && !run.converged() {
            stop = Some(StopReason::Stalled);
            break Ok(NewtonEnd::Done(stop));
        }
    };
    run.newton_seconds += t0.elapsed().as_secs_f64();
    drop_in_background(sys);
    result
}

/// Drops `value` on a thread of its own (here, when the thread's closure is dropped, if none can
/// be started). The Newton system's factors and buffers are returned to the system page by page:
/// on the 200k-vertex catenoid that took 78 ms after the last step, on the solve's path.
fn drop_in_background<T: Send + 'static>(value: T) {
    // A detached thread: nothing waits for it.
    let _detached = std::thread::Builder::new().spawn(move || drop(value));
}

/// Whether Newton is still making progress: it has stalled once [`STALL_ITERATIONS`] iterations
/// in a row have not brought the gradient ratio below half the smallest ratio it had when the
/// count last started. Not whether each step lowers the gradient (a damped step may raise it
/// while the area falls), but whether the iteration is getting anywhere at a rate that could
/// reach a tolerance: a converging run halves its gradient every few iterations.
#[derive(Clone, Copy, Debug)]
struct Progress {
    /// The ratio to halve.
    best: f64,
    /// Iterations since it was last halved.
    since: usize,
}

impl Progress {
    fn new(ratio: f64) -> Self {
        Progress {
            best: ratio,
            since: 0,
        }
    }

    /// Records the ratio after an iteration; whether the iteration has stalled.
    fn stalled_after(&mut self, ratio: f64) -> bool {
        if ratio <= 0.5 * self.best {
            *self = Progress::new(ratio);
        } else {
            self.since += 1;
        }
        self.since >= STALL_ITERATIONS
    }
}

/// Iterations without halving the gradient after which Newton counts as stalled
/// ([`StopReason::Stalled`]). Measured on the flip-heavy sets (`benches/flip_heavy_sweep.py`,
/// 2026-12-23): with flips, every one of the 421 runs of the small, refined, all and scan sets
/// converged, and their Newton phases went at most 49 iterations without halving the gradient
/// (17 on the small set); without flips the runs that converged went at most 18, while those
/// that crawled against a collapsing triangle went 905–993 iterations, to the limit of 1000.
/// Four times the longest of a converging run.
const STALL_ITERATIONS: usize = 200;

/// After a full step $x_1$, chord corrections with the step's own factorisations, each kept if
/// it lowers the free gradient norm without raising the area:
///
/// 1. one block-Jacobi step $x \leftarrow x - (N K_{nn}^{-1}N^\top + R K_{rr}^{-1}R^\top)
///    \nabla\operatorname{area}(x)$: one more preconditioned iteration on what the conjugate
///    gradients left, tangential part included (the tangential Schur complement is close to
///    $K_{rr}$). With the whole system's factorisation current it is the chord step
///    $x \leftarrow x - BK^{-1}B^\top\nabla\operatorname{area}(x)$ with that factor instead.
/// 2. normal steps $x \leftarrow x - N K_{nn}^{-1}N^\top\nabla\operatorname{area}(x)$ (in the
///    step's frames) while they at least halve the norm. A long tangential step leaves the
///    vertices off the surface by about κ|δ|²/2, which shows as a normal gradient; each costs a
///    back-substitution.
///
/// Without `rounds`, that is all, and the block step's DOFs lie along the step's own frames.
/// After a long step it is then rejected (the 50k and 200k catenoids' first full steps): the
/// frames have turned with the surface, and $K_{rr}$'s small eigenvalues amplify the normal
/// gradient seen in them.
///
/// With `rounds`, the block step's DOFs lie along the frames of the surface x it corrects, and a
/// round (block step, then normal steps) that halves the norm is followed by another, up to
/// [`MAX_CORRECTIONS`] steps in all. A round's normal steps stop where one does not halve the
/// norm, or earlier, where the gradient at x split along x's frames is no longer mostly normal
/// ([`NORMAL_CHORD_SHARE`]): a normal step removes the normal part only. The rounds converge
/// linearly, each 10–20× on the catenoid, at a fraction of a full step's cost: the 10k and 50k
/// catenoids end after one full step instead of three and two, the 200k one after one instead
/// of two (seven corrections in three rounds). The caller asks for rounds only where Newton
/// converges quadratically ([`CHORD_ROUNDS_RATIO`]), and never with the whole system's
/// factorisation current.
///
/// Returns the corrected surface and its area gradient.
fn chord_corrections(
    run: &Run<'_>,
    mesh: &SurfaceMesh,
    sys: &NewtonSystem,
    x1: Positions,
    rounds: bool,
) -> Result<(Positions, VertexData<DVec3>), MinimalError> {
    let conditions = &run.problem.conditions;
    let mut x = x1;
    // With rounds, the frames of x where known: those of an accepted normal step come with its
    // gradient (the next choice needs them), those after a block step are computed when needed
    // (the next step is a normal step, which does not). The first ones beside the gradient.
    let (mut g, frames) = rayon::join(
        || geometry::area_gradient(mesh, &x),
        || rounds.then(|| sys.frames_at(mesh, &x)).transpose(),
    );
    let mut frames = frames?;
    let mut norm = free_gradient_norm(conditions, &g);
    // The buffer of frames computed and not kept, for the next ones.
    let mut spare = Vec::new();
    // Nothing to correct once the full step has converged.
    let done = run.settings.tolerance * run.initial_gradient_norm;
    let mut block = true;
    let mut round_start = norm;
    for _ in 0..MAX_CORRECTIONS {
        if norm <= done {
            break;
        }
        if block && rounds && frames.is_none() {
            let mut basis = std::mem::take(&mut spare);
            sys.frames_into(mesh, &x, &mut basis)?;
            frames = Some(basis);
        }
        let delta = match (block, &frames) {
            (false, _) => sys.normal_step(&g)?,
            (true, Some(frames)) => sys.block_step_in(frames, &g)?,
            (true, None) if sys.coupled_current => sys.coupled_step(&g)?,
            (true, None) => sys.block_step(&g)?,
        };
        let next = displaced(&x, &delta, 1.0);
        let mut gain = f64::INFINITY;
        // The checks on one thread; the new gradient (and, after a normal step in rounds, the
        // new frames) on the other, needed only if the checks pass.
        let with_frames = rounds && !block;
        let mut basis = std::mem::take(&mut spare);
        let (acceptable, (g_next, framed)) = rayon::join(
            || {
                let tol = run.settings.degenerate_tolerance;
                geometry::degenerate_faces(mesh, &next, tol).is_empty() && {
                    let (change, scale) = area_change_and_scale(mesh, &x, &delta, 1.0);
                    change <= 1e3 * f64::EPSILON * scale
                }
            },
            || {
                let framed = with_frames.then(|| sys.frames_into(mesh, &next, &mut basis));
                (geometry::area_gradient(mesh, &next), framed)
            },
        );
        // Frames that cannot be computed reject the correction.
        if let (true, Ok(framed)) = (acceptable, framed.transpose()) {
            let norm_next = free_gradient_norm(conditions, &g_next);
            if norm_next < norm {
                gain = norm_next / norm;
                (x, g, norm) = (next, g_next, norm_next);
                // The frames replaced (or dropped, after a block step) keep their buffer.
                let frames_next = framed.map(|()| std::mem::take(&mut basis));
                if let Some(old) = std::mem::replace(&mut frames, frames_next) {
                    basis = old;
                }
            }
        }
        spare = basis;
        let halved = gain <= 0.5;
        if rounds {
            // A block step is followed by a normal step, a normal step by another while it
            // halved the norm and the normal part of the gradient still dominates (an accepted
            // normal step brought x's frames).
            block = !block
                && (!halved
                    || frames.as_ref().is_none_or(|frames| {
                        let (normal, rest) = sys.split_norms_in(frames, &g);
                        normal <= NORMAL_CHORD_SHARE * rest
                    }));
            // Another round only if this one halved the norm.
            if block {
                if norm > 0.5 * round_start {
                    break;
                }
                round_start = norm;
            }
        } else if !block && !halved {
            // The normal steps have stalled.
            break;
        } else {
            block = false;
        }
    }
    Ok((x, g))
}

/// In the rounds of [`chord_corrections`], a normal step that halved the norm is followed by
/// another only if the normal part of the gradient still exceeds this multiple of the rest
/// (2-norms, in the frames of the surface corrected); otherwise the next round begins. On the
/// 10k, 50k and 200k catenoids the normal steps that halved the norm came at ratios 4.4–3200,
/// those that did not (gaining 0.8–0.97) at 0.18–0.75: the ratio leaves out the latter, 11 → 8
/// corrections at 10k, 10 → 8 at 50k, 10 → 7 at 200k. On the flip-heavy set
/// (`benches/flip_heavy_sweep.py --set all`, 49 problems, 2026-12-24) 7771 → 7767 iterations,
/// 4 problems changed; choosing block or normal steps by this ratio throughout, also right after
/// a block step, took 8270 (`benches/results/2026-12-24-chord-split.md`).
const NORMAL_CHORD_SHARE: f64 = 2.0;

/// Chord corrections after a full step, at most (see [`chord_corrections`]): the 200k catenoid's
/// first full step takes 7 (three rounds).
const MAX_CORRECTIONS: usize = 16;

/// Gradient ratio at the start of a full step up to which its chord corrections come in rounds
/// ([`chord_corrections`]), if the step was taken whole (t = 1) without the whole system's
/// factorisation. The catenoid's first full steps start at 3.8e-5 (10k vertices), 6.5e-5 (50k)
/// and 1.2e-6 (200k). On the flip-heavy set (`benches/flip_heavy_sweep.py --set all`, 49
/// problems, 2026-12-24, each variant against the same base of 8127 iterations in one run),
/// where most steps are damped steps between flips, rounds there cut the iterations to 7771 and
/// the solve time 133 → 121 s, with a lower area in 3 problems and a higher one in 3. At 1e-3:
/// 7463 iterations but the area changed in 34 problems (22 higher), and Enneper at three
/// levels took 21 s against 9. In coupled steps too: 8423 at 1e-4, 8650 at 1e-6. After every
/// full step: 8719 (coupled steps left alone) and 8835 iterations, 162 and 166 s against 133
/// and 125 (`benches/results/2026-12-24-chord-rounds.md`).
const CHORD_ROUNDS_RATIO: f64 = 1e-4;

/// The surface $x + t\,\delta$.
fn displaced(x: &Positions, delta: &VertexData<DVec3>, t: f64) -> Positions {
    x.as_slice()
        .iter()
        .zip(delta.as_slice())
        .map(|(x, d)| *x + t * *d)
        .collect()
}

/// A correction of a trial surface, for [`line_search`].
type Correction<'a> = &'a dyn Fn(&Positions) -> Result<VertexData<DVec3>, MinimalError>;

/// Backtracking from the full step δ: the first t = 1, ½, ¼, … whose surface has no degenerate
/// face and satisfies the Armijo condition on the area (or, where the predicted decrease is below
/// round-off, lowers the free gradient norm). `None` after 40 halvings.
///
/// With `correct`, a full step t = 1 that fails the Armijo test gets one *second-order
/// correction* first (the remedy for the Maratos effect of constrained optimisation): the
/// correction δ_c = `correct`(x + δ) of the displaced surface, and x + δ + δ_c is accepted if
/// the area change of δ + δ_c passes the Armijo test of δ. For Newton's full steps δ_c is the
/// chord normal step $-N K_{nn}^{-1}N^\top\nabla\operatorname{area}(x + \delta)$: a long
/// tangential step leaves the vertices off the curved surface by about κ|δ|²/2, which raises
/// the area by the square of that and hides the step's decrease. On the 200k-vertex catenoid
/// the first full step slides the vertices by 0.37 of an edge; its t = 1 raised the area by
/// 1.3e-9 against a predicted decrease of 1.9e-8, so t = ½ was taken and one more full step
/// was needed.
fn line_search(
    run: &Run<'_>,
    mesh: &SurfaceMesh,
    g: &VertexData<DVec3>,
    delta: &VertexData<DVec3>,
    correct: Option<Correction<'_>>,
) -> Result<Option<(Positions, f64)>, MinimalError> {
    let slope: f64 = g
        .as_slice()
        .iter()
        .zip(delta.as_slice())
        .map(|(a, b)| a.dot(*b))
        .sum();
    let (tol, x) = (run.settings.degenerate_tolerance, &run.m);
    // The degeneracy check and the area change of a trial, one per thread.
    let check = |trial: &Positions, step: &VertexData<DVec3>, t: f64| {
        rayon::join(
            || geometry::degenerate_faces(mesh, trial, tol).is_empty(),
            || area_change_and_scale(mesh, x, step, t),
        )
    };
    // The area change is computed triangle by triangle from the displacement
    // ([`area_change_and_scale`]), accurate to round-off of the change itself; below this
    // predicted decrease even that is noise, and the gradient norm is the merit function.
    // Decided at t = 1, with the size of the full step's per-triangle changes.
    let mut resolvable = None;
    let mut t = 1.0;
    for _ in 0..40 {
        let trial = displaced(&run.m, delta, t);
        let (valid, (change, scale)) = check(&trial, delta, t);
        let resolvable = *resolvable.get_or_insert(-slope > 1e3 * f64::EPSILON * scale);
        if valid {
            let good = if resolvable {
                change <= 1e-4 * t * slope // Armijo
            } else {
                let gt = geometry::area_gradient(mesh, &trial);
                free_gradient_norm(&run.problem.conditions, &gt) < run.gradient_norm
            };
            if good {
                return Ok(Some((trial, t)));
            }
            if let (Some(correct), true, true) = (correct, resolvable, t == 1.0) {
                let dc = correct(&trial)?;
                let total: VertexData<DVec3> = delta
                    .as_slice()
                    .iter()
                    .zip(dc.as_slice())
                    .map(|(d, c)| *d + *c)
                    .collect();
                let corrected = displaced(&trial, &dc, 1.0);
                let (valid, (change, _)) = check(&corrected, &total, 1.0);
                if valid && change <= 1e-4 * slope {
                    return Ok(Some((corrected, 1.0)));
                }
            }
        }
        t *= 0.5;
    }
    Ok(None)
}

/// $\operatorname{area}(x + t\delta) - \operatorname{area}(x)$ summed over triangles, each term
/// $\tfrac12(|c'|^2 - |c|^2)/(|c'| + |c|)$ with $c = e_1\times e_2$ and $c' - c$ expanded in the
/// displacements, so that the difference does not cancel against the total area; with the size
/// $\tfrac12\sum_T |c'_T - c_T|$ of the per-triangle changes, of which round-off in the first is
/// a few ε.
fn area_change_and_scale(
    mesh: &SurfaceMesh,
    x: &Positions,
    delta: &VertexData<DVec3>,
    t: f64,
) -> (f64, f64) {
    mesh.triangles()
        .iter()
        .map(|tri| {
            let [p0, p1, p2] = tri.map(|v| x[v]);
            let [d0, d1, d2] = tri.map(|v| t * delta[v]);
            let (e1, e2) = (p1 - p0, p2 - p0);
            let (f1, f2) = (d1 - d0, d2 - d0);
            let c = e1.cross(e2);
            let dc = e1.cross(f2) + f1.cross(e2) + f1.cross(f2);
            let c_new = c + dc;
            let denom = c_new.length() + c.length();
            let change = if denom > 0.0 {
                0.5 * dc.dot(c_new + c) / denom
            } else {
                0.0
            };
            (change, 0.5 * dc.length())
        })
        .fold((0.0, 0.0), |(a, b), (c, d)| (a + c, b + d))
}

/// How a Newton phase ended.
enum NewtonEnd {
    /// Converged, out of iterations (`None`), or the line search failed.
    Done(Option<StopReason>),
    /// Crawling on a non-Delaunay connectivity: flip and restart.
    NeedsFlip,
    /// Crawling on a Delaunay connectivity with a boundary triangle collapsing onto its
    /// boundary edge: open it ([`solve_level`]).
    NeedsOpening,
}

/// Consecutive damped Newton steps after which a non-Delaunay connectivity is flipped.
const CRAWL_STEPS: usize = 3;

/// Opposite-angle excess over π (radians) that counts as non-Delaunay for that check; flips
/// themselves use the solver's flip tolerance.
const FLIP_CHECK_TOLERANCE: f64 = geometry::NON_DELAUNAY_TOLERANCE;

/// Solves a discrete minimal surface problem (Polthier Definition 47): Pinkall–Polthier steps
/// (Algorithm 55) while they make progress, then damped Newton steps on the area with its exact
/// Hessian, until the free area-gradient norm is ≤ `tolerance` × its initial value. With
/// `settings.delaunay_flips` (default) edges are flipped towards the Delaunay criterion before
/// Newton and whenever it stalls (see the module docs); the result's `mesh` is the final
/// connectivity. With `settings.refinement_levels > 0` this is [`solve_minimal_schedule`] with
/// [`refine_midpoints`].
///
/// The Pinkall–Polthier phase ends when the gradient ratio is below `switch_ratio` or after
/// `stall_steps` consecutive steps that reduce it by less than the factor `stall_factor`. With
/// `settings.newton == false` this is [`pinkall_polthier`](super::pinkall_polthier()). Each history
/// record names its phase. A run that does not converge returns `converged: false` and the
/// achieved ratio; it is not an error.
///
/// A level on which no damping makes the Newton system positive definite ends there with
/// [`StopReason::Indefinite`], not converged, and the result holds its last surface.
///
/// # Errors
/// As [`pinkall_polthier`](super::pinkall_polthier()).
pub fn solve_minimal(
    problem: &MinimalProblem,
    settings: &MinimalSettings,
) -> Result<MinimalResult, MinimalError> {
    solve_minimal_observed(problem, settings, |_| {})
}

/// [`solve_minimal`], calling `observer` with the record of every iteration as it completes
/// (for a live progress display or a log line per iteration).
///
/// # Errors
/// As [`solve_minimal`].
pub fn solve_minimal_observed<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    mut observer: impl FnMut(&IterationRecord) + 'a,
) -> Result<MinimalResult, MinimalError> {
    solve_minimal_controlled(problem, settings, move |h, _, _| {
        observer(h);
        ControlFlow::Continue(())
    })
}

/// [`solve_minimal`], calling `observer` with the record and the surface $M_{i+1}$ (its current
/// connectivity — edge flips and refinement change it — and positions) of every iteration as it
/// completes; when it returns `ControlFlow::Break(())` the run ends there with
/// [`StopReason::Interrupted`] and the result holds that surface (for checkpoints and Ctrl-C).
///
/// # Errors
/// As [`solve_minimal`].
pub fn solve_minimal_controlled<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    observer: impl FnMut(&IterationRecord, &SurfaceMesh, &Positions) -> ControlFlow<()> + 'a,
) -> Result<MinimalResult, MinimalError> {
    if settings.refinement_levels > 0 {
        return solve_minimal_schedule(
            problem,
            settings,
            |_, r| refine_midpoints(&r.mesh, &r.positions, &r.conditions),
            observer,
        );
    }
    solve_level(problem, settings, observer)
}

/// Rounds per level of opening collapsed boundary triangles and solving on (see
/// [`solve_level`]).
const MAX_OPENING_ROUNDS: usize = 3;

/// One level: [`solve_connectivity`], and with `settings.delaunay_flips`, when the surface it
/// ends on has a boundary triangle collapsed onto its boundary edge
/// ([`open_collapsed_triangles`]), that triangle opened and the solve continued on the opened
/// connectivity, up to [`MAX_OPENING_ROUNDS`] times. [`solve_connectivity`] ends early for it
/// when Newton crawls (three damped steps in a row) on a Delaunay mesh with such a triangle.
/// The continuation keeps the level's convergence test: its tolerance is scaled so that it
/// stops at the same free gradient norm, and the result's ratios are relative to the level's
/// initial surface. It starts with Newton, since the opening perturbs a surface that was
/// already in Newton's range only locally.
fn solve_level<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    mut observer: impl FnMut(&IterationRecord, &SurfaceMesh, &Positions) -> ControlFlow<()> + 'a,
) -> Result<MinimalResult, MinimalError> {
    let mut result = solve_connectivity(problem, settings, &mut observer)?;
    for _ in 0..MAX_OPENING_ROUNDS {
        if !settings.delaunay_flips
            || matches!(
                result.stop,
                StopReason::Interrupted | StopReason::AlreadyConverged
            )
            || result.iterations >= settings.max_iterations
        {
            break;
        }
        let Some((opened, triangles)) =
            open_collapsed_triangles(&result.mesh, &result.positions, &result.conditions)?
        else {
            break;
        };
        let (g0, offset) = (result.initial_gradient_norm, result.iterations);
        let g1 = free_gradient_norm(
            &opened.conditions,
            &geometry::area_gradient(&opened.mesh, &opened.initial),
        );
        let scale = if g1 > 0.0 && g0 > 0.0 { g0 / g1 } else { 1.0 };
        let continued = MinimalSettings {
            max_iterations: settings.max_iterations - offset,
            tolerance: settings.tolerance * scale,
            // The surface was in Newton's range before the opening, which perturbs it only
            // locally: Newton from the start (a switch ratio of 1), not Pinkall–Polthier steps
            // until they stall.
            switch_ratio: if settings.newton {
                1.0
            } else {
                settings.switch_ratio * scale
            },
            refinement_levels: 0,
            ..settings.clone()
        };
        let mut r = solve_connectivity(
            &opened,
            &continued,
            |h: &IterationRecord, mesh: &SurfaceMesh, pos: &Positions| {
                let mut h = h.clone();
                h.iteration += offset;
                h.gradient_ratio *= 1.0 / scale;
                observer(&h, mesh, pos)
            },
        )?;
        for h in &mut r.history {
            h.gradient_ratio *= 1.0 / scale;
        }
        r.initial_gradient_norm = g0;
        if g0 > 0.0 {
            r.gradient_ratio = r.final_gradient_norm / g0;
        }
        r.opened_triangles += triangles.len();
        let mut r = continue_result(&mut result, r);
        let (before, after) = (&result.levels[0], &mut r.levels[0]);
        after.iterations += before.iterations;
        after.flips += before.flips;
        after.seconds += before.seconds;
        after.gradient_ratio = r.gradient_ratio;
        result = r;
    }
    Ok(result)
}

/// `later`, a solve that continued from `earlier`'s last surface, as the continuation of
/// `earlier`: iterations renumbered after `earlier`'s, histories, area increases, flips, opened
/// triangles and phase times joined, the initial area `earlier`'s. The levels are left to the
/// caller.
fn continue_result(earlier: &mut MinimalResult, mut later: MinimalResult) -> MinimalResult {
    let offset = earlier.iterations;
    for h in &mut later.history {
        h.iteration += offset;
    }
    let mut history = std::mem::take(&mut earlier.history);
    history.append(&mut later.history);
    later.history = history;
    later.iterations = later.history.len();
    later.initial_area = earlier.initial_area;
    later.flips += earlier.flips;
    later.opened_triangles += earlier.opened_triangles;
    later.removed_vertices += earlier.removed_vertices;
    later.pinkall_polthier_seconds += earlier.pinkall_polthier_seconds;
    later.newton_seconds += earlier.newton_seconds;
    let mut increases = std::mem::take(&mut earlier.area_increases);
    increases.extend(later.area_increases.drain(..).map(|mut a| {
        a.iteration += offset;
        a
    }));
    later.area_increases = increases;
    later
}

/// Pinkall–Polthier, flips, Newton, on the problem's mesh (edge flips change it, nothing else).
fn solve_connectivity<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    observer: impl FnMut(&IterationRecord, &SurfaceMesh, &Positions) -> ControlFlow<()> + 'a,
) -> Result<MinimalResult, MinimalError> {
    // A switch ratio of 1 or more means Newton from the start.
    let newton_at_once = settings.newton && settings.switch_ratio >= 1.0;
    let mut run = Run::start_with(problem, settings, newton_at_once)?;
    run.observer = Box::new(observer);
    let mut slow = 0;
    if !newton_at_once {
        run.pinkall_polthier_phase(|h| {
            if !settings.newton {
                return false;
            }
            let last = &h[h.len() - 1];
            if h.len() >= 2
                && last.gradient_ratio > settings.stall_factor * h[h.len() - 2].gradient_ratio
            {
                slow += 1;
            } else {
                slow = 0;
            }
            last.gradient_ratio <= settings.switch_ratio || slow >= settings.stall_steps
        })?;
    }
    let mut stop = None;
    let mut coupled = false;
    let mut sliver_rounds = 0;
    if settings.newton {
        for _ in 0..=MAX_FLIP_ROUNDS {
            // Flip before Newton: Newton converges quadratically on a Delaunay mesh, while on a
            // connectivity whose triangles the minimisation wants to collapse it crawls.
            if settings.delaunay_flips && run.running() {
                run.flip()?;
            }
            // No damping makes the Newton system positive definite (a triangle has collapsed,
            // typically against the boundary, where no flip helps): the level ends there, not
            // converged, with its last surface.
            let end = match newton_phase(&mut run, &mut coupled) {
                Err(MinimalError::Indefinite { .. }) => {
                    stop = Some(StopReason::Indefinite);
                    break;
                }
                end => end?,
            };
            match end {
                NewtonEnd::NeedsFlip => continue,
                NewtonEnd::NeedsOpening => {
                    stop = Some(StopReason::BoundaryCollapse);
                    break;
                }
                NewtonEnd::Done(s) => stop = s,
            }
            // Converged onto a sliver on a non-Delaunay connectivity (or, if asked, onto any
            // non-Delaunay connectivity): flip and solve on.
            if settings.delaunay_flips
                && run.converged()
                && sliver_rounds < MAX_SLIVER_ROUNDS
                && run.iterations() < settings.max_iterations
                && (has_sliver(&run.mesh, &run.m)
                    || settings.delaunay_at_convergence
                        && !geometry::is_delaunay(&run.mesh, &run.m, FLIP_CHECK_TOLERANCE))
            {
                sliver_rounds += 1;
                if run.flip()? > 0 {
                    continue;
                }
            }
            if !run.running() || !settings.delaunay_flips {
                break;
            }
            // Newton stopped short: the flips it needs may only show now; without any, give up.
            if run.flip()? == 0 {
                break;
            }
        }
    }
    Ok(run.finish(stop))
}

/// The coarse-to-fine schedule: solve `problem` ([`solve_minimal`] without refinement), then
/// `settings.refinement_levels` times refine the solution with `refine` and solve again, each
/// level starting from the refined solution of the one before.
///
/// `refine(level, result)` builds the problem of `level` (1, 2, …) from the previous level's
/// result (its mesh, positions and conditions); [`refine_midpoints`] is the plain choice, and
/// [`Problem::refine_surface`](crate::problem::Problem::refine_surface) places new boundary
/// vertices on the true boundary curves. Each level's tolerance is relative to its own initial
/// gradient (the refined surface is not critical: the new vertices sit on the flat coarse
/// triangles). The result describes the last level: its mesh, conditions and gradient ratio;
/// `history` and `iterations` span all levels (iterations numbered on), `initial_area` is the
/// coarse initial area, and `levels` summarises every level. A level that does not converge ends
/// the schedule.
///
/// # Errors
/// As [`solve_minimal`], and whatever `refine` returns.
pub fn solve_minimal_schedule<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    mut refine: impl FnMut(u32, &MinimalResult) -> Result<MinimalProblem, MinimalError>,
    mut observer: impl FnMut(&IterationRecord, &SurfaceMesh, &Positions) -> ControlFlow<()> + 'a,
) -> Result<MinimalResult, MinimalError> {
    let t = Instant::now();
    let mut result = solve_level(problem, settings, &mut observer)?;
    result.levels[0].seconds = t.elapsed().as_secs_f64();
    for level in 1..=settings.refinement_levels {
        if !result.converged || result.iterations >= settings.max_iterations {
            break;
        }
        let t = Instant::now();
        let fine = refine(level, &result)?;
        let offset = result.iterations;
        let level_settings = MinimalSettings {
            max_iterations: settings.max_iterations - offset,
            ..settings.clone()
        };
        let r = solve_level(
            &fine,
            &level_settings,
            |h: &IterationRecord, mesh: &SurfaceMesh, pos: &Positions| {
                let mut h = h.clone();
                h.iteration += offset;
                observer(&h, mesh, pos)
            },
        )?;
        let mut r = continue_result(&mut result, r);
        let mut levels = std::mem::take(&mut result.levels);
        let mut this = r.levels[0].clone();
        this.level = level;
        this.seconds = t.elapsed().as_secs_f64();
        levels.push(this);
        r.levels = levels;
        result = r;
    }
    Ok(result)
}

/// The problem on the uniform 1-to-4 refinement ([`subdivide`]) of `mesh`: coarse vertices keep
/// their positions and conditions, new vertices start at edge midpoints. A new vertex on a
/// boundary edge inherits the parents' condition: `Fixed` if both are fixed (at the midpoint —
/// right for straight boundary segments; curved boundaries need
/// [`Problem::refine_surface`](crate::problem::Problem::refine_surface)), the other one's if one
/// is fixed, the common one if they agree, else fixed at the midpoint; its position is projected
/// onto the condition's line or plane. Vertices on interior edges are free.
///
/// # Errors
/// [`MinimalError::Flip`] if the refined mesh is too large; as [`MinimalProblem::new`].
pub fn refine_midpoints(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
) -> Result<MinimalProblem, MinimalError> {
    let sub = subdivide(mesh).map_err(|e| MinimalError::Flip(e.to_string()))?;
    let positions = geometry::subdivide_positions(mesh, &sub, pos);
    let mut conds = conditions.to_vec();
    for e in mesh.edges() {
        let v = sub.edge_vertex[e];
        let mid = positions[v];
        let c = if mesh.is_boundary_edge(e) {
            let [a, b] = mesh.edge_vertices(e).map(|u| conditions[u.idx()]);
            edge_condition(a, b, mid)
        } else {
            Condition::Free
        };
        conds.push(c);
    }
    let mut positions = positions;
    for v in sub.mesh.vertices() {
        positions[v] = super::pinkall_polthier::project(&conds[v.idx()], positions[v]);
    }
    MinimalProblem::new(sub.mesh, positions, conds)
}

/// Rounds of (Pinkall–Polthier, flips, Newton) before [`solve_minimal`] gives up on a
/// connectivity that keeps changing.
const MAX_FLIP_ROUNDS: usize = 100;

/// A triangle angle below this (radians, 5°) on a surface whose connectivity is not Delaunay is
/// a *sliver* (see [`has_sliver`]).
const SLIVER_ANGLE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Flip-and-solve-on rounds per level after converging onto a sliver (see [`has_sliver`]).
const MAX_SLIVER_ROUNDS: usize = 3;

/// Whether a critical point is one the minimisation should not stop at: a triangle with an angle
/// below [`SLIVER_ANGLE`] on a connectivity that is not Delaunay (an edge whose opposite angles
/// exceed π by [`FLIP_CHECK_TOLERANCE`]). Newton can converge quadratically onto such a surface —
/// a vertex pressed onto the opposite edge of a triangle, whose area is then almost zero — without
/// crawling first, so the crawl check never flips it: without this check, 5 of 49 flip-heavy runs
/// (helicoids and Enneper disks refined twice, `benches/results/2026-12-20-flip-heavy.md`)
/// "converged" with smallest angles from 3.7° down to 0.0002°, at higher areas than after it.
fn has_sliver(mesh: &SurfaceMesh, pos: &Positions) -> bool {
    geometry::min_angle(mesh, pos).is_some_and(|a| a < SLIVER_ANGLE)
        && !geometry::is_delaunay(mesh, pos, FLIP_CHECK_TOLERANCE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::test_util;
    use faer::linalg::solvers::Solve;

    /// The area Hessian against central differences of the area gradient (eq. (3.3)).
    fn check_hessian(name: &str, mesh: &SurfaceMesh, pos: &Positions) {
        let h = area_hessian(mesh, pos).unwrap();
        let eps = 1e-6;
        let scale = geometry::mesh_size(mesh, pos);
        let mut worst = (0.0f64, 0, 0);
        for v in mesh.vertices() {
            for axis in 0..3 {
                let mut d = VertexData::filled(mesh.n_vertices(), DVec3::ZERO);
                d[v][axis] = 1.0;
                let hd = h.apply(&d);
                let (mut up, mut down) = (pos.clone(), pos.clone());
                up[v][axis] += eps * scale;
                down[v][axis] -= eps * scale;
                let (gu, gd) = (
                    geometry::area_gradient(mesh, &up),
                    geometry::area_gradient(mesh, &down),
                );
                for u in mesh.vertices() {
                    let fd = (gu[u] - gd[u]) / (2.0 * eps * scale);
                    let err = (fd - hd[u]).length();
                    if err > worst.0 {
                        worst = (err, v.idx(), u.idx());
                    }
                }
            }
        }
        assert!(
            worst.0 < 1e-6,
            "{name}: Hessian column of vertex {} differs from finite differences by {} at vertex {}",
            worst.1,
            worst.0,
            worst.2
        );
        // Symmetry of the stored blocks.
        for v in mesh.vertices() {
            for u in mesh.vertex_neighbors(v) {
                let (a, b) = (h.block(u, v).unwrap(), h.block(v, u).unwrap());
                assert!(
                    (a - b.transpose()).abs_diff_eq(DMat3::ZERO, 1e-12),
                    "{name}"
                );
            }
        }
    }

    #[test]
    fn by_face_scatters_in_face_order_and_stops_at_the_first_failed_face() {
        // Over three batches, every face is scattered once, in order.
        let n = 2 * FACE_BATCH + 17;
        let mut seen = Vec::new();
        by_face(n, |f| Some(3 * f + 1), |f, r| seen.push((f, *r))).unwrap();
        assert_eq!(seen, (0..n).map(|f| (f, 3 * f + 1)).collect::<Vec<_>>());
        // Faces after the failed one (in its batch and later ones) are not scattered.
        let bad = FACE_BATCH + 5;
        let mut last = None;
        let r = by_face(
            n,
            |f| (f != bad && f != bad + 1 && f != n - 1).then_some(f),
            |f, _| last = Some(f),
        );
        assert_eq!(r, Err(bad));
        assert_eq!(last, Some(bad - 1));
    }

    #[test]
    fn area_hessian_matches_finite_differences_of_the_gradient() {
        let (t, tp) = test_util::tetrahedron();
        check_hessian("tetrahedron", &t, &tp);
        let (g, gp) = test_util::grid(4, 3, 0.3, 0.3, 5);
        check_hessian("lifted grid", &g, &gp);
        let (o, op) = test_util::torus(6, 5, 0.1, 3);
        check_hessian("torus", &o, &op);
        let c = shapes::cylinder(&shapes::Cylinder {
            m: 6,
            n: 2,
            ..Default::default()
        })
        .unwrap();
        check_hessian("cylinder", &c.mesh, &c.positions);
    }

    /// The dense reduced Newton matrix Bᵀ(H + μ L⊗I)B in the system's frames, over all DOFs
    /// (normal block first, then the rest), for comparisons.
    fn dense_system(sys: &NewtonSystem, mu: f64) -> faer::Mat<f64> {
        let (nn, nr) = (sys.normal.n_dofs, sys.rest.n_dofs);
        let mut k = faer::Mat::<f64>::zeros(nn + nr, nn + nr);
        let p = sys.hessian.pattern.symbolic();
        let op = sys.operator(mu);
        // DOF list: (vertex, frame vector, global index).
        let mut dofs = Vec::new();
        for (block, base) in [(&sys.normal.k, 0), (&sys.rest.k, nn)] {
            let (first, offset) = if base == 0 {
                (&sys.normal.first, &sys.normal.offset)
            } else {
                (&sys.rest.first, &sys.rest.offset)
            };
            for v in 0..block.len() {
                for a in 0..block[v] {
                    dofs.push((v, first[v] + a, base + offset[v] + a));
                }
            }
        }
        for &(j, b, col) in &dofs {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                let y = op.block(s) * sys.basis[j][b];
                for &(_, a, row) in dofs.iter().filter(|d| d.0 == i) {
                    k[(row, col)] = sys.basis[i][a].dot(y);
                }
            }
        }
        k
    }

    /// The full step to a relative residual of 1e-13, which must converge.
    fn converged_full_step(
        sys: &NewtonSystem,
        g: &VertexData<DVec3>,
        mu: f64,
    ) -> VertexData<DVec3> {
        let FullStep::Direction {
            delta, converged, ..
        } = sys.full_step(g, mu, 1e-13, 500).unwrap()
        else {
            panic!("damped system is positive definite")
        };
        assert!(converged);
        delta
    }

    /// The components of `g` along every DOF, numbered as [`dense_system`] numbers them.
    fn dense_gradient(sys: &NewtonSystem, g: &VertexData<DVec3>) -> Vec<f64> {
        let nn = sys.normal.n_dofs;
        let mut b = vec![0.0; nn + sys.rest.n_dofs];
        sys.normal.gather(&sys.basis, g.as_slice(), &mut b[..nn]);
        sys.rest.gather(&sys.basis, g.as_slice(), &mut b[nn..]);
        b
    }

    /// The free vertices of the surface `a` moved along z by `amplitude` · sin 3x · y.
    fn bent(a: &Positions, conditions: &[Condition], amplitude: f64) -> Positions {
        a.as_slice()
            .iter()
            .zip(conditions)
            .map(|(p, c)| match c {
                Condition::Free => *p + DVec3::new(0.0, 0.0, amplitude * (3.0 * p.x).sin() * p.y),
                _ => *p,
            })
            .collect()
    }

    #[test]
    fn aligned_frames_diagonalise_the_tangential_part_of_each_diagonal_block() {
        let (mesh, a) = test_util::grid(6, 5, 0.2, 0.35, 3);
        let conditions = super::super::pinkall_polthier::boundary_fixed(&mesh, &a);
        let b = bent(&a, &conditions, 0.05);
        let mut sys = NewtonSystem::new(&mesh, &conditions, &b, NewtonOrdering::Auto).unwrap();
        sys.set_frames(&mesh, &b).unwrap();
        sys.linearise(&mesh, &b, 1).unwrap();
        let before = sys.basis.clone();
        sys.align_frames();
        let diag = sys.hessian.pattern.diagonal_slots();
        let mut turned = 0.0_f64;
        for v in 0..mesh.n_vertices() {
            let [n, t1, t2] = sys.basis[v];
            if !sys.free[v] {
                assert_eq!(sys.basis[v], before[v]);
                continue;
            }
            // The normal stays; the tangent pair stays orthonormal and right-handed.
            assert_eq!(n, before[v][0]);
            assert!((t1.length() - 1.0).abs() < 1e-14 && t1.dot(n).abs() < 1e-14);
            assert!((n.cross(t1) - t2).length() < 1e-14);
            let h = sys.hessian.blocks[diag[v] as usize];
            let (a, b, c) = (t1.dot(h * t1), t1.dot(h * t2), t2.dot(h * t2));
            assert!(b.abs() <= 1e-12 * (a.abs() + c.abs()), "{a} {b} {c}");
            assert!(a >= c, "T₁ along the larger eigenvalue: {a} < {c}");
            turned = turned.max(t1.cross(before[v][1]).length());
        }
        // The frames did turn (the old T₁ is not already an eigenvector).
        assert!(turned > 0.1, "{turned}");
    }

    #[test]
    fn the_principal_blocks_give_newtons_step_and_their_own_block_step() {
        let (mesh, a) = test_util::grid(6, 5, 0.2, 0.35, 3);
        let conditions = super::super::pinkall_polthier::boundary_fixed(&mesh, &a);
        let b = bent(&a, &conditions, 0.05);
        let mut sys = NewtonSystem::new(&mesh, &conditions, &b, NewtonOrdering::Auto).unwrap();
        let mu = 0.05;
        sys.set_frames(&mesh, &b).unwrap();
        sys.linearise(&mesh, &b, 1).unwrap();
        assert_eq!(sys.factor_principal(mu).unwrap(), Some(true));
        assert!(sys.principal_on);
        // The rest block was never needed.
        assert!(sys.rest_pending.is_some() && sys.rest.factor.is_none());
        let g = geometry::area_gradient(&mesh, &b);
        let delta = converged_full_step(&sys, &g, mu);
        // Newton's step, in the aligned frames (the step itself does not depend on them).
        let k = dense_system(&sys, mu);
        let (nn, nr) = (sys.normal.n_dofs, sys.rest.n_dofs);
        let rhs = dense_gradient(&sys, &g);
        let solve = |rows: &[usize]| {
            let m = faer::Mat::<f64>::from_fn(rows.len(), rows.len(), |i, j| k[(rows[i], rows[j])]);
            let x = m
                .partial_piv_lu()
                .solve(&faer::Mat::<f64>::from_fn(rows.len(), 1, |i, _| {
                    -rhs[rows[i]]
                }));
            let mut xs = vec![0.0; nn + nr];
            for (i, &r) in rows.iter().enumerate() {
                xs[r] = x[(i, 0)];
            }
            let mut d = vec![DVec3::ZERO; mesh.n_vertices()];
            sys.normal.scatter_add(&sys.basis, &xs[..nn], &mut d);
            sys.rest.scatter_add(&sys.basis, &xs[nn..], &mut d);
            d
        };
        let all: Vec<usize> = (0..nn + nr).collect();
        let exact = solve(&all);
        let scale = exact.iter().map(|d| d.length()).fold(0.0, f64::max);
        assert!(scale > 1e-3);
        for (d, e) in delta.as_slice().iter().zip(&exact) {
            assert!((*d - *e).length() < 1e-10 * scale, "{d} vs {e}");
        }
        // The block step solves the normal, the T₁ and the T₂ blocks each alone (the rest
        // block's DOFs alternate T₁, T₂ at each free vertex), in single precision.
        let normal: Vec<usize> = (0..nn).collect();
        let t1: Vec<usize> = (nn..nn + nr).step_by(2).collect();
        let t2: Vec<usize> = (nn + 1..nn + nr).step_by(2).collect();
        let parts = [solve(&normal), solve(&t1), solve(&t2)];
        let block = sys.block_step(&g).unwrap();
        let mut coupling = 0.0_f64;
        for (v, d) in block.as_slice().iter().enumerate() {
            let e: DVec3 = parts.iter().map(|p| p[v]).sum();
            assert!((*d - e).length() < 1e-4 * scale, "{d} vs {e}");
            coupling = coupling.max((*d - exact[v]).length());
        }
        // Not Newton's step: the blocks are coupled on this bumpy grid.
        assert!(coupling > 1e-3 * scale, "{coupling}");
    }

    #[test]
    fn a_kept_normal_factor_gives_the_newton_step_of_the_new_surface() {
        let (mesh, a) = test_util::grid(6, 5, 0.2, 0.35, 3);
        let conditions = super::super::pinkall_polthier::boundary_fixed(&mesh, &a);
        let mut sys = NewtonSystem::new(&mesh, &conditions, &a, NewtonOrdering::Auto).unwrap();
        let mu = 0.05;
        sys.set_frames(&mesh, &a).unwrap();
        sys.linearise_normal(&mesh, &a, 1).unwrap();
        assert!(sys.factor_normal_only(mu, true).unwrap());
        // A second surface: the interior bent out of the first.
        let b = bent(&a, &conditions, 0.05);
        sys.set_frames(&mesh, &b).unwrap();
        sys.linearise_normal(&mesh, &b, 2).unwrap();
        sys.linearise(&mesh, &b, 2).unwrap();
        let g = geometry::area_gradient(&mesh, &b);
        // The exact normal Newton step at the second surface.
        let nn = sys.normal.n_dofs;
        let k = dense_system(&sys, mu);
        let knn = faer::Mat::<f64>::from_fn(nn, nn, |i, j| k[(i, j)]);
        let mut rhs = vec![0.0; nn];
        sys.normal.gather(&sys.basis, g.as_slice(), &mut rhs);
        let x = knn
            .partial_piv_lu()
            .solve(&faer::Mat::<f64>::from_fn(nn, 1, |i, _| -rhs[i]));
        let mut exact = vec![DVec3::ZERO; mesh.n_vertices()];
        let xs: Vec<f64> = (0..nn).map(|i| x[(i, 0)]).collect();
        sys.normal.scatter_add(&sys.basis, &xs, &mut exact);
        let scale = exact.iter().map(|d| d.length()).fold(0.0, f64::max);
        assert!(scale > 1e-4, "{scale}");
        let error = |d: &VertexData<DVec3>| {
            d.as_slice()
                .iter()
                .zip(&exact)
                .map(|(d, e)| (*d - *e).length())
                .fold(0.0, f64::max)
                / scale
        };
        // Kept: the first surface's factor preconditions the second surface's matrix, which is
        // solved to the tolerance (several iterations), not just applied (the chord step).
        assert!(sys.factor_normal_only(mu, false).unwrap());
        let chord = sys.normal_step(&g).unwrap();
        assert!(
            error(&chord) > 1e-4,
            "the kept factor is the first surface's"
        );
        let (kept, kept_iterations) = sys.normal_newton_step(&g, 1e-13).unwrap().unwrap();
        assert!(error(&kept) < 1e-9, "{}", error(&kept));
        // Refactored: the same step from the second surface's own factor.
        assert!(sys.factor_normal_only(mu, true).unwrap());
        let (fresh, iterations) = sys.normal_newton_step(&g, 1e-13).unwrap().unwrap();
        assert!(error(&fresh) < 1e-9, "{}", error(&fresh));
        // Its own factor needs only the refinement of single precision; the kept one more.
        assert!(
            kept_iterations > iterations,
            "{kept_iterations} vs {iterations}"
        );
    }

    #[test]
    fn the_gradient_splits_orthogonally_along_the_frames_of_another_surface() {
        // The chord rounds choose their next step by the gradient's normal and tangential
        // 2-norms along the frames of the surface being corrected, not the system's own.
        let (mesh, a) = test_util::grid(6, 5, 0.2, 0.35, 3);
        let conditions = super::super::pinkall_polthier::boundary_fixed(&mesh, &a);
        let mut sys = NewtonSystem::new(&mesh, &conditions, &a, NewtonOrdering::Auto).unwrap();
        sys.set_frames(&mesh, &a).unwrap();
        let own = sys.basis.clone();
        let b = bent(&a, &conditions, 0.3);
        let frames = sys.frames_at(&mesh, &b).unwrap();
        assert_eq!(sys.basis, own, "frames_at leaves the system's frames");
        let g = geometry::area_gradient(&mesh, &b);
        let (normal, rest) = sys.split_norms_in(&frames, &g);
        let normals = vertex_normals(&mesh, &b).unwrap();
        let (mut total, mut along) = (0.0, 0.0);
        for ((gv, nv), c) in g.as_slice().iter().zip(normals.as_slice()).zip(&conditions) {
            if *c == Condition::Free {
                total += gv.length_squared();
                along += gv.dot(*nv).powi(2);
            }
        }
        // Pythagoras in orthonormal frames, the normal part along the vertex normals of b.
        assert!(total > 1e-6, "{total}");
        assert!((normal * normal + rest * rest - total).abs() < 1e-12 * total);
        assert!((normal * normal - along).abs() < 1e-12 * total);
        // Along a's frames the same gradient splits otherwise (the surface was bent).
        let (normal_a, _) = sys.split_norms(&g);
        assert!(
            (normal_a - normal).abs() > 1e-3 * normal,
            "{normal_a} vs {normal}"
        );
    }

    #[test]
    fn the_tangential_analysis_expanded_from_the_normal_one_is_its_own_renumbering() {
        // With every constrained vertex fixed, the tangential block (two DOFs per free vertex)
        // is analysed by expanding the normal block's renumbered pattern: the same pattern,
        // entry positions, row numbering and split as renumbering its own pattern.
        let (mesh, pos) = test_util::grid(11, 9, 0.2, 0.35, 5);
        let mut conditions = super::super::pinkall_polthier::boundary_fixed(&mesh, &pos);
        let pattern = P1Pattern::new(&mesh);
        let vertices = pattern.symbolic();
        let cut = dissection(vertices, pos.as_slice()).unwrap();
        let per_free = |conditions: &[Condition], m: usize| -> Vec<usize> {
            conditions
                .iter()
                .map(|c| if *c == Condition::Free { m } else { 0 })
                .collect()
        };
        let (one, two) = (per_free(&conditions, 1), per_free(&conditions, 2));
        let n = mesh.n_vertices();
        let split = Some(LEVEL_SPLIT_MIN_DOFS);
        let normal = Block::<f32>::new(vertices, vec![0; n], one, Some(&cut), split).unwrap();
        let expanded = normal
            .expansion(&two, 2, Some(&cut))
            .expect("a normal block split at the cut")
            .analyse(vertices)
            .unwrap()
            .expect("a usable expanded split");
        let mut rest = Block::<f32>::new(vertices, vec![1; n], two, Some(&cut), split).unwrap();
        let own = rest.symbolic.get().unwrap().unwrap();
        assert!(own.symbolic.separator().is_some_and(|s| s > 0));
        assert_eq!(expanded.symbolic.separator(), own.symbolic.separator());
        assert_eq!(expanded.pattern.col_ptr(), own.pattern.col_ptr());
        assert_eq!(expanded.pattern.row_idx(), own.pattern.row_idx());
        assert_eq!(expanded.new_of, own.new_of);
        assert_eq!(expanded.dest, own.dest);
        // A vertex sliding in a plane has tangential DOFs but no normal one: no expansion.
        let v = conditions
            .iter()
            .position(|c| *c != Condition::Free)
            .unwrap();
        conditions[v] = Condition::InPlane {
            point: pos.as_slice()[v],
            normal: DVec3::Z,
        };
        let rest_k: Vec<usize> = conditions
            .iter()
            .map(|c| match c {
                Condition::Free => 2,
                c => tangent_basis(c).0,
            })
            .collect();
        assert!(normal.expansion(&rest_k, 2, Some(&cut)).is_none());
        // Nor without the dissection that ordered the normal block.
        assert!(normal
            .expansion(&per_free(&conditions, 2), 2, None)
            .is_none());
    }

    #[test]
    fn block_preconditioned_full_step_is_the_exact_newton_step() {
        // Conjugate gradients with the two blocks as preconditioner, to a tight tolerance, give
        // the solution of the whole reduced system; the normal step solves the normal block.
        // With AMD the normal block is split across a level structure, with nested dissection at
        // the dissection's first cut.
        for ordering in [NewtonOrdering::Auto, NewtonOrdering::NestedDissection] {
            check_full_step(ordering);
        }
    }

    fn check_full_step(ordering: NewtonOrdering) {
        let (mesh, pos) = test_util::grid(5, 4, 0.2, 0.35, 7);
        let conditions = super::super::pinkall_polthier::boundary_fixed(&mesh, &pos);
        let mut sys = NewtonSystem::new(&mesh, &conditions, &pos, ordering).unwrap();
        sys.linearise(&mesh, &pos, 1).unwrap();
        sys.set_frames(&mesh, &pos).unwrap();
        let mu = 0.05;
        assert!(sys.factor(mu, true, true).unwrap());
        // The normal block is split across a separator (the split thresholds are minimal here),
        // and so is the rest block.
        let separator = sys.normal.separator();
        assert!(separator.is_some_and(|s| s > 0), "separator {separator:?}");
        let rest_separator = sys.rest.separator();
        assert!(rest_separator.is_some_and(|s| s > 0), "{rest_separator:?}");
        if ordering == NewtonOrdering::NestedDissection {
            let cut = dissection(P1Pattern::new(&mesh).symbolic(), pos.as_slice()).unwrap();
            let (_, sizes) = cut.unknowns(&sys.normal.offset, &sys.normal.k);
            assert_eq!(separator, Some(sizes[2]));
        }
        let g = geometry::area_gradient(&mesh, &pos);
        let delta = converged_full_step(&sys, &g, mu);
        let k = dense_system(&sys, mu);
        let (nn, nr) = (sys.normal.n_dofs, sys.rest.n_dofs);
        let mut rhs = faer::Mat::<f64>::zeros(nn + nr, 1);
        let b = dense_gradient(&sys, &g);
        for (i, x) in b.iter().enumerate() {
            rhs[(i, 0)] = -x;
        }
        let x = k.partial_piv_lu().solve(&rhs);
        let mut exact = vec![DVec3::ZERO; mesh.n_vertices()];
        let xs: Vec<f64> = (0..nn + nr).map(|i| x[(i, 0)]).collect();
        sys.normal.scatter_add(&sys.basis, &xs[..nn], &mut exact);
        sys.rest.scatter_add(&sys.basis, &xs[nn..], &mut exact);
        let scale = exact.iter().map(|d| d.length()).fold(0.0, f64::max);
        assert!(scale > 1e-3);
        for (d, e) in delta.as_slice().iter().zip(&exact) {
            assert!((*d - *e).length() < 1e-10 * scale, "{d} vs {e}");
        }
        // The normal Newton step solves the normal block alone, refined to double precision
        // from the single-precision factor; the normal chord step is that factor's solve.
        let (normal, _) = sys.normal_newton_step(&g, 1e-14).unwrap().unwrap();
        let chord = sys.normal_step(&g).unwrap();
        let knn = faer::Mat::<f64>::from_fn(nn, nn, |i, j| k[(i, j)]);
        let xn = knn
            .partial_piv_lu()
            .solve(&faer::Mat::<f64>::from_fn(nn, 1, |i, _| rhs[(i, 0)]));
        let mut exact_n = vec![DVec3::ZERO; mesh.n_vertices()];
        let xs: Vec<f64> = (0..nn).map(|i| xn[(i, 0)]).collect();
        sys.normal.scatter_add(&sys.basis, &xs, &mut exact_n);
        let mut chord_error = 0.0_f64;
        for (v, (d, e)) in normal.as_slice().iter().zip(&exact_n).enumerate() {
            assert!((*d - *e).length() < 1e-10 * scale, "{d} vs {e}");
            chord_error = chord_error.max((chord.as_slice()[v] - *e).length());
            // A normal step moves each free vertex along its own normal only.
            assert!(d.cross(sys.basis[v][0]).length() < 1e-14 * scale.max(1.0));
        }
        // Single precision: accurate to ~1e-5 here, not to double precision.
        assert!(chord_error < 1e-4 * scale, "{chord_error}");
        assert!(chord_error > 1e-12 * scale, "{chord_error}");
        // The block-Jacobi step solves each diagonal block alone (the rest block in single
        // precision), so it keeps the normal step and adds the tangential block's solve.
        let krr = faer::Mat::<f64>::from_fn(nr, nr, |i, j| k[(nn + i, nn + j)]);
        let xr = krr
            .partial_piv_lu()
            .solve(&faer::Mat::<f64>::from_fn(nr, 1, |i, _| rhs[(nn + i, 0)]));
        let xs: Vec<f64> = (0..nr).map(|i| xr[(i, 0)]).collect();
        let mut exact_b = exact_n;
        sys.rest.scatter_add(&sys.basis, &xs, &mut exact_b);
        let block = sys.block_step(&g).unwrap();
        let mut tangential = 0.0_f64;
        let mut coupling = 0.0_f64;
        for (v, (d, e)) in block.as_slice().iter().zip(&exact_b).enumerate() {
            assert!((*d - *e).length() < 1e-4 * scale, "{d} vs {e}");
            tangential = tangential.max((*d - d.dot(sys.basis[v][0]) * sys.basis[v][0]).length());
            coupling = coupling.max((*d - exact[v]).length());
        }
        assert!(tangential > 1e-3 * scale, "tangential part {tangential}");
        // It is not the Newton step: the blocks are coupled on this bumpy grid.
        assert!(coupling > 1e-3 * scale, "{coupling}");
    }

    #[test]
    fn cg_tolerance_keeps_quadratic_convergence_and_stops_at_the_target() {
        // Far from the target: the ratio itself (η r is then r², Newton's own error order).
        assert_eq!(cg_tolerance(1e-4, 1e-10), 1e-4);
        // Near the target: only as tight as needed for η r ≤ tol / 10.
        assert!((cg_tolerance(1e-9, 1e-10) - 1e-2).abs() < 1e-18);
        assert!((cg_tolerance(1e-6, 1e-10) - 1e-5).abs() < 1e-18);
        assert_eq!(cg_tolerance(0.5, 1e-10), 1e-2);
    }

    #[test]
    fn directional_fill_matches_the_projected_blocks() {
        // a_iᵀ H_ij a_j computed per triangle equals the 3×3 blocks projected, slot by slot.
        let (mesh, pos) = test_util::torus(7, 5, 0.15, 4);
        let h = area_hessian(&mesh, &pos).unwrap();
        let dir: Vec<DVec3> = (0..mesh.n_vertices())
            .map(|v| DVec3::new(1.0, v as f64 * 0.37, -0.5 + (v % 3) as f64).normalize())
            .collect();
        let mut out = vec![0.0; h.pattern.nnz()];
        h.fill_directional(&mesh, &pos, &dir, &mut out).unwrap();
        let projected = h.directional(&dir);
        let p = h.pattern.symbolic();
        let mut worst: f64 = 0.0;
        for j in 0..p.ncols() {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                let exact = dir[i].dot(h.blocks[s] * dir[j]);
                assert_eq!(projected[s], exact);
                worst = worst.max((out[s] - exact).abs());
            }
        }
        assert!(worst < 1e-13, "{worst}");
    }

    #[test]
    fn hessian_of_a_planar_mesh_has_no_in_plane_out_of_plane_coupling() {
        // Area is even in z about a plane, so ∂²A/∂x∂z = ∂²A/∂y∂z = 0 there.
        let (g, gp) = test_util::grid(4, 4, 0.3, 0.0, 2);
        let h = area_hessian(&g, &gp).unwrap();
        for v in g.vertices() {
            for u in g.vertex_neighbors(v) {
                let b = h.block(u, v).unwrap();
                for (r, c) in [(0, 2), (1, 2), (2, 0), (2, 1)] {
                    assert!(b.col(c)[r].abs() < 1e-14);
                }
            }
        }
        let far = h.block(crate::mesh::VertexId(0), crate::mesh::VertexId(24));
        assert!(far.is_none());
    }

    #[test]
    fn a_background_analysis_does_not_wait_for_a_busy_pool() {
        // The rest block's split analysis runs on its own thread; its first factorisation waits
        // for it from inside a rayon job. With every worker of the global pool in such a wait
        // (one Newton system per worker, as concurrent solves or `RAYON_NUM_THREADS=1` give), an
        // analysis that needed the global pool would never finish. Run under a deadline.
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            rayon::broadcast(|_| check_full_step(NewtonOrdering::NestedDissection));
            tx.send(()).unwrap();
        });
        rx.recv_timeout(std::time::Duration::from_secs(60))
            .expect("the Newton system's factorisation in a one-thread pool did not finish");
    }

    #[test]
    fn the_vertex_pattern_built_ahead_is_the_meshs_and_only_for_its_connectivity() {
        let (mesh, pos) = test_util::grid(5, 4, 0.2, 0.35, 7);
        let problem = MinimalProblem::fixed_boundary(mesh.clone(), pos).unwrap();
        let settings = MinimalSettings::default();
        let mut run = Run::start(&problem, &settings).unwrap();
        assert!(run.take_vertex_pattern().is_none());
        let mut run = Run::start_with(&problem, &settings, true).unwrap();
        let ahead = run.take_vertex_pattern().expect("built ahead");
        let own = P1Pattern::new(&mesh);
        let (a, b) = (ahead.symbolic(), own.symbolic());
        assert_eq!(a.col_ptr(), b.col_ptr());
        assert_eq!(a.row_idx(), b.row_idx());
        assert_eq!(ahead.halfedge_slots(), own.halfedge_slots());
        // Taken once; and not handed to a phase on another connectivity (a flip, an opening).
        assert!(run.take_vertex_pattern().is_none());
        let mut run = Run::start_with(&problem, &settings, true).unwrap();
        run.mesh = Arc::new((*run.mesh).clone());
        assert!(run.take_vertex_pattern().is_none());
    }

    #[test]
    fn a_failed_full_step_is_corrected_before_it_is_shortened() {
        // The mechanism of the second-order correction in `line_search`, with synthetic
        // corrections: steepest descent on a bumpy grid, long enough that t = 1 raises the area
        // and t = 1/2 is the first step that passes the Armijo test.
        let (mesh, pos) = test_util::grid(5, 4, 0.2, 0.35, 7);
        let problem = MinimalProblem::fixed_boundary(mesh.clone(), pos).unwrap();
        let settings = MinimalSettings::default();
        let run = Run::start(&problem, &settings).unwrap();
        let descent = |c: f64| -> VertexData<DVec3> {
            run.gradient
                .as_slice()
                .iter()
                .zip(&problem.conditions)
                .map(|(g, cond)| match cond {
                    Condition::Free => -c * *g,
                    _ => DVec3::ZERO,
                })
                .collect()
        };
        let t_of = |delta: &VertexData<DVec3>| line_search(&run, &mesh, &run.gradient, delta, None);
        let mut c = 1.0;
        while t_of(&descent(c)).unwrap().unwrap().1 == 1.0 {
            c *= 2.0;
            assert!(c < 1e6, "no overshooting step");
        }
        let delta = descent(c);
        let (plain, t) = t_of(&delta).unwrap().unwrap();
        assert_eq!(t, 0.5, "c = {c}");
        // A correction that takes the step back by half is accepted at t = 1: the same surface.
        let halve = |_: &Positions| -> Result<VertexData<DVec3>, MinimalError> {
            Ok(delta.as_slice().iter().map(|d| -0.5 * *d).collect())
        };
        let (corrected, t) = line_search(&run, &mesh, &run.gradient, &delta, Some(&halve))
            .unwrap()
            .unwrap();
        assert_eq!(t, 1.0);
        for (a, b) in corrected.as_slice().iter().zip(plain.as_slice()) {
            assert!((*a - *b).length() < 1e-15, "{a} vs {b}");
        }
        // One that makes it worse is dropped, and the step backtracks as without it.
        let double =
            |_: &Positions| -> Result<VertexData<DVec3>, MinimalError> { Ok(delta.clone()) };
        let (worse, t) = line_search(&run, &mesh, &run.gradient, &delta, Some(&double))
            .unwrap()
            .unwrap();
        assert_eq!(t, 0.5);
        assert_eq!(worse.as_slice(), plain.as_slice());
    }

    #[test]
    fn progress_stalls_after_the_stall_count_without_halving_and_restarts_when_it_halves() {
        let mut p = Progress::new(1.0);
        // Rises and falls above half of 1 never restart the count.
        for k in 1..STALL_ITERATIONS {
            let ratio = if k % 2 == 0 { 3.0 } else { 0.51 };
            assert!(!p.stalled_after(ratio), "{k}");
        }
        assert!(p.stalled_after(0.9));
        // Halving restarts it from the new ratio: 0.5 of 1, then 0.25 of that.
        let mut p = Progress::new(1.0);
        for _ in 0..STALL_ITERATIONS - 1 {
            assert!(!p.stalled_after(0.8));
        }
        assert!(!p.stalled_after(0.5));
        for _ in 0..STALL_ITERATIONS - 1 {
            assert!(!p.stalled_after(0.26));
        }
        assert!(p.stalled_after(0.3));
        assert!(!Progress::new(1.0).stalled_after(0.2));
    }

    #[test]
    fn degenerate_hessian_is_an_error() {
        let (g, mut gp) = test_util::grid(2, 2, 0.0, 0.0, 1);
        let [a, b, _] = g.face_vertices(crate::mesh::FaceId(0));
        gp[a] = gp[b];
        assert!(matches!(
            area_hessian(&g, &gp),
            Err(MinimalError::Fem(
                crate::fem::FemError::DegenerateFace { .. }
            ))
        ));
    }
}
