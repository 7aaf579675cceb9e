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
            std::array::from_fn(|k| {
                let (u, v) = (c[(k + 1) % 3] - c[k], c[(k + 2) % 3] - c[k]);
                u.cross(v).length().atan2(u.dot(v))
            })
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
    face_angles(mesh, pos)
        .as_slice()
        .iter()
        .flat_map(|a| a.iter().copied())
        .min_by(f64::total_cmp)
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
            !(two_area > tol * lmax)
        })
        .collect()
}
