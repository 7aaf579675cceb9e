//! The intrinsic Delaunay cotangent Laplacian of Bobenko and Springborn (2007, *A discrete
//! Laplace–Beltrami operator for simplicial surfaces*): flip edges of the intrinsic metric (edge
//! lengths only, Polthier §1.2) until every interior edge is locally Delaunay,
//! $\cot\alpha + \cot\beta \ge 0$, then assemble the cotangent matrix of Polthier's Theorem 20 on
//! that intrinsic triangulation.
//!
//! An intrinsic triangulation is in general a Δ-complex: after flips two edges may join the same
//! two vertices and a triangle may have repeated vertices, so it is kept here in its own small
//! mutable halfedge arrays (next, twin, tail vertex, edge, edge length) rather than in a
//! [`SurfaceMesh`]. Parallel edges are summed into one matrix entry, and loop edges (both ends at
//! one vertex) contribute nothing, since $u_i - u_i = 0$.

use super::assembly::{csc_from_entries, IntrinsicTriangle};
use super::{Csc, FemError};
use crate::geometry::EdgeLengths;
use crate::mesh::{Id, SurfaceMesh, VertexData};

const NONE: u32 = u32::MAX;

/// Flip an edge when $\cot\alpha+\cot\beta$ is below minus this (absolute, cotangents are
/// dimensionless); keeps round-off from flipping the diagonals of a regular grid back and forth.
const DELAUNAY_TOL: f64 = 1e-12;

/// The result of [`intrinsic_delaunay_laplacian`].
#[derive(Clone, Debug)]
pub struct IntrinsicDelaunay {
    /// The cotangent stiffness matrix of the intrinsic Delaunay triangulation. Shape |V|×|V|,
    /// indexed by the input mesh's vertices, symmetric positive semidefinite, $L\mathbf 1 = 0$.
    /// Its pattern is that of the intrinsic triangulation, which may differ from the mesh's.
    pub stiffness: Csc,
    /// Barycentric lumped mass of the intrinsic triangulation (|T|/3 per corner). Shape |V|.
    pub lumped_mass: VertexData<f64>,
    /// Number of edge flips performed.
    pub flips: usize,
}

/// A mutable Δ-complex: halfedges in triples forming triangles.
struct Intrinsic {
    next: Vec<u32>,
    twin: Vec<u32>,
    tail: Vec<u32>,
    edge: Vec<u32>,
    edge_he: Vec<u32>,
    len: Vec<f64>,
}

impl Intrinsic {
    fn new(mesh: &SurfaceMesh, lengths: &EdgeLengths) -> Self {
        let nh = mesh.n_halfedges();
        let mut s = Self {
            next: Vec::with_capacity(nh),
            twin: Vec::with_capacity(nh),
            tail: Vec::with_capacity(nh),
            edge: Vec::with_capacity(nh),
            edge_he: mesh.edges().map(|e| mesh.edge_halfedge(e).0).collect(),
            len: lengths.as_slice().to_vec(),
        };
        for h in mesh.halfedges() {
            s.next.push(mesh.next(h).0);
            s.twin.push(mesh.twin(h).map_or(NONE, |t| t.0));
            s.tail.push(mesh.tail(h).0);
            s.edge.push(mesh.edge(h).0);
        }
        s
    }

    #[inline]
    fn l(&self, h: u32) -> f64 {
        self.len[self.edge[h as usize] as usize]
    }

    #[inline]
    fn nx(&self, h: u32) -> u32 {
        self.next[h as usize]
    }

    /// The triangle of `h` with its lengths ordered as halfedges `h, next, next²`.
    fn triangle(&self, h: u32) -> Result<IntrinsicTriangle, FemError> {
        let (a, b) = (self.nx(h), self.nx(self.nx(h)));
        // Report faces by their lowest halfedge, which is 3f + k for an unflipped face f.
        let f = (h.min(a).min(b) / 3) as usize;
        IntrinsicTriangle::new([self.l(h), self.l(a), self.l(b)], f)
    }

    /// cot of the angle opposite halfedge `h` in its triangle (at the tail of next²(h)).
    fn cot_opposite(&self, h: u32) -> Result<f64, FemError> {
        // In the ordering [h, next, next²], h is halfedge 0, opposite corner 2.
        Ok(self.triangle(h)?.corner_cot(2))
    }

    /// Whether edge `e` can be flipped: interior, and its two halfedges in different triangles.
    fn flippable(&self, e: usize) -> Option<(u32, u32)> {
        let h = self.edge_he[e];
        let t = self.twin[h as usize];
        if t == NONE {
            return None;
        }
        let (h1, h2) = (self.nx(h), self.nx(self.nx(h)));
        (t != h1 && t != h2).then_some((h, t))
    }

    /// Replaces the diagonal of the quad around edge `e` (halfedges h: i→j, t: j→i) by the other
    /// diagonal k–l, laying the two triangles out in the plane to get its length.
    fn flip(&mut self, h: u32, t: u32) {
        let (h1, h2) = (self.nx(h), self.nx(self.nx(h)));
        let (t1, t2) = (self.nx(t), self.nx(self.nx(t)));
        let l_ij = self.l(h);
        let (l_jk, l_ki) = (self.l(h1), self.l(h2));
        let (l_il, l_lj) = (self.l(t1), self.l(t2));
        // i = (0, 0), j = (l_ij, 0), k above the axis, l below.
        let kx = (l_ij * l_ij + l_ki * l_ki - l_jk * l_jk) / (2.0 * l_ij);
        let ky = (l_ki * l_ki - kx * kx).max(0.0).sqrt();
        let lx = (l_ij * l_ij + l_il * l_il - l_lj * l_lj) / (2.0 * l_ij);
        let ly = -(l_il * l_il - lx * lx).max(0.0).sqrt();
        let new_len = (kx - lx).hypot(ky - ly);
        let (k, l) = (self.tail[h2 as usize], self.tail[t2 as usize]);
        // New triangles (l, k, i) = [h, h2, t1] and (k, l, j) = [t, t2, h1].
        self.next[h as usize] = h2;
        self.next[h2 as usize] = t1;
        self.next[t1 as usize] = h;
        self.next[t as usize] = t2;
        self.next[t2 as usize] = h1;
        self.next[h1 as usize] = t;
        self.tail[h as usize] = l;
        self.tail[t as usize] = k;
        self.len[self.edge[h as usize] as usize] = new_len;
    }
}

/// Intrinsic Delaunay cotangent Laplacian (Bobenko–Springborn): the P1 stiffness matrix of
/// Polthier's Theorem 20, eq. (2.7)–(2.8), $L_{ij} = -\tfrac12\sum(\cot\alpha+\cot\beta)$ summed
/// over the edges joining i and j in the intrinsic Delaunay triangulation of the metric `lengths`.
///
/// Interior edges are flipped (lengths only; the vertex set and the metric are unchanged) until
/// every one satisfies $\cot\alpha+\cot\beta \ge -10^{-12}$. Interior edges then have weight
/// ≥ 0 (off-diagonal entries ≤ 0 in the crate's sign). Boundary edges cannot be flipped and keep
/// their single term $\tfrac12\cot\alpha$, which is negative when the angle opposite a boundary
/// edge is obtuse; on a closed surface, or when no boundary edge faces an obtuse angle, every
/// off-diagonal entry is ≤ 0. On a mesh that is already intrinsically Delaunay no edge flips and
/// the result equals [`p1_stiffness_intrinsic`](super::p1_stiffness_intrinsic). Shape |V|×|V|,
/// symmetric positive semidefinite.
///
/// # Errors
/// [`FemError::DegenerateFace`] if the input metric has a degenerate triangle (mollify it first
/// with [`mollify_edge_lengths`](super::mollify_edge_lengths)), and [`FemError::FlipLimit`] if
/// round-off keeps the flip algorithm from terminating within 100·|E| + 100 flips.
///
/// # Panics
/// If `lengths.len() != mesh.n_edges()`.
#[track_caller]
pub fn intrinsic_delaunay_laplacian(
    mesh: &SurfaceMesh,
    lengths: &EdgeLengths,
) -> Result<IntrinsicDelaunay, FemError> {
    assert_eq!(
        lengths.len(),
        mesh.n_edges(),
        "one length per edge expected"
    );
    let mut tri = Intrinsic::new(mesh, lengths);
    for h in (0..mesh.n_halfedges() as u32).step_by(3) {
        tri.triangle(h)?;
    }
    let n_edges = mesh.n_edges();
    let mut stack: Vec<u32> = (0..n_edges as u32).rev().collect();
    let mut queued = vec![true; n_edges];
    let limit = 100 * n_edges + 100;
    let mut flips = 0;
    while let Some(e) = stack.pop() {
        let e = e as usize;
        queued[e] = false;
        let Some((h, t)) = tri.flippable(e) else {
            continue;
        };
        if tri.cot_opposite(h)? + tri.cot_opposite(t)? >= -DELAUNAY_TOL {
            continue;
        }
        if flips == limit {
            return Err(FemError::FlipLimit { flips });
        }
        let quad = [tri.nx(h), tri.nx(tri.nx(h)), tri.nx(t), tri.nx(tri.nx(t))];
        tri.flip(h, t);
        flips += 1;
        for q in quad {
            let qe = tri.edge[q as usize] as usize;
            if !queued[qe] {
                queued[qe] = true;
                stack.push(qe as u32);
            }
        }
    }

    let n = mesh.n_vertices();
    let mut entries = Vec::with_capacity(n + 4 * tri.next.len());
    for v in 0..n {
        entries.push((v, v, 0.0));
    }
    let mut mass = VertexData::filled(n, 0.0);
    for h in 0..tri.next.len() as u32 {
        let g = tri.triangle(h)?;
        // The corner at the tail of h receives a third of the area once per triangle corner.
        mass[crate::mesh::VertexId::new(tri.tail[h as usize] as usize)] += g.two_area / 6.0;
        let (i, j) = (
            tri.tail[h as usize] as usize,
            tri.tail[tri.nx(h) as usize] as usize,
        );
        if i == j {
            continue;
        }
        let w = 0.5 * g.corner_cot(2);
        entries.extend_from_slice(&[(i, j, -w), (j, i, -w), (i, i, w), (j, j, w)]);
    }
    Ok(IntrinsicDelaunay {
        stiffness: csc_from_entries(n, n, entries),
        lumped_mass: mass,
        flips,
    })
}
