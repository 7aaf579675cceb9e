//! Operators of the conforming space S_h (`P1`, Polthier §1.4 and §2.2): the cotangent stiffness
//! matrix of Theorem 20 (eq. (2.7)–(2.8); Wardetzky Lemma 2.2) from positions or from edge
//! lengths, the Galerkin mass matrix, the barycentric (row-sum) lumped mass and the
//! circumcentric/Voronoi lumped mass with the obtuse-triangle rule of Meyer, Desbrun, Schröder and
//! Barr, plus the intrinsic mollification of Sharp & Crane (2020, §4.5) for meshes with degenerate
//! triangles.

use super::assembly::{diagonal_matrix, IntrinsicTriangle, P1Pattern};
use super::{Csc, FemError};
use crate::geometry::{intrinsic, EdgeLengths, Positions};
use crate::mesh::{FaceId, Id, SurfaceMesh, VertexData};

/// P1 stiffness matrix on S_h: $L_{ij} = -\tfrac12(\cot\alpha_{ij}+\cot\beta_{ij})$, $L_{ii} = -\sum_{j\ne i} L_{ij}$.
///
/// Implements eq. (2.7)–(2.8) of Polthier, *Computational Aspects of Discrete Minimal Surfaces*
/// (Theorem 20) and Wardetzky's Lemma 2.2 with the opposite sign, so that
/// $E_D(u) = \tfrac12 u^\top L u$. A boundary edge has the single term $-\tfrac12\cot\alpha_{ij}$.
/// Shape |V|×|V|, indexed by vertex, symmetric positive semidefinite, $L\mathbf 1 = 0$.
/// Unreferenced vertices have an empty row. Off-diagonal entries are positive where
/// $\alpha_{ij}+\beta_{ij} > \pi$ (a non-Delaunay edge); see
/// [`intrinsic_delaunay_laplacian`](super::intrinsic_delaunay_laplacian) for a Laplacian without.
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first face of (numerically) zero area or with non-finite
/// coordinates.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn p1_stiffness(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    let pattern = P1Pattern::new(mesh);
    let mut values = vec![0.0; pattern.nnz()];
    pattern.stiffness_values(mesh, pos, &mut values)?;
    Ok(pattern.into_matrix(values))
}

/// P1 stiffness matrix from an intrinsic metric: as [`p1_stiffness`], with the cotangents
/// $\cot\gamma = (a^2+b^2-c^2)/(4A)$ of each triangle computed from its edge lengths (Polthier §1.2,
/// eq. (2.7)). Shape |V|×|V|, symmetric positive semidefinite.
///
/// # Errors
/// [`FemError::DegenerateFace`] for the first face whose lengths violate the triangle inequality,
/// give (relatively) zero area, or are not finite and positive. Use [`mollify_edge_lengths`] first
/// to accept such meshes.
///
/// # Panics
/// If `lengths.len() != mesh.n_edges()`.
#[track_caller]
pub fn p1_stiffness_intrinsic(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> Result<Csc, FemError> {
    let pattern = P1Pattern::new(mesh);
    let mut values = vec![0.0; pattern.nnz()];
    pattern.stiffness_values_intrinsic(mesh, lengths, &mut values)?;
    Ok(pattern.into_matrix(values))
}

/// Galerkin (consistent) P1 mass matrix $M_{ij} = \int \varphi_i\varphi_j$: per triangle T,
/// |T|/6 on the diagonal and |T|/12 off the diagonal (Polthier §1.4, basis (2.4)).
///
/// Shape |V|×|V|, symmetric positive semidefinite (definite on referenced vertices),
/// $\mathbf 1^\top M \mathbf 1$ = total area.
///
/// # Errors
/// [`FemError::DegenerateFace`] for a face with non-finite area; zero-area faces contribute zero.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn p1_mass_full(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    let pattern = P1Pattern::new(mesh);
    let mut values = vec![0.0; pattern.nnz()];
    pattern.mass_values(mesh, pos, &mut values)?;
    Ok(pattern.into_matrix(values))
}

/// Which diagonal (lumped) P1 mass to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LumpedMass {
    /// Row sums of the Galerkin mass: |T|/3 per corner ([`p1_mass_lumped`]).
    #[default]
    Barycentric,
    /// Circumcentric dual cells with the obtuse-triangle rule ([`p1_mass_voronoi`]).
    Voronoi,
}

fn face_areas_checked(
    mesh: &SurfaceMesh,
    pos: &Positions,
) -> Result<crate::mesh::FaceData<f64>, FemError> {
    let areas = crate::geometry::face_areas(mesh, pos);
    if let Some((f, &a)) = areas.iter().find(|(_, a)| !a.is_finite()) {
        return Err(FemError::DegenerateFace { face: f, area: a });
    }
    Ok(areas)
}

/// Barycentric lumped P1 mass: $m_i = \sum_{T\ni i} |T|/3$, the row sums of [`p1_mass_full`].
///
/// Shape |V|, indexed by vertex; $\sum_i m_i$ = total area; zero for unreferenced vertices.
///
/// # Errors
/// [`FemError::DegenerateFace`] for a face with non-finite area.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn p1_mass_lumped(mesh: &SurfaceMesh, pos: &Positions) -> Result<VertexData<f64>, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    let areas = face_areas_checked(mesh, pos)?;
    let mut m = VertexData::filled(mesh.n_vertices(), 0.0);
    for (f, t) in mesh.triangles().iter().enumerate() {
        let a = areas[FaceId::new(f)] / 3.0;
        for &v in t {
            m[v] += a;
        }
    }
    Ok(m)
}

/// [`p1_mass_lumped`] as a diagonal matrix. Shape |V|×|V|.
///
/// # Errors
/// As [`p1_mass_lumped`].
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn p1_mass_lumped_matrix(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    Ok(diagonal_matrix(p1_mass_lumped(mesh, pos)?.into_vec()))
}

/// Barycentric lumped mass from edge lengths (|T| by Heron's formula). Shape |V|.
///
/// # Errors
/// [`FemError::DegenerateEdge`] for a non-finite or negative length.
///
/// # Panics
/// If `lengths.len() != mesh.n_edges()`.
#[track_caller]
pub fn p1_mass_lumped_intrinsic(
    mesh: &SurfaceMesh,
    lengths: &EdgeLengths,
) -> Result<VertexData<f64>, FemError> {
    check_lengths(mesh, lengths)?;
    let areas = intrinsic::face_areas(mesh, lengths);
    let mut m = VertexData::filled(mesh.n_vertices(), 0.0);
    for (f, t) in mesh.triangles().iter().enumerate() {
        let a = areas[FaceId::new(f)] / 3.0;
        for &v in t {
            m[v] += a;
        }
    }
    Ok(m)
}

/// The Voronoi areas of the three corners of a triangle with squared halfedge lengths `l2` and
/// twice-area `two_area` (Meyer–Desbrun–Schröder–Barr).
#[inline]
pub(crate) fn voronoi_corner_areas(l2: [f64; 3], two_area: f64) -> [f64; 3] {
    let area = 0.5 * two_area;
    // Corner c is opposite halfedge c+1; it is obtuse when that side is the longest by Pythagoras.
    for c in 0..3 {
        let (opp, a, b) = (l2[(c + 1) % 3], l2[c], l2[(c + 2) % 3]);
        if opp > a + b {
            let mut out = [0.25 * area; 3];
            out[c] = 0.5 * area;
            return out;
        }
    }
    // cot at corner c: (l2[c] + l2[c+2] - l2[c+1]) / (4A).
    let cot = |c: usize| (l2[c] + l2[(c + 2) % 3] - l2[(c + 1) % 3]) / (2.0 * two_area);
    // Corner c touches halfedges c (opposite corner c+2) and c+2 (opposite corner c+1).
    std::array::from_fn(|c| (l2[c] * cot((c + 2) % 3) + l2[(c + 2) % 3] * cot((c + 1) % 3)) / 8.0)
}

/// Circumcentric (Voronoi) lumped P1 mass with the obtuse-triangle rule of Meyer, Desbrun,
/// Schröder and Barr (2003): a non-obtuse triangle gives corner i the area
/// $\tfrac18(|p_ip_j|^2\cot\gamma_k + |p_ip_k|^2\cot\gamma_j)$ of its Voronoi cell; an obtuse
/// triangle gives |T|/2 to the obtuse corner and |T|/4 to the other two.
///
/// Shape |V|, indexed by vertex, every entry > 0 on referenced vertices, $\sum_i m_i$ = total area.
///
/// # Errors
/// [`FemError::DegenerateFace`] for a face with non-finite area.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn p1_mass_voronoi(mesh: &SurfaceMesh, pos: &Positions) -> Result<VertexData<f64>, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    let mut m = VertexData::filled(mesh.n_vertices(), 0.0);
    for (f, t) in mesh.triangles().iter().enumerate() {
        let [p, q, r] = t.map(|v| pos[v]);
        let e = [q - p, r - q, p - r];
        let two_area = e[0].cross(r - p).length();
        if !two_area.is_finite() {
            return Err(FemError::DegenerateFace {
                face: FaceId::new(f),
                area: 0.5 * two_area,
            });
        }
        if two_area == 0.0 {
            continue;
        }
        let a = voronoi_corner_areas(e.map(|x| x.length_squared()), two_area);
        for (k, &v) in t.iter().enumerate() {
            m[v] += a[k];
        }
    }
    Ok(m)
}

/// [`p1_mass_voronoi`] as a diagonal matrix. Shape |V|×|V|.
///
/// # Errors
/// As [`p1_mass_voronoi`].
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn p1_mass_voronoi_matrix(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    Ok(diagonal_matrix(p1_mass_voronoi(mesh, pos)?.into_vec()))
}

/// Voronoi lumped mass from edge lengths. Shape |V|.
///
/// # Errors
/// [`FemError::DegenerateFace`] for a face violating the triangle inequality or of zero area.
///
/// # Panics
/// If `lengths.len() != mesh.n_edges()`.
#[track_caller]
pub fn p1_mass_voronoi_intrinsic(
    mesh: &SurfaceMesh,
    lengths: &EdgeLengths,
) -> Result<VertexData<f64>, FemError> {
    assert_eq!(
        lengths.len(),
        mesh.n_edges(),
        "one length per edge expected"
    );
    let mut m = VertexData::filled(mesh.n_vertices(), 0.0);
    for (f, t) in mesh.triangles().iter().enumerate() {
        let g = IntrinsicTriangle::new(
            intrinsic::face_edge_lengths(mesh, lengths, FaceId::new(f)),
            f,
        )?;
        let a = voronoi_corner_areas(g.l2, g.two_area);
        for (k, &v) in t.iter().enumerate() {
            m[v] += a[k];
        }
    }
    Ok(m)
}

#[track_caller]
fn check_lengths(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> Result<(), FemError> {
    assert_eq!(
        lengths.len(),
        mesh.n_edges(),
        "one length per edge expected"
    );
    match lengths.iter().find(|(_, &l)| !(l.is_finite() && l >= 0.0)) {
        Some((edge, &length)) => Err(FemError::DegenerateEdge { edge, length }),
        None => Ok(()),
    }
}

/// Intrinsic mollification (Sharp & Crane 2020, *A Laplacian for Nonmanifold Triangle Meshes*,
/// §4.5): adds the smallest $\varepsilon \ge 0$ to every edge length such that every triangle
/// satisfies the triangle inequality with margin δ,
/// $\varepsilon = \max\bigl(0, \max_{T, i} (\delta - \ell_j - \ell_k + \ell_i)\bigr)$.
///
/// Returns the new lengths (shape |E|); the mesh is unchanged. Feed them to
/// [`p1_stiffness_intrinsic`], [`cr_stiffness_intrinsic`](super::cr_stiffness_intrinsic) or
/// [`intrinsic_delaunay_laplacian`](super::intrinsic_delaunay_laplacian). Sharp & Crane
/// suggest δ of about 10⁻⁴ times the mean edge length. Adding the same ε to every length changes
/// the metric of non-degenerate triangles by O(ε) only.
///
/// # Errors
/// [`FemError::InvalidParameter`] for a negative or non-finite δ, and
/// [`FemError::DegenerateEdge`] for a negative or non-finite length.
///
/// # Panics
/// If `lengths.len() != mesh.n_edges()`.
#[track_caller]
pub fn mollify_edge_lengths(
    mesh: &SurfaceMesh,
    lengths: &EdgeLengths,
    delta: f64,
) -> Result<EdgeLengths, FemError> {
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(FemError::InvalidParameter {
            name: "delta",
            value: delta,
            reason: "must be finite and non-negative",
        });
    }
    check_lengths(mesh, lengths)?;
    let mut eps: f64 = 0.0;
    for f in mesh.faces() {
        let l = intrinsic::face_edge_lengths(mesh, lengths, f);
        for i in 0..3 {
            eps = eps.max(delta - l[(i + 1) % 3] - l[(i + 2) % 3] + l[i]);
        }
    }
    Ok(lengths.map(|&l| l + eps))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voronoi_corner_areas_are_continuous_at_right_angles_and_sum_to_the_area() {
        // Right angle at corner 1 of the triangle (0,0), (1,0), (1,1): halfedge lengths² 1, 1, 2.
        let right = voronoi_corner_areas([1.0, 1.0, 2.0], 1.0);
        assert_eq!(right, [0.125, 0.25, 0.125]);
        // Slightly acute and slightly obtuse neighbours agree to first order.
        let acute = voronoi_corner_areas([1.0, 1.0, 2.0 - 1e-9], 1.0);
        let obtuse = voronoi_corner_areas([1.0, 1.0, 2.0 + 1e-9], 1.0);
        for k in 0..3 {
            assert!((acute[k] - obtuse[k]).abs() < 1e-8);
        }
        // Equilateral: a third each.
        let s = 3f64.sqrt() / 2.0;
        let eq = voronoi_corner_areas([1.0; 3], s);
        assert!(eq.iter().all(|a| (a - s / 6.0).abs() < 1e-16));
        // Obtuse at corner 2 (opposite halfedge 0, the long side).
        let ob = voronoi_corner_areas([4.0, 1.0, 1.0], 0.5);
        assert_eq!(ob, [0.0625, 0.0625, 0.125]);
    }
}
