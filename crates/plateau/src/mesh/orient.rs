//! Coherent orientation of a list of triangles, before the halfedge structure is built.
//!
//! [`SurfaceMesh::from_triangles`](super::SurfaceMesh::from_triangles) rejects a triangle list in
//! which two faces traverse a shared edge in the same direction. [`orient_triangles`] is the explicit
//! repair: it flips faces, component by component, so that every edge is traversed once in each
//! direction, keeping the orientation of the first face of each component. It fails on a
//! non-orientable surface such as a Möbius strip.

use super::error::MeshError;
use super::ids::{FaceId, Id, VertexId};

/// What [`orient_triangles`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OrientReport {
    /// Faces whose orientation was reversed.
    pub flipped: Vec<FaceId>,
    /// Number of edge-connected components.
    pub components: usize,
    /// Number of distinct (unoriented) edges.
    pub n_edges: usize,
}

/// Reverses the orientation of faces so that neighbouring faces induce opposite directions on
/// every shared edge. The first face of each edge-connected component keeps its orientation.
///
/// # Errors
/// [`MeshError::VertexOutOfRange`], [`MeshError::RepeatedVertex`] and
/// [`MeshError::NonManifoldEdge`] for input that is not a surface at all, and
/// [`MeshError::NonOrientable`] when no coherent orientation exists.
pub fn orient_triangles(
    n_vertices: usize,
    triangles: &mut [[u32; 3]],
) -> Result<OrientReport, MeshError> {
    for (f, t) in triangles.iter().enumerate() {
        for &v in t {
            if v as usize >= n_vertices {
                return Err(MeshError::VertexOutOfRange {
                    face: FaceId::new(f),
                    vertex: v as u64,
                    n_vertices,
                });
            }
        }
        if t[0] == t[1] || t[0] == t[2] || t[1] == t[2] {
            let v = if t[0] == t[1] || t[0] == t[2] {
                t[0]
            } else {
                t[1]
            };
            return Err(MeshError::RepeatedVertex {
                face: FaceId::new(f),
                vertex: VertexId(v),
            });
        }
    }
    // Unoriented edges by sorting (min, max, face, forward?) records.
    let mut recs: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            recs.push((a.min(b), a.max(b), f as u32));
        }
    }
    recs.sort_unstable();
    // Face adjacency: for each face, its neighbours across each edge.
    let mut nbr: Vec<[u32; 3]> = vec![[u32::MAX; 3]; triangles.len()];
    let mut n_edges = 0;
    let slot = |t: &[u32; 3], a: u32, b: u32| -> usize {
        (0..3)
            .find(|&k| {
                let (x, y) = (t[k], t[(k + 1) % 3]);
                (x.min(y), x.max(y)) == (a, b)
            })
            .unwrap_or(0)
    };
    let mut i = 0;
    while i < recs.len() {
        let mut j = i + 1;
        while j < recs.len() && (recs[j].0, recs[j].1) == (recs[i].0, recs[i].1) {
            j += 1;
        }
        n_edges += 1;
        if j - i > 2 {
            return Err(MeshError::NonManifoldEdge {
                vertices: [VertexId(recs[i].0), VertexId(recs[i].1)],
                faces: recs[i..j].iter().map(|r| FaceId(r.2)).collect(),
            });
        }
        if j - i == 2 {
            let (a, b, f, g) = (recs[i].0, recs[i].1, recs[i].2, recs[i + 1].2);
            nbr[f as usize][slot(&triangles[f as usize], a, b)] = g;
            nbr[g as usize][slot(&triangles[g as usize], a, b)] = f;
        }
        i = j;
    }
    drop(recs);

    // Breadth-first propagation of orientation.
    let traverses = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut state = vec![0u8; triangles.len()]; // 0 unvisited, 1 visited
    let mut flipped = Vec::new();
    let mut components = 0;
    let mut queue = std::collections::VecDeque::new();
    for f0 in 0..triangles.len() {
        if state[f0] != 0 {
            continue;
        }
        components += 1;
        state[f0] = 1;
        queue.push_back(f0);
        while let Some(f) = queue.pop_front() {
            let t = triangles[f];
            for k in 0..3 {
                let g = nbr[f][k];
                if g == u32::MAX {
                    continue;
                }
                let g = g as usize;
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let same_direction = traverses(&triangles[g], a, b);
                if state[g] == 0 {
                    if same_direction {
                        triangles[g].swap(1, 2);
                        flipped.push(FaceId::new(g));
                    }
                    state[g] = 1;
                    queue.push_back(g);
                } else if same_direction {
                    return Err(MeshError::NonOrientable {
                        vertices: [VertexId(a.min(b)), VertexId(a.max(b))],
                        start: FaceId::new(f0),
                    });
                }
            }
        }
    }
    flipped.sort_unstable();
    Ok(OrientReport {
        flipped,
        components,
        n_edges,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::SurfaceMesh;

    #[test]
    fn flips_a_face_of_a_square() {
        let mut t = vec![[0, 1, 2], [0, 3, 2]];
        assert!(matches!(
            SurfaceMesh::from_triangles(4, &t),
            Err(MeshError::InconsistentOrientation { .. })
        ));
        let r = orient_triangles(4, &mut t).unwrap();
        assert_eq!(r.flipped, vec![FaceId(1)]);
        assert_eq!(r.n_edges, 5);
        assert!(SurfaceMesh::from_triangles(4, &t).is_ok());
    }

    #[test]
    fn mobius_strip_is_not_orientable() {
        // A strip of 5 quads (10 triangles) closed with a half twist.
        let n = 5u32;
        let mut t = Vec::new();
        for i in 0..n {
            let (a, b) = (i, i + n);
            let (c, d) = if i + 1 < n {
                (i + 1, i + 1 + n)
            } else {
                (n, 0)
            };
            t.push([a, c, b]);
            t.push([b, c, d]);
        }
        let err = orient_triangles(2 * n as usize, &mut t).unwrap_err();
        assert!(matches!(err, MeshError::NonOrientable { .. }), "{err}");
    }
}
