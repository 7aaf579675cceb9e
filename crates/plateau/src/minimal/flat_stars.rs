//! Removing interior vertices of valence three whose star the minimisation has flattened.
//!
//! A free interior vertex v with three neighbours a, b, c can be pulled onto the line through
//! them: its three triangles (v, a, b), (v, b, c), (v, c, a) then have angles of 0° and 180°, and
//! no edge flip removes them. Flipping an edge at v would leave v with two triangles on the same
//! two edges, and the edges of its link (a b, b c, c a) see an angle of 0° at v, so the Delaunay
//! criterion never asks for them. Newton's system there is indefinite at every damping, or the
//! iteration crawls with the triangles collapsed. Measured on the volume-constrained helicoids
//! of `benches/cmc_helicoid_scan.sh` (`benches/results/2026-12-24-flat-stars.md`): 20 of the 22
//! runs that did not converge ended on such stars, the other two on boundary triangles collapsed
//! onto their boundary edge.
//!
//! [`remove_flat_stars`] replaces each such star by the one triangle (a, b, c) of its link, in
//! the orientation of the star. The three triangles and the one have the same boundary, so the
//! surface is the same point set up to the flattened star, and the enclosed volume changes by
//! the volume of the tetrahedron (v, a, b, c), which is zero when the star is flat. The vertex
//! keeps its id and position but belongs to no triangle any more, so it is fixed (a vertex on no
//! triangle carries no degree of freedom); the mesh keeps its vertex numbering.

use super::MinimalError;
use crate::geometry::{self, Positions};
use crate::linalg::Condition;
use crate::mesh::{SurfaceMesh, VertexId};

/// A star whose smallest triangle angle is below this (radians, 0.1°) has flattened. Converging
/// runs end with smallest angles of degrees; the stars of the failed runs had flattened to
/// 1e-3°–1e-7° and stayed there.
pub const FLAT_STAR_ANGLE: f64 = 0.1 * std::f64::consts::PI / 180.0;

/// A flattened star found by [`flat_stars`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatStar {
    /// The vertex of valence three.
    pub vertex: VertexId,
    /// Its link (a, b, c), in the orientation of its triangles: the triangle that replaces them.
    pub link: [VertexId; 3],
    /// The smallest angle of its three triangles (radians).
    pub smallest_angle: f64,
}

/// The flattened stars of the surface (`mesh`, `pos`, `conditions`) that [`remove_flat_stars`]
/// removes: free interior vertices of valence three whose triangles have an angle below
/// [`FLAT_STAR_ANGLE`], whose link is not already a triangle of the mesh (as in a tetrahedron),
/// and no two of them adjacent (the first in vertex order is taken), in vertex order.
pub fn flat_stars(mesh: &SurfaceMesh, pos: &Positions, conditions: &[Condition]) -> Vec<FlatStar> {
    let mut found = Vec::new();
    let mut blocked = vec![false; mesh.n_vertices()];
    for v in mesh.vertices() {
        if blocked[v.idx()]
            || conditions[v.idx()] != Condition::Free
            || mesh.is_unreferenced(v)
            || mesh.is_boundary_vertex(v)
            || mesh.valence(v) != 3
        {
            continue;
        }
        let faces: Vec<_> = mesh.vertex_faces(v).collect();
        let mut smallest = f64::INFINITY;
        for &f in &faces {
            let c = mesh.face_vertices(f).map(|u| pos[u]);
            for k in 0..3 {
                smallest = smallest.min(geometry::angle_at(c[(k + 1) % 3], c[(k + 2) % 3], c[k]));
            }
        }
        // (`f64::min` passes over the NaN angles of a triangle with coincident corners; its
        // other triangles decide, and a surface with such a triangle is the solver's error.)
        let flat = smallest < FLAT_STAR_ANGLE;
        if !flat {
            continue;
        }
        // One triangle (v, a, b) gives the orientation; c is the third neighbour.
        let corners = mesh.face_vertices(faces[0]);
        let Some(k) = corners.iter().position(|&u| u == v) else {
            continue;
        };
        let (a, b) = (corners[(k + 1) % 3], corners[(k + 2) % 3]);
        let Some(c) = mesh
            .vertex_neighbors(v)
            .into_iter()
            .find(|&u| u != a && u != b)
        else {
            continue;
        };
        let link_exists = mesh.vertex_faces(a).any(|f| {
            let t = mesh.face_vertices(f);
            t.contains(&b) && t.contains(&c)
        });
        if link_exists {
            continue;
        }
        blocked[v.idx()] = true;
        for u in [a, b, c] {
            blocked[u.idx()] = true;
        }
        found.push(FlatStar {
            vertex: v,
            link: [a, b, c],
            smallest_angle: smallest,
        });
    }
    found
}

/// The connectivity and conditions with the `stars` (some of [`flat_stars`]) replaced by their
/// link triangles. Vertex ids are kept; a removed vertex belongs to no triangle and is fixed
/// where it is.
///
/// # Errors
/// [`MinimalError::Flip`] if the new triangles are not a surface (cannot happen for stars of
/// [`flat_stars`]: each link triangle is new, and no two stars touch).
pub fn remove_flat_stars(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
    stars: &[FlatStar],
) -> Result<(SurfaceMesh, Vec<Condition>), MinimalError> {
    let mut removed = vec![false; mesh.n_vertices()];
    let mut conds = conditions.to_vec();
    for s in stars {
        removed[s.vertex.idx()] = true;
        conds[s.vertex.idx()] = Condition::Fixed(pos[s.vertex]);
    }
    let triangles: Vec<[u32; 3]> = mesh
        .faces()
        .map(|f| mesh.face_vertices(f))
        .filter(|t| !t.iter().any(|u| removed[u.idx()]))
        .chain(stars.iter().map(|s| s.link))
        .map(|t| t.map(|u| u.0))
        .collect();
    let out = SurfaceMesh::from_triangles(mesh.n_vertices(), &triangles)
        .map_err(|e| MinimalError::Flip(format!("removing a flattened star: {e}")))?;
    Ok((out, conds))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::DVec3;

    /// A triangle (0, 1, 2) split at an interior vertex 3 into three triangles, below a fourth
    /// vertex 4 across the edge (1, 2), all fixed but vertex 3, which sits at `centre`.
    fn fan(centre: DVec3) -> (SurfaceMesh, Positions, Vec<Condition>) {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
            centre,
            DVec3::new(2.5, 2.0, 0.0),
        ];
        let tris = [[3, 0, 1], [3, 1, 2], [3, 2, 0], [1, 4, 2]];
        let mesh = SurfaceMesh::from_triangles(5, &tris).unwrap();
        let pos: Positions = p.into_iter().collect();
        let conds = (0..5)
            .map(|i| {
                if i == 3 {
                    Condition::Free
                } else {
                    Condition::Fixed(p[i])
                }
            })
            .collect();
        (mesh, pos, conds)
    }

    #[test]
    fn a_star_pulled_onto_its_link_is_replaced_by_the_link_triangle() {
        // Vertex 3 on the extension of the edge (0, 1) beyond 1: all its angles are 0 or π.
        let (mesh, pos, conds) = fan(DVec3::new(3.0, 0.0, 1e-9));
        let area_before = geometry::total_area(&mesh, &pos);
        let stars = flat_stars(&mesh, &pos, &conds);
        assert_eq!(stars.len(), 1);
        assert_eq!(stars[0].vertex, VertexId(3));
        assert!(stars[0].smallest_angle < 1e-8);
        assert_eq!(stars[0].link, [0, 1, 2].map(VertexId));
        let (out, c) = remove_flat_stars(&mesh, &pos, &conds, &stars).unwrap();
        assert_eq!(out.n_faces(), 2);
        assert_eq!(out.n_vertices(), 5);
        assert!(out.is_unreferenced(VertexId(3)));
        assert_eq!(c[3], Condition::Fixed(pos[VertexId(3)]));
        // The link triangle keeps the star's orientation: it is consistently oriented with the
        // triangle across (1, 2), and its signed area is the star's total.
        let t = out.face_vertices(crate::mesh::FaceId(1));
        let x = t.map(|u| pos[u]);
        let normal = (x[1] - x[0]).cross(x[2] - x[0]);
        assert!(normal.z > 0.0, "{t:?}");
        assert_eq!(out.n_boundary_edges(), 4);
        // The fan's signed area equals the link triangle's (2), the unsigned area counts the
        // folded triangles twice: removing the star lowers the area.
        assert!((0.5 * normal.length() - 2.0).abs() < 1e-12);
        assert!(geometry::total_area(&out, &pos) < area_before);
    }

    #[test]
    fn a_healthy_star_a_fixed_vertex_and_an_existing_link_triangle_are_kept() {
        let (mesh, pos, conds) = fan(DVec3::new(1.0, 0.7, 0.1));
        assert!(flat_stars(&mesh, &pos, &conds).is_empty());
        // Flat, but fixed.
        let (mesh, pos, mut conds) = fan(DVec3::new(3.0, 0.0, 0.0));
        conds[3] = Condition::Fixed(pos[VertexId(3)]);
        assert!(flat_stars(&mesh, &pos, &conds).is_empty());
        // A tetrahedron: every vertex has valence three and its link is a face.
        let tet =
            SurfaceMesh::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).unwrap();
        let pos: Positions = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(1e-9, 1e-9, 1e-12),
        ]
        .into_iter()
        .collect();
        assert!(flat_stars(&tet, &pos, &[Condition::Free; 4]).is_empty());
    }
}
