//! Conjugate harmonic maps (Polthier §2.4): the discrete Cauchy–Riemann equations
//! ∇u*|_T = J∇u|_T (Definition 33, eq. (2.12)) integrated across the surface.
//!
//! For u ∈ S_h (values at vertices) the conjugate u* lies in S*_h (values at edge midpoints):
//! on each triangle u* is the linear function with gradient J∇u, and neighbouring triangles are
//! glued at the midpoint of their common edge (Proposition 35). For v ∈ S*_h the conjugate v* lies
//! in S_h and triangles are glued at their common vertices (Theorem 37.2).
//!
//! Integration runs breadth-first over the faces, crossing interior edges, so the result is always
//! defined face by face; it is single valued exactly when the differential is closed. Instead of
//! silently returning an inconsistent function, the result reports
//! - the **closedness defect**: for u ∈ S_h, the circulation of du* around each interior vertex,
//!   which equals −(L u)_p (Proposition 35: zero iff u is discrete harmonic at p); for v ∈ S*_h, the
//!   mismatch of dv* along each interior edge between its two triangles (zero iff v is discrete
//!   harmonic at that midpoint, the identity under eq. (2.16));
//! - the **periods** of du* around each boundary loop, which are nonzero on a non-simply-connected
//!   domain such as an annulus, where the breadth-first tree cuts the surface and the conjugate jumps
//!   by the period across the cut.
//!
//! J is the rotation by π/2 in the plane of each oriented triangle, J w = N_T × w.

use std::collections::VecDeque;

use crate::geometry::{DVec3, Positions};
use crate::mesh::{EdgeData, FaceData, FaceId, SurfaceMesh, VertexData};

use super::HarmonicError;

/// The conjugate u* ∈ S*_h of a function u ∈ S_h (Polthier Definition 33, Proposition 35).
#[derive(Clone, Debug)]
pub struct P1Conjugate {
    /// u* at the midpoint of edge k (from corner k to corner k+1) of each face, face by face.
    pub face_midpoint_values: FaceData<[f64; 3]>,
    /// u* at each edge midpoint, as seen from the edge's first face.
    pub edge_values: EdgeData<f64>,
    /// Jump of u* across each edge (second face minus first face); zero on boundary edges and on
    /// every edge when u* is single valued.
    pub edge_jumps: EdgeData<f64>,
    /// Circulation of du* counter-clockwise around each vertex through the midpoints of its edges.
    /// At an interior vertex it equals −(L u)_p, L the P1 cotangent stiffness matrix; at a
    /// boundary vertex it runs from one boundary edge midpoint to the other. Zero for unreferenced
    /// vertices.
    pub vertex_circulation: VertexData<f64>,
    /// The closedness defect: max |circulation| over interior vertices (0 iff u is discrete harmonic).
    pub closedness_defect: f64,
    /// Period of du* around each boundary loop (order of [`SurfaceMesh::boundary_loops`]): the
    /// circulation along the closed path through the loop's edge midpoints, equal to
    /// −Σ_{p ∈ loop} (L u)_p. They sum to minus the total closedness defect, so for harmonic u
    /// they sum to zero, and on a disk the single period is zero.
    pub boundary_periods: Vec<f64>,
}

/// The conjugate v* ∈ S_h of a function v ∈ S*_h (Polthier Theorem 37.2).
#[derive(Clone, Debug)]
pub struct CrConjugate {
    /// v* at the three corners of each face, face by face.
    pub face_corner_values: FaceData<[f64; 3]>,
    /// v* at each vertex, as seen from one face containing it.
    pub vertex_values: VertexData<f64>,
    /// For each interior edge, the difference between the increments of v* along the edge seen
    /// from its two faces; by Theorem 37.2 (the analogue of eq. (2.16)) this is, up to sign, the
    /// gradient of the S*_h Dirichlet energy at the edge midpoint. Zero on boundary edges.
    pub edge_mismatch: EdgeData<f64>,
    /// max |edge mismatch|: zero iff v is discrete harmonic in S*_h at every interior midpoint.
    pub closedness_defect: f64,
    /// Largest spread of the face-by-face values of v* at one vertex: zero iff v* is single
    /// valued (it is not when v has periods, e.g. on an annulus).
    pub max_vertex_jump: f64,
}

/// Unit normal and area of every face; an error for a face of zero area.
fn frames(mesh: &SurfaceMesh, pos: &Positions) -> Result<FaceData<(DVec3, f64)>, HarmonicError> {
    mesh.faces()
        .map(|f| {
            let [a, b, c] = mesh.face_vertices(f).map(|v| pos[v]);
            let n = (b - a).cross(c - a);
            let two_area = n.length();
            if !(two_area.is_finite() && two_area > 0.0) {
                return Err(HarmonicError::DegenerateFace {
                    face: f,
                    area: 0.5 * two_area,
                });
            }
            Ok((n / two_area, 0.5 * two_area))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(FaceData::from_vec)
}

/// Gradient on face `f` of the linear function with corner values `u` (eq. (1.3)):
/// ∇u = Σ u_i ∇φ_i with ∇φ_i = N × (p_{i+2} − p_{i+1}) / (2A).
fn p1_gradient(c: [DVec3; 3], u: [f64; 3], n: DVec3, area: f64) -> DVec3 {
    let mut g = DVec3::ZERO;
    for i in 0..3 {
        g += u[i] * n.cross(c[(i + 2) % 3] - c[(i + 1) % 3]);
    }
    g / (2.0 * area)
}

/// Breadth-first order of faces across interior edges: for each face, the face and edge slot
/// it was reached through (`None` for the root of each component).
fn face_tree(mesh: &SurfaceMesh) -> Vec<(FaceId, Option<(FaceId, usize)>)> {
    let mut seen = vec![false; mesh.n_faces()];
    let mut order = Vec::with_capacity(mesh.n_faces());
    let mut queue = VecDeque::new();
    for root in mesh.faces() {
        if seen[root.idx()] {
            continue;
        }
        seen[root.idx()] = true;
        queue.push_back((root, None));
        while let Some((f, from)) = queue.pop_front() {
            order.push((f, from));
            for (k, h) in mesh.face_halfedges(f).into_iter().enumerate() {
                if let Some(t) = mesh.twin(h) {
                    let g = mesh.face(t);
                    if !seen[g.idx()] {
                        seen[g.idx()] = true;
                        queue.push_back((g, Some((f, k))));
                    }
                }
            }
        }
    }
    order
}

fn check_values(values: &[f64], expected: usize, what: &'static str) -> Result<(), HarmonicError> {
    if values.len() != expected {
        return Err(HarmonicError::DimensionMismatch {
            what,
            expected,
            got: values.len(),
        });
    }
    if let Some(i) = values.iter().position(|x| !x.is_finite()) {
        return Err(HarmonicError::NonFinite { what, index: i });
    }
    Ok(())
}

/// The conjugate u* ∈ S*_h of u ∈ S_h by integrating ∇u* = J∇u (Polthier eq. (2.12)) across edge
/// midpoints; u* is 0 at the midpoint of edge 0 of the first face of each component.
///
/// # Errors
/// [`HarmonicError::DimensionMismatch`] if `u` does not have one value per vertex,
/// [`HarmonicError::NonFinite`] for NaN or infinite values, [`HarmonicError::DegenerateFace`] for a
/// face of zero area (where J∇u is undefined).
pub fn conjugate_p1(
    mesh: &SurfaceMesh,
    pos: &Positions,
    u: &VertexData<f64>,
) -> Result<P1Conjugate, HarmonicError> {
    check_values(u.as_slice(), mesh.n_vertices(), "vertex values")?;
    let frames = frames(mesh, pos)?;
    // J∇u on every face, then the increments of u* between the face's midpoints.
    let jgrad: FaceData<DVec3> = mesh
        .faces()
        .map(|f| {
            let vs = mesh.face_vertices(f);
            let (n, area) = frames[f];
            n.cross(p1_gradient(vs.map(|v| pos[v]), vs.map(|v| u[v]), n, area))
        })
        .collect();
    let midpoints = |f: FaceId| -> [DVec3; 3] {
        let c = mesh.face_vertices(f).map(|v| pos[v]);
        std::array::from_fn(|k| 0.5 * (c[k] + c[(k + 1) % 3]))
    };

    let mut face_values = FaceData::filled(mesh.n_faces(), [0.0; 3]);
    for (f, from) in face_tree(mesh) {
        let m = midpoints(f);
        // Start from the shared midpoint with the parent face (CR continuity), or 0 at a root.
        let (k0, start) = match from {
            None => (0, 0.0),
            Some((parent, pk)) => {
                let ph = mesh.face_halfedges(parent)[pk];
                let t = mesh.twin(ph).expect("tree edges are interior");
                ((t.0 % 3) as usize, face_values[parent][pk])
            }
        };
        let g = jgrad[f];
        let mut vals = [0.0; 3];
        for k in 0..3 {
            vals[k] = start + g.dot(m[k] - m[k0]); // eq. (2.12) integrated on T
        }
        face_values[f] = vals;
    }

    let mut edge_values = EdgeData::filled(mesh.n_edges(), 0.0);
    let mut edge_jumps = EdgeData::filled(mesh.n_edges(), 0.0);
    for e in mesh.edges() {
        let (h, t) = mesh.edge_halfedges(e);
        let first = face_values[mesh.face(h)][(h.0 % 3) as usize];
        edge_values[e] = first;
        if let Some(t) = t {
            edge_jumps[e] = face_values[mesh.face(t)][(t.0 % 3) as usize] - first;
        }
    }

    // Circulation around each vertex: in the face of outgoing halfedge h = (p → q) with third
    // vertex r, the counter-clockwise path runs from the midpoint of pq to the midpoint of rp.
    let mut circulation = VertexData::filled(mesh.n_vertices(), 0.0);
    for v in mesh.vertices() {
        circulation[v] = mesh
            .outgoing(v)
            .map(|h| {
                let f = mesh.face(h);
                let k = (h.0 % 3) as usize;
                let m = midpoints(f);
                jgrad[f].dot(m[(k + 2) % 3] - m[k])
            })
            .sum();
    }
    let closedness_defect = mesh
        .vertices()
        .filter(|&v| !mesh.is_boundary_vertex(v))
        .map(|v| circulation[v].abs())
        .fold(0.0, f64::max);
    let boundary_periods = mesh
        .boundary_loops()
        .iter()
        .map(|l| l.vertices(mesh).iter().map(|&v| circulation[v]).sum())
        .collect();
    Ok(P1Conjugate {
        face_midpoint_values: face_values,
        edge_values,
        edge_jumps,
        vertex_circulation: circulation,
        closedness_defect,
        boundary_periods,
    })
}

/// The conjugate v* ∈ S_h of v ∈ S*_h, given face by face as its values at the three edge
/// midpoints of each face (slot k = edge from corner k to k+1), by integrating ∇v* = J∇v along
/// the edges (Polthier Theorem 37.2); v* is 0 at corner 0 of the first face of each component.
///
/// Face-by-face input admits functions that jump across a cut, such as the conjugate of a
/// harmonic function on an annulus, so that conjugating twice gives −u (Theorem 37.3).
///
/// # Errors
/// As [`conjugate_p1`].
pub fn conjugate_cr(
    mesh: &SurfaceMesh,
    pos: &Positions,
    v: &FaceData<[f64; 3]>,
) -> Result<CrConjugate, HarmonicError> {
    if v.len() != mesh.n_faces() {
        return Err(HarmonicError::DimensionMismatch {
            what: "face midpoint values",
            expected: mesh.n_faces(),
            got: v.len(),
        });
    }
    let flat: Vec<f64> = v.as_slice().iter().flatten().copied().collect();
    check_values(&flat, 3 * mesh.n_faces(), "face midpoint values")?;
    let frames = frames(mesh, pos)?;
    // ∇v on T from midpoint values: v = Σ v_k ψ_k with ψ_k = 1 − 2φ_{k+2} (the corner opposite
    // edge k), so ∇v = −2 Σ v_k ∇φ_{k+2} (eq. (2.9)).
    let jgrad: FaceData<DVec3> = mesh
        .faces()
        .map(|f| {
            let c = mesh.face_vertices(f).map(|x| pos[x]);
            let (n, area) = frames[f];
            let vals = v[f];
            let corner_weights = [vals[1], vals[2], vals[0]].map(|x| -2.0 * x);
            n.cross(p1_gradient(c, corner_weights, n, area))
        })
        .collect();
    let increments = |f: FaceId| -> [f64; 3] {
        // Increment of v* along edge k (corner k to corner k+1).
        let c = mesh.face_vertices(f).map(|x| pos[x]);
        std::array::from_fn(|k| jgrad[f].dot(c[(k + 1) % 3] - c[k]))
    };

    let mut corner_values = FaceData::filled(mesh.n_faces(), [0.0; 3]);
    for (f, from) in face_tree(mesh) {
        let inc = increments(f);
        // Start from the tail of the shared edge, whose value the parent face fixed.
        let (k0, start) = match from {
            None => (0, 0.0),
            Some((parent, pk)) => {
                let ph = mesh.face_halfedges(parent)[pk];
                let t = mesh.twin(ph).expect("tree edges are interior");
                // t runs head(ph) -> tail(ph); its tail is corner (t mod 3) of f, which is the
                // head of ph, i.e. corner pk+1 of the parent.
                ((t.0 % 3) as usize, corner_values[parent][(pk + 1) % 3])
            }
        };
        let mut vals = [0.0; 3];
        vals[k0] = start;
        vals[(k0 + 1) % 3] = start + inc[k0];
        vals[(k0 + 2) % 3] = start - inc[(k0 + 2) % 3];
        corner_values[f] = vals;
    }

    let mut edge_mismatch = EdgeData::filled(mesh.n_edges(), 0.0);
    for e in mesh.edges() {
        if let (h, Some(t)) = mesh.edge_halfedges(e) {
            let a = increments(mesh.face(h))[(h.0 % 3) as usize];
            let b = increments(mesh.face(t))[(t.0 % 3) as usize];
            // Both run along the same edge in opposite directions.
            edge_mismatch[e] = a + b;
        }
    }
    let closedness_defect = edge_mismatch
        .as_slice()
        .iter()
        .map(|x| x.abs())
        .fold(0.0, f64::max);

    let mut vertex_values = VertexData::filled(mesh.n_vertices(), 0.0);
    let mut lo = VertexData::filled(mesh.n_vertices(), f64::INFINITY);
    let mut hi = VertexData::filled(mesh.n_vertices(), f64::NEG_INFINITY);
    for f in mesh.faces() {
        for (k, x) in mesh.face_vertices(f).into_iter().enumerate() {
            let val = corner_values[f][k];
            lo[x] = lo[x].min(val);
            hi[x] = hi[x].max(val);
        }
    }
    for x in mesh.vertices() {
        if let Some(h) = mesh.vertex_halfedge(x) {
            vertex_values[x] = corner_values[mesh.face(h)][(h.0 % 3) as usize];
        }
    }
    let max_vertex_jump = mesh
        .vertices()
        .filter(|&x| !mesh.is_unreferenced(x))
        .map(|x| hi[x] - lo[x])
        .fold(0.0, f64::max);
    Ok(CrConjugate {
        face_corner_values: corner_values,
        vertex_values,
        edge_mismatch,
        closedness_defect,
        max_vertex_jump,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::edge_cot_weights;
    use crate::shapes::{self, DiscreteCatenoid};
    use crate::test_util;

    /// (L u)_p with the PSD cotangent Laplacian, L_pq = −½(cot α + cot β).
    fn laplacian(mesh: &SurfaceMesh, pos: &Positions, u: &VertexData<f64>) -> VertexData<f64> {
        let w = edge_cot_weights(mesh, pos);
        let mut out = VertexData::filled(mesh.n_vertices(), 0.0);
        for e in mesh.edges() {
            let [a, b] = mesh.edge_vertices(e);
            let d = w[e] * (u[a] - u[b]);
            out[a] += d;
            out[b] -= d;
        }
        out
    }

    fn midpoint(mesh: &SurfaceMesh, pos: &Positions, e: crate::mesh::EdgeId) -> DVec3 {
        let [a, b] = mesh.edge_vertices(e);
        0.5 * (pos[a] + pos[b])
    }

    #[test]
    fn conjugate_of_x_is_y_on_a_jittered_planar_mesh() {
        // ∇x = e_x and J e_x = e_z × e_x = e_y, so x* = y + c at the midpoints (eq. 2.12).
        let (m, p) = test_util::grid(9, 7, 0.3, 0.0, 17);
        let u = p.map(|x| x.x);
        let c = conjugate_p1(&m, &p, &u).unwrap();
        assert!(c.closedness_defect < 1e-13, "{}", c.closedness_defect);
        let offset =
            c.edge_values[crate::mesh::EdgeId(0)] - midpoint(&m, &p, crate::mesh::EdgeId(0)).y;
        for e in m.edges() {
            let expected = midpoint(&m, &p, e).y + offset;
            assert!((c.edge_values[e] - expected).abs() < 1e-13, "{e}");
            assert!(c.edge_jumps[e].abs() < 1e-13);
        }
        assert!(c.boundary_periods[0].abs() < 1e-13);
    }

    #[test]
    fn circulation_is_minus_the_laplacian() {
        // Proposition 35: the circulation of du* around p is −(L u)_p, for any u.
        let (m, p) = test_util::torus(8, 6, 0.08, 21);
        let mut rng = test_util::Rng(5);
        let u = VertexData::from_vec((0..m.n_vertices()).map(|_| rng.next_f64()).collect());
        let c = conjugate_p1(&m, &p, &u).unwrap();
        let lu = laplacian(&m, &p, &u);
        for v in m.vertices() {
            assert!(
                (c.vertex_circulation[v] + lu[v]).abs() < 1e-13,
                "{v}: circulation {} vs -(Lu) {}",
                c.vertex_circulation[v],
                -lu[v]
            );
        }
        let worst = lu.as_slice().iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!((c.closedness_defect - worst).abs() < 1e-13);
        assert!(c.closedness_defect > 1e-2, "random u is not harmonic");
    }

    #[test]
    fn conjugating_twice_gives_minus_u() {
        // Theorem 37.3 for a harmonic u on an irregular planar mesh: u = 2x − 3y + 1.
        let (m, p) = test_util::grid(8, 8, 0.35, 0.0, 3);
        let u = p.map(|x| 2.0 * x.x - 3.0 * x.y + 1.0);
        let star = conjugate_p1(&m, &p, &u).unwrap();
        let back = conjugate_cr(&m, &p, &star.face_midpoint_values).unwrap();
        assert!(back.closedness_defect < 1e-13, "u* is harmonic in S*_h");
        assert!(back.max_vertex_jump < 1e-12);
        let c = back.vertex_values[crate::mesh::VertexId(0)] + u[crate::mesh::VertexId(0)];
        for v in m.vertices() {
            assert!((back.vertex_values[v] + u[v] - c).abs() < 1e-12, "{v}");
        }
    }

    #[test]
    fn discrete_catenoid_conjugate_has_the_helicoid_period() {
        // The identity of a discrete minimal surface is harmonic (Polthier Cor. 52, Thm. 60):
        // x, y, z have conjugates; only z has a period around the neck, the vertical
        // translation of the conjugate helicoid piece.
        let shape = shapes::discrete_catenoid(&DiscreteCatenoid {
            k: 16,
            delta: 0.2,
            r: 1.0,
            z0: -0.6,
            rows: 6,
            ..DiscreteCatenoid::default()
        })
        .unwrap();
        let (m, p) = (&shape.mesh, &shape.positions);
        let mut periods = Vec::new();
        for axis in 0..3 {
            let u = p.map(|x| x[axis]);
            let c = conjugate_p1(m, p, &u).unwrap();
            assert!(
                c.closedness_defect < 1e-12,
                "axis {axis}: {}",
                c.closedness_defect
            );
            assert_eq!(c.boundary_periods.len(), 2);
            // The two loops' periods cancel (no interior source).
            assert!((c.boundary_periods[0] + c.boundary_periods[1]).abs() < 1e-12);
            periods.push(c.boundary_periods[0].abs());
            // u** = −u up to a constant, even across the cut.
            let back = conjugate_cr(m, p, &c.face_midpoint_values).unwrap();
            assert!(back.closedness_defect < 1e-12);
            let k = back.vertex_values[crate::mesh::VertexId(0)] + u[crate::mesh::VertexId(0)];
            for v in m.vertices() {
                assert!(
                    (back.vertex_values[v] + u[v] - k).abs() < 1e-11,
                    "axis {axis} {v}"
                );
            }
        }
        assert!(periods[0] < 1e-12 && periods[1] < 1e-12, "{periods:?}");
        assert!(
            periods[2] > 1.0,
            "z has a period around the neck: {periods:?}"
        );
        // The jump across the cut equals the period.
        let z = p.map(|x| x.z);
        let c = conjugate_p1(m, p, &z).unwrap();
        let max_jump = c
            .edge_jumps
            .as_slice()
            .iter()
            .map(|j| j.abs())
            .fold(0.0, f64::max);
        assert!(
            (max_jump - periods[2]).abs() < 1e-11,
            "{max_jump} vs {}",
            periods[2]
        );
    }

    #[test]
    fn conjugate_triangles_are_congruent_to_the_originals() {
        // Theorem 60.4: on each triangle the conjugate map is a rotation by π/2.
        let shape = shapes::discrete_catenoid(&DiscreteCatenoid::default()).unwrap();
        let (m, p) = (&shape.mesh, &shape.positions);
        let star: Vec<P1Conjugate> = (0..3)
            .map(|axis| conjugate_p1(m, p, &p.map(|x| x[axis])).unwrap())
            .collect();
        for f in m.faces() {
            let image: [DVec3; 3] = std::array::from_fn(|k| {
                DVec3::new(
                    star[0].face_midpoint_values[f][k],
                    star[1].face_midpoint_values[f][k],
                    star[2].face_midpoint_values[f][k],
                )
            });
            let c = m.face_vertices(f).map(|v| p[v]);
            let mids: [DVec3; 3] = std::array::from_fn(|k| 0.5 * (c[k] + c[(k + 1) % 3]));
            for k in 0..3 {
                let a = (image[(k + 1) % 3] - image[k]).length();
                let b = (mids[(k + 1) % 3] - mids[k]).length();
                assert!((a - b).abs() < 1e-12, "{f}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let (m, p) = test_util::grid(2, 2, 0.0, 0.0, 1);
        let short = VertexData::filled(3, 0.0);
        assert!(matches!(
            conjugate_p1(&m, &p, &short),
            Err(HarmonicError::DimensionMismatch { .. })
        ));
        let mut nan = VertexData::filled(m.n_vertices(), 0.0);
        nan[crate::mesh::VertexId(4)] = f64::NAN;
        assert_eq!(
            conjugate_p1(&m, &p, &nan).unwrap_err(),
            HarmonicError::NonFinite {
                what: "vertex values",
                index: 4
            }
        );
        let mut flat = p.clone();
        flat[crate::mesh::VertexId(1)] = flat[crate::mesh::VertexId(0)];
        let u = VertexData::filled(m.n_vertices(), 1.0);
        assert!(matches!(
            conjugate_p1(&m, &flat, &u),
            Err(HarmonicError::DegenerateFace { .. })
        ));
    }
}
