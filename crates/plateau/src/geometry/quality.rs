//! Mesh quality for the Plateau solver (Polthier §3.5): the Delaunay criterion on an embedded
//! surface, edge flips towards it (equiangulation), and the positions of a uniformly subdivided
//! surface.
//!
//! An interior edge ij with opposite angles α_ij, β_ij is **Delaunay** when
//! $\alpha_{ij} + \beta_{ij} \le \pi$, equivalently when its cotan weight
//! $\tfrac12(\cot\alpha_{ij} + \cot\beta_{ij})$ of Polthier eq. (2.7)/(2.8) is non-negative —
//! so on a Delaunay mesh the cotan Laplacian has non-positive off-diagonal entries and satisfies
//! the discrete maximum principle (the counterexample of §3.4 is a non-Delaunay star). The
//! angles are the extrinsic ones of the triangles in R³; a flip replaces two triangles by the
//! other two spanned by the same four points (the surface moves a little unless they are
//! coplanar), which for a planar quad maximises the smallest of its six angles (Lawson's
//! equiangulation).

use std::collections::VecDeque;

use rayon::prelude::*;

use super::{DVec3, Positions};
use crate::mesh::{EdgeFlipper, HalfedgeId, MeshError, Subdivision, SurfaceMesh, VertexId};

/// The angle at `c` in the triangle (a, b, c), as `atan2(|u × v|, u · v)` with u = a − c,
/// v = b − c, which is accurate for angles near 0 and π alike.
pub fn angle_at(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (u, v) = (a - c, b - c);
    u.cross(v).length().atan2(u.dot(v))
}

/// Sum α + β of the two angles opposite every interior edge, `None` on boundary edges; indexed
/// by edge.
pub fn edge_opposite_angle_sums(mesh: &SurfaceMesh, pos: &Positions) -> Vec<Option<f64>> {
    mesh.edges()
        .map(|e| {
            let (h, t) = mesh.edge_halfedges(e);
            let t = t?;
            let [a, b] = [mesh.tail(h), mesh.head(h)].map(|v| pos[v]);
            let c = pos[mesh.opposite_vertex(h)];
            let d = pos[mesh.opposite_vertex(t)];
            Some(angle_at(a, b, c) + angle_at(a, b, d))
        })
        .collect()
}

/// The interior edges whose opposite angles sum to more than π + `tol` (radians): the edges
/// that violate the Delaunay criterion.
pub fn non_delaunay_edges(
    mesh: &SurfaceMesh,
    pos: &Positions,
    tol: f64,
) -> Vec<crate::mesh::EdgeId> {
    mesh.edges()
        .filter(|&e| violates_delaunay(mesh, pos, e, tol))
        .collect()
}

/// The opposite-angle excess over π (radians) above which an edge counts as not Delaunay in
/// reports (`plateau info`, `plateau solve`) and in the Newton solver's flip checks: large
/// enough that the right angles of a split rectangle or grid (excess 0 up to round-off) pass.
pub const NON_DELAUNAY_TOLERANCE: f64 = 1e-3;

/// Whether no interior edge's opposite angles sum to more than π + `tol` (radians), i.e.
/// [`non_delaunay_edges`] is empty.
pub fn is_delaunay(mesh: &SurfaceMesh, pos: &Positions, tol: f64) -> bool {
    // Every Newton phase starts with this check: on two threads from a few thousand edges (the
    // answer does not depend on how the edges are shared out).
    !(0..mesh.n_edges() as u32)
        .into_par_iter()
        .with_min_len(EDGE_CHUNK)
        .any(|e| violates_delaunay(mesh, pos, crate::mesh::EdgeId(e), tol))
}

/// Edges per task of [`is_delaunay`]'s parallel check.
const EDGE_CHUNK: usize = 4096;

/// Whether the interior edge e has opposite angles α + β > π + `tol`, found without the
/// arctangents on most edges: with $\alpha = \operatorname{atan2}(|c_\alpha|, d_\alpha)$ and β
/// alike (c the cross and d the dot product of the two edge vectors at the opposite vertex, as in
/// [`edge_opposite_angle_sums`]), $\sin(\alpha+\beta)$ has the sign of
/// $|c_\alpha| d_\beta + d_\alpha |c_\beta|$, so where that is ≥ 0, α + β ≤ π. Only the other
/// edges need the angles. Rounding can put that sign wrong only within ~1e-15 of α + β = π, so
/// the shortcut is taken for `tol` ≥ 1e-12 and the angles are compared on every edge below.
fn violates_delaunay(
    mesh: &SurfaceMesh,
    pos: &Positions,
    e: crate::mesh::EdgeId,
    tol: f64,
) -> bool {
    let (h, t) = mesh.edge_halfedges(e);
    let Some(t) = t else { return false };
    let [a, b] = [mesh.tail(h), mesh.head(h)].map(|v| pos[v]);
    let [c, d] = [mesh.opposite_vertex(h), mesh.opposite_vertex(t)].map(|v| pos[v]);
    let (uc, vc, ud, vd) = (a - c, b - c, a - d, b - d);
    let (sc, dc) = (uc.cross(vc).length(), uc.dot(vc));
    let (sd, dd) = (ud.cross(vd).length(), ud.dot(vd));
    if tol >= 1e-12 && sc * dd + dc * sd >= 0.0 {
        return false;
    }
    sc.atan2(dc) + sd.atan2(dd) > std::f64::consts::PI + tol
}

/// The outcome of [`delaunay_flips`].
#[derive(Clone, Debug)]
pub struct DelaunayFlips {
    /// The flipped mesh: same vertices (so the positions stay valid) and face count, boundary
    /// edges unchanged.
    pub mesh: SurfaceMesh,
    /// Number of flips done.
    pub flips: usize,
}

/// Unit normal of (a, b, c), zero if degenerate.
fn normal(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// Edge flips towards the Delaunay criterion $\alpha + \beta \le \pi$ on the embedded surface
/// (Lawson's algorithm on the extrinsic angles): interior edges with $\alpha + \beta > \pi +$
/// `tol` are flipped until none is left or `max_flips` flips are done. A flip is skipped when it
/// would fold the surface — the two new triangles' normals must make an angle below 90° with each
/// other and with the old ones — or when the new diagonal already exists; such edges stay
/// non-Delaunay. Boundary edges are never flipped, so every boundary loop and every boundary
/// vertex's position and condition are kept.
///
/// On a planar mesh this terminates with the Delaunay triangulation of the (convex or not)
/// domain's constrained edges; in R³ each flip changes the surface slightly, and the flip limit
/// guarantees termination.
///
/// # Errors
/// [`MeshError`] only if the flipped connectivity fails validation (not expected).
///
/// # Panics
/// If `pos` does not have one entry per vertex.
#[track_caller]
pub fn delaunay_flips(
    mesh: &SurfaceMesh,
    pos: &Positions,
    tol: f64,
    max_flips: usize,
) -> Result<DelaunayFlips, MeshError> {
    assert_eq!(pos.len(), mesh.n_vertices(), "one position per vertex");
    let mut fl = EdgeFlipper::new(mesh);
    let p = |v: VertexId| pos[v];
    let violates = |fl: &EdgeFlipper, h: HalfedgeId| -> bool {
        let Some(t) = fl.twin(h) else { return false };
        let [a, b, c] = fl.corners(h).map(p);
        let d = p(fl.corners(t)[2]);
        angle_at(a, b, c) + angle_at(a, b, d) > std::f64::consts::PI + tol
    };
    let folds = |fl: &EdgeFlipper, h: HalfedgeId| -> bool {
        let t = fl.twin(h).expect("interior");
        let [a, b, c] = fl.corners(h).map(p);
        let d = p(fl.corners(t)[2]);
        let (o1, o2) = (normal(a, b, c), normal(b, a, d));
        let (n1, n2) = (normal(c, a, d), normal(d, b, c));
        n1 == DVec3::ZERO
            || n2 == DVec3::ZERO
            || n1.dot(n2) <= 0.0
            || [o1, o2]
                .iter()
                .any(|o| o.dot(n1) <= 0.0 || o.dot(n2) <= 0.0)
    };
    let n_he = fl.n_halfedges();
    let mut queued = vec![false; n_he];
    let mut queue: VecDeque<HalfedgeId> = VecDeque::new();
    for h in 0..n_he as u32 {
        let h = HalfedgeId(h);
        if fl.twin(h).is_some_and(|t| h.0 < t.0) {
            queued[h.idx()] = true;
            queue.push_back(h);
        }
    }
    while let Some(h) = queue.pop_front() {
        queued[h.idx()] = false;
        if fl.n_flips() >= max_flips {
            break;
        }
        if !violates(&fl, h) || !fl.can_flip(h) || folds(&fl, h) {
            continue;
        }
        let t = fl.twin(h).expect("interior");
        let new = fl.flip(h).expect("checked");
        // The four edges of the quad may have lost the criterion.
        for side in [fl.others(new), fl.others(fl.twin(new).unwrap_or(t))] {
            for s in side {
                let s = match fl.twin(s) {
                    Some(st) if st.0 < s.0 => st,
                    Some(_) => s,
                    None => continue,
                };
                if !queued[s.idx()] {
                    queued[s.idx()] = true;
                    queue.push_back(s);
                }
            }
        }
    }
    let flips = fl.n_flips();
    Ok(DelaunayFlips {
        mesh: fl.into_mesh()?,
        flips,
    })
}

/// Positions of a uniformly subdivided surface ([`subdivide`](crate::mesh::subdivide)): coarse
/// vertices stay, the vertex of each edge goes to the edge midpoint. Boundary vertices that must
/// lie on a curve are moved there by the caller
/// ([`Problem::refine_surface`](crate::problem::Problem::refine_surface)).
///
/// # Panics
/// If `pos` does not have one entry per coarse vertex.
#[track_caller]
pub fn subdivide_positions(coarse: &SurfaceMesh, sub: &Subdivision, pos: &Positions) -> Positions {
    assert_eq!(pos.len(), coarse.n_vertices(), "one position per vertex");
    let mut out: Vec<DVec3> = pos.as_slice().to_vec();
    out.extend(coarse.edges().map(|e| {
        let [a, b] = coarse.edge_vertices(e);
        0.5 * (pos[a] + pos[b])
    }));
    debug_assert_eq!(out.len(), sub.mesh.n_vertices());
    out.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use std::f64::consts::PI;

    #[test]
    fn a_flip_repairs_a_long_diagonal() {
        // A rhombus with its long diagonal: the opposite angles are 2·60° + ... > π.
        let m = SurfaceMesh::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        let s = 3f64.sqrt();
        let pos: Positions = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(s, -1.0, 0.0),
            DVec3::new(2.0 * s, 0.0, 0.0),
            DVec3::new(s, 1.0, 0.0),
        ]
        .into_iter()
        .collect();
        assert_eq!(non_delaunay_edges(&m, &pos, 1e-12).len(), 1);
        let out = delaunay_flips(&m, &pos, 1e-12, 100).unwrap();
        assert_eq!(out.flips, 1);
        assert!(non_delaunay_edges(&out.mesh, &pos, 1e-12).is_empty());
        let sums = edge_opposite_angle_sums(&out.mesh, &pos);
        let interior: Vec<f64> = sums.into_iter().flatten().collect();
        assert_eq!(interior.len(), 1);
        assert!((interior[0] - 2.0 * PI / 3.0).abs() < 1e-14);
    }

    #[test]
    fn random_planar_grid_becomes_delaunay_and_keeps_its_boundary() {
        let g = shapes::grid(&shapes::Grid {
            nx: 9,
            ny: 7,
            ..Default::default()
        })
        .unwrap();
        // Shear and jitter so many edges are non-Delaunay.
        let mut pos = g.positions.clone();
        let mut seed = 7u64;
        for v in g.mesh.vertices() {
            if !g.mesh.is_boundary_vertex(v) {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let r = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                pos[v].x += 0.6 * r / 9.0;
                pos[v].y += 0.3 * (r * 7.0).sin() / 7.0;
            }
        }
        for v in g.mesh.vertices() {
            pos[v].x += 0.8 * pos[v].y;
        }
        assert!(!non_delaunay_edges(&g.mesh, &pos, 1e-12).is_empty());
        let out = delaunay_flips(&g.mesh, &pos, 1e-12, 10_000).unwrap();
        assert!(out.flips > 0);
        assert!(non_delaunay_edges(&out.mesh, &pos, 1e-12).is_empty());
        let loops = |m: &SurfaceMesh| {
            let mut e: Vec<[u32; 2]> = m
                .edges()
                .filter(|&e| m.is_boundary_edge(e))
                .map(|e| {
                    let [a, b] = m.edge_vertices(e);
                    [a.0.min(b.0), a.0.max(b.0)]
                })
                .collect();
            e.sort_unstable();
            e
        };
        assert_eq!(loops(&out.mesh), loops(&g.mesh));
        // Planar flips keep the area.
        let (a0, a1) = (
            super::super::total_area(&g.mesh, &pos),
            super::super::total_area(&out.mesh, &pos),
        );
        assert!((a0 - a1).abs() < 1e-14 * a0);
    }
}
