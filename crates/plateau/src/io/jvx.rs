//! JavaView XML (JVX) reading and writing.
//!
//! JVX stores a geometry as a `<pointSet>` whose `<points>` hold one `<p>x y z</p>` per vertex and
//! a `<faceSet>` whose `<faces>` hold one `<f>i j k …</f>` per face, with 0-based indices; Polthier
//! §3.4 prints such a fragment. Read: every `<geometry>` of the document, each one's face indices
//! taken relative to its own points; polygon faces are triangulated; a `num` attribute of
//! `<points>` or `<faces>` must match the number of entries. Everything else — colours, normals,
//! `<primitive>`, attributes, other elements — is ignored. Errors name the line of the offending
//! element.
//!
//! Write: a minimal valid document with a single geometry (points hidden, faces and edges shown).

use std::io::Write;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::common::{err, parse_index, parse_point, show, tokens, Faces};
use super::{MeshBuffers, ParseError};
use crate::geometry::DVec3;

/// Turns byte offsets into 1-based lines, scanning forward only.
struct LineCounter<'a> {
    bytes: &'a [u8],
    offset: usize,
    line: usize,
}

impl LineCounter<'_> {
    fn line_at(&mut self, offset: usize) -> usize {
        let offset = offset.min(self.bytes.len());
        if offset < self.offset {
            return super::common::line_of(self.bytes, offset);
        }
        self.line += self.bytes[self.offset..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.offset = offset;
        self.line
    }
}

/// A declared `num` attribute, if present and numeric.
fn num_attr(e: &BytesStart, line: usize) -> Result<Option<(u64, usize)>, ParseError> {
    for a in e.attributes().with_checks(false) {
        let a = a.map_err(|x| ParseError::at(line, format!("bad attribute: {x}")))?;
        if a.key.local_name().as_ref() == b"num" {
            let v = std::str::from_utf8(&a.value)
                .ok()
                .and_then(|s| s.trim().parse::<u64>().ok())
                .ok_or_else(|| {
                    ParseError::at(line, format!("bad 'num' attribute '{}'", show(&a.value)))
                })?;
            return Ok(Some((v, line)));
        }
    }
    Ok(None)
}

/// Which record element is open.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Record {
    Point,
    Face,
}

pub(crate) fn read(bytes: &[u8]) -> Result<MeshBuffers, ParseError> {
    let mut reader = Reader::from_reader(bytes);
    let mut lines = LineCounter {
        bytes,
        offset: 0,
        line: 1,
    };
    let mut stack: Vec<Vec<u8>> = Vec::new();
    let mut positions: Vec<DVec3> = Vec::new();
    let mut faces = Faces::default();
    let mut corners: Vec<u32> = Vec::new();
    // Index of the first point of the current geometry.
    let mut base: u32 = 0;
    // The open <p> or <f>, its line and its text so far.
    let mut open: Option<(Record, usize)> = None;
    let mut text: Vec<u8> = Vec::new();
    // A `num` attribute of the open <points> or <faces>, and how many entries it has so far.
    let mut declared: Option<(u64, usize)> = None;
    let mut seen: u64 = 0;
    let mut saw_geometry = false;

    let in_set = |stack: &[Vec<u8>], set: &[u8], list: &[u8]| {
        stack.len() >= 2 && stack[stack.len() - 2] == set && stack[stack.len() - 1] == list
    };

    loop {
        let before = reader.buffer_position();
        let event = reader.read_event().map_err(|e| {
            let at = usize::try_from(reader.error_position()).unwrap_or(usize::MAX);
            ParseError::at(lines.line_at(at), format!("malformed XML: {e}"))
        })?;
        match event {
            Event::Start(e) => {
                let line = lines.line_at(usize::try_from(before).unwrap_or(usize::MAX));
                let name = e.local_name().as_ref().to_vec();
                if open.is_some() {
                    return Err(ParseError::at(
                        line,
                        format!(
                            "unexpected element <{}> inside a point or face",
                            show(&name)
                        ),
                    ));
                }
                match name.as_slice() {
                    b"geometry" => {
                        saw_geometry = true;
                        base = u32::try_from(positions.len())
                            .map_err(|_| ParseError::at(line, "too many points"))?;
                    }
                    b"points" if stack.last().is_some_and(|s| s == b"pointSet") => {
                        declared = num_attr(&e, line)?;
                        seen = 0;
                    }
                    b"faces" if stack.last().is_some_and(|s| s == b"faceSet") => {
                        declared = num_attr(&e, line)?;
                        seen = 0;
                    }
                    b"p" if in_set(&stack, b"pointSet", b"points") => {
                        open = Some((Record::Point, line));
                        text.clear();
                    }
                    b"f" if in_set(&stack, b"faceSet", b"faces") => {
                        open = Some((Record::Face, line));
                        text.clear();
                    }
                    _ => {}
                }
                stack.push(name);
            }
            Event::Empty(e) => {
                let line = lines.line_at(usize::try_from(before).unwrap_or(usize::MAX));
                let name = e.local_name();
                let empty_record = (name.as_ref() == b"p"
                    && in_set(&stack, b"pointSet", b"points"))
                    || (name.as_ref() == b"f" && in_set(&stack, b"faceSet", b"faces"));
                if empty_record {
                    return Err(ParseError::at(
                        line,
                        format!("empty <{}/> element", show(name.as_ref())),
                    ));
                }
                if name.as_ref() == b"geometry" {
                    saw_geometry = true;
                }
            }
            Event::Text(t) => {
                if open.is_some() {
                    text.extend_from_slice(&t);
                }
            }
            Event::CData(t) => {
                if open.is_some() {
                    text.extend_from_slice(&t);
                }
            }
            Event::GeneralRef(_) => {
                if let Some((_, line)) = open {
                    return Err(ParseError::at(
                        line,
                        "unexpected entity reference in a number list",
                    ));
                }
            }
            Event::End(e) => {
                let line = lines.line_at(usize::try_from(before).unwrap_or(usize::MAX));
                let name = e.local_name().as_ref().to_vec();
                if stack.last() != Some(&name) {
                    return Err(ParseError::at(
                        line,
                        format!("unexpected closing tag </{}>", show(&name)),
                    ));
                }
                stack.pop();
                match (name.as_slice(), open) {
                    (b"p", Some((Record::Point, l))) => {
                        let mut toks = tokens(&text);
                        positions.push(parse_point(&mut toks, Some(l), "a point <p>")?);
                        if let Some(extra) = toks.next() {
                            return Err(ParseError::at(
                                l,
                                format!(
                                    "a point <p> has more than 3 coordinates ('{}')",
                                    show(extra)
                                ),
                            ));
                        }
                        open = None;
                        seen += 1;
                    }
                    (b"f", Some((Record::Face, l))) => {
                        corners.clear();
                        for tok in tokens(&text) {
                            let i = parse_index(tok, Some(l))?;
                            let i =
                                i.checked_add(base)
                                    .filter(|&i| i < u32::MAX)
                                    .ok_or_else(|| {
                                        ParseError::at(l, format!("vertex index {i} is too large"))
                                    })?;
                            corners.push(i);
                        }
                        faces.push_polygon(&positions, &corners, Some(l))?;
                        open = None;
                        seen += 1;
                    }
                    (b"points" | b"faces", _) => {
                        if let Some((n, l)) = declared.take() {
                            if n != seen {
                                return Err(err(
                                    Some(l),
                                    format!(
                                        "<{}> declares num=\"{n}\" but holds {seen} entries",
                                        show(&name)
                                    ),
                                ));
                            }
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => {
                if let Some(open) = stack.last() {
                    // The last line with content: a final newline does not start another.
                    let end = bytes.len() - usize::from(bytes.ends_with(b"\n"));
                    let line = lines.line_at(end);
                    return Err(ParseError::at(
                        line,
                        format!("the document ends before <{}> is closed", show(open)),
                    ));
                }
                break;
            }
            Event::Decl(_) | Event::PI(_) | Event::DocType(_) | Event::Comment(_) => {}
        }
    }
    if !saw_geometry {
        return Err(ParseError::msg("the document has no <geometry> element"));
    }
    faces.finish(positions)
}

pub(crate) fn write(
    w: &mut dyn Write,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
) -> std::io::Result<()> {
    writeln!(
        w,
        r#"<?xml version="1.0" encoding="UTF-8" standalone="no"?>"#
    )?;
    writeln!(
        w,
        r#"<!DOCTYPE jvx-model SYSTEM "http://www.javaview.de/rsrc/jvx.dtd">"#
    )?;
    writeln!(w, "<jvx-model>")?;
    writeln!(w, "  <geometries>")?;
    writeln!(w, r#"    <geometry name="plateau">"#)?;
    writeln!(w, r#"      <pointSet dim="3" point="hide">"#)?;
    writeln!(w, r#"        <points num="{}">"#, positions.len())?;
    for p in positions {
        writeln!(w, "          <p>{} {} {}</p>", p.x, p.y, p.z)?;
    }
    writeln!(w, "        </points>")?;
    writeln!(w, "      </pointSet>")?;
    writeln!(w, r#"      <faceSet face="show" edge="show">"#)?;
    writeln!(w, r#"        <faces num="{}">"#, triangles.len())?;
    for t in triangles {
        writeln!(w, "          <f>{} {} {}</f>", t[0], t[1], t[2])?;
    }
    writeln!(w, "        </faces>")?;
    writeln!(w, "      </faceSet>")?;
    writeln!(w, "    </geometry>")?;
    writeln!(w, "  </geometries>")?;
    writeln!(w, "</jvx-model>")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Polthier §3.4's fragment with u = 5 and h(u) = 1, as a full document.
    const DOC: &str = r#"<?xml version="1.0"?>
<jvx-model><geometries><geometry name="bump">
<pointSet dim="3"><points>
<p>-5 0 -5 </p>
<p> 5 0 -5 </p>
<p>-1 1 0 </p>
<p> 1 1 0 </p>
<p>-1 -1 0 </p>
 <p> 1 -1 0 </p>
<p> 0 0 1</p>
</points><colors><c>255 0 0</c></colors></pointSet>
<faceSet face="show"><faces>
<f>0 6 2</f>
<f>6 3 2</f>
<f>6 1 3</f>
<f>0 4 6</f>
<f>4 5 6</f>
<f>5 1 6</f>
</faces></faceSet>
<primitive>cube</primitive>
</geometry></geometries></jvx-model>
"#;

    #[test]
    fn reads_the_papers_fragment() {
        let m = read(DOC.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 7);
        assert_eq!(m.positions[0], DVec3::new(-5.0, 0.0, -5.0));
        assert_eq!(m.triangles.len(), 6);
        assert_eq!(m.polygon_line[0], 13);
    }

    #[test]
    fn bad_entries_name_their_line() {
        let bad = DOC.replace("<p> 1 1 0 </p>", "<p> 1 x 0 </p>");
        assert_eq!(read(bad.as_bytes()).unwrap_err().line, Some(7));
        let bad = DOC.replace("<f>4 5 6</f>", "<f>4 5</f>");
        assert_eq!(read(bad.as_bytes()).unwrap_err().line, Some(17));
        let cut = &DOC[..DOC.find("<f>6 1 3").unwrap()];
        assert!(read(cut.as_bytes()).is_err());
    }
}
