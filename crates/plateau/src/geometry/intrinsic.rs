//! Intrinsic measurements from edge lengths alone (Polthier §1.2: a metric given by assigning a
//! length to each edge that satisfies the triangle inequality on each triangle).
//!
//! These agree with the extrinsic functions of the parent module on an embedded mesh and are what
//! metric-only constructions such as the intrinsic Delaunay triangulation use.

use super::EdgeLengths;
use crate::mesh::{FaceData, FaceId, HalfedgeData, SurfaceMesh};

/// The three edge lengths of `f`: `[ℓ₀, ℓ₁, ℓ₂]`, ℓ_k the length of the edge from corner k to k+1.
#[inline]
pub fn face_edge_lengths(mesh: &SurfaceMesh, lengths: &EdgeLengths, f: FaceId) -> [f64; 3] {
    mesh.face_edges(f).map(|e| lengths[e])
}

/// Area of a triangle with side lengths `a, b, c` by Kahan's stable form of Heron's formula.
///
/// Returns 0 for lengths that violate the triangle inequality (a collapsed triangle) and NaN only
/// for non-finite input.
pub fn triangle_area(a: f64, b: f64, c: f64) -> f64 {
    let mut s = [a, b, c];
    s.sort_by(|x, y| y.total_cmp(x));
    let [a, b, c] = s;
    let p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    0.25 * p.max(0.0).sqrt()
}

/// Area of every triangle from the edge lengths. Shape |F|.
pub fn face_areas(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> FaceData<f64> {
    mesh.faces()
        .map(|f| {
            let [a, b, c] = face_edge_lengths(mesh, lengths, f);
            triangle_area(a, b, c)
        })
        .collect()
}

/// The cotangent of the angle opposite each halfedge from the edge lengths:
/// cot γ = (a² + b² − c²) / (4 · area), c the length of the halfedge's edge.
pub fn halfedge_cotans(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> HalfedgeData<f64> {
    let mut out = Vec::with_capacity(mesh.n_halfedges());
    for f in mesh.faces() {
        let l = face_edge_lengths(mesh, lengths, f);
        let four_area = 4.0 * triangle_area(l[0], l[1], l[2]);
        for k in 0..3 {
            let (c, a, b) = (l[k], l[(k + 1) % 3], l[(k + 2) % 3]);
            out.push((a * a + b * b - c * c) / four_area);
        }
    }
    HalfedgeData::from_vec(out)
}

/// `cot_weight(e)` = ½(cot α_e + cot β_e) from edge lengths; one term on boundary edges.
pub fn edge_cot_weights(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> crate::mesh::EdgeData<f64> {
    super::measures::cot_weights_from_halfedges(mesh, &halfedge_cotans(mesh, lengths))
}
