//! Iterative solvers: preconditioned conjugate gradients for sparse SPD systems (several
//! right-hand sides, Jacobi or IC(0) preconditioning), and the nonlinear conjugate gradient method
//! of Polthier §2.5 (Fletcher–Reeves and Polak–Ribière directions, eq. (2.17), with line
//! minimisations) for energies that are not quadratic.
//!
//! The line search of the nonlinear method is the strong-Wolfe bracketing/zoom search of Nocedal &
//! Wright, *Numerical Optimization*, Alg. 3.5–3.6 (sufficient decrease $c_1 = 10^{-4}$, curvature
//! $c_2 = 0.1$ by default), with safeguarded cubic interpolation; where function values stop
//! being distinguishable in rounding it falls back to the approximate Wolfe conditions of Hager &
//! Zhang (2005), which use only the slope, so gradients can be driven far below √ε. The strong Wolfe conditions with
//! $c_2 < \tfrac12$ make every Fletcher–Reeves direction a descent direction; Polak–Ribière uses
//! the non-negative variant $\beta = \max(0, \beta_{PR})$ and restarts on loss of descent. On an
//! exact quadratic the method reduces to linear CG when the line minimisations are exact.

use faer::sparse::SparseColMatRef;
use faer::{MatMut, MatRef};

use super::{square, sym_lower_mul_add_slice, SolveError};

/// Preconditioner of [`conjugate_gradient`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Preconditioner {
    /// None (plain CG).
    Identity,
    /// Diagonal scaling $M = \operatorname{diag}(A)$.
    #[default]
    Jacobi,
    /// Incomplete Cholesky with zero fill, IC(0), on the lower-triangle pattern of A. On a
    /// breakdown (non-positive pivot) the diagonal is shifted, $A + \alpha\,\mathrm{diag}(A)$,
    /// with α = 10⁻³, 10⁻², … until it succeeds (Manteuffel's shifted IC).
    IncompleteCholesky,
}

/// Options of [`conjugate_gradient`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgOptions {
    /// Stop when the relative residual $\|b - Ax\|_2 / \|b\|_2$ is at most this.
    pub tolerance: f64,
    /// Iteration cap per right-hand side.
    pub max_iterations: usize,
    /// Preconditioner.
    pub preconditioner: Preconditioner,
}

impl Default for CgOptions {
    fn default() -> Self {
        CgOptions {
            tolerance: 1e-10,
            max_iterations: 10_000,
            preconditioner: Preconditioner::Jacobi,
        }
    }
}

/// Outcome of a converged [`conjugate_gradient`] run, per right-hand side.
#[derive(Clone, Debug, PartialEq)]
pub struct CgReport {
    /// Iterations used for each column.
    pub iterations: Vec<usize>,
    /// Final relative residual $\|b - Ax\|/\|b\|$ of each column (recomputed, not recursive).
    pub residuals: Vec<f64>,
}

enum Precond {
    Identity,
    Jacobi(Vec<f64>),
    Ic0 {
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
        val: Vec<f64>,
    },
}

impl Precond {
    fn build(a: SparseColMatRef<'_, usize, f64>, kind: Preconditioner) -> Result<Self, SolveError> {
        let n = a.ncols();
        let mut diag = vec![0.0; n];
        for (j, d) in diag.iter_mut().enumerate() {
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                if i == j {
                    *d += v;
                }
            }
            if *d <= 0.0 {
                return Err(SolveError::NotPositiveDefinite { column: j });
            }
        }
        match kind {
            Preconditioner::Identity => Ok(Precond::Identity),
            Preconditioner::Jacobi => Ok(Precond::Jacobi(diag.iter().map(|d| 1.0 / d).collect())),
            Preconditioner::IncompleteCholesky => {
                // Lower pattern with the (summed) diagonal first in every column, rows sorted.
                let mut col_ptr = vec![0usize];
                let mut row_idx = Vec::new();
                let mut base = Vec::new();
                let mut col: Vec<(usize, f64)> = Vec::new();
                for (j, &dj) in diag.iter().enumerate() {
                    col.clear();
                    for (&i, &v) in a
                        .symbolic()
                        .row_idx_of_col_raw(j)
                        .iter()
                        .zip(a.val_of_col(j))
                    {
                        if i > j {
                            col.push((i, v));
                        }
                    }
                    col.sort_unstable_by_key(|e| e.0);
                    row_idx.push(j);
                    base.push(dj);
                    for &(i, v) in &col {
                        if row_idx.last() == Some(&i) {
                            *base.last_mut().expect("nonempty") += v;
                        } else {
                            row_idx.push(i);
                            base.push(v);
                        }
                    }
                    col_ptr.push(row_idx.len());
                }
                let mut shift = 0.0;
                loop {
                    let mut val = base.clone();
                    for &p in &col_ptr[..n] {
                        val[p] *= 1.0 + shift;
                    }
                    if ic0_in_place(&col_ptr, &row_idx, &mut val) {
                        return Ok(Precond::Ic0 {
                            col_ptr,
                            row_idx,
                            val,
                        });
                    }
                    shift = if shift == 0.0 { 1e-3 } else { shift * 10.0 };
                    if shift > 1e3 {
                        return Err(SolveError::Singular);
                    }
                }
            }
        }
    }

    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Precond::Identity => z.copy_from_slice(r),
            Precond::Jacobi(inv) => {
                for ((z, r), d) in z.iter_mut().zip(r).zip(inv) {
                    *z = r * d;
                }
            }
            Precond::Ic0 {
                col_ptr,
                row_idx,
                val,
            } => {
                z.copy_from_slice(r);
                let n = z.len();
                for j in 0..n {
                    let p0 = col_ptr[j];
                    z[j] /= val[p0];
                    let zj = z[j];
                    for p in p0 + 1..col_ptr[j + 1] {
                        z[row_idx[p]] -= val[p] * zj;
                    }
                }
                for j in (0..n).rev() {
                    let p0 = col_ptr[j];
                    let mut s = z[j];
                    for p in p0 + 1..col_ptr[j + 1] {
                        s -= val[p] * z[row_idx[p]];
                    }
                    z[j] = s / val[p0];
                }
            }
        }
    }
}

/// IC(0) in place on a lower CSC pattern whose columns start with the diagonal. Returns false on
/// a non-positive pivot.
fn ic0_in_place(col_ptr: &[usize], row_idx: &[usize], val: &mut [f64]) -> bool {
    let n = col_ptr.len() - 1;
    for k in 0..n {
        let (p0, p1) = (col_ptr[k], col_ptr[k + 1]);
        let d = val[p0];
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return false;
        }
        let d = d.sqrt();
        val[p0] = d;
        for v in &mut val[p0 + 1..p1] {
            *v /= d;
        }
        for p in p0 + 1..p1 {
            let j = row_idx[p];
            let ljk = val[p];
            // L[i, j] -= L[i, k] L[j, k] for i ≥ j in column k ∩ pattern of column j.
            let mut q = col_ptr[j];
            let qend = col_ptr[j + 1];
            for r in p..p1 {
                let i = row_idx[r];
                while q < qend && row_idx[q] < i {
                    q += 1;
                }
                if q == qend {
                    break;
                }
                if row_idx[q] == i {
                    val[q] -= val[r] * ljk;
                }
            }
        }
    }
    true
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Preconditioned conjugate gradients for $A X = B$, A n×n symmetric positive definite (lower
/// triangle read), B and X n×k; `x` holds the initial guess on entry and the iterate on exit.
///
/// # Errors
/// [`SolveError::NotConverged`] (with the last iterate left in `x`; `iterations` and `residual`
/// are those of the worst column) if a column misses the tolerance within the iteration cap;
/// [`SolveError::DimensionMismatch`], [`SolveError::NonFinite`] for bad input;
/// [`SolveError::NotPositiveDefinite`] for a non-positive diagonal entry or a non-positive
/// curvature $p^\top A p \le 0$.
pub fn conjugate_gradient(
    a: SparseColMatRef<'_, usize, f64>,
    b: MatRef<'_, f64>,
    mut x: MatMut<'_, f64>,
    options: &CgOptions,
) -> Result<CgReport, SolveError> {
    let n = square(a.nrows(), a.ncols())?;
    for (what, got) in [("rhs rows", b.nrows()), ("solution rows", x.nrows())] {
        if got != n {
            return Err(SolveError::DimensionMismatch {
                what,
                expected: n,
                got,
            });
        }
    }
    if x.ncols() != b.ncols() {
        return Err(SolveError::DimensionMismatch {
            what: "solution columns",
            expected: b.ncols(),
            got: x.ncols(),
        });
    }
    super::cholesky::check_finite(a)?;
    for c in 0..b.ncols() {
        for i in 0..n {
            if !b[(i, c)].is_finite() || !x[(i, c)].is_finite() {
                return Err(SolveError::NonFinite {
                    what: if b[(i, c)].is_finite() {
                        "initial guess"
                    } else {
                        "rhs"
                    },
                    row: i,
                    col: c,
                });
            }
        }
    }
    let m = Precond::build(a, options.preconditioner)?;
    let mut report = CgReport {
        iterations: Vec::new(),
        residuals: Vec::new(),
    };
    let mut worst: Option<(usize, f64)> = None;
    let (mut xs, mut r, mut z, mut p, mut q) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    for c in 0..b.ncols() {
        for i in 0..n {
            xs[i] = x[(i, c)];
            r[i] = b[(i, c)];
        }
        sym_lower_mul_add_slice(a, &xs, &mut r, -1.0);
        let bnorm = (0..n).map(|i| b[(i, c)].powi(2)).sum::<f64>().sqrt();
        let scale = if bnorm > 0.0 { bnorm } else { 1.0 };
        let mut rel = norm(&r) / scale;
        let mut it = 0;
        if rel > options.tolerance {
            m.apply(&r, &mut z);
            p.copy_from_slice(&z);
            let mut rz = dot(&r, &z);
            while it < options.max_iterations {
                q.fill(0.0);
                sym_lower_mul_add_slice(a, &p, &mut q, 1.0);
                let pq = dot(&p, &q);
                if pq.is_nan() || pq <= 0.0 {
                    for i in 0..n {
                        x[(i, c)] = xs[i];
                    }
                    return Err(SolveError::NotPositiveDefinite { column: c });
                }
                let alpha = rz / pq;
                for i in 0..n {
                    xs[i] += alpha * p[i];
                    r[i] -= alpha * q[i];
                }
                it += 1;
                rel = norm(&r) / scale;
                if rel <= options.tolerance {
                    break;
                }
                m.apply(&r, &mut z);
                let rz_next = dot(&r, &z);
                let beta = rz_next / rz;
                rz = rz_next;
                for i in 0..n {
                    p[i] = z[i] + beta * p[i];
                }
            }
        }
        // True residual of the final iterate.
        for i in 0..n {
            r[i] = b[(i, c)];
            x[(i, c)] = xs[i];
        }
        sym_lower_mul_add_slice(a, &xs, &mut r, -1.0);
        let true_rel = norm(&r) / scale;
        if rel > options.tolerance {
            let w = worst.get_or_insert((it, true_rel));
            if true_rel >= w.1 {
                *w = (it, true_rel);
            }
        }
        report.iterations.push(it);
        report.residuals.push(true_rel);
    }
    match worst {
        Some((iterations, residual)) => Err(SolveError::NotConverged {
            iterations,
            residual,
            tolerance: options.tolerance,
        }),
        None => Ok(report),
    }
}

/// Direction update of [`nonlinear_conjugate_gradient`] (Polthier §2.5, eq. (2.17) without the
/// Hessian).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NcgMethod {
    /// Fletcher–Reeves: $\beta = g_{i+1}^\top g_{i+1} / g_i^\top g_i$.
    FletcherReeves,
    /// Polak–Ribière (non-negative): $\beta = \max\bigl(0, g_{i+1}^\top (g_{i+1} - g_i) / g_i^\top g_i\bigr)$.
    #[default]
    PolakRibiere,
}

/// Options of [`nonlinear_conjugate_gradient`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NcgOptions {
    /// Direction update.
    pub method: NcgMethod,
    /// Stop when the Euclidean norm of the gradient is at most this.
    pub gradient_tolerance: f64,
    /// Cap on outer iterations (line minimisations).
    pub max_iterations: usize,
    /// Restart with steepest descent every this many iterations (`None`: every n, the dimension).
    pub restart: Option<usize>,
    /// Sufficient-decrease constant of the strong Wolfe conditions.
    pub c1: f64,
    /// Curvature constant of the strong Wolfe conditions (< ½ for Fletcher–Reeves).
    pub c2: f64,
    /// Cap on objective evaluations per line search.
    pub max_line_search: usize,
}

impl Default for NcgOptions {
    fn default() -> Self {
        NcgOptions {
            method: NcgMethod::PolakRibiere,
            gradient_tolerance: 1e-8,
            max_iterations: 10_000,
            restart: None,
            c1: 1e-4,
            c2: 0.1,
            max_line_search: 40,
        }
    }
}

/// Outcome of a converged [`nonlinear_conjugate_gradient`] run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NcgReport {
    /// Outer iterations (line minimisations).
    pub iterations: usize,
    /// Objective evaluations (value + gradient), all line searches included.
    pub evaluations: usize,
    /// Final objective value.
    pub value: f64,
    /// Final Euclidean gradient norm.
    pub gradient_norm: f64,
}

struct Objective<'f, F> {
    f: &'f mut F,
    evaluations: usize,
}

impl<F: FnMut(&[f64], &mut [f64]) -> f64> Objective<'_, F> {
    fn eval(&mut self, x: &[f64], g: &mut [f64]) -> f64 {
        self.evaluations += 1;
        let v = (self.f)(x, g);
        if v.is_finite() && g.iter().all(|v| v.is_finite()) {
            v
        } else {
            f64::INFINITY
        }
    }
}

/// One point of the line search: step, value, directional derivative.
#[derive(Clone, Copy)]
struct Pt {
    a: f64,
    f: f64,
    d: f64,
}

/// Minimiser of the cubic interpolating (a, fa, da) and (b, fb, db), if it exists.
fn cubic_min(p: Pt, q: Pt) -> Option<f64> {
    let d1 = p.d + q.d - 3.0 * (p.f - q.f) / (p.a - q.a);
    let disc = d1 * d1 - p.d * q.d;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let d2 = (q.a - p.a).signum() * disc.sqrt();
    let t = q.a - (q.a - p.a) * (q.d + d2 - d1) / (q.d - p.d + 2.0 * d2);
    t.is_finite().then_some(t)
}

/// Strong-Wolfe line search along `dir` from `x` (value `f0`, slope `d0 < 0`). On success the
/// trial point and its gradient are left in `xt`/`gt` and its value is returned.
#[allow(clippy::too_many_arguments)]
fn line_search<F: FnMut(&[f64], &mut [f64]) -> f64>(
    obj: &mut Objective<'_, F>,
    x: &[f64],
    dir: &[f64],
    f0: f64,
    d0: f64,
    a_init: f64,
    opts: &NcgOptions,
    xt: &mut [f64],
    gt: &mut [f64],
) -> Option<f64> {
    let mut eval = |a: f64, xt: &mut [f64], gt: &mut [f64]| -> Pt {
        for ((t, x), d) in xt.iter_mut().zip(x).zip(dir) {
            *t = x + a * d;
        }
        let f = obj.eval(xt, gt);
        Pt {
            a,
            f,
            d: dot(gt, dir),
        }
    };
    // Values closer than `eps_f` are indistinguishable in rounding; there the search relies on
    // the slope (the approximate Wolfe conditions of Hager & Zhang, 2005).
    let eps_f = 1e-10 * f0.abs().max(f64::MIN_POSITIVE);
    let decreased = |p: Pt, best: f64| {
        (p.f <= f0 + opts.c1 * p.a * d0 && p.f <= best)
            || (p.f <= f0 + eps_f && p.f <= best + eps_f && p.d <= (2.0 * opts.c1 - 1.0) * d0)
    };
    let origin = Pt {
        a: 0.0,
        f: f0,
        d: d0,
    };
    let mut prev = origin;
    let mut a = a_init;
    let mut lo;
    let mut hi;
    let mut budget = opts.max_line_search;
    // Bracketing phase (Nocedal & Wright Alg. 3.5).
    loop {
        if budget == 0 {
            return None;
        }
        budget -= 1;
        let cur = eval(a, xt, gt);
        if !decreased(cur, if prev.a > 0.0 { prev.f } else { f64::INFINITY }) {
            lo = prev;
            hi = cur;
            break;
        }
        if cur.d.abs() <= -opts.c2 * d0 {
            return Some(cur.f);
        }
        if cur.d >= 0.0 {
            lo = cur;
            hi = prev;
            break;
        }
        prev = cur;
        a *= 2.0;
    }
    // Zoom phase (Alg. 3.6) with safeguarded cubic (or, in the flat regime, secant) steps.
    loop {
        if budget == 0 {
            return None;
        }
        budget -= 1;
        let (l, h) = (lo.a.min(hi.a), lo.a.max(hi.a));
        let width = h - l;
        if width <= f64::EPSILON * h.max(1.0) {
            return None;
        }
        let mut t = if !hi.f.is_finite() {
            0.5 * (l + h)
        } else if (hi.f - lo.f).abs() <= eps_f {
            lo.a - lo.d * (hi.a - lo.a) / (hi.d - lo.d)
        } else {
            cubic_min(lo, hi).unwrap_or(0.5 * (l + h))
        };
        if !(t > l + 0.1 * width && t < h - 0.1 * width) {
            t = 0.5 * (l + h);
        }
        let cur = eval(t, xt, gt);
        if !decreased(cur, lo.f) {
            hi = cur;
        } else {
            if cur.d.abs() <= -opts.c2 * d0 {
                return Some(cur.f);
            }
            if cur.d * (hi.a - lo.a) >= 0.0 {
                hi = lo;
            }
            lo = cur;
        }
    }
}

/// Nonlinear conjugate gradients (Polthier §2.5) minimising `f`, an objective returning the value
/// and writing the gradient into its second argument, from the start point in `x` (length n);
/// `x` holds the last iterate on exit.
///
/// # Errors
/// [`SolveError::NotConverged`] (`residual` = final gradient norm, last iterate in `x`) when the
/// iteration cap is reached, or when a line search fails even along the steepest-descent
/// direction (the objective is not smooth enough, or the tolerance is below what rounding
/// allows); [`SolveError::NonFinite`] if the objective or its gradient is not finite at the start
/// point.
pub fn nonlinear_conjugate_gradient<F: FnMut(&[f64], &mut [f64]) -> f64>(
    mut f: F,
    x: &mut [f64],
    options: &NcgOptions,
) -> Result<NcgReport, SolveError> {
    let n = x.len();
    let mut obj = Objective {
        f: &mut f,
        evaluations: 0,
    };
    let mut g = vec![0.0; n];
    let mut fx = obj.eval(x, &mut g);
    if !fx.is_finite() {
        return Err(SolveError::NonFinite {
            what: "objective at the start point",
            row: 0,
            col: 0,
        });
    }
    let restart = options.restart.unwrap_or(n.max(1));
    let mut dir: Vec<f64> = g.iter().map(|v| -v).collect();
    let (mut xt, mut gt) = (vec![0.0; n], vec![0.0; n]);
    let mut gnorm = norm(&g);
    let mut gg = gnorm * gnorm;
    let mut iterations = 0;
    let mut since_restart = 0;
    let mut prev_step: Option<(f64, f64)> = None; // (step, slope) of the last line search
    while gnorm > options.gradient_tolerance {
        if iterations >= options.max_iterations {
            return Err(SolveError::NotConverged {
                iterations,
                residual: gnorm,
                tolerance: options.gradient_tolerance,
            });
        }
        let mut d0 = dot(&g, &dir);
        if d0.is_nan() || d0 >= 0.0 {
            for (d, gi) in dir.iter_mut().zip(&g) {
                *d = -gi;
            }
            d0 = -gg;
            since_restart = 0;
        }
        let a_init = match prev_step {
            Some((a, s)) => (a * s / d0).min(1e10),
            None => 1.0 / norm(&dir).max(f64::MIN_POSITIVE),
        };
        let mut found = line_search(&mut obj, x, &dir, fx, d0, a_init, options, &mut xt, &mut gt);
        if found.is_none() && since_restart > 0 {
            // Retry along steepest descent.
            for (d, gi) in dir.iter_mut().zip(&g) {
                *d = -gi;
            }
            d0 = -gg;
            since_restart = 0;
            let a0 = 1.0 / norm(&dir).max(f64::MIN_POSITIVE);
            found = line_search(&mut obj, x, &dir, fx, d0, a0, options, &mut xt, &mut gt);
        }
        let Some(f_new) = found else {
            return Err(SolveError::NotConverged {
                iterations,
                residual: gnorm,
                tolerance: options.gradient_tolerance,
            });
        };
        let step = dot(&xt, &dir) - dot(x, &dir);
        let dd = dot(&dir, &dir);
        prev_step = Some((if dd > 0.0 { step / dd } else { 1.0 }, d0));
        x.copy_from_slice(&xt);
        fx = f_new;
        let gg_new = dot(&gt, &gt);
        let beta = match options.method {
            NcgMethod::FletcherReeves => gg_new / gg,
            NcgMethod::PolakRibiere => ((gg_new - dot(&gt, &g)) / gg).max(0.0),
        };
        g.copy_from_slice(&gt);
        gg = gg_new;
        gnorm = gg.sqrt();
        iterations += 1;
        since_restart += 1;
        if since_restart >= restart {
            since_restart = 0;
            for (d, gi) in dir.iter_mut().zip(&g) {
                *d = -gi;
            }
        } else {
            for (d, gi) in dir.iter_mut().zip(&g) {
                *d = -gi + beta * *d;
            }
        }
    }
    Ok(NcgReport {
        iterations,
        evaluations: obj.evaluations,
        value: fx,
        gradient_norm: gnorm,
    })
}

/// How [`operator_cg`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CgEnd {
    /// The recursive relative residual reached the tolerance.
    Converged,
    /// The iteration cap was reached first; the iterate is still a descent direction.
    MaxIterations,
    /// $p^\top A p \le 0$ for a search direction: A is not positive definite.
    NegativeCurvature,
}

/// The outcome of [`operator_cg`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CgOutcome {
    pub(crate) end: CgEnd,
    pub(crate) iterations: usize,
}

/// Preconditioned conjugate gradients on $A x = b$ from $x = 0$, with A and the preconditioner
/// $P^{-1}$ given as functions `apply(x, y)`: y = A x and `precondition(r, z)`: z = P⁻¹ r; stops
/// when $\|r\|_2 \le$ `tolerance` $\cdot \|b\|_2$ (recursive residual) or after `max_iterations`.
///
/// # Errors
/// Whatever `precondition` returns.
pub(crate) fn operator_cg(
    mut apply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&[f64], &mut [f64]) -> Result<(), SolveError>,
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> Result<CgOutcome, SolveError> {
    let n = b.len();
    x.fill(0.0);
    let target = tolerance * norm(b);
    let mut r = b.to_vec();
    let mut z = vec![0.0; n];
    let mut q = vec![0.0; n];
    let end = |end, iterations| Ok(CgOutcome { end, iterations });
    if norm(&r) <= target {
        return end(CgEnd::Converged, 0);
    }
    precondition(&r, &mut z)?;
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    for iteration in 1..=max_iterations {
        apply(&p, &mut q);
        let pq = dot(&p, &q);
        if pq.is_nan() || pq <= 0.0 {
            return end(CgEnd::NegativeCurvature, iteration);
        }
        let alpha = rz / pq;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        if norm(&r) <= target {
            return end(CgEnd::Converged, iteration);
        }
        precondition(&r, &mut z)?;
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    end(CgEnd::MaxIterations, max_iterations)
}
