//! The immutable halfedge connectivity of an oriented simplicial surface.
//!
//! Halfedges are implicit: face `f` owns halfedges `3f`, `3f+1`, `3f+2`, and halfedge `3f+k` runs
//! from corner `k` to corner `k+1 mod 3`. Only the twin of each halfedge, the edge it belongs to, one
//! halfedge per edge and one outgoing halfedge per vertex are stored. Boundary halfedges (an edge
//! with a single face) have no twin. Construction enforces Polthier's Definition 10: every edge lies
//! in one or two triangles and the star of every vertex is a single disk or half-disk.

use super::error::MeshError;
use super::ids::{EdgeId, FaceId, HalfedgeId, Id, VertexId};

const NONE: u32 = u32::MAX;

/// Connectivity of a coherently oriented simplicial surface (Polthier Def. 10), without coordinates.
///
/// Build it with [`SurfaceMesh::from_triangles`]; it never changes afterwards. Positions, edge
/// lengths and every other geometric quantity live outside, in arrays indexed by the typed ids.
#[derive(Clone, Debug)]
pub struct SurfaceMesh {
    n_vertices: u32,
    faces: Vec<[VertexId; 3]>,
    twin: Vec<u32>,
    halfedge_edge: Vec<EdgeId>,
    edge_halfedge: Vec<HalfedgeId>,
    vertex_halfedge: Vec<u32>,
    n_boundary_halfedges: usize,
    n_unreferenced: usize,
}

impl SurfaceMesh {
    /// Builds and validates the connectivity of `n_vertices` vertices and the given triangles.
    ///
    /// Vertices that no triangle references are allowed; they are isolated points, not part of
    /// the surface, and are counted by [`SurfaceMesh::n_unreferenced_vertices`].
    ///
    /// # Errors
    /// [`MeshError`] names the first offending element, in this order of checks: an index out of
    /// range or a repeated vertex in a face; a duplicate face, a non-manifold edge or an edge
    /// traversed twice in the same direction (inconsistent orientation); a non-manifold vertex.
    pub fn from_triangles(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<Self, MeshError> {
        if n_vertices >= NONE as usize {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: n_vertices,
            });
        }
        if triangles.len().saturating_mul(3) >= NONE as usize {
            return Err(MeshError::TooLarge {
                what: "faces",
                count: triangles.len(),
            });
        }
        let nv = n_vertices;
        let nh = 3 * triangles.len();

        // Faces: range and repeated-vertex checks, counting the corners at each vertex on the way
        // (those of `v` in `offset[v + 2]`, so that the fill below can use `offset[v + 1]` as its
        // cursor and leave the row bounds behind).
        let mut offset = vec![0u32; nv + 2];
        for (f, t) in triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= nv {
                    return Err(MeshError::VertexOutOfRange {
                        face: FaceId::new(f),
                        vertex: v as u64,
                        n_vertices: nv,
                    });
                }
            }
            if t[0] == t[1] || t[0] == t[2] {
                return Err(MeshError::RepeatedVertex {
                    face: FaceId::new(f),
                    vertex: VertexId(t[0]),
                });
            }
            if t[1] == t[2] {
                return Err(MeshError::RepeatedVertex {
                    face: FaceId::new(f),
                    vertex: VertexId(t[1]),
                });
            }
            for &v in t {
                offset[v as usize + 2] += 1;
            }
        }
        for i in 3..nv + 2 {
            offset[i] += offset[i - 1];
        }

        // Outgoing halfedges of each vertex in compressed rows, in halfedge order: row `v` is
        // `outgoing[offset[v]..offset[v + 1]]`.
        let mut outgoing = vec![0u32; nh];
        for (f, t) in triangles.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                let cursor = &mut offset[v as usize + 1];
                outgoing[*cursor as usize] = (3 * f + k) as u32;
                *cursor += 1;
            }
        }
        offset.truncate(nv + 1);

        // One pass over the rows finds the twins and checks the edges and the vertex stars, each
        // from the corners at one vertex. The twin of the corner `v -> w` runs `w -> v`; if it
        // exists, it is the halfedge before the corner at `v` whose opposite vertex is `w`, and
        // that corner is the one before `v -> w` counter-clockwise around `v`. The scan flags the
        // two ways the edges can fail: a corner followed by two others (two corners with the same
        // head, an edge traversed twice in one direction) and twins whose faces share their third
        // vertex (a duplicate face). A repeated head with no corner before it leaves two open
        // corners instead, which flags the vertex. Whenever anything is flagged, the edges
        // are checked again halfedge by halfedge so that the first error in the documented order
        // is the one reported. The star check follows the corners counter-clockwise from the
        // outgoing boundary halfedge (or the first corner) and must visit them all.
        let mut twin = vec![0u32; nh]; // each halfedge is in one row, so each entry is written
        let mut vertex_halfedge = Vec::with_capacity(nv);
        let mut n_unreferenced = 0;
        let mut edge_fault = false;
        let mut bad_vertex = None;
        let mut row: Vec<Corner> = Vec::new();
        let mut succ: Vec<u32> = Vec::new();
        for v in 0..nv {
            let hs = &outgoing[offset[v] as usize..offset[v + 1] as usize];
            if hs.is_empty() {
                n_unreferenced += 1;
                vertex_halfedge.push(NONE);
                continue;
            }
            row.clear();
            row.extend(hs.iter().map(|&h| corner(triangles, h)));
            succ.clear();
            succ.resize(row.len(), NONE);
            let mut n_open = 0;
            let mut start = 0;
            for (i, &[he, head, opp]) in row.iter().enumerate() {
                match row.iter().position(|c| c[2] == head) {
                    None => {
                        twin[he as usize] = NONE;
                        n_open += 1;
                        start = i;
                    }
                    Some(m) => {
                        let [he_m, head_m, _] = row[m];
                        twin[he as usize] = prev_raw(he_m);
                        edge_fault |= head_m == opp || succ[m] != NONE;
                        succ[m] = i as u32;
                    }
                }
            }
            if edge_fault {
                break;
            }
            let mut visited = 1;
            let mut i = start;
            loop {
                let j = succ[i];
                if j == NONE || j as usize == start {
                    break;
                }
                i = j as usize;
                visited += 1;
                if visited > row.len() {
                    break;
                }
            }
            if (n_open > 1 || visited != row.len()) && bad_vertex.is_none() {
                bad_vertex = Some(v);
            }
            vertex_halfedge.push(hs[start]);
        }
        if edge_fault || bad_vertex.is_some() {
            let e = first_edge_error(triangles, &offset, &outgoing);
            debug_assert!(e.is_some() || !edge_fault, "the row scan saw an edge error");
            if let Some(e) = e {
                return Err(e);
            }
        }
        if let Some(v) = bad_vertex {
            return Err(MeshError::NonManifoldVertex {
                vertex: VertexId::new(v),
                fans: count_fans(
                    v,
                    &outgoing[offset[v] as usize..offset[v + 1] as usize],
                    &twin,
                ),
            });
        }

        // Edge ids in order of their first halfedge, written over the rows, which are done with.
        let mut edge_of = outgoing;
        let mut edge_halfedge = Vec::with_capacity(nh / 2 + nv);
        let mut n_boundary_halfedges = 0;
        for (h, &t) in twin.iter().enumerate() {
            if t == NONE || (h as u32) < t {
                edge_of[h] = edge_halfedge.len() as u32;
                edge_halfedge.push(HalfedgeId(h as u32));
                n_boundary_halfedges += usize::from(t == NONE);
            } else {
                edge_of[h] = edge_of[t as usize];
            }
        }

        Ok(SurfaceMesh {
            n_vertices: nv as u32,
            faces: triangles.iter().map(|t| t.map(VertexId)).collect(),
            twin,
            halfedge_edge: edge_of.into_iter().map(EdgeId).collect(),
            edge_halfedge,
            vertex_halfedge,
            n_boundary_halfedges,
            n_unreferenced,
        })
    }

    // ----- counts -----

    /// Number of vertices, including unreferenced ones.
    #[inline]
    pub fn n_vertices(&self) -> usize {
        self.n_vertices as usize
    }
    /// Number of edges.
    #[inline]
    pub fn n_edges(&self) -> usize {
        self.edge_halfedge.len()
    }
    /// Number of triangles.
    #[inline]
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }
    /// Number of halfedges, `3 · n_faces`.
    #[inline]
    pub fn n_halfedges(&self) -> usize {
        3 * self.faces.len()
    }
    /// Number of boundary edges.
    #[inline]
    pub fn n_boundary_edges(&self) -> usize {
        self.n_boundary_halfedges
    }
    /// Number of vertices that no triangle uses.
    #[inline]
    pub fn n_unreferenced_vertices(&self) -> usize {
        self.n_unreferenced
    }

    /// All vertex ids.
    pub fn vertices(&self) -> impl ExactSizeIterator<Item = VertexId> {
        (0..self.n_vertices).map(VertexId)
    }
    /// All edge ids.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = EdgeId> {
        (0..self.n_edges() as u32).map(EdgeId)
    }
    /// All face ids.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = FaceId> {
        (0..self.n_faces() as u32).map(FaceId)
    }
    /// All halfedge ids.
    pub fn halfedges(&self) -> impl ExactSizeIterator<Item = HalfedgeId> {
        (0..self.n_halfedges() as u32).map(HalfedgeId)
    }

    // ----- faces -----

    /// The three corners of `f` in counter-clockwise order.
    #[inline]
    pub fn face_vertices(&self, f: FaceId) -> [VertexId; 3] {
        self.faces[f.idx()]
    }
    /// The triangles as vertex-index triples, in face order.
    pub fn triangles(&self) -> &[[VertexId; 3]] {
        &self.faces
    }
    /// The three halfedges of `f`; halfedge `k` runs from corner `k` to corner `k+1`.
    #[inline]
    pub fn face_halfedges(&self, f: FaceId) -> [HalfedgeId; 3] {
        let b = 3 * f.0;
        [HalfedgeId(b), HalfedgeId(b + 1), HalfedgeId(b + 2)]
    }
    /// The three edges of `f`, edge `k` joining corners `k` and `k+1`.
    #[inline]
    pub fn face_edges(&self, f: FaceId) -> [EdgeId; 3] {
        self.face_halfedges(f).map(|h| self.halfedge_edge[h.idx()])
    }
    /// The faces sharing an edge with `f` (one to three of them).
    pub fn face_neighbors(&self, f: FaceId) -> impl Iterator<Item = FaceId> + '_ {
        self.face_halfedges(f)
            .into_iter()
            .filter_map(|h| self.twin(h).map(|t| self.face(t)))
    }

    // ----- halfedges -----

    /// The face containing `h`.
    #[inline]
    pub fn face(&self, h: HalfedgeId) -> FaceId {
        FaceId(h.0 / 3)
    }
    /// The next halfedge counter-clockwise in the same face.
    #[inline]
    pub fn next(&self, h: HalfedgeId) -> HalfedgeId {
        HalfedgeId(next_raw(h.0))
    }
    /// The previous halfedge in the same face.
    #[inline]
    pub fn prev(&self, h: HalfedgeId) -> HalfedgeId {
        HalfedgeId(prev_raw(h.0))
    }
    /// The oppositely oriented halfedge of the neighbouring face, `None` on the boundary.
    #[inline]
    pub fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        let t = self.twin[h.idx()];
        (t != NONE).then_some(HalfedgeId(t))
    }
    /// The vertex `h` starts at.
    #[inline]
    pub fn tail(&self, h: HalfedgeId) -> VertexId {
        self.faces[(h.0 / 3) as usize][(h.0 % 3) as usize]
    }
    /// The vertex `h` points to.
    #[inline]
    pub fn head(&self, h: HalfedgeId) -> VertexId {
        self.faces[(h.0 / 3) as usize][((h.0 + 1) % 3) as usize]
    }
    /// The corner of `h`'s face opposite to `h`: the vertex of the angle opposite the halfedge.
    #[inline]
    pub fn opposite_vertex(&self, h: HalfedgeId) -> VertexId {
        self.faces[(h.0 / 3) as usize][((h.0 + 2) % 3) as usize]
    }
    /// The edge `h` belongs to.
    #[inline]
    pub fn edge(&self, h: HalfedgeId) -> EdgeId {
        self.halfedge_edge[h.idx()]
    }
    /// Whether `h` lies on the boundary (its edge has a single face).
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfedgeId) -> bool {
        self.twin[h.idx()] == NONE
    }

    // ----- edges -----

    /// The representative halfedge of `e`; for a boundary edge it is the only one.
    #[inline]
    pub fn edge_halfedge(&self, e: EdgeId) -> HalfedgeId {
        self.edge_halfedge[e.idx()]
    }
    /// Both halfedges of `e`; the second is `None` on the boundary.
    #[inline]
    pub fn edge_halfedges(&self, e: EdgeId) -> (HalfedgeId, Option<HalfedgeId>) {
        let h = self.edge_halfedge(e);
        (h, self.twin(h))
    }
    /// Endpoints of `e` as tail and head of its representative halfedge.
    #[inline]
    pub fn edge_vertices(&self, e: EdgeId) -> [VertexId; 2] {
        let h = self.edge_halfedge(e);
        [self.tail(h), self.head(h)]
    }
    /// The one or two faces containing `e`.
    #[inline]
    pub fn edge_faces(&self, e: EdgeId) -> (FaceId, Option<FaceId>) {
        let (h, t) = self.edge_halfedges(e);
        (self.face(h), t.map(|t| self.face(t)))
    }
    /// The vertices opposite `e` in its one or two faces (the link of the edge).
    #[inline]
    pub fn edge_opposite_vertices(&self, e: EdgeId) -> (VertexId, Option<VertexId>) {
        let (h, t) = self.edge_halfedges(e);
        (self.opposite_vertex(h), t.map(|t| self.opposite_vertex(t)))
    }
    /// Whether `e` has a single face.
    #[inline]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        self.is_boundary_halfedge(self.edge_halfedge(e))
    }
    /// The edge joining `a` and `b`, if there is one.
    pub fn find_edge(&self, a: VertexId, b: VertexId) -> Option<EdgeId> {
        self.outgoing(a)
            .find(|&h| self.head(h) == b)
            .or_else(|| self.outgoing(b).find(|&h| self.head(h) == a))
            .map(|h| self.edge(h))
    }

    // ----- vertices -----

    /// The outgoing halfedge where rotation around `v` starts: on the boundary, the outgoing boundary
    /// halfedge; `None` for an unreferenced vertex.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> Option<HalfedgeId> {
        let h = self.vertex_halfedge[v.idx()];
        (h != NONE).then_some(HalfedgeId(h))
    }
    /// Whether `v` lies on the boundary. Unreferenced vertices are not boundary vertices.
    #[inline]
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        let h = self.vertex_halfedge[v.idx()];
        h != NONE && self.twin[h as usize] == NONE
    }
    /// Whether no triangle uses `v`.
    #[inline]
    pub fn is_unreferenced(&self, v: VertexId) -> bool {
        self.vertex_halfedge[v.idx()] == NONE
    }
    /// Outgoing halfedges of `v` in counter-clockwise order, one per face corner at `v`.
    #[inline]
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_> {
        let start = self.vertex_halfedge[v.idx()];
        Outgoing {
            mesh: self,
            start,
            current: start,
        }
    }
    /// The faces around `v` in counter-clockwise order.
    pub fn vertex_faces(&self, v: VertexId) -> impl Iterator<Item = FaceId> + '_ {
        self.outgoing(v).map(|h| self.face(h))
    }
    /// Number of edges at `v` (its valence).
    pub fn valence(&self, v: VertexId) -> usize {
        let corners = self.outgoing(v).count();
        corners + usize::from(self.is_boundary_vertex(v))
    }
    /// The neighbours of `v` in counter-clockwise order (the vertices of its link).
    pub fn vertex_neighbors(&self, v: VertexId) -> Vec<VertexId> {
        self.link(v).vertices
    }
    /// The edges at `v`, in the order of [`SurfaceMesh::vertex_neighbors`].
    pub fn vertex_edges(&self, v: VertexId) -> Vec<EdgeId> {
        let mut out: Vec<EdgeId> = self.outgoing(v).map(|h| self.edge(h)).collect();
        if self.is_boundary_vertex(v) {
            if let Some(last) = self.outgoing(v).last() {
                out.push(self.edge(self.prev(last)));
            }
        }
        out
    }

    // ----- stars and links (Definition 9) -----

    /// The closed star of `v` (Polthier Def. 9): the faces containing `v` and all their edges and vertices.
    pub fn star(&self, v: VertexId) -> Star {
        let link = self.link(v);
        let faces: Vec<FaceId> = self.vertex_faces(v).collect();
        let mut edges = self.vertex_edges(v);
        edges.extend_from_slice(&link.edges);
        let mut vertices = vec![v];
        vertices.extend_from_slice(&link.vertices);
        Star {
            faces,
            edges,
            vertices,
        }
    }

    /// The link of `v` (Polthier Def. 9): the simplices of its star disjoint from `v`, in
    /// counter-clockwise order. A cycle for an interior vertex, a path for a boundary vertex.
    pub fn link(&self, v: VertexId) -> Link {
        let mut vertices = Vec::new();
        let mut edges = Vec::new();
        let mut last = None;
        for h in self.outgoing(v) {
            vertices.push(self.head(h));
            edges.push(self.edge(self.next(h)));
            last = Some(h);
        }
        let closed = !self.is_boundary_vertex(v);
        if let (false, Some(h)) = (closed, last) {
            vertices.push(self.opposite_vertex(h));
        }
        Link {
            vertices,
            edges,
            closed: closed && last.is_some(),
        }
    }

    /// The closed star of the edge `e` (Polthier Def. 9): its one or two faces with their edges and vertices.
    pub fn star_edge(&self, e: EdgeId) -> Star {
        let (f0, f1) = self.edge_faces(e);
        let mut faces = vec![f0];
        faces.extend(f1);
        let mut edges = vec![e];
        let mut vertices = self.edge_vertices(e).to_vec();
        for &f in &faces {
            edges.extend(self.face_edges(f).into_iter().filter(|&x| x != e));
        }
        let (o0, o1) = self.edge_opposite_vertices(e);
        vertices.push(o0);
        vertices.extend(o1);
        Star {
            faces,
            edges,
            vertices,
        }
    }

    /// The link of the edge `e` (Polthier Def. 9): the one or two vertices opposite it.
    pub fn link_edge(&self, e: EdgeId) -> Link {
        let (o0, o1) = self.edge_opposite_vertices(e);
        let mut vertices = vec![o0];
        vertices.extend(o1);
        Link {
            vertices,
            edges: Vec::new(),
            closed: false,
        }
    }

    // ----- boundary -----

    /// The boundary loops, each as its halfedges in cyclic order with the surface on their left.
    pub fn boundary_loops(&self) -> Vec<BoundaryLoop> {
        let mut seen = vec![false; self.n_halfedges()];
        let mut loops = Vec::new();
        for h in self.halfedges() {
            if !self.is_boundary_halfedge(h) || seen[h.idx()] {
                continue;
            }
            let mut halfedges = Vec::new();
            let mut c = h;
            while !seen[c.idx()] {
                seen[c.idx()] = true;
                halfedges.push(c);
                // The next boundary halfedge starts where `c` ends and is that vertex's outgoing
                // boundary halfedge, unique on a manifold surface.
                c = HalfedgeId(self.vertex_halfedge[self.head(c).idx()]);
            }
            loops.push(BoundaryLoop { halfedges });
        }
        loops
    }

    /// Whether the surface has no boundary edge.
    pub fn is_closed(&self) -> bool {
        self.n_boundary_halfedges == 0
    }

    // ----- topology -----

    /// Number of vertices used by some triangle.
    pub fn n_referenced_vertices(&self) -> usize {
        self.n_vertices() - self.n_unreferenced
    }

    /// Euler characteristic χ = V − E + F, counting only referenced vertices.
    pub fn euler_characteristic(&self) -> i64 {
        self.n_referenced_vertices() as i64 - self.n_edges() as i64 + self.n_faces() as i64
    }

    /// The edge-connected components of the surface.
    pub fn components(&self) -> Components {
        let mut face = vec![NONE; self.n_faces()];
        let mut count = 0u32;
        let mut stack = Vec::new();
        for f0 in 0..self.n_faces() {
            if face[f0] != NONE {
                continue;
            }
            face[f0] = count;
            stack.push(FaceId::new(f0));
            while let Some(f) = stack.pop() {
                for g in self.face_neighbors(f) {
                    if face[g.idx()] == NONE {
                        face[g.idx()] = count;
                        stack.push(g);
                    }
                }
            }
            count += 1;
        }
        let vertex = (0..self.n_vertices())
            .map(|v| {
                let h = self.vertex_halfedge[v];
                if h == NONE {
                    None
                } else {
                    Some(face[(h / 3) as usize])
                }
            })
            .collect();
        Components {
            count: count as usize,
            face,
            vertex,
        }
    }

    /// Genus of each connected component, g = (2 − χ − b)/2 with b boundary loops; every
    /// `SurfaceMesh` is oriented, so the formula for orientable surfaces applies.
    pub fn component_genera(&self) -> Vec<i64> {
        let comps = self.components();
        let mut v = vec![0i64; comps.count];
        let mut e = vec![0i64; comps.count];
        let mut f = vec![0i64; comps.count];
        let mut b = vec![0i64; comps.count];
        for c in comps.vertex.iter().flatten() {
            v[*c as usize] += 1;
        }
        for edge in self.edges() {
            e[comps.face[self.face(self.edge_halfedge(edge)).idx()] as usize] += 1;
        }
        for &c in &comps.face {
            f[c as usize] += 1;
        }
        for l in self.boundary_loops() {
            b[comps.face[self.face(l.halfedges[0]).idx()] as usize] += 1;
        }
        (0..comps.count)
            .map(|c| (2 - (v[c] - e[c] + f[c]) - b[c]) / 2)
            .collect()
    }

    /// Total genus: the sum of the genera of the components.
    pub fn genus(&self) -> i64 {
        self.component_genera().iter().sum()
    }
}

#[inline]
fn next_raw(h: u32) -> u32 {
    if h % 3 == 2 {
        h - 2
    } else {
        h + 1
    }
}

#[inline]
fn prev_raw(h: u32) -> u32 {
    if h % 3 == 0 {
        h + 2
    } else {
        h - 1
    }
}

/// A corner of a face: `[halfedge, head, opposite]`, the halfedge leaving the corner's vertex, the
/// vertex it points to and the face's third vertex.
type Corner = [u32; 3];

#[inline]
fn corner(triangles: &[[u32; 3]], h: u32) -> Corner {
    let t = &triangles[(h / 3) as usize];
    match h % 3 {
        0 => [h, t[1], t[2]],
        1 => [h, t[2], t[0]],
        _ => [h, t[0], t[1]],
    }
}

/// The first edge error in halfedge order, with the precedence of the checks documented on
/// [`SurfaceMesh::from_triangles`]: a non-manifold edge, then a duplicate face, then an edge
/// traversed twice in the same direction. `None` if the edges are fine.
fn first_edge_error(triangles: &[[u32; 3]], offset: &[u32], outgoing: &[u32]) -> Option<MeshError> {
    let head = |h: u32| corner(triangles, h)[1];
    let opposite = |h: u32| corner(triangles, h)[2];
    let row = |v: u32| &outgoing[offset[v as usize] as usize..offset[v as usize + 1] as usize];
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let h = (3 * f + k) as u32;
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let same: Vec<u32> = row(a)
                .iter()
                .copied()
                .filter(|&g| head(g) == b && g != h)
                .collect();
            let opp: Vec<u32> = row(b).iter().copied().filter(|&g| head(g) == a).collect();
            if same.len() + opp.len() + 1 > 2 {
                let mut faces: Vec<FaceId> = same
                    .iter()
                    .chain(&opp)
                    .chain(std::iter::once(&h))
                    .map(|&g| FaceId(g / 3))
                    .collect();
                faces.sort_unstable();
                return Some(MeshError::NonManifoldEdge {
                    vertices: [VertexId(a.min(b)), VertexId(a.max(b))],
                    faces,
                });
            }
            let other = same.first().or(opp.first()).copied();
            if let Some(g) = other.filter(|&g| opposite(g) == opposite(h)) {
                let (f0, f1) = ((g / 3).min(h / 3), (g / 3).max(h / 3));
                return Some(MeshError::DuplicateFace {
                    face: FaceId(f1),
                    first: FaceId(f0),
                });
            }
            if let Some(&g) = same.first() {
                let (f0, f1) = ((g / 3).min(h / 3), (g / 3).max(h / 3));
                return Some(MeshError::InconsistentOrientation {
                    vertices: [VertexId(a), VertexId(b)],
                    faces: [FaceId(f0), FaceId(f1)],
                });
            }
        }
    }
    None
}

/// Number of edge-connected fans of triangles around a vertex, given its outgoing halfedges.
fn count_fans(_v: usize, outgoing: &[u32], twin: &[u32]) -> usize {
    // Union the corners at v that share an edge through v: corner h (v -> w) shares edge (v, u)
    // with the corner twin(prev(h)).
    let n = outgoing.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        let t = twin[prev_raw(outgoing[i]) as usize];
        if t == NONE {
            continue;
        }
        if let Some(j) = outgoing.iter().position(|&h| h == t) {
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            parent[a] = b;
        }
    }
    (0..n).filter(|&i| find(&mut parent, i) == i).count()
}

/// Counter-clockwise iterator over the outgoing halfedges of a vertex.
#[derive(Clone)]
pub struct Outgoing<'a> {
    mesh: &'a SurfaceMesh,
    start: u32,
    current: u32,
}

impl Iterator for Outgoing<'_> {
    type Item = HalfedgeId;
    #[inline]
    fn next(&mut self) -> Option<HalfedgeId> {
        if self.current == NONE {
            return None;
        }
        let h = self.current;
        let t = self.mesh.twin[prev_raw(h) as usize];
        self.current = if t == self.start { NONE } else { t };
        Some(HalfedgeId(h))
    }
}

/// A closed star (Polthier Def. 9): triangles, edges and vertices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Star {
    /// Triangles containing the simplex, counter-clockwise for a vertex star.
    pub faces: Vec<FaceId>,
    /// Every edge of those triangles, each once.
    pub edges: Vec<EdgeId>,
    /// Every vertex of those triangles, each once; the centre (or the edge's endpoints) first.
    pub vertices: Vec<VertexId>,
}

/// A link (Polthier Def. 9): vertices and edges in cyclic order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Link {
    /// Link vertices in counter-clockwise order.
    pub vertices: Vec<VertexId>,
    /// Link edges; edge `k` joins vertex `k` and vertex `k+1` (cyclically if closed).
    pub edges: Vec<EdgeId>,
    /// Whether the link is a cycle (interior vertex) rather than a path (boundary vertex).
    pub closed: bool,
}

/// One boundary loop.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundaryLoop {
    /// Boundary halfedges in cyclic order, the surface on their left.
    pub halfedges: Vec<HalfedgeId>,
}

impl BoundaryLoop {
    /// The loop's vertices in cyclic order (tails of its halfedges).
    pub fn vertices(&self, mesh: &SurfaceMesh) -> Vec<VertexId> {
        self.halfedges.iter().map(|&h| mesh.tail(h)).collect()
    }
    /// Number of edges (equal to the number of vertices).
    pub fn len(&self) -> usize {
        self.halfedges.len()
    }
    /// Always false: a loop has at least three edges.
    pub fn is_empty(&self) -> bool {
        self.halfedges.is_empty()
    }
}

/// Edge-connected components.
#[derive(Clone, Debug)]
pub struct Components {
    /// Number of components.
    pub count: usize,
    /// Component of each face.
    pub face: Vec<u32>,
    /// Component of each vertex; `None` for unreferenced vertices.
    pub vertex: Vec<Option<u32>>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util;

    fn build(n: usize, t: &[[u32; 3]]) -> Result<SurfaceMesh, MeshError> {
        SurfaceMesh::from_triangles(n, t)
    }

    #[test]
    fn tetrahedron_counts_and_links() {
        let (m, _) = test_util::tetrahedron();
        assert_eq!((m.n_vertices(), m.n_edges(), m.n_faces()), (4, 6, 4));
        assert_eq!(m.euler_characteristic(), 2);
        assert_eq!(m.genus(), 0);
        assert!(m.is_closed());
        assert!(m.boundary_loops().is_empty());
        for v in m.vertices() {
            let link = m.link(v);
            assert!(link.closed);
            assert_eq!(link.vertices.len(), 3);
            assert_eq!(link.edges.len(), 3);
            assert_eq!(m.valence(v), 3);
            assert!(!link.vertices.contains(&v));
            // Link edge k joins link vertices k and k+1.
            for k in 0..3 {
                let [a, b] = m.edge_vertices(link.edges[k]);
                let (x, y) = (link.vertices[k], link.vertices[(k + 1) % 3]);
                assert!((a, b) == (x, y) || (a, b) == (y, x));
            }
            let star = m.star(v);
            assert_eq!(star.faces.len(), 3);
            assert_eq!(star.edges.len(), 6);
            assert_eq!(star.vertices.len(), 4);
        }
        for h in m.halfedges() {
            let t = m.twin(h).unwrap();
            assert_eq!(m.twin(t), Some(h));
            assert_eq!((m.tail(t), m.head(t)), (m.head(h), m.tail(h)));
            assert_eq!(m.edge(t), m.edge(h));
            assert_eq!(m.next(m.next(m.next(h))), h);
            assert_eq!(m.prev(m.next(h)), h);
        }
    }

    #[test]
    fn square_boundary_star_and_link() {
        // 3---2
        // | / |
        // 0---1
        let m = build(4, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        assert_eq!((m.n_edges(), m.n_boundary_edges()), (5, 4));
        assert_eq!(m.euler_characteristic(), 1);
        assert_eq!(m.genus(), 0);
        let loops = m.boundary_loops();
        assert_eq!(loops.len(), 1);
        assert_eq!(
            loops[0].vertices(&m),
            vec![VertexId(0), VertexId(1), VertexId(2), VertexId(3)]
        );
        assert!(m.vertices().all(|v| m.is_boundary_vertex(v)));
        // Vertex 0: a half-disk with link path 1 -> 2 -> 3.
        let link = m.link(VertexId(0));
        assert!(!link.closed);
        assert_eq!(link.vertices, vec![VertexId(1), VertexId(2), VertexId(3)]);
        assert_eq!(m.valence(VertexId(0)), 3);
        assert_eq!(m.valence(VertexId(1)), 2);
        // The diagonal is interior; its link is the two opposite corners.
        let d = m.find_edge(VertexId(0), VertexId(2)).unwrap();
        assert!(!m.is_boundary_edge(d));
        let mut opp = m.link_edge(d).vertices;
        opp.sort();
        assert_eq!(opp, vec![VertexId(1), VertexId(3)]);
        assert_eq!(m.star_edge(d).faces.len(), 2);
        assert_eq!(m.star_edge(d).edges.len(), 5);
        let b = m.find_edge(VertexId(0), VertexId(1)).unwrap();
        assert!(m.is_boundary_edge(b));
        assert_eq!(m.edge_faces(b).1, None);
        assert_eq!(m.link_edge(b).vertices, vec![VertexId(2)]);
    }

    #[test]
    fn interior_vertex_of_a_hexagon_fan() {
        let t: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
        let m = build(7, &t).unwrap();
        assert!(!m.is_boundary_vertex(VertexId(0)));
        assert_eq!(m.valence(VertexId(0)), 6);
        let link = m.link(VertexId(0));
        assert!(link.closed);
        assert_eq!(link.vertices, (1..7).map(VertexId).collect::<Vec<_>>());
        assert_eq!(m.boundary_loops()[0].len(), 6);
    }

    #[test]
    fn torus_has_genus_one() {
        let (m, _) = test_util::torus(6, 5, 0.0, 1);
        assert_eq!((m.n_vertices(), m.n_edges(), m.n_faces()), (30, 90, 60));
        assert_eq!(m.euler_characteristic(), 0);
        assert_eq!(m.genus(), 1);
        assert_eq!(m.components().count, 1);
    }

    #[test]
    fn cylinder_has_two_boundary_loops() {
        // A band of 5 quads closed around.
        let n = 5u32;
        let mut t = Vec::new();
        for i in 0..n {
            let (a, b, c, d) = (i, (i + 1) % n, (i + 1) % n + n, i + n);
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
        let m = build(10, &t).unwrap();
        assert_eq!(m.euler_characteristic(), 0);
        assert_eq!(m.genus(), 0);
        let loops = m.boundary_loops();
        assert_eq!(loops.len(), 2);
        assert!(loops.iter().all(|l| l.len() == 5));
    }

    #[test]
    fn components_and_unreferenced_vertices() {
        let m = build(8, &[[0, 1, 2], [3, 4, 5]]).unwrap();
        assert_eq!(m.components().count, 2);
        assert_eq!(m.n_unreferenced_vertices(), 2);
        assert!(m.is_unreferenced(VertexId(7)));
        assert!(!m.is_boundary_vertex(VertexId(7)));
        assert_eq!(m.outgoing(VertexId(7)).count(), 0);
        assert_eq!(m.euler_characteristic(), 2);
        assert_eq!(m.component_genera(), vec![0, 0]);
    }

    #[test]
    fn rejects_index_out_of_range_and_repeated_vertex() {
        assert_eq!(
            build(3, &[[0, 1, 3]]).unwrap_err(),
            MeshError::VertexOutOfRange {
                face: FaceId(0),
                vertex: 3,
                n_vertices: 3
            }
        );
        assert_eq!(
            build(3, &[[0, 1, 2], [2, 1, 1]]).unwrap_err(),
            MeshError::RepeatedVertex {
                face: FaceId(1),
                vertex: VertexId(1)
            }
        );
    }

    #[test]
    fn rejects_duplicate_faces_in_either_orientation() {
        let same = build(4, &[[0, 1, 2], [2, 3, 0], [1, 2, 0]]).unwrap_err();
        assert_eq!(
            same,
            MeshError::DuplicateFace {
                face: FaceId(2),
                first: FaceId(0)
            }
        );
        let flipped = build(3, &[[0, 1, 2], [0, 2, 1]]).unwrap_err();
        assert_eq!(
            flipped,
            MeshError::DuplicateFace {
                face: FaceId(1),
                first: FaceId(0)
            }
        );
    }

    #[test]
    fn rejects_non_manifold_edge() {
        // Three triangles on the edge (0, 1).
        let err = build(5, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap_err();
        assert_eq!(
            err,
            MeshError::NonManifoldEdge {
                vertices: [VertexId(0), VertexId(1)],
                faces: vec![FaceId(0), FaceId(1), FaceId(2)]
            }
        );
        assert!(err.to_string().contains("(0, 1)"), "{err}");
    }

    #[test]
    fn rejects_bowtie_and_touching_cones() {
        // Two triangles sharing only vertex 0.
        let err = build(5, &[[0, 1, 2], [0, 3, 4]]).unwrap_err();
        assert_eq!(
            err,
            MeshError::NonManifoldVertex {
                vertex: VertexId(0),
                fans: 2
            }
        );
        // Two closed cones (tetrahedra) touching at their tip, vertex 0.
        let t = [
            [0, 1, 2],
            [0, 2, 3],
            [0, 3, 1],
            [1, 3, 2],
            [0, 4, 5],
            [0, 5, 6],
            [0, 6, 4],
            [4, 6, 5],
        ];
        let err = build(7, &t).unwrap_err();
        assert_eq!(
            err,
            MeshError::NonManifoldVertex {
                vertex: VertexId(0),
                fans: 2
            }
        );
        assert!(err.to_string().contains("vertex 0"), "{err}");
    }

    #[test]
    fn rejects_inconsistent_orientation() {
        let err = build(4, &[[0, 1, 2], [0, 3, 2]]).unwrap_err();
        assert_eq!(
            err,
            MeshError::InconsistentOrientation {
                vertices: [VertexId(2), VertexId(0)],
                faces: [FaceId(0), FaceId(1)]
            }
        );
    }

    #[test]
    fn empty_mesh_is_valid() {
        let m = build(0, &[]).unwrap();
        assert_eq!(m.n_faces(), 0);
        assert_eq!(m.euler_characteristic(), 0);
    }
}

/// The construction checked against a plain reference implementation.
#[cfg(test)]
mod reference_tests {
    use super::*;
    use proptest::prelude::*;

    /// The straightforward construction: twins by scanning the rows of both endpoints, stars by
    /// rotating through the twin array. The fast path must agree with it on every input.
    fn reference(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<SurfaceMesh, MeshError> {
        if n_vertices >= NONE as usize {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: n_vertices,
            });
        }
        if triangles.len().saturating_mul(3) >= NONE as usize {
            return Err(MeshError::TooLarge {
                what: "faces",
                count: triangles.len(),
            });
        }
        let nv = n_vertices;
        let nh = 3 * triangles.len();

        // Faces: range and repeated-vertex checks.
        let mut faces = Vec::with_capacity(triangles.len());
        for (f, t) in triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= nv {
                    return Err(MeshError::VertexOutOfRange {
                        face: FaceId::new(f),
                        vertex: v as u64,
                        n_vertices: nv,
                    });
                }
            }
            if t[0] == t[1] || t[0] == t[2] {
                return Err(MeshError::RepeatedVertex {
                    face: FaceId::new(f),
                    vertex: VertexId(t[0]),
                });
            }
            if t[1] == t[2] {
                return Err(MeshError::RepeatedVertex {
                    face: FaceId::new(f),
                    vertex: VertexId(t[1]),
                });
            }
            faces.push([VertexId(t[0]), VertexId(t[1]), VertexId(t[2])]);
        }

        // Outgoing halfedges of each vertex in compressed rows, with their heads alongside so the
        // twin search below scans contiguous memory.
        let mut offset = vec![0u32; nv + 1];
        for t in triangles {
            for &v in t {
                offset[v as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            offset[v + 1] += offset[v];
        }
        let mut fill = offset.clone();
        let mut out_he = vec![0u32; nh];
        let mut out_head = vec![0u32; nh];
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let a = t[k] as usize;
                let slot = fill[a] as usize;
                out_he[slot] = (3 * f + k) as u32;
                out_head[slot] = t[(k + 1) % 3];
                fill[a] += 1;
            }
        }
        drop(fill);

        let opposite = |h: u32| -> u32 {
            let (f, k) = ((h / 3) as usize, (h % 3) as usize);
            triangles[f][(k + 2) % 3]
        };

        // Twins, with the edge checks.
        let mut twin = vec![NONE; nh];
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let h = (3 * f + k) as u32;
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let (ra, rb) = (
                    offset[a as usize] as usize..offset[a as usize + 1] as usize,
                    offset[b as usize] as usize..offset[b as usize + 1] as usize,
                );
                let mut same = NONE;
                let mut n_same = 0usize;
                for s in ra.clone() {
                    if out_head[s] == b && out_he[s] != h {
                        n_same += 1;
                        same = out_he[s];
                    }
                }
                let mut opp = NONE;
                let mut n_opp = 0usize;
                for s in rb.clone() {
                    if out_head[s] == a {
                        n_opp += 1;
                        opp = out_he[s];
                    }
                }
                if n_same + n_opp + 1 > 2 {
                    let mut fs: Vec<FaceId> = ra
                        .filter(|&s| out_head[s] == b)
                        .chain(rb.filter(|&s| out_head[s] == a))
                        .map(|s| FaceId(out_he[s] / 3))
                        .collect();
                    fs.sort_unstable();
                    return Err(MeshError::NonManifoldEdge {
                        vertices: [VertexId(a.min(b)), VertexId(a.max(b))],
                        faces: fs,
                    });
                }
                let other = if n_same == 1 { same } else { opp };
                if other != NONE && opposite(other) == opposite(h) {
                    let (f0, f1) = ((other / 3).min(h / 3), (other / 3).max(h / 3));
                    return Err(MeshError::DuplicateFace {
                        face: FaceId(f1),
                        first: FaceId(f0),
                    });
                }
                if n_same == 1 {
                    let (f0, f1) = ((same / 3).min(h / 3), (same / 3).max(h / 3));
                    return Err(MeshError::InconsistentOrientation {
                        vertices: [VertexId(a), VertexId(b)],
                        faces: [FaceId(f0), FaceId(f1)],
                    });
                }
                twin[h as usize] = opp;
            }
        }

        // Edge ids in order of their first halfedge.
        let mut halfedge_edge = vec![EdgeId(NONE); nh];
        let mut edge_halfedge = Vec::with_capacity(nh / 2 + nv);
        let mut n_boundary_halfedges = 0;
        for h in 0..nh {
            let t = twin[h];
            if t == NONE || (h as u32) < t {
                let e = EdgeId(edge_halfedge.len() as u32);
                edge_halfedge.push(HalfedgeId(h as u32));
                halfedge_edge[h] = e;
                if t == NONE {
                    n_boundary_halfedges += 1;
                } else {
                    halfedge_edge[t as usize] = e;
                }
            }
        }

        // One outgoing halfedge per vertex (the boundary one on the boundary), then the check
        // that rotating around it visits every corner: the star is one disk or half-disk.
        let mut vertex_halfedge = vec![NONE; nv];
        let mut n_unreferenced = 0;
        for v in 0..nv {
            let row = offset[v] as usize..offset[v + 1] as usize;
            if row.is_empty() {
                n_unreferenced += 1;
                continue;
            }
            let n_corners = row.len();
            let mut n_open = 0;
            let mut start = out_he[row.start];
            for s in row {
                if twin[out_he[s] as usize] == NONE {
                    n_open += 1;
                    start = out_he[s];
                }
            }
            let mut visited = 1;
            let mut h = start;
            loop {
                let p = prev_raw(h);
                let t = twin[p as usize];
                if t == NONE || t == start {
                    break;
                }
                h = t;
                visited += 1;
                if visited > n_corners {
                    break;
                }
            }
            if n_open > 1 || visited != n_corners {
                let fans = count_fans(
                    v,
                    &out_he[offset[v] as usize..offset[v + 1] as usize],
                    &twin,
                );
                return Err(MeshError::NonManifoldVertex {
                    vertex: VertexId::new(v),
                    fans,
                });
            }
            vertex_halfedge[v] = start;
        }

        Ok(SurfaceMesh {
            n_vertices: nv as u32,
            faces,
            twin,
            halfedge_edge,
            edge_halfedge,
            vertex_halfedge,
            n_boundary_halfedges,
            n_unreferenced,
        })
    }

    #[track_caller]
    fn assert_same(n_vertices: usize, triangles: &[[u32; 3]]) {
        let got = SurfaceMesh::from_triangles(n_vertices, triangles);
        let want = reference(n_vertices, triangles);
        match (got, want) {
            (Ok(g), Ok(w)) => {
                assert_eq!(g.n_vertices, w.n_vertices);
                assert_eq!(g.faces, w.faces);
                assert_eq!(g.twin, w.twin, "twins");
                assert_eq!(g.halfedge_edge, w.halfedge_edge, "halfedge edges");
                assert_eq!(g.edge_halfedge, w.edge_halfedge, "edge halfedges");
                assert_eq!(g.vertex_halfedge, w.vertex_halfedge, "vertex halfedges");
                assert_eq!(g.n_boundary_halfedges, w.n_boundary_halfedges);
                assert_eq!(g.n_unreferenced, w.n_unreferenced);
            }
            (Err(g), Err(w)) => assert_eq!(g, w, "error for {triangles:?}"),
            (g, w) => panic!("{triangles:?}: got {g:?}, want {w:?}"),
        }
    }

    /// The two triangles of every cell of an `n × m` grid, optionally closed into a torus.
    fn grid(n: u32, m: u32, torus: bool) -> (usize, Vec<[u32; 3]>) {
        let (cells_i, cells_j) = if torus { (n, m) } else { (n - 1, m - 1) };
        let id = |i: u32, j: u32| (i % n) * m + j % m;
        let mut tris = Vec::new();
        for i in 0..cells_i {
            for j in 0..cells_j {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
        ((n * m) as usize, tris)
    }

    #[test]
    fn agrees_with_reference_on_grids_and_tori() {
        for n in 3..7 {
            for m in 3..7 {
                let (nv, tris) = grid(n, m, false);
                assert_same(nv, &tris);
                assert_same(nv + 2, &tris);
                let (nv, tris) = grid(n, m, true);
                assert_same(nv, &tris);
            }
        }
    }

    #[test]
    fn agrees_with_reference_on_classic_failures() {
        // Two cones touching at their tips, an edge in three faces, a doubled face in both
        // orientations, a flipped face.
        let bowtie = [
            [0, 1, 2],
            [0, 2, 3],
            [0, 3, 1],
            [0, 4, 5],
            [0, 5, 6],
            [0, 6, 4],
        ];
        assert_same(7, &bowtie);
        assert_same(5, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        assert_same(3, &[[0, 1, 2], [0, 1, 2]]);
        assert_same(3, &[[0, 1, 2], [0, 2, 1]]);
        assert_same(4, &[[0, 1, 2], [0, 1, 3]]);
        assert_same(3, &[[0, 1, 3]]);
        assert_same(3, &[[0, 1, 1]]);
        assert_same(0, &[]);
    }

    proptest! {
        #[test]
        fn agrees_with_reference_on_triangle_soups(
            n_vertices in 1usize..8,
            tris in prop::collection::vec(prop::array::uniform3(0u32..8), 0..14),
        ) {
            assert_same(n_vertices, &tris);
        }

        #[test]
        fn agrees_with_reference_on_simplex_soups(
            tris in (3u32..8).prop_flat_map(|n| {
                let corners = prop::sample::subsequence((0..n).collect::<Vec<_>>(), 3);
                prop::collection::vec((corners, any::<bool>()), 0..14)
            }),
        ) {
            let tris: Vec<[u32; 3]> = tris
                .into_iter()
                .map(|(c, flip)| if flip { [c[0], c[2], c[1]] } else { [c[0], c[1], c[2]] })
                .collect();
            assert_same(8, &tris);
        }

        #[test]
        fn agrees_with_reference_on_damaged_grids(
            n in 3u32..7,
            m in 3u32..7,
            torus in any::<bool>(),
            edits in prop::collection::vec((0usize..64, 0u8..4), 0..6),
        ) {
            let (nv, mut tris) = grid(n, m, torus);
            for (at, kind) in edits {
                if tris.is_empty() {
                    break;
                }
                let f = at % tris.len();
                match kind {
                    0 => {
                        tris.remove(f);
                    }
                    1 => tris[f].swap(1, 2),
                    2 => {
                        let t = tris[f];
                        tris.push(t);
                    }
                    _ => tris.swap(0, f),
                }
            }
            assert_same(nv, &tris);
        }
    }
}
