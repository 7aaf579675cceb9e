//! Sparsity patterns of the P1 and Crouzeix–Raviart operators, computed once per mesh, and the
//! per-element kernels that re-fill their values for new positions or edge lengths.
//!
//! The P1 pattern (Polthier §2.2, Theorem 20) is the vertex adjacency plus the diagonal; the CR
//! pattern (Polthier §2.3, Theorem 32) joins two edge midpoints that lie in a common triangle. Both
//! are built as compressed columns directly (counting, prefix sums, per-column sort), and every
//! halfedge keeps the two value slots its triangle writes to, so a refill is a single pass over the
//! faces followed by a pass over the columns that sets each diagonal to minus its column sum.
//! Refills allocate nothing.

use super::{Csc, FemError};
use crate::geometry::{intrinsic, DVec3, EdgeLengths, Positions, DEGENERATE_TOLERANCE};
use crate::mesh::{FaceId, Id, SurfaceMesh};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};

/// `2·area > tol·ℓ_max²` with finite values; false for NaN, as in [`crate::geometry::degenerate_faces`].
#[inline(always)]
fn nondegenerate(two_area: f64, lmax: f64) -> bool {
    two_area > DEGENERATE_TOLERANCE * lmax && lmax.is_finite()
}

/// Geometry of one triangle needed by the cotangent kernels.
///
/// `e[k]` is the vector of halfedge `k` (corner `k` to corner `k+1`), `two_area` is twice the area.
pub(crate) struct TriangleGeom {
    pub e: [DVec3; 3],
    pub two_area: f64,
}

impl TriangleGeom {
    /// The corners' geometry, or `DegenerateFace` when `2·area ≤ tol·ℓ_max²` or a coordinate is not
    /// finite (the criterion of [`crate::geometry::degenerate_faces`]).
    #[inline(always)]
    pub fn new(p: [DVec3; 3], f: usize) -> Result<Self, FemError> {
        let e = [p[1] - p[0], p[2] - p[1], p[0] - p[2]];
        let two_area = e[0].cross(-e[2]).length();
        let lmax = e[0]
            .length_squared()
            .max(e[1].length_squared())
            .max(e[2].length_squared());
        if !nondegenerate(two_area, lmax) {
            return Err(FemError::DegenerateFace {
                face: FaceId::new(f),
                area: 0.5 * two_area,
            });
        }
        Ok(Self { e, two_area })
    }

    /// `cot` of the angle at corner `c`: between halfedge `c` and the reversed halfedge `c+2`.
    #[inline(always)]
    pub fn corner_cot(&self, c: usize) -> f64 {
        -self.e[c].dot(self.e[(c + 2) % 3]) / self.two_area
    }
}

/// Intrinsic triangle: squared halfedge lengths `l2[k]` (halfedge `k`, corner `k` to `k+1`) and
/// twice the area, from Kahan's form of Heron's formula.
pub(crate) struct IntrinsicTriangle {
    pub l2: [f64; 3],
    pub two_area: f64,
}

impl IntrinsicTriangle {
    /// The triangle with halfedge lengths `l`, or `DegenerateFace` if it violates the triangle
    /// inequality, has (relatively) zero area or non-finite lengths.
    #[inline(always)]
    pub fn new(l: [f64; 3], f: usize) -> Result<Self, FemError> {
        let two_area = 2.0 * intrinsic::triangle_area(l[0], l[1], l[2]);
        let l2 = [l[0] * l[0], l[1] * l[1], l[2] * l[2]];
        let lmax = l2[0].max(l2[1]).max(l2[2]);
        let positive = l[0] > 0.0 && l[1] > 0.0 && l[2] > 0.0;
        if !positive || !nondegenerate(two_area, lmax) {
            return Err(FemError::DegenerateFace {
                face: FaceId::new(f),
                area: 0.5 * two_area,
            });
        }
        Ok(Self { l2, two_area })
    }

    /// `cot` of the angle at corner `c`, opposite halfedge `c+1`: (a² + b² − c²)/(4·area).
    #[inline(always)]
    pub fn corner_cot(&self, c: usize) -> f64 {
        (self.l2[c] + self.l2[(c + 2) % 3] - self.l2[(c + 1) % 3]) / (2.0 * self.two_area)
    }
}

/// A triangle that knows the cotangents of its corner angles.
pub(crate) trait CornerCot {
    /// `cot` of the angle at corner `c`.
    fn corner_cot(&self, c: usize) -> f64;
}

impl CornerCot for TriangleGeom {
    #[inline(always)]
    fn corner_cot(&self, c: usize) -> f64 {
        TriangleGeom::corner_cot(self, c)
    }
}

impl CornerCot for IntrinsicTriangle {
    #[inline(always)]
    fn corner_cot(&self, c: usize) -> f64 {
        IntrinsicTriangle::corner_cot(self, c)
    }
}

/// Where a cotangent refill writes: the value slots of each face's three off-diagonal pairs, and
/// the pattern's column pointers and diagonal slots.
struct CotTarget<'a> {
    slots: &'a [[u32; 2]],
    col_ptr: &'a [usize],
    diag: &'a [u32],
    values: &'a mut [f64],
}

/// The kernel shared by the P1 and CR stiffness refills, extrinsic and intrinsic: face `f`'s pair
/// `k` (both slots) gets −`scale`·cot of the angle at corner `k + corner_offset`; then every
/// diagonal is minus its column's off-diagonal sum, so L·1 = 0 exactly (eq. (2.8)).
#[inline(always)]
fn fill_cotangent_values<G: CornerCot>(
    t: CotTarget<'_>,
    scale: f64,
    corner_offset: usize,
    mut geom: impl FnMut(usize) -> Result<G, FemError>,
) -> Result<(), FemError> {
    t.values.fill(0.0);
    for (f, slots) in t.slots.chunks_exact(3).enumerate() {
        let g = geom(f)?;
        for (k, &[a, b]) in slots.iter().enumerate() {
            let w = scale * g.corner_cot((k + corner_offset) % 3);
            t.values[a as usize] -= w;
            t.values[b as usize] -= w;
        }
    }
    set_diagonal_from_columns(t.col_ptr, t.diag, t.values, -1.0);
    Ok(())
}

/// Builds sorted compressed columns from per-column row lists given as counts and a fill closure.
fn compress(
    n: usize,
    counts: &[usize],
    fill: impl FnOnce(&mut [usize], &mut [usize]),
) -> (Vec<usize>, Vec<usize>) {
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0usize);
    let mut acc = 0;
    for &c in counts {
        acc += c;
        col_ptr.push(acc);
    }
    let mut row_idx = vec![0usize; acc];
    let mut cursor: Vec<usize> = col_ptr[..n].to_vec();
    fill(&mut row_idx, &mut cursor);
    for j in 0..n {
        row_idx[col_ptr[j]..col_ptr[j + 1]].sort_unstable();
    }
    (col_ptr, row_idx)
}

/// Slot of row `i` in column `j`.
#[inline]
fn slot(col_ptr: &[usize], row_idx: &[usize], i: usize, j: usize) -> u32 {
    let col = &row_idx[col_ptr[j]..col_ptr[j + 1]];
    let k = col.binary_search(&i).unwrap_or_else(|_| {
        unreachable!("row {i} is in the pattern of column {j} by construction")
    });
    (col_ptr[j] + k) as u32
}

/// Sets each diagonal slot to `sign ·` the sum of the other entries of its column.
#[inline]
fn set_diagonal_from_columns(col_ptr: &[usize], diag: &[u32], values: &mut [f64], sign: f64) {
    for (j, &d) in diag.iter().enumerate() {
        let d = d as usize;
        values[d] = 0.0;
        let s: f64 = values[col_ptr[j]..col_ptr[j + 1]].iter().sum();
        values[d] = sign * s;
    }
}

/// The sparsity pattern of P1 operators on S_h: entry (i, j) for every edge ij and every diagonal.
///
/// Shape |V|×|V|, symmetric pattern with sorted row indices; an unreferenced vertex has only its
/// diagonal. Every halfedge knows its two off-diagonal value slots, so
/// [`P1Pattern::stiffness_values`] and [`P1Pattern::mass_values`] re-fill a value buffer of
/// [`P1Pattern::nnz`] entries without allocating, and [`P1Pattern::matrix`] views the buffer as a
/// matrix sharing this pattern.
#[derive(Clone, Debug)]
pub struct P1Pattern {
    symbolic: SymbolicSparseColMat<usize>,
    diag: Vec<u32>,
    halfedge_slots: Vec<[u32; 2]>,
    n_faces: usize,
}

impl P1Pattern {
    /// Computes the pattern of `mesh`: one pass over the halfedges in face order, then a sort of
    /// each column's (row, halfedge) keys, from which the value slots are read off.
    ///
    /// # Panics
    /// If the mesh has more than 2³¹ halfedges or the pattern more than `u32::MAX` entries.
    pub fn new(mesh: &SurfaceMesh) -> Self {
        const DIAG: u64 = 0xFFFF_FFFF;
        let n = mesh.n_vertices();
        let nh = mesh.n_halfedges();
        assert!(nh < (1 << 31), "mesh too large for 32-bit slots");
        let tris = mesh.triangles();
        // Halfedge h: i → j emits (row i, col j) as its slot 0; a boundary halfedge also emits
        // (row j, col i) as its slot 1. An interior edge's (row j, col i) is its twin's slot 0.
        let mut counts = vec![1usize; n];
        for (f, t) in tris.iter().enumerate() {
            for k in 0..3 {
                let (i, j) = (t[k].idx(), t[(k + 1) % 3].idx());
                counts[j] += 1;
                if mesh.is_boundary_halfedge(crate::mesh::HalfedgeId((3 * f + k) as u32)) {
                    counts[i] += 1;
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0usize);
        let mut acc = 0;
        for &c in &counts {
            acc += c;
            col_ptr.push(acc);
        }
        assert!(acc < u32::MAX as usize, "pattern too large");
        let mut keys = vec![0u64; acc];
        let mut cur: Vec<usize> = col_ptr[..n].to_vec();
        for v in 0..n {
            keys[cur[v]] = ((v as u64) << 32) | DIAG;
            cur[v] += 1;
        }
        for (f, t) in tris.iter().enumerate() {
            for k in 0..3 {
                let h = 3 * f + k;
                let (i, j) = (t[k].idx(), t[(k + 1) % 3].idx());
                keys[cur[j]] = ((i as u64) << 32) | ((h as u64) << 1);
                cur[j] += 1;
                if mesh.is_boundary_halfedge(crate::mesh::HalfedgeId(h as u32)) {
                    keys[cur[i]] = ((j as u64) << 32) | ((h as u64) << 1) | 1;
                    cur[i] += 1;
                }
            }
        }
        drop(cur);
        let mut row_idx = vec![0usize; acc];
        let mut diag = vec![0u32; n];
        let mut halfedge_slots = vec![[0u32; 2]; nh];
        for j in 0..n {
            let col = &mut keys[col_ptr[j]..col_ptr[j + 1]];
            col.sort_unstable();
            for (k, &key) in col.iter().enumerate() {
                let slot = col_ptr[j] + k;
                row_idx[slot] = (key >> 32) as usize;
                let low = key & DIAG;
                if low == DIAG {
                    diag[j] = slot as u32;
                } else {
                    let h = (low >> 1) as usize;
                    if low & 1 == 1 {
                        halfedge_slots[h][1] = slot as u32;
                    } else {
                        halfedge_slots[h][0] = slot as u32;
                        if let Some(t) = mesh.twin(crate::mesh::HalfedgeId(h as u32)) {
                            halfedge_slots[t.idx()][1] = slot as u32;
                        }
                    }
                }
            }
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Self {
            symbolic,
            diag,
            halfedge_slots,
            n_faces: mesh.n_faces(),
        }
    }

    /// Number of stored entries, the length of a value buffer.
    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// Number of rows and columns, |V|.
    pub fn dim(&self) -> usize {
        self.symbolic.ncols()
    }

    /// The symbolic structure (column pointers and sorted row indices).
    pub fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        self.symbolic.as_ref()
    }

    /// The value slot of each diagonal entry, indexed by vertex.
    pub fn diagonal_slots(&self) -> &[u32] {
        &self.diag
    }

    /// For halfedge `h` (from vertex i to j): the slots of entries (i, j) and (j, i).
    pub fn halfedge_slots(&self) -> &[[u32; 2]] {
        &self.halfedge_slots
    }

    /// A view of `values` as a matrix with this pattern; no copy.
    ///
    /// # Panics
    /// If `values.len() != self.nnz()`.
    #[track_caller]
    pub fn matrix<'a>(&'a self, values: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.symbolic.as_ref(), values)
    }

    /// An owned matrix with this pattern (the index arrays are cloned).
    ///
    /// # Panics
    /// If `values.len() != self.nnz()`.
    #[track_caller]
    pub fn to_matrix(&self, values: Vec<f64>) -> Csc {
        Csc::new(self.symbolic.clone(), values)
    }

    /// An owned matrix that takes over this pattern's index arrays.
    ///
    /// # Panics
    /// If `values.len() != self.nnz()`.
    #[track_caller]
    pub fn into_matrix(self, values: Vec<f64>) -> Csc {
        Csc::new(self.symbolic, values)
    }

    fn cot_target<'a>(&'a self, values: &'a mut [f64]) -> CotTarget<'a> {
        CotTarget {
            slots: &self.halfedge_slots,
            col_ptr: self.symbolic.col_ptr(),
            diag: &self.diag,
            values,
        }
    }

    #[track_caller]
    fn check(&self, mesh: &SurfaceMesh, n_values: usize, values: &[f64]) {
        assert_eq!(
            mesh.n_faces(),
            self.n_faces,
            "pattern built for another mesh"
        );
        assert_eq!(n_values, self.dim(), "one value per vertex expected");
        assert_eq!(
            values.len(),
            self.nnz(),
            "value buffer of nnz entries expected"
        );
    }

    /// Re-fills the cotangent stiffness values of [`p1_stiffness`](super::p1_stiffness) for new positions.
    ///
    /// Per triangle, halfedge ij with opposite angle γ adds $-\tfrac12\cot\gamma$ to (i, j) and
    /// (j, i) (Polthier proof of Theorem 20); each diagonal is then minus its column sum (eq. (2.8)).
    ///
    /// # Errors
    /// [`FemError::DegenerateFace`] for the first face of (numerically) zero area or with
    /// non-finite coordinates; `values` is then unspecified.
    ///
    /// # Panics
    /// If the mesh is not the one the pattern was built for, or a length does not match.
    #[track_caller]
    pub fn stiffness_values(
        &self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        values: &mut [f64],
    ) -> Result<(), FemError> {
        self.check(mesh, pos.len(), values);
        let pos = pos.as_slice();
        let tris = mesh.triangles();
        // Halfedge k is opposite corner k+2 (eq. (2.7)).
        fill_cotangent_values(self.cot_target(values), 0.5, 2, |f| {
            TriangleGeom::new(tris[f].map(|v| pos[v.idx()]), f)
        })
    }

    /// Re-fills the cotangent stiffness values from edge lengths, as
    /// [`p1_stiffness_intrinsic`](super::p1_stiffness_intrinsic).
    ///
    /// # Errors
    /// [`FemError::DegenerateFace`] for the first face whose lengths violate the triangle
    /// inequality, give (relatively) zero area, or are not finite.
    ///
    /// # Panics
    /// If the mesh is not the one the pattern was built for, or a length does not match.
    #[track_caller]
    pub fn stiffness_values_intrinsic(
        &self,
        mesh: &SurfaceMesh,
        lengths: &EdgeLengths,
        values: &mut [f64],
    ) -> Result<(), FemError> {
        assert_eq!(
            lengths.len(),
            mesh.n_edges(),
            "one length per edge expected"
        );
        self.check(mesh, self.dim(), values);
        fill_cotangent_values(self.cot_target(values), 0.5, 2, |f| {
            IntrinsicTriangle::new(
                intrinsic::face_edge_lengths(mesh, lengths, FaceId::new(f)),
                f,
            )
        })
    }

    /// Re-fills the Galerkin mass values of [`p1_mass_full`](super::p1_mass_full): |T|/12 per
    /// edge of T off the diagonal; each diagonal is its column sum, which is Σ |T|/6.
    ///
    /// # Errors
    /// [`FemError::DegenerateFace`] for a face with non-finite area (zero area is accepted).
    ///
    /// # Panics
    /// If the mesh is not the one the pattern was built for, or a length does not match.
    #[track_caller]
    pub fn mass_values(
        &self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        values: &mut [f64],
    ) -> Result<(), FemError> {
        self.check(mesh, pos.len(), values);
        values.fill(0.0);
        let pos = pos.as_slice();
        for (f, (t, slots)) in mesh
            .triangles()
            .iter()
            .zip(self.halfedge_slots.chunks_exact(3))
            .enumerate()
        {
            let [p, q, r] = t.map(|v| pos[v.idx()]);
            let area = 0.5 * (q - p).cross(r - p).length();
            if !area.is_finite() {
                return Err(FemError::DegenerateFace {
                    face: FaceId::new(f),
                    area,
                });
            }
            for &[a, b] in slots {
                values[a as usize] += area / 12.0;
                values[b as usize] += area / 12.0;
            }
        }
        set_diagonal_from_columns(self.symbolic.col_ptr(), &self.diag, values, 1.0);
        Ok(())
    }
}

/// The sparsity pattern of Crouzeix–Raviart operators on S*_h: entry (e, e') whenever edges e and
/// e' lie in a common triangle, plus every diagonal.
///
/// Shape |E|×|E|, indexed by [`EdgeId`](crate::mesh::EdgeId); a column has 3 (boundary edge) or
/// 5 (interior edge) entries. For halfedge `3f+k` the pattern keeps the two slots joining the
/// edges of halfedges `k` and `k+1` of face `f`, which meet at corner `k+1`.
#[derive(Clone, Debug)]
pub struct CrPattern {
    symbolic: SymbolicSparseColMat<usize>,
    diag: Vec<u32>,
    pair_slots: Vec<[u32; 2]>,
    n_faces: usize,
}

impl CrPattern {
    fn cot_target<'a>(&'a self, values: &'a mut [f64]) -> CotTarget<'a> {
        CotTarget {
            slots: &self.pair_slots,
            col_ptr: self.symbolic.col_ptr(),
            diag: &self.diag,
            values,
        }
    }

    /// Computes the pattern of `mesh`.
    ///
    /// # Panics
    /// If the pattern has more than `u32::MAX` entries.
    pub fn new(mesh: &SurfaceMesh) -> Self {
        let n = mesh.n_edges();
        let face_edges: Vec<[usize; 3]> = mesh
            .faces()
            .map(|f| mesh.face_edges(f).map(|e| e.idx()))
            .collect();
        let mut counts = vec![1usize; n];
        for fe in &face_edges {
            for &e in fe {
                counts[e] += 2;
            }
        }
        let (col_ptr, row_idx) = compress(n, &counts, |rows, cur| {
            for e in 0..n {
                rows[cur[e]] = e;
                cur[e] += 1;
            }
            for fe in &face_edges {
                for k in 0..3 {
                    let (a, b) = (fe[k], fe[(k + 1) % 3]);
                    rows[cur[b]] = a;
                    cur[b] += 1;
                    rows[cur[a]] = b;
                    cur[a] += 1;
                }
            }
        });
        assert!(row_idx.len() < u32::MAX as usize, "pattern too large");
        let diag: Vec<u32> = (0..n).map(|e| slot(&col_ptr, &row_idx, e, e)).collect();
        let pair_slots = face_edges
            .iter()
            .flat_map(|fe| {
                let fe = *fe;
                (0..3).map(move |k| (fe[k], fe[(k + 1) % 3]))
            })
            .map(|(a, b)| {
                [
                    slot(&col_ptr, &row_idx, a, b),
                    slot(&col_ptr, &row_idx, b, a),
                ]
            })
            .collect();
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Self {
            symbolic,
            diag,
            pair_slots,
            n_faces: mesh.n_faces(),
        }
    }

    /// Number of stored entries, the length of a value buffer.
    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// Number of rows and columns, |E|.
    pub fn dim(&self) -> usize {
        self.symbolic.ncols()
    }

    /// The symbolic structure.
    pub fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        self.symbolic.as_ref()
    }

    /// The value slot of each diagonal entry, indexed by edge.
    pub fn diagonal_slots(&self) -> &[u32] {
        &self.diag
    }

    /// For halfedge `3f+k`: the slots of (e_k, e_{k+1}) and (e_{k+1}, e_k), e_k the edge of halfedge `3f+k`.
    pub fn pair_slots(&self) -> &[[u32; 2]] {
        &self.pair_slots
    }

    /// A view of `values` as a matrix with this pattern; no copy.
    ///
    /// # Panics
    /// If `values.len() != self.nnz()`.
    #[track_caller]
    pub fn matrix<'a>(&'a self, values: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.symbolic.as_ref(), values)
    }

    /// An owned matrix with this pattern (the index arrays are cloned).
    ///
    /// # Panics
    /// If `values.len() != self.nnz()`.
    #[track_caller]
    pub fn to_matrix(&self, values: Vec<f64>) -> Csc {
        Csc::new(self.symbolic.clone(), values)
    }

    /// An owned matrix that takes over this pattern's index arrays.
    ///
    /// # Panics
    /// If `values.len() != self.nnz()`.
    #[track_caller]
    pub fn into_matrix(self, values: Vec<f64>) -> Csc {
        Csc::new(self.symbolic, values)
    }

    /// Re-fills the CR stiffness values of [`cr_stiffness`](super::cr_stiffness): per triangle,
    /// the two edges meeting at a corner of angle α are joined by $-2\cot\alpha$ (Polthier eq.
    /// (2.10)–(2.11)); each diagonal is minus its column sum.
    ///
    /// # Errors
    /// [`FemError::DegenerateFace`] for the first degenerate face; `values` is then unspecified.
    ///
    /// # Panics
    /// If the mesh is not the one the pattern was built for, or a length does not match.
    #[track_caller]
    pub fn stiffness_values(
        &self,
        mesh: &SurfaceMesh,
        pos: &Positions,
        values: &mut [f64],
    ) -> Result<(), FemError> {
        assert_eq!(
            mesh.n_faces(),
            self.n_faces,
            "pattern built for another mesh"
        );
        assert_eq!(
            pos.len(),
            mesh.n_vertices(),
            "one position per vertex expected"
        );
        assert_eq!(
            values.len(),
            self.nnz(),
            "value buffer of nnz entries expected"
        );
        let pos = pos.as_slice();
        let tris = mesh.triangles();
        // Edges k and k+1 meet at corner k+1.
        fill_cotangent_values(self.cot_target(values), 2.0, 1, |f| {
            TriangleGeom::new(tris[f].map(|v| pos[v.idx()]), f)
        })
    }

    /// Re-fills the CR stiffness values from edge lengths.
    ///
    /// # Errors
    /// [`FemError::DegenerateFace`] as for [`P1Pattern::stiffness_values_intrinsic`].
    ///
    /// # Panics
    /// If the mesh is not the one the pattern was built for, or a length does not match.
    #[track_caller]
    pub fn stiffness_values_intrinsic(
        &self,
        mesh: &SurfaceMesh,
        lengths: &EdgeLengths,
        values: &mut [f64],
    ) -> Result<(), FemError> {
        assert_eq!(
            mesh.n_faces(),
            self.n_faces,
            "pattern built for another mesh"
        );
        assert_eq!(
            lengths.len(),
            mesh.n_edges(),
            "one length per edge expected"
        );
        assert_eq!(
            values.len(),
            self.nnz(),
            "value buffer of nnz entries expected"
        );
        fill_cotangent_values(self.cot_target(values), 2.0, 1, |f| {
            IntrinsicTriangle::new(
                intrinsic::face_edge_lengths(mesh, lengths, FaceId::new(f)),
                f,
            )
        })
    }
}

/// The diagonal matrix with the given diagonal. Shape n×n, n = `diagonal.len()`.
pub fn diagonal_matrix(diagonal: Vec<f64>) -> Csc {
    let n = diagonal.len();
    let col_ptr: Vec<usize> = (0..=n).collect();
    let row_idx: Vec<usize> = (0..n).collect();
    Csc::new(
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        diagonal,
    )
}

/// A matrix from (row, column, value) entries, summing duplicates; rows sorted in each column.
pub(crate) fn csc_from_entries(
    n_rows: usize,
    n_cols: usize,
    mut entries: Vec<(usize, usize, f64)>,
) -> Csc {
    entries.sort_unstable_by_key(|&(i, j, _)| (j, i));
    let mut col_ptr = vec![0usize; n_cols + 1];
    let mut row_idx = Vec::with_capacity(entries.len());
    let mut values: Vec<f64> = Vec::with_capacity(entries.len());
    let mut last: Option<(usize, usize)> = None;
    for (i, j, v) in entries {
        if last == Some((i, j)) {
            if let Some(x) = values.last_mut() {
                *x += v;
            }
            continue;
        }
        last = Some((i, j));
        row_idx.push(i);
        values.push(v);
        col_ptr[j + 1] += 1;
    }
    for j in 0..n_cols {
        col_ptr[j + 1] += col_ptr[j];
    }
    Csc::new(
        SymbolicSparseColMat::new_checked(n_rows, n_cols, col_ptr, None, row_idx),
        values,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util;

    #[test]
    fn patterns_have_the_expected_structure() {
        for (m, _) in [
            test_util::torus(7, 5, 0.0, 1),
            test_util::grid(4, 3, 0.0, 0.0, 1),
        ] {
            let p = P1Pattern::new(&m);
            assert_eq!(p.nnz(), m.n_vertices() + 2 * m.n_edges());
            let s = p.symbolic();
            for (v, &d) in p.diagonal_slots().iter().enumerate() {
                assert_eq!(s.row_idx()[d as usize], v);
            }
            for (h, &[a, b]) in p.halfedge_slots().iter().enumerate() {
                let h = crate::mesh::HalfedgeId(h as u32);
                let (i, j) = (m.tail(h).idx(), m.head(h).idx());
                assert_eq!(s.row_idx()[a as usize], i);
                assert!(s.col_ptr()[j] <= a as usize && (a as usize) < s.col_ptr()[j + 1]);
                assert_eq!(s.row_idx()[b as usize], j);
            }
            let c = CrPattern::new(&m);
            assert_eq!(c.nnz(), m.n_edges() + 6 * m.n_faces());
            for e in m.edges() {
                let len = c.symbolic().col_ptr()[e.idx() + 1] - c.symbolic().col_ptr()[e.idx()];
                assert_eq!(len, if m.is_boundary_edge(e) { 3 } else { 5 });
            }
        }
    }

    #[test]
    fn entries_sum_duplicates_and_sort_rows() {
        let a = csc_from_entries(
            2,
            2,
            vec![(1, 0, 1.0), (0, 0, 2.0), (1, 0, 3.0), (0, 1, 5.0)],
        );
        assert_eq!(a.row_idx(), &[0, 1, 0]);
        assert_eq!(a.val(), &[2.0, 4.0, 5.0]);
        let d = diagonal_matrix(vec![1.0, 2.0]);
        assert_eq!(d.val(), &[1.0, 2.0]);
    }
}
