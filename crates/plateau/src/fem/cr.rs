//! Operators of the non-conforming Crouzeix–Raviart space S*_h (`Cr`, Polthier §1.4.1 and §2.3):
//! functions linear on each triangle and continuous only at edge midpoints, with one degree of
//! freedom per edge, indexed by [`EdgeId`](crate::mesh::EdgeId). Implements the stiffness matrix of Theorem 32 (eq.
//! (2.10)–(2.11)), the (exactly diagonal) mass matrix, the inclusion S_h ⊂ S*_h by midpoint
//! averages, the midpoint/corner correspondence of eq. (1.5)/(1.6), and the triangle soup of a
//! non-conforming surface.
//!
//! On a triangle the CR basis function of edge $c_i$ is $\psi_i = 1 - 2\varphi_i$ (eq. (2.9):
//! $\nabla\psi_i = -2\nabla\varphi_i$), so the CR stiffness of a triangle is 4× the P1 stiffness
//! of its medial triangle, whose angle at the midpoint $m_k$ equals the angle $\alpha_k$ of T.

use super::assembly::CrPattern;
use super::energy::FieldValue;
use super::{diagonal_matrix, Csc, FemError};
use crate::geometry::{DVec3, EdgeLengths, Positions};
use crate::mesh::{EdgeData, FaceData, SurfaceMesh, VertexData};

/// CR stiffness matrix on S*_h: for the two edges meeting at a corner of angle α in a triangle,
/// $L_{ee'} \mathrel{-}= 2\cot\alpha$; $L_{ee} = -\sum_{e'\ne e} L_{ee'}$.
///
/// Implements Polthier eq. (2.10)–(2.11) (Theorem 32), with the sign making
/// $E_D(v) = \tfrac12 v^\top L v = \sum_T \sum_j \cot\alpha_j |v_{j+1}-v_{j-1}|^2$. Shape |E|×|E|,
/// indexed by edge, symmetric positive semidefinite, $L\mathbf 1 = 0$; a column has 3 entries for
/// a boundary edge and 5 for an interior one.
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first degenerate face.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn cr_stiffness(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    let pattern = CrPattern::new(mesh);
    let mut values = vec![0.0; pattern.nnz()];
    pattern.stiffness_values(mesh, pos, &mut values)?;
    Ok(pattern.into_matrix(values))
}

/// CR stiffness matrix from edge lengths (eq. (2.10)–(2.11) with intrinsic cotangents).
/// Shape |E|×|E|, symmetric positive semidefinite.
///
/// # Errors
/// [`FemError::DegenerateFace`] as for [`p1_stiffness_intrinsic`](super::p1_stiffness_intrinsic).
///
/// # Panics
/// If `lengths.len() != mesh.n_edges()`.
#[track_caller]
pub fn cr_stiffness_intrinsic(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> Result<Csc, FemError> {
    let pattern = CrPattern::new(mesh);
    let mut values = vec![0.0; pattern.nnz()];
    pattern.stiffness_values_intrinsic(mesh, lengths, &mut values)?;
    Ok(pattern.into_matrix(values))
}

/// CR mass: $M_{ee} = \sum_{T \ni e} |T|/3$, exactly diagonal because the midpoint rule is exact
/// for quadratics and $\psi_i(m_j) = \delta_{ij}$.
///
/// Shape |E|, indexed by edge; $\sum_e M_{ee}$ = total area.
///
/// # Errors
/// [`FemError::DegenerateFace`] for a face with non-finite area.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn cr_mass(mesh: &SurfaceMesh, pos: &Positions) -> Result<EdgeData<f64>, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    let areas = crate::geometry::face_areas(mesh, pos);
    let mut m = EdgeData::filled(mesh.n_edges(), 0.0);
    for f in mesh.faces() {
        let a = areas[f];
        if !a.is_finite() {
            return Err(FemError::DegenerateFace { face: f, area: a });
        }
        for e in mesh.face_edges(f) {
            m[e] += a / 3.0;
        }
    }
    Ok(m)
}

/// [`cr_mass`] as a diagonal matrix. Shape |E|×|E|.
///
/// # Errors
/// As [`cr_mass`].
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn cr_mass_matrix(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    Ok(diagonal_matrix(cr_mass(mesh, pos)?.into_vec()))
}

/// The inclusion S_h ⊂ S*_h: the value at each edge midpoint is the mean of the endpoint values
/// (Polthier eq. (1.5)). Works for scalar and vector values. Shape |E|.
///
/// # Panics
/// If `u.len() != mesh.n_vertices()`.
#[track_caller]
pub fn interpolate_p1_to_cr<T: FieldValue>(mesh: &SurfaceMesh, u: &VertexData<T>) -> EdgeData<T> {
    assert_eq!(u.len(), mesh.n_vertices(), "one value per vertex expected");
    mesh.edges()
        .map(|e| {
            let [a, b] = mesh.edge_vertices(e);
            (u[a] + u[b]) * 0.5
        })
        .collect()
}

/// Per-triangle corner values of a CR function (Polthier eq. (1.6)): the value at a corner is the
/// sum of the values at the midpoints of its two edges minus the value at the opposite midpoint.
///
/// Shape |F|, entry `[c0, c1, c2]` in the corner order of the face. A P1 function's interpolant
/// gives back its vertex values.
///
/// # Panics
/// If `v.len() != mesh.n_edges()`.
#[track_caller]
pub fn cr_corner_values<T: FieldValue>(mesh: &SurfaceMesh, v: &EdgeData<T>) -> FaceData<[T; 3]> {
    assert_eq!(v.len(), mesh.n_edges(), "one value per edge expected");
    mesh.faces()
        .map(|f| {
            let m = mesh.face_edges(f).map(|e| v[e]);
            // Corner k lies on edges k and k+2 and opposite edge k+1.
            std::array::from_fn(|k| m[k] + m[(k + 2) % 3] - m[(k + 1) % 3])
        })
        .collect()
}

/// Midpoint values from per-triangle corner values (Polthier eq. (1.5)): each face gives the mean
/// of the two corners of an edge; an interior edge takes the average of its two faces' values,
/// which agree exactly when the corner values come from a CR function. Shape |E|.
///
/// # Panics
/// If `corners.len() != mesh.n_faces()`.
#[track_caller]
pub fn cr_midpoints_from_corners<T: FieldValue>(
    mesh: &SurfaceMesh,
    corners: &FaceData<[T; 3]>,
) -> EdgeData<T> {
    assert_eq!(
        corners.len(),
        mesh.n_faces(),
        "one triple per face expected"
    );
    let mut sum = EdgeData::filled(mesh.n_edges(), T::ZERO);
    let mut count = EdgeData::filled(mesh.n_edges(), 0u8);
    for f in mesh.faces() {
        let c = corners[f];
        for (k, e) in mesh.face_edges(f).into_iter().enumerate() {
            sum[e] += (c[k] + c[(k + 1) % 3]) * 0.5;
            count[e] += 1;
        }
    }
    mesh.edges()
        .map(|e| sum[e] * (1.0 / f64::from(count[e].max(1))))
        .collect()
}

/// A non-conforming surface as a triangle soup: three points per face, unshared.
#[derive(Clone, Debug, PartialEq)]
pub struct CrSoup {
    /// Corner positions, `3f + k` for corner k of face f.
    pub positions: Vec<DVec3>,
    /// Triangles `[3f, 3f+1, 3f+2]`.
    pub triangles: Vec<[u32; 3]>,
}

/// The image of a vector-valued CR map as a triangle soup (Polthier §1.4.1: adjacent triangles
/// meet at the midpoint of their common edge but may be twisted). Corner positions come from eq.
/// (1.6); write the result with [`crate::io::write_triangles`].
///
/// # Panics
/// If `v.len() != mesh.n_edges()`.
#[track_caller]
pub fn cr_triangle_soup(mesh: &SurfaceMesh, v: &EdgeData<DVec3>) -> CrSoup {
    let corners = cr_corner_values(mesh, v);
    let positions: Vec<DVec3> = corners.as_slice().iter().flatten().copied().collect();
    let triangles = (0..mesh.n_faces() as u32)
        .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
        .collect();
    CrSoup {
        positions,
        triangles,
    }
}
