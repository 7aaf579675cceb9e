//! Constant mean curvature: area minimisation under a volume constraint (Polthier §3.2, the
//! volume gradient of eq. (3.5) beside the area gradient of eq. (3.3), Definition 46's mean
//! curvature vector $\vec H = \nabla\operatorname{area}$ of eq. (3.9)).
//!
//! The problem is $\min\operatorname{area}(x)$ subject to $\operatorname{vol}_c(x) = V_0$ and the
//! boundary conditions of Definition 47, where
//! $\operatorname{vol}_c(x) = \tfrac16\sum_T\langle p - c, (q - c)\times(r - c)\rangle$ is the
//! oriented volume of the cone over the reference point c ([`cone_volume`](crate::geometry::cone_volume)
//! of the shifted surface). For a closed surface it is the enclosed volume and does not depend on
//! c; for a surface with boundary it is the volume between the surface and the cone over its
//! boundary from c.
//!
//! **Convergence.** The measure is the largest $|r_v|$ over vertices of the projected Lagrangian
//! gradient $r = P\nabla A - \lambda P\nabla V$,
//! $\lambda = \langle P\nabla A, P\nabla V\rangle/|P\nabla V|^2$ (P the admissible projection of
//! Definition 47), relative to its initial value, as for the unconstrained solvers. Both methods
//! keep every accepted iterate on $\operatorname{vol}_c = V_0$ to rounding: a trial point y is
//! pulled back by Newton's method on $s \mapsto \operatorname{vol}_c(y + s\,P\nabla V(y))$ (the
//! volume is a cubic polynomial in s).
//!
//! **Newton's method** ([`CmcMethod::Newton`], the default) on the Lagrangian
//! $A - \lambda(\operatorname{vol}_c - V_0)$: all admissible DOFs (three per free vertex), the
//! exact area Hessian ([`area_hessian`](super::area_hessian)), the volume Hessian
//! $\partial^2\operatorname{vol}_c/\partial x_k\partial x_{k+1} = -\tfrac16[x_{k+2} - c]_\times$
//! per triangle (the derivative of eq. (3.5)), and λ the least-squares multiplier above. The
//! bordered system is solved by one sparse $LDL^\top$ factorisation of
//! $K = \nabla^2A - \lambda\nabla^2\operatorname{vol}_c + \mu(L + M/\ell^2)\otimes I_3$ and a
//! Schur complement; its inertia tells whether K is positive definite on the tangent space of
//! the level set, and μ grows until it is. The damping plays the part it has in
//! [`newton`](super::newton): near the cube the Hessian is far from definite and the damped steps
//! are Laplacian-smoothed descent steps; on the way to the sphere the vertices slide tangentially,
//! a direction in which the area is nearly flat and which the conjugate gradients did not resolve
//! (on the cube with n = 16 they stalled at a gradient ratio of 0.18); at the end μ shrinks to
//! 1e-10 and the convergence is quadratic. The mass term $M/\ell^2$, $\ell^2 = A/4\pi$, is what
//! keeps the translations of a closed surface — null vectors of both Hessians and of L — off a
//! zero pivot. A backtracking line search on the Lagrangian with λ frozen (Armijo, after the
//! volume restoration) globalises the steps. Measured on the unit cube at volume 1 to a ratio of
//! 1e-10: n = 8, 16, 32 (386, 1538, 6146 vertices) take 12, 16–26 and 25 iterations, 0.05, 0.4–0.7
//! and 3.5–5 s (2 cores).
//!
//! **Two threads.** From 15k DOFs K is ordered by nested dissection and split at its first cut
//! (`linalg::split_ldlt`): the two halves' sparse $LDL^\top$ run on two threads and the
//! separator's Schur complement is factored densely with Bunch–Kaufman pivoting; the inertia adds
//! up over the three parts. On the cube at n = 48 and 64 (41k and 74k DOFs) a factorisation with
//! its solve takes 83 and 157 ms against 124 and 285 ms whole, and the runs 6.8–7.0 and
//! 15.1–15.3 s against 7.7–8.5 and 19.5–24.3 s (`benches/results/2026-12-24-cmc-split.md`).
//!
//! **Edge flips** (with `MinimalSettings::delaunay_flips`): when no damping makes the system
//! definite, or Newton takes three shortened steps in a row, on a connectivity that
//! is not Delaunay, the edges are flipped towards Delaunay, the surface is brought back to the
//! volume, and Newton goes on (at most 100 times). Without them the 39 × 4
//! helicoid example at volume 0.05 collapses a triangle against its boundary and stops with an
//! indefinite system; with them it converges, as do 18 of 21 such variants (grids 36–42 × 4,
//! volumes 0.05, 0.1, 0.2), against none without.
//!
//! **Flattened stars.** On 234 such variants (grids 30–44 × 4–6, six volumes; 212 converged with
//! flips alone), 20 of the 22 failures ended on interior vertices of valence three pulled onto
//! the line through their neighbours, a star that no flip changes ([`super::flat_stars`]). In a
//! flip round, a star that has been flat (smallest angle below 0.1°) in four flip rounds in a
//! row is replaced by the triangle of its link, and its vertex, now on no triangle, is fixed.
//! Then 232 of the 234 converge; of the 212 that converged before, 202 are unchanged
//! and 10 end elsewhere (6 at a higher area, by 6e-3 in all, 4 at a lower one). Removing a star
//! in the first round it is flat rescues the same 20 but changes 69 of the 212, 50 of them to a
//! higher area (`benches/results/2026-12-24-flat-stars.md`).
//!
//! **Collapsed boundary triangles** (an interior vertex pressed onto a boundary edge, as
//! [`solve_minimal`](super::solve_minimal) opens them) are opened only where Newton's system
//! stays indefinite at every damping and the run would end: the two runs left then converge
//! (42 × 5 and 44 × 5 at volume 0.15, at the area of their collapsed end), and no other run
//! changes. Opening them in every flip round once the mesh is Delaunay, or once they have stayed
//! collapsed for 4, 10 or 25 rounds, changed 18, 20, 14 and 14 runs that converged without it,
//! most to a higher area (an opened apex is pinned onto the boundary chord:
//! `benches/results/2026-12-23-cmc-opening.md`, `2026-12-24-flat-stars.md`).
//!
//! **Nonlinear conjugate gradients** ([`CmcMethod::Ncg`]): Polak–Ribière+, as in
//! [`super::descent`], on the constraint manifold, the search direction built from r, which is
//! tangent to the level set of the volume. It hands back for flips when a line search fails,
//! and when a check every 10 iterations finds a triangle angle below 0.1° (its line searches
//! need not fail on a collapsing triangle): on 54 of the scan's helicoids (nt 36–44, ns 4–5,
//! V 0.05, 0.1, 0.2) none had converged in 1000 iterations and 45 ended with a triangle below
//! 0.01°; now 10 converge and the others end at the limit with healthy triangles (smallest
//! angles above 2.7° in 42 of 44) and areas near Newton's
//! (`benches/results/2026-12-24-flat-stars.md`).
//!
//! **The multiplier is the mean curvature.** At a critical point $\nabla A = \lambda\nabla V$ at
//! the free vertices (Lagrange). For a round sphere of radius R, $\delta A = (2/R)\,\delta V$, so
//! $\lambda = 2/R = 2H$ with $H = 1/R$ the mean of the principal curvatures, positive where the
//! surface bulges towards its outward (face-orientation) normal. [`CmcResult`] reports both λ
//! (`multiplier`) and H = λ/2 (`mean_curvature`). Note the opposite sign of
//! [`scalar_mean_curvature`](super::scalar_mean_curvature), which follows $\Delta\vec I = 2HN$
//! and is −1/r on the outward sphere. On a closed surface, Euler's relation for the homogeneous
//! functions A (degree 2) and V (degree 3) gives at every critical point the exact identity
//! $2A = \sum_v\langle x_v, \nabla_v A\rangle = \lambda\sum_v\langle x_v, \nabla_v V\rangle = 3\lambda V$,
//! i.e. $\lambda = 2A/(3V)$.

use super::boundary_collapse::{collapsed_triangles, open_triangles};
use super::descent::{
    area_change, descend, dot, project_admissible, Conditions, Descent, DescentEnd, Flips,
    Manifold, Sink,
};
use super::flat_stars::{flat_stars, remove_flat_stars, FlatStar};
use super::pinkall_polthier::{
    area_increase, check_degenerate, max_displacement, project, AreaIncrease, LevelRecord, Phase,
};
use super::pinkall_polthier::{tangent_basis, NewtonOrdering};
use super::StopReason;
use super::{IterationRecord, MinimalError, MinimalProblem, MinimalResult, MinimalSettings};
use crate::fem::P1Pattern;
use crate::geometry::{self, DVec3, Positions};
use crate::linalg::cholesky::Renumbered;
use crate::linalg::dof_order;
use crate::linalg::dof_pattern;
use crate::linalg::split;
use crate::linalg::split_ldlt::LdltFactor;
use crate::linalg::{CholeskyOptions, Condition, SolveError, SymmetricOrdering};
use crate::mesh::{SurfaceMesh, VertexData, VertexId};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use glam::DMat3;

/// A constant-mean-curvature problem: a [`MinimalProblem`] with the volume constraint
/// $\operatorname{vol}_c = V_0$ about the reference point c.
#[derive(Clone, Debug)]
pub struct CmcProblem {
    /// Mesh, initial surface and boundary conditions.
    pub minimal: MinimalProblem,
    /// The prescribed oriented volume $V_0$.
    pub volume: f64,
    /// The apex c of the volume cone (irrelevant for a closed surface).
    pub reference: DVec3,
}

impl CmcProblem {
    /// A problem with the volume constraint $\operatorname{vol}_c = $ `volume`, validated.
    ///
    /// # Errors
    /// [`MinimalError::InvalidSetting`] for a volume or reference point that is not finite.
    pub fn new(
        minimal: MinimalProblem,
        volume: f64,
        reference: DVec3,
    ) -> Result<Self, MinimalError> {
        if !volume.is_finite() {
            return Err(MinimalError::InvalidSetting {
                name: "volume",
                value: volume,
                reason: "must be finite",
            });
        }
        if !reference.is_finite() {
            return Err(MinimalError::InvalidSetting {
                name: "reference",
                value: reference.x + reference.y + reference.z,
                reason: "must be a finite point",
            });
        }
        Ok(CmcProblem {
            minimal,
            volume,
            reference,
        })
    }
}

/// The outcome of [`solve_cmc`].
#[derive(Clone, Debug)]
pub struct CmcResult {
    /// The minimisation record; `gradient_norm`s are those of the Lagrangian gradient r.
    pub result: MinimalResult,
    /// $\operatorname{vol}_c$ of the initial surface, before restoration.
    pub initial_volume: f64,
    /// $\operatorname{vol}_c$ of the final surface.
    pub volume: f64,
    /// The Lagrange multiplier λ of the final surface, $\nabla A \approx \lambda\nabla V$ at the
    /// free vertices ([`volume_multiplier`]); 2/R on a round sphere of radius R.
    pub multiplier: f64,
    /// H = λ/2, the mean of the principal curvatures (1/R on a round sphere).
    pub mean_curvature: f64,
}

/// The volume $\operatorname{vol}_c$ of the cone over `reference` and the sum of the absolute
/// values of its terms (the scale of its rounding error).
fn cone_volume_about(mesh: &SurfaceMesh, pos: &Positions, reference: DVec3) -> (f64, f64) {
    let p = pos.as_slice();
    let (mut v, mut s) = (0.0, 0.0);
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| p[i.idx()] - reference);
        let term = a.dot(b.cross(c)) / 6.0; // Polthier §3.2
        v += term;
        s += term.abs();
    }
    (v, s)
}

/// $\operatorname{vol}_c(y) - \operatorname{vol}_c(x)$ without cancellation: per triangle the
/// trilinear form $\tfrac16\langle p, q\times r\rangle$ expanded in the displacements
/// $\delta = y - x$ (every term has at least one δ).
fn volume_change(mesh: &SurfaceMesh, x: &Positions, y: &Positions, reference: DVec3) -> f64 {
    let (x, y) = (x.as_slice(), y.as_slice());
    mesh.triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| v.idx());
            let (p, q, r) = (x[a] - reference, x[b] - reference, x[c] - reference);
            let (dp, dq, dr) = (y[a] - x[a], y[b] - x[b], y[c] - x[c]);
            let first = dp.dot(q.cross(r)) + p.dot(dq.cross(r)) + p.dot(q.cross(dr));
            let second = dp.dot(dq.cross(r)) + dp.dot(q.cross(dr)) + p.dot(dq.cross(dr));
            let third = dp.dot(dq.cross(dr));
            (first + second + third) / 6.0
        })
        .sum()
}

fn shifted(pos: &Positions, reference: DVec3) -> Positions {
    pos.as_slice().iter().map(|p| *p - reference).collect()
}

/// The least-squares Lagrange multiplier of the volume constraint,
/// $\lambda = \langle P\nabla A, P\nabla V\rangle / |P\nabla V|^2$ with the area gradient of
/// Polthier eq. (3.3), the volume gradient of eq. (3.5) about `reference`, and P the admissible
/// projection of each vertex's condition. At a critical point of the area under the volume
/// constraint $P\nabla A = \lambda P\nabla V$ exactly; 2/R for a round sphere of radius R.
/// `None` when the admissible volume gradient vanishes (every vertex fixed).
///
/// # Panics
/// If `pos` or `conditions` does not have one entry per vertex.
#[track_caller]
pub fn volume_multiplier(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
    reference: DVec3,
) -> Option<f64> {
    let ga = project_admissible(conditions, &geometry::area_gradient(mesh, pos));
    let gv = project_admissible(
        conditions,
        &geometry::volume_gradient(mesh, &shifted(pos, reference)),
    );
    let vv = dot(&gv, &gv);
    (vv > 0.0).then(|| dot(&ga, &gv) / vv)
}

/// The level set $\operatorname{vol}_c = V_0$ within the admissible set.
struct VolumeLevel<'a> {
    base: Conditions<'a>,
    target: f64,
    reference: DVec3,
    /// The multiplier at the base point of the current line search.
    lambda: f64,
    /// The iteration reported by a failed restoration (0: the initial surface; trial points of
    /// the line searches use 1, and their failures only shorten the step).
    iteration: usize,
}

impl VolumeLevel<'_> {
    fn volume_gradient(&self, x: &Positions) -> VertexData<DVec3> {
        project_admissible(
            self.base.conditions,
            &geometry::volume_gradient(self.base.mesh, &shifted(x, self.reference)),
        )
    }

    /// Newton's method on $s \mapsto \operatorname{vol}_c(y + s\,w)$, $w = P\nabla V(y)$.
    fn restore(&self, y: Positions) -> Result<Positions, MinimalError> {
        let mesh = self.base.mesh;
        let w = self.volume_gradient(&y);
        let ww = dot(&w, &w);
        let (mut v, mut scale) = cone_volume_about(mesh, &y, self.reference);
        let tol = |scale: f64| 16.0 * f64::EPSILON * scale.max(self.target.abs());
        if (v - self.target).abs() <= tol(scale) {
            return Ok(y);
        }
        let fail = |volume| MinimalError::VolumeRestoration {
            iteration: self.iteration,
            volume,
            target: self.target,
        };
        if ww == 0.0 {
            return Err(fail(v));
        }
        let mut s = 0.0;
        let mut z = y.clone();
        for _ in 0..30 {
            let slope = dot(&self.volume_gradient(&z), &w);
            if slope == 0.0 || !slope.is_finite() {
                return Err(fail(v));
            }
            let ds = (self.target - v) / slope;
            s += ds;
            z = self
                .base
                .conditions
                .iter()
                .zip(y.as_slice().iter().zip(w.as_slice()))
                .map(|(c, (p, w))| project(c, *p + s * *w))
                .collect();
            (v, scale) = cone_volume_about(mesh, &z, self.reference);
            if (v - self.target).abs() <= tol(scale) {
                return Ok(z);
            }
            if (ds * ww.sqrt()).abs() <= f64::EPSILON * scale.cbrt() {
                break; // stalled at rounding
            }
        }
        if (v - self.target).abs() <= 1e3 * tol(scale) {
            Ok(z)
        } else {
            Err(fail(v))
        }
    }
}

impl Manifold for VolumeLevel<'_> {
    fn gradient(&mut self, x: &Positions) -> Result<VertexData<DVec3>, MinimalError> {
        Ok(lagrangian_gradient(self, x).0)
    }
    fn retract(
        &mut self,
        x: &Positions,
        d: &VertexData<DVec3>,
        t: f64,
    ) -> Result<Positions, MinimalError> {
        let y = self.base.step(x, d, t);
        self.restore(y)
    }
    fn begin_line_search(&mut self, x: &Positions) {
        self.lambda = lagrangian_gradient(self, x).1;
    }
    /// The Lagrangian $A - \lambda_x(\operatorname{vol}_c - V_0)$ with the multiplier frozen at
    /// the base point: the rounding left by the volume restoration changes the area by
    /// λ·δV, which this cancels, so the Armijo test stays meaningful near the minimum.
    fn merit_change(&mut self, mesh: &SurfaceMesh, x: &Positions, y: &Positions) -> f64 {
        area_change(mesh, x, y) - self.lambda * volume_change(mesh, x, y, self.reference)
    }
    fn transport(&mut self, x: &Positions, d: &mut VertexData<DVec3>) {
        // Remove the component along the volume gradient: tangent to the level set at x.
        let w = self.volume_gradient(x);
        let ww = dot(&w, &w);
        if ww > 0.0 {
            let k = dot(d, &w) / ww;
            for (di, wi) in d.as_mut_slice().iter_mut().zip(w.as_slice()) {
                *di -= k * *wi;
            }
        }
    }
}

/// $r = P\nabla A - \lambda P\nabla V$ and λ.
fn lagrangian_gradient(level: &VolumeLevel<'_>, x: &Positions) -> (VertexData<DVec3>, f64) {
    let ga = project_admissible(
        level.base.conditions,
        &geometry::area_gradient(level.base.mesh, x),
    );
    let gv = level.volume_gradient(x);
    let vv = dot(&gv, &gv);
    let lambda = if vv > 0.0 { dot(&ga, &gv) / vv } else { 0.0 };
    let r = ga
        .as_slice()
        .iter()
        .zip(gv.as_slice())
        .map(|(a, v)| *a - lambda * *v)
        .collect();
    (r, lambda)
}

fn max_norm(r: &VertexData<DVec3>) -> f64 {
    r.as_slice().iter().map(|v| v.length()).fold(0.0, f64::max)
}

/// The monitors of a constrained run.
struct CmcRun<'a> {
    level: VolumeLevel<'a>,
    settings: &'a MinimalSettings,
    m: Positions,
    area: f64,
    gradient_norm: f64,
    initial_gradient_norm: f64,
    history: Vec<IterationRecord>,
    area_increases: Vec<AreaIncrease>,
    already_converged: bool,
    observer: &'a mut dyn FnMut(&IterationRecord),
}

/// `norm` relative to `initial` (0 when the initial gradient vanishes).
fn gradient_ratio(norm: f64, initial: f64) -> f64 {
    if initial > 0.0 {
        norm / initial
    } else {
        0.0
    }
}

/// What a [`CmcRun`] carries from one connectivity to the next (the run itself borrows its mesh
/// and conditions).
struct CmcState {
    m: Positions,
    area: f64,
    gradient_norm: f64,
    history: Vec<IterationRecord>,
    area_increases: Vec<AreaIncrease>,
}

impl CmcRun<'_> {
    fn ratio(&self) -> f64 {
        gradient_ratio(self.gradient_norm, self.initial_gradient_norm)
    }
    fn converged(&self) -> bool {
        self.already_converged || self.ratio() <= self.settings.tolerance
    }
    /// Records the accepted iterate `next` (with the Newton damping, if any).
    fn accept_with(
        &mut self,
        next: Positions,
        phase: Phase,
        damping: Option<f64>,
    ) -> Result<(), MinimalError> {
        let mesh = self.level.base.mesh;
        let iteration = self.history.len() + 1;
        check_degenerate(mesh, &next, self.settings.degenerate_tolerance, iteration)?;
        let area = geometry::total_area(mesh, &next);
        self.area_increases
            .extend(area_increase(iteration, self.area, area));
        let step = max_displacement(&self.m, &next);
        self.gradient_norm = max_norm(&lagrangian_gradient(&self.level, &next).0);
        self.area = area;
        self.m = next;
        let record = IterationRecord {
            iteration,
            phase,
            area,
            dirichlet_energy: None,
            conformal_energy: None,
            gradient_norm: self.gradient_norm,
            gradient_ratio: self.ratio(),
            step,
            min_angle: geometry::min_angle(mesh, &self.m).unwrap_or(0.0),
            damping,
        };
        (self.observer)(&record);
        self.history.push(record);
        Ok(())
    }
}

impl Sink for CmcRun<'_> {
    fn current(&self) -> &Positions {
        &self.m
    }
    fn done(&self) -> bool {
        self.converged() || self.history.len() >= self.settings.max_iterations
    }
    fn accept(&mut self, next: Positions, phase: Phase) -> Result<(), MinimalError> {
        self.accept_with(next, phase, None)
    }
}

/// Minimises the area at prescribed volume with the default [`CmcMethod::Newton`] (see the
/// module docs): restores the volume of the initial surface, then iterates until the projected
/// Lagrangian gradient $\max_v|r_v|$ is ≤ `tolerance` × its initial value. Of the Newton
/// settings only `initial_damping` is used; the switch settings are not.
///
/// # Errors
/// As [`pinkall_polthier`](super::pinkall_polthier()), and
/// [`MinimalError::VolumeRestoration`] if the initial surface cannot be brought to the prescribed
/// volume (e.g. every vertex is fixed). If no damping up to 1e8 makes the Newton system definite
/// on the level set's tangent space (typically a triangle has collapsed), that is not an error:
/// the result is not converged, its stop is [`StopReason::Indefinite`], and it holds the last
/// surface.
pub fn solve_cmc(
    problem: &CmcProblem,
    settings: &MinimalSettings,
) -> Result<CmcResult, MinimalError> {
    solve_cmc_using(problem, settings, CmcMethod::default(), |_| {})
}

/// [`solve_cmc`], calling `observer` with the record of every iteration.
///
/// # Errors
/// As [`solve_cmc`].
pub fn solve_cmc_observed<'a>(
    problem: &'a CmcProblem,
    settings: &'a MinimalSettings,
    observer: impl FnMut(&IterationRecord) + 'a,
) -> Result<CmcResult, MinimalError> {
    solve_cmc_using(problem, settings, CmcMethod::default(), observer)
}

/// [`solve_cmc_observed`] with the given method.
///
/// # Errors
/// As [`solve_cmc`].
pub fn solve_cmc_using<'a>(
    problem: &'a CmcProblem,
    settings: &'a MinimalSettings,
    method: CmcMethod,
    observer: impl FnMut(&IterationRecord) + 'a,
) -> Result<CmcResult, MinimalError> {
    let mp = &problem.minimal;
    mp.validate()?;
    settings.validate()?;
    let mesh = &mp.mesh;
    let start: Positions = mesh
        .vertices()
        .map(|v| project(&mp.conditions[v.idx()], mp.initial[v]))
        .collect();
    check_degenerate(mesh, &start, settings.degenerate_tolerance, 0)?;
    let initial_volume = cone_volume_about(mesh, &start, problem.reference).0;
    let level = volume_level(mesh, &mp.conditions, problem, 0);
    let m = level.restore(start)?;
    check_degenerate(mesh, &m, settings.degenerate_tolerance, 0)?;
    let g0 = max_norm(&lagrangian_gradient(&level, &m).0);
    let lengths = geometry::edge_lengths(mesh, &m);
    let mean_edge = lengths.as_slice().iter().sum::<f64>() / lengths.len().max(1) as f64;
    let area = geometry::total_area(mesh, &m);
    let already_converged = g0 <= settings.absolute_tolerance * mean_edge;
    let mut observer = observer;
    let mut state = CmcState {
        m,
        area,
        gradient_norm: g0,
        history: Vec::new(),
        area_increases: Vec::new(),
    };
    // The connectivity and conditions: the problem's, or after edge flips and removed stars.
    let mut current = mesh.clone();
    let mut conditions = mp.conditions.clone();
    let (mut flips, mut flip_rounds, mut removed) = (0, 0, 0);
    let (mut opened, mut opening_rounds) = (0, 0);
    let mut star_rounds = FlatStarRounds::new(mesh.n_vertices());
    let stop = loop {
        let mut run = CmcRun {
            level: volume_level(&current, &conditions, problem, 0),
            settings,
            m: state.m,
            area: state.area,
            gradient_norm: state.gradient_norm,
            initial_gradient_norm: g0,
            history: state.history,
            area_increases: state.area_increases,
            already_converged,
            observer: &mut observer,
        };
        let may_flip = settings.delaunay_flips && flip_rounds < CMC_FLIP_ROUNDS;
        let end = match method {
            CmcMethod::Newton => newton_iterations(&mut run, may_flip)?,
            CmcMethod::Ncg => {
                let mut level = volume_level(&current, &conditions, problem, 1);
                match descend(
                    &current,
                    &mut level,
                    &mut run,
                    Descent::PolakRibiere,
                    settings.degenerate_tolerance,
                    if may_flip {
                        Flips::WhenStuck
                    } else {
                        Flips::Never
                    },
                )? {
                    DescentEnd::Stop(s) => CmcNewtonEnd::Done(s),
                    DescentEnd::NeedsFlip => CmcNewtonEnd::NeedsFlip,
                }
            }
        };
        state = CmcState {
            m: run.m,
            area: run.area,
            gradient_norm: run.gradient_norm,
            history: run.history,
            area_increases: run.area_increases,
        };
        if let CmcNewtonEnd::Done(stop) = end {
            // An indefinite end on boundary triangles collapsed onto their boundary edge: open
            // them (the run would end here otherwise) and go on.
            let openable = stop == Some(StopReason::Indefinite)
                && settings.delaunay_flips
                && opening_rounds < CMC_OPENING_ROUNDS;
            let collapsed = if openable {
                collapsed_triangles(&current, &state.m, &conditions)
            } else {
                Vec::new()
            };
            if collapsed.is_empty() {
                break stop;
            }
            opening_rounds += 1;
            let p = open_triangles(&current, &state.m, &conditions, &collapsed)?;
            (current, state.m, conditions) = (p.mesh, p.initial, p.conditions);
            opened += collapsed.len();
        } else {
            flip_rounds += 1;
        }
        // Newton's system stayed indefinite, or Newton crawled, typically on a collapsing
        // triangle: remove the flattened stars no flip can change, flip towards Delaunay as
        // `solve_minimal` does, bring the surface back to the volume, and go on.
        let stars = flat_stars(&current, &state.m, &conditions);
        let stars = star_rounds.persistent(stars);
        if !stars.is_empty() {
            (current, conditions) = remove_flat_stars(&current, &state.m, &conditions, &stars)?;
            removed += stars.len();
        }
        let out = geometry::delaunay_flips(&current, &state.m, CMC_FLIP_TOLERANCE, usize::MAX)
            .map_err(|e| MinimalError::Flip(e.to_string()))?;
        flips += out.flips;
        current = out.mesh;
        let level = volume_level(&current, &conditions, problem, state.history.len());
        state.m = level.restore(state.m)?;
        state.area = geometry::total_area(&current, &state.m);
        state.gradient_norm = max_norm(&lagrangian_gradient(&level, &state.m).0);
    };
    let ratio = gradient_ratio(state.gradient_norm, g0);
    let stop = if already_converged {
        StopReason::AlreadyConverged
    } else if ratio <= settings.tolerance {
        StopReason::Converged
    } else {
        stop.unwrap_or(StopReason::MaxIterations)
    };
    let volume = cone_volume_about(&current, &state.m, problem.reference).0;
    let multiplier =
        lagrangian_gradient(&volume_level(&current, &conditions, problem, 0), &state.m).1;
    let converged = matches!(stop, StopReason::Converged | StopReason::AlreadyConverged);
    let level = LevelRecord {
        level: 0,
        vertices: current.n_vertices(),
        faces: current.n_faces(),
        iterations: state.history.len(),
        flips,
        area: state.area,
        gradient_ratio: ratio,
        converged,
        seconds: 0.0,
    };
    Ok(CmcResult {
        result: MinimalResult {
            converged,
            stop,
            iterations: state.history.len(),
            history: state.history,
            initial_gradient_norm: g0,
            final_gradient_norm: state.gradient_norm,
            gradient_ratio: ratio,
            initial_area: area,
            final_area: state.area,
            area_increases: state.area_increases,
            pinkall_polthier_seconds: 0.0,
            newton_seconds: 0.0,
            last_harmonic_map: None,
            positions: state.m,
            mesh: current,
            conditions,
            flips,
            opened_triangles: opened,
            removed_vertices: removed,
            levels: vec![level],
        },
        initial_volume,
        volume,
        multiplier,
        mean_curvature: 0.5 * multiplier,
    })
}

/// The volume level set of `problem` on a connectivity and its conditions; `iteration` is what a
/// failed restoration reports (see [`VolumeLevel::iteration`]).
fn volume_level<'a>(
    mesh: &'a SurfaceMesh,
    conditions: &'a [Condition],
    problem: &CmcProblem,
    iteration: usize,
) -> VolumeLevel<'a> {
    VolumeLevel {
        base: Conditions { mesh, conditions },
        target: problem.volume,
        reference: problem.reference,
        lambda: 0.0,
        iteration,
    }
}

/// Which method [`solve_cmc_using`] minimises with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum CmcMethod {
    /// Newton's method on the Lagrangian with the exact Hessians of area and volume (the
    /// default; see [`solve_cmc`]).
    #[default]
    Newton,
    /// Polak–Ribière+ nonlinear conjugate gradients on the volume level set.
    Ncg,
}

/// Smallest damping μ of the Newton system. It also keeps the translations, null modes of the
/// Lagrangian of a closed surface, away from a zero pivot (see [`KktSystem::fill`]).
const CMC_MIN_DAMPING: f64 = 1e-10;
/// Newton systems of at least this many DOFs are ordered by nested dissection and split at its
/// first cut into two halves factored on two threads (`linalg::split_ldlt`), with the `Auto`
/// ordering. Measured on the cube at volume 1 (median factorisation and solve per Newton
/// direction, AMD unsplit against split): 10k DOFs 19–26 against 20–21 ms, 18k 37 against
/// 28–30 ms, 29k 71 against 46–57 ms, 41k 124 against 83 ms, 74k 285 against 157 ms
/// (`benches/results/2026-12-24-cmc-split.md`).
#[cfg(not(test))]
const CMC_SPLIT_MIN_DOFS: usize = 15_000;
/// The unit tests below split every system with a usable separator, so that their exact Newton
/// steps check the split factorisation on small meshes.
#[cfg(test)]
const CMC_SPLIT_MIN_DOFS: usize = 1;
/// Largest damping tried before the Newton system is declared indefinite: the same as the
/// minimal-surface Newton's, which bounds [`MinimalSettings::initial_damping`].
const CMC_MAX_DAMPING: f64 = super::newton::MAX_DAMPING;
/// Openings of collapsed boundary triangles after an indefinite end, at most.
const CMC_OPENING_ROUNDS: usize = 3;
/// Rounds of edge flips after an indefinite or crawling Newton (the bound of `solve_minimal`'s
/// flip rounds); after them Newton goes on without.
const CMC_FLIP_ROUNDS: usize = 100;
/// The Delaunay tolerance of those flips (radians by which the opposite angles may exceed π),
/// that of `solve_minimal`'s.
const CMC_FLIP_TOLERANCE: f64 = 1e-3;
/// Consecutive shortened Newton steps on a non-Delaunay connectivity after which it is flipped
/// (Newton crawls while the minimisation collapses a triangle that a flip would remove).
const CMC_CRAWL_STEPS: usize = 3;

/// The Newton system of the volume-constrained area on the admissible DOFs of Definition 47:
/// $K = B^\top\bigl(\nabla^2 A - \lambda\nabla^2\operatorname{vol}_c + \mu\,(L + M/\ell^2)\otimes I_3\bigr)B$
/// with B the orthonormal basis of each vertex's admissible directions, L the positive
/// semidefinite cotan Laplacian (eq. (2.7)), M the lumped mass matrix and $\ell^2 = A/4\pi$.
/// Lower triangle, one column per DOF, the DOFs of a vertex numbered together.
struct KktSystem {
    pattern: P1Pattern,
    /// First DOF and number of DOFs of each vertex.
    first: Vec<usize>,
    count: Vec<usize>,
    basis: Vec<[DVec3; 3]>,
    /// K's lower triangle renumbered in its elimination order (AMD or nested dissection of the
    /// vertices) with its analysis, kept while the connectivity is; `values` are in that order.
    analysis: Renumbered<split::Analysis>,
    /// K's lower triangle in the vertex numbering (`first`), the order `fill` assembles in.
    matrix_pattern: SymbolicSparseColMat<usize>,
    values: Vec<f64>,
    stiffness: Vec<f64>,
    volume_hessian: Vec<DMat3>,
    area_hessian: Vec<DMat3>,
    mass: Vec<f64>,
}

impl KktSystem {
    fn new(
        mesh: &SurfaceMesh,
        conditions: &[Condition],
        pos: &Positions,
        ordering: NewtonOrdering,
    ) -> Result<Self, MinimalError> {
        let pattern = P1Pattern::new(mesh);
        let n = mesh.n_vertices();
        let (count, basis): (Vec<usize>, Vec<[DVec3; 3]>) =
            conditions.iter().map(tangent_basis).unzip();
        let p = pattern.symbolic();
        let (first, matrix_pattern) = dof_pattern(p, &count);
        let nnz = matrix_pattern.compute_nnz();
        let n_dofs: usize = count.iter().sum();
        // Fill-reducing ordering of the vertex graph, each vertex's DOFs kept together (its
        // blocks are dense). Nested dissection when asked for, or from `CMC_SPLIT_MIN_DOFS`
        // DOFs, where K is split at the dissection's first cut into two halves factored on two
        // threads (`linalg::split_ldlt`); AMD otherwise. On the cube at n = 32 (18k DOFs) AMD
        // and the dissection took 3.6 s each unsplit, and AMD of the DOF graph itself 5.2 s.
        let halved = n_dofs >= CMC_SPLIT_MIN_DOFS && ordering != NewtonOrdering::Amd;
        let dissected = halved || ordering == NewtonOrdering::NestedDissection;
        let whole = |fwd: Vec<usize>| {
            Renumbered::new(
                matrix_pattern.as_ref(),
                &CholeskyOptions {
                    ordering: SymmetricOrdering::Custom(fwd),
                    ..Default::default()
                },
            )
            .map(|r| r.map(split::Analysis::Whole))
        };
        let analysis = if dissected {
            let d = crate::linalg::nested_dissection::dissection(p, pos.as_slice())?;
            let (fwd, sizes) = d.unknowns(&first, &count);
            let cut = if halved {
                split::renumber_dissected_blocked(matrix_pattern.as_ref(), fwd.clone(), sizes, 3)?
            } else {
                None
            };
            match cut {
                Some(a) => a,
                None => whole(fwd)?,
            }
        } else {
            whole(dof_order(
                &crate::linalg::cholesky::amd_order(p)?,
                &first,
                &count,
            ))?
        };
        let slots = pattern.nnz();
        Ok(KktSystem {
            first,
            count,
            basis,
            analysis,
            matrix_pattern,
            values: vec![0.0; nnz],
            stiffness: vec![0.0; slots],
            volume_hessian: vec![DMat3::ZERO; slots],
            area_hessian: vec![DMat3::ZERO; slots],
            mass: vec![0.0; n],
            pattern,
        })
    }

    fn dofs(&self) -> usize {
        self.analysis.pattern.nrows()
    }

    /// The admissible components $B_v^\top g_v$ of a vertex field, in DOF order.
    fn restrict(&self, g: &VertexData<DVec3>) -> Vec<f64> {
        let mut out = vec![0.0; self.dofs()];
        for (v, gv) in g.as_slice().iter().enumerate() {
            for a in 0..self.count[v] {
                out[self.first[v] + a] = self.basis[v][a].dot(*gv);
            }
        }
        out
    }

    /// The displacement $B\delta$ of DOF values δ.
    fn extend(&self, d: &[f64]) -> VertexData<DVec3> {
        (0..self.first.len())
            .map(|v| {
                (0..self.count[v]).fold(DVec3::ZERO, |s, a| {
                    s + d[self.first[v] + a] * self.basis[v][a]
                })
            })
            .collect()
    }

    /// Recomputes the Hessians of area and volume, the cotan Laplacian and the lumped mass at
    /// `pos` (the volume about `reference`).
    fn linearise(
        &mut self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        reference: DVec3,
    ) -> Result<(), MinimalError> {
        let h = super::newton::area_hessian(mesh, pos)?;
        let hv = super::newton::volume_hessian(mesh, pos, reference);
        let p = self.pattern.symbolic();
        for j in 0..p.ncols() {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                let (vi, vj) = (VertexId(i as u32), VertexId(j as u32));
                self.area_hessian[s] = h.block(vi, vj).unwrap_or(DMat3::ZERO);
                self.volume_hessian[s] = hv.block(vi, vj).unwrap_or(DMat3::ZERO);
            }
        }
        self.pattern
            .stiffness_values(mesh, pos, &mut self.stiffness)?;
        self.mass = crate::fem::p1_mass_lumped(mesh, pos)?.into_vec();
        Ok(())
    }

    /// Fills K for multiplier λ and damping μ (see [`KktSystem`]). The mass term keeps the
    /// translations of a closed surface, along which area and volume are invariant and the
    /// Hessians and L vanish, off a zero pivot.
    fn fill(&mut self, lambda: f64, mu: f64) {
        let area: f64 = self.mass.iter().sum();
        let sigma = if area > 0.0 {
            4.0 * std::f64::consts::PI / area
        } else {
            0.0
        };
        let p = self.pattern.symbolic();
        let diag = self.pattern.diagonal_slots();
        let col_ptr = self.matrix_pattern.col_ptr();
        let mut cursor: Vec<usize> = col_ptr[..col_ptr.len() - 1].to_vec();
        for (j, &dj) in diag.iter().enumerate() {
            for (s, &i) in p.col_range(j).zip(p.row_idx_of_col_raw(j)) {
                let mut scalar = mu * self.stiffness[s];
                if dj as usize == s {
                    scalar += mu * sigma * self.mass[j];
                }
                let block = self.area_hessian[s] - lambda * self.volume_hessian[s]
                    + DMat3::from_diagonal(DVec3::splat(scalar));
                for b in 0..self.count[j] {
                    let col = self.first[j] + b;
                    let mb = block * self.basis[j][b];
                    for a in 0..self.count[i] {
                        if self.first[i] + a >= col {
                            self.values[self.analysis.dest[cursor[col]]] = self.basis[i][a].dot(mb);
                            cursor[col] += 1;
                        }
                    }
                }
            }
        }
        debug_assert!(cursor.iter().zip(&col_ptr[1..]).all(|(c, e)| c == e));
    }

    /// K in its elimination order (see `analysis`).
    fn matrix(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.analysis.pattern.as_ref(), &self.values)
    }

    /// $K z$ for `z` in the DOF numbering of [`KktSystem::restrict`].
    #[cfg(test)]
    fn mul(&self, z: &[f64]) -> Vec<f64> {
        let mut kz = vec![0.0; z.len()];
        let zr = self.analysis.rows_to_new(z);
        crate::linalg::sym_lower_mul_add_slice(self.matrix(), &zr, &mut kz, 1.0);
        self.analysis.rows_from_new(&kz)
    }
}

/// The Newton direction at `x`: the solution δ of the linearised optimality system
/// $K\delta - \nu\,B^\top\nabla\operatorname{vol}_c = -B^\top\nabla A$,
/// $\langle B^\top\nabla\operatorname{vol}_c, \delta\rangle = V_0 - \operatorname{vol}_c(x)$
/// by the Schur complement on one factorisation of K: with $p = K^{-1}B^\top\nabla A$ and
/// $q = K^{-1}B^\top\nabla\operatorname{vol}_c$, $\nu = (\langle g_V, p\rangle - c)/\langle g_V, q\rangle$
/// and $\delta = \nu q - p$. `None` when K is not positive definite on the tangent space of the
/// volume level set: by Haynsworth's inertia additivity the bordered matrix has exactly one
/// negative eigenvalue iff K has none, or K has one and $\langle g_V, K^{-1}g_V\rangle < 0$.
fn newton_direction(
    sys: &mut KktSystem,
    ldlt: &mut Option<LdltFactor>,
    ga: &[f64],
    gv: &[f64],
    defect: f64,
) -> Result<Option<Vec<f64>>, MinimalError> {
    let factored = match ldlt {
        Some(f) => f.refactor(sys.matrix()),
        None => LdltFactor::new(&sys.analysis.symbolic, sys.matrix()).map(|f| {
            *ldlt = Some(f);
        }),
    };
    match factored {
        Ok(()) => {}
        Err(SolveError::Singular) => return Ok(None),
        Err(e) => return Err(e.into()),
    }
    let Some(f) = ldlt.as_ref() else {
        return Ok(None);
    };
    let negative = f.inertia().negative;
    if negative > 1 {
        return Ok(None);
    }
    let n = sys.dofs();
    // Rows of K are in its elimination order (`Renumbered`).
    let an = &sys.analysis;
    let mut rhs = [an.rows_to_new(ga), an.rows_to_new(gv)].concat();
    f.solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut rhs, n, 2))?;
    let (p, q) = (an.rows_from_new(&rhs[..n]), an.rows_from_new(&rhs[n..]));
    let (mut vp, mut vq) = (0.0, 0.0);
    for (i, g) in gv.iter().enumerate() {
        vp += g * p[i];
        vq += g * q[i];
    }
    if !(vq.is_finite() && vp.is_finite()) || vq == 0.0 || (negative == 1) != (vq < 0.0) {
        return Ok(None);
    }
    let nu = (vp - defect) / vq;
    Ok(Some((0..n).map(|i| nu * q[i] - p[i]).collect()))
}

/// How [`newton_iterations`] ended.
enum CmcNewtonEnd {
    /// With this stop (`None`: the run is done).
    Done(Option<StopReason>),
    /// On a connectivity that is not Delaunay: its system stayed indefinite, or it took
    /// [`CMC_CRAWL_STEPS`] shortened steps in a row. Edge flips are wanted.
    NeedsFlip,
}

/// The Newton iteration of [`solve_cmc`] from `run.m`; with `may_flip`, it hands an indefinite
/// system or a crawl on a non-Delaunay connectivity back for edge flips.
fn newton_iterations(run: &mut CmcRun<'_>, may_flip: bool) -> Result<CmcNewtonEnd, MinimalError> {
    let mesh = run.level.base.mesh;
    let conditions = run.level.base.conditions;
    let (reference, target) = (run.level.reference, run.level.target);
    let settings = run.settings;
    let mut sys = KktSystem::new(mesh, conditions, &run.m, settings.newton_ordering)?;
    let mut ldlt: Option<LdltFactor> = None;
    let mut mu = settings.initial_damping.max(CMC_MIN_DAMPING);
    let mut shortened = 0;
    while !run.done() {
        let x = run.m.clone();
        let ga_full = geometry::area_gradient(mesh, &x);
        let gv_full = geometry::volume_gradient(mesh, &shifted(&x, reference));
        let (ga, gv) = (sys.restrict(&ga_full), sys.restrict(&gv_full));
        let vv: f64 = gv.iter().map(|g| g * g).sum();
        let lambda = if vv > 0.0 {
            ga.iter().zip(&gv).map(|(a, v)| a * v).sum::<f64>() / vv
        } else {
            0.0
        };
        let defect = cone_volume_about(mesh, &x, reference).0 - target;
        sys.linearise(mesh, &x, reference)?;
        let mut retried = false;
        let delta = loop {
            if mu > CMC_MAX_DAMPING {
                // Typically a triangle has collapsed: the run ends there, not converged, with
                // its last surface (as `solve_minimal` ends a level).
                return Ok(if reshapable(may_flip, mesh, &run.m, conditions) {
                    CmcNewtonEnd::NeedsFlip
                } else {
                    CmcNewtonEnd::Done(Some(StopReason::Indefinite))
                });
            }
            sys.fill(lambda, mu);
            match newton_direction(&mut sys, &mut ldlt, &ga, &gv, defect)? {
                Some(d) => break d,
                None => {
                    retried = true;
                    // Faster while no step has told the scale of the damping needed.
                    mu *= if run.history.is_empty() { 10.0 } else { 4.0 };
                }
            }
        };
        let d = sys.extend(&delta);
        let Some((next, t)) = cmc_line_search(run, &ga_full, &gv_full, lambda, &d)? else {
            return Ok(CmcNewtonEnd::Done(Some(StopReason::LineSearchFailed)));
        };
        run.accept_with(next, Phase::Newton, Some(mu))?;
        shortened = if t < 1.0 { shortened + 1 } else { 0 };
        if shortened >= CMC_CRAWL_STEPS && reshapable(may_flip, mesh, &run.m, conditions) {
            return Ok(CmcNewtonEnd::NeedsFlip);
        }
        mu = if t == 1.0 {
            // A damping that had to be raised is about what the next step needs as well.
            (mu * if retried { 0.25 } else { 0.1 }).max(CMC_MIN_DAMPING)
        } else {
            mu * 4.0
        };
    }
    Ok(CmcNewtonEnd::Done(None))
}

/// Per vertex, the flip rounds in a row at which its star has been flat ([`flat_stars`]). A
/// star is removed only once it has stayed flat through [`FLAT_STAR_ROUNDS`] rounds: a star that
/// flattens on the way often opens again after flips, and removing it then gives up a vertex the
/// surface needed (see the module documentation).
struct FlatStarRounds(Vec<usize>);

impl FlatStarRounds {
    fn new(n: usize) -> Self {
        FlatStarRounds(vec![0; n])
    }

    /// Counts the round's flat `stars`; those flat for [`FLAT_STAR_ROUNDS`] rounds in a row.
    fn persistent(&mut self, stars: Vec<FlatStar>) -> Vec<FlatStar> {
        let mut now = vec![0; self.0.len()];
        for s in &stars {
            now[s.vertex.idx()] = self.0[s.vertex.idx()] + 1;
        }
        self.0 = now;
        stars
            .into_iter()
            .filter(|s| self.0[s.vertex.idx()] >= FLAT_STAR_ROUNDS)
            .collect()
    }
}

/// See [`FlatStarRounds`]. Measured on the 234 helicoids of `benches/cmc_helicoid_scan.sh`
/// (`benches/results/2026-12-24-flat-stars.md`): after 1, 2, 3 and 4 rounds, 232, 232, 231 and
/// 232 converge, and 69, 21, 14 and 10 of the 212 runs that converged without the removal end
/// elsewhere; the 20 runs it rescues take up to 538, 748 and 849 iterations after 2, 3 and 4.
const FLAT_STAR_ROUNDS: usize = 4;

/// Whether edge flips or the removal of flattened stars may and can change the connectivity.
fn reshapable(
    may_flip: bool,
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
) -> bool {
    may_flip
        && (!geometry::is_delaunay(mesh, pos, CMC_FLIP_TOLERANCE)
            || !flat_stars(mesh, pos, conditions).is_empty())
}

/// Backtracking from the Newton displacement d: the first t = 1, ½, ¼, … whose trial point,
/// restored to the prescribed volume, has no degenerate face and satisfies the Armijo condition
/// on the Lagrangian $A - \lambda(\operatorname{vol}_c - V_0)$ with λ frozen at x (where the
/// predicted decrease is below round-off: lowers $\max_v|r_v|$). `None` after 40 halvings.
fn cmc_line_search(
    run: &CmcRun<'_>,
    ga: &VertexData<DVec3>,
    gv: &VertexData<DVec3>,
    lambda: f64,
    d: &VertexData<DVec3>,
) -> Result<Option<(Positions, f64)>, MinimalError> {
    let level = &run.level;
    let mesh = level.base.mesh;
    let x = &run.m;
    let (mut slope, mut scale) = (0.0, 0.0);
    for ((a, v), d) in ga.as_slice().iter().zip(gv.as_slice()).zip(d.as_slice()) {
        slope += (*a - lambda * *v).dot(*d);
        scale += a.length() * d.length();
    }
    let resolvable = -slope > 1e3 * f64::EPSILON * scale;
    let mut t = 1.0;
    for _ in 0..40 {
        let y = level.base.step(x, d, t);
        // A failed restoration only shortens the step.
        if let Ok(z) = level.restore(y) {
            let degenerate =
                !geometry::degenerate_faces(mesh, &z, run.settings.degenerate_tolerance).is_empty();
            if !degenerate {
                let accept = if resolvable {
                    let merit = area_change(mesh, x, &z)
                        - lambda * volume_change(mesh, x, &z, level.reference);
                    merit <= 1e-4 * t * slope
                } else {
                    max_norm(&lagrangian_gradient(level, &z).0) < run.gradient_norm
                };
                if accept {
                    return Ok(Some((z, t)));
                }
            }
        }
        t *= 0.5;
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{grid, torus, Rng};

    #[test]
    fn a_star_is_removed_once_it_has_been_flat_in_enough_rounds_in_a_row() {
        let star = |v: u32| FlatStar {
            vertex: VertexId(v),
            link: [VertexId(0); 3],
            smallest_angle: 0.0,
        };
        let mut rounds = FlatStarRounds::new(4);
        for _ in 1..FLAT_STAR_ROUNDS {
            assert!(rounds.persistent(vec![star(1), star(2)]).is_empty());
        }
        // Vertex 2 opens for a round: its count starts again.
        assert!(rounds.persistent(vec![star(1)]) == vec![star(1)]);
        for _ in 1..FLAT_STAR_ROUNDS {
            assert!(rounds.persistent(vec![star(2)]).is_empty());
        }
        assert!(rounds.persistent(vec![star(2)]) == vec![star(2)]);
    }

    /// $B^\top(\nabla A - \lambda\nabla\operatorname{vol}_c)$ at `x`.
    fn restricted_lagrangian_gradient(
        sys: &KktSystem,
        mesh: &SurfaceMesh,
        x: &Positions,
        lambda: f64,
        reference: DVec3,
    ) -> Vec<f64> {
        let ga = geometry::area_gradient(mesh, x);
        let gv = geometry::volume_gradient(mesh, &shifted(x, reference));
        let g: VertexData<DVec3> = ga
            .as_slice()
            .iter()
            .zip(gv.as_slice())
            .map(|(a, v)| *a - lambda * *v)
            .collect();
        sys.restrict(&g)
    }

    #[test]
    fn the_reference_point_shifts_the_volume_by_a_third_of_its_product_with_the_vector_area() {
        // vol_c = vol_0 − ⟨c, a⟩/3 with a = ½ Σ p × q over the boundary edges (surface on the
        // left): the cone over the boundary from c, a function of the boundary alone. A closed
        // torus has a = 0, so its volume does not depend on c.
        let (tm, tp) = torus(8, 6, 0.1, 3);
        let (gm, gp) = grid(5, 4, 0.15, 0.3, 7);
        let c = DVec3::new(0.4, -0.2, 1.3);
        for (mesh, pos) in [(&tm, &tp), (&gm, &gp)] {
            let a: DVec3 = geometry::boundary_vector_areas(mesh, pos).into_iter().sum();
            let (v0, scale) = cone_volume_about(mesh, pos, DVec3::ZERO);
            let (vc, _) = cone_volume_about(mesh, pos, c);
            let expected = v0 - c.dot(a) / 3.0;
            assert!(
                (vc - expected).abs() < 1e-14 * scale,
                "{vc} vs {expected} (a = {a})"
            );
            if mesh.is_closed() {
                assert_eq!(a, DVec3::ZERO);
            } else {
                assert!((vc - v0).abs() > 1e-2 * scale, "c matters with a boundary");
            }
        }
    }

    #[test]
    fn the_newton_matrix_is_the_derivative_of_the_lagrangian_gradient() {
        // K at μ = 0 against central differences of B^T ∇(A − λ vol_c) (eq. (3.3), (3.5)): a
        // closed torus, and a lifted grid with fixed, sliding and planar vertices and a
        // reference point off the origin (where vol_c depends on it).
        let (tm, tp) = torus(8, 6, 0.1, 3);
        let (gm, gp) = grid(5, 4, 0.15, 0.3, 7);
        let grid_conditions: Vec<Condition> = gm
            .vertices()
            .map(|v| match v.idx() % 4 {
                _ if gm.is_boundary_vertex(v) => Condition::Fixed(gp[v]),
                1 => Condition::OnLine {
                    point: gp[v],
                    direction: DVec3::new(1.0, 2.0, -0.5),
                },
                2 => Condition::InPlane {
                    point: gp[v],
                    normal: DVec3::new(0.3, -1.0, 0.4),
                },
                _ => Condition::Free,
            })
            .collect();
        let cases = [
            (
                &tm,
                &tp,
                vec![Condition::Free; tm.n_vertices()],
                DVec3::ZERO,
                1.7,
            ),
            (&gm, &gp, grid_conditions, DVec3::new(0.4, -0.2, 1.3), -2.3),
        ];
        for (mesh, pos, conditions, reference, lambda) in cases {
            let mut sys = KktSystem::new(mesh, &conditions, pos, NewtonOrdering::Auto).unwrap();
            sys.linearise(mesh, pos, reference).unwrap();
            sys.fill(lambda, 0.0);
            let n = sys.dofs();
            let mut rng = Rng(11);
            let z: Vec<f64> = (0..n).map(|_| rng.next_f64()).collect();
            let kz = sys.mul(&z);
            let h = 1e-6;
            let d = sys.extend(&z);
            let at = |t: f64| -> Positions {
                pos.as_slice()
                    .iter()
                    .zip(d.as_slice())
                    .map(|(p, d)| *p + t * *d)
                    .collect()
            };
            let plus = restricted_lagrangian_gradient(&sys, mesh, &at(h), lambda, reference);
            let minus = restricted_lagrangian_gradient(&sys, mesh, &at(-h), lambda, reference);
            let scale = kz.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                let fd = (plus[i] - minus[i]) / (2.0 * h);
                assert!(
                    (fd - kz[i]).abs() < 1e-6 * scale,
                    "DOF {i}: K z = {} vs difference quotient {fd}",
                    kz[i]
                );
            }
        }
    }

    #[test]
    fn the_damping_is_the_laplacian_plus_a_mass_term_on_every_coordinate() {
        // K(μ) − K(0) = μ (L + 4π M / A) ⊗ I₃ on a free surface: zero on translations only
        // through the mass term, so a constant displacement gets μ·4π/A·m_v.
        let (mesh, pos) = torus(6, 5, 0.1, 5);
        let free = vec![Condition::Free; mesh.n_vertices()];
        let mut sys = KktSystem::new(&mesh, &free, &pos, NewtonOrdering::Auto).unwrap();
        sys.linearise(&mesh, &pos, DVec3::ZERO).unwrap();
        let apply = |sys: &mut KktSystem, mu: f64, z: &[f64]| {
            sys.fill(0.7, mu);
            sys.mul(z)
        };
        let t = DVec3::new(0.3, -1.2, 0.8);
        let z = sys.restrict(&VertexData::filled(mesh.n_vertices(), t));
        let (k0, k1) = (apply(&mut sys, 0.0, &z), apply(&mut sys, 2.0, &z));
        let area = geometry::total_area(&mesh, &pos);
        let mass = crate::fem::p1_mass_lumped(&mesh, &pos).unwrap();
        for v in mesh.vertices() {
            let expected = 2.0 * 4.0 * std::f64::consts::PI / area * mass[v] * t;
            for a in 0..3 {
                let i = 3 * v.idx() + a;
                // Translations are null vectors of the area and volume Hessians of a closed surface.
                assert!(k0[i].abs() < 1e-12, "{v}: {}", k0[i]);
                assert!((k1[i] - expected[a]).abs() < 1e-12, "{v}");
            }
        }
    }

    #[test]
    fn the_split_newton_direction_is_the_unsplit_one() {
        // The bordered Newton system of a jittered torus solved on K split at the nested
        // dissection's first cut (`linalg::split_ldlt`, the halves' LDLᵀ and Bunch–Kaufman on the
        // separator) and on K whole in AMD order: the same direction, and the same verdict on
        // definiteness, at dampings from a definite K to one with several negative eigenvalues.
        let (mesh, pos) = torus(40, 20, 0.1, 7);
        let free = vec![Condition::Free; mesh.n_vertices()];
        let mut split_sys = KktSystem::new(&mesh, &free, &pos, NewtonOrdering::Auto).unwrap();
        let mut whole_sys = KktSystem::new(&mesh, &free, &pos, NewtonOrdering::Amd).unwrap();
        assert!(matches!(
            split_sys.analysis.symbolic,
            split::Analysis::Split(_)
        ));
        assert!(matches!(
            whole_sys.analysis.symbolic,
            split::Analysis::Whole(_)
        ));
        let reference = DVec3::new(0.1, 0.2, -0.1);
        let ga = split_sys.restrict(&geometry::area_gradient(&mesh, &pos));
        let gv = split_sys.restrict(&geometry::volume_gradient(&mesh, &shifted(&pos, reference)));
        let (mut split_ldlt, mut whole_ldlt) = (None, None);
        let (mut verdicts, mut solved) = (Vec::new(), 0);
        for sys in [&mut split_sys, &mut whole_sys] {
            sys.linearise(&mesh, &pos, reference).unwrap();
        }
        for mu in [1.0, 0.5, 0.3, 0.2, 0.1, 0.05, 1e-2, 1e-4] {
            split_sys.fill(0.9, mu);
            whole_sys.fill(0.9, mu);
            let a = newton_direction(&mut split_sys, &mut split_ldlt, &ga, &gv, 1e-3).unwrap();
            let b = newton_direction(&mut whole_sys, &mut whole_ldlt, &ga, &gv, 1e-3).unwrap();
            let inertia = |f: &Option<LdltFactor>| f.as_ref().unwrap().inertia();
            assert_eq!(inertia(&split_ldlt), inertia(&whole_ldlt), "μ = {mu}");
            verdicts.push(inertia(&split_ldlt).negative);
            assert_eq!(a.is_some(), b.is_some(), "μ = {mu}");
            if let (Some(a), Some(b)) = (a, b) {
                solved += 1;
                let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let diff = a
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                assert!(diff <= 1e-9 * scale, "μ = {mu}: {diff:e} of {scale:e}");
            }
        }
        assert!(solved >= 2, "{solved}: {verdicts:?}");
        // From definite, through one negative eigenvalue (definite on the level set's tangent
        // space, solved), to several.
        assert_eq!(verdicts[0], 0, "{verdicts:?}");
        assert!(verdicts.contains(&1), "{verdicts:?}");
        assert!(verdicts[7] > 1, "{verdicts:?}");
    }
}
