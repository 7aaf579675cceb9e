//! The other discrete Laplacians of Polthier §2.6: the combinatorial (mesh) Laplacian of
//! Definitions 39–40, the distance-weighted variant of Karni and Gotsman, the five-point
//! Laplacian of the square grid (Example 24), and the mass-normalised Laplace–Beltrami operators
//! of Definition 41 on S_h and S*_h.
//!
//! All symmetric operators here follow the crate's sign convention (positive semidefinite,
//! $D - W$ form with non-negative weights W).

use super::assembly::csc_from_entries;
use super::{
    cr_mass, cr_stiffness, p1_mass_lumped, p1_mass_voronoi, p1_stiffness, Csc, FemError, LumpedMass,
};
use crate::geometry::Positions;
use crate::mesh::{EdgeId, Id, SurfaceMesh, VertexId};

/// Graph Laplacian with edge weights `w(e)`: $L_{ij} = -w_{ij}$, $L_{ii} = \sum_j w_{ij}$.
fn graph_laplacian(mesh: &SurfaceMesh, mut w: impl FnMut(EdgeId) -> f64) -> Csc {
    let n = mesh.n_vertices();
    let mut entries = Vec::with_capacity(n + 4 * mesh.n_edges());
    for v in 0..n {
        entries.push((v, v, 0.0));
    }
    for e in mesh.edges() {
        let [a, b] = mesh.edge_vertices(e).map(|v| v.idx());
        let we = w(e);
        entries.extend_from_slice(&[(a, b, -we), (b, a, -we), (a, a, we), (b, b, we)]);
    }
    csc_from_entries(n, n, entries)
}

/// Combinatorial Laplacian in $D - A$ form: $L = \operatorname{diag}(d_i) - A$, with A the
/// adjacency matrix of Definition 39 and $d_i$ the valence.
///
/// Polthier's Definition 40 is the normalised form $\mathrm{id} - D^{-1}A$ (see
/// [`combinatorial_laplacian_normalized`]), which equals $\operatorname{diag}(d_i)^{-1}$ times this
/// matrix. Shape |V|×|V|, symmetric positive semidefinite, $L\mathbf 1 = 0$; entries are
/// integers and depend on the connectivity only.
pub fn combinatorial_laplacian(mesh: &SurfaceMesh) -> Csc {
    graph_laplacian(mesh, |_| 1.0)
}

/// Combinatorial Laplacian exactly as Polthier's Definition 40: $L = \mathrm{id} - D^{-1}A$,
/// $L_{ii} = 1$, $L_{ij} = -1/d_i$ for an edge ij.
///
/// Shape |V|×|V|, **not symmetric** (row i is scaled by $1/d_i$); similar to a positive
/// semidefinite matrix, rows sum to zero. An unreferenced vertex (valence 0) gets a zero row.
pub fn combinatorial_laplacian_normalized(mesh: &SurfaceMesh) -> Csc {
    let n = mesh.n_vertices();
    let d: Vec<f64> = mesh.vertices().map(|v| mesh.valence(v) as f64).collect();
    let mut entries = Vec::with_capacity(n + 2 * mesh.n_edges());
    for (v, &dv) in d.iter().enumerate() {
        entries.push((v, v, if dv > 0.0 { 1.0 } else { 0.0 }));
    }
    for e in mesh.edges() {
        let [a, b] = mesh.edge_vertices(e).map(|v| v.idx());
        entries.push((a, b, -1.0 / d[a]));
        entries.push((b, a, -1.0 / d[b]));
    }
    csc_from_entries(n, n, entries)
}

/// Distance-weighted Laplacian of Karni and Gotsman (Polthier §2.6): edge weights
/// $w_{ij} = 1/|p_i - p_j|$, $L_{ij} = -w_{ij}$, $L_{ii} = \sum_j w_{ij}$.
///
/// Their operator $GL(p_i) = p_i - \sum_j w_{ij}p_j / \sum_j w_{ij}$ is
/// $\operatorname{diag}(L)^{-1} L p$. Shape |V|×|V|, symmetric positive semidefinite.
///
/// # Errors
/// [`FemError::DegenerateEdge`] for an edge of zero or non-finite length.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn distance_weighted_laplacian(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    let lengths = crate::geometry::edge_lengths(mesh, pos);
    if let Some((edge, &length)) = lengths.iter().find(|(_, &l)| !(l > 0.0 && l.is_finite())) {
        return Err(FemError::DegenerateEdge { edge, length });
    }
    Ok(graph_laplacian(mesh, |e| 1.0 / lengths[e]))
}

/// Relative tolerance of the grid test of [`five_point_laplacian`].
const GRID_TOL: f64 = 1e-9;

/// The five-point Laplacian of a triangulated square grid (Polthier §2.6 and Example 24):
/// weight 1 on every axis-parallel interior edge, ½ on every (axis-parallel) boundary edge, 0 on
/// the diagonals; $L_{ii} = \sum_j w_{ij}$.
///
/// At an interior vertex the row is the stencil $4u_{i,j} - u_{i\pm1,j} - u_{i,j\pm1}$ (unscaled:
/// multiply by $1/h^2$ for the finite-difference operator); boundary rows are the natural
/// (Neumann) rows of the same finite-element discretisation, so on such a grid this matrix equals
/// [`p1_stiffness`] (the diagonals have weight $\cot\frac\pi2 = 0$). Shape |V|×|V|, symmetric
/// positive semidefinite.
///
/// Applies to planar meshes in a plane z = const whose every triangle is half of an axis-parallel
/// square of one common side h, cut along either diagonal (a scaled and translated Z×Z grid,
/// any region of it).
///
/// # Errors
/// [`FemError::NotAGrid`] naming the first face that is not such a half-square.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn five_point_laplacian(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    let Some(f0) = mesh.faces().next() else {
        return Ok(graph_laplacian(mesh, |_| 0.0));
    };
    let len = |e: EdgeId| {
        let [a, b] = mesh.edge_vertices(e);
        (pos[b] - pos[a]).length()
    };
    let h = mesh
        .face_edges(f0)
        .map(len)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    if !(h > 0.0 && h.is_finite()) {
        return Err(FemError::NotAGrid {
            face: f0,
            reason: "the grid spacing is zero or not finite",
        });
    }
    let z0 = pos[mesh.face_vertices(f0)[0]].z;
    let near = |x: f64, y: f64| (x - y).abs() <= GRID_TOL * h;
    // Classify every edge: axis-parallel of length h, or a diagonal of length h√2.
    let mut axis = vec![false; mesh.n_edges()];
    for f in mesh.faces() {
        let bad = |reason| Err(FemError::NotAGrid { face: f, reason });
        let vs = mesh.face_vertices(f);
        if vs.iter().any(|&v| !near(pos[v].z, z0)) {
            return bad("not in the plane z = const of the first face");
        }
        let mut n_axis = 0;
        for e in mesh.face_edges(f) {
            let [a, b] = mesh.edge_vertices(e);
            let d = pos[b] - pos[a];
            let is_axis =
                (near(d.x.abs(), h) && near(d.y, 0.0)) || (near(d.y.abs(), h) && near(d.x, 0.0));
            let is_diag = near(d.x.abs(), h) && near(d.y.abs(), h);
            if is_axis {
                n_axis += 1;
                axis[e.idx()] = true;
            } else if !is_diag {
                return bad(
                    "an edge is neither an axis-parallel side nor a diagonal of a grid square",
                );
            }
        }
        if n_axis != 2 {
            return bad("not half of an axis-parallel square");
        }
    }
    Ok(graph_laplacian(mesh, |e| {
        if !axis[e.idx()] {
            0.0
        } else if mesh.is_boundary_edge(e) {
            0.5
        } else {
            1.0
        }
    }))
}

/// Scales row i of `l` by `1/m_i`.
fn scale_rows(l: Csc, m: &[f64]) -> Csc {
    let (symbolic, mut values) = l.into_parts();
    let row_idx = symbolic.row_idx();
    for (v, &i) in values.iter_mut().zip(row_idx) {
        *v /= m[i];
    }
    Csc::new(symbolic, values)
}

/// Mass-normalised P1 Laplace–Beltrami operator $M^{-1}L$ with a lumped mass M.
///
/// Polthier's Definition 41 (eq. (2.18)) defines the total Laplacian
/// $\Delta_h u(p) = -\int_{\mathrm{star}\,p}\langle\nabla u,\nabla\varphi_p\rangle = -(Lu)_p$, an
/// integrated quantity; dividing by the mass of p gives the pointwise operator
/// $\Delta_h u \approx -M^{-1}Lu$. This function returns $M^{-1}L$ with the crate's sign
/// (eigenvalues ≥ 0, i.e. $-\Delta$), M the barycentric (|T|/3 per corner) or Voronoi lumped mass.
/// Shape |V|×|V|, not symmetric, self-adjoint in the M inner product. Unreferenced vertices get a
/// zero row.
///
/// # Errors
/// [`FemError::DegenerateFace`] from the stiffness matrix, and [`FemError::ZeroMass`] for a
/// referenced vertex of zero mass.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn laplace_beltrami_p1(
    mesh: &SurfaceMesh,
    pos: &Positions,
    mass: LumpedMass,
) -> Result<Csc, FemError> {
    let l = p1_stiffness(mesh, pos)?;
    let mut m = match mass {
        LumpedMass::Barycentric => p1_mass_lumped(mesh, pos)?,
        LumpedMass::Voronoi => p1_mass_voronoi(mesh, pos)?,
    }
    .into_vec();
    for (v, mv) in m.iter_mut().enumerate() {
        if mesh.is_unreferenced(VertexId::new(v)) {
            *mv = 1.0;
        } else if !(*mv > 0.0 && mv.is_finite()) {
            return Err(FemError::ZeroMass {
                vertex: VertexId::new(v),
                mass: *mv,
            });
        }
    }
    Ok(scale_rows(l, &m))
}

/// Mass-normalised CR Laplace–Beltrami operator $M^{-1}L$ on S*_h, M the exact diagonal CR mass
/// ([`cr_mass`], |T|/3 per edge of T). Polthier's $\Delta^*_h$ of Definition 41 (eq. (2.19)) is
/// the total (integrated) version $-L$; as for [`laplace_beltrami_p1`] the sign is the crate's
/// (eigenvalues ≥ 0). Shape |E|×|E|.
///
/// # Errors
/// [`FemError::DegenerateFace`] from the stiffness matrix.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn laplace_beltrami_cr(mesh: &SurfaceMesh, pos: &Positions) -> Result<Csc, FemError> {
    let l = cr_stiffness(mesh, pos)?;
    let m = cr_mass(mesh, pos)?;
    // Every edge lies in a face of positive area once the stiffness succeeded.
    Ok(scale_rows(l, m.as_slice()))
}
