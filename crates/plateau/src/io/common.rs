//! Pieces shared by the format parsers: collecting faces into [`MeshBuffers`] (triangulating
//! polygons as they arrive), splitting text into numbered lines and tokens, and checked number
//! parsing that rejects non-finite coordinates.

use super::triangulate::{triangulate_polygon, PolygonError};
use super::{MeshBuffers, ParseError};
use crate::geometry::DVec3;

/// Faces as they are read, triangulated into the final buffers.
///
/// A polygon whose corners all refer to vertices already read is triangulated at once; one that
/// refers further ahead (a face before its vertices, which OBJ, PLY and JVX allow) waits until
/// [`Faces::finish`], when every position is known.
#[derive(Default)]
pub(crate) struct Faces {
    triangles: Vec<[u32; 3]>,
    triangle_polygon: Vec<u32>,
    polygon_line: Vec<u32>,
    n_polygons: usize,
    pending_corners: Vec<u32>,
    /// (start in `pending_corners`, number of corners, polygon index).
    pending: Vec<(usize, usize, u32)>,
}

impl Faces {
    /// Room for `n` triangles.
    pub(crate) fn with_capacity(n: usize) -> Self {
        Faces {
            triangles: Vec::with_capacity(n),
            triangle_polygon: Vec::with_capacity(n),
            ..Faces::default()
        }
    }

    fn next_polygon(&mut self, line: Option<usize>) -> Result<u32, ParseError> {
        let p = u32::try_from(self.n_polygons)
            .ok()
            .filter(|&p| p < u32::MAX)
            .ok_or_else(|| err(line, "too many faces (at most 2^32 - 1 are supported)"))?;
        self.n_polygons += 1;
        if let Some(l) = line {
            self.polygon_line.push(u32::try_from(l).unwrap_or(u32::MAX));
        }
        Ok(p)
    }

    /// Adds a triangle without looking at positions; [`super::build`] checks its indices.
    #[inline]
    pub(crate) fn push_triangle(
        &mut self,
        t: [u32; 3],
        line: Option<usize>,
    ) -> Result<(), ParseError> {
        let p = self.next_polygon(line)?;
        self.triangles.push(t);
        self.triangle_polygon.push(p);
        Ok(())
    }

    /// Number of triangles so far.
    pub(crate) fn n_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Adds triangles, one polygon each, from a binary format (no lines).
    pub(crate) fn extend_triangles(
        &mut self,
        tris: impl ExactSizeIterator<Item = [u32; 3]>,
    ) -> Result<(), ParseError> {
        let first = self.n_polygons;
        let end = first
            .checked_add(tris.len())
            .filter(|&e| e < u32::MAX as usize)
            .ok_or_else(|| ParseError::msg("too many faces (at most 2^32 - 1 are supported)"))?;
        self.triangles.extend(tris);
        // Both bounds are below u32::MAX, checked above.
        self.triangle_polygon.extend(first as u32..end as u32);
        self.n_polygons = end;
        Ok(())
    }

    /// The first triangle at or after index `from` satisfying `bad`, with its index.
    pub(crate) fn find_triangle_from(
        &self,
        from: usize,
        bad: impl Fn(&[u32; 3]) -> bool,
    ) -> Option<(usize, [u32; 3])> {
        let tail = self.triangles.get(from..)?;
        tail.iter().position(&bad).map(|k| (from + k, tail[k]))
    }

    /// Adds a polygon read from `line` (for text formats).
    pub(crate) fn push_polygon(
        &mut self,
        positions: &[DVec3],
        corners: &[u32],
        line: Option<usize>,
    ) -> Result<(), ParseError> {
        match corners.len() {
            0..=2 => Err(err(
                line,
                format!(
                    "a face needs at least 3 vertices, this one has {}",
                    corners.len()
                ),
            )),
            3 => self.push_triangle([corners[0], corners[1], corners[2]], line),
            k => {
                let p = self.next_polygon(line)?;
                if corners.iter().all(|&v| (v as usize) < positions.len()) {
                    self.cut(positions, corners, p, line)
                } else {
                    self.pending.push((self.pending_corners.len(), k, p));
                    self.pending_corners.extend_from_slice(corners);
                    Ok(())
                }
            }
        }
    }

    fn cut(
        &mut self,
        positions: &[DVec3],
        corners: &[u32],
        p: u32,
        line: Option<usize>,
    ) -> Result<(), ParseError> {
        let before = self.triangles.len();
        triangulate_polygon(positions, corners, &mut self.triangles).map_err(|e| match e {
            PolygonError::VertexOutOfRange { vertex, n_vertices } => err(
                line,
                format!(
                    "face refers to vertex {vertex} (0-based), but the file has only {n_vertices} vertices"
                ),
            ),
            e => err(line, e.to_string()),
        })?;
        let added = self.triangles.len() - before;
        self.triangle_polygon.extend(std::iter::repeat_n(p, added));
        Ok(())
    }

    /// Triangulates the polygons that waited for their vertices and assembles the buffers.
    ///
    /// A file without any vertex is an error: it is not a mesh (this also rejects empty files and
    /// text in the wrong format that happened to contain no recognisable record).
    pub(crate) fn finish(mut self, positions: Vec<DVec3>) -> Result<MeshBuffers, ParseError> {
        if positions.is_empty() {
            return Err(ParseError::msg("the file contains no vertices"));
        }
        let pending = std::mem::take(&mut self.pending);
        let corners = std::mem::take(&mut self.pending_corners);
        for (start, k, p) in pending {
            let line = self.polygon_line.get(p as usize).map(|&l| l as usize);
            let c = corners.get(start..start + k).unwrap_or(&[]);
            self.cut(&positions, c, p, line)?;
        }
        Ok(MeshBuffers {
            positions,
            triangles: self.triangles,
            n_polygons: self.n_polygons,
            triangle_polygon: self.triangle_polygon,
            polygon_line: self.polygon_line,
        })
    }
}

/// A parse error at `line` if there is one.
pub(crate) fn err(line: Option<usize>, message: impl Into<String>) -> ParseError {
    ParseError {
        line,
        message: message.into(),
    }
}

/// The lines of a text file, numbered from 1, without their `\n` or `\r\n`.
pub(crate) fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    let mut it = (!bytes.is_empty()).then(|| bytes.split(|&b| b == b'\n'));
    let mut n = 0;
    std::iter::from_fn(move || {
        let l = it.as_mut()?.next()?;
        n += 1;
        Some((n, l.strip_suffix(b"\r").unwrap_or(l)))
    })
}

/// The whitespace-separated tokens of a line.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// A token for an error message: lossy UTF-8, shortened.
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(tok);
    if s.chars().count() > 40 {
        format!("{}...", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// A finite real number.
pub(crate) fn parse_coord(tok: &[u8], line: Option<usize>) -> Result<f64, ParseError> {
    let x = std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .ok_or_else(|| err(line, format!("expected a number, found '{}'", show(tok))))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(err(
            line,
            format!("coordinate '{}' is not a finite number", show(tok)),
        ))
    }
}

/// A point from the first three of `toks`; `what` names the record in the error.
pub(crate) fn parse_point<'a>(
    mut toks: impl Iterator<Item = &'a [u8]>,
    line: Option<usize>,
    what: &str,
) -> Result<DVec3, ParseError> {
    let mut c = [0.0; 3];
    for (i, x) in c.iter_mut().enumerate() {
        let tok = toks
            .next()
            .ok_or_else(|| err(line, format!("{what} needs 3 coordinates, found only {i}")))?;
        *x = parse_coord(tok, line)?;
    }
    Ok(DVec3::from_array(c))
}

/// A non-negative integer (a count or an index).
pub(crate) fn parse_u64(tok: &[u8], line: Option<usize>, what: &str) -> Result<u64, ParseError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .ok_or_else(|| {
            err(
                line,
                format!(
                    "expected {what} (a non-negative integer), found '{}'",
                    show(tok)
                ),
            )
        })
}

/// A 0-based vertex index that fits the 32-bit ids.
pub(crate) fn parse_index(tok: &[u8], line: Option<usize>) -> Result<u32, ParseError> {
    let i = parse_u64(tok, line, "a vertex index")?;
    u32::try_from(i)
        .ok()
        .filter(|&i| i < u32::MAX)
        .ok_or_else(|| err(line, format!("vertex index {i} is too large")))
}

/// Capacity for `claimed` records when each needs at least `min_bytes` of the `remaining` bytes,
/// so a header claiming absurd counts cannot make the parser allocate.
pub(crate) fn capacity(claimed: u64, remaining: usize, min_bytes: usize) -> usize {
    let fit = remaining / min_bytes.max(1);
    usize::try_from(claimed).unwrap_or(usize::MAX).min(fit)
}

/// The 1-based line of byte `offset`.
pub(crate) fn line_of(bytes: &[u8], offset: usize) -> usize {
    let end = offset.min(bytes.len());
    1 + bytes[..end].iter().filter(|&&b| b == b'\n').count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_numbered_from_one() {
        let l: Vec<_> = lines(b"a\r\n\nb\n").collect();
        assert_eq!(l, vec![(1, &b"a"[..]), (2, &b""[..]), (3, &b"b"[..])]);
        assert_eq!(lines(b"").count(), 0);
        assert_eq!(lines(b"x").count(), 1);
        assert_eq!(line_of(b"a\nb\nc", 4), 3);
    }

    #[test]
    fn numbers() {
        assert_eq!(parse_coord(b"0.1", None), Ok(0.1));
        assert!(parse_coord(b"nan", Some(3)).is_err());
        assert!(parse_coord(b"inf", Some(3)).is_err());
        assert!(parse_coord(b"1e999", Some(3)).is_err());
        assert_eq!(parse_index(b"7", None), Ok(7));
        assert!(parse_index(b"-1", None).is_err());
        assert!(parse_index(b"4294967295", None).is_err());
        assert_eq!(capacity(1 << 40, 100, 10), 10);
    }
}
