//! The Pinkall–Polthier iteration, Algorithm 55 of Polthier §3.5: a sequence of discrete harmonic
//! maps $F_i: M_i \to M_{i+1}$, each minimising the Dirichlet energy on the metric of $M_i$ under
//! the boundary conditions of Definition 47 (fixed, sliding on a straight line, moving in a
//! mirror plane).
//!
//! Every step is monitored: the area, the Dirichlet energy $E_D(F_i)$, the conformal energy
//! $E_C(F_i) = E_D(F_i) - \operatorname{area}(M_{i+1}) \ge 0$ (Definition 53, Corollary 54), the
//! area gradient restricted to the free degrees of freedom (Corollary 48), the step size and the
//! smallest angle. The monotonicity of Proposition 56,
//! $\operatorname{area}M_i = E_D(\mathrm{id}_{M_i}) \ge E_D(F_i) \ge \operatorname{area}M_{i+1}$,
//! is checked and every violation is recorded in the result; a triangle that degenerates stops
//! the iteration with an error naming it.
//!
//! One [`P1HarmonicSolver`] serves all steps: the stiffness pattern and the symbolic
//! factorisation are computed once, each step refills the cotangents of $M_i$ and refactors
//! numerically.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::Instant;

use super::mean_curvature::check_positions;
use super::newton::outer;
use super::MinimalError;
use crate::fem::P1Pattern;
use crate::geometry::{self, DVec3, Positions};
use crate::harmonic::P1HarmonicSolver;
use crate::linalg::Condition;
use crate::mesh::{SurfaceMesh, VertexData};
use glam::DMat3;

/// A boundary value problem for discrete minimal surfaces (Polthier Definition 47): a mesh, an
/// initial surface $M_0$ and one [`Condition`] per vertex.
///
/// Interior vertices are normally [`Condition::Free`]; boundary vertices are
/// [`Condition::Fixed`], [`Condition::OnLine`] (a straight boundary arc) or
/// [`Condition::InPlane`] (a planar boundary arc: a free boundary on a mirror plane). A `Free`
/// boundary vertex gets the natural condition of the area functional.
#[derive(Clone, Debug)]
pub struct MinimalProblem {
    /// Connectivity.
    pub mesh: SurfaceMesh,
    /// The initial surface M₀. Constrained vertices are projected onto their line, plane or fixed
    /// value before the first step.
    pub initial: Positions,
    /// One condition per vertex, indexed by vertex.
    pub conditions: Vec<Condition>,
}

impl MinimalProblem {
    /// A problem with the given conditions, validated.
    ///
    /// # Errors
    /// [`MinimalError::DimensionMismatch`] for arrays of the wrong length,
    /// [`MinimalError::NonFinite`] for a non-finite position, [`MinimalError::UnreferencedVertex`]
    /// for an unreferenced vertex that is not fixed, and [`MinimalError::Solve`] for a condition
    /// with a non-finite entry or a zero direction or normal.
    pub fn new(
        mesh: SurfaceMesh,
        initial: Positions,
        conditions: Vec<Condition>,
    ) -> Result<Self, MinimalError> {
        let p = MinimalProblem {
            mesh,
            initial,
            conditions,
        };
        p.validate()?;
        Ok(p)
    }

    /// The Plateau problem spanned by the boundary of `initial`: every boundary vertex fixed at
    /// its initial position, every other vertex free.
    ///
    /// # Errors
    /// As [`MinimalProblem::new`].
    pub fn fixed_boundary(mesh: SurfaceMesh, initial: Positions) -> Result<Self, MinimalError> {
        check_positions(&mesh, &initial)?;
        let conditions = boundary_fixed(&mesh, &initial);
        Self::new(mesh, initial, conditions)
    }

    pub(crate) fn validate(&self) -> Result<(), MinimalError> {
        check_positions(&self.mesh, &self.initial)?;
        if self.conditions.len() != self.mesh.n_vertices() {
            return Err(MinimalError::DimensionMismatch {
                what: "conditions",
                expected: self.mesh.n_vertices(),
                got: self.conditions.len(),
            });
        }
        for (v, c) in self.mesh.vertices().zip(&self.conditions) {
            let bad = |reason| {
                Err(MinimalError::Solve(
                    crate::linalg::SolveError::InvalidCondition {
                        vertex: v.idx(),
                        reason,
                    },
                ))
            };
            match *c {
                Condition::Free => {}
                Condition::Fixed(p) if !p.is_finite() => return bad("non-finite fixed value"),
                Condition::Fixed(_) => continue,
                Condition::OnLine { point, direction } => {
                    if !(point.is_finite() && direction.is_finite()) {
                        return bad("non-finite line");
                    }
                    if direction.length_squared() == 0.0 {
                        return bad("zero line direction");
                    }
                }
                Condition::InPlane { point, normal } => {
                    if !(point.is_finite() && normal.is_finite()) {
                        return bad("non-finite plane");
                    }
                    if normal.length_squared() == 0.0 {
                        return bad("zero plane normal");
                    }
                }
            }
            if self.mesh.is_unreferenced(v) {
                return Err(MinimalError::UnreferencedVertex { vertex: v });
            }
        }
        Ok(())
    }
}

/// A point c about which every condition is invariant under scaling, if there is one: then
/// the area, homogeneous of degree 2 about c, has no critical point ([`MinimalError::ShrinksToPoint`]).
/// A fixed vertex is invariant only if it is c, a line or a plane only if it passes through c,
/// and a free vertex always. With fixed vertices c is the first of them; otherwise the
/// least-squares point of the lines and planes (any point if there are none: the centroid of
/// the surface's vertices in `initial`). Distances count as zero below 1e-9 of the initial
/// surface's size. Unreferenced vertices (fixed, but on no triangle) hold nothing and are
/// skipped.
pub(crate) fn scaling_centre(
    mesh: &SurfaceMesh,
    conditions: &[Condition],
    initial: &Positions,
) -> Option<DVec3> {
    let conditions = || referenced(mesh, conditions);
    let p = initial.as_slice();
    let (lo, hi) = p.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), x| (lo.min(*x), hi.max(*x)),
    );
    let tolerance = 1e-9 * (hi - lo).length().max(f64::MIN_POSITIVE);
    let fixed = conditions().find_map(|c| match c {
        Condition::Fixed(x) => Some(*x),
        _ => None,
    });
    let centre = match fixed {
        Some(x) => x,
        None => {
            // Least squares: Σ |P_k (c − p_k)|², the normal equations A c = b.
            let (a, b) = line_plane_system(conditions());
            if a == DMat3::ZERO {
                let on: Vec<DVec3> = mesh
                    .vertices()
                    .filter(|&v| !mesh.is_unreferenced(v))
                    .map(|v| p[v.idx()])
                    .collect();
                on.iter().copied().sum::<DVec3>() / on.len().max(1) as f64
            } else {
                // Regularised: consistent constraints of lower rank (one plane, parallel lines)
                // still give a point on all of them.
                let trace = a.x_axis.x + a.y_axis.y + a.z_axis.z;
                (a + DMat3::from_diagonal(DVec3::splat(1e-12 * trace))).inverse() * b
            }
        }
    };
    let distance = |c: &Condition| match (*c, projector(c)) {
        (Condition::Fixed(x), _) => (x - centre).length(),
        (_, Some((m, point))) => (m * (centre - point)).length(),
        _ => 0.0,
    };
    conditions()
        .all(|c| distance(c) <= tolerance)
        .then_some(centre)
}

/// The conditions of the vertices that belong to some triangle.
fn referenced<'a>(
    mesh: &'a SurfaceMesh,
    conditions: &'a [Condition],
) -> impl Iterator<Item = &'a Condition> + 'a {
    mesh.vertices()
        .filter(|&v| !mesh.is_unreferenced(v))
        .map(|v| &conditions[v.idx()])
}

/// For a line or a plane through p, the projector P with $|P(c - p)|$ the distance of c from it
/// ($I - dd^\top$ for the unit direction d of a line, $nn^\top$ for the unit normal n of a
/// plane) and p; `None` for a free or fixed vertex.
fn projector(c: &Condition) -> Option<(DMat3, DVec3)> {
    match *c {
        Condition::OnLine { point, direction } => {
            let d = direction.normalize();
            Some((DMat3::IDENTITY - outer(d, d), point))
        }
        Condition::InPlane { point, normal } => {
            let n = normal.normalize();
            Some((outer(n, n), point))
        }
        Condition::Free | Condition::Fixed(_) => None,
    }
}

/// $A = \sum_k P_k$ and $b = \sum_k P_k p_k$ over the lines and planes of `conditions`
/// ([`projector`]): the normal equations $Ac = b$ of the point nearest to all of them.
fn line_plane_system<'a>(conditions: impl Iterator<Item = &'a Condition>) -> (DMat3, DVec3) {
    conditions
        .filter_map(projector)
        .fold((DMat3::ZERO, DVec3::ZERO), |(a, b), (m, point)| {
            (a + m, b + m * point)
        })
}

/// An orthonormal basis of the translations every condition admits: none with a fixed vertex;
/// otherwise the null space of the matrix M of [`translation_direction`] (all of R³ for a
/// surface with every vertex free).
pub(crate) fn admissible_translations(mesh: &SurfaceMesh, conditions: &[Condition]) -> Vec<DVec3> {
    if referenced(mesh, conditions).any(|c| matches!(c, Condition::Fixed(_))) {
        return Vec::new();
    }
    let (m, _) = line_plane_system(referenced(mesh, conditions));
    let dense = faer::Mat::<f64>::from_fn(3, 3, |i, j| m.col(j)[i]);
    let Ok(eig) = dense.self_adjoint_eigen(faer::Side::Lower) else {
        return Vec::new();
    };
    let scale = (0..3).map(|i| eig.S()[i].abs()).fold(1.0, f64::max);
    let u = eig.U();
    (0..3)
        .filter(|&i| eig.S()[i].abs() <= 1e-9 * scale)
        .map(|i| DVec3::new(u[(0, i)], u[(1, i)], u[(2, i)]))
        .collect()
}

/// A unit direction t along which every condition is invariant under translation, if there is
/// one ([`MinimalError::TranslationInvariant`]): none with a fixed vertex; otherwise a null vector
/// of $M = \sum_{\text{lines}}(I - dd^\top) + \sum_{\text{planes}} nn^\top$ (d, n unit), since
/// $t^\top M t = 0$ says exactly that t is parallel to every line and in every plane.
pub(crate) fn translation_direction(mesh: &SurfaceMesh, conditions: &[Condition]) -> Option<DVec3> {
    if referenced(mesh, conditions).any(|c| matches!(c, Condition::Fixed(_))) {
        return None;
    }
    let (m, _) = line_plane_system(referenced(mesh, conditions));
    let size = m.x_axis.length() + m.y_axis.length() + m.z_axis.length();
    if size == 0.0 {
        return Some(DVec3::X);
    }
    // M is symmetric positive semidefinite: its null space is orthogonal to its columns. Rank 2:
    // the largest cross product of two columns; rank 1: any vector orthogonal to the column.
    let cols = [m.x_axis, m.y_axis, m.z_axis];
    let cross = [
        cols[0].cross(cols[1]),
        cols[1].cross(cols[2]),
        cols[2].cross(cols[0]),
    ]
    .into_iter()
    .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
    .expect("three products");
    let t = if cross.length() > 1e-9 * size * size {
        cross.normalize()
    } else {
        let col = cols
            .into_iter()
            .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
            .expect("three columns");
        col.normalize().any_orthonormal_vector()
    };
    ((m * t).length() <= 1e-9 * size).then_some(t)
}

/// Orthonormal basis of the admissible directions of a vertex: k = 3 (free), 2 (plane), 1
/// (line) or 0 (fixed) vectors.
/// The Plateau problem's conditions: boundary (and unreferenced) vertices fixed where they are,
/// the others free.
pub(crate) fn boundary_fixed(mesh: &SurfaceMesh, pos: &Positions) -> Vec<Condition> {
    mesh.vertices()
        .map(|v| {
            if mesh.is_boundary_vertex(v) || mesh.is_unreferenced(v) {
                Condition::Fixed(pos[v])
            } else {
                Condition::Free
            }
        })
        .collect()
}

pub(crate) fn tangent_basis(c: &Condition) -> (usize, [DVec3; 3]) {
    match *c {
        Condition::Free => (3, [DVec3::X, DVec3::Y, DVec3::Z]),
        Condition::Fixed(_) => (0, [DVec3::ZERO; 3]),
        Condition::OnLine { direction, .. } => {
            (1, [direction.normalize(), DVec3::ZERO, DVec3::ZERO])
        }
        Condition::InPlane { normal, .. } => {
            let n = normal.normalize();
            let a = n.any_orthonormal_vector();
            (2, [a, n.cross(a), DVec3::ZERO])
        }
    }
}

/// The closest admissible position to `p` under condition `c`: `p` itself for a free vertex,
/// the fixed value, or the orthogonal projection onto the line or plane of Definition 47.
pub fn project_onto(c: &Condition, p: DVec3) -> DVec3 {
    project(c, p)
}

/// The closest admissible position to `p` under condition `c`.
pub(crate) fn project(c: &Condition, p: DVec3) -> DVec3 {
    match *c {
        Condition::Free => p,
        Condition::Fixed(q) => q,
        Condition::OnLine { point, direction } => {
            let d = direction.normalize();
            point + (p - point).dot(d) * d
        }
        Condition::InPlane { point, normal } => {
            let n = normal.normalize();
            p - (p - point).dot(n) * n
        }
    }
}

/// The norm of a vector's component along the admissible directions of `c`.
fn free_component_norm(c: &Condition, g: DVec3) -> f64 {
    match *c {
        Condition::Free => g.length(),
        Condition::Fixed(_) => 0.0,
        Condition::OnLine { direction, .. } => g.dot(direction.normalize()).abs(),
        Condition::InPlane { normal, .. } => {
            let n = normal.normalize();
            (g - g.dot(n) * n).length()
        }
    }
}

/// The convergence measure of Corollary 48: $\max_v |P_v \nabla_v\operatorname{area}|$ with
/// $P_v$ the projection onto the admissible directions of vertex v (identity for `Free`, the line
/// direction for `OnLine`, the plane for `InPlane`, zero for `Fixed`).
///
/// # Panics
/// If `conditions` and `gradient` differ in length.
#[track_caller]
pub fn free_gradient_norm(conditions: &[Condition], gradient: &VertexData<DVec3>) -> f64 {
    assert_eq!(conditions.len(), gradient.len(), "one condition per vertex");
    conditions
        .iter()
        .zip(gradient.as_slice())
        .map(|(c, g)| free_component_norm(c, *g))
        .fold(0.0, f64::max)
}

/// Settings of [`pinkall_polthier`] and [`solve_minimal`](super::solve_minimal).
#[derive(Clone, Debug, PartialEq)]
pub struct MinimalSettings {
    /// Largest number of iterations, both phases together.
    pub max_iterations: usize,
    /// Converged when the free area-gradient norm is ≤ `tolerance` × its initial value.
    pub tolerance: f64,
    /// Already converged (zero iterations) when the initial free gradient norm is ≤
    /// `absolute_tolerance` × the mean edge length.
    pub absolute_tolerance: f64,
    /// A face with 2·area/ℓ_max² ≤ this value counts as degenerate (about the sine of its
    /// smallest angle; see [`degenerate_faces`](crate::geometry::degenerate_faces)).
    pub degenerate_tolerance: f64,
    /// Whether [`solve_minimal`](super::solve_minimal) finishes with Newton's method.
    pub newton: bool,
    /// Switch to Newton once the gradient ratio is below this value.
    pub switch_ratio: f64,
    /// Switch to Newton after `stall_steps` consecutive Pinkall–Polthier steps that reduce the
    /// gradient ratio by less than this factor (ratio_{i+1} > stall_factor · ratio_i).
    pub stall_factor: f64,
    /// See `stall_factor`.
    pub stall_steps: usize,
    /// Initial Levenberg–Marquardt damping μ of the Newton phase, in [0, 1e8] (1e8 is the
    /// largest damping tried before the system is declared indefinite).
    pub initial_damping: f64,
    /// Whether [`solve_minimal`](super::solve_minimal) may flip edges towards the Delaunay
    /// criterion ([`delaunay_flips`](crate::geometry::delaunay_flips)) when the connectivity
    /// stands in the way: before the Newton phase, and again whenever Newton stops short of the
    /// tolerance. On a fixed connectivity a minimising sequence of the discrete area can
    /// collapse triangles instead of reaching a critical point (measured on Enneper's and the
    /// helicoid's problems: the smallest angle falls to 0 while the gradient ratio stalls at
    /// 7e-4 and 0.3); see `benches/results/2026-12-14-minimal.md`. It also lets the solver open
    /// boundary triangles that collapsed onto their boundary edge
    /// ([`open_collapsed_triangles`](super::boundary_collapse::open_collapsed_triangles)), the
    /// one collapse a flip cannot remove.
    pub delaunay_flips: bool,
    /// With `delaunay_flips`: when Newton converges on a connectivity that is not Delaunay (an
    /// edge whose opposite angles exceed π by 1e-3), flip and solve on, at most three times
    /// per level (the rounds the sliver rule uses too), so that the result is a critical point
    /// on a Delaunay mesh where those rounds suffice. Off by default: on flip-heavy problems it
    /// lowers the area by 1e-6–1e-4 relative for 50–80% more iterations
    /// (`benches/results/2026-12-20-boundary-collapse.md`).
    pub delaunay_at_convergence: bool,
    /// Uniform 1-to-4 refinements in the coarse-to-fine schedule of
    /// [`solve_minimal_schedule`](super::solve_minimal_schedule): solve, refine, solve, … with
    /// this many refinements (0: a single solve).
    pub refinement_levels: u32,
    /// Fill-reducing ordering of the Newton system.
    pub newton_ordering: NewtonOrdering,
}

/// The fill-reducing ordering of the sparse Cholesky factorisation of the Newton system.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum NewtonOrdering {
    /// Nested dissection for blocks of 5,000 DOFs or more, AMD below (on the 10k-vertex
    /// catenoid band the normal block factors in 7.6 ms with it against 8.0 ms with AMD). The
    /// volume-constrained Newton system ([`solve_cmc`](super::solve_cmc)) takes nested dissection,
    /// split at its first cut over two threads, from 15,000 DOFs, and AMD below.
    #[default]
    Auto,
    /// Approximate minimum degree (faer's).
    Amd,
    /// Geometric nested dissection of the vertex graph
    /// ([`nested_dissection`](crate::linalg::nested_dissection::nested_dissection)), each
    /// vertex's DOFs numbered together.
    NestedDissection,
}

impl Default for MinimalSettings {
    fn default() -> Self {
        MinimalSettings {
            max_iterations: 1000,
            tolerance: 1e-10,
            absolute_tolerance: 1e-12,
            degenerate_tolerance: 1e-10,
            newton: true,
            switch_ratio: 1e-3,
            stall_factor: 0.9,
            stall_steps: 5,
            initial_damping: 1e-6,
            delaunay_flips: true,
            delaunay_at_convergence: false,
            refinement_levels: 0,
            newton_ordering: NewtonOrdering::Auto,
        }
    }
}

impl MinimalSettings {
    pub(crate) fn validate(&self) -> Result<(), MinimalError> {
        let positive = |name, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(MinimalError::InvalidSetting {
                    name,
                    value,
                    reason: "must be finite and non-negative",
                })
            }
        };
        positive("tolerance", self.tolerance)?;
        positive("absolute_tolerance", self.absolute_tolerance)?;
        positive("degenerate_tolerance", self.degenerate_tolerance)?;
        positive("switch_ratio", self.switch_ratio)?;
        positive("stall_factor", self.stall_factor)?;
        positive("initial_damping", self.initial_damping)?;
        if self.initial_damping > super::newton::MAX_DAMPING {
            // Newton's method stops as indefinite once μ exceeds this: it would not take a
            // single step.
            return Err(MinimalError::InvalidSetting {
                name: "initial_damping",
                value: self.initial_damping,
                reason: "must not exceed 1e8, the largest damping Newton's method tries",
            });
        }
        Ok(())
    }
}

/// Which method produced an iterate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// A Pinkall–Polthier step (Algorithm 55).
    PinkallPolthier,
    /// A damped Newton step on the area functional.
    Newton,
    /// A damped Newton step restricted to motion along the vertex normals.
    NormalNewton,
    /// An area-gradient descent step ([`gradient_descent`](super::gradient_descent)).
    GradientDescent,
    /// A nonlinear conjugate gradient step ([`nonlinear_cg`](super::nonlinear_cg)).
    Ncg,
    /// A step of Dziuk's implicit mean curvature flow ([`mean_curvature_flow`](super::mean_curvature_flow)).
    Mcf,
}

/// The monitors of one iteration $M_i \to M_{i+1}$.
#[derive(Clone, Debug, PartialEq)]
pub struct IterationRecord {
    /// Iteration number i + 1 (the index of the new surface).
    pub iteration: usize,
    /// Which method made the step.
    pub phase: Phase,
    /// area(M_{i+1}).
    pub area: f64,
    /// $E_D(F_i)$ on the metric of $M_i$ (Pinkall–Polthier steps only).
    pub dirichlet_energy: Option<f64>,
    /// $E_C(F_i) = E_D(F_i) - \operatorname{area}(M_{i+1})$ (Definition 53; Pinkall–Polthier steps only).
    pub conformal_energy: Option<f64>,
    /// Free area-gradient norm of M_{i+1} ([`free_gradient_norm`]).
    pub gradient_norm: f64,
    /// `gradient_norm` divided by the initial one.
    pub gradient_ratio: f64,
    /// Largest vertex displacement $\max_v|M_{i+1}(v) - M_i(v)|$.
    pub step: f64,
    /// Smallest triangle angle of M_{i+1}, radians.
    pub min_angle: f64,
    /// Levenberg–Marquardt damping μ used (Newton steps only).
    pub damping: Option<f64>,
}

/// An area increase from one iterate to the next by more than round-off (64 ε · area): for a
/// Pinkall–Polthier step, a violation of Proposition 56.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaIncrease {
    /// The iteration i + 1 whose surface has the larger area.
    pub iteration: usize,
    /// area(M_i).
    pub before: f64,
    /// area(M_{i+1}).
    pub after: f64,
}

/// One discrete harmonic map $F_i: M_i \to M_{i+1}$ (the input of Algorithm 61).
#[derive(Clone, Debug)]
pub struct HarmonicStep {
    /// The domain $M_i$, whose metric defines the harmonic map.
    pub domain: Positions,
    /// The image $M_{i+1} = F_i(M_i)$, the values of the map at the vertices.
    pub image: Positions,
    /// $E_D(F_i) = \tfrac12\sum_c F_c^\top L(M_i) F_c$ (Polthier eq. (2.3)).
    pub dirichlet_energy: f64,
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// The initial surface already met the absolute tolerance: no iteration was done.
    AlreadyConverged,
    /// The gradient ratio reached the tolerance.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// Newton's line search found no decrease of area or gradient (round-off floor).
    LineSearchFailed,
    /// The observer asked to stop (e.g. on Ctrl-C).
    Interrupted,
    /// No damping up to 1e8 made Newton's system positive definite, typically because a
    /// triangle has collapsed (against the boundary, where no edge flip can remove it); the
    /// result holds the last surface.
    Indefinite,
    /// Newton crawled while a boundary triangle collapsed onto its boundary edge, and the
    /// level had already opened such triangles as often as it may (three rounds; see
    /// [`open_collapsed_triangles`](super::boundary_collapse::open_collapsed_triangles)). Without
    /// `delaunay_flips` no triangle is opened, and Newton crawls until it stalls.
    BoundaryCollapse,
    /// Newton's method went on for `STALL_ITERATIONS` (200) iterations without halving the
    /// smallest gradient ratio it had reached, and edge flips (if enabled) changed nothing: it is
    /// crawling, typically because a triangle is degenerating where no flip helps, or because
    /// `delaunay_flips` is off. The result holds the last surface; its smallest angle tells.
    Stalled,
}

/// The outcome of a minimal-surface computation.
#[derive(Clone, Debug)]
pub struct MinimalResult {
    /// The final surface.
    pub positions: Positions,
    /// Whether the tolerance was met.
    pub converged: bool,
    /// Why the run ended.
    pub stop: StopReason,
    /// Iterations done (both phases).
    pub iterations: usize,
    /// One record per iteration.
    pub history: Vec<IterationRecord>,
    /// Free area-gradient norm of the (projected) initial surface.
    pub initial_gradient_norm: f64,
    /// Free area-gradient norm of the final surface.
    pub final_gradient_norm: f64,
    /// `final_gradient_norm / initial_gradient_norm` (0 when the initial norm is 0).
    pub gradient_ratio: f64,
    /// Area of the (projected) initial surface.
    pub initial_area: f64,
    /// Area of the final surface.
    pub final_area: f64,
    /// Steps whose area grew by more than round-off: violations of Proposition 56 for
    /// Pinkall–Polthier steps; for Newton steps the line search normally prevents them.
    pub area_increases: Vec<AreaIncrease>,
    /// Wall time of the Pinkall–Polthier phase, seconds.
    pub pinkall_polthier_seconds: f64,
    /// Wall time of the Newton phase, seconds.
    pub newton_seconds: f64,
    /// The last Pinkall–Polthier harmonic map $F_i: M_i \to M_{i+1}$, if any step was made on
    /// the final connectivity (edge flips after it discard it).
    pub last_harmonic_map: Option<HarmonicStep>,
    /// The final connectivity: the problem's mesh unless edges were flipped or the mesh refined.
    /// Vertex ids of the problem's mesh are kept by flips and by refinement.
    pub mesh: SurfaceMesh,
    /// The condition of every vertex of `mesh`.
    pub conditions: Vec<Condition>,
    /// Edge flips done towards the Delaunay criterion (all levels).
    pub flips: usize,
    /// Boundary triangles opened because their interior vertex had been pressed onto their
    /// boundary edge (all levels; see
    /// [`open_collapsed_triangles`](super::boundary_collapse::open_collapsed_triangles)).
    pub opened_triangles: usize,
    /// Interior vertices of valence three removed with their flattened star (the constant mean
    /// curvature solve; see [`remove_flat_stars`](super::flat_stars::remove_flat_stars)). They
    /// stay in `mesh` and `positions`, on no triangle, and are fixed in `conditions`.
    pub removed_vertices: usize,
    /// One summary per level of the coarse-to-fine schedule (one entry without refinement).
    pub levels: Vec<LevelRecord>,
}

/// The summary of one level of [`solve_minimal_schedule`](super::solve_minimal_schedule).
#[derive(Clone, Debug, PartialEq)]
pub struct LevelRecord {
    /// Level 0 is the problem's mesh, level k its k-th uniform refinement.
    pub level: u32,
    /// Vertices of the level's mesh.
    pub vertices: usize,
    /// Faces of the level's mesh.
    pub faces: usize,
    /// Iterations done on this level.
    pub iterations: usize,
    /// Edge flips done on this level.
    pub flips: usize,
    /// Final area on this level.
    pub area: f64,
    /// Final free gradient ratio on this level (relative to the level's initial surface).
    pub gradient_ratio: f64,
    /// Whether this level met the tolerance.
    pub converged: bool,
    /// Wall time of this level, seconds.
    pub seconds: f64,
}

/// The Pinkall–Polthier step $M_i \mapsto M_{i+1} = F_i(M_i)$ on a fixed connectivity, keeping one
/// [`P1HarmonicSolver`] (pattern and symbolic factorisation) for all steps.
#[derive(Debug)]
pub struct PinkallPolthier {
    solver: P1HarmonicSolver,
}

impl PinkallPolthier {
    /// Analyses the mesh under the per-vertex conditions.
    ///
    /// # Errors
    /// [`MinimalError::Harmonic`] for conditions of the wrong length or with a zero direction.
    pub fn new(mesh: &SurfaceMesh, conditions: &[Condition]) -> Result<Self, MinimalError> {
        Ok(PinkallPolthier {
            solver: P1HarmonicSolver::new(mesh, conditions, 3)?,
        })
    }

    /// [`PinkallPolthier::new`] with explicit solver options, e.g. `reuse: None` to refactor
    /// numerically on every step instead of preconditioning with the last factorisation.
    ///
    /// # Errors
    /// As [`PinkallPolthier::new`].
    pub fn with_options(
        mesh: &SurfaceMesh,
        conditions: &[Condition],
        options: &crate::linalg::DirichletOptions,
    ) -> Result<Self, MinimalError> {
        Ok(PinkallPolthier {
            solver: P1HarmonicSolver::with_options(mesh, conditions, 3, options)?,
        })
    }

    /// How the last step's linear solve went (factored, or CG iterations on the last factor).
    pub fn last_solve(&self) -> crate::linalg::SolveStats {
        self.solver.last_solve()
    }

    /// One step of Algorithm 55: the discrete harmonic map $F_i$ on the metric of `m_i` with the
    /// boundary conditions, $\min_F E_D(F: M_i \to \mathbb R^3)$.
    ///
    /// # Errors
    /// [`MinimalError::Harmonic`] for a degenerate face of `m_i` or a failed solve.
    pub fn step(
        &mut self,
        mesh: &SurfaceMesh,
        m_i: &Positions,
    ) -> Result<HarmonicStep, MinimalError> {
        let f_i = self.solver.solve(mesh, m_i)?;
        Ok(HarmonicStep {
            domain: m_i.clone(),
            image: f_i.values,
            dirichlet_energy: f_i.energy,
        })
    }
}

/// An increase of area from `before` to `after` beyond rounding (64 ulps), as recorded against
/// the monotonicity of Proposition 56.
pub(crate) fn area_increase(iteration: usize, before: f64, after: f64) -> Option<AreaIncrease> {
    (after > before + 64.0 * f64::EPSILON * before).then_some(AreaIncrease {
        iteration,
        before,
        after,
    })
}

/// The largest vertex displacement from `a` to `b` (the `step` of an [`IterationRecord`]).
pub(crate) fn max_displacement(a: &Positions, b: &Positions) -> f64 {
    a.as_slice()
        .iter()
        .zip(b.as_slice())
        .map(|(a, b)| (*b - *a).length())
        .fold(0.0, f64::max)
}

/// What a run calls after every iteration: the record and the new surface; `Break` stops.
pub(crate) type Observer<'a> =
    dyn FnMut(&IterationRecord, &SurfaceMesh, &Positions) -> ControlFlow<()> + 'a;

/// The state of a run shared by the two phases.
pub(crate) struct Run<'a> {
    pub(crate) problem: &'a MinimalProblem,
    /// The current connectivity (the problem's, or after edge flips), shared with the phases
    /// that hold it while they update the run.
    pub(crate) mesh: Arc<SurfaceMesh>,
    pub(crate) flips: usize,
    pub(crate) settings: &'a MinimalSettings,
    pub(crate) m: Positions,
    pub(crate) area: f64,
    /// ∇area (eq. (3.3)) of the current surface on the current connectivity.
    pub(crate) gradient: VertexData<DVec3>,
    pub(crate) gradient_norm: f64,
    pub(crate) initial_gradient_norm: f64,
    pub(crate) initial_area: f64,
    pub(crate) history: Vec<IterationRecord>,
    pub(crate) area_increases: Vec<AreaIncrease>,
    pub(crate) last_map: Option<HarmonicStep>,
    pub(crate) pp_seconds: f64,
    pub(crate) newton_seconds: f64,
    pub(crate) already_converged: bool,
    /// Called with every new iteration record and surface (progress display, checkpoints); a
    /// `Break` ends the run after that iteration.
    pub(crate) observer: Box<Observer<'a>>,
    /// Whether the observer asked to stop.
    pub(crate) interrupted: bool,
    /// The vertex adjacency pattern of `mesh` when it was built ahead ([`Run::start_with`]),
    /// with the mesh it belongs to, until Newton's phase takes it
    /// ([`Run::take_vertex_pattern`]).
    vertex_pattern: Option<(Arc<SurfaceMesh>, Arc<P1Pattern>)>,
}

impl<'a> Run<'a> {
    pub(crate) fn start(
        problem: &'a MinimalProblem,
        settings: &'a MinimalSettings,
    ) -> Result<Self, MinimalError> {
        Self::start_with(problem, settings, false)
    }

    /// [`Run::start`], with the vertex adjacency pattern of the problem's mesh built beside its
    /// passes if `vertex_pattern` (for a Newton phase that starts at once: at 10k vertices
    /// `P1Pattern::new` is 1.5–2 ms of one thread, the passes here run on two).
    pub(crate) fn start_with(
        problem: &'a MinimalProblem,
        settings: &'a MinimalSettings,
        vertex_pattern: bool,
    ) -> Result<Self, MinimalError> {
        crate::linalg::warm_up();
        problem.validate()?;
        settings.validate()?;
        if let Some(centre) = scaling_centre(&problem.mesh, &problem.conditions, &problem.initial) {
            return Err(MinimalError::ShrinksToPoint { centre });
        }
        if let Some(direction) = translation_direction(&problem.mesh, &problem.conditions) {
            return Err(MinimalError::TranslationInvariant { direction });
        }
        let mesh = &problem.mesh;
        let m: Positions = mesh
            .vertices()
            .map(|v| project(&problem.conditions[v.idx()], problem.initial[v]))
            .collect();
        // Two passes over the surface at a time, each on its own thread.
        let (degenerate, g) = rayon::join(
            || check_degenerate(mesh, &m, settings.degenerate_tolerance, 0),
            || geometry::area_gradient(mesh, &m),
        );
        degenerate?;
        let gn = free_gradient_norm(&problem.conditions, &g);
        let ((area, mean_edge), (own, pattern)) = rayon::join(
            || {
                let lengths = geometry::edge_lengths(mesh, &m);
                let sum = lengths.as_slice().iter().sum::<f64>();
                (
                    geometry::total_area(mesh, &m),
                    sum / lengths.len().max(1) as f64,
                )
            },
            || {
                rayon::join(
                    || Arc::new(mesh.clone()),
                    || vertex_pattern.then(|| Arc::new(P1Pattern::new(mesh))),
                )
            },
        );
        let vertex_pattern = pattern.map(|p| (Arc::clone(&own), p));
        Ok(Run {
            problem,
            mesh: own,
            flips: 0,
            settings,
            m,
            area,
            gradient: g,
            gradient_norm: gn,
            initial_gradient_norm: gn,
            initial_area: area,
            history: Vec::new(),
            area_increases: Vec::new(),
            last_map: None,
            pp_seconds: 0.0,
            newton_seconds: 0.0,
            already_converged: gn <= settings.absolute_tolerance * mean_edge,
            observer: Box::new(|_, _, _| ControlFlow::Continue(())),
            interrupted: false,
            vertex_pattern,
        })
    }

    /// The vertex adjacency pattern built by [`Run::start_with`], if it is still that of the
    /// current connectivity (no flips or openings since); taken, so that the run holds no old
    /// mesh.
    pub(crate) fn take_vertex_pattern(&mut self) -> Option<Arc<P1Pattern>> {
        self.vertex_pattern
            .take()
            .and_then(|(mesh, pattern)| Arc::ptr_eq(&mesh, &self.mesh).then_some(pattern))
    }

    pub(crate) fn ratio(&self) -> f64 {
        if self.initial_gradient_norm > 0.0 {
            self.gradient_norm / self.initial_gradient_norm
        } else {
            0.0
        }
    }

    pub(crate) fn converged(&self) -> bool {
        self.already_converged || self.ratio() <= self.settings.tolerance
    }

    pub(crate) fn iterations(&self) -> usize {
        self.history.len()
    }

    /// Not converged, not interrupted and below the iteration limit.
    pub(crate) fn running(&self) -> bool {
        !self.converged() && !self.interrupted && self.iterations() < self.settings.max_iterations
    }

    /// Accepts `m_next` as the next iterate and records its monitors.
    pub(crate) fn accept(
        &mut self,
        m_next: Positions,
        phase: Phase,
        dirichlet_energy: Option<f64>,
        damping: Option<f64>,
    ) -> Result<(), MinimalError> {
        self.accept_with_gradient(m_next, None, phase, dirichlet_energy, damping)
    }

    /// [`Run::accept`] with the area gradient at `m_next` if the caller has computed it.
    pub(crate) fn accept_with_gradient(
        &mut self,
        m_next: Positions,
        gradient: Option<VertexData<DVec3>>,
        phase: Phase,
        dirichlet_energy: Option<f64>,
        damping: Option<f64>,
    ) -> Result<(), MinimalError> {
        let mesh = &self.mesh;
        let iteration = self.iterations() + 1;
        // Two independent halves of the work, one per thread (each is a pass over the mesh).
        let (checked, (gradient, step)) = rayon::join(
            || -> Result<(f64, f64), MinimalError> {
                check_degenerate(mesh, &m_next, self.settings.degenerate_tolerance, iteration)?;
                let min_angle = geometry::min_angle(mesh, &m_next).unwrap_or(0.0);
                Ok((geometry::total_area(mesh, &m_next), min_angle))
            },
            || {
                let g = gradient.unwrap_or_else(|| geometry::area_gradient(mesh, &m_next));
                let norm = free_gradient_norm(&self.problem.conditions, &g);
                ((g, norm), max_displacement(&self.m, &m_next))
            },
        );
        let (area, min_angle) = checked?;
        self.area_increases
            .extend(area_increase(iteration, self.area, area));
        (self.gradient, self.gradient_norm) = gradient;
        self.area = area;
        self.m = m_next;
        let ratio = self.ratio();
        self.history.push(IterationRecord {
            iteration,
            phase,
            area,
            dirichlet_energy,
            conformal_energy: dirichlet_energy.map(|e| e - area), // Def. 53, eq. (3.12)
            gradient_norm: self.gradient_norm,
            gradient_ratio: ratio,
            step,
            min_angle,
            damping,
        });
        if let Some(last) = self.history.last() {
            if (self.observer)(last, &self.mesh, &self.m).is_break() {
                self.interrupted = true;
            }
        }
        Ok(())
    }

    /// Pinkall–Polthier steps until converged, out of iterations, or `switch` says stop.
    pub(crate) fn pinkall_polthier_phase(
        &mut self,
        mut switch: impl FnMut(&[IterationRecord]) -> bool,
    ) -> Result<(), MinimalError> {
        if !self.running() {
            return Ok(());
        }
        let t = Instant::now();
        let mesh = Arc::clone(&self.mesh);
        // Split large systems at a nested dissection of the surface the phase starts from.
        let options = crate::linalg::DirichletOptions {
            split_min: Some(crate::linalg::dirichlet::DISSECTION_SPLIT_MIN_UNKNOWNS),
            split_points: Some(self.m.as_slice().to_vec()),
            ..Default::default()
        };
        let mut pp = PinkallPolthier::with_options(&mesh, &self.problem.conditions, &options)?;
        while self.running() {
            let f_i = pp.step(&mesh, &self.m)?;
            let (image, energy) = (f_i.image.clone(), f_i.dirichlet_energy);
            self.last_map = Some(f_i);
            self.accept(image, Phase::PinkallPolthier, Some(energy), None)?;
            if switch(&self.history) {
                break;
            }
        }
        self.pp_seconds += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Flips edges of the current surface towards the Delaunay criterion; returns the number of
    /// flips. The positions and conditions stay valid (flips keep the vertices).
    pub(crate) fn flip(&mut self) -> Result<usize, MinimalError> {
        // Most calls find nothing to flip; this check is cheaper than setting up the flips.
        if geometry::is_delaunay(&self.mesh, &self.m, FLIP_ANGLE_TOLERANCE) {
            return Ok(0);
        }
        let out = geometry::delaunay_flips(&self.mesh, &self.m, FLIP_ANGLE_TOLERANCE, usize::MAX)
            .map_err(|e| MinimalError::Flip(e.to_string()))?;
        if out.flips > 0 {
            self.mesh = Arc::new(out.mesh);
            self.flips += out.flips;
            self.last_map = None;
            self.gradient = geometry::area_gradient(&self.mesh, &self.m);
            self.gradient_norm = free_gradient_norm(&self.problem.conditions, &self.gradient);
            self.area = geometry::total_area(&self.mesh, &self.m);
        }
        Ok(out.flips)
    }

    pub(crate) fn finish(self, stop: Option<StopReason>) -> MinimalResult {
        let stop = if self.already_converged {
            StopReason::AlreadyConverged
        } else if self.converged() {
            StopReason::Converged
        } else if self.interrupted {
            StopReason::Interrupted
        } else {
            stop.unwrap_or(StopReason::MaxIterations)
        };
        let level = LevelRecord {
            level: 0,
            vertices: self.mesh.n_vertices(),
            faces: self.mesh.n_faces(),
            iterations: self.history.len(),
            flips: self.flips,
            area: self.area,
            gradient_ratio: self.ratio(),
            converged: matches!(stop, StopReason::Converged | StopReason::AlreadyConverged),
            seconds: self.pp_seconds + self.newton_seconds,
        };
        MinimalResult {
            converged: matches!(stop, StopReason::Converged | StopReason::AlreadyConverged),
            stop,
            iterations: self.history.len(),
            gradient_ratio: self.ratio(),
            history: self.history,
            initial_gradient_norm: self.initial_gradient_norm,
            final_gradient_norm: self.gradient_norm,
            initial_area: self.initial_area,
            final_area: self.area,
            area_increases: self.area_increases,
            pinkall_polthier_seconds: self.pp_seconds,
            newton_seconds: self.newton_seconds,
            last_harmonic_map: self.last_map,
            positions: self.m,
            levels: vec![level],
            mesh: Arc::unwrap_or_clone(self.mesh),
            conditions: self.problem.conditions.clone(),
            flips: self.flips,
            opened_triangles: 0,
            removed_vertices: 0,
        }
    }
}

/// An edge is flipped only if its opposite angles exceed π by more than this (radians), so that
/// the right angles of a split rectangle are left alone and no edge is flipped back and forth.
const FLIP_ANGLE_TOLERANCE: f64 = 1e-3;

pub(crate) fn check_degenerate(
    mesh: &SurfaceMesh,
    pos: &Positions,
    tol: f64,
    iteration: usize,
) -> Result<(), MinimalError> {
    if let Some(&face) = geometry::degenerate_faces(mesh, pos, tol).first() {
        let [p, q, r] = mesh.face_vertices(face).map(|v| pos[v]);
        let lmax = (q - p)
            .length_squared()
            .max((r - q).length_squared())
            .max((p - r).length_squared());
        return Err(MinimalError::Degenerate {
            face,
            iteration,
            ratio: (q - p).cross(r - p).length() / lmax,
        });
    }
    Ok(())
}

/// Algorithm 55 alone: Pinkall–Polthier steps $M_{i+1} = F_i(M_i)$ until the free area-gradient
/// norm is ≤ `tolerance` × its initial value or `max_iterations` steps are done.
///
/// A run that does not converge returns `converged: false` with the achieved ratio; it is not an
/// error.
///
/// # Errors
/// Invalid problem or settings ([`MinimalError::DimensionMismatch`], [`MinimalError::NonFinite`],
/// [`MinimalError::UnreferencedVertex`], [`MinimalError::InvalidSetting`],
/// [`MinimalError::Solve`]); [`MinimalError::Degenerate`] when a triangle of an iterate (or of the
/// initial surface) degenerates; [`MinimalError::Harmonic`] if a harmonic solve fails.
pub fn pinkall_polthier(
    problem: &MinimalProblem,
    settings: &MinimalSettings,
) -> Result<MinimalResult, MinimalError> {
    let mut run = Run::start(problem, settings)?;
    run.pinkall_polthier_phase(|_| false)?;
    Ok(run.finish(None))
}
