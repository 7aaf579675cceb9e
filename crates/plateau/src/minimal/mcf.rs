//! Implicit mean curvature flow in Dziuk's semi-implicit form (G. Dziuk, *An algorithm for
//! evolutionary surfaces*, Numer. Math. 58, 1991), the third alternative to the
//! Pinkall–Polthier iteration (Polthier Algorithm 55) kept for comparison.
//!
//! Each step solves, on the metric of the current surface $M_n$,
//! $$(\mathcal M_n + \tau L_n)\,x_{n+1} = \mathcal M_n\,x_n$$
//! for the three coordinate functions at once, with $L_n$ the positive semidefinite cotan
//! stiffness matrix (Polthier eq. (2.7)–(2.8)) and $\mathcal M_n$ the Galerkin P1 mass matrix of
//! $M_n$, both recomputed every step, under the boundary conditions of Definition 47. It is the
//! minimiser over admissible maps of
//! $\tfrac1{2\tau}\|x - x_n\|_{\mathcal M_n}^2 + E_D(x)$ (Polthier eq. (2.3)) and goes through
//! the same Dirichlet solve path as Algorithm 55 ([`DirichletSolver`], one symbolic
//! factorisation for all steps).
//!
//! **Monotone area.** Since $x_n$ is admissible and $E_D(\mathrm{id}_{M_n}) = \operatorname{area}
//! M_n$, the minimiser satisfies $E_D(x_{n+1}) + \tfrac1{2\tau}\|x_{n+1} - x_n\|^2_{\mathcal M_n}
//! \le \operatorname{area}M_n$, and the area of the image of any map is at most its Dirichlet
//! energy (the inequality behind Proposition 56), so
//! $\operatorname{area}M_{n+1} \le \operatorname{area}M_n - \tfrac1{2\tau}\|x_{n+1} - x_n\|^2_{\mathcal M_n}$
//! for every τ > 0. As τ → ∞ the step becomes the harmonic map of Algorithm 55; a finite τ
//! damps it: on the default catenoid problem τ equal to the initial area took 5195 steps to a
//! gradient ratio of 1e-6 against 5170 for Algorithm 55, and on a 16 × 4 catenoid τ = 0.1, 1, 10
//! and 100 times the area took 394, 371, 368 and 368 steps
//! (`benches/results/2026-12-14-methods.md`). With no constrained vertex (a closed surface) the flow shrinks the surface and has
//! no minimal limit.
//!
//! **Edge flips** (with `MinimalSettings::delaunay_flips`), as in the first-order descents
//! ([`super::descent`]): before the flow, and whenever a check every 10 steps finds a triangle
//! angle below 5° on a connectivity that is not Delaunay, the edges are flipped towards Delaunay
//! and the flow goes on with the pattern and factorisation of the new connectivity (at most 100
//! rounds). On the Enneper example the smallest angle after 2000 steps is then 32° (38 flips)
//! against 5.0° without, at an area lower by 1.2e-4 (gradient ratio 8.8e-4 against 9.1e-4). On
//! the helicoid example no triangle falls below 5° in 1000 steps, so nothing is flipped; flipping
//! at every check on a non-Delaunay mesh instead (180 flips) lowered its area from 9.22688 to
//! 9.21837 but left the gradient ratio at 0.94, and was not kept: the descents keep the
//! connectivity of meshes that are only briefly non-Delaunay, and so does the flow.

use faer::Mat;

use std::ops::ControlFlow;

use super::descent::{collapsing_off_delaunay, flip_rounds, Sink, FLIP_CHECK_EVERY, SLIVER_ANGLE};
use super::pinkall_polthier::{Phase, Run};
use super::{IterationRecord, MinimalError, MinimalProblem, MinimalResult, MinimalSettings};
use crate::fem::P1Pattern;
use crate::geometry::{self, DVec3, Positions};
use crate::linalg::{DirichletOptions, DirichletSolver};
use crate::mesh::SurfaceMesh;

/// The default time step of [`mean_curvature_flow`]: the area of the initial surface (a length²,
/// the natural time scale of the flow, large enough that the step is close to Algorithm 55's).
pub fn default_time_step(mesh: &SurfaceMesh, pos: &Positions) -> f64 {
    geometry::total_area(mesh, pos)
}

/// Dziuk's implicit mean curvature flow with time step `time_step` (> 0), until the free
/// area-gradient norm is ≤ `tolerance` × its initial value or `max_iterations` steps are done.
///
/// Each history record carries the Dirichlet energy $E_D(x_{n+1})$ on the metric of $M_n$ in
/// `dirichlet_energy`, so `conformal_energy` is $E_D - \operatorname{area} \ge 0$ as for
/// Algorithm 55.
///
/// # Errors
/// [`MinimalError::InvalidSetting`] for a time step that is not finite and positive; otherwise
/// as [`pinkall_polthier`](super::pinkall_polthier()).
pub fn mean_curvature_flow(
    problem: &MinimalProblem,
    settings: &MinimalSettings,
    time_step: f64,
) -> Result<MinimalResult, MinimalError> {
    mean_curvature_flow_observed(problem, settings, time_step, |_| {})
}

/// [`mean_curvature_flow`], calling `observer` with the record of every iteration.
///
/// # Errors
/// As [`mean_curvature_flow`].
pub fn mean_curvature_flow_observed<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    time_step: f64,
    observer: impl FnMut(&IterationRecord) + 'a,
) -> Result<MinimalResult, MinimalError> {
    if !(time_step.is_finite() && time_step > 0.0) {
        return Err(MinimalError::InvalidSetting {
            name: "time_step",
            value: time_step,
            reason: "must be finite and positive",
        });
    }
    let mut run = Run::start(problem, settings)?;
    let mut observer = observer;
    run.observer = Box::new(move |h, _, _| {
        observer(h);
        std::ops::ControlFlow::Continue(())
    });
    // With flips (`delaunay_flips`), as the descents do: flip before the flow and whenever it
    // collapses a triangle on a connectivity that is not Delaunay.
    flip_rounds(&mut run, settings.delaunay_flips, |run, mesh, flips| {
        Ok(if flow(run, mesh, time_step, flips)? {
            ControlFlow::Continue(())
        } else {
            ControlFlow::Break(None)
        })
    })?;
    Ok(run.finish(None))
}

/// Steps of the flow on the connectivity `mesh` until the run is done; with `flips`, also
/// until a check every [`FLIP_CHECK_EVERY`] steps finds a triangle angle below
/// [`SLIVER_ANGLE`] on a connectivity that is not Delaunay, which returns `true` (flip and flow
/// on).
fn flow(
    run: &mut Run<'_>,
    mesh: &SurfaceMesh,
    time_step: f64,
    flips: bool,
) -> Result<bool, MinimalError> {
    let pattern = P1Pattern::new(mesh);
    let mut solver = DirichletSolver::new(
        pattern.symbolic(),
        &run.problem.conditions,
        3,
        &DirichletOptions::default(),
    )
    .map_err(MinimalError::Solve)?;
    let nnz = pattern.nnz();
    let (mut stiffness, mut mass, mut system) = (vec![0.0; nnz], vec![0.0; nnz], vec![0.0; nnz]);
    let n = mesh.n_vertices();
    let p = pattern.symbolic();
    let mut steps = 0;
    while !run.done() {
        pattern.stiffness_values(mesh, &run.m, &mut stiffness)?;
        pattern.mass_values(mesh, &run.m, &mut mass)?;
        for ((a, m), l) in system.iter_mut().zip(&mass).zip(&stiffness) {
            *a = m + time_step * l; // 𝓜_n + τ L_n
        }
        // Right-hand side 𝓜_n x_n (the pattern stores both triangles).
        let mut b = Mat::<f64>::zeros(n, 3);
        for j in 0..n {
            let xj = run.m.as_slice()[j];
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                for c in 0..3 {
                    b[(i, c)] += mass[s] * xj[c];
                }
            }
        }
        let x = solver.solve(pattern.matrix(&system), b.as_ref())?;
        let next: Positions = (0..n)
            .map(|v| DVec3::new(x[(v, 0)], x[(v, 1)], x[(v, 2)]))
            .collect();
        // E_D(x_{n+1}) on the metric of M_n, ½ Σ_c x_cᵀ L_n x_c (eq. (2.3)).
        let mut energy = 0.0;
        for j in 0..n {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                energy += 0.5 * stiffness[s] * next.as_slice()[i].dot(next.as_slice()[j]);
            }
        }
        run.accept(next, Phase::Mcf, Some(energy), None)?;
        steps += 1;
        if flips
            && steps % FLIP_CHECK_EVERY == 0
            && !run.done()
            && collapsing_off_delaunay(mesh, &run.m, SLIVER_ANGLE)
        {
            return Ok(true);
        }
    }
    Ok(false)
}
