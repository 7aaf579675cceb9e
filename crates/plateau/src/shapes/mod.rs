//! Shape generators: meshes made in code, each with exactly known vertex, edge and face counts.
//!
//! Every generator returns a [`Shape`] (connectivity plus positions) or a [`ShapeError`] naming the
//! parameter that is out of range.

use crate::geometry::{DVec3, Positions};
use crate::mesh::{MeshError, SurfaceMesh};

/// A generated surface: connectivity and embedding.
#[derive(Clone, Debug)]
pub struct Shape {
    /// Connectivity.
    pub mesh: SurfaceMesh,
    /// Vertex positions.
    pub positions: Positions,
}

impl Shape {
    /// Builds a shape from positions and triangles.
    ///
    /// # Errors
    /// [`ShapeError::Mesh`] if the triangles are not a surface (a generator bug, or parameters that
    /// make the combinatorics degenerate).
    pub fn new(positions: Vec<DVec3>, triangles: &[[u32; 3]]) -> Result<Shape, ShapeError> {
        let mesh = SurfaceMesh::from_triangles(positions.len(), triangles)?;
        Ok(Shape {
            mesh,
            positions: Positions::from_vec(positions),
        })
    }
}

/// A generator parameter outside its domain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ShapeError {
    /// A parameter is out of range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as used on the command line.
        name: &'static str,
        /// Its value, printed.
        value: String,
        /// The allowed range.
        reason: &'static str,
    },
    /// The generated triangles are not a simplicial surface.
    #[error(transparent)]
    Mesh(#[from] MeshError),
}
