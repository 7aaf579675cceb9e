//! STL reading and writing.
//!
//! Read: binary (an 80-byte header, a little-endian `u32` triangle count, then 50-byte records of
//! normal, three corners and an attribute word, all `f32`) and ASCII (`solid` … `facet normal` …
//! `outer loop`, three `vertex` lines, `endloop`, `endfacet` … `endsolid`, several solids allowed).
//! A file is binary when its length is exactly 84 + 50·count — some binary files begin their
//! header with `solid`, so the first word alone does not decide — and ASCII otherwise when it starts
//! with `solid` (and has no NUL byte after the first 80). STL stores each triangle's corners as coordinates, so corners whose coordinates
//! are bitwise equal (after identifying −0 with +0) are merged into one vertex to recover the
//! connectivity. The stored facet normals are ignored.
//!
//! Write: binary (the default) with facet normals computed from the corners, or ASCII printing
//! each `f32` with the shortest decimal that reads back to it.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::io::Write;

use super::common::{capacity, lines, parse_coord, show, tokens, Faces};
use super::{Encoding, MeshBuffers, ParseError};
use crate::geometry::DVec3;

/// A fast hasher for coordinate bit patterns (multiply-rotate, with a final avalanche so the
/// zero low bits of `f32` values widened to `f64` still spread over the table).
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
    #[inline]
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// Merges corners with bitwise equal coordinates into vertices.
struct Welder {
    map: HashMap<[u64; 3], u32, BuildHasherDefault<BitsHasher>>,
    positions: Vec<DVec3>,
}

impl Welder {
    fn with_capacity(n: usize) -> Self {
        Welder {
            map: HashMap::with_capacity_and_hasher(n, Default::default()),
            positions: Vec::with_capacity(n),
        }
    }

    fn vertex(&mut self, p: DVec3) -> Result<u32, String> {
        if !p.is_finite() {
            return Err(format!(
                "a corner has a coordinate that is not a finite number ({} {} {})",
                p.x, p.y, p.z
            ));
        }
        // Adding +0 turns -0 into +0 and leaves every other value alone.
        let p = p + DVec3::ZERO;
        let key = p.to_array().map(f64::to_bits);
        let next = u32::try_from(self.positions.len())
            .ok()
            .filter(|&n| n < u32::MAX)
            .ok_or("too many vertices")?;
        let v = *self.map.entry(key).or_insert(next);
        if v == next {
            self.positions.push(p);
        }
        Ok(v)
    }
}

pub(crate) fn read(bytes: &[u8]) -> Result<MeshBuffers, ParseError> {
    let declared = bytes
        .get(80..84)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    if let Some(n) = declared {
        if 84 + 50 * n as u64 == bytes.len() as u64 {
            return read_binary(bytes.get(84..).unwrap_or_default(), n);
        }
    }
    let text_start = bytes.iter().position(|b| !b.is_ascii_whitespace());
    let says_solid = text_start.is_some_and(|i| bytes[i..].starts_with(b"solid"));
    // A NUL byte after the 80-byte header means a binary file whose size does not match its count.
    let binary_body = declared.is_some() && bytes[80..].contains(&0);
    if says_solid && !binary_body {
        return read_ascii(bytes);
    }
    match declared {
        Some(n) => Err(ParseError::msg(format!(
            "binary STL: the header declares {n} triangles, which take {} bytes, but the file has {} bytes",
            84 + 50 * n as u64,
            bytes.len()
        ))),
        None if bytes.is_empty() => Err(ParseError::msg("empty file: expected STL data")),
        None => Err(ParseError::msg(
            "not an STL file: too short for binary STL and does not start with 'solid'",
        )),
    }
}

fn read_binary(data: &[u8], n: u32) -> Result<MeshBuffers, ParseError> {
    let n_corners = capacity(u64::from(n).saturating_mul(3), data.len(), 16);
    // A closed surface has about half as many vertices as triangles.
    let mut welder = Welder::with_capacity(n_corners / 6 + 4);
    let mut faces = Faces::with_capacity(capacity(u64::from(n), data.len(), 50));
    for (i, rec) in data.chunks_exact(50).enumerate() {
        let mut t = [0u32; 3];
        for (k, c) in t.iter_mut().enumerate() {
            let at = 12 + 12 * k;
            let f = |j: usize| {
                let b = rec.get(at + 4 * j..at + 4 * j + 4).unwrap_or(&[0; 4]);
                f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            };
            *c = welder
                .vertex(DVec3::new(f(0), f(1), f(2)))
                .map_err(|m| ParseError::msg(format!("triangle {i}: {m}")))?;
        }
        faces.push_triangle(t, None)?;
    }
    faces.finish(welder.positions)
}

/// A finite coordinate parsed straight to `f32`: STL is single precision, and parsing to `f32`
/// directly (not through `f64`, which could round twice) reads a shortest `f32` decimal back exactly.
fn parse_f32(tok: &[u8], line: usize) -> Result<f64, ParseError> {
    // Checks that it is a number and finite, with the common messages.
    parse_coord(tok, Some(line))?;
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<f32>().ok())
        .filter(|x| x.is_finite())
        .map(f64::from)
        .ok_or_else(|| {
            ParseError::at(
                line,
                format!(
                    "coordinate '{}' is outside the single-precision range",
                    show(tok)
                ),
            )
        })
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum State {
    Outside,
    Solid,
    Facet,
    Loop(u8),
    LoopDone,
}

fn read_ascii(bytes: &[u8]) -> Result<MeshBuffers, ParseError> {
    let mut welder = Welder::with_capacity(capacity(u64::MAX, bytes.len(), 200));
    let mut faces = Faces::with_capacity(capacity(u64::MAX, bytes.len(), 200));
    let mut state = State::Outside;
    let mut facet_line = 0;
    let mut corners = [0u32; 3];
    let mut last_line = 0;
    for (n, line) in lines(bytes) {
        last_line = n;
        let mut t = tokens(line);
        let Some(key) = t.next() else { continue };
        let bad = |expected: &str| {
            ParseError::at(n, format!("expected {expected}, found '{}'", show(key)))
        };
        state = match (state, key) {
            (State::Outside, b"solid") => State::Solid,
            (State::Outside, _) => return Err(bad("'solid'")),
            (State::Solid, b"facet") => {
                // The stored normal is ignored (some writers leave it zero or NaN).
                if t.next() != Some(b"normal") {
                    return Err(ParseError::at(n, "expected 'facet normal nx ny nz'"));
                }
                facet_line = n;
                State::Facet
            }
            (State::Solid, b"endsolid") => State::Outside,
            (State::Solid, _) => return Err(bad("'facet' or 'endsolid'")),
            (State::Facet, b"outer") if t.next() == Some(b"loop") => State::Loop(0),
            (State::Facet, _) => return Err(bad("'outer loop'")),
            (State::Loop(k), b"vertex") => {
                let mut c = [0.0; 3];
                for (i, x) in c.iter_mut().enumerate() {
                    let tok = t.next().ok_or_else(|| {
                        ParseError::at(n, format!("a vertex needs 3 coordinates, found only {i}"))
                    })?;
                    *x = parse_f32(tok, n)?;
                }
                if k >= 3 {
                    return Err(ParseError::at(n, "a facet has more than 3 vertices"));
                }
                corners[k as usize] = welder
                    .vertex(DVec3::from_array(c))
                    .map_err(|m| ParseError::at(n, m))?;
                State::Loop(k + 1)
            }
            (State::Loop(3), b"endloop") => State::LoopDone,
            (State::Loop(k), b"endloop") => {
                return Err(ParseError::at(
                    n,
                    format!("a facet needs 3 vertices, this one has {k}"),
                ))
            }
            (State::Loop(_), _) => return Err(bad("'vertex' or 'endloop'")),
            (State::LoopDone, b"endfacet") => {
                faces.push_triangle(corners, Some(facet_line))?;
                State::Solid
            }
            (State::LoopDone, _) => return Err(bad("'endfacet'")),
        };
    }
    if state != State::Outside {
        return Err(ParseError::at(
            last_line,
            "the file ends inside a solid (missing 'endfacet' or 'endsolid')",
        ));
    }
    faces.finish(welder.positions)
}

fn corners(positions: &[DVec3], t: &[u32; 3]) -> [DVec3; 3] {
    // Corners outside `positions` cannot be written as coordinates; they become NaN.
    t.map(|i| positions.get(i as usize).copied().unwrap_or(DVec3::NAN))
}

fn normal(c: &[DVec3; 3]) -> DVec3 {
    (c[1] - c[0]).cross(c[2] - c[0]).normalize_or_zero()
}

pub(crate) fn write(
    w: &mut dyn Write,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    encoding: Encoding,
) -> std::io::Result<()> {
    match encoding {
        Encoding::Binary => {
            let mut header = [b' '; 80];
            let tag = b"binary STL written by plateau";
            header[..tag.len()].copy_from_slice(tag);
            w.write_all(&header)?;
            let n = u32::try_from(triangles.len()).unwrap_or(u32::MAX);
            w.write_all(&n.to_le_bytes())?;
            let mut buf = Vec::with_capacity(50 * triangles.len().min(1 << 15));
            for chunk in triangles[..n as usize].chunks(1 << 15) {
                buf.clear();
                for t in chunk {
                    let c = corners(positions, t);
                    for v in std::iter::once(normal(&c)).chain(c) {
                        for x in v.as_vec3().to_array() {
                            buf.extend_from_slice(&x.to_le_bytes());
                        }
                    }
                    buf.extend_from_slice(&[0, 0]);
                }
                w.write_all(&buf)?;
            }
        }
        Encoding::Ascii => {
            writeln!(w, "solid plateau")?;
            for t in triangles {
                let c = corners(positions, t);
                let m = normal(&c).as_vec3();
                writeln!(w, "  facet normal {} {} {}", m.x, m.y, m.z)?;
                writeln!(w, "    outer loop")?;
                for v in c {
                    let v = v.as_vec3();
                    writeln!(w, "      vertex {} {} {}", v.x, v.y, v.z)?;
                }
                writeln!(w, "    endloop")?;
                writeln!(w, "  endfacet")?;
            }
            writeln!(w, "endsolid plateau")?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_header_starting_with_solid_is_binary() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let t = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let mut b = Vec::new();
        write(&mut b, &p, &t, Encoding::Binary).unwrap();
        b[..5].copy_from_slice(b"solid");
        let m = read(&b).unwrap();
        assert_eq!(m.positions.len(), 4);
        // Vertices are numbered in order of first appearance.
        let corners = |p: &[DVec3], t: &[[u32; 3]]| -> Vec<[DVec3; 3]> {
            t.iter().map(|t| t.map(|i| p[i as usize])).collect()
        };
        assert_eq!(corners(&m.positions, &m.triangles), corners(&p, &t));
    }

    #[test]
    fn ascii_merges_corners_and_names_lines() {
        let src = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
            endloop\nendfacet\nfacet normal nan nan nan\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex -0 1 0\n\
            endloop\nendfacet\nendsolid t\n";
        let m = read(src).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
        assert_eq!(m.polygon_line, vec![2, 9]);
        let e = read(&src[..src.len() - 40]).unwrap_err();
        assert!(e.line.is_some());
    }
}
