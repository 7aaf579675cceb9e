//! Extrinsic measurements from vertex positions.

use super::{DVec3, EdgeLengths, Positions};
use crate::mesh::{EdgeData, FaceData, FaceId, HalfedgeData, SurfaceMesh, VertexData};

#[inline]
fn corners(mesh: &SurfaceMesh, pos: &Positions, f: FaceId) -> [DVec3; 3] {
    mesh.face_vertices(f).map(|v| pos[v])
}

/// `dot / |cross|` of two edge vectors leaving a corner: the cotangent of the angle between them.
#[inline]
pub fn cot(u: DVec3, v: DVec3) -> f64 {
    u.dot(v) / u.cross(v).length()
}

/// Length of every edge. Shape |E|.
pub fn edge_lengths(mesh: &SurfaceMesh, pos: &Positions) -> EdgeLengths {
    mesh.edges()
        .map(|e| {
            let [a, b] = mesh.edge_vertices(e);
            (pos[b] - pos[a]).length()
        })
        .collect()
}

/// Area of every triangle, ½|(q − p) × (r − p)|. Shape |F|.
pub fn face_areas(mesh: &SurfaceMesh, pos: &Positions) -> FaceData<f64> {
    mesh.faces()
        .map(|f| {
            let [p, q, r] = corners(mesh, pos, f);
            0.5 * (q - p).cross(r - p).length()
        })
        .collect()
}

/// Unit normal of every triangle, oriented by its corner order; zero for a triangle of zero area.
pub fn face_normals(mesh: &SurfaceMesh, pos: &Positions) -> FaceData<DVec3> {
    mesh.faces()
        .map(|f| {
            let [p, q, r] = corners(mesh, pos, f);
            (q - p).cross(r - p).normalize_or_zero()
        })
        .collect()
}

/// The three interior angles of every triangle, `[α₀, α₁, α₂]` at corners 0, 1, 2, in radians.
///
/// Computed as `atan2(|u × v|, u · v)`, which is accurate for angles near 0 and π alike.
pub fn face_angles(mesh: &SurfaceMesh, pos: &Positions) -> FaceData<[f64; 3]> {
    mesh.faces()
        .map(|f| {
            let c = corners(mesh, pos, f);
            std::array::from_fn(|k| super::angle_at(c[(k + 1) % 3], c[(k + 2) % 3], c[k]))
        })
        .collect()
}

/// Cotangents of the three angles of every triangle, `[cot α₀, cot α₁, cot α₂]`, as `dot/|cross|`.
pub fn face_cotans(mesh: &SurfaceMesh, pos: &Positions) -> FaceData<[f64; 3]> {
    mesh.faces()
        .map(|f| {
            let c = corners(mesh, pos, f);
            std::array::from_fn(|k| cot(c[(k + 1) % 3] - c[k], c[(k + 2) % 3] - c[k]))
        })
        .collect()
}

/// `cot_opposite(h)`: the cotangent of the angle opposite each halfedge, in the face of the halfedge.
///
/// Halfedge `3f + k` runs from corner `k` to corner `k+1`; its opposite angle is at corner `k+2`.
pub fn halfedge_cotans(mesh: &SurfaceMesh, pos: &Positions) -> HalfedgeData<f64> {
    let fc = face_cotans(mesh, pos);
    let mut out = Vec::with_capacity(mesh.n_halfedges());
    for c in fc.as_slice() {
        out.extend_from_slice(&[c[2], c[0], c[1]]);
    }
    HalfedgeData::from_vec(out)
}

/// `cot_weight(e)` = ½(cot α_e + cot β_e), the cotangent weight of every edge (Polthier eq. (2.7),
/// Wardetzky Lemma 2.2). A boundary edge has the single term ½ cot α_e.
pub fn edge_cot_weights(mesh: &SurfaceMesh, pos: &Positions) -> EdgeData<f64> {
    cot_weights_from_halfedges(mesh, &halfedge_cotans(mesh, pos))
}

pub(crate) fn cot_weights_from_halfedges(
    mesh: &SurfaceMesh,
    cot_opposite: &HalfedgeData<f64>,
) -> EdgeData<f64> {
    mesh.edges()
        .map(|e| {
            let (h, t) = mesh.edge_halfedges(e);
            0.5 * (cot_opposite[h] + t.map_or(0.0, |t| cot_opposite[t]))
        })
        .collect()
}

/// Total area, the sum of the triangle areas (Polthier Def. 14, eq. (1.2)).
pub fn total_area(mesh: &SurfaceMesh, pos: &Positions) -> f64 {
    face_areas(mesh, pos).as_slice().iter().sum()
}

/// Area of every triangle by the cotangent formula, ¼ Σⱼ cot αⱼ |q_{j−1} − q_{j+1}|² (Polthier eq. (3.7)).
///
/// Agrees with [`face_areas`] on every non-degenerate triangle; it exists to test that identity.
pub fn face_areas_cotan(mesh: &SurfaceMesh, pos: &Positions) -> FaceData<f64> {
    let fc = face_cotans(mesh, pos);
    mesh.faces()
        .map(|f| {
            let c = corners(mesh, pos, f);
            let ct = fc[f];
            0.25 * (0..3)
                .map(|j| ct[j] * (c[(j + 2) % 3] - c[(j + 1) % 3]).length_squared())
                .sum::<f64>()
        })
        .collect()
}

/// The vector area $a = \tfrac12\sum p \times q$ of every boundary loop, over its edges (p, q)
/// with the surface on their left, in the order of
/// [`SurfaceMesh::boundary_loops`](crate::mesh::SurfaceMesh::boundary_loops).
///
/// It depends on the loop alone: for any oriented surface S spanning the loop,
/// $a = \int_S N\,dA$ (for a triangulated S, $\sum_T A_T N_T$), so $|a| \le \operatorname{area}(S)$,
/// with equality exactly for a flat S. For a planar loop a is the enclosed area times the
/// plane's normal. Summed over the loops it is the vector area of the whole surface, and
/// $\sum_k |a_k|$ is a lower bound for the area of any surface made of one disc per loop.
pub fn boundary_vector_areas(mesh: &SurfaceMesh, pos: &Positions) -> Vec<DVec3> {
    mesh.boundary_loops()
        .iter()
        .map(|l| {
            l.halfedges
                .iter()
                .map(|&h| 0.5 * pos[mesh.tail(h)].cross(pos[mesh.head(h)]))
                .sum()
        })
        .collect()
}

/// Oriented volume enclosed by a closed surface, (1/6) Σ_T ⟨p, q × r⟩ (Polthier §3.2).
///
/// Positive when the faces are oriented with outward normals. `None` when the surface has a
/// boundary, where the cone over the origin depends on the origin and is not an enclosed volume.
pub fn enclosed_volume(mesh: &SurfaceMesh, pos: &Positions) -> Option<f64> {
    mesh.is_closed().then(|| cone_volume(mesh, pos))
}

/// Oriented volume of the cone over the origin, (1/6) Σ_T ⟨p, q × r⟩, for any surface (Polthier §3.2).
pub fn cone_volume(mesh: &SurfaceMesh, pos: &Positions) -> f64 {
    mesh.faces()
        .map(|f| {
            let [p, q, r] = corners(mesh, pos, f);
            p.dot(q.cross(r))
        })
        .sum::<f64>()
        / 6.0
}

/// Area gradient at every vertex by Polthier eq. (3.3): ∇_p area = ½ Σ_{T=(p,q,r) ∋ p} J(r − q),
/// with J the rotation by π/2 in the plane of the oriented triangle, J(r − q) = N_T × (r − q).
///
/// This is the discrete mean curvature vector of Definition 46 (an integrated quantity: it scales
/// like length). Valid at interior and boundary vertices alike; it points away from the centre of
/// a vertex's link where moving outwards increases area.
pub fn area_gradient(mesh: &SurfaceMesh, pos: &Positions) -> VertexData<DVec3> {
    let mut g = VertexData::filled(mesh.n_vertices(), DVec3::ZERO);
    for f in mesh.faces() {
        let vs = mesh.face_vertices(f);
        let c = vs.map(|v| pos[v]);
        let n = (c[1] - c[0]).cross(c[2] - c[0]).normalize_or_zero();
        for k in 0..3 {
            let (q, r) = (c[(k + 1) % 3], c[(k + 2) % 3]);
            g[vs[k]] += 0.5 * n.cross(r - q); // eq. (3.3)
        }
    }
    g
}

/// Area gradient at every vertex by the cotangent formula, Polthier eq. (3.8):
/// ∇_p area = ½ Σ_j (cot α_j + cot β_j)(p − q_j), summed over the edges p q_j.
///
/// Each triangle contributes its own cotangent term, so at a boundary vertex a boundary edge
/// carries the single cotangent of its one face and the formula is exact there too.
pub fn area_gradient_cotan(mesh: &SurfaceMesh, pos: &Positions) -> VertexData<DVec3> {
    let w = edge_cot_weights(mesh, pos);
    let mut g = VertexData::filled(mesh.n_vertices(), DVec3::ZERO);
    for e in mesh.edges() {
        let [a, b] = mesh.edge_vertices(e);
        let d = w[e] * (pos[a] - pos[b]); // eq. (3.8): ½(cot α + cot β) folded into w
        g[a] += d;
        g[b] -= d;
    }
    g
}

/// Volume gradient at every vertex, Polthier eq. (3.5): ∇_p vol = Σ_{T=(p,q,r) ∋ p} (q × r)/6,
/// with (p, q, r) the triangle's corners in their oriented order starting at p.
pub fn volume_gradient(mesh: &SurfaceMesh, pos: &Positions) -> VertexData<DVec3> {
    let mut g = VertexData::filled(mesh.n_vertices(), DVec3::ZERO);
    for f in mesh.faces() {
        let vs = mesh.face_vertices(f);
        let c = vs.map(|v| pos[v]);
        for k in 0..3 {
            g[vs[k]] += c[(k + 1) % 3].cross(c[(k + 2) % 3]) / 6.0; // eq. (3.5)
        }
    }
    g
}

/// Angle defect 2π − Σ angles at every interior vertex, π − Σ angles at a boundary vertex
/// (the discrete Gauss and geodesic curvature). Zero for unreferenced vertices.
///
/// By the discrete Gauss–Bonnet theorem the defects sum to 2πχ.
pub fn vertex_angle_defects(mesh: &SurfaceMesh, pos: &Positions) -> VertexData<f64> {
    let ang = face_angles(mesh, pos);
    let mut sum = VertexData::filled(mesh.n_vertices(), 0.0);
    for f in mesh.faces() {
        for (k, v) in mesh.face_vertices(f).into_iter().enumerate() {
            sum[v] += ang[f][k];
        }
    }
    mesh.vertices()
        .map(|v| {
            if mesh.is_unreferenced(v) {
                0.0
            } else if mesh.is_boundary_vertex(v) {
                std::f64::consts::PI - sum[v]
            } else {
                std::f64::consts::TAU - sum[v]
            }
        })
        .collect()
}

/// The smallest interior angle over all triangles, in radians (`None` for a mesh without faces).
pub fn min_angle(mesh: &SurfaceMesh, pos: &Positions) -> Option<f64> {
    // A triangle's smallest angle is opposite its shortest edge. Angles in (0, π) fall as their
    // cotangent u·v/|u×v| grows, and so as cot·|cot| = (u·v)|u·v|/|u×v|² grows: the smallest
    // angle of the mesh is that of the face with the largest such key, and one atan2 (of that
    // face) gives it.
    let smallest = |f: FaceId| {
        let [a, b, c] = corners(mesh, pos, f);
        let (ab, bc, ca) = (b - a, c - b, a - c);
        let (lab, lbc, lca) = (
            ab.length_squared(),
            bc.length_squared(),
            ca.length_squared(),
        );
        // The corner opposite the shortest edge, with its two edges.
        if lbc <= lab && lbc <= lca {
            (ab, -ca)
        } else if lca <= lab {
            (bc, -ab)
        } else {
            (ca, -bc)
        }
    };
    let mut worst: Option<(f64, FaceId)> = None;
    let mut nan = None;
    for f in mesh.faces() {
        let (u, v) = smallest(f);
        let (dot, cross2) = (u.dot(v), u.cross(v).length_squared());
        // +∞ for a flat triangle (angle 0), also where two corners coincide.
        let key = if cross2 == 0.0 {
            f64::INFINITY
        } else {
            dot * dot.abs() / cross2
        };
        if key.is_nan() {
            // A non-finite face: its angle is NaN, which counts only if no face has a number.
            nan.get_or_insert(f);
        } else if worst.is_none_or(|(w, _)| key > w) {
            worst = Some((key, f));
        }
    }
    let (_, f) = worst.or(nan.map(|f| (f64::NAN, f)))?;
    let (u, v) = smallest(f);
    Some(u.cross(v).length().atan2(u.dot(v)))
}

/// Mesh size h: the longest edge length (`0` for a mesh without edges).
pub fn mesh_size(mesh: &SurfaceMesh, pos: &Positions) -> f64 {
    edge_lengths(mesh, pos)
        .as_slice()
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

/// Default relative tolerance of [`degenerate_faces`].
pub const DEGENERATE_TOLERANCE: f64 = 1e-12;

/// Faces that are degenerate: `2·area ≤ tol · ℓ_max²`, with ℓ_max the triangle's longest edge.
///
/// `2·area/ℓ_max²` is, up to a factor between ½ and 1, the sine of the smallest angle, so `tol` is a
/// bound on that angle in radians; a triangle with two coincident vertices or non-finite
/// coordinates is always degenerate. [`DEGENERATE_TOLERANCE`] is a sensible default.
pub fn degenerate_faces(mesh: &SurfaceMesh, pos: &Positions, tol: f64) -> Vec<FaceId> {
    mesh.faces()
        .filter(|&f| {
            let [p, q, r] = corners(mesh, pos, f);
            let two_area = (q - p).cross(r - p).length();
            let lmax = (q - p)
                .length_squared()
                .max((r - q).length_squared())
                .max((p - r).length_squared());
            // NaN compares as unordered, so non-finite faces count as degenerate.
            two_area.partial_cmp(&(tol * lmax)) != Some(std::cmp::Ordering::Greater)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::intrinsic;
    use crate::mesh::{SurfaceMesh, VertexId};
    use crate::test_util;
    use std::f64::consts::{PI, TAU};

    /// Worst absolute difference between two vector fields, with the vertex where it occurs.
    fn worst(a: &VertexData<DVec3>, b: &VertexData<DVec3>) -> (f64, usize) {
        a.as_slice()
            .iter()
            .zip(b.as_slice())
            .enumerate()
            .map(|(i, (x, y))| ((*x - *y).length(), i))
            .fold((0.0, 0), |m, c| if c.0 > m.0 { c } else { m })
    }

    fn meshes() -> Vec<(&'static str, SurfaceMesh, Positions)> {
        let (t, tp) = test_util::tetrahedron();
        let (o, op) = test_util::torus(9, 7, 0.05, 3);
        let (g, gp) = test_util::grid(6, 5, 0.3, 0.3, 5);
        vec![
            ("tetrahedron", t, tp),
            ("torus", o, op),
            ("lifted grid", g, gp),
        ]
    }

    #[test]
    fn equilateral_triangle_cotangents() {
        let m = SurfaceMesh::from_triangles(3, &[[0, 1, 2]]).unwrap();
        let p = Positions::from_vec(vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.5, 3f64.sqrt() / 2.0, 0.0),
        ]);
        for c in face_cotans(&m, &p)[FaceId(0)] {
            assert!((c - 1.0 / 3f64.sqrt()).abs() < 1e-15, "{c}");
        }
        for a in face_angles(&m, &p)[FaceId(0)] {
            assert!((a - PI / 3.0).abs() < 1e-15);
        }
        // Boundary edges carry the single term ½ cot(π/3).
        for w in edge_cot_weights(&m, &p).as_slice() {
            assert!((w - 0.5 / 3f64.sqrt()).abs() < 1e-15);
        }
        assert!((total_area(&m, &p) - 3f64.sqrt() / 4.0).abs() < 1e-15);
        assert_eq!(face_normals(&m, &p)[FaceId(0)], DVec3::Z);
    }

    #[test]
    fn unit_square_diagonal_has_zero_weight() {
        let m = SurfaceMesh::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        let p = Positions::from_vec(vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::Y,
        ]);
        let w = edge_cot_weights(&m, &p);
        let d = m.find_edge(VertexId(0), VertexId(2)).unwrap();
        assert!(w[d].abs() < 1e-16, "cot(π/2) = {}", w[d]);
        let side = m.find_edge(VertexId(0), VertexId(1)).unwrap();
        assert!((w[side] - 0.5).abs() < 1e-15); // ½ cot(π/4)
        assert!((total_area(&m, &p) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn cotangent_area_formula_agrees_with_cross_product() {
        for (name, m, p) in meshes() {
            let a = face_areas(&m, &p);
            let b = face_areas_cotan(&m, &p);
            for f in m.faces() {
                assert!(
                    (a[f] - b[f]).abs() <= 1e-14 * a[f].max(1e-300) * 10.0,
                    "{name} {f}: {} vs {}",
                    a[f],
                    b[f]
                );
            }
        }
    }

    #[test]
    fn area_gradient_two_formulas_and_finite_differences() {
        for (name, m, p) in meshes() {
            let g33 = area_gradient(&m, &p);
            let g38 = area_gradient_cotan(&m, &p);
            let (err, at) = worst(&g33, &g38);
            assert!(
                err < 1e-13,
                "{name}: eq. 3.3 vs 3.8 differ by {err} at vertex {at}"
            );
            // Central differences of the total area.
            let eps = 1e-6;
            for v in m.vertices() {
                for axis in 0..3 {
                    let mut q = p.clone();
                    q[v][axis] += eps;
                    let up = total_area(&m, &q);
                    q[v][axis] -= 2.0 * eps;
                    let down = total_area(&m, &q);
                    let fd = (up - down) / (2.0 * eps);
                    assert!(
                        (fd - g33[v][axis]).abs() < 1e-7,
                        "{name} {v} axis {axis}: fd {fd} vs {}",
                        g33[v][axis]
                    );
                }
            }
        }
    }

    #[test]
    fn volume_gradient_matches_finite_differences() {
        for (name, m, p) in meshes() {
            let g = volume_gradient(&m, &p);
            let eps = 1e-6;
            for v in m.vertices() {
                for axis in 0..3 {
                    let mut q = p.clone();
                    q[v][axis] += eps;
                    let up = cone_volume(&m, &q);
                    q[v][axis] -= 2.0 * eps;
                    let down = cone_volume(&m, &q);
                    let fd = (up - down) / (2.0 * eps);
                    assert!((fd - g[v][axis]).abs() < 1e-7, "{name} {v} axis {axis}");
                }
            }
            // Remark 44: at interior vertices q × r may be replaced by 2·area·N.
            let (areas, normals) = (face_areas(&m, &p), face_normals(&m, &p));
            let mut alt = VertexData::filled(m.n_vertices(), DVec3::ZERO);
            for f in m.faces() {
                for v in m.face_vertices(f) {
                    alt[v] += 2.0 * areas[f] * normals[f] / 6.0;
                }
            }
            for v in m.vertices().filter(|&v| !m.is_boundary_vertex(v)) {
                assert!((alt[v] - g[v]).length() < 1e-13, "{name} Remark 44 at {v}");
            }
        }
    }

    #[test]
    fn tetrahedron_volume_and_closedness() {
        let (m, p) = test_util::tetrahedron();
        // Regular tetrahedron inscribed in the cube [-1,1]³: volume 8/3.
        assert!((enclosed_volume(&m, &p).unwrap() - 8.0 / 3.0).abs() < 1e-14);
        // Translation invariance of a closed surface's volume.
        let q = p.map(|x| *x + DVec3::new(3.0, -2.0, 7.0));
        assert!((enclosed_volume(&m, &q).unwrap() - 8.0 / 3.0).abs() < 1e-13);
        let (g, gp) = test_util::grid(3, 3, 0.0, 0.0, 1);
        assert_eq!(enclosed_volume(&g, &gp), None);
    }

    #[test]
    fn gauss_bonnet() {
        for (name, m, p) in meshes() {
            let total: f64 = vertex_angle_defects(&m, &p).as_slice().iter().sum();
            let expected = TAU * m.euler_characteristic() as f64;
            assert!(
                (total - expected).abs() < 1e-11,
                "{name}: {total} vs {expected}"
            );
        }
    }

    #[test]
    fn intrinsic_and_extrinsic_agree() {
        for (name, m, p) in meshes() {
            let l = edge_lengths(&m, &p);
            let (a, b) = (face_areas(&m, &p), intrinsic::face_areas(&m, &l));
            let (c, d) = (halfedge_cotans(&m, &p), intrinsic::halfedge_cotans(&m, &l));
            for f in m.faces() {
                assert!((a[f] - b[f]).abs() < 1e-14 * 10.0, "{name} area {f}");
            }
            for h in m.halfedges() {
                assert!(
                    (c[h] - d[h]).abs() < 1e-10 * c[h].abs().max(1.0),
                    "{name} cot {h:?}"
                );
            }
        }
    }

    #[test]
    fn scaling_laws() {
        let (m, p) = test_util::torus(8, 6, 0.05, 9);
        let s = 2.5;
        let q = p.map(|x| *x * s);
        assert!((total_area(&m, &q) - s * s * total_area(&m, &p)).abs() < 1e-12);
        let (w, ws) = (edge_cot_weights(&m, &p), edge_cot_weights(&m, &q));
        for e in m.edges() {
            assert!(
                (w[e] - ws[e]).abs() < 1e-12,
                "cot weights are scale-invariant"
            );
        }
        let (g, gs) = (area_gradient(&m, &p), area_gradient(&m, &q));
        for v in m.vertices() {
            assert!((gs[v] - s * g[v]).length() < 1e-12, "H scales like length");
        }
    }

    #[test]
    fn needles_give_finite_cotangents_and_degenerate_faces_are_found() {
        let m = SurfaceMesh::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        let p = Positions::from_vec(vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.5, 1e-9, 0.0),
            DVec3::new(0.5, -1.0, 1e-30),
        ]);
        let c = face_cotans(&m, &p);
        assert!(c[FaceId(0)].iter().all(|x| x.is_finite()));
        assert!(
            c[FaceId(0)][2] < -1e8,
            "the flat angle has a huge negative cotangent"
        );
        assert_eq!(degenerate_faces(&m, &p, 1e-8), vec![FaceId(0)]);
        assert!(degenerate_faces(&m, &p, DEGENERATE_TOLERANCE).is_empty());
        let collapsed = Positions::from_vec(vec![DVec3::ZERO, DVec3::X, DVec3::X, DVec3::Y]);
        assert_eq!(
            degenerate_faces(&m, &collapsed, DEGENERATE_TOLERANCE),
            vec![FaceId(0)]
        );
        let nan = Positions::from_vec(vec![DVec3::ZERO, DVec3::X, DVec3::NAN, DVec3::Y]);
        assert_eq!(degenerate_faces(&m, &nan, DEGENERATE_TOLERANCE).len(), 2);
    }

    #[test]
    fn min_angle_and_mesh_size() {
        let (m, p) = test_util::grid(4, 4, 0.0, 0.0, 1);
        assert!((min_angle(&m, &p).unwrap() - PI / 4.0).abs() < 1e-15);
        assert!((mesh_size(&m, &p) - 2f64.sqrt() / 4.0).abs() < 1e-15);
        // On a jittered, lifted grid it is the smallest of all the corner angles.
        let (m, p) = test_util::grid(7, 5, 0.35, 0.4, 3);
        let all = face_angles(&m, &p)
            .as_slice()
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert!(all < PI / 4.0 - 0.05);
        assert!((min_angle(&m, &p).unwrap() - all).abs() < 1e-15);
        // A needle's angle, a collapsed triangle's zero, and a NaN corner skipped.
        let m = SurfaceMesh::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        let needle = Positions::from_vec(vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.5, 1e-9, 0.0),
            DVec3::new(0.5, -1.0, 0.0),
        ]);
        assert!((min_angle(&m, &needle).unwrap() - 2e-9).abs() < 1e-20);
        let collapsed = Positions::from_vec(vec![DVec3::ZERO, DVec3::X, DVec3::X, DVec3::Y]);
        assert_eq!(min_angle(&m, &collapsed), Some(0.0));
        let nan = Positions::from_vec(vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::NAN]);
        assert!((min_angle(&m, &nan).unwrap() - PI / 4.0).abs() < 1e-15);
        assert_eq!(
            min_angle(
                &SurfaceMesh::from_triangles(0, &[]).unwrap(),
                &Positions::from_vec(vec![])
            ),
            None
        );
    }

    #[test]
    fn boundary_vector_areas_sum_to_the_surface_vector_area_and_bound_the_area() {
        // Σ_T A_T N_T = Σ_k a_k (the vector area depends on the boundary alone), exactly up to
        // rounding; a closed surface has no loop; the unit square's loop is its area along +z.
        for (name, m, p) in meshes() {
            let loops = boundary_vector_areas(&m, &p);
            assert_eq!(loops.len(), m.boundary_loops().len(), "{name}");
            let faces: DVec3 = m
                .faces()
                .map(|f| {
                    let [a, b, c] = corners(&m, &p, f);
                    0.5 * (b - a).cross(c - a)
                })
                .sum();
            let total: DVec3 = loops.iter().copied().sum();
            assert!(
                (faces - total).length() < 1e-14,
                "{name}: {faces} vs {total}"
            );
            let bound: f64 = loops.iter().map(|a| a.length()).sum();
            assert!(bound <= total_area(&m, &p) * (1.0 + 1e-14), "{name}");
        }
        let (g, gp) = test_util::grid(7, 6, 0.3, 0.0, 11);
        let a = boundary_vector_areas(&g, &gp);
        assert_eq!(a.len(), 1);
        assert!(
            (a[0] - DVec3::Z).length() < 1e-14,
            "flat unit square: {}",
            a[0]
        );
        // A lifted grid is not flat: strictly more area than its loop's vector area.
        let (l, lp) = test_util::grid(6, 5, 0.3, 0.3, 5);
        assert!(boundary_vector_areas(&l, &lp)[0].length() < total_area(&l, &lp) - 1e-3);
    }

    #[test]
    fn jittered_planar_grid_keeps_its_area_and_an_in_plane_gradient() {
        // A planar mesh: the area gradient lies in the plane at every vertex.
        let (m, p) = test_util::grid(7, 6, 0.3, 0.0, 11);
        assert!((total_area(&m, &p) - 1.0).abs() < 1e-14);
        let g = area_gradient(&m, &p);
        assert!(m.vertices().all(|v| g[v].z.abs() < 1e-15));
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use crate::test_util;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Under random vertex jitter: eq. (3.3) = eq. (3.8), Gauss–Bonnet, and the gradients are
        /// translation-invariant with zero sum on a closed surface (area is translation-invariant).
        #[test]
        fn identities_survive_jitter(seed in any::<u64>(), jitter in 0.0f64..0.2) {
            let (m, p) = test_util::torus(7, 5, jitter, seed | 1);
            let (a, b) = (area_gradient(&m, &p), area_gradient_cotan(&m, &p));
            for v in m.vertices() {
                prop_assert!((a[v] - b[v]).length() < 1e-12, "{v}: {} vs {}", a[v], b[v]);
            }
            let sum: DVec3 = a.as_slice().iter().copied().sum();
            prop_assert!(sum.length() < 1e-12);
            let defects: f64 = vertex_angle_defects(&m, &p).as_slice().iter().sum();
            prop_assert!(defects.abs() < 1e-10, "torus: Σ defects = {defects}");
            let vol_grad: DVec3 = volume_gradient(&m, &p).as_slice().iter().copied().sum();
            prop_assert!(vol_grad.length() < 1e-12, "closed: Σ ∇vol = {vol_grad}");
        }
    }
}
