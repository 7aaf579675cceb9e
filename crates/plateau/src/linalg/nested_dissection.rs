//! A geometric nested-dissection fill-reducing ordering for matrices whose graph is a mesh:
//! recursive coordinate bisection of the vertex positions, with the vertices adjacent across each
//! cut as separator, numbered after both halves (George's nested dissection, with the geometric
//! partitioner in place of a graph partitioner such as METIS).
//!
//! Pass the result as [`SymmetricOrdering::Custom`](super::SymmetricOrdering::Custom). On planar
//! or surface meshes it gives O(n log n) fill, less than minimum degree at large n.

#[cfg(test)]
use faer::sparse::SymbolicSparseColMat;
use faer::sparse::SymbolicSparseColMatRef;
use glam::DVec3;

use super::{symmetric_adjacency, SolveError};

/// Subsets at most this large are numbered as they are.
const LEAF: usize = 8;

/// Subsets at least this large dissect their two parts on two threads (`rayon::join`), each
/// with a stamp array of its own; the order is the same as on one thread. On the benchmark
/// catenoid the dissection took 2.6 ms of the 10k-vertex Newton system's set-up and 67 ms of
/// the 200k one's, all on one thread.
const PARALLEL_MIN: usize = 4096;

/// The graph the dissection cuts: adjacency lists and vertex positions.
struct Graph<'a> {
    adj_ptr: &'a [usize],
    adj: &'a [usize],
    points: &'a [DVec3],
}

/// One thread's state of the recursion: the stamps that mark the vertices of the current left
/// part (a fresh stamp per cut, so that no array is cleared) and the order numbered so far.
struct Nd<'a> {
    graph: &'a Graph<'a>,
    /// Sizes of the first cut: (left half, right half without the separator, separator).
    top: Option<[usize; 3]>,
    stamp: Vec<u32>,
    next_stamp: u32,
    order: Vec<usize>,
    /// Subsets at least this large are dissected in parallel ([`PARALLEL_MIN`]).
    parallel_min: usize,
}

impl<'a> Nd<'a> {
    fn new(graph: &'a Graph<'a>, capacity: usize, parallel_min: usize) -> Self {
        Nd {
            graph,
            top: None,
            stamp: vec![0; graph.points.len()],
            next_stamp: 0,
            order: Vec::with_capacity(capacity),
            parallel_min,
        }
    }

    fn dissect(&mut self, verts: &mut [usize]) {
        if verts.len() <= LEAF {
            self.order.extend_from_slice(verts);
            return;
        }
        let Graph {
            adj_ptr,
            adj,
            points,
        } = *self.graph;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &v in verts.iter() {
            lo = lo.min(points[v]);
            hi = hi.max(points[v]);
        }
        let ext = hi - lo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = verts.len() / 2;
        let parallel = verts.len() >= self.parallel_min;
        verts.select_nth_unstable_by(mid, |&a, &b| points[a][axis].total_cmp(&points[b][axis]));
        let (left, right) = verts.split_at_mut(mid);
        self.next_stamp += 1;
        let s = self.next_stamp;
        for &v in left.iter() {
            self.stamp[v] = s;
        }
        // Separator: right-hand vertices with a neighbour on the left; move them to the end.
        let mut end = right.len();
        let mut i = 0;
        while i < end {
            let v = right[i];
            let touches = adj[adj_ptr[v]..adj_ptr[v + 1]]
                .iter()
                .any(|&u| self.stamp[u] == s);
            if touches {
                end -= 1;
                right.swap(i, end);
            } else {
                i += 1;
            }
        }
        let (rest, sep) = right.split_at_mut(end);
        self.top.get_or_insert([left.len(), rest.len(), sep.len()]);
        if parallel {
            // The right part on a state of its own: its stamps start at 1 in a zeroed array, and
            // a stamp is only ever compared with the current cut's, which no vertex outside the
            // part it marks carries in either array.
            let mut other = Nd::new(self.graph, rest.len(), self.parallel_min);
            rayon::join(|| self.dissect(left), || other.dissect(rest));
            self.order.append(&mut other.order);
        } else {
            self.dissect(left);
            self.dissect(rest);
        }
        self.order.extend_from_slice(sep);
    }
}

/// Nested-dissection ordering of the graph of `pattern` (n×n, read symmetrically) with vertex
/// coordinates `points` (length n). Returns `fwd` with `fwd[i]` = old index of new row `i`.
///
/// # Errors
/// [`SolveError::DimensionMismatch`] if the pattern is not square or `points.len() != n`;
/// [`SolveError::NonFinite`] for a non-finite coordinate.
pub fn nested_dissection(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    points: &[DVec3],
) -> Result<Vec<usize>, SolveError> {
    Ok(dissection(pattern, points)?.order)
}

/// A nested-dissection ordering with the sizes of its first cut.
#[derive(Clone, Debug)]
pub struct Dissection {
    /// `order[i]` = old index of new row `i`.
    pub order: Vec<usize>,
    /// (|P₀|, |P₁|, |S|) of the first cut: `order` numbers P₀, then P₁, then the separator S, and
    /// no vertex of P₀ is adjacent to one of P₁. `[n, 0, 0]` when the graph was too small to
    /// cut.
    pub top: [usize; 3],
}

impl Dissection {
    /// The dissection carried over to unknowns, vertex v holding `k[v]` consecutive unknowns
    /// from `offset[v]`: the order of the unknowns that follows `order`, each vertex's kept
    /// together ([`dof_order`](super::dof_order)), and (|P₀|, |P₁|, |S|) of the first cut
    /// counted in unknowns.
    pub(crate) fn unknowns(&self, offset: &[usize], k: &[usize]) -> (Vec<usize>, [usize; 3]) {
        let [a, b, _] = self.top;
        let count = |vs: &[usize]| vs.iter().map(|&v| k[v]).sum::<usize>();
        let sizes = [
            count(&self.order[..a]),
            count(&self.order[a..a + b]),
            count(&self.order[a + b..]),
        ];
        (super::dof_order(&self.order, offset, k), sizes)
    }
}

/// [`nested_dissection`] with the sizes of the first cut, which make it one level of a split
/// factorisation (`linalg::split`).
///
/// # Errors
/// As [`nested_dissection`].
pub fn dissection(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    points: &[DVec3],
) -> Result<Dissection, SolveError> {
    let n = pattern.nrows();
    for (what, got) in [
        ("matrix columns", pattern.ncols()),
        ("points", points.len()),
    ] {
        if got != n {
            return Err(SolveError::DimensionMismatch {
                what,
                expected: n,
                got,
            });
        }
    }
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(SolveError::NonFinite {
            what: "points",
            row: i,
            col: 0,
        });
    }
    Ok(dissect(pattern, points, PARALLEL_MIN))
}

/// [`dissection`] on checked input, subsets of at least `parallel_min` vertices dissected in
/// parallel.
fn dissect(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    points: &[DVec3],
    parallel_min: usize,
) -> Dissection {
    let n = points.len();
    let (adj_ptr, adj) = symmetric_adjacency(pattern);
    let graph = Graph {
        adj_ptr: &adj_ptr,
        adj: &adj,
        points,
    };
    let mut nd = Nd::new(&graph, n, parallel_min);
    let mut verts: Vec<usize> = (0..n).collect();
    nd.dissect(&mut verts);
    debug_assert_eq!(nd.order.len(), n);
    Dissection {
        top: nd.top.unwrap_or([n, 0, 0]),
        order: nd.order,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::split::tests::{grid, lower_pattern};

    /// The triangulated m×m grid of the split tests ([`grid`]), its vertices at their integer
    /// coordinates lifted off the plane a little.
    fn lifted_grid(m: usize) -> (SymbolicSparseColMat<usize>, Vec<DVec3>) {
        let (n, edges) = grid(m, m);
        let points = (0..n)
            .map(|v| DVec3::new((v % m) as f64, (v / m) as f64, 0.1 * ((v % 7) as f64)))
            .collect();
        (lower_pattern(n, &edges), points)
    }

    #[test]
    fn the_parallel_dissection_is_the_sequential_one_and_a_valid_nested_dissection() {
        let (pattern, points) = lifted_grid(90);
        let n = points.len();
        let one = dissect(pattern.as_ref(), &points, usize::MAX);
        for parallel_min in [LEAF + 1, 100, PARALLEL_MIN] {
            let many = dissect(pattern.as_ref(), &points, parallel_min);
            assert_eq!(many.order, one.order, "parallel_min {parallel_min}");
            assert_eq!(many.top, one.top);
        }
        // A permutation, and the first cut separates: no edge joins P₀ and P₁.
        let mut seen = vec![false; n];
        one.order.iter().for_each(|&v| seen[v] = true);
        assert!(seen.iter().all(|&s| s));
        assert_eq!(one.order.len(), n);
        let [a, b, c] = one.top;
        assert_eq!(a + b + c, n);
        assert!(c > 0 && c < n / 10, "separator {c} of {n}");
        let mut part = vec![0u8; n];
        for (k, &v) in one.order.iter().enumerate() {
            part[v] = if k < a {
                0
            } else if k < a + b {
                1
            } else {
                2
            };
        }
        let (ptr, adj) = symmetric_adjacency(pattern.as_ref());
        for v in 0..n {
            for &u in &adj[ptr[v]..ptr[v + 1]] {
                assert!(part[u].min(part[v]) != 0 || part[u].max(part[v]) != 1);
            }
        }
    }
}
