//! Object File Format (OFF) reading and writing.
//!
//! Read: a header keyword `OFF` with the optional prefixes of the format's variants (`ST` texture
//! coordinates, `C` colours, `N` normals, `n` with an explicit dimension, which must be 3), then
//! the counts `nv nf [ne]` (on the header line itself or on the next line), `nv` vertex lines
//! whose first three numbers are the position (further columns are ignored) and `nf` face lines
//! `k i0 … i(k-1) [colour …]` with 0-based indices. `#` starts a comment; blank lines are skipped.
//! Each record is one line. Faces with more than three corners are triangulated. A file that ends
//! early is an error naming the line of the counts; data after the last face is an error too.
//!
//! Write: plain `OFF` with the shortest decimal that reads back to the same `f64`.

use std::io::Write;

use super::common::{
    capacity, err, lines, parse_index, parse_point, parse_u64, show, tokens, Faces,
};
use super::{MeshBuffers, ParseError};
use crate::geometry::DVec3;

pub(crate) fn read(bytes: &[u8]) -> Result<MeshBuffers, ParseError> {
    // Non-blank lines with their comments removed, as (line number, text).
    let mut records = lines(bytes)
        .map(|(n, l)| {
            let content = match l.iter().position(|&b| b == b'#') {
                Some(i) => &l[..i],
                None => l,
            };
            (n, content)
        })
        .filter(|(_, l)| tokens(l).next().is_some());

    let (header_line, header) = records
        .next()
        .ok_or_else(|| ParseError::msg("empty file: expected an OFF header"))?;
    let mut toks = tokens(header);
    let keyword = toks.next().unwrap_or_default();
    let need_dim = parse_keyword(keyword).ok_or_else(|| {
        ParseError::at(
            header_line,
            format!("expected an OFF header, found '{}'", show(keyword)),
        )
    })?;
    let mut rest: Vec<&[u8]> = toks.collect();
    let mut rest_line = header_line;
    if rest
        .first()
        .is_some_and(|t| t.eq_ignore_ascii_case(b"BINARY"))
    {
        return Err(ParseError::at(header_line, "binary OFF is not supported"));
    }
    if need_dim {
        if rest.is_empty() {
            let (n, l) = records
                .next()
                .ok_or_else(|| ParseError::at(header_line, "missing the dimension of nOFF"))?;
            rest = tokens(l).collect();
            rest_line = n;
        }
        let dim = parse_u64(rest[0], Some(rest_line), "the dimension")?;
        if dim != 3 {
            return Err(ParseError::at(
                rest_line,
                format!("only 3-dimensional OFF is supported, this file has dimension {dim}"),
            ));
        }
        rest.remove(0);
    }
    if rest.is_empty() {
        let (n, l) = records
            .next()
            .ok_or_else(|| ParseError::at(header_line, "missing the vertex and face counts"))?;
        rest = tokens(l).collect();
        rest_line = n;
    }
    let counts_line = rest_line;
    if rest.len() < 2 {
        return Err(ParseError::at(
            counts_line,
            "expected the counts 'vertices faces [edges]'",
        ));
    }
    let nv = parse_u64(rest[0], Some(counts_line), "the vertex count")?;
    let nf = parse_u64(rest[1], Some(counts_line), "the face count")?;

    let mut positions = Vec::with_capacity(capacity(nv, bytes.len(), 6));
    for k in 0..nv {
        let (n, l) = records.next().ok_or_else(|| {
            ParseError::at(
                counts_line,
                format!("the counts declare {nv} vertices, but the file ends after {k}"),
            )
        })?;
        positions.push(parse_point(tokens(l), Some(n), "a vertex")?);
    }
    let mut faces = Faces::with_capacity(capacity(nf, bytes.len(), 8));
    let mut corners = Vec::new();
    for k in 0..nf {
        let (n, l) = records.next().ok_or_else(|| {
            ParseError::at(
                counts_line,
                format!("the counts declare {nf} faces, but the file ends after {k}"),
            )
        })?;
        let line = Some(n);
        let mut t = tokens(l);
        let size = parse_u64(
            t.next().unwrap_or_default(),
            line,
            "the number of face vertices",
        )?;
        corners.clear();
        for i in 0..size {
            let tok = t.next().ok_or_else(|| {
                err(
                    line,
                    format!("the face declares {size} vertices but lists only {i}"),
                )
            })?;
            corners.push(parse_index(tok, line)?);
        }
        faces.push_polygon(&positions, &corners, line)?;
    }
    if let Some((n, l)) = records.next() {
        return Err(ParseError::at(
            n,
            format!(
                "unexpected data after the last of the {nf} faces: '{}'",
                show(l)
            ),
        ));
    }
    faces.finish(positions)
}

/// Whether `keyword` is an OFF header (`[ST][C][N][n]OFF`), and if so whether a dimension
/// follows it. Homogeneous `4OFF` is not accepted.
fn parse_keyword(keyword: &[u8]) -> Option<bool> {
    let prefix = keyword.strip_suffix(b"OFF")?;
    let mut p = prefix;
    for opt in [&b"ST"[..], b"C", b"N"] {
        p = p.strip_prefix(opt).unwrap_or(p);
    }
    match p {
        b"" => Some(false),
        b"n" => Some(true),
        _ => None,
    }
}

pub(crate) fn write(
    w: &mut dyn Write,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
) -> std::io::Result<()> {
    writeln!(w, "OFF")?;
    writeln!(w, "{} {} 0", positions.len(), triangles.len())?;
    for p in positions {
        writeln!(w, "{} {} {}", p.x, p.y, p.z)?;
    }
    for t in triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_and_counts_on_the_header_line() {
        let b = read(b"COFF 4 1 0\n# c\n0 0 0 255 0 0 255\n1 0 0 1 1 1 1\n\n1 1 0 0 0 0 0\n0 1 0 0 0 0 0\n4 0 1 2 3 255 0 0\n").unwrap();
        assert_eq!(
            (b.positions.len(), b.n_polygons, b.triangles.len()),
            (4, 1, 2)
        );
        assert_eq!(b.polygon_line, vec![8]);
        let b = read(b"nOFF\n3\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!(b.triangles, vec![[0, 1, 2]]);
        assert!(read(b"4OFF\n3 1 0\n").is_err());
        assert_eq!(read(b"nOFF 2\n3 1\n").unwrap_err().line, Some(1));
    }

    #[test]
    fn count_mismatch_names_the_counts_line() {
        let e = read(b"OFF\n# x\n4 1 0\n0 0 0\n1 0 0\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n").unwrap_err();
        assert_eq!(e.line, Some(6));
    }
}
