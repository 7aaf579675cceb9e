//! The second variation of discrete area at a critical surface and its Morse index (Polthier
//! §3.3–3.5: a discrete minimal surface is a critical point of the area, Definition 46; its
//! stability is the sign of the area's second variation under the boundary conditions).
//!
//! **Tangential directions.** The discrete area is not invariant under reparametrisation: moving a
//! vertex within the surface changes the area at second order, with either sign, so the full
//! Hessian [`area_hessian`](super::area_hessian) restricted to the free vertices has eigenvalues
//! near zero of both signs that say nothing about stability (on a flat mesh they are exactly
//! zero). plateau therefore restricts the second variation to *normal* variations
//! $x_i + t\,\varphi_i N_i$ with the area-weighted vertex normals $N_i$ ([`vertex_normals`]):
//! the normal Hessian
//! $$(H_N)_{ij} = N_i^\top\,\frac{\partial^2 \operatorname{area}}{\partial x_i\,\partial x_j}\,N_j,
//! \qquad i, j \text{ free},$$
//! one degree of freedom per free vertex. At a critical point the gradient term of the second
//! derivative along such a path vanishes (the area gradient is zero at free vertices,
//! Corollary 48), so $\varphi^\top H_N\varphi$ is the exact second derivative of the discrete area
//! along it. It is the discrete counterpart of the smooth second variation
//! $\int|\nabla\varphi|^2 - |A|^2\varphi^2$: on a planar mesh $H_N$ *equals* the P1 stiffness matrix
//! (eq. (2.7)) restricted to the free vertices, since the area of the graph of $t\varphi$ over
//! a flat triangle is $\int\sqrt{1 + t^2|\nabla\varphi|^2}$. The generalised problem
//! $H_N u = \lambda M u$ with the lumped (barycentric) mass $M$ then approximates the Jacobi
//! operator $-\Delta - |A|^2$ with Dirichlet conditions, so its eigenvalues have units of
//! 1/length² and converge under refinement (on the unit disk, to $j_{0,1}^2 \approx 5.783$).
//!
//! **Boundary conditions** (Definition 47). A vertex is varied along the part of its normal
//! that its condition admits, $P_i N_i/|P_i N_i|$ with $P_i$ the projector onto the admissible
//! directions: $N_i$ itself at a free vertex, nothing at a fixed one, the projection onto the
//! plane at a vertex free in a mirror plane, onto the line at a vertex sliding along a line.
//! Each such path $x_i + t\,\varphi_i P_iN_i/|P_iN_i|$ stays admissible, and at a critical point
//! the admissible part of the gradient vanishes, so the quadratic form is again the exact second
//! derivative of the discrete area along it. Where the admitted part is short,
//! $|P_i N_i| < \tfrac12$ — a straight boundary line lying in the surface, along which the
//! vertices can only slide tangentially — the vertex is *held* ($\varphi_i = 0$), as the smooth
//! normal variations vanish on such a line. A surface meeting its mirror plane orthogonally
//! (the free-boundary condition) has $|P_iN_i| \approx 1$ there: the variation is the normal
//! one, and by symmetry the spectrum with the plane condition is exactly the part of the
//! reflected surface's spectrum that is even under the reflection (Neumann), the one with the
//! boundary fixed its odd part (Dirichlet).
//!
//! **Constant mean curvature.** A surface critical for the area under a volume constraint,
//! $\nabla\operatorname{area} = \lambda\nabla\operatorname{vol}_c$ at the admissible vertices
//! (Polthier §3.2, eq. (3.5); λ = 2H), is stable when the second variation of
//! $\operatorname{area} - \lambda\operatorname{vol}_c$ is positive on the variations that keep the
//! volume to first order, $\sum_i\varphi_i\,d_i\cdot\nabla_i\operatorname{vol}_c = 0$
//! (Barbosa–do Carmo). With [`IndexOptions::volume`] the quadratic form is
//! $H_N - \lambda V_N$, $V_N$ the exact volume Hessian along the
//! same directions, restricted to that hyperplane; it is again the exact second derivative of the
//! Lagrangian along each path, and on a round sphere its eigenvalues tend to
//! $(l(l+1) - 2)/R^2$, $l \ge 2$, at second order.
//!
//! **Translations.** Where every condition admits a translation t (a closed surface, a surface
//! free on parallel planes), area and volume are invariant under it, and its normal part
//! $\varphi_i = d_i\cdot t$ is a null direction of the smooth second variation; the discrete one
//! is only near zero, of either sign, and would make the index ambiguous. Such translations are
//! excluded: the variations are restricted to $\langle\varphi, d\cdot t\rangle_M = 0$ as well
//! (`excluded_translations`). Rotations are not excluded: their normal parts vanish on surfaces of
//! revolution about the axis, such as spheres.
//!
//! **Index.** The Morse index is the number of negative eigenvalues of $H_N$, read off an
//! $LDL^\top$ factorisation by Sylvester's law of inertia, less the negative eigenvalues of the
//! k×k matrix $S = C^\top H_N^{-1} C$ of the k constraints (Haynsworth's inertia formula, see
//! [`crate::linalg::eigen`]); the lowest eigenvalues are computed by the shift-invert eigensolver,
//! restricted to the constraints, with a shift below the spectrum found by bisection on Cholesky
//! factorisations of $H_N - \sigma M$ (a factorisation succeeds exactly when σ lies below the
//! smallest eigenvalue). When the $LDL^\top$ factorisation shows $H_N$ positive definite, the
//! bracket is [0, the Rayleigh quotient after 12 inverse iterations with that factorisation]
//! and its first try just below the top usually ends it: on the converged catenoids of 50k and
//! 200k vertices `plateau index` took 0.95 and 5.6 s against 1.27 and 8.3 s (medians of 3),
//! with 1 Cholesky factorisation for the shift instead of 12
//! (`benches/results/2026-12-24-index-shift.md`).
//!
//! **One ordering, two threads.** $H_N$ is assembled from the per-triangle directional second
//! derivatives (without the 3×3 blocks of [`area_hessian`](super::area_hessian)), and all its
//! factorisations — the $LDL^\top$ of $H_N$, the Cholesky factorisations of the shift search,
//! the eigensolver's of $H_N - \sigma M$ — share one analysis: from
//! [`EigenOptions::split_min`] varied vertices on, the first cut of a geometric nested
//! dissection of the varied vertices splits each into two halves factored and solved on two
//! threads (`linalg::split`, `linalg::split_ldlt`), the halves in the dissection's order. On the
//! converged 200k-vertex catenoid `plateau index` took 3.01 against 4.02 s and 447 against
//! 600 MB, on the 50k one 0.72 against 0.88 s (medians of 5 alternating runs,
//! `benches/results/2026-12-24-index-one-ordering.md`); with the eigensolver's inertia
//! certificate of completeness ([`crate::linalg::eigen`]) 2.69 s at 200k.

use std::sync::Arc;

use faer::sparse::{SparseColMat, SymbolicSparseColMat};

use super::mean_curvature::{check_positions, vertex_normals};
use super::newton::{degenerate_face, fill_directional};
use super::pinkall_polthier::{admissible_translations, boundary_fixed, free_gradient_norm};
use super::MinimalError;
use crate::fem::{p1_mass_lumped, P1Pattern};
use crate::geometry::symmetry::{mean_edge_length, Line, Plane};
use crate::geometry::{self, Positions};
use crate::linalg::eigen::{
    eigs_shift_invert_on, orthonormal_constraints, Bordered, ShiftAnalysis, ShiftedFactor,
};
use crate::linalg::{Condition, EigenOptions, Mass, ShiftFactorization, SolveError};
use crate::mesh::{SurfaceMesh, VertexId};

/// Settings of [`morse_index`].
#[derive(Clone, Debug, PartialEq)]
pub struct IndexOptions {
    /// How many of the lowest eigenvalues of $H_N u = \lambda M u$ to report (≥ 1; fewer when
    /// there are fewer varied vertices).
    pub k: usize,
    /// The boundary conditions of Definition 47, one per vertex (the solver's
    /// [`MinimalProblem::conditions`](super::MinimalProblem)); `None` fixes the boundary
    /// vertices and leaves the others free (the Plateau problem's condition). See the module
    /// docs for the variation each condition admits.
    pub conditions: Option<Vec<Condition>>,
    /// A volume constraint: the index of a constant-mean-curvature surface among
    /// volume-preserving variations (module docs); `None`: of the area.
    pub volume: Option<VolumeConstraint>,
    /// Backward error of the reported eigenpairs (see [`crate::linalg::eigen`]).
    pub tolerance: f64,
}

impl Default for IndexOptions {
    /// Six eigenvalues, boundary fixed, no volume constraint, backward error 1e-10.
    fn default() -> Self {
        IndexOptions {
            k: 6,
            conditions: None,
            volume: None,
            tolerance: 1e-10,
        }
    }
}

/// The volume constraint of [`IndexOptions`]: the surface is critical for
/// $\operatorname{area} - \lambda\operatorname{vol}_c$ (Polthier §3.2, eq. (3.5)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeConstraint {
    /// The Lagrange multiplier λ of $\nabla\operatorname{area} = \lambda\nabla\operatorname{vol}$
    /// (2H; 2/R on a sphere of radius R); `None`: the least-squares value at the surface
    /// ([`volume_multiplier`](super::volume_multiplier)).
    pub multiplier: Option<f64>,
    /// The apex c of the volume cone (irrelevant for a closed surface).
    pub reference: geometry::DVec3,
}

/// The Morse index of a discrete critical surface under its boundary conditions (module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MorseIndex {
    /// Number of negative eigenvalues of the normal Hessian $H_N$ on the varied vertices.
    pub index: usize,
    /// The lowest eigenvalues of $H_N u = \lambda M u$ (lumped mass), ascending; units
    /// 1/length².
    pub lowest: Vec<f64>,
    /// Backward error of each reported eigenpair.
    pub residuals: Vec<f64>,
    /// Number of varied vertices (the dimension of $H_N$): free ones, and constrained ones
    /// whose condition admits a normal variation (module docs).
    pub free_vertices: usize,
    /// Number of constrained, unfixed vertices held because their condition admits only
    /// tangential motion ($|P_iN_i| < \tfrac12$, module docs): e.g. vertices sliding along a
    /// straight boundary line of the surface.
    pub held_vertices: usize,
    /// $\min|D_{ii}|/\max|D_{ii}|$ of the $LDL^\top$ factorisation the index was read from
    /// (split across a separator, its halves' pivots and the eigenvalues of the separator's
    /// Bunch–Kaufman pivots): a tiny value means a nearly zero eigenvalue (a degenerate critical
    /// point). Its value depends on the elimination order.
    pub pivot_ratio: f64,
    /// The multiplier λ used under a volume constraint (`None` without one).
    pub multiplier: Option<f64>,
    /// Number of translations the conditions admit (3 for a closed surface, 0 once a vertex is
    /// fixed): symmetries of area and volume whose normal parts are near-null directions of
    /// either sign, excluded from the variations (module docs).
    pub excluded_translations: usize,
    /// Largest norm of the admissible part of the area gradient (Polthier eq. (3.3)) over the
    /// unfixed vertices, the solver's convergence measure (under a volume constraint, of
    /// $\nabla\operatorname{area} - \lambda\nabla\operatorname{vol}$): the surface is critical
    /// when this is at round-off level, and only then is the index meaningful.
    pub max_free_gradient: f64,
}

/// The normal Hessian $H_N$ of the discrete area on the `free` vertices (module docs): its lower
/// triangle, with the diagonal always stored, in the order of `free`. Shape |free|×|free|.
///
/// # Errors
/// [`MinimalError::DimensionMismatch`] / [`MinimalError::NonFinite`] for bad positions,
/// [`MinimalError::Fem`] for a face of zero area, [`MinimalError::InvalidSetting`] if a free
/// vertex has no defined normal (it belongs to no triangle, or its normals cancel) or appears
/// twice or out of range.
pub fn normal_area_hessian(
    mesh: &SurfaceMesh,
    pos: &Positions,
    free: &[VertexId],
) -> Result<SparseColMat<usize, f64>, MinimalError> {
    check_positions(mesh, pos)?;
    let normals = vertex_normals(mesh, pos)?;
    let mut directions = Vec::with_capacity(free.len());
    for &v in free {
        if v.idx() >= mesh.n_vertices() {
            return Err(invalid_vertex(
                v,
                "must be a vertex of the mesh, listed once",
            ));
        }
        if normals[v] == geometry::DVec3::ZERO {
            return Err(no_normal(v));
        }
        directions.push(normals[v]);
    }
    directional_area_hessian(mesh, pos, free, &directions)
}

fn invalid_vertex(v: VertexId, reason: &'static str) -> MinimalError {
    MinimalError::InvalidSetting {
        name: "free vertex",
        value: v.idx() as f64,
        reason,
    }
}

fn no_normal(v: VertexId) -> MinimalError {
    invalid_vertex(
        v,
        "has no vertex normal (belongs to no triangle, or its normals cancel)",
    )
}

/// $d_i^\top\,\partial^2\operatorname{area}/\partial x_i\partial x_j\,d_j$ on the `free`
/// vertices with one direction $d_i$ each (lower triangle and diagonal, in the order of `free`).
fn directional_area_hessian(
    mesh: &SurfaceMesh,
    pos: &Positions,
    free: &[VertexId],
    directions: &[geometry::DVec3],
) -> Result<SparseColMat<usize, f64>, MinimalError> {
    let n = mesh.n_vertices();
    let mut seen = vec![false; n];
    for &v in free {
        if v.idx() >= n || std::mem::replace(&mut seen[v.idx()], true) {
            return Err(invalid_vertex(
                v,
                "must be a vertex of the mesh, listed once",
            ));
        }
    }
    check_positions(mesh, pos)?;
    let pattern = P1Pattern::new(mesh);
    let dir = vertex_directions(n, free, directions);
    let mut values = vec![0.0; pattern.nnz()];
    fill_directional(&pattern, mesh, pos, &dir, &mut values)
        .map_err(|f| degenerate_face(mesh, pos, f))?;
    Ok(restrict(&pattern, &values, free))
}

/// `directions[c]` at vertex `free[c]`, zero at the other vertices.
fn vertex_directions(
    n: usize,
    free: &[VertexId],
    directions: &[geometry::DVec3],
) -> Vec<geometry::DVec3> {
    let mut dir = vec![geometry::DVec3::ZERO; n];
    for (&v, &d) in free.iter().zip(directions) {
        dir[v.idx()] = d;
    }
    dir
}

/// The rows and columns of the `free` vertices (distinct, in range) of a matrix with `values`
/// on the P1 `pattern`, as the lower triangle and diagonal of a |free|×|free| matrix in the
/// order of `free`. Every neighbour's slot is kept, zero or not, so that two matrices on the
/// same vertices share one pattern.
fn restrict(pattern: &P1Pattern, values: &[f64], free: &[VertexId]) -> SparseColMat<usize, f64> {
    let p = pattern.symbolic();
    let mut slot = vec![usize::MAX; p.nrows()];
    for (c, &v) in free.iter().enumerate() {
        slot[v.idx()] = c;
    }
    let mut col_ptr = vec![0usize];
    let mut row_idx = Vec::new();
    let mut out = Vec::new();
    let mut column: Vec<(usize, f64)> = Vec::new();
    for (cj, &vj) in free.iter().enumerate() {
        column.clear();
        for (s, &vi) in p.col_range(vj.idx()).zip(p.row_idx_of_col_raw(vj.idx())) {
            let ci = slot[vi];
            if ci != usize::MAX && ci >= cj {
                column.push((ci, values[s]));
            }
        }
        column.sort_unstable_by_key(|e| e.0);
        for &(i, v) in &column {
            row_idx.push(i);
            out.push(v);
        }
        col_ptr.push(row_idx.len());
    }
    let m = free.len();
    let symbolic = SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, out)
}

/// Below this length of the admitted part $P_iN_i$ of a constrained vertex's unit normal the
/// vertex is held (module docs): 0 for a line in the surface, ≈ 1 for a mirror plane met
/// orthogonally.
const HELD_BELOW: f64 = 0.5;

/// The direction along which a vertex with condition `c` and unit normal `n` is varied: $P n/|Pn|$
/// (module docs); `None` for a fixed vertex and a held one.
fn variation_direction(c: &Condition, n: geometry::DVec3) -> Option<geometry::DVec3> {
    let admitted = match *c {
        Condition::Free => return Some(n),
        Condition::Fixed(_) => return None,
        Condition::OnLine { direction, .. } => {
            let d = direction.normalize();
            d * n.dot(d)
        }
        Condition::InPlane { normal, .. } => {
            let m = normal.normalize();
            n - m * n.dot(m)
        }
    };
    let length = admitted.length();
    (length >= HELD_BELOW).then(|| admitted / length)
}

/// Boundary conditions for [`morse_index`] from mirror planes and straight lines of a surface's
/// boundary (Definition 47): a boundary vertex within `tolerance` mean edge lengths of one of the
/// `planes` is free in that plane, of one of the `lines` free along it, of several (a corner) or
/// none fixed; interior vertices are free.
pub fn symmetry_conditions(
    mesh: &SurfaceMesh,
    pos: &Positions,
    planes: &[Plane],
    lines: &[Line],
    tolerance: f64,
) -> Vec<Condition> {
    let tol = tolerance * mean_edge_length(mesh, pos);
    mesh.vertices()
        .map(|v| {
            let p = pos[v];
            if !mesh.is_boundary_vertex(v) {
                return Condition::Free;
            }
            let on_planes = planes
                .iter()
                .filter(|q| q.signed_distance(p).abs() <= tol)
                .map(|q| Condition::InPlane {
                    point: q.point,
                    normal: q.normal,
                });
            let on_lines =
                lines
                    .iter()
                    .filter(|l| l.distance(p) <= tol)
                    .map(|l| Condition::OnLine {
                        point: l.point,
                        direction: l.direction,
                    });
            let mut on = on_planes.chain(on_lines);
            match (on.next(), on.next()) {
                (Some(c), None) => c,
                _ => Condition::Fixed(p),
            }
        })
        .collect()
}

/// The Morse index and the lowest eigenvalues of the second variation of discrete area at
/// `pos`, restricted to the normal variations that `options.conditions` admit (module docs).
///
/// # Errors
/// As [`normal_area_hessian`]; [`MinimalError::DimensionMismatch`] for a condition list of the
/// wrong length; [`MinimalError::InvalidSetting`] for `k = 0` or no varied vertex;
/// [`crate::Error::Solve`] with [`SolveError::Singular`] when $H_N$ is singular to working
/// precision (a degenerate critical point); [`crate::Error::Eigen`] if the eigensolver fails.
pub fn morse_index(
    mesh: &SurfaceMesh,
    pos: &Positions,
    options: &IndexOptions,
) -> Result<MorseIndex, crate::Error> {
    check_positions(mesh, pos)?;
    if options.k == 0 {
        return Err(MinimalError::InvalidSetting {
            name: "k",
            value: 0.0,
            reason: "at least one eigenvalue must be requested",
        }
        .into());
    }
    let n = mesh.n_vertices();
    let fixed: Vec<Condition>;
    let conditions = match &options.conditions {
        Some(c) if c.len() != n => {
            return Err(MinimalError::DimensionMismatch {
                what: "conditions",
                expected: n,
                got: c.len(),
            }
            .into());
        }
        Some(c) => c.as_slice(),
        None => {
            fixed = boundary_fixed(mesh, pos);
            &fixed
        }
    };
    let normals = vertex_normals(mesh, pos)?;
    let mut free = Vec::new();
    let mut directions = Vec::new();
    let mut held_vertices = 0;
    for v in mesh.vertices().filter(|v| !mesh.is_unreferenced(*v)) {
        let c = &conditions[v.idx()];
        if matches!(c, Condition::Fixed(_)) {
            continue;
        }
        if normals[v] == geometry::DVec3::ZERO {
            return Err(no_normal(v).into());
        }
        match variation_direction(c, normals[v]) {
            Some(d) => {
                free.push(v);
                directions.push(d);
            }
            None => held_vertices += 1,
        }
    }
    if free.is_empty() {
        return Err(MinimalError::InvalidSetting {
            name: "free vertices",
            value: 0.0,
            reason: "every vertex is fixed or held: there is no variation",
        }
        .into());
    }
    let mut gradient = geometry::area_gradient(mesh, pos);
    let mut h = directional_area_hessian(mesh, pos, &free, &directions)?;
    let lumped = p1_mass_lumped(mesh, pos).map_err(MinimalError::from)?;
    let mass: Vec<f64> = free.iter().map(|&v| lumped[v]).collect();
    let mut constraints = Vec::new();
    let multiplier = match options.volume {
        None => None,
        Some(VolumeConstraint {
            multiplier,
            reference,
        }) => {
            let lambda = match multiplier {
                Some(l) if l.is_finite() => l,
                Some(l) => {
                    return Err(MinimalError::InvalidSetting {
                        name: "volume multiplier",
                        value: l,
                        reason: "must be finite",
                    }
                    .into())
                }
                None => super::volume_multiplier(mesh, pos, conditions, reference).ok_or(
                    MinimalError::InvalidSetting {
                        name: "volume multiplier",
                        value: f64::NAN,
                        reason: "undefined: the admissible volume gradient vanishes",
                    },
                )?,
            };
            // The second variation of area − λ vol, among variations that keep the volume to
            // first order: Σ φ_i d_i·∇vol_i = 0.
            let shifted: Positions = pos.as_slice().iter().map(|p| *p - reference).collect();
            let grad_vol = geometry::volume_gradient(mesh, &shifted);
            let volume = super::newton::volume_hessian(mesh, pos, reference);
            let hv = restrict(
                volume.pattern(),
                &volume.directional(&vertex_directions(n, &free, &directions)),
                &free,
            );
            h.val_mut()
                .iter_mut()
                .zip(hv.val())
                .for_each(|(a, v)| *a -= lambda * v);
            constraints.push(
                free.iter()
                    .zip(&directions)
                    .map(|(&v, d)| d.dot(grad_vol[v]))
                    .collect::<Vec<f64>>(),
            );
            for (g, gv) in gradient.as_mut_slice().iter_mut().zip(grad_vol.as_slice()) {
                *g -= lambda * *gv;
            }
            Some(lambda)
        }
    };
    let max_free_gradient = free_gradient_norm(conditions, &gradient);
    // Translations the conditions admit: ⟨φ, t·d⟩_M = 0 for each.
    let translations = admissible_translations(mesh, conditions);
    for t in &translations {
        constraints.push(
            (0..free.len())
                .map(|j| mass[j] * directions[j].dot(*t))
                .collect(),
        );
    }

    // One ordering for every factorisation below: H's, H − σM's in the shift search and in
    // the eigensolver (split into two halves on two threads from `split_min` unknowns on).
    let eigen_options = EigenOptions::default();
    let points: Vec<geometry::DVec3> = free.iter().map(|&v| pos[v]).collect();
    let analysis = ShiftAnalysis::dissected(
        h.symbolic(),
        &points,
        &eigen_options.cholesky,
        eigen_options.split_min,
    )?;
    // Index: the inertia of H_N (Sylvester), restricted to the constraints (Haynsworth).
    let ldlt = ShiftedFactor::new(&analysis, h.as_ref(), ShiftFactorization::Ldlt)?;
    let m = free.len();
    let bordered = Bordered::new(
        |x| ldlt.solve(x),
        orthonormal_constraints(&constraints, m)?,
        m,
    )?;
    let index = bordered.restricted_negative(ldlt.negative_pivots())?;
    let pivot_ratio = ldlt
        .pivot_ratio()
        .expect("an LDLᵀ factorisation has pivots");

    // A shift just below the spectrum, by bisection on Cholesky factorisations of H − σM (the
    // unconstrained spectrum, which the constrained one interlaces from above), bracketed with
    // the help of the factorisation above.
    let shift = shift_search(&h, &mass, &analysis, Some(&ldlt))?;
    drop(ldlt);
    let sigma = shift.sigma;
    let k = options.k.min(m.saturating_sub(constraints.len()).max(1));
    let eig = eigs_shift_invert_on(
        h.as_ref(),
        Mass::Lumped(&mass),
        &EigenOptions {
            k,
            sigma,
            tolerance: options.tolerance,
            constraints,
            ..eigen_options
        },
        Some(&analysis),
        shift.factor,
    )?;
    Ok(MorseIndex {
        index,
        lowest: eig.values,
        residuals: eig.residuals,
        free_vertices: free.len(),
        held_vertices,
        multiplier,
        excluded_translations: translations.len(),
        pivot_ratio,
        max_free_gradient,
    })
}

/// Inverse iterations $x \leftarrow H^{-1}Mx$ whose Rayleigh quotient bounds λ_min from above
/// when H is known to be positive definite (see [`shift_below_spectrum`]).
const INVERSE_ITERATIONS: usize = 12;

/// A σ < λ_min of $H u = \lambda M u$ (M diagonal) within a few percent of λ_min, with the
/// Cholesky factorisation of $H - \sigma M$ that showed it to lie below: Gershgorin's bound on
/// $M^{-1/2} H M^{-1/2}$ starts the bracket from below, the Rayleigh quotient of the constant
/// vector from above, and bisection on whether the Cholesky factorisation of $H - \sigma M$
/// succeeds (exactly when σ < λ_min) narrows it to 5%. σ is the bracket's bottom, the last
/// shift whose factorisation succeeded, and that factorisation is kept for the eigensolver,
/// which then factors nothing (against σ one bracket width lower, factored again: the
/// 200k-vertex catenoid's index 2.24 → 2.15 s, peak memory 559 → 442 MB). Shift-invert Lanczos
/// only gains from σ closer to λ_min; the factorisation exists, so $H - \sigma M$ is
/// numerically positive definite there.
///
/// With `ldlt`, the $LDL^\top$ factorisation of H, its inertia starts the bracket instead:
/// - No negative pivot (H is positive definite, so λ_min > 0): the bracket starts at 0, its top
///   is the Rayleigh quotient after [`INVERSE_ITERATIONS`] inverse iterations with that
///   factorisation, and σ = 0.96 × that top is tried first. On the converged 200k-vertex
///   catenoid the bracket from Gershgorin's bound took 12 Cholesky factorisations, this one 1.
/// - A negative pivot (λ_min < 0, as on a constant-mean-curvature sphere, whose constant normal
///   variation lowers area − λ vol): the top is the smaller of 0 and the constant vector's
///   Rayleigh quotient, σ = 1.04 × that top is tried first, and then σ goes down from it in
///   steps that double, the first as large as the top. On the relaxed cube at n = 64 (a sphere
///   of volume 1, 24.6k vertices) Gershgorin's bound −8631 against λ_min ≈ −5.3 took 16
///   factorisations, this one 1.
fn shift_search(
    h: &SparseColMat<usize, f64>,
    mass: &[f64],
    analysis: &Arc<ShiftAnalysis>,
    ldlt: Option<&ShiftedFactor>,
) -> Result<Shift, crate::Error> {
    let n = mass.len();
    let mut radius = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut ones_h = 0.0;
    for j in 0..n {
        for (&i, &v) in h
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .zip(h.val_of_col(j))
        {
            if i == j {
                diag[j] = v / mass[j];
                ones_h += v;
            } else if i > j {
                let b = v.abs() / (mass[i] * mass[j]).sqrt();
                radius[i] += b;
                radius[j] += b;
                ones_h += 2.0 * v;
            }
        }
    }
    let gershgorin = (0..n)
        .map(|i| diag[i] - radius[i])
        .fold(f64::INFINITY, f64::min);
    let scale = diag.iter().fold(0.0f64, |m, d| m.max(d.abs())).max(1e-300);
    let mut lo = gershgorin - 1e-3 * scale;
    let mut hi = ones_h / mass.iter().sum::<f64>();
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(SolveError::NonFinite {
            what: "matrix",
            row: 0,
            col: 0,
        }
        .into());
    }
    let diag_slot: Vec<usize> = (0..n)
        .map(|j| {
            let start = h.symbolic().col_range(j).start;
            start
                + h.symbolic()
                    .row_idx_of_col_raw(j)
                    .iter()
                    .position(|&i| i == j)
                    .expect("the diagonal is stored")
        })
        .collect();
    let mut shifted = h.clone();
    let mut factorisations = 0;
    // The factorisation at `lo`, when `lo` is a shift whose factorisation succeeded.
    let mut lo_factor: Option<ShiftedFactor> = None;
    let mut spd = |sigma: f64,
                   shifted: &mut SparseColMat<usize, f64>,
                   lo_factor: &mut Option<ShiftedFactor>|
     -> bool {
        factorisations += 1;
        let vals = shifted.val_mut();
        vals.copy_from_slice(h.val());
        for j in 0..n {
            vals[diag_slot[j]] -= sigma * mass[j];
        }
        match ShiftedFactor::new(analysis, shifted.as_ref(), ShiftFactorization::Cholesky) {
            Ok(f) => {
                *lo_factor = Some(f);
                true
            }
            Err(_) => false,
        }
    };
    match ldlt {
        Some(f) if f.negative_pivots() == 0 => {
            lo = 0.0;
            hi = hi.min(inverse_iteration_bound(h, mass, f)?);
            let first = 0.96 * hi;
            if first > lo && spd(first, &mut shifted, &mut lo_factor) {
                lo = first;
            }
        }
        Some(_) => {
            // λ_min < 0: from the top down, keeping `hi` at a σ that is not below λ_min.
            hi = hi.min(0.0);
            let mut step = hi.abs().max(1e-3 * scale);
            let mut sigma = if hi < 0.0 { 1.04 * hi } else { hi - step };
            loop {
                if sigma <= lo {
                    if !spd(lo, &mut shifted, &mut lo_factor) {
                        lo -= scale;
                    }
                    break;
                }
                if spd(sigma, &mut shifted, &mut lo_factor) {
                    lo = sigma;
                    break;
                }
                hi = sigma;
                sigma = hi - step;
                step *= 2.0;
            }
        }
        None => {
            if !spd(lo, &mut shifted, &mut lo_factor) {
                // Gershgorin's bound guarantees this; round-off on an extreme mesh could defeat
                // it.
                lo -= scale;
            }
        }
    }
    for _ in 0..60 {
        let width = hi - lo;
        if width <= 0.05 * lo.abs().max(hi.abs()) || width <= 1e-10 * scale {
            break;
        }
        let mid = 0.5 * (lo + hi);
        // A failed factorisation leaves `lo`'s.
        if spd(mid, &mut shifted, &mut lo_factor) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Shift {
        sigma: lo,
        factorisations,
        factor: lo_factor,
    })
}

/// The result of [`shift_search`].
struct Shift {
    /// σ < λ_min.
    sigma: f64,
    /// Cholesky factorisations tried (what the tests compare between the brackets).
    #[cfg_attr(not(test), allow(dead_code))]
    factorisations: usize,
    /// The Cholesky factorisation of $H - \sigma M$; `None` where the bracket's bottom was moved
    /// down without one (a failed factorisation at Gershgorin's bound).
    factor: Option<ShiftedFactor>,
}

/// The Rayleigh quotient $x^\top H x / x^\top M x$ (an upper bound of λ_min) after
/// [`INVERSE_ITERATIONS`] steps $x \leftarrow H^{-1} M x$ with the factorisation `f` of H, from
/// a fixed vector without symmetry (so that it is not orthogonal to the lowest mode of a
/// symmetric surface).
fn inverse_iteration_bound(
    h: &SparseColMat<usize, f64>,
    mass: &[f64],
    f: &ShiftedFactor,
) -> Result<f64, SolveError> {
    let n = mass.len();
    let mut x: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * (0.7 * i as f64).sin()).collect();
    for _ in 0..INVERSE_ITERATIONS {
        let mut y: Vec<f64> = x.iter().zip(mass).map(|(xi, m)| xi * m).collect();
        f.solve(faer::MatMut::from_column_major_slice_mut(&mut y, n, 1))?;
        let norm = y
            .iter()
            .zip(mass)
            .map(|(yi, m)| yi * yi * m)
            .sum::<f64>()
            .sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Ok(f64::INFINITY);
        }
        x = y.iter().map(|yi| yi / norm).collect();
    }
    let mut hx = vec![0.0; n];
    crate::linalg::sym_lower_mul_add_slice(h.as_ref(), &x, &mut hx, 1.0);
    let xhx: f64 = x.iter().zip(&hx).map(|(a, b)| a * b).sum();
    let xmx: f64 = x.iter().zip(mass).map(|(a, m)| a * a * m).sum();
    Ok(if xmx > 0.0 { xhx / xmx } else { f64::INFINITY })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::p1_stiffness;
    use crate::shapes::{disk, Disk};

    /// `shift.factor` solves $(H - \sigma M)x = b$ at `shift.sigma` (to 1e-10 relative; a
    /// factor at another σ, e.g. one bracket width lower, misses by orders of magnitude more).
    fn assert_is_shifted_factor(h: &SparseColMat<usize, f64>, mass: &[f64], shift: Shift) {
        let n = mass.len();
        let f = shift.factor.expect("a factorisation at σ");
        let b: Vec<f64> = (0..n).map(|i| 1.0 + (0.3 * i as f64).cos()).collect();
        let mut x = b.clone();
        f.solve(faer::MatMut::from_column_major_slice_mut(&mut x, n, 1))
            .unwrap();
        let mut r: Vec<f64> = x
            .iter()
            .zip(mass)
            .zip(&b)
            .map(|((xi, m), bi)| -shift.sigma * m * xi - bi)
            .collect();
        crate::linalg::sym_lower_mul_add_slice(h.as_ref(), &x, &mut r, 1.0);
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(
            norm(&r) <= 1e-10 * norm(&b),
            "residual {} of {}",
            norm(&r),
            norm(&b)
        );
    }

    #[test]
    fn a_definite_hessian_gets_its_shift_from_inverse_iteration_just_below_its_lowest_eigenvalue() {
        // The Dirichlet path Laplacian tridiag(−1, 2, −1) of order 60 with the mass diag(0.5):
        // λ_min = 2(2 − 2 cos(π/61)) exactly.
        let n = 60;
        let mut triplets = Vec::new();
        for i in 0..n {
            triplets.push(faer::sparse::Triplet::new(i, i, 2.0));
            if i + 1 < n {
                triplets.push(faer::sparse::Triplet::new(i + 1, i, -1.0));
            }
        }
        let h = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets).unwrap();
        let mass = vec![0.5; n];
        let lambda_min = 2.0 * (2.0 - 2.0 * (std::f64::consts::PI / (n as f64 + 1.0)).cos());
        // Whole, and split into two halves across a separator.
        for split_min in [None, Some(1)] {
            let analysis =
                ShiftAnalysis::new(h.symbolic(), &Default::default(), split_min).unwrap();
            assert_eq!(analysis.is_split(), split_min.is_some());
            let ldlt = ShiftedFactor::new(&analysis, h.as_ref(), ShiftFactorization::Ldlt).unwrap();
            assert_eq!(ldlt.negative_pivots(), 0);
            // The Rayleigh quotient bounds λ_min from above, here to 1e-6 (the ratio
            // λ₁/λ₂ ≈ 1/4).
            let bound = inverse_iteration_bound(&h, &mass, &ldlt).unwrap();
            assert!(
                bound >= lambda_min * (1.0 - 1e-12),
                "{bound} < {lambda_min}"
            );
            assert!(
                bound <= lambda_min * (1.0 + 1e-6),
                "{bound} against {lambda_min}"
            );
            // With the factorisation the shift lies 4% below λ_min (0.96 × the bound, which
            // succeeds at once); without it, bisection from Gershgorin's bound also ends below
            // λ_min, within 5% of it.
            let with = shift_search(&h, &mass, &analysis, Some(&ldlt)).unwrap();
            assert!(
                with.sigma < lambda_min && with.sigma > 0.95 * lambda_min,
                "{} against {lambda_min}",
                with.sigma
            );
            assert_eq!(with.factorisations, 1);
            let without = shift_search(&h, &mass, &analysis, None).unwrap();
            assert!(
                without.sigma < lambda_min && without.sigma > 0.95 * lambda_min,
                "{} against {lambda_min}",
                without.sigma
            );
            // Each comes with the Cholesky factorisation of H − σM at its σ.
            for shift in [with, without] {
                assert_is_shifted_factor(&h, &mass, shift);
            }
        }
    }

    #[test]
    fn an_indefinite_hessian_gets_its_shift_from_the_top_down_in_few_factorisations() {
        // H = T − 2M for the path Laplacian T = tridiag(−1, 2, −1) of order 60 with masses
        // alternating 0.5 and 0.005: λ_min(H, M) = λ_min(T, M) − 2 < 0, while Gershgorin's
        // bound on M^{-1/2} H M^{-1/2} is about −38 (the light rows' radii are 1/√(0.5·0.005)).
        let n = 60;
        let mass: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 0.5 } else { 0.005 })
            .collect();
        let mut triplets = Vec::new();
        for (i, m) in mass.iter().enumerate() {
            triplets.push(faer::sparse::Triplet::new(i, i, 2.0 - 2.0 * m));
            if i + 1 < n {
                triplets.push(faer::sparse::Triplet::new(i + 1, i, -1.0));
            }
        }
        let h = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets).unwrap();
        // λ_min from the dense symmetric M^{-1/2} H M^{-1/2}.
        let dense = faer::Mat::<f64>::from_fn(n, n, |i, j| {
            let v = if i == j {
                2.0 - 2.0 * mass[i]
            } else if i.abs_diff(j) == 1 {
                -1.0
            } else {
                0.0
            };
            v / (mass[i] * mass[j]).sqrt()
        });
        let lambda_min = dense
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap()
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(lambda_min < -1.0, "{lambda_min}");
        // The exact number of negative eigenvalues of H (Sylvester: those of M^{-1/2}HM^{-1/2}).
        let negative = dense
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap()
            .into_iter()
            .filter(|&x| x < 0.0)
            .count();
        for split_min in [None, Some(1)] {
            let analysis =
                ShiftAnalysis::new(h.symbolic(), &Default::default(), split_min).unwrap();
            assert_eq!(analysis.is_split(), split_min.is_some());
            let ldlt = ShiftedFactor::new(&analysis, h.as_ref(), ShiftFactorization::Ldlt).unwrap();
            assert_eq!(ldlt.negative_pivots(), negative, "split {split_min:?}");
            // With the inertia: below λ_min, within 10% of it, in a handful of
            // factorisations; from Gershgorin's bound: also below, in more.
            let with = shift_search(&h, &mass, &analysis, Some(&ldlt)).unwrap();
            assert!(
                with.sigma < lambda_min && with.sigma > lambda_min - 0.1 * lambda_min.abs(),
                "{} against {lambda_min}",
                with.sigma
            );
            let without = shift_search(&h, &mass, &analysis, None).unwrap();
            assert!(
                without.sigma < lambda_min,
                "{} against {lambda_min}",
                without.sigma
            );
            let (fewer, more) = (with.factorisations, without.factorisations);
            assert!(fewer <= 8 && fewer < more, "{fewer} against {more}");
            for shift in [with, without] {
                assert_is_shifted_factor(&h, &mass, shift);
            }
        }
    }

    #[test]
    fn on_a_planar_mesh_the_normal_hessian_is_the_dirichlet_stiffness() {
        let s = disk(&Disk {
            rings: 5,
            ..Default::default()
        })
        .unwrap();
        let free: Vec<VertexId> = s
            .mesh
            .vertices()
            .filter(|&v| !s.mesh.is_boundary_vertex(v))
            .collect();
        let hn = normal_area_hessian(&s.mesh, &s.positions, &free).unwrap();
        let l = p1_stiffness(&s.mesh, &s.positions).unwrap();
        let mut worst: f64 = 0.0;
        for (cj, &vj) in free.iter().enumerate() {
            for (&ci, &v) in hn
                .symbolic()
                .row_idx_of_col_raw(cj)
                .iter()
                .zip(hn.val_of_col(cj))
            {
                let vi = free[ci];
                let want = l.get(vi.idx(), vj.idx()).copied().unwrap_or(0.0);
                worst = worst.max((v - want).abs());
            }
        }
        assert!(worst < 1e-12, "max |H_N − L| = {worst:e}");
    }

    use crate::shapes::{discrete_catenoid, DiscreteCatenoid};

    /// Waist radii r of the discrete catenoids of Polthier Theorem 63 with k meridians and `rows`
    /// rows symmetric about z = 0 whose boundary rows lie on the unit circles at z = ±h:
    /// the roots of $r\cosh(a(r)\,h/r) = 1$, a(r) the scale of item 2, ascending (the smaller
    /// one is the unstable catenoid, the larger one the stable).
    fn catenoid_waists(k: usize, rows: usize, h: f64) -> Vec<f64> {
        let delta = 2.0 * h / rows as f64;
        let g = |r: f64| {
            let c = DiscreteCatenoid {
                k,
                delta,
                r,
                z0: -h,
                rows,
                ..Default::default()
            };
            r * (c.a() * h / r).cosh() - 1.0
        };
        let grid: Vec<f64> = (1..1000).map(|i| i as f64 * 1e-3).collect();
        let mut roots = Vec::new();
        for w in grid.windows(2) {
            let (mut lo, mut hi) = (w[0], w[1]);
            if g(lo).signum() == g(hi).signum() {
                continue;
            }
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if g(mid).signum() == g(lo).signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        roots
    }

    fn catenoid(k: usize, rows: usize, r: f64) -> crate::shapes::Shape {
        discrete_catenoid(&DiscreteCatenoid {
            k,
            delta: 1.0 / rows as f64,
            r,
            z0: -0.5,
            rows,
            ..Default::default()
        })
        .unwrap()
    }

    #[test]
    fn stable_catenoid_has_index_zero_and_unstable_index_one() {
        let (k, rows) = (32, 16);
        let waists = catenoid_waists(k, rows, 0.5);
        assert_eq!(
            waists.len(),
            2,
            "two catenoids span the circles: {waists:?}"
        );
        // The smooth roots of a·cosh(0.5/a) = 1 are 0.2350 and 0.8483.
        assert!((waists[0] - 0.2350).abs() < 0.01 && (waists[1] - 0.8483).abs() < 0.01);
        let opts = IndexOptions::default();
        let stable = catenoid(k, rows, waists[1]);
        let s = morse_index(&stable.mesh, &stable.positions, &opts).unwrap();
        let unstable = catenoid(k, rows, waists[0]);
        let u = morse_index(&unstable.mesh, &unstable.positions, &opts).unwrap();
        // Theorem 63: both are critical (zero area gradient at interior vertices).
        assert!(s.max_free_gradient < 1e-12 && u.max_free_gradient < 1e-12);
        assert_eq!(s.index, 0, "stable catenoid: {s:?}");
        assert_eq!(u.index, 1, "unstable catenoid: {u:?}");
        // The inertia count and the computed spectrum agree.
        for m in [&s, &u] {
            assert_eq!(m.lowest.iter().filter(|&&l| l < 0.0).count(), m.index);
            assert!(m.residuals.iter().all(|&r| r <= 1e-10));
        }
        assert!(s.lowest[0] > 0.0 && u.lowest[0] < 0.0 && u.lowest[1] > 0.0);
    }

    #[test]
    fn planar_disk_has_index_zero_and_the_dirichlet_spectrum_of_the_disk() {
        // On the unit disk the Jacobi operator is −Δ: λ₁ = j₀,₁² = 5.7832, λ₂ = λ₃ = j₁,₁² = 14.682.
        let j01 = 2.404_825_557_695_773_f64.powi(2);
        let j11 = 3.831_705_970_207_512_f64.powi(2);
        let mut errors = Vec::new();
        for rings in [6, 12, 24] {
            let s = disk(&Disk {
                rings,
                ..Default::default()
            })
            .unwrap();
            let m = morse_index(&s.mesh, &s.positions, &IndexOptions::default()).unwrap();
            assert_eq!(m.index, 0);
            assert!(m.lowest[0] > 0.0);
            errors.push((m.lowest[0] - j01).abs());
            assert!(
                (m.lowest[1] - j11).abs() < 0.05 * j11 && (m.lowest[2] - j11).abs() < 0.05 * j11
            );
        }
        // Second-order convergence of the first eigenvalue: halving h divides the error by ~4.
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (3.0..5.5).contains(&ratio),
                "error ratio {ratio} ({errors:?})"
            );
        }
    }

    use crate::geometry::symmetry::reflect_in_plane;
    use crate::geometry::DVec3;
    use crate::shapes::{grid, Grid};

    /// Sorted lowest `k` of two spectra together.
    fn lowest_of_both(a: &[f64], b: &[f64], k: usize) -> Vec<f64> {
        let mut all: Vec<f64> = a.iter().chain(b).copied().collect();
        all.sort_by(f64::total_cmp);
        all.truncate(k);
        all
    }

    #[test]
    fn a_mirror_plane_gives_the_even_spectrum_of_the_reflected_catenoid_and_fixing_it_the_odd() {
        // The upper half (z ≥ 0) of the discrete catenoid of Theorem 63 and its reflection in the
        // waist plane z = 0, which is exactly mirror symmetric. A variation of the half that is
        // free in z = 0 extends evenly, one fixed there oddly, and area, mass and normals double
        // or mirror with it: the two half spectra together are the whole one.
        let (k, half_rows, h) = (24, 6, 0.5);
        let waists = catenoid_waists(k, 2 * half_rows, h);
        assert_eq!(waists.len(), 2, "{waists:?}");
        let plane = Plane::new(DVec3::Z, 0.0).unwrap();
        let n_eig = 8;
        for (w, want_index) in [(waists[1], 0), (waists[0], 1)] {
            let half = discrete_catenoid(&DiscreteCatenoid {
                k,
                delta: h / half_rows as f64,
                r: w,
                z0: 0.0,
                rows: half_rows,
                ..Default::default()
            })
            .unwrap();
            let (mesh, pos) = (&half.mesh, &half.positions);
            let whole = reflect_in_plane(mesh, pos, &plane, 1e-6).unwrap();
            assert_eq!(whole.welded, k);
            let opts = |conditions: Option<Vec<Condition>>| IndexOptions {
                k: n_eig,
                conditions,
                ..Default::default()
            };
            let full = morse_index(&whole.mesh, &whole.positions, &opts(None)).unwrap();
            // The waist row (z = 0) free in the plane, the top circle fixed.
            let mirror: Vec<Condition> = mesh
                .vertices()
                .map(|v| match pos[v].z {
                    z if z.abs() < 1e-12 => Condition::InPlane {
                        point: DVec3::ZERO,
                        normal: DVec3::Z,
                    },
                    z if (z - h).abs() < 1e-12 => Condition::Fixed(pos[v]),
                    _ => Condition::Free,
                })
                .collect();
            assert_eq!(symmetry_conditions(mesh, pos, &[plane], &[], 1e-6), mirror);
            let even = morse_index(mesh, pos, &opts(Some(mirror.clone()))).unwrap();
            let odd = morse_index(mesh, pos, &opts(None)).unwrap();
            // The half is critical under the plane condition: the admissible (horizontal) part of
            // the gradient vanishes at the waist, although the gradient there is vertical.
            assert!(even.max_free_gradient < 1e-12, "{even:?}");
            let g = geometry::area_gradient(mesh, pos);
            assert!(mesh
                .vertices()
                .any(|v| pos[v].z == 0.0 && g[v].z.abs() > 1e-3));
            assert_eq!((even.free_vertices, even.held_vertices), (k * half_rows, 0));
            assert_eq!(odd.free_vertices, k * (half_rows - 1));
            let both = lowest_of_both(&even.lowest, &odd.lowest, n_eig);
            for (a, b) in both.iter().zip(&full.lowest) {
                assert!(
                    (a - b).abs() <= 1e-8 * b.abs().max(1.0),
                    "halves {both:?} against the whole {:?}",
                    full.lowest
                );
            }
            // Inertia adds up, and the unstable catenoid's negative direction is even (it
            // moves the waist).
            assert_eq!(full.index, want_index);
            assert_eq!(even.index + odd.index, full.index);
            assert_eq!(even.index, want_index);
            // The plane condition admits the horizontal part of the normal; a line through each
            // waist vertex along it (either sense) admits the same variation.
            let normals = vertex_normals(mesh, pos).unwrap();
            let lines: Vec<Condition> = mesh
                .vertices()
                .map(|v| match mirror[v.idx()] {
                    Condition::InPlane { .. } => Condition::OnLine {
                        point: pos[v],
                        direction: -3.0 * DVec3::new(normals[v].x, normals[v].y, 0.0),
                    },
                    c => c,
                })
                .collect();
            let on_lines = morse_index(mesh, pos, &opts(Some(lines))).unwrap();
            assert_eq!(on_lines.index, even.index);
            for (a, b) in on_lines.lowest.iter().zip(&even.lowest) {
                assert!((a - b).abs() <= 1e-9 * b.abs(), "{on_lines:?} vs {even:?}");
            }
        }
    }

    #[test]
    fn tangential_conditions_hold_the_vertex_and_a_transverse_mirror_gives_neumann() {
        // The unit square in z = 0. On x = 0: sliding along the side (a line in the surface) or
        // moving in the surface's own plane admits only tangential motion, which the normal
        // second variation holds (φ = 0, as fixed); free in the mirror plane x = 0, which the
        // normal ẑ lies in, it is the Neumann condition: −Δ with Neumann on one side and
        // Dirichlet on three has λ = π²((m + ½)² + n²), lowest 5π²/4.
        let neumann = 1.25 * std::f64::consts::PI.powi(2);
        let mut errors = Vec::new();
        for n in [8, 16, 32] {
            let s = grid(&Grid {
                nx: n,
                ny: n,
                ..Default::default()
            })
            .unwrap();
            let (mesh, pos) = (&s.mesh, &s.positions);
            let with_side = |side: Condition| -> Vec<Condition> {
                mesh.vertices()
                    .map(|v| {
                        let p = pos[v];
                        let corner = p.y.abs() < 1e-12 || (p.y - 1.0).abs() < 1e-12;
                        if p.x.abs() < 1e-12 && !corner {
                            side
                        } else if mesh.is_boundary_vertex(v) {
                            Condition::Fixed(p)
                        } else {
                            Condition::Free
                        }
                    })
                    .collect()
            };
            let opts = |c: Vec<Condition>| IndexOptions {
                k: 3,
                conditions: Some(c),
                ..Default::default()
            };
            let fixed = morse_index(
                mesh,
                pos,
                &IndexOptions {
                    k: 3,
                    ..Default::default()
                },
            )
            .unwrap();
            let side_line = Condition::OnLine {
                point: DVec3::ZERO,
                direction: DVec3::Y,
            };
            let own_plane = Condition::InPlane {
                point: DVec3::ZERO,
                normal: DVec3::Z,
            };
            for held in [side_line, own_plane] {
                let m = morse_index(mesh, pos, &opts(with_side(held))).unwrap();
                assert_eq!(
                    (m.free_vertices, m.held_vertices),
                    (fixed.free_vertices, n - 1)
                );
                assert_eq!(m.lowest, fixed.lowest, "{held:?}");
            }
            let mirror = Condition::InPlane {
                point: DVec3::ZERO,
                normal: DVec3::X,
            };
            let m = morse_index(mesh, pos, &opts(with_side(mirror))).unwrap();
            assert_eq!((m.index, m.held_vertices), (0, 0));
            assert_eq!(m.free_vertices, fixed.free_vertices + n - 1);
            // Neumann lowers the lowest eigenvalue from the Dirichlet 2π² towards 5π²/4.
            assert!(fixed.lowest[0] > 1.9 * std::f64::consts::PI.powi(2));
            errors.push((m.lowest[0] - neumann).abs() / neumann);
        }
        assert!(errors[2] < 5e-3, "{errors:?}");
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!((3.0..5.5).contains(&ratio), "second order: {errors:?}");
        }
    }

    #[test]
    fn a_condition_list_of_the_wrong_length_is_an_error() {
        let s = grid(&Grid::default()).unwrap();
        let opts = IndexOptions {
            conditions: Some(vec![Condition::Free; 3]),
            ..Default::default()
        };
        let e = morse_index(&s.mesh, &s.positions, &opts).unwrap_err();
        assert!(e.to_string().contains("expected 25 values, got 3"), "{e}");
    }

    use crate::minimal::{solve_cmc, CmcProblem, MinimalProblem, MinimalSettings};
    use crate::shapes::{icosphere, Icosphere};

    /// A discrete constant-mean-curvature sphere: an icosphere relaxed at its own volume, and its
    /// multiplier.
    fn cmc_sphere(level: usize) -> (SurfaceMesh, Positions, f64, f64) {
        let s = icosphere(&Icosphere { level, radius: 1.0 }).unwrap();
        let volume = geometry::enclosed_volume(&s.mesh, &s.positions).unwrap();
        let n = s.mesh.n_vertices();
        let minimal =
            MinimalProblem::new(s.mesh.clone(), s.positions, vec![Condition::Free; n]).unwrap();
        let problem = CmcProblem::new(minimal, volume, DVec3::ZERO).unwrap();
        let r = solve_cmc(&problem, &MinimalSettings::default()).unwrap();
        assert!(r.result.converged, "{:?}", r.result.stop);
        (r.result.mesh, r.result.positions, volume, r.multiplier)
    }

    #[test]
    fn a_round_sphere_is_stable_among_volume_preserving_variations() {
        // On the sphere of radius R the Jacobi operator of area − λ vol (λ = 2/R) is
        // −Δ − 2/R²: eigenvalues (l(l+1) − 2)/R². Barbosa–do Carmo: under the volume constraint
        // (l = 0 excluded) and without the translations (l = 1, the null directions) the sphere
        // is stable, with lowest eigenvalue 4/R² (five times) and then 10/R² (seven times).
        // Area alone (no constraint) has the second variation ∫|∇φ|² + (H² − |A|²)φ², i.e.
        // (l(l+1) + 2)/R²: 2/R² for l = 0, then 8/R² (translations still excluded). Each
        // converges at second order on the relaxed icospheres of levels 3 and 4.
        let mut errors = Vec::new();
        for level in [3, 4] {
            let (mesh, pos, volume, lambda) = cmc_sphere(level);
            let r = (3.0 * volume / (4.0 * std::f64::consts::PI)).cbrt();
            let opts = |volume: Option<VolumeConstraint>| IndexOptions {
                k: 12,
                conditions: Some(vec![Condition::Free; mesh.n_vertices()]),
                volume,
                ..Default::default()
            };
            let constrained = morse_index(
                &mesh,
                &pos,
                &opts(Some(VolumeConstraint {
                    multiplier: None,
                    reference: DVec3::ZERO,
                })),
            )
            .unwrap();
            assert_eq!(constrained.index, 0, "{constrained:?}");
            assert_eq!(constrained.excluded_translations, 3);
            let m = constrained.multiplier.unwrap();
            assert!(
                (m - lambda).abs() < 1e-9 * lambda && (m * r - 2.0).abs() < 0.01,
                "{m}"
            );
            assert!(constrained.max_free_gradient < 1e-10, "{constrained:?}");
            // Relative errors of the eigenvalues in units of 1/R², for the multiplicities.
            let error = |values: &[f64], want: f64| {
                values
                    .iter()
                    .map(|x| (x * r * r - want).abs() / want)
                    .fold(0.0, f64::max)
            };
            let l = &constrained.lowest;
            let area = morse_index(&mesh, &pos, &opts(None)).unwrap();
            assert_eq!((area.index, area.excluded_translations), (0, 3));
            let a = &area.lowest;
            errors.push([
                error(&l[..5], 4.0),
                error(&l[5..12], 10.0),
                error(&a[..1], 2.0),
                error(&a[1..6], 8.0),
            ]);
            // The multiplier given explicitly, and any reference point, give the same.
            let given = morse_index(
                &mesh,
                &pos,
                &opts(Some(VolumeConstraint {
                    multiplier: Some(m),
                    reference: DVec3::new(0.3, -0.2, 0.1),
                })),
            )
            .unwrap();
            for (a, b) in given.lowest.iter().zip(l) {
                assert!((a - b).abs() < 1e-8 * b, "{a} vs {b}");
            }
        }
        for j in 0..4 {
            let ratio = errors[0][j] / errors[1][j];
            assert!(
                (3.5..4.5).contains(&ratio) && errors[1][j] < 0.01,
                "second order: {errors:?}"
            );
        }
    }

    #[test]
    fn translations_are_excluded_only_where_the_conditions_admit_them() {
        // The catenoid free on its two planes z = ±h: horizontal translations slide it along
        // them (two excluded); fixing one vertex admits none.
        let (k, rows, h) = (24, 12, 0.5);
        let w = catenoid_waists(k, rows, h)[1];
        let c = catenoid(k, rows, w);
        let (mesh, pos) = (&c.mesh, &c.positions);
        let plane = |z: f64| Condition::InPlane {
            point: DVec3::new(0.0, 0.0, z),
            normal: DVec3::Z,
        };
        let mut conditions: Vec<Condition> = mesh
            .vertices()
            .map(|v| match pos[v].z {
                z if (z - h).abs() < 1e-12 => plane(h),
                z if (z + h).abs() < 1e-12 => plane(-h),
                _ => Condition::Free,
            })
            .collect();
        assert_eq!(admissible_translations(mesh, &conditions).len(), 2);
        let free = morse_index(
            mesh,
            pos,
            &IndexOptions {
                conditions: Some(conditions.clone()),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(free.excluded_translations, 2);
        conditions[0] = Condition::Fixed(pos[VertexId(0)]);
        assert!(admissible_translations(mesh, &conditions).is_empty());
        let lines = vec![
            Condition::OnLine {
                point: DVec3::ZERO,
                direction: DVec3::X,
            };
            mesh.n_vertices()
        ];
        let t = admissible_translations(mesh, &lines);
        assert_eq!(t.len(), 1);
        assert!((t[0].x.abs() - 1.0).abs() < 1e-12, "{t:?}");
    }
}
