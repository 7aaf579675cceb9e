//! Errors raised while building or checking the combinatorics of a simplicial surface.

use super::ids::{FaceId, VertexId};

/// Why a list of triangles is not a simplicial surface in the sense of Polthier's Definition 10.
///
/// Variants that concern a face carry its [`FaceId`], its index in the input list, so a reader can
/// map it back to a line of the file it came from.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A face refers to a vertex index that does not exist.
    #[error("{face} refers to vertex {vertex}, but the mesh has only {n_vertices} vertices")]
    VertexOutOfRange {
        /// The offending face.
        face: FaceId,
        /// The index it used.
        vertex: u64,
        /// The number of vertices.
        n_vertices: usize,
    },
    /// A face uses the same vertex twice, so it is not a 2-simplex.
    #[error("{face} repeats {vertex}")]
    RepeatedVertex {
        /// The offending face.
        face: FaceId,
        /// The repeated vertex.
        vertex: VertexId,
    },
    /// Two faces have the same three vertices.
    #[error("{face} has the same vertices as {first}")]
    DuplicateFace {
        /// The later of the two faces.
        face: FaceId,
        /// The earlier face.
        first: FaceId,
    },
    /// An edge lies in more than two triangles.
    #[error("non-manifold edge ({}, {}): it lies in {} faces ({})", .vertices[0].0, .vertices[1].0, .faces.len(), list_faces(.faces))]
    NonManifoldEdge {
        /// The edge's endpoints.
        vertices: [VertexId; 2],
        /// Every face containing it.
        faces: Vec<FaceId>,
    },
    /// The star of a vertex is not a single disk or half-disk (e.g. two cones touching at their tips).
    #[error("non-manifold {vertex}: its star consists of {fans} separate fans of triangles, not one disk or half-disk")]
    NonManifoldVertex {
        /// The offending vertex.
        vertex: VertexId,
        /// How many edge-connected fans of triangles meet there.
        fans: usize,
    },
    /// Two faces sharing an edge traverse it in the same direction.
    #[error("inconsistent orientation across edge ({}, {}): {} and {} both run from vertex {} to vertex {} (orient the faces to repair)", .vertices[0].0, .vertices[1].0, .faces[0], .faces[1], .vertices[0].0, .vertices[1].0)]
    InconsistentOrientation {
        /// The edge, in the direction both faces traverse it.
        vertices: [VertexId; 2],
        /// The two faces.
        faces: [FaceId; 2],
    },
    /// No choice of face orientations is coherent (e.g. a Möbius strip).
    #[error("the surface is not orientable: orienting outwards from {start} forces both orientations on edge ({}, {})", .vertices[0].0, .vertices[1].0)]
    NonOrientable {
        /// Edge at which the contradiction appeared.
        vertices: [VertexId; 2],
        /// The face the orientation was propagated from.
        start: FaceId,
    },
    /// More elements than the 32-bit ids can address.
    #[error("too many {what}: {count} (at most {} are supported)", u32::MAX - 1)]
    TooLarge {
        /// Which element kind overflowed.
        what: &'static str,
        /// How many there were.
        count: usize,
    },
}

fn list_faces(faces: &[FaceId]) -> String {
    faces
        .iter()
        .map(|f| f.0.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

impl MeshError {
    /// The input face this error is about, if any (used to report a file line).
    pub fn face(&self) -> Option<FaceId> {
        match self {
            MeshError::VertexOutOfRange { face, .. }
            | MeshError::RepeatedVertex { face, .. }
            | MeshError::DuplicateFace { face, .. } => Some(*face),
            MeshError::NonManifoldEdge { faces, .. } => faces.last().copied(),
            MeshError::InconsistentOrientation { faces, .. } => Some(faces[1]),
            _ => None,
        }
    }
}
