//! First-order minimisers of the discrete area (Polthier §3.3): area-gradient descent with an
//! Armijo backtracking line search, and nonlinear conjugate gradients with Polak–Ribière+
//! directions (Polthier §2.5, eq. (2.17) without the Hessian) and restarts.
//!
//! Both move only along the admissible directions of Definition 47: the area gradient of eq. (3.3)
//! is projected vertex by vertex onto the admissible subspace (all of R³ for a free vertex, the
//! line of an `OnLine` vertex, the plane of an `InPlane` vertex, nothing for a fixed one), and
//! every trial point is projected back onto its line or plane, so constrained vertices stay on
//! them to round-off. They exist for comparison with the Pinkall–Polthier iteration (Algorithm
//! 55) and its Newton finish; they report the same [`MinimalResult`], with the same convergence
//! measure (the free area-gradient ratio of Corollary 48).
//!
//! **Line searches without cancellation.** Near a minimum the area decrease of a step,
//! $\Delta A \approx t\,\langle\nabla A, d\rangle$, falls below the rounding of the total area
//! (about $\varepsilon\cdot\operatorname{area}$) long before the gradient is small. The searches
//! here therefore never subtract two areas: [`area_change`] sums, per triangle, the exact
//! identity $|c'| - |c| = \langle c' - c, c' + c\rangle / (|c'| + |c|)$ with $c = 2A_T n_T$ the
//! triangle's cross product and $c' - c$ expanded in the displacements, which is accurate
//! relative to $\Delta A$ itself. The Armijo test stays meaningful down to gradient ratios far
//! below $\sqrt\varepsilon$.
//!
//! **How they compare.** Measured on the default catenoid problem (1088 vertices, fixed
//! boundary), to a free gradient ratio of 1e-6, by `crates/plateau/benches/methods.rs` (table,
//! machine and commit in `benches/results/2026-12-14-methods.md`; median of 3 runs on a loaded
//! 2-core machine):
//!
//! | method | iterations | seconds |
//! |---|---:|---:|
//! | Pinkall–Polthier, then Newton ([`solve_minimal`](super::solve_minimal)) | 11 | 0.07 |
//! | Newton from the start | 7 | 0.06 |
//! | nonlinear CG, Polak–Ribière+ ([`nonlinear_cg`]) | 1055 | 1.2 |
//! | Pinkall–Polthier alone ([`pinkall_polthier`](super::pinkall_polthier())) | 5170 | 12.0 |
//! | implicit MCF, τ = initial area ([`mean_curvature_flow`](super::mean_curvature_flow)) | 5195 | 11.6 |
//! | gradient descent, Armijo ([`gradient_descent`]) | 97 667 | 94 |
//!
//! All reach the same area to 5e-12 relative. The area Hessian is badly conditioned (its
//! eigenvalues range from O(h²) for smooth normal modes and nearly free tangential modes to O(1)),
//! so steepest descent needs ~10⁵ steps; conjugate directions cut that by two orders of magnitude.
//! The Pinkall–Polthier step and the implicit flow precondition with the cotan Laplacian, which
//! removes the h-dependence of the fast modes but not the slow linear convergence near the
//! minimum; the Newton finish is quadratic there.

use std::ops::ControlFlow;

use super::pinkall_polthier::{check_degenerate, project, tangent_basis, Phase, Run};
use super::StopReason;
use super::{IterationRecord, MinimalError, MinimalProblem, MinimalResult, MinimalSettings};
use crate::geometry::{self, DVec3, Positions};
use crate::linalg::Condition;
use crate::mesh::{SurfaceMesh, VertexData};

/// The change of the total area from `x` to `y`, $\sum_T(|T(y)| - |T(x)|)$, computed without
/// cancellation: per triangle $|c'| - |c| = \langle c' - c, c' + c\rangle/(|c'| + |c|)$, with
/// $c = (q - p)\times(r - p)$ (twice the area vector, Polthier eq. (1.2)) and
/// $c' - c = e_1\times\delta_2 + \delta_1\times e_2 + \delta_1\times\delta_2$ expanded in the
/// displacements $\delta = y - x$. Accurate relative to the change itself, not to the area.
///
/// # Panics
/// If `x` or `y` does not have one position per vertex.
#[track_caller]
pub fn area_change(mesh: &SurfaceMesh, x: &Positions, y: &Positions) -> f64 {
    assert_eq!(x.len(), mesh.n_vertices(), "one position per vertex");
    assert_eq!(y.len(), mesh.n_vertices(), "one position per vertex");
    let (x, y) = (x.as_slice(), y.as_slice());
    mesh.triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| v.idx());
            let (e1, e2) = (x[b] - x[a], x[c] - x[a]);
            let (da, db, dc) = (y[a] - x[a], y[b] - x[b], y[c] - x[c]);
            let (d1, d2) = (db - da, dc - da);
            let c0 = e1.cross(e2);
            let dcr = e1.cross(d2) + d1.cross(e2) + d1.cross(d2);
            let c1 = c0 + dcr;
            let den = c1.length() + c0.length();
            if den > 0.0 {
                0.5 * dcr.dot(c1 + c0) / den
            } else {
                0.0
            }
        })
        .sum()
}

/// The projection of `g` onto the admissible directions of every vertex (Definition 47).
///
/// # Panics
/// If `conditions` and `g` differ in length.
#[track_caller]
pub fn project_admissible(conditions: &[Condition], g: &VertexData<DVec3>) -> VertexData<DVec3> {
    assert_eq!(conditions.len(), g.len(), "one condition per vertex");
    conditions
        .iter()
        .zip(g.as_slice())
        .map(|(c, g)| {
            let (k, b) = tangent_basis(c);
            (0..k).map(|a| b[a].dot(*g) * b[a]).sum()
        })
        .collect()
}

pub(crate) fn dot(a: &VertexData<DVec3>, b: &VertexData<DVec3>) -> f64 {
    a.as_slice()
        .iter()
        .zip(b.as_slice())
        .map(|(u, v)| u.dot(*v))
        .sum()
}

/// The feasible set and the objective's descent gradient, as the line search sees them.
pub(crate) trait Manifold {
    /// The gradient of the objective restricted to the admissible (tangent) directions at `x`.
    fn gradient(&mut self, x: &Positions) -> Result<VertexData<DVec3>, MinimalError>;
    /// The feasible point reached from `x` by the step `t·d`.
    fn retract(
        &mut self,
        x: &Positions,
        d: &VertexData<DVec3>,
        t: f64,
    ) -> Result<Positions, MinimalError>;
    /// Makes `d` a tangent direction at `x` (vector transport of the previous NCG direction).
    fn transport(&mut self, x: &Positions, d: &mut VertexData<DVec3>);
    /// Called with the base point before each line search.
    fn begin_line_search(&mut self, _x: &Positions) {}
    /// The change of the merit function from the base point `x` to `y`: the area by default.
    fn merit_change(&mut self, mesh: &SurfaceMesh, x: &Positions, y: &Positions) -> f64 {
        area_change(mesh, x, y)
    }
}

/// The receiver of accepted iterates: records monitors and decides when to stop.
pub(crate) trait Sink {
    fn current(&self) -> &Positions;
    fn done(&self) -> bool;
    fn accept(&mut self, next: Positions, phase: Phase) -> Result<(), MinimalError>;
}

impl Sink for Run<'_> {
    fn current(&self) -> &Positions {
        &self.m
    }
    fn done(&self) -> bool {
        self.converged() || self.iterations() >= self.settings.max_iterations
    }
    fn accept(&mut self, next: Positions, phase: Phase) -> Result<(), MinimalError> {
        Run::accept(self, next, phase, None, None)
    }
}

/// The admissible set of a [`MinimalProblem`]: each vertex on its point, line or plane.
pub(crate) struct Conditions<'a> {
    pub(crate) mesh: &'a SurfaceMesh,
    pub(crate) conditions: &'a [Condition],
}

impl Conditions<'_> {
    pub(crate) fn step(&self, x: &Positions, d: &VertexData<DVec3>, t: f64) -> Positions {
        self.conditions
            .iter()
            .zip(x.as_slice().iter().zip(d.as_slice()))
            .map(|(c, (x, d))| project(c, *x + t * *d))
            .collect()
    }
}

impl Manifold for Conditions<'_> {
    fn gradient(&mut self, x: &Positions) -> Result<VertexData<DVec3>, MinimalError> {
        Ok(project_admissible(
            self.conditions,
            &geometry::area_gradient(self.mesh, x),
        ))
    }
    fn retract(
        &mut self,
        x: &Positions,
        d: &VertexData<DVec3>,
        t: f64,
    ) -> Result<Positions, MinimalError> {
        Ok(self.step(x, d, t))
    }
    fn transport(&mut self, _x: &Positions, _d: &mut VertexData<DVec3>) {
        // The admissible subspace does not depend on x.
    }
}

/// Which first-order method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Descent {
    /// Steepest descent with Armijo backtracking.
    Gradient,
    /// Polak–Ribière+ nonlinear conjugate gradients with a secant line search.
    PolakRibiere,
}

/// Sufficient-decrease constant of the Armijo condition.
const C1: f64 = 1e-4;
/// Curvature constant: the NCG line search stops at |slope| ≤ C2·|initial slope|.
const C2: f64 = 0.1;
/// Powell's restart test: restart when |⟨g_{k+1}, g_k⟩| ≥ POWELL·|g_{k+1}|².
const POWELL: f64 = 0.2;

/// A trial point of the line search.
struct Trial {
    t: f64,
    y: Positions,
    /// Merit change from x to y (the area change, by [`area_change`], unless constrained).
    change: f64,
    /// Gradient at y and ⟨gradient(y), d⟩ (NCG only).
    grad: Option<(VertexData<DVec3>, f64)>,
}

/// How [`descend`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DescentEnd {
    /// Done (`None`: the sink is done), or with this stop.
    Stop(Option<StopReason>),
    /// The connectivity is no longer Delaunay (see [`Flips`]): flip and descend again.
    NeedsFlip,
}

/// When [`descend`] hands a connectivity that is no longer Delaunay back for edge flips.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Flips {
    /// Never.
    Never,
    /// When a line search fails on it, and when a check every [`FLIP_CHECK_EVERY`] iterations
    /// finds a triangle angle below [`COLLAPSED_ANGLE`] (the volume-constrained descent, whose
    /// Newton iteration also flips only when stuck, so that both reach the same surface; a
    /// triangle that far gone is collapsing, and the line searches need not fail on it: on the
    /// 37 × 4 helicoid at volume 0.1 they went on with a star flattened to 6e-9° until the
    /// iteration limit).
    WhenStuck,
    /// Also when a check every [`FLIP_CHECK_EVERY`] iterations finds a triangle angle below
    /// [`SLIVER_ANGLE`] (the area descents: a triangle is collapsing, which a flip may stop;
    /// healthy meshes that are briefly non-Delaunay on the way keep their connectivity).
    Periodically,
}

/// A triangle angle below this counts as collapsing for [`Flips::Periodically`] (5°, as
/// `solve_minimal`'s check after convergence).
pub(super) const SLIVER_ANGLE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// A triangle angle below this counts as collapsed for [`Flips::WhenStuck`] (0.1°, the angle of
/// a flattened star in [`super::flat_stars`]).
const COLLAPSED_ANGLE: f64 = super::flat_stars::FLAT_STAR_ANGLE;

/// Iterations between the Delaunay checks of a descent with flips. A check is one pass over
/// the edges, cheap beside the line searches' area and gradient evaluations.
pub(super) const FLIP_CHECK_EVERY: usize = 10;

/// Whether a triangle of (`mesh`, `x`) has an angle below `below` while the connectivity is not
/// Delaunay (by [`NON_DELAUNAY_TOLERANCE`](geometry::NON_DELAUNAY_TOLERANCE)): a collapse that
/// edge flips may stop, the periodic check of the first-order methods.
pub(super) fn collapsing_off_delaunay(mesh: &SurfaceMesh, x: &Positions, below: f64) -> bool {
    geometry::min_angle(mesh, x).is_some_and(|a| a < below)
        && !geometry::is_delaunay(mesh, x, geometry::NON_DELAUNAY_TOLERANCE)
}

/// Runs the descent from `sink.current()` until the sink is done or a line search fails; by
/// `flips`, it also ends when `mesh` is no longer Delaunay (by
/// [`NON_DELAUNAY_TOLERANCE`](geometry::NON_DELAUNAY_TOLERANCE)), so that the caller can flip.
pub(crate) fn descend(
    mesh: &SurfaceMesh,
    manifold: &mut impl Manifold,
    sink: &mut impl Sink,
    method: Descent,
    degenerate_tolerance: f64,
    flips: Flips,
) -> Result<DescentEnd, MinimalError> {
    let needs_flip = |x: &Positions| {
        flips != Flips::Never && !geometry::is_delaunay(mesh, x, geometry::NON_DELAUNAY_TOLERANCE)
    };
    let mut iterations = 0;
    let phase = match method {
        Descent::Gradient => Phase::GradientDescent,
        Descent::PolakRibiere => Phase::Ncg,
    };
    let n_dofs = 3 * mesh.n_vertices();
    let mut x = sink.current().clone();
    let mut g = manifold.gradient(&x)?;
    let mut d: VertexData<DVec3> = g.iter().map(|(_, v)| -*v).collect();
    let mut since_restart = 0;
    // Initial step: a displacement of a tenth of the mean edge length.
    let lengths = geometry::edge_lengths(mesh, &x);
    let mean_edge = lengths.as_slice().iter().sum::<f64>() / lengths.len().max(1) as f64;
    let dmax = d.as_slice().iter().map(|v| v.length()).fold(0.0, f64::max);
    let mut t_next = if dmax > 0.0 {
        0.1 * mean_edge / dmax
    } else {
        1.0
    };
    let mut prev_slope: Option<f64> = None;
    while !sink.done() {
        let gg = dot(&g, &g);
        let mut slope = dot(&g, &d);
        if slope.is_nan() || slope >= 0.0 {
            d = g.iter().map(|(_, v)| -*v).collect();
            slope = -gg;
            since_restart = 0;
        }
        if gg == 0.0 {
            break;
        }
        let t0 = match (method, prev_slope) {
            // Nocedal & Wright (3.60): the first-order change of the last step, repeated.
            (Descent::PolakRibiere, Some(s)) => (t_next * s / slope).min(1e3 * t_next),
            _ => t_next,
        };
        manifold.begin_line_search(&x);
        let trial = match method {
            Descent::Gradient => armijo(mesh, manifold, &x, &d, slope, t0, degenerate_tolerance)?,
            Descent::PolakRibiere => {
                let mut found = secant(mesh, manifold, &x, &d, slope, t0, degenerate_tolerance)?;
                if found.is_none() && since_restart > 0 {
                    // Retry along steepest descent.
                    d = g.iter().map(|(_, v)| -*v).collect();
                    slope = -gg;
                    since_restart = 0;
                    found = secant(mesh, manifold, &x, &d, slope, t_next, degenerate_tolerance)?;
                }
                found
            }
        };
        let Some(trial) = trial else {
            if needs_flip(&x) {
                return Ok(DescentEnd::NeedsFlip);
            }
            return Ok(DescentEnd::Stop(Some(StopReason::LineSearchFailed)));
        };
        sink.accept(trial.y.clone(), phase)?;
        x = trial.y;
        iterations += 1;
        let collapsing = match flips {
            Flips::Never => None,
            Flips::WhenStuck => Some(COLLAPSED_ANGLE),
            Flips::Periodically => Some(SLIVER_ANGLE),
        };
        if collapsing.is_some_and(|below| {
            iterations % FLIP_CHECK_EVERY == 0
                && !sink.done()
                && collapsing_off_delaunay(mesh, &x, below)
        }) {
            return Ok(DescentEnd::NeedsFlip);
        }
        let g_new = match trial.grad {
            Some((gy, _)) => gy,
            None => manifold.gradient(&x)?,
        };
        match method {
            Descent::Gradient => {
                d = g_new.iter().map(|(_, v)| -*v).collect();
                t_next = 2.0 * trial.t;
            }
            Descent::PolakRibiere => {
                let gg_new = dot(&g_new, &g_new);
                let cross = dot(&g_new, &g);
                since_restart += 1;
                manifold.transport(&x, &mut d);
                let restart = since_restart >= n_dofs || cross.abs() >= POWELL * gg_new;
                let beta = if restart {
                    since_restart = 0;
                    0.0
                } else {
                    ((gg_new - cross) / gg).max(0.0) // Polak–Ribière+
                };
                for (di, gi) in d.as_mut_slice().iter_mut().zip(g_new.as_slice()) {
                    *di = -*gi + beta * *di;
                }
                prev_slope = Some(slope);
                t_next = trial.t;
            }
        }
        g = g_new;
    }
    Ok(DescentEnd::Stop(None))
}

/// Evaluates the trial point x + t·d (retracted); `None` if a triangle degenerates there.
fn evaluate(
    mesh: &SurfaceMesh,
    manifold: &mut impl Manifold,
    x: &Positions,
    d: &VertexData<DVec3>,
    t: f64,
    degenerate_tolerance: f64,
    with_gradient: bool,
) -> Result<Option<Trial>, MinimalError> {
    let y = match manifold.retract(x, d, t) {
        Ok(y) => y,
        // A step too long for the constraint's restoration counts as too long.
        Err(MinimalError::VolumeRestoration { .. }) => return Ok(None),
        Err(e) => return Err(e),
    };
    if check_degenerate(mesh, &y, degenerate_tolerance, 0).is_err() {
        return Ok(None);
    }
    let change = manifold.merit_change(mesh, x, &y);
    let grad = if with_gradient {
        let gy = manifold.gradient(&y)?;
        let s = dot(&gy, d);
        Some((gy, s))
    } else {
        None
    };
    Ok(Some(Trial { t, y, change, grad }))
}

/// Backtracking from `t0` until the Armijo condition $\Delta A \le c_1 t\,\langle g, d\rangle$ holds.
fn armijo(
    mesh: &SurfaceMesh,
    manifold: &mut impl Manifold,
    x: &Positions,
    d: &VertexData<DVec3>,
    slope: f64,
    t0: f64,
    tol: f64,
) -> Result<Option<Trial>, MinimalError> {
    let mut t = t0;
    for _ in 0..80 {
        if let Some(trial) = evaluate(mesh, manifold, x, d, t, tol, false)? {
            if trial.change <= C1 * t * slope {
                return Ok(Some(trial));
            }
        }
        t *= 0.5;
    }
    Ok(None)
}

/// A line search for NCG: Armijo decrease and the strong curvature condition
/// $|\langle g(t), d\rangle| \le c_2|\langle g(0), d\rangle|$, found by secant steps on the slope
/// within a bracket (the area is nearly quadratic along a line near the minimum, where one secant
/// step is nearly exact). Returns the best Armijo point found if the curvature condition is not
/// met within the evaluation budget.
fn secant(
    mesh: &SurfaceMesh,
    manifold: &mut impl Manifold,
    x: &Positions,
    d: &VertexData<DVec3>,
    slope: f64,
    t0: f64,
    tol: f64,
) -> Result<Option<Trial>, MinimalError> {
    // lo: Armijo holds and the slope is negative; hi: Armijo fails or the slope is positive.
    let (mut lo_t, mut lo_s, mut lo_change) = (0.0, slope, 0.0);
    let mut hi: Option<(f64, Option<f64>, f64)> = None; // (t, slope if valid, change)
    let mut best: Option<Trial> = None;
    let mut t = t0;
    for _ in 0..30 {
        let trial = evaluate(mesh, manifold, x, d, t, tol, true)?;
        match trial {
            None => hi = Some((t, None, f64::INFINITY)),
            Some(tr) => {
                let s = tr.grad.as_ref().map_or(0.0, |g| g.1);
                let armijo_ok = tr.change <= C1 * t * slope;
                if armijo_ok && s.abs() <= C2 * slope.abs() {
                    return Ok(Some(tr));
                }
                if armijo_ok && s < 0.0 {
                    lo_t = t;
                    lo_s = s;
                    lo_change = tr.change;
                } else {
                    hi = Some((t, Some(s), tr.change));
                }
                if armijo_ok && best.as_ref().is_none_or(|b| tr.change < b.change) {
                    best = Some(tr);
                }
            }
        }
        // The next trial step.
        t = match hi {
            None => {
                // Still descending: extrapolate by the secant on the slope, at most ×4.
                if lo_s > slope {
                    (lo_t * slope / (slope - lo_s)).min(4.0 * lo_t)
                } else {
                    4.0 * lo_t
                }
            }
            Some((ht, hs, hchange)) => {
                let width = ht - lo_t;
                if width <= 1e-12 * ht {
                    break;
                }
                let guess = match hs {
                    // Secant on the slope between the bracket ends.
                    Some(hs) if hs > lo_s => lo_t - lo_s * width / (hs - lo_s),
                    // Minimiser of the quadratic through (lo, change, slope) and (hi, change).
                    _ if hchange.is_finite() => {
                        let curv = (hchange - lo_change - lo_s * width) / (width * width);
                        if curv > 0.0 {
                            lo_t - lo_s / (2.0 * curv)
                        } else {
                            lo_t + 0.5 * width
                        }
                    }
                    _ => lo_t + 0.5 * width,
                };
                guess.clamp(lo_t + 0.05 * width, ht - 0.05 * width)
            }
        };
        if !(t.is_finite() && t > 0.0) {
            break;
        }
    }
    Ok(best)
}

/// Area-gradient descent (Polthier §3.3): steps $x \leftarrow x - t\,P\nabla\operatorname{area}$
/// along the admissible projection P of the area gradient (eq. (3.3)), with Armijo backtracking
/// on the area ([`area_change`]), until the free area-gradient norm is ≤ `tolerance` × its
/// initial value. The step length of the next search starts at twice the last accepted one.
///
/// # Errors
/// As [`pinkall_polthier`](super::pinkall_polthier()).
pub fn gradient_descent(
    problem: &MinimalProblem,
    settings: &MinimalSettings,
) -> Result<MinimalResult, MinimalError> {
    gradient_descent_observed(problem, settings, |_| {})
}

/// [`gradient_descent`], calling `observer` with the record of every iteration.
///
/// # Errors
/// As [`gradient_descent`].
pub fn gradient_descent_observed<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    observer: impl FnMut(&IterationRecord) + 'a,
) -> Result<MinimalResult, MinimalError> {
    run_descent(problem, settings, observer, Descent::Gradient)
}

/// Nonlinear conjugate gradients on the area (Polthier §2.5 with eq. (3.3)): directions
/// $d_{k+1} = -g_{k+1} + \beta_k d_k$ with the Polak–Ribière+ coefficient
/// $\beta_k = \max\bigl(0, \langle g_{k+1}, g_{k+1} - g_k\rangle/|g_k|^2\bigr)$ of the projected
/// gradients g; restarts along $-g$ when a direction is not a descent direction, after 3|V|
/// steps, and by Powell's test $|\langle g_{k+1}, g_k\rangle| \ge 0.2|g_{k+1}|^2$. The line
/// search (secant steps on the slope, Armijo safeguard via [`area_change`]) stops at
/// $|\langle g(t), d\rangle| \le 0.1|\langle g(0), d\rangle|$.
///
/// # Errors
/// As [`pinkall_polthier`](super::pinkall_polthier()).
pub fn nonlinear_cg(
    problem: &MinimalProblem,
    settings: &MinimalSettings,
) -> Result<MinimalResult, MinimalError> {
    nonlinear_cg_observed(problem, settings, |_| {})
}

/// [`nonlinear_cg`], calling `observer` with the record of every iteration.
///
/// # Errors
/// As [`nonlinear_cg`].
pub fn nonlinear_cg_observed<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    observer: impl FnMut(&IterationRecord) + 'a,
) -> Result<MinimalResult, MinimalError> {
    run_descent(problem, settings, observer, Descent::PolakRibiere)
}

fn run_descent<'a>(
    problem: &'a MinimalProblem,
    settings: &'a MinimalSettings,
    observer: impl FnMut(&IterationRecord) + 'a,
    method: Descent,
) -> Result<MinimalResult, MinimalError> {
    let mut run = Run::start(problem, settings)?;
    let mut observer = observer;
    run.observer = Box::new(move |h, _, _| {
        observer(h);
        std::ops::ControlFlow::Continue(())
    });
    // With flips (`delaunay_flips`), as `solve_minimal` does: flip before descending and
    // whenever the descent leaves the connectivity non-Delaunay, each time restarting from
    // steepest descent on the flipped connectivity.
    let stop = flip_rounds(&mut run, settings.delaunay_flips, |run, mesh, flips| {
        let mut manifold = Conditions {
            mesh,
            conditions: &problem.conditions,
        };
        let flips = if flips {
            Flips::Periodically
        } else {
            Flips::Never
        };
        Ok(
            match descend(
                mesh,
                &mut manifold,
                run,
                method,
                settings.degenerate_tolerance,
                flips,
            )? {
                DescentEnd::Stop(s) => ControlFlow::Break(s),
                DescentEnd::NeedsFlip => ControlFlow::Continue(()),
            },
        )
    })?;
    Ok(run.finish(stop))
}

/// Rounds of a first-order method on a connectivity: `body(run, mesh, flips)` runs on the run's
/// current connectivity and breaks with the stop when the run ends there, or continues to have
/// it flipped and go on. With `flips` the edges are flipped towards Delaunay before the first round
/// and before each further one, at most [`MAX_DESCENT_FLIP_ROUNDS`] times; a round asked for
/// flips that changed nothing (an edge no flip can fix) and the last round go on without them
/// rather than restart every few iterations. Returns the last round's stop.
pub(super) fn flip_rounds(
    run: &mut Run<'_>,
    flips: bool,
    mut body: impl FnMut(
        &mut Run<'_>,
        &SurfaceMesh,
        bool,
    ) -> Result<ControlFlow<Option<StopReason>>, MinimalError>,
) -> Result<Option<StopReason>, MinimalError> {
    let mut flips = flips;
    for round in 0..=MAX_DESCENT_FLIP_ROUNDS {
        if flips && !run.done() {
            let flipped = run.flip()?;
            flips = round < MAX_DESCENT_FLIP_ROUNDS && (round == 0 || flipped > 0);
        }
        let mesh = std::sync::Arc::clone(&run.mesh);
        if let ControlFlow::Break(stop) = body(run, &mesh, flips)? {
            return Ok(stop);
        }
    }
    Ok(None)
}

/// Flip rounds of a first-order descent at most; after them it goes on without flips on the
/// last connectivity.
const MAX_DESCENT_FLIP_ROUNDS: usize = 100;
