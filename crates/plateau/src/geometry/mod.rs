//! Geometry of a simplicial surface: an embedding ([`Positions`]) or an intrinsic metric
//! ([`EdgeLengths`]) on top of a [`SurfaceMesh`](crate::mesh::SurfaceMesh).
//!
//! Implements the measurements of Polthier §1.2 and §3.2–3.3: triangle areas (Def. 14), the
//! cotangent area formula (3.7), enclosed volume, the area gradient in its two forms (3.3) and
//! (3.8), and the volume gradient (3.5). Everything is a free function of `(&SurfaceMesh, &Positions)`
//! (or of edge lengths) returning a fresh per-element array, so a Pinkall–Polthier step is "same
//! mesh, new positions".
//!
//! **Cotangents** are computed as `dot / |cross|` of the two edge vectors at a corner. This is
//! accurate for every non-degenerate triangle and gives large finite values for needles and caps;
//! only a triangle with exactly zero area produces `±∞` (or NaN when two of its vertices coincide).
//! [`degenerate_faces`] finds such faces before an operator is assembled.

pub mod intrinsic;
mod measures;
mod quality;
pub mod symmetry;

pub use measures::*;
pub use quality::{
    angle_at, delaunay_flips, edge_opposite_angle_sums, is_delaunay, non_delaunay_edges,
    subdivide_positions, DelaunayFlips, NON_DELAUNAY_TOLERANCE,
};

use crate::mesh::VertexData;
pub use glam::DVec3;

/// The embedding of a surface: one point of R³ per vertex, indexed by [`VertexId`](crate::mesh::VertexId).
pub type Positions = VertexData<DVec3>;

/// An intrinsic metric: one length per edge, indexed by [`EdgeId`](crate::mesh::EdgeId).
pub type EdgeLengths = crate::mesh::EdgeData<f64>;
