//! PLY reading and writing (to be written).

use super::{MeshBuffers, ParseError};
use crate::geometry::DVec3;
use std::io::Write;

pub(crate) fn read(_bytes: &[u8]) -> Result<MeshBuffers, ParseError> {
    Err(ParseError::msg("PLY reading is not implemented yet"))
}

pub(crate) fn write(
    _w: &mut dyn Write,
    _positions: &[DVec3],
    _triangles: &[[u32; 3]],
    _encoding: super::Encoding,
) -> std::io::Result<()> {
    Ok(())
}
