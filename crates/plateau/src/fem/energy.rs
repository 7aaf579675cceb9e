//! The discrete Dirichlet energy $E_D(u) = \tfrac12\int|\nabla u|^2$ (Polthier eq. (2.3)) and its
//! gradient, for P1 (Theorem 20, eq. (2.7)–(2.8)) and CR functions (Theorem 32, eq.
//! (2.10)–(2.11)), scalar- or vector-valued (a vector-valued map has the sum of its components'
//! energies, Polthier §2.2).
//!
//! Two paths: from an assembled stiffness matrix ([`dirichlet_energy`], [`dirichlet_gradient`]),
//! and directly from the per-triangle cotangent formulas without a matrix
//! ([`p1_dirichlet_energy`], [`cr_dirichlet_energy`] and their gradients).

use super::assembly::TriangleGeom;
use super::FemError;
use crate::geometry::{DVec3, Positions};
use crate::mesh::{EdgeData, SurfaceMesh, VertexData};
use faer::sparse::SparseColMatRef;
use std::ops::{Add, AddAssign, Mul, Sub, SubAssign};

/// A value a discrete function can take: a scalar (`f64`) or a point of R³ (`DVec3`).
pub trait FieldValue:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + SubAssign
    + Send
    + Sync
    + 'static
{
    /// The zero value.
    const ZERO: Self;
    /// The Euclidean inner product.
    fn dot(self, other: Self) -> f64;
}

impl FieldValue for f64 {
    const ZERO: Self = 0.0;
    #[inline]
    fn dot(self, other: Self) -> f64 {
        self * other
    }
}

impl FieldValue for DVec3 {
    const ZERO: Self = DVec3::ZERO;
    #[inline]
    fn dot(self, other: Self) -> f64 {
        DVec3::dot(self, other)
    }
}

/// $L u$ for a square matrix and a scalar or vector field: the gradient $\partial E_D/\partial u$
/// of $E_D(u) = \tfrac12 u^\top L u$ for a symmetric stiffness matrix (Polthier eq. (2.8), (2.11)).
/// Shape n, the order of `stiffness`.
///
/// # Panics
/// If `stiffness` is not square or `u.len()` differs from its order.
#[track_caller]
pub fn dirichlet_gradient<T: FieldValue>(
    stiffness: SparseColMatRef<'_, usize, f64>,
    u: &[T],
) -> Vec<T> {
    assert_eq!(
        stiffness.nrows(),
        stiffness.ncols(),
        "square matrix expected"
    );
    assert_eq!(stiffness.ncols(), u.len(), "one value per row expected");
    let mut out = vec![T::ZERO; u.len()];
    let (col_ptr, row_idx) = (stiffness.col_ptr(), stiffness.row_idx());
    let val = stiffness.val();
    for (j, &uj) in u.iter().enumerate() {
        for s in col_ptr[j]..col_ptr[j + 1] {
            out[row_idx[s]] += uj * val[s];
        }
    }
    out
}

/// $E_D(u) = \tfrac12 u^\top L u$ (Polthier eq. (2.3), (2.7)), summing $\tfrac12 L_{ij}\,u_i\cdot u_j$
/// over the stored entries; for vector values, the sum over components.
///
/// # Panics
/// If `stiffness` is not square or `u.len()` differs from its order.
#[track_caller]
pub fn dirichlet_energy<T: FieldValue>(stiffness: SparseColMatRef<'_, usize, f64>, u: &[T]) -> f64 {
    assert_eq!(
        stiffness.nrows(),
        stiffness.ncols(),
        "square matrix expected"
    );
    assert_eq!(stiffness.ncols(), u.len(), "one value per row expected");
    let (col_ptr, row_idx) = (stiffness.col_ptr(), stiffness.row_idx());
    let val = stiffness.val();
    let mut e = 0.0;
    for (j, &uj) in u.iter().enumerate() {
        for s in col_ptr[j]..col_ptr[j + 1] {
            e += val[s] * u[row_idx[s]].dot(uj);
        }
    }
    0.5 * e
}

/// P1 Dirichlet energy by Theorem 20 directly:
/// $E_D(u) = \tfrac14\sum_{T}\sum_{k}\cot\gamma_k\,|u_{k+1}-u_k|^2$, γ_k the angle opposite side k,
/// which sums to $\tfrac14\sum_{ij}(\cot\alpha_{ij}+\cot\beta_{ij})|u_i-u_j|^2$ (eq. (2.7)).
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first degenerate face.
///
/// # Panics
/// If `pos` or `u` do not have one entry per vertex.
#[track_caller]
pub fn p1_dirichlet_energy<T: FieldValue>(
    mesh: &SurfaceMesh,
    pos: &Positions,
    u: &VertexData<T>,
) -> Result<f64, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    assert_eq!(u.len(), mesh.n_vertices(), "one value per vertex expected");
    let mut e = 0.0;
    for (f, t) in mesh.triangles().iter().enumerate() {
        let g = TriangleGeom::new(t.map(|v| pos[v]), f)?;
        for k in 0..3 {
            let d = u[t[(k + 1) % 3]] - u[t[k]];
            e += 0.25 * g.corner_cot((k + 2) % 3) * d.dot(d);
        }
    }
    Ok(e)
}

/// P1 Dirichlet gradient by eq. (2.8):
/// $\partial E_D/\partial u_i = \tfrac12\sum_{j}(\cot\alpha_{ij}+\cot\beta_{ij})(u_i-u_j)$ at
/// every vertex (boundary vertices included). Shape |V|.
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first degenerate face.
///
/// # Panics
/// If `pos` or `u` do not have one entry per vertex.
#[track_caller]
pub fn p1_dirichlet_gradient<T: FieldValue>(
    mesh: &SurfaceMesh,
    pos: &Positions,
    u: &VertexData<T>,
) -> Result<VertexData<T>, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    assert_eq!(u.len(), mesh.n_vertices(), "one value per vertex expected");
    let mut g = VertexData::filled(mesh.n_vertices(), T::ZERO);
    for (f, t) in mesh.triangles().iter().enumerate() {
        let geo = TriangleGeom::new(t.map(|v| pos[v]), f)?;
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            let w = 0.5 * geo.corner_cot((k + 2) % 3);
            let d = (u[i] - u[j]) * w;
            g[i] += d;
            g[j] -= d;
        }
    }
    Ok(g)
}

/// CR Dirichlet energy by Theorem 32 directly (eq. (2.10)):
/// $E_D(v) = \sum_T\sum_j \cot\alpha_j\,|v_{j+1}-v_{j-1}|^2$, where $v_{j\pm1}$ are the values at
/// the midpoints of the two edges meeting at the corner of angle $\alpha_j$.
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first degenerate face.
///
/// # Panics
/// If `pos` does not have one entry per vertex or `v` one per edge.
#[track_caller]
pub fn cr_dirichlet_energy<T: FieldValue>(
    mesh: &SurfaceMesh,
    pos: &Positions,
    v: &EdgeData<T>,
) -> Result<f64, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    assert_eq!(v.len(), mesh.n_edges(), "one value per edge expected");
    let mut e = 0.0;
    for (f, t) in mesh.triangles().iter().enumerate() {
        let g = TriangleGeom::new(t.map(|x| pos[x]), f)?;
        let m = mesh.face_edges(crate::mesh::FaceId(f as u32)).map(|e| v[e]);
        for c in 0..3 {
            // Corner c lies on edges c and c+2.
            let d = m[c] - m[(c + 2) % 3];
            e += g.corner_cot(c) * d.dot(d);
        }
    }
    Ok(e)
}

/// CR Dirichlet gradient by eq. (2.11): at each midpoint,
/// $\partial E_D/\partial v_i = 2\sum \cot\alpha\,(v_i - v_{i'})$ over the four (two on the boundary)
/// midpoints $v_{i'}$ sharing a triangle with it, α the angle between the two edges. Shape |E|.
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first degenerate face.
///
/// # Panics
/// If `pos` does not have one entry per vertex or `v` one per edge.
#[track_caller]
pub fn cr_dirichlet_gradient<T: FieldValue>(
    mesh: &SurfaceMesh,
    pos: &Positions,
    v: &EdgeData<T>,
) -> Result<EdgeData<T>, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    assert_eq!(v.len(), mesh.n_edges(), "one value per edge expected");
    let mut g = EdgeData::filled(mesh.n_edges(), T::ZERO);
    for (f, t) in mesh.triangles().iter().enumerate() {
        let geo = TriangleGeom::new(t.map(|x| pos[x]), f)?;
        let es = mesh.face_edges(crate::mesh::FaceId(f as u32));
        for c in 0..3 {
            let (a, b) = (es[c], es[(c + 2) % 3]);
            let d = (v[a] - v[b]) * (2.0 * geo.corner_cot(c));
            g[a] += d;
            g[b] -= d;
        }
    }
    Ok(g)
}
