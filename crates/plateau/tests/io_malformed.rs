//! Malformed mesh files: every file of `tests/data/malformed/` is rejected with an error (never a
//! panic) that names the expected line for text formats, and random bytes or random mutations of
//! valid files never make a parser panic.

use std::path::{Path, PathBuf};

use plateau::geometry::DVec3;
use plateau::io::{self, Encoding, Format, WriteOptions};
use proptest::prelude::*;

/// What the error must say about the line.
#[derive(Clone, Copy, Debug)]
enum Line {
    /// `file:N:` — the line of the offending text.
    At(usize),
    /// Binary data or a whole-file problem: no line to name.
    None,
    /// Random bytes: any line, or none.
    Any,
}

use Line::{Any, At};

const CORPUS: &[(&str, Line)] = &[
    // OBJ
    ("empty.obj", Line::None),
    ("index_zero.obj", At(5)),
    ("index_out_of_range.obj", At(6)),
    ("nan_coordinate.obj", At(2)),
    ("face_two_indices.obj", At(5)),
    ("quad_out_of_range.obj", At(6)),
    ("bad_number.obj", At(3)),
    ("duplicate_face.obj", At(7)),
    ("negative_out_of_range.obj", At(5)),
    ("garbage.obj", Any),
    // OFF
    ("empty.off", Line::None),
    ("bad_header.off", At(1)),
    ("vertex_count_mismatch.off", At(3)),
    ("face_count_mismatch.off", At(2)),
    ("inf_coordinate.off", At(4)),
    ("face_short.off", At(7)),
    ("trailing_data.off", At(7)),
    ("index_out_of_range.off", At(7)),
    // PLY
    ("truncated_binary.ply", Line::None),
    ("truncated_vertices.ply", Line::None),
    ("huge_count.ply", Line::None),
    ("negative_index.ply", Line::None),
    ("binary_nan.ply", Line::None),
    ("bad_format.ply", At(2)),
    ("missing_end_header.ply", At(7)),
    ("ascii_vertex_count_mismatch.ply", At(8)),
    ("ascii_nan.ply", At(12)),
    ("ascii_index_out_of_range.ply", At(15)),
    ("face_two_indices.ply", At(14)),
    ("no_z.ply", At(3)),
    ("garbage.ply", Any),
    // STL
    ("truncated_record.stl", Line::None),
    ("count_too_large.stl", Line::None),
    ("binary_nan.stl", Line::None),
    ("short.stl", Line::None),
    ("missing_endloop.stl", At(7)),
    ("ascii_nan.stl", At(5)),
    ("four_vertices.stl", At(7)),
    ("unterminated.stl", At(7)),
    ("ascii_degenerate.stl", At(2)),
    // JVX
    ("empty.jvx", Line::None),
    ("unterminated.jvx", At(15)),
    ("bad_point.jvx", At(8)),
    ("face_two_indices.jvx", At(14)),
    ("num_mismatch.jvx", At(6)),
    ("mismatched_tag.jvx", At(10)),
    ("nan_point.jvx", At(9)),
    ("index_out_of_range.jvx", At(14)),
    ("garbage.jvx", Any),
];

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/malformed")
}

#[test]
fn every_malformed_file_is_an_error_naming_its_line() {
    let mut failures = Vec::new();
    for &(name, line) in CORPUS {
        let path = corpus_dir().join(name);
        let result = std::panic::catch_unwind(|| io::load(&path, None));
        let msg = match result {
            Err(_) => {
                failures.push(format!("{name}: panicked"));
                continue;
            }
            Ok(Ok(_)) => {
                failures.push(format!("{name}: loaded without error"));
                continue;
            }
            Ok(Err(e)) => e.to_string(),
        };
        let shown = path.display().to_string();
        let after = msg.strip_prefix(&shown).unwrap_or(&msg);
        match line {
            At(n) if !after.starts_with(&format!(":{n}: ")) => {
                failures.push(format!("{name}: expected line {n} in '{msg}'"))
            }
            Line::None if !after.starts_with(": ") => {
                failures.push(format!("{name}: expected no line in '{msg}'"))
            }
            _ => {}
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_corpus_lists_every_file() {
    let mut on_disk: Vec<String> = std::fs::read_dir(corpus_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| Format::from_path(Path::new(n)).is_some())
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = CORPUS.iter().map(|(n, _)| n.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed);
}

/// A small valid file of every format and encoding, to mutate.
fn valid_files() -> Vec<(Format, Vec<u8>)> {
    let p = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.1),
        DVec3::new(0.0, 1.0, 0.2),
        DVec3::new(1.0, 1.0, 0.3),
    ];
    let t = vec![[0, 1, 2], [1, 3, 2]];
    let mut out = Vec::new();
    for format in Format::ALL {
        for encoding in [Encoding::Ascii, Encoding::Binary] {
            out.push((
                format,
                io::encode(&p, &t, format, WriteOptions { encoding }),
            ));
        }
    }
    // Polygons, comments and extras the writers do not produce.
    out.push((
        Format::Obj,
        b"# c\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1 1 1\nvt 0 0\nf 1/1 2/1 3/1 -1/1\n".to_vec(),
    ));
    out.push((
        Format::Off,
        b"COFF 5 2 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n1 1 0 1 1 1 1\n0 1 0 1 1 1 1\n0 2 0 1 1 1 1\n4 0 1 2 3\n3 3 2 4\n".to_vec(),
    ));
    out.push((
        Format::Ply,
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
          element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float tex\nend_header\n\
          0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 2 0.5 0.5\n".to_vec(),
    ));
    out
}

fn parse_and_build(bytes: &[u8], format: Format) {
    if let Ok(b) = io::parse_bytes(bytes, format, Path::new("fuzz")) {
        let _ = io::build(b, Path::new("fuzz"));
    }
}

fn format_strategy() -> impl Strategy<Value = Format> {
    prop::sample::select(Format::ALL.to_vec())
}

/// Edits to apply to a valid file: (position, kind, byte).
fn mutations() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    prop::collection::vec((any::<usize>(), 0u8..4, any::<u8>()), 1..8)
}

fn mutate(bytes: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for &(pos, kind, byte) in edits {
        let n = b.len();
        let i = if n == 0 { 0 } else { pos % n };
        match kind {
            0 if n > 0 => b[i] = byte,
            1 => b.insert(i, byte),
            2 if n > 0 => {
                b.remove(i);
            }
            // Truncate, or overwrite with a digit to make numbers and counts change.
            _ if byte % 2 == 0 => b.truncate(i),
            _ if n > 0 => b[i] = b'0' + byte % 10,
            _ => {}
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(format in format_strategy(), bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        parse_and_build(&bytes, format);
    }

    #[test]
    fn random_text_never_panics(format in format_strategy(), text in "[ -~\n]{0,300}") {
        parse_and_build(text.as_bytes(), format);
    }

    #[test]
    fn mutated_valid_files_never_panic(which in any::<prop::sample::Index>(), edits in mutations()) {
        let files = valid_files();
        let (format, bytes) = &files[which.index(files.len())];
        parse_and_build(&mutate(bytes, &edits), *format);
    }
}
