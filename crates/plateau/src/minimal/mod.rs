//! Discrete minimal surfaces (Polthier §3.2–3.5; Wardetzky §3.4).
//!
//! - [`mean_curvature`]: the discrete mean curvature vector as the area gradient (Polthier
//!   Definition 46, eq. (3.8)), the mean curvature functional and function of Wardetzky Lemma 3.6
//!   and Definition 3.8, and a signed scalar mean curvature;
//! - [`pinkall_polthier`](mod@pinkall_polthier): Algorithm 55, the iteration of discrete harmonic maps
//!   $F_i: M_i \to M_{i+1}$ under the boundary conditions of Definition 47, with the monitors of
//!   Corollary 54 and Proposition 56;
//! - [`newton`]: a Newton finish on the area functional with its exact Hessian, and
//!   [`solve_minimal`], which runs the Pinkall–Polthier phase and then Newton;
//! - [`boundary_collapse`]: opening boundary triangles whose interior vertex the minimisation
//!   pressed onto their boundary edge, the one collapse an edge flip cannot remove;
//! - [`conjugate_surface`](mod@conjugate_surface): the conjugate minimal surface by Algorithm 61,
//!   with the checks of Theorem 60 and the periods of a non-simply-connected surface;
//! - [`symmetry_lines`]: the straightness and planarity checks of Theorem 57.4 on the conjugate;
//! - [`schwarz`]: Figure 3.2, the Schwarz P unit cell from the conjugate of the D quarter.
//! - [`index`](mod@index): the second variation of area at a critical surface restricted to normal
//!   variations, its Morse index and lowest eigenvalues.
//!
//! **Convergence** is measured by the area gradient restricted to the free degrees of freedom
//! (Corollary 48): the largest norm over vertices of its component along the admissible
//! directions of the vertex (all of R³ for a free vertex, the line of an `OnLine` vertex, the
//! plane of an `InPlane` vertex, nothing for a fixed one). A run has converged when that norm is
//! at most `tolerance` times its initial value, or at most `absolute_tolerance` times the mean
//! edge length at the start (then no iteration is done).

pub mod boundary_collapse;
pub mod cmc;
pub mod conjugate_surface;
pub mod descent;
pub mod flat_stars;
pub mod index;
pub mod mcf;
pub mod mean_curvature;
pub mod newton;
pub mod pinkall_polthier;
pub mod schwarz;
pub mod symmetry_lines;

pub use cmc::{
    solve_cmc, solve_cmc_observed, solve_cmc_using, volume_multiplier, CmcMethod, CmcProblem,
    CmcResult,
};
pub use conjugate_surface::{conjugate_surface, ConjugateSurface, MidpointMesh};
pub use descent::{
    area_change, gradient_descent, gradient_descent_observed, nonlinear_cg, nonlinear_cg_observed,
    project_admissible,
};
pub use index::{
    morse_index, normal_area_hessian, symmetry_conditions, IndexOptions, MorseIndex,
    VolumeConstraint,
};
pub use mcf::{default_time_step, mean_curvature_flow, mean_curvature_flow_observed};
pub use mean_curvature::{
    mean_curvature_function, mean_curvature_functional, mean_curvature_vector,
    scalar_mean_curvature, vertex_normals, MeanCurvatureMass,
};
pub use newton::{
    area_hessian, refine_midpoints, solve_minimal, solve_minimal_controlled,
    solve_minimal_observed, solve_minimal_schedule, AreaHessian,
};
pub use pinkall_polthier::{
    free_gradient_norm, pinkall_polthier, project_onto, AreaIncrease, HarmonicStep,
    IterationRecord, LevelRecord, MinimalProblem, MinimalResult, MinimalSettings, NewtonOrdering,
    Phase, PinkallPolthier, StopReason,
};

use crate::geometry::DVec3;
use crate::mesh::{FaceId, VertexId};

/// Errors of the minimal-surface layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MinimalError {
    /// A per-element array has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The required length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// A position is NaN or infinite.
    #[error("{vertex} has a non-finite position")]
    NonFinite {
        /// The first offending vertex.
        vertex: VertexId,
    },
    /// A vertex belongs to no triangle but is not fixed, so its position is undetermined.
    #[error("{vertex} belongs to no triangle and must be fixed")]
    UnreferencedVertex {
        /// The offending vertex.
        vertex: VertexId,
    },
    /// A setting is outside its domain.
    #[error("setting {name} = {value} is invalid: {reason}")]
    InvalidSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The domain it must lie in.
        reason: &'static str,
    },
    /// A triangle degenerated (relative area below the degeneracy tolerance): the iteration
    /// cannot continue (Proposition 56 assumes angles bounded away from 0 and π).
    #[error("{face} degenerated at iteration {iteration} (2·area/ℓ_max² = {ratio:e})")]
    Degenerate {
        /// The first degenerate face.
        face: FaceId,
        /// The iteration whose result contains it (0: the initial surface).
        iteration: usize,
        /// Its 2·area/ℓ_max², about the sine of its smallest angle.
        ratio: f64,
    },
    /// The regularised Newton system stayed indefinite for every damping tried (constant mean
    /// curvature; [`solve_minimal`] ends the level with [`StopReason::Indefinite`] instead).
    #[error(
        "Newton system not positive definite at iteration {iteration} even with damping {mu:e}"
    )]
    Indefinite {
        /// The iteration.
        iteration: usize,
        /// The largest damping tried.
        mu: f64,
    },
    /// The volume constraint could not be restored: Newton's method on the step along the
    /// volume gradient did not reach the prescribed volume (a step too long, or a surface whose
    /// admissible volume gradient vanishes).
    #[error("volume {volume} could not be restored to {target} at iteration {iteration}")]
    VolumeRestoration {
        /// The iteration (0: the initial surface).
        iteration: usize,
        /// The volume reached.
        volume: f64,
        /// The prescribed volume.
        target: f64,
    },
    /// A finite-element operator could not be assembled.
    #[error(transparent)]
    Fem(#[from] crate::fem::FemError),
    /// A harmonic map could not be computed.
    #[error(transparent)]
    Harmonic(#[from] crate::harmonic::HarmonicError),
    /// A linear solve failed.
    #[error(transparent)]
    Solve(#[from] crate::linalg::SolveError),
    /// Edge flips or refinement produced an invalid connectivity (an internal error).
    #[error("edge flips or refinement broke the mesh: {0}")]
    Flip(String),
    /// Refining the problem (placing new boundary vertices) failed.
    #[error("refinement to level {level} failed: {reason}")]
    Refine {
        /// The level being built.
        level: u32,
        /// Why.
        reason: String,
    },
    /// Every vertex condition is unchanged by scaling about one point c (every vertex free,
    /// say, or every fixed vertex at c and every line and plane through it). Scaling the surface
    /// by s about c scales its area by s², so $\langle\nabla\operatorname{area}(x), x - c\rangle
    /// = 2\operatorname{area}(x) > 0$ (Euler's relation for the area, homogeneous of degree 2):
    /// the area has no critical point, and a minimiser shrinks the surface to c. A closed
    /// surface needs a volume constraint ([`solve_cmc`]).
    #[error(
        "the area has no critical point: every vertex condition is unchanged by scaling about \
         {centre:.6}, so minimising the area shrinks the surface towards that point (⟨∇area, x − c⟩ \
         = 2·area); fix part of the boundary, or prescribe a volume"
    )]
    ShrinksToPoint {
        /// A point c about which every condition is invariant (for free vertices alone, the
        /// centroid of the initial surface).
        centre: DVec3,
    },
    /// Every vertex condition is unchanged by translation along one direction t (no vertex
    /// fixed, every line parallel to t, every plane containing it): any translate of a critical
    /// surface is one, so no minimum is isolated, and the harmonic map's system (Algorithm 55)
    /// and Newton's are singular along t.
    #[error(
        "the problem is unchanged by translation along {direction:.6}: any translate of a solution \
         is one, and the solver's systems are singular; fix a vertex, or give a condition that \
         holds the surface in that direction"
    )]
    TranslationInvariant {
        /// A unit direction t along which every condition is invariant.
        direction: DVec3,
    },
}
