//! A sparse Cholesky factorisation split across a vertex separator into two halves that are
//! factored and solved on two threads: one level of George's nested dissection.
//!
//! Number the unknowns as $(P_0, P_1, S)$, where no entry of the symmetric positive definite
//! matrix $A$ couples $P_0$ and $P_1$. Its Cholesky factor is then
//!
//! $$L = \begin{pmatrix} L_0 & & \\ & L_1 & \\ L_{S0} & L_{S1} & L_S \end{pmatrix},\qquad
//!   L_i L_i^\top = A_{ii},\quad L_{Si} L_i^\top = A_{Si},\quad
//!   L_S L_S^\top = A_{SS} - L_{S0}L_{S0}^\top - L_{S1}L_{S1}^\top .$$
//!
//! Half $i$ factors the principal submatrix $K_i$ of $A$ on $P_i \cup S$, positive definite as a
//! principal submatrix of $A$, with the sparse supernodal Cholesky. Its factor is
//! $\begin{pmatrix} L_i & \\ L_{Si} & M_i \end{pmatrix}$ with
//! $M_i M_i^\top = A_{SS} - L_{Si}L_{Si}^\top$, so the separator's Schur complement is
//! $M_0 M_0^\top + M_1 M_1^\top - A_{SS}$, an |S|×|S| matrix factored densely.
//!
//! A solve runs each half's forward substitution through its own columns, which gives
//! $y_i = L_i^{-1} b_i$ and $-L_{Si} y_i$; solves $L_S L_S^\top x_S = b_S - L_{S0} y_0 - L_{S1} y_1$;
//! and runs each half's back substitution $x_i = L_i^{-\top}(y_i - L_{Si}^\top x_S)$. The
//! substitutions read the half's supernodal factor in its own precision and compute in double;
//! $M_i$ serves only the Schur complement.
//!
//! The separator is a caller's ([`renumber_dissected`]: the first cut of a geometric nested
//! dissection, the halves in its order), or comes from a rooted level structure
//! ([`Analysis::renumber`], each half then ordered by approximate minimum degree): breadth-first
//! levels from a pseudo-peripheral vertex, the vertices of one level that touch the next, the
//! level chosen to balance the halves, and chosen once more if the halves' factorisation work
//! (the flops of their symbolic factors) differs by more than 5%. On the surface meshes of this
//! crate it is a curve across the mesh: 312 of the 98,592 unknowns of the Pinkall–Polthier
//! benchmark cylinder by levels, 220 of the 49,280 of the 50k catenoid's normal block at the
//! dissection's cut. The result equals the unsplit factorisation's up to rounding, and depends
//! only on the matrix, never on the number of threads: on one thread the halves run one after
//! the other.

use std::collections::VecDeque;

use rayon::prelude::*;
use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, LltError, LltRegularization};
use faer::linalg::matmul::triangular::{matmul, BlockStructure};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Accum, Mat, MatMut, MatRef, Par, Spec};

use super::cholesky::{
    amd_order, inverse_permutation, zeroed, Cholesky, CholeskyOptions, FactorScalar, FactorStorage,
    Renumbered, SymbolicCholesky, SymmetricOrdering,
};
use super::{check_rhs, dof_pattern, square, symmetric_adjacency, SolveError};

/// Separators of more than this many times √n of the n unknowns, or of more than
/// [`MAX_SEPARATOR`], are not used. The dense work on the separator takes about |S|³ flops of
/// wall time (each half's trailing block and its product, then the Schur complement's
/// factorisation), which at |S| = c√n is c³n^{3/2}, against about 36 n^{3/2} for the whole sparse
/// factorisation of a mesh Laplacian (measured at 100k unknowns), half of which the split saves.
const MAX_SEPARATOR_PER_ROOT: f64 = 2.0;

/// The largest separator used: its dense blocks take 5·|S|² values.
const MAX_SEPARATOR: usize = 1_500;

/// The smaller half must hold at least this fraction of the unknowns outside the separator, or
/// the split would leave one thread most of the work.
const MIN_HALF_FRACTION: usize = 4;

/// Rounds of the pseudo-peripheral vertex search (George–Liu): each moves the root to a vertex of
/// least degree in the last level while the eccentricity grows.
const PERIPHERAL_ROUNDS: usize = 8;

/// The analysis a factorisation of a renumbered pattern is built on: one sparse Cholesky, or two
/// halves and a separator.
#[derive(Clone, Debug)]
pub(crate) enum Analysis {
    Whole(SymbolicCholesky),
    Split(Arc<SplitAnalysis>),
}

/// A numeric factorisation on an [`Analysis`], stored in precision `T`.
#[derive(Debug)]
pub(crate) enum Factor<T: FactorScalar = f64> {
    Whole(Cholesky<T>),
    Split(Box<SplitCholesky<T>>),
}

impl Analysis {
    /// Renumbers the lower-triangle `pattern` into its elimination order and analyses it: split
    /// across a separator when it has at least `split_min` unknowns and a usable separator, else
    /// as [`Renumbered::new`] with `options`.
    ///
    /// # Errors
    /// As [`SymbolicCholesky::new`].
    pub(crate) fn renumber(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        options: &CholeskyOptions,
        split_min: Option<usize>,
    ) -> Result<Renumbered<Analysis>, SolveError> {
        let n = square(pattern.nrows(), pattern.ncols())?;
        if split_min.is_some_and(|min| n >= min && n >= 2) {
            let (ptr, adj) = symmetric_adjacency(pattern);
            let levels = Levels::new(&ptr, &adj);
            if let Some(first) = split_with(pattern, &levels, [1.0, 1.0])? {
                let work = first.symbolic.work();
                let best = match rebalanced(&first.symbolic, work) {
                    Some(weights) => match split_with(pattern, &levels, weights)? {
                        Some(second) if max(second.symbolic.work()) < max(work) => second,
                        _ => first,
                    },
                    None => first,
                };
                return Ok(best.map(Analysis::Split));
            }
        }
        Ok(Renumbered::new(pattern, options)?.map(Analysis::Whole))
    }

    /// The separator's size, if split.
    pub(crate) fn separator(&self) -> Option<usize> {
        match self {
            Analysis::Whole(_) => None,
            Analysis::Split(s) => Some(s.sizes[2]),
        }
    }
}

/// Whether a separator splitting the unknowns into halves and separator of `sizes` =
/// (|P₀|, |P₁|, |S|) is worth the split: |S| at most [`MAX_SEPARATOR`] and
/// [`MAX_SEPARATOR_PER_ROOT`]·√n, the smaller half at least 1/[`MIN_HALF_FRACTION`] of the rest.
fn usable(sizes: [usize; 3]) -> bool {
    usable_blocked(sizes, 1)
}

/// [`usable`] for a matrix whose unknowns come in dense blocks of `block` per mesh vertex (the
/// three coordinates of a vertex): its sparse factorisation takes about $b^{3/2}$ times the
/// work of a scalar one on the same number n of unknowns ($(n/b)^{3/2}$ vertices, $b^3$ per
/// block operation), so the separator may be $\sqrt b$ times larger for the same share of
/// dense work.
fn usable_blocked(sizes: [usize; 3], block: usize) -> bool {
    let [n0, n1, sep] = sizes;
    let n = n0 + n1 + sep;
    sep <= MAX_SEPARATOR
        && sep as f64 <= MAX_SEPARATOR_PER_ROOT * ((block.max(1) * n) as f64).sqrt()
        && n0.min(n1) * MIN_HALF_FRACTION >= n - sep
}

/// A split at the first cut of a nested dissection: the order of the unknowns (`fwd[i]` = old
/// index of row i, numbering P₀, then P₁, then the separator) and (|P₀|, |P₁|, |S|).
#[derive(Clone, Debug)]
pub(crate) struct Cut {
    pub(crate) fwd: Vec<usize>,
    pub(crate) sizes: [usize; 3],
}

/// Renumbers and analyses `pattern`: split at `cut` if given and usable
/// ([`renumber_dissected`]), else as [`Analysis::renumber`] (split across a level structure
/// from `split_min` unknowns on, or whole with `options`).
///
/// # Errors
/// As [`renumber_dissected`] and [`Analysis::renumber`].
pub(crate) fn analyse(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    options: &CholeskyOptions,
    cut: Option<Cut>,
    split_min: Option<usize>,
) -> Result<Renumbered<Analysis>, SolveError> {
    if let Some(Cut { fwd, sizes }) = cut {
        if let Some(a) = renumber_dissected(pattern, fwd, sizes)? {
            return Ok(a);
        }
    }
    Analysis::renumber(pattern, options, split_min)
}

/// Renumbers the lower-triangle `pattern` by a dissection `fwd` (`fwd[i]` = old index of new row
/// i) that numbers $P_0$, then $P_1$, then the separator $S$, of `sizes` = (|P₀|, |P₁|, |S|), each
/// half in the order `fwd` gives it, and analyses it split; `None` if the separator is not
/// [`usable`], if an entry of `pattern` couples $P_0$ and $P_1$, or if a half does not come out
/// supernodal. This takes the cut and the halves' orderings from the caller (a geometric nested
/// dissection: `linalg::nested_dissection`) instead of searching a level structure and ordering
/// each half by AMD as [`Analysis::renumber`] does.
///
/// # Errors
/// [`SolveError::InvalidOrdering`] if `fwd` is not a permutation of the rows,
/// [`SolveError::DimensionMismatch`] if `sizes` does not add up to them; otherwise as
/// [`SymbolicCholesky::new`].
pub(crate) fn renumber_dissected(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    fwd: Vec<usize>,
    sizes: [usize; 3],
) -> Result<Option<Renumbered<Analysis>>, SolveError> {
    renumber_dissected_blocked(pattern, fwd, sizes, 1)
}

/// [`renumber_dissected`] for unknowns in dense blocks of `block` per vertex, which admits a
/// larger separator ([`usable_blocked`]).
///
/// # Errors
/// As [`renumber_dissected`].
pub(crate) fn renumber_dissected_blocked(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    fwd: Vec<usize>,
    sizes: [usize; 3],
    block: usize,
) -> Result<Option<Renumbered<Analysis>>, SolveError> {
    let n = square(pattern.nrows(), pattern.ncols())?;
    if sizes.iter().sum::<usize>() != n {
        return Err(SolveError::DimensionMismatch {
            what: "dissection sizes",
            expected: n,
            got: sizes.iter().sum(),
        });
    }
    if !usable_blocked(sizes, block) {
        return Ok(None);
    }
    // Which part each row is in, by its new number.
    let new_of = inverse_permutation(&fwd, n)?;
    let part = |v: usize| match new_of[v] {
        k if k < sizes[0] => 0u8,
        k if k < sizes[0] + sizes[1] => 1,
        _ => 2,
    };
    let crosses = (0..n).any(|j| {
        pattern
            .row_idx_of_col_raw(j)
            .iter()
            .any(|&i| part(i).min(part(j)) == 0 && part(i).max(part(j)) == 1)
    });
    if crosses {
        return Ok(None);
    }
    Ok(split_at(pattern, fwd, sizes)?.map(|r| r.map(Analysis::Split)))
}

/// The analysis of a matrix whose every unknown is a dense block of `m` unknowns in place of
/// one unknown of `base`'s matrix (unknown i becomes m·i .. m·i + m), renumbered by `base`'s
/// order and split at its cut: the renumbered lower-triangle pattern ([`dof_pattern`] of
/// `base`'s with `m` unknowns at each row) and its split analysis, what [`renumber_dissected`]
/// gives for the expanded pattern and the expanded order without permuting the pattern again.
/// `None` if `base` is not split, if the expanded separator is not [`usable`], or if a half
/// does not come out supernodal (as [`renumber_dissected`] would decide).
///
/// # Errors
/// As [`SymbolicCholesky::new`].
pub(crate) fn expanded_split(
    base: &Renumbered<Analysis>,
    m: usize,
) -> Result<Option<(SymbolicSparseColMat<usize>, Analysis)>, SolveError> {
    let Analysis::Split(split) = &base.symbolic else {
        return Ok(None);
    };
    let sizes = split.sizes.map(|s| s * m);
    if m == 0 || !usable(sizes) {
        return Ok(None);
    }
    let (_, pattern) = dof_pattern(base.pattern.as_ref(), &vec![m; base.pattern.ncols()]);
    let analysis = SplitAnalysis::new(pattern.as_ref(), sizes)?;
    let supernodal = analysis.halves.iter().all(|h| h.symbolic.is_supernodal());
    Ok(supernodal.then(|| (pattern, Analysis::Split(Arc::new(analysis)))))
}

/// `pattern` renumbered by the split order `fwd` (numbering $P_0$, $P_1$, $S$ of `sizes`) and
/// analysed split, if both halves come out supernodal (the trailing blocks are read from
/// supernodes, which the analysis forces).
fn split_at(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    fwd: Vec<usize>,
    sizes: [usize; 3],
) -> Result<Option<Renumbered<Arc<SplitAnalysis>>>, SolveError> {
    let r = Renumbered::with_order(pattern, fwd, |p| {
        Ok(Arc::new(SplitAnalysis::new(p, sizes)?))
    })?;
    let supernodal = r.symbolic.halves.iter().all(|h| h.symbolic.is_supernodal());
    Ok(supernodal.then_some(r))
}

/// Halves whose estimated factorisation work differs by more than this ratio are rebalanced once
/// (on the 100k-vertex benchmark cylinder AMD gave the equal-sized halves 0.51 and 0.38 GFlop,
/// the rebalanced split 0.42 and 0.42, and the step about 9% less time).
const REBALANCE_RATIO: f64 = 1.05;

fn max(w: [f64; 2]) -> f64 {
    w[0].max(w[1])
}

/// The split of `pattern` with the separator level of `levels` chosen by `weights` (see
/// [`Levels::separator`]),
/// renumbered and analysed, if it has a usable separator.
fn split_with(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    levels: &Levels,
    weights: [f64; 2],
) -> Result<Option<Renumbered<Arc<SplitAnalysis>>>, SolveError> {
    match split_order(pattern, levels, weights)? {
        Some(plan) => split_at(pattern, plan.fwd, plan.sizes),
        None => Ok(None),
    }
}

/// Weights that move the separator towards balanced work when the halves' estimated work
/// `work` differs by more than [`REBALANCE_RATIO`]: with the work of half i modelled as
/// $c_i n_i^{3/2}$ (nested-dissection scaling on a surface mesh), balancing $w_i n_i$ with
/// $w_i = c_i^{2/3}$ balances the work.
fn rebalanced(analysis: &SplitAnalysis, work: [f64; 2]) -> Option<[f64; 2]> {
    let (lo, hi) = (work[0].min(work[1]), max(work));
    if lo.is_nan() || lo <= 0.0 || hi <= REBALANCE_RATIO * lo {
        return None;
    }
    let c = |i: usize| work[i] / (analysis.sizes[i] as f64).powf(1.5);
    Some([c(0).powf(2.0 / 3.0), c(1).powf(2.0 / 3.0)])
}

impl<T: FactorScalar> Factor<T> {
    /// Factors `a`, given on the analysed (renumbered) pattern with values already checked
    /// finite.
    ///
    /// # Errors
    /// [`SolveError::NotPositiveDefinite`] with the row of the failed pivot,
    /// [`SolveError::OutOfMemory`].
    pub(crate) fn new(
        analysis: &Analysis,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        Self::new_in(analysis, None, a)
    }

    /// [`Factor::new`] into buffers allocated ahead ([`Storage::new`] on the same analysis), or
    /// fresh ones.
    ///
    /// # Errors
    /// As [`Factor::new`].
    pub(crate) fn new_in(
        analysis: &Analysis,
        storage: Option<Storage<T>>,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        match (analysis, storage) {
            (Analysis::Whole(s), Some(Storage::Whole(st))) => {
                Cholesky::<T>::factor_in_storage(s, st, a).map(Factor::Whole)
            }
            (Analysis::Whole(s), _) => Cholesky::<T>::factor_in(s, a).map(Factor::Whole),
            (Analysis::Split(s), storage) => {
                let halves = match storage {
                    Some(Storage::Split(h)) => Some(*h),
                    _ => None,
                };
                SplitCholesky::factor(s, halves, a).map(|f| Factor::Split(Box::new(f)))
            }
        }
    }

    /// Numeric refactorisation of `a` (the analysed pattern, values checked finite).
    ///
    /// # Errors
    /// As [`Factor::new`].
    pub(crate) fn refactor_analysed(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), SolveError> {
        match self {
            Factor::Whole(c) => c.refactor_analysed(a),
            Factor::Split(c) => c.refactor(a),
        }
    }

    /// Solves $A X = B$ in place for every column of `rhs`.
    ///
    /// # Errors
    /// As [`Cholesky::solve_in_place`].
    pub(crate) fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        match self {
            Factor::Whole(c) => c.solve_in_place(rhs),
            Factor::Split(c) => solve_split(vec![(&**c as &dyn SplitSolve<T>, rhs)]),
        }
    }
}

/// The buffers of a first factorisation on an [`Analysis`], allocated and written ahead of it
/// (see [`FactorStorage`]): a whole factor's, or each half's with its copy of the values.
pub(crate) enum Storage<T: FactorScalar> {
    Whole(FactorStorage<T>),
    Split(Box<[HalfStorage<T>; 2]>),
}

/// A half's buffers in a [`Storage`].
pub(crate) struct HalfStorage<T: FactorScalar> {
    factor: FactorStorage<T>,
    values: Vec<f64>,
}

impl<T: FactorScalar> Storage<T> {
    /// Allocates and writes the buffers of a factorisation on `analysis`.
    ///
    /// # Errors
    /// [`SolveError::OutOfMemory`].
    pub(crate) fn new(analysis: &Analysis) -> Result<Self, SolveError> {
        Ok(match analysis {
            Analysis::Whole(s) => Storage::Whole(FactorStorage::new(s)?),
            Analysis::Split(a) => {
                let half = |h: &HalfAnalysis| -> Result<HalfStorage<T>, SolveError> {
                    Ok(HalfStorage {
                        factor: FactorStorage::new(&h.symbolic)?,
                        values: zeroed(h.src.len())?,
                    })
                };
                Storage::Split(Box::new([half(&a.halves[0])?, half(&a.halves[1])?]))
            }
        })
    }
}

/// A factorisation to compute for [`factor_many`]: the factor to refactor (or to create, if
/// `None`) from `matrix`, given on the renumbered pattern of `analysis` with values checked
/// finite.
pub(crate) struct FactorJob<'a, T: FactorScalar> {
    pub(crate) factor: &'a mut Option<Factor<T>>,
    pub(crate) analysis: &'a Analysis,
    pub(crate) matrix: SparseColMatRef<'a, usize, f64>,
    /// Buffers for the factor if it is created ([`Storage::new`] on `analysis`).
    pub(crate) storage: Option<Storage<T>>,
}

impl<T: FactorScalar> FactorJob<'_, T> {
    /// This factorisation alone.
    ///
    /// # Errors
    /// As [`Factor::new`].
    pub(crate) fn run(self) -> Result<(), SolveError> {
        match self.factor {
            Some(f) => f.refactor_analysed(self.matrix),
            None => Factor::new_in(self.analysis, self.storage, self.matrix)
                .map(|f| *self.factor = Some(f)),
        }
    }
}

/// Several factorisations at once on two threads, as [`Factor::new`] /
/// [`Factor::refactor_analysed`] each (same errors, one result per job, in order).
///
/// When all are split, thread i factors half i of each, so the threads get equal work
/// however different the matrices' sizes: `rayon::join` of two factorisations hands one
/// thread both halves of one matrix and a half of the other. On the 200k-vertex catenoid's full
/// Newton step (the normal block's halves took 105 ms each, the tangential block's 400 and
/// 445 ms) that was 655 ms on one thread against 400 on the other.
pub(crate) fn factor_many<T: FactorScalar>(
    jobs: Vec<FactorJob<'_, T>>,
) -> Vec<Result<(), SolveError>> {
    if !jobs
        .iter()
        .all(|j| matches!(j.analysis, Analysis::Split(_)))
    {
        return jobs.into_par_iter().map(FactorJob::run).collect();
    }
    let mut parts = Vec::with_capacity(jobs.len());
    for job in jobs {
        let Analysis::Split(sa) = job.analysis else {
            unreachable!("checked above")
        };
        let f = SplitCholesky::unfactored_in(job.factor, sa, job.storage);
        parts.push((f, &**sa, job.matrix));
    }
    let checks: Vec<_> = parts.iter_mut().map(|(f, _, m)| f.check(*m)).collect();
    if checks.iter().any(Result::is_err) {
        return checks;
    }
    let halves = {
        let (mut lane0, mut lane1) = (Vec::new(), Vec::new());
        for (f, an, m) in &mut parts {
            let [h0, h1] = &mut f.halves;
            lane0.push((h0, *an, *m));
            lane1.push((h1, *an, *m));
        }
        let run = |lane: Vec<(
            &mut HalfFactor<T>,
            &SplitAnalysis,
            SparseColMatRef<'_, usize, f64>,
        )>,
                   i: usize| {
            lane.into_iter()
                .map(|(h, an, m)| h.factor(&an.halves[i], m.val(), an.sizes[0] + an.sizes[1]))
                .collect::<Vec<_>>()
        };
        let (r0, r1) = rayon::join(|| run(lane0, 0), || run(lane1, 1));
        r0.into_iter().zip(r1).collect::<Vec<_>>()
    };
    parts
        .into_iter()
        .zip(halves)
        .map(|((f, _, m), (r0, r1))| f.finish(r0.and(r1), m))
        .collect()
}

/// An elimination order with a separator: `fwd` numbers $P_0$, then $P_1$, then $S$ (each half in
/// its own AMD order); `sizes` = (|P₀|, |P₁|, |S|).
#[derive(Debug)]
struct SplitPlan {
    fwd: Vec<usize>,
    sizes: [usize; 3],
}

/// Breadth-first levels from `root` over the vertices not yet `done`: fills `level` (relative to
/// the root) and returns the vertices in visiting order with the number of levels.
fn bfs(
    root: usize,
    ptr: &[usize],
    adj: &[usize],
    done: &[bool],
    level: &mut [usize],
    stamp: &mut [u32],
    mark: u32,
) -> (Vec<usize>, usize) {
    let mut order = vec![root];
    let mut queue = VecDeque::from([root]);
    stamp[root] = mark;
    level[root] = 0;
    let mut depth = 1;
    while let Some(v) = queue.pop_front() {
        for &u in &adj[ptr[v]..ptr[v + 1]] {
            if stamp[u] != mark && !done[u] {
                stamp[u] = mark;
                level[u] = level[v] + 1;
                depth = depth.max(level[u] + 1);
                order.push(u);
                queue.push_back(u);
            }
        }
    }
    (order, depth)
}

/// The level structures of all components of a graph laid end to end (breadth-first levels from
/// a pseudo-peripheral vertex of each), computed once and asked for separators by
/// [`Levels::separator`].
struct Levels {
    /// Global level of each vertex.
    global: Vec<usize>,
    /// Vertices per global level.
    sizes: Vec<usize>,
    /// Whether a vertex has a neighbour in the next level.
    front: Vec<bool>,
    /// Front vertices per global level.
    fronts: Vec<usize>,
}

impl Levels {
    fn new(ptr: &[usize], adj: &[usize]) -> Self {
        let n = ptr.len() - 1;
        let mut done = vec![false; n];
        let mut level = vec![0usize; n];
        let mut stamp = vec![0u32; n];
        let mut mark = 0;
        // Global level of each vertex and the size of each global level.
        let mut global = vec![0usize; n];
        let mut sizes: Vec<usize> = Vec::new();
        for start in 0..n {
            if done[start] {
                continue;
            }
            let mut root = start;
            mark += 1;
            let (mut order, mut depth) = bfs(root, ptr, adj, &done, &mut level, &mut stamp, mark);
            for _ in 0..PERIPHERAL_ROUNDS {
                let candidate = order
                    .iter()
                    .copied()
                    .filter(|&v| level[v] + 1 == depth)
                    .min_by_key(|&v| ptr[v + 1] - ptr[v])
                    .unwrap_or(root);
                mark += 1;
                let (o, d) = bfs(candidate, ptr, adj, &done, &mut level, &mut stamp, mark);
                if d <= depth {
                    // Restore the levels of the better root.
                    mark += 1;
                    (order, depth) = bfs(root, ptr, adj, &done, &mut level, &mut stamp, mark);
                    break;
                }
                (root, order, depth) = (candidate, o, d);
            }
            let base = sizes.len();
            sizes.resize(base + depth, 0);
            for &v in &order {
                global[v] = base + level[v];
                sizes[global[v]] += 1;
                done[v] = true;
            }
        }
        // The separator within level l: its vertices with a neighbour in level l + 1. The rest of
        // the level touches only levels l − 1 and l and joins the first half.
        let front: Vec<bool> = (0..n)
            .map(|v| {
                adj[ptr[v]..ptr[v + 1]]
                    .iter()
                    .any(|&u| global[u] == global[v] + 1)
            })
            .collect();
        let mut fronts = vec![0usize; sizes.len()];
        for v in (0..n).filter(|&v| front[v]) {
            fronts[global[v]] += 1;
        }
        Levels {
            global,
            sizes,
            front,
            fronts,
        }
    }

    /// The vertices of one level adjacent to the next, the level chosen to balance the halves'
    /// sizes weighted by `weights` (it minimises max(w₀|P₀|, w₁|P₁|) + |S|). Returns the side
    /// of every vertex (0, 1, or 2 for the separator), or `None` if the best separator is too
    /// large or leaves the halves too unequal.
    fn separator(&self, weights: [f64; 2]) -> Option<Vec<u8>> {
        let Levels {
            global,
            sizes,
            front,
            fronts,
        } = self;
        let n = global.len();
        let mut below = 0;
        let mut best: Option<(f64, usize)> = None;
        for (l, (&size, &sep)) in sizes.iter().zip(fronts).enumerate() {
            let before = below + size - sep;
            let after = n - before - sep;
            if before > 0 && after > 0 {
                let cost = (weights[0] * before as f64).max(weights[1] * after as f64) + sep as f64;
                if best.is_none_or(|(c, _)| cost < c) {
                    best = Some((cost, l));
                }
            }
            below += size;
        }
        let (_, level) = best?;
        let sep = fronts[level];
        let before = sizes[..level].iter().sum::<usize>() + sizes[level] - sep;
        if !usable([before, n - before - sep, sep]) {
            return None;
        }
        Some(
            (0..n)
                .map(|v| match global[v].cmp(&level) {
                    std::cmp::Ordering::Less => 0,
                    std::cmp::Ordering::Greater => 1,
                    std::cmp::Ordering::Equal if front[v] => 2,
                    std::cmp::Ordering::Equal => 0,
                })
                .collect(),
        )
    }
}

/// The lower-triangle pattern of the principal submatrix of `pattern` on the rows with
/// `local[i] != usize::MAX`, numbered by `local`, with `m` rows.
fn sub_pattern(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    local: &[usize],
    m: usize,
) -> SymbolicSparseColMat<usize> {
    let mut col_ptr = vec![0usize; m + 1];
    let keep = |i: usize, j: usize| local[i] != usize::MAX && local[j] != usize::MAX;
    for j in 0..pattern.ncols() {
        for &i in pattern.row_idx_of_col_raw(j) {
            if keep(i, j) {
                col_ptr[local[i].min(local[j]) + 1] += 1;
            }
        }
    }
    for c in 0..m {
        col_ptr[c + 1] += col_ptr[c];
    }
    let mut next = col_ptr.clone();
    let mut row_idx = vec![0usize; col_ptr[m]];
    for j in 0..pattern.ncols() {
        for &i in pattern.row_idx_of_col_raw(j) {
            if keep(i, j) {
                let c = local[i].min(local[j]);
                row_idx[next[c]] = local[i].max(local[j]);
                next[c] += 1;
            }
        }
    }
    for c in 0..m {
        row_idx[col_ptr[c]..col_ptr[c + 1]].sort_unstable();
    }
    SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row_idx)
}

/// The split elimination order of the lower-triangle `pattern`, if it has a usable separator.
fn split_order(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    levels: &Levels,
    weights: [f64; 2],
) -> Result<Option<SplitPlan>, SolveError> {
    let n = pattern.ncols();
    let Some(side) = levels.separator(weights) else {
        return Ok(None);
    };
    let mut fwd = Vec::with_capacity(n);
    let mut sizes = [0usize; 3];
    // Each half is ordered by AMD on the half with the separator, which then goes last: AMD sees
    // the separator's couplings, which on the 100k-vertex benchmark cylinder gave 15% fewer flops
    // than ordering the half alone.
    // The two halves' orderings are independent: one per thread.
    let order = |part: u8| -> Result<Vec<usize>, SolveError> {
        let members: Vec<usize> = (0..n)
            .filter(|&v| side[v] == part || side[v] == 2)
            .collect();
        let mut local = vec![usize::MAX; n];
        for (k, &v) in members.iter().enumerate() {
            local[v] = k;
        }
        let sub = sub_pattern(pattern, &local, members.len());
        Ok(amd_order(sub.as_ref())?
            .into_iter()
            .map(|k| members[k])
            .filter(|&v| side[v] == part)
            .collect())
    };
    let (first, second) = rayon::join(|| order(0), || order(1));
    for (part, half) in [first?, second?].into_iter().enumerate() {
        sizes[part] = half.len();
        fwd.extend(half);
    }
    let separator: Vec<usize> = (0..n).filter(|&v| side[v] == 2).collect();
    sizes[2] = separator.len();
    fwd.extend(separator);
    Ok(Some(SplitPlan { fwd, sizes }))
}

/// One half's share of the analysis: the pattern of $K_i$ and where its entries come from.
#[derive(Debug)]
pub(super) struct HalfAnalysis {
    pub(super) symbolic: SymbolicCholesky,
    pub(super) pattern: SymbolicSparseColMat<usize>,
    /// Position in the whole matrix's values of each stored entry of $K_i$.
    pub(super) src: Vec<usize>,
    /// First row of $P_i$ in the whole numbering.
    pub(super) offset: usize,
    /// |P_i|.
    pub(super) len: usize,
}

/// The analysis of a matrix numbered $(P_0, P_1, S)$ with a separator $S$.
#[derive(Debug)]
pub(crate) struct SplitAnalysis {
    pub(super) sizes: [usize; 3],
    pub(super) halves: [HalfAnalysis; 2],
    /// The entries of $A_{SS}$: (position in the whole matrix's values, row, column) in $S$.
    pub(super) separator: Vec<(usize, usize, usize)>,
}

impl SplitAnalysis {
    /// The estimated work of factoring each half ([`SymbolicCholesky::flops`]).
    fn work(&self) -> [f64; 2] {
        [
            self.halves[0].symbolic.flops(),
            self.halves[1].symbolic.flops(),
        ]
    }

    /// Analyses the lower-triangle `pattern` numbered $(P_0, P_1, S)$ with `sizes` =
    /// (|P₀|, |P₁|, |S|) and no entry between $P_0$ and $P_1$.
    fn new(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        sizes: [usize; 3],
    ) -> Result<Self, SolveError> {
        let [n0, n1, ns] = sizes;
        let s0 = n0 + n1;
        let options = CholeskyOptions {
            ordering: SymmetricOrdering::Identity,
            supernodal: SupernodalThreshold::FORCE_SUPERNODAL,
            par: Par::Seq,
        };
        // The halves' patterns and symbolic factorisations are independent: one per thread.
        let half = |offset: usize, len: usize| -> Result<HalfAnalysis, SolveError> {
            let m = len + ns;
            // Row of K_i of each row of the whole matrix in P_i ∪ S.
            let local = |i: usize| {
                if (offset..offset + len).contains(&i) {
                    Some(i - offset)
                } else if i >= s0 {
                    Some(len + i - s0)
                } else {
                    None
                }
            };
            let mut col_ptr = vec![0usize; m + 1];
            let (mut row_idx, mut src) = (Vec::new(), Vec::new());
            for j in 0..pattern.ncols() {
                let Some(c) = local(j) else { continue };
                for (pos, &i) in pattern.col_range(j).zip(pattern.row_idx_of_col_raw(j)) {
                    match local(i) {
                        Some(r) => {
                            row_idx.push(r);
                            src.push(pos);
                        }
                        // An entry between the halves would make the split wrong.
                        None => debug_assert!(i < s0 && j < s0, "entry ({i}, {j}) crosses"),
                    }
                }
                col_ptr[c + 1] = row_idx.len();
            }
            let pattern = SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row_idx);
            Ok(HalfAnalysis {
                symbolic: SymbolicCholesky::new(pattern.as_ref(), &options)?,
                pattern,
                src,
                offset,
                len,
            })
        };
        let (h0, h1) = rayon::join(|| half(0, n0), || half(n0, n1));
        let mut separator = Vec::new();
        for j in s0..pattern.ncols() {
            for (pos, &i) in pattern.col_range(j).zip(pattern.row_idx_of_col_raw(j)) {
                separator.push((pos, i - s0, j - s0));
            }
        }
        Ok(SplitAnalysis {
            sizes,
            halves: [h0?, h1?],
            separator,
        })
    }
}

/// One half's numeric factor: $K_i$'s values, its sparse factor, and the trailing block $M_i$,
/// in precision `T`.
#[derive(Debug)]
struct HalfFactor<T: FactorScalar> {
    values: Vec<f64>,
    chol: Option<Cholesky<T>>,
    /// The buffers of the first factorisation, if allocated ahead ([`Storage`]).
    storage: Option<FactorStorage<T>>,
    /// $M_i$, |S|×|S| lower triangular.
    trail: Mat<T>,
    /// $M_i M_i^\top$ (lower triangle).
    update: Mat<T>,
}

/// Copies the columns from `first` on of a supernodal factor (the supernodes ending at `ends`,
/// supernode s read by `supernode(s)`) into the dense lower triangle of `trail`: the trailing
/// block $M_i$ of a half, whose rows and columns are the separator's.
pub(super) fn read_trailing<'a, T: Copy + 'a>(
    ends: &[usize],
    supernode: impl Fn(usize) -> faer::sparse::linalg::cholesky::supernodal::SupernodeRef<'a, usize, T>,
    first: usize,
    mut trail: MatMut<'_, T>,
) {
    for (s, &end) in ends.iter().enumerate() {
        if end <= first {
            continue;
        }
        let node = supernode(s);
        let (start, val, below) = (node.start(), node.val(), node.pattern());
        let width = val.ncols();
        for j in 0..width {
            let c = start + j;
            if c < first {
                continue;
            }
            for i in j..width {
                trail[(start + i - first, c - first)] = val[(i, j)];
            }
            for (t, &r) in below.iter().enumerate() {
                trail[(r - first, c - first)] = val[(width + t, j)];
            }
        }
    }
}

/// A numeric factorisation on a [`SplitAnalysis`], stored in precision `T` (see
/// [`FactorScalar`]).
#[derive(Debug)]
pub(crate) struct SplitCholesky<T: FactorScalar = f64> {
    analysis: Arc<SplitAnalysis>,
    halves: [HalfFactor<T>; 2],
    /// $L_S$, the dense Cholesky factor of the separator's Schur complement (lower triangle).
    schur: Mat<T>,
    failed: Option<SolveError>,
}

/// The sparse factor of a half that has been factored (a free function, so that it can be read
/// while the half's other fields are written).
fn factored<T: FactorScalar>(
    chol: &Option<Cholesky<T>>,
) -> faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef<'_, usize, T> {
    chol.as_ref()
        .and_then(Cholesky::supernodal)
        .expect("a factored half, supernodal by analysis")
}

impl<T: FactorScalar> HalfFactor<T> {
    fn new(ns: usize, storage: Option<HalfStorage<T>>) -> Self {
        let (values, storage) = match storage {
            Some(HalfStorage { factor, values }) => (values, Some(factor)),
            None => (Vec::new(), None),
        };
        HalfFactor {
            values,
            chol: None,
            storage,
            trail: Mat::zeros(ns, ns),
            update: Mat::zeros(ns, ns),
        }
    }

    /// Factors $K_i$ from the whole matrix's values `a` and forms $M_i M_i^\top$; a failed pivot
    /// is reported as the row of the whole matrix.
    fn factor(&mut self, h: &HalfAnalysis, a: &[f64], s0: usize) -> Result<(), SolveError> {
        self.values.clear();
        self.values.extend(h.src.iter().map(|&p| a[p]));
        let k = SparseColMatRef::new(h.pattern.as_ref(), &self.values);
        let r = match &mut self.chol {
            Some(c) => c.refactor_analysed(k),
            None => {
                let storage = match self.storage.take() {
                    Some(storage) => storage,
                    None => FactorStorage::new(&h.symbolic)?,
                };
                Cholesky::<T>::factor_in_storage(&h.symbolic, storage, k)
                    .map(|c| self.chol = Some(c))
            }
        };
        r.map_err(|e| match e {
            SolveError::NotPositiveDefinite { column } if column < h.len => {
                SolveError::NotPositiveDefinite {
                    column: h.offset + column,
                }
            }
            SolveError::NotPositiveDefinite { column } => SolveError::NotPositiveDefinite {
                column: s0 + column - h.len,
            },
            e => e,
        })?;
        let llt = factored(&self.chol);
        let sym = llt.symbolic();
        read_trailing(
            sym.supernode_end(),
            |s| llt.supernode(s),
            h.len,
            self.trail.as_mut(),
        );
        matmul(
            self.update.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Replace,
            self.trail.as_ref(),
            BlockStructure::TriangularLower,
            self.trail.transpose(),
            BlockStructure::TriangularUpper,
            T::from_f64(1.0),
            Par::Seq,
        );
        Ok(())
    }

    /// Forward substitution of $K_i$ on $(b_i, 0)$ through the half's own columns: returns
    /// $y_i = L_i^{-1} b_i$ and $-L_{Si} y_i$ (module docs).
    fn forward(&self, h: &HalfAnalysis, b: MatRef<'_, f64>) -> (Mat<f64>, Mat<T>) {
        let (ns, k) = (self.trail.nrows(), b.ncols());
        let mut rows = Mat::<f64>::zeros(h.len, k);
        let mut coupled = Mat::<T>::zeros(ns, k);
        let llt = factored(&self.chol);
        let mut run = |first: usize, width: usize| {
            let mut out = (rows.as_mut(), coupled.as_mut());
            match width {
                3 => forward_block::<T, 3>(llt, h, b, first, &mut out),
                2 => forward_block::<T, 2>(llt, h, b, first, &mut out),
                _ => forward_block::<T, 1>(llt, h, b, first, &mut out),
            }
        };
        for_blocks(k, &mut run);
        (rows, coupled)
    }

    /// Back substitution of $K_i$'s own columns from their `rows` $y_i$ and $x_S$:
    /// $x_i = L_i^{-\top}(y_i - L_{Si}^\top x_S)$, written into `out`'s rows of $P_i$.
    fn backward(
        &self,
        h: &HalfAnalysis,
        rows: Mat<f64>,
        xs: MatRef<'_, T>,
        mut out: MatMut<'_, f64>,
    ) {
        let llt = factored(&self.chol);
        let rows = rows.as_ref();
        let mut run = |first: usize, width: usize| match width {
            3 => backward_block::<T, 3>(llt, h, (rows, xs), first, out.as_mut()),
            2 => backward_block::<T, 2>(llt, h, (rows, xs), first, out.as_mut()),
            _ => backward_block::<T, 1>(llt, h, (rows, xs), first, out.as_mut()),
        };
        for_blocks(rows.ncols(), &mut run);
    }
}

/// Calls `run(first, width)` on consecutive blocks of the `k` right-hand sides: all at once up
/// to three (the Dirichlet solves' coordinates), else one at a time; never for none.
fn for_blocks(k: usize, run: &mut impl FnMut(usize, usize)) {
    match k {
        0 => {}
        1..=3 => run(0, k),
        _ => (0..k).for_each(|j| run(j, 1)),
    }
}

/// [`HalfFactor::forward`] on the K right-hand sides from column `first` of `b`, into the same
/// columns of `out` = (own rows, separator shares).
fn forward_block<T: FactorScalar, const K: usize>(
    llt: SupernodalLltRef<'_, usize, T>,
    h: &HalfAnalysis,
    b: MatRef<'_, f64>,
    first: usize,
    out: &mut (MatMut<'_, f64>, MatMut<'_, T>),
) {
    let mut x = vec![[0.0; K]; h.len + out.1.nrows()];
    for (i, xi) in x[..h.len].iter_mut().enumerate() {
        *xi = std::array::from_fn(|c| b[(h.offset + i, first + c)]);
    }
    forward_columns(llt, h.len, &mut x);
    let (own, separator) = x.split_at(h.len);
    for (c, j) in (first..first + K).enumerate() {
        for (i, xi) in own.iter().enumerate() {
            out.0[(i, j)] = xi[c];
        }
        for (i, xi) in separator.iter().enumerate() {
            out.1[(i, j)] = T::from_f64(xi[c]);
        }
    }
}

/// [`HalfFactor::backward`] on the K right-hand sides from column `first` of (own rows,
/// separator solution), into the same columns of `out`.
fn backward_block<T: FactorScalar, const K: usize>(
    llt: SupernodalLltRef<'_, usize, T>,
    h: &HalfAnalysis,
    (rows, xs): (MatRef<'_, f64>, MatRef<'_, T>),
    first: usize,
    mut out: MatMut<'_, f64>,
) {
    let mut x: Vec<[f64; K]> = (0..h.len)
        .map(|i| std::array::from_fn(|c| rows[(i, first + c)]))
        .chain((0..xs.nrows()).map(|i| std::array::from_fn(|c| xs[(i, first + c)].to_f64())))
        .collect();
    backward_columns(llt, h.len, &mut x);
    for (i, xi) in x[..h.len].iter().enumerate() {
        for (c, &v) in xi.iter().enumerate() {
            out[(i, first + c)] = v;
        }
    }
}

/// `x ← L⁻¹ x` through the columns of the supernodal factor `llt` before `len`, in double
/// precision, on K right-hand sides at once (row i of all of them in `x[i]`): each such column
/// j of L sets $x_j ← x_j / L_{jj}$ and subtracts $L_{rj} x_j$ from every row r below it, so
/// that the rows from `len` on are left holding their own values minus their coupling to the
/// columns solved. The supernodes are walked directly, each entry of L read once for all
/// right-hand sides: a half of the 10k catenoid's normal block has about 790 supernodes, 47% of
/// them of one to four columns and nearly all the others of five to sixteen, where faer's dense
/// kernels per supernode (a triangular solve and a product into a scratch block) cost more than
/// the arithmetic (`benches/results/2026-12-25-split-substitutions.md`).
fn forward_columns<T: FactorScalar, const K: usize>(
    llt: SupernodalLltRef<'_, usize, T>,
    len: usize,
    x: &mut [[f64; K]],
) {
    let mut below_sum = Vec::new();
    for s in 0..llt.symbolic().n_supernodes() {
        let node = llt.supernode(s);
        let start = node.start();
        if start >= len {
            break;
        }
        let (val, below) = (node.val(), node.pattern());
        let width = val.ncols();
        // The rows below the supernode gather their updates contiguously (`axpy` subtracts),
        // then scatter.
        below_sum.clear();
        below_sum.resize(below.len(), [0.0; K]);
        for j in 0..width.min(len - start) {
            let c = column(val, j);
            let d = c[j].to_f64();
            let xj = x[start + j].map(|v| v / d);
            x[start + j] = xj;
            axpy(&mut x[start + j + 1..start + width], xj, &c[j + 1..width]);
            axpy(&mut below_sum, xj, &c[width..]);
        }
        for (&r, t) in below.iter().zip(&below_sum) {
            for (xr, t) in x[r].iter_mut().zip(t) {
                *xr += t;
            }
        }
    }
}

/// `x ← L⁻ᵀ x` on the columns of `llt` before `len`, the rows from `len` on given, on K
/// right-hand sides at once (the transpose of [`forward_columns`]).
fn backward_columns<T: FactorScalar, const K: usize>(
    llt: SupernodalLltRef<'_, usize, T>,
    len: usize,
    x: &mut [[f64; K]],
) {
    let mut below_x = Vec::new();
    for s in (0..llt.symbolic().n_supernodes()).rev() {
        let node = llt.supernode(s);
        let start = node.start();
        if start >= len {
            continue;
        }
        let (val, below) = (node.val(), node.pattern());
        let width = val.ncols();
        below_x.clear();
        below_x.extend(below.iter().map(|&r| x[r]));
        for j in (0..width.min(len - start)).rev() {
            let c = column(val, j);
            let d = c[j].to_f64();
            let inside = dot(&c[j + 1..width], &x[start + j + 1..start + width]);
            let outside = dot(&c[width..], &below_x);
            let xj = &mut x[start + j];
            for ((v, a), b) in xj.iter_mut().zip(inside).zip(outside) {
                *v = (*v - a - b) / d;
            }
        }
    }
}

/// `y ← y − l a` row by row, in double precision.
fn axpy<T: FactorScalar, const K: usize>(y: &mut [[f64; K]], a: [f64; K], l: &[T]) {
    for (y, l) in y.iter_mut().zip(l) {
        let l = l.to_f64();
        for (y, a) in y.iter_mut().zip(a) {
            *y -= l * a;
        }
    }
}

/// $\sum_i l_i x_i$ in double precision, in four interleaved partial sums (which the compiler
/// can keep in vector registers; a single running sum it must add one term at a time).
fn dot<T: FactorScalar, const K: usize>(l: &[T], x: &[[f64; K]]) -> [f64; K] {
    let mut sums = [[0.0; K]; 4];
    let (lc, xc) = (l.chunks_exact(4), x.chunks_exact(4));
    let (lr, xr) = (lc.remainder(), xc.remainder());
    for (l, x) in lc.zip(xc) {
        for p in 0..4 {
            let lp = l[p].to_f64();
            for (s, x) in sums[p].iter_mut().zip(x[p]) {
                *s += lp * x;
            }
        }
    }
    let mut out: [f64; K] =
        std::array::from_fn(|c| (sums[0][c] + sums[1][c]) + (sums[2][c] + sums[3][c]));
    for (l, x) in lr.iter().zip(xr) {
        let l = l.to_f64();
        for (o, x) in out.iter_mut().zip(x) {
            *o += l * x;
        }
    }
    out
}

/// Column j of a supernode's values (stored column-major).
fn column<T>(val: MatRef<'_, T>, j: usize) -> &[T] {
    val.col(j)
        .try_as_col_major()
        .expect("a supernode's values are column-major")
        .as_slice()
}

impl<T: FactorScalar> SplitCholesky<T> {
    fn unfactored(analysis: &Arc<SplitAnalysis>, storage: Option<[HalfStorage<T>; 2]>) -> Self {
        let ns = analysis.sizes[2];
        let [s0, s1] = match storage {
            Some([a, b]) => [Some(a), Some(b)],
            None => [None, None],
        };
        SplitCholesky {
            analysis: analysis.clone(),
            halves: [HalfFactor::new(ns, s0), HalfFactor::new(ns, s1)],
            schur: Mat::zeros(ns, ns),
            failed: None,
        }
    }

    /// The split factor in `slot`, made there (unfactored) on `analysis` if the slot holds none.
    fn unfactored_in<'a>(
        slot: &'a mut Option<Factor<T>>,
        analysis: &Arc<SplitAnalysis>,
        storage: Option<Storage<T>>,
    ) -> &'a mut Self {
        if !matches!(slot, Some(Factor::Split(_))) {
            let halves = match storage {
                Some(Storage::Split(h)) => Some(*h),
                _ => None,
            };
            *slot = Some(Factor::Split(Box::new(Self::unfactored(analysis, halves))));
        }
        match slot {
            Some(Factor::Split(f)) => f,
            _ => unreachable!("set above"),
        }
    }

    fn factor(
        analysis: &Arc<SplitAnalysis>,
        storage: Option<[HalfStorage<T>; 2]>,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, SolveError> {
        let mut f = Self::unfactored(analysis, storage);
        f.refactor(a)?;
        Ok(f)
    }

    fn refactor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        self.check(a)?;
        let an = &*self.analysis;
        let s0 = an.sizes[0] + an.sizes[1];
        let v = a.val();
        let [f0, f1] = &mut self.halves;
        let (r0, r1) = rayon::join(
            || f0.factor(&an.halves[0], v, s0),
            || f1.factor(&an.halves[1], v, s0),
        );
        self.finish(r0.and(r1), a)
    }

    /// Whether `a` has this factorisation's size; a factor that is not is left failed.
    fn check(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), SolveError> {
        let r = check_square(a, self.analysis.sizes.iter().sum());
        if let Err(e) = &r {
            self.failed = Some(e.clone());
        }
        r
    }

    /// After the halves' factorisations (`halves`: the first failure): the separator's Schur
    /// complement and its factor; records the outcome for the solves.
    fn finish(
        &mut self,
        halves: Result<(), SolveError>,
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), SolveError> {
        let r = halves.and_then(|()| self.factor_separator(a.val()));
        self.failed = r.as_ref().err().cloned();
        r
    }

    fn factor_separator(&mut self, v: &[f64]) -> Result<(), SolveError> {
        let an = &*self.analysis;
        let [n0, n1, ns] = an.sizes;
        let s0 = n0 + n1;
        // Schur complement of the separator: M₀M₀ᵀ + M₁M₁ᵀ − A_SS (lower triangle).
        let (u0, u1) = (&self.halves[0].update, &self.halves[1].update);
        for j in 0..ns {
            for i in j..ns {
                self.schur[(i, j)] = u0[(i, j)] + u1[(i, j)];
            }
        }
        for &(pos, i, j) in &an.separator {
            self.schur[(i, j)] -= T::from_f64(v[pos]);
        }
        let req = faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<T>(
            ns,
            Par::Seq,
            Spec::default(),
        );
        let mut mem = MemBuffer::try_new(req).map_err(|_| SolveError::OutOfMemory)?;
        match cholesky_in_place(
            self.schur.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Spec::default(),
        ) {
            Ok(_) => Ok(()),
            Err(LltError::NonPositivePivot { index }) => {
                Err(SolveError::NotPositiveDefinite { column: s0 + index })
            }
        }
    }
}

impl<T: FactorScalar> SplitSolve<T> for SplitCholesky<T> {
    fn sizes(&self) -> [usize; 3] {
        self.analysis.sizes
    }

    fn ready(&self) -> Result<(), SolveError> {
        self.failed.clone().map_or(Ok(()), Err)
    }

    fn forward(&self, i: usize, b: MatRef<'_, f64>) -> (Mat<f64>, Mat<T>) {
        self.halves[i].forward(&self.analysis.halves[i], b)
    }

    fn separator(&self, mut xs: MatMut<'_, T>) -> Result<(), SolveError> {
        let l = self.schur.as_ref();
        solve_lower_triangular_in_place(l, xs.as_mut(), Par::Seq);
        solve_upper_triangular_in_place(l.transpose(), xs, Par::Seq);
        Ok(())
    }

    fn backward(&self, i: usize, rows: Mat<f64>, xs: MatRef<'_, T>, out: MatMut<'_, f64>) {
        self.halves[i].backward(&self.analysis.halves[i], rows, xs, out);
    }
}

/// Solves several factorisations' systems at once on two threads, each in place on its
/// right-hand side as [`Factor::solve_in_place`]: when all are split, thread i runs half i of
/// each (see [`factor_many`]).
///
/// # Errors
/// The first of the solves' errors.
pub(crate) fn solve_many<T: FactorScalar>(
    systems: Vec<(&Factor<T>, MatMut<'_, f64>)>,
) -> Result<(), SolveError> {
    if systems.iter().all(|(f, _)| matches!(f, Factor::Split(_))) {
        return solve_split(
            systems
                .into_iter()
                .map(|(f, rhs)| match f {
                    Factor::Split(s) => (&**s as &dyn SplitSolve<T>, rhs),
                    Factor::Whole(_) => unreachable!("checked above"),
                })
                .collect(),
        );
    }
    systems
        .into_par_iter()
        .map(|(f, rhs)| f.solve_in_place(rhs))
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

pub(super) fn check_square(a: SparseColMatRef<'_, usize, f64>, n: usize) -> Result<(), SolveError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(SolveError::DimensionMismatch {
            what: "matrix",
            expected: n,
            got: a.nrows(),
        });
    }
    Ok(())
}

/// The stages of the solve of a split factorisation of unknowns $(P_0, P_1, S)$ (module docs),
/// for [`solve_split`].
pub(super) trait SplitSolve<T: FactorScalar>: Sync {
    /// (|P₀|, |P₁|, |S|).
    fn sizes(&self) -> [usize; 3];
    /// `Err` if the last factorisation failed.
    fn ready(&self) -> Result<(), SolveError>;
    /// Half i's forward substitution on its rows of `b`: returns its rows, for its back
    /// substitution, and its share $-L_{Si} y_i$ of the separator's right-hand side.
    fn forward(&self, i: usize, b: MatRef<'_, f64>) -> (Mat<f64>, Mat<T>);
    /// The Schur complement's system, in place on $b_S$ plus both halves' shares.
    fn separator(&self, xs: MatMut<'_, T>) -> Result<(), SolveError>;
    /// Half i's back substitution from its `rows` and $x_S$: writes $x_i$ into `out`, its
    /// rows of the right-hand side.
    fn backward(&self, i: usize, rows: Mat<f64>, xs: MatRef<'_, T>, out: MatMut<'_, f64>);
}

/// One half's back substitution in [`solve_split`]: the system, the half's rows from its forward
/// substitution, and its rows of the right-hand side.
type BackSubstitution<'a, T> = (&'a dyn SplitSolve<T>, Mat<f64>, MatMut<'a, f64>);

/// Solves each split system in place on its right-hand side. The halves run on two threads:
/// thread i runs half i of every system, so that systems of different sizes share the threads
/// equally.
pub(super) fn solve_split<T: FactorScalar>(
    systems: Vec<(&dyn SplitSolve<T>, MatMut<'_, f64>)>,
) -> Result<(), SolveError> {
    for (s, rhs) in &systems {
        s.ready()?;
        check_rhs(rhs.as_ref(), s.sizes().iter().sum())?;
    }
    let lane = |i: usize| -> Vec<(Mat<f64>, Mat<T>)> {
        systems
            .iter()
            .map(|(s, rhs)| s.forward(i, rhs.as_ref()))
            .collect()
    };
    let (y0, y1) = rayon::join(|| lane(0), || lane(1));
    let mut xs = Vec::with_capacity(systems.len());
    for ((s, rhs), ((_, my0), (_, my1))) in systems.iter().zip(y0.iter().zip(&y1)) {
        let [n0, n1, ns] = s.sizes();
        let b = rhs.as_ref();
        let mut x = Mat::<T>::from_fn(ns, b.ncols(), |i, j| {
            T::from_f64(b[(n0 + n1 + i, j)]) + my0[(i, j)] + my1[(i, j)]
        });
        s.separator(x.as_mut())?;
        xs.push(x);
    }
    // Each right-hand side's rows of P₀ go to thread 0, those of P₁ to thread 1.
    let (mut lanes, mut seps) = ([Vec::new(), Vec::new()], Vec::new());
    for (((s, rhs), (r0, _)), (r1, _)) in systems.into_iter().zip(y0).zip(y1) {
        let [n0, n1, _] = s.sizes();
        let (top, rest) = rhs.split_at_row_mut(n0);
        let (mid, sep) = rest.split_at_row_mut(n1);
        lanes[0].push((s, r0, top));
        lanes[1].push((s, r1, mid));
        seps.push(sep);
    }
    let [l0, l1] = lanes;
    let back = |i: usize, lane: Vec<BackSubstitution<'_, T>>| {
        for ((s, rows, out), x) in lane.into_iter().zip(&xs) {
            s.backward(i, rows, x.as_ref(), out);
        }
    };
    rayon::join(|| back(0, l0), || back(1, l1));
    for (mut sep, x) in seps.into_iter().zip(&xs) {
        for j in 0..x.ncols() {
            for i in 0..x.nrows() {
                sep[(i, j)] = x[(i, j)].to_f64();
            }
        }
    }
    Ok(())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The adjacency of an undirected graph on `n` vertices from its edges.
    fn graph(n: usize, edges: &[(usize, usize)]) -> (Vec<usize>, Vec<usize>) {
        symmetric_adjacency(lower_pattern(n, edges).as_ref())
    }

    /// The lower-triangle pattern of the graph's adjacency with the diagonal.
    pub(in crate::linalg) fn lower_pattern(
        n: usize,
        edges: &[(usize, usize)],
    ) -> SymbolicSparseColMat<usize> {
        let mut col_ptr = vec![0usize; n + 1];
        let mut lower: Vec<(usize, usize)> =
            edges.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
        lower.extend((0..n).map(|v| (v, v)));
        lower.sort_unstable();
        for &(c, _) in &lower {
            col_ptr[c + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let row_idx = lower.iter().map(|&(_, r)| r).collect();
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx)
    }

    /// The values of the graph Laplacian of the lower-triangle `pattern` (with its diagonal) plus
    /// 0.1 I, symmetric positive definite, in the pattern's order.
    fn shifted_laplacian(pattern: &SymbolicSparseColMat<usize>) -> Vec<f64> {
        let (ptr, _) = symmetric_adjacency(pattern.as_ref());
        (0..pattern.ncols())
            .flat_map(|j| {
                let degree = (ptr[j + 1] - ptr[j]) as f64;
                pattern
                    .row_idx_of_col_raw(j)
                    .iter()
                    .map(move |&i| if i == j { degree + 0.1 } else { -1.0 })
            })
            .collect()
    }

    /// An nx × ny grid graph with one diagonal per square (a triangulated grid).
    pub(in crate::linalg) fn grid(nx: usize, ny: usize) -> (usize, Vec<(usize, usize)>) {
        let id = |i: usize, j: usize| j * nx + i;
        let mut e = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                if i + 1 < nx {
                    e.push((id(i, j), id(i + 1, j)));
                }
                if j + 1 < ny {
                    e.push((id(i, j), id(i, j + 1)));
                }
                if i + 1 < nx && j + 1 < ny {
                    e.push((id(i, j), id(i + 1, j + 1)));
                }
            }
        }
        (nx * ny, e)
    }

    /// The lower-triangle pattern of an nx × ny [`grid`] and its geometric nested dissection,
    /// the grid's vertices at their integer coordinates.
    fn dissected_grid(
        nx: usize,
        ny: usize,
    ) -> (
        SymbolicSparseColMat<usize>,
        crate::linalg::nested_dissection::Dissection,
    ) {
        let (n, edges) = grid(nx, ny);
        let pattern = lower_pattern(n, &edges);
        let points: Vec<glam::DVec3> = (0..n)
            .map(|v| glam::DVec3::new((v % nx) as f64, (v / nx) as f64, 0.0))
            .collect();
        let d = crate::linalg::nested_dissection::dissection(pattern.as_ref(), &points).unwrap();
        (pattern, d)
    }

    /// No edge joins the two halves.
    fn assert_separates(side: &[u8], edges: &[(usize, usize)]) {
        for &(a, b) in edges {
            assert!(
                side[a] == 2 || side[b] == 2 || side[a] == side[b],
                "edge ({a}, {b}) joins the halves"
            );
        }
    }

    #[test]
    fn a_dissection_is_split_at_its_first_cut_and_solves() {
        // The graph Laplacian of a 40 × 30 grid plus 0.1 I, the grid's vertices at their integer
        // coordinates, ordered by the geometric nested dissection.
        let (nx, ny) = (40, 30);
        let (pattern, d) = dissected_grid(nx, ny);
        let n = nx * ny;
        // The first cut halves the longer side: a separator of one grid column.
        assert_eq!(d.top[2], ny, "{:?}", d.top);
        assert_eq!(d.top.iter().sum::<usize>(), n);
        let r = renumber_dissected(pattern.as_ref(), d.order.clone(), d.top)
            .unwrap()
            .expect("a usable cut");
        assert_eq!(r.symbolic.separator(), Some(ny));
        let values = shifted_laplacian(&pattern);
        let k = r.entries_to_new(&values);
        let a = SparseColMatRef::new(r.pattern.as_ref(), &k);
        let dense = a.to_dense();
        let full = Mat::<f64>::from_fn(
            n,
            n,
            |i, j| if i >= j { dense[(i, j)] } else { dense[(j, i)] },
        );
        let b = Mat::<f64>::from_fn(n, 1, |i, _| ((i * 7) % 11) as f64 - 5.0);
        let mut x = b.clone();
        Factor::<f64>::new(&r.symbolic, a)
            .unwrap()
            .solve_in_place(x.as_mut())
            .unwrap();
        let ax = &full * &x;
        let residual = (0..n)
            .map(|i| (ax[(i, 0)] - b[(i, 0)]).abs())
            .fold(0.0, f64::max);
        assert!(residual < 1e-11, "residual {residual:e}");

        // Sizes that move a separator vertex into a half leave an entry between the halves:
        // refused, not factored wrongly.
        let [n0, n1, ns] = d.top;
        let moved = renumber_dissected(pattern.as_ref(), d.order.clone(), [n0, n1 + 1, ns - 1]);
        assert!(moved.unwrap().is_none());
        // Unbalanced halves are refused too.
        let unbalanced =
            renumber_dissected(pattern.as_ref(), d.order.clone(), [n0 + n1 - 10, 10, ns]);
        assert!(unbalanced.unwrap().is_none());
        // So is a separator above 2√n.
        assert!(usable([480, 480, 64]) && !usable([480, 480, 65]));
        // A repeated row is not a permutation; sizes must add up.
        let mut repeated = d.order.clone();
        repeated[1] = repeated[0];
        assert!(matches!(
            renumber_dissected(pattern.as_ref(), repeated, d.top),
            Err(SolveError::InvalidOrdering { .. })
        ));
        assert!(matches!(
            renumber_dissected(pattern.as_ref(), d.order, [n0, n1, ns + 1]),
            Err(SolveError::DimensionMismatch { .. })
        ));
    }

    #[test]
    fn a_single_precision_split_factor_solves_through_the_supernode_that_holds_the_separator() {
        // The 40 × 30 grid's shifted Laplacian at the dissection's first cut, factored in single
        // precision: each half's last supernode runs on into the separator's columns.
        let (nx, ny) = (40, 30);
        let (pattern, d) = dissected_grid(nx, ny);
        let n = nx * ny;
        let r = renumber_dissected(pattern.as_ref(), d.order, d.top)
            .unwrap()
            .expect("a usable cut");
        let k = r.entries_to_new(&shifted_laplacian(&pattern));
        let a = SparseColMatRef::new(r.pattern.as_ref(), &k);
        let single = Factor::<f32>::new(&r.symbolic, a).unwrap();
        let Factor::Split(split) = &single else {
            panic!("a split factor");
        };
        for (half, h) in split.halves.iter().zip(&split.analysis.halves) {
            let llt = factored(&half.chol);
            let across = (0..llt.symbolic().n_supernodes()).any(|s| {
                let node = llt.supernode(s);
                node.start() < h.len && node.start() + node.val().ncols() > h.len
            });
            assert!(
                across,
                "no supernode runs across the separator's first column"
            );
        }
        // Two right-hand sides at once, as the Dirichlet solves' three coordinates.
        let b = Mat::<f64>::from_fn(n, 2, |i, j| ((i * (7 + j)) % 11) as f64 - 5.0);
        let mut x = b.clone();
        single.solve_in_place(x.as_mut()).unwrap();
        for j in 0..2 {
            // The residual against the matrix itself (not another split solve, which would
            // share the substitutions).
            let mut ax = vec![0.0; n];
            let xj: Vec<f64> = (0..n).map(|i| x[(i, j)]).collect();
            crate::linalg::sym_lower_mul_add_slice(a, &xj, &mut ax, 1.0);
            let residual = (0..n)
                .map(|i| (ax[i] - b[(i, j)]).abs())
                .fold(0.0, f64::max);
            let scale = (0..n).map(|i| b[(i, j)].abs()).fold(0.0, f64::max);
            // Single-precision factor entries (relative rounding 6e-8) on a matrix of condition
            // at most 121 (eigenvalues 0.1 to 12.1): the residual stays near 1e-6 of the
            // right-hand side; a lost or flipped coupling between a half and the separator
            // gives order one.
            assert!(residual < 1e-5 * scale, "column {j}: residual {residual:e}");
        }
        // No right-hand side, and four (solved one at a time), as well.
        single
            .solve_in_place(Mat::<f64>::zeros(n, 0).as_mut())
            .unwrap();
        let mut four = Mat::<f64>::from_fn(n, 4, |i, j| b[(i, j % 2)]);
        single.solve_in_place(four.as_mut()).unwrap();
        for i in 0..n {
            for j in 0..4 {
                assert_eq!(four[(i, j)], x[(i, j % 2)], "row {i}, column {j}");
            }
        }
    }

    #[test]
    fn the_separator_of_a_grid_is_one_balanced_level_across_it() {
        let (n, edges) = grid(40, 25);
        let (ptr, adj) = graph(n, &edges);
        let side = Levels::new(&ptr, &adj)
            .separator([1.0, 1.0])
            .expect("a separator");
        assert_separates(&side, &edges);
        let count = |s: u8| side.iter().filter(|&&x| x == s).count();
        let (a, b, s) = (count(0), count(1), count(2));
        assert_eq!(a + b + s, n);
        // A level across a 40 × 25 grid has 25 to 40 + 25 vertices; the halves are within a
        // level's size of each other.
        assert!((25..=65).contains(&s), "separator {s}");
        assert!(a.abs_diff(b) <= s, "halves {a} and {b}");
    }

    #[test]
    fn a_split_factor_solves_in_double_and_in_single_precision() {
        // The graph Laplacian of a 60 × 20 grid plus 0.1 I: symmetric positive definite.
        let (n, edges) = grid(60, 20);
        let pattern = lower_pattern(n, &edges);
        let values = shifted_laplacian(&pattern);
        let r = Analysis::renumber(pattern.as_ref(), &CholeskyOptions::default(), Some(0)).unwrap();
        assert!(r.symbolic.separator().is_some());
        let k = r.entries_to_new(&values);
        let a = SparseColMatRef::new(r.pattern.as_ref(), &k);
        let b = Mat::<f64>::from_fn(n, 2, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let dense = a.to_dense();
        let full = Mat::<f64>::from_fn(
            n,
            n,
            |i, j| if i >= j { dense[(i, j)] } else { dense[(j, i)] },
        );
        let residual = |x: &Mat<f64>| {
            let ax = &full * x;
            (0..n)
                .flat_map(|i| (0..2).map(move |j| (i, j)))
                .map(|(i, j)| (ax[(i, j)] - b[(i, j)]).abs())
                .fold(0.0f64, f64::max)
        };
        let mut x = b.clone();
        Factor::<f64>::new(&r.symbolic, a)
            .unwrap()
            .solve_in_place(x.as_mut())
            .unwrap();
        assert!(residual(&x) < 1e-11, "f64 residual {:e}", residual(&x));
        let mut y = b.clone();
        Factor::<f32>::new(&r.symbolic, a)
            .unwrap()
            .solve_in_place(y.as_mut())
            .unwrap();
        // Single precision: a backward error of about 6e-8 · |A| |x| (|A| ≤ 12, |x| ≤ 50),
        // far above double precision.
        let ry = residual(&y);
        assert!(ry < 1e-3 && ry > 1e-9, "f32 residual {ry:e}");
    }

    #[test]
    fn weights_move_the_separator_towards_the_heavier_half() {
        let (n, edges) = grid(60, 20);
        let (ptr, adj) = graph(n, &edges);
        let side = Levels::new(&ptr, &adj)
            .separator([2.0, 1.0])
            .expect("a separator");
        assert_separates(&side, &edges);
        let count = |s: u8| side.iter().filter(|&&x| x == s).count() as f64;
        // 2|P₀| ≈ |P₁|, to within a level of 20 to 40 vertices.
        assert!(
            (2.0 * count(0) - count(1)).abs() <= 3.0 * 40.0,
            "{} {}",
            count(0),
            count(1)
        );
    }

    #[test]
    fn components_are_laid_end_to_end() {
        // Two disjoint paths of 20 vertices: the halves are the two paths, with nothing between.
        let mut edges: Vec<(usize, usize)> = (0..19).map(|i| (i, i + 1)).collect();
        edges.extend((20..39).map(|i| (i, i + 1)));
        let (ptr, adj) = graph(40, &edges);
        let side = Levels::new(&ptr, &adj)
            .separator([1.0, 1.0])
            .expect("a separator");
        assert_separates(&side, &edges);
        assert!(side[..20].iter().all(|&s| s == 0));
        assert!(side[20..].iter().all(|&s| s == 1));
    }

    #[test]
    fn a_graph_without_a_small_balanced_separator_is_not_split() {
        // A star: every level structure has the centre or all leaves as a level.
        let edges: Vec<(usize, usize)> = (1..40).map(|i| (0, i)).collect();
        let (ptr, adj) = graph(40, &edges);
        assert!(Levels::new(&ptr, &adj).separator([1.0, 1.0]).is_none());
        // A complete graph: every level structure has two levels, one of them the root.
        let edges: Vec<(usize, usize)> = (0..20)
            .flat_map(|i| (i + 1..20).map(move |j| (i, j)))
            .collect();
        let (ptr, adj) = graph(20, &edges);
        assert!(Levels::new(&ptr, &adj).separator([1.0, 1.0]).is_none());
        // A 10 × 10 × 10 cube grid: its levels are the planes i + j + k = d, the middle ones
        // of 75 vertices, more than 2√1000 ≈ 63.
        let id = |i: usize, j: usize, k: usize| (k * 10 + j) * 10 + i;
        let mut edges = Vec::new();
        for k in 0..10 {
            for j in 0..10 {
                for i in 0..10 {
                    for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        if i + di < 10 && j + dj < 10 && k + dk < 10 {
                            edges.push((id(i, j, k), id(i + di, j + dj, k + dk)));
                        }
                    }
                }
            }
        }
        let (ptr, adj) = graph(1000, &edges);
        assert!(Levels::new(&ptr, &adj).separator([1.0, 1.0]).is_none());
        // The same cube cut to 10 × 10 × 2 is a thick sheet with levels of at most 19.
        let sheet: Vec<(usize, usize)> = edges
            .iter()
            .copied()
            .filter(|&(a, b)| a.max(b) < 200)
            .collect();
        let (ptr, adj) = graph(200, &sheet);
        assert_separates(
            &Levels::new(&ptr, &adj)
                .separator([1.0, 1.0])
                .expect("a separator"),
            &sheet,
        );
    }
}
