//! A geometric nested-dissection fill-reducing ordering for matrices whose graph is a mesh:
//! recursive coordinate bisection of the vertex positions, with the vertices adjacent across each
//! cut as separator, numbered after both halves (George's nested dissection, with the geometric
//! partitioner in place of a graph partitioner such as METIS).
//!
//! Pass the result as [`SymmetricOrdering::Custom`](super::SymmetricOrdering::Custom). On planar
//! or surface meshes it gives O(n log n) fill, less than minimum degree at large n.

use faer::sparse::SymbolicSparseColMatRef;
use glam::DVec3;

use super::{symmetric_adjacency, SolveError};

/// Subsets at most this large are numbered as they are.
const LEAF: usize = 8;

struct Nd<'a> {
    /// Sizes of the first cut: (left half, right half without the separator, separator).
    top: Option<[usize; 3]>,
    adj_ptr: Vec<usize>,
    adj: Vec<usize>,
    points: &'a [DVec3],
    stamp: Vec<u32>,
    next_stamp: u32,
    order: Vec<usize>,
}

impl Nd<'_> {
    fn dissect(&mut self, verts: &mut [usize]) {
        if verts.len() <= LEAF {
            self.order.extend_from_slice(verts);
            return;
        }
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &v in verts.iter() {
            lo = lo.min(self.points[v]);
            hi = hi.max(self.points[v]);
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
        let pts = self.points;
        verts.select_nth_unstable_by(mid, |&a, &b| pts[a][axis].total_cmp(&pts[b][axis]));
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
            let touches = self.adj[self.adj_ptr[v]..self.adj_ptr[v + 1]]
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
        let sep = sep.to_vec();
        self.top.get_or_insert([left.len(), rest.len(), sep.len()]);
        self.dissect(left);
        self.dissect(rest);
        self.order.extend_from_slice(&sep);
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
    let (adj_ptr, adj) = symmetric_adjacency(pattern);
    let mut nd = Nd {
        top: None,
        adj_ptr,
        adj,
        points,
        stamp: vec![0; n],
        next_stamp: 0,
        order: Vec::with_capacity(n),
    };
    let mut verts: Vec<usize> = (0..n).collect();
    nd.dissect(&mut verts);
    debug_assert_eq!(nd.order.len(), n);
    Ok(Dissection {
        top: nd.top.unwrap_or([n, 0, 0]),
        order: nd.order,
    })
}
