//! Round trips through every mesh file format, triangulation of polygon faces on read, the file
//! lines reported by `io::build`, and atomic writes.

use std::path::Path;

use plateau::geometry::DVec3;
use plateau::io::{self, Encoding, Format, IoError, MeshBuffers, WriteOptions};

/// A closed octahedron with irregular coordinates (none of them short decimals).
fn octahedron() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let a = 0.1 + 1.0 / 3.0;
    let b = std::f64::consts::PI / 7.0;
    let p = vec![
        DVec3::new(1.0 + a, 1e-3 / 3.0, -a * 1e-9),
        DVec3::new(-1.0 - b, a, 0.2),
        DVec3::new(0.0, 1.0 + b, -1.0 / 3.0),
        DVec3::new(a, -1.0 - a, 1e-20),
        DVec3::new(-b, 0.25, 1.0 + a),
        DVec3::new(1e7 / 3.0, -0.5, -1.0 - b),
    ];
    let t = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    (p, t)
}

/// A 3×3 grid of squares split into triangles, jittered: a disk with a boundary.
fn grid() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let n = 4u32;
    let mut p = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (f64::from(i), f64::from(j));
            p.push(DVec3::new(
                x + (x * y + 1.0).sin() / 9.0,
                y + 1.0 / (3.0 + x),
                (x - y).cos() / 7.0,
            ));
        }
    }
    let mut t = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = j * n + i;
            t.push([v, v + 1, v + n + 1]);
            t.push([v, v + n + 1, v + n]);
        }
    }
    (p, t)
}

fn to_f32(p: &[DVec3]) -> Vec<DVec3> {
    p.iter().map(|q| q.as_vec3().as_dvec3()).collect()
}

/// Every format and encoding, with the name used in messages.
fn variants() -> Vec<(Format, Encoding)> {
    vec![
        (Format::Obj, Encoding::Ascii),
        (Format::Off, Encoding::Ascii),
        (Format::Ply, Encoding::Binary),
        (Format::Ply, Encoding::Ascii),
        (Format::Stl, Encoding::Binary),
        (Format::Stl, Encoding::Ascii),
        (Format::Jvx, Encoding::Ascii),
    ]
}

fn roundtrip(p: &[DVec3], t: &[[u32; 3]], format: Format, encoding: Encoding) -> MeshBuffers {
    let bytes = io::encode(p, t, format, WriteOptions { encoding });
    io::parse_bytes(&bytes, format, Path::new("roundtrip"))
        .unwrap_or_else(|e| panic!("{format} {encoding:?}: {e}"))
}

/// Positions and triangles agree exactly; reports the first differing vertex.
fn assert_same(what: &str, got: &MeshBuffers, p: &[DVec3], t: &[[u32; 3]]) {
    assert_eq!(got.positions.len(), p.len(), "{what}: vertex count");
    for (i, (g, e)) in got.positions.iter().zip(p).enumerate() {
        assert!(
            g == e,
            "{what}: vertex {i}: expected {e:?}, got {g:?} (difference {:?})",
            *g - *e
        );
    }
    assert_eq!(got.triangles, t, "{what}: triangles");
    assert_eq!(got.n_polygons, t.len(), "{what}: polygon count");
}

#[test]
fn every_format_round_trips_exactly() {
    for (name, (p, t)) in [("octahedron", octahedron()), ("grid", grid())] {
        for (format, encoding) in variants() {
            let what = format!("{name} as {format} {encoding:?}");
            if format == Format::Stl {
                // STL stores f32 corners and merges equal ones: every vertex is referenced here,
                // and the corners come back in order of first appearance.
                let q = to_f32(&p);
                let got = roundtrip(&q, &t, format, encoding);
                let corners = |p: &[DVec3], t: &[[u32; 3]]| -> Vec<[DVec3; 3]> {
                    t.iter().map(|t| t.map(|i| p[i as usize])).collect()
                };
                assert_eq!(got.positions.len(), q.len(), "{what}");
                assert_eq!(
                    corners(&got.positions, &got.triangles),
                    corners(&q, &t),
                    "{what}"
                );
            } else {
                let got = roundtrip(&p, &t, format, encoding);
                assert_same(&what, &got, &p, &t);
            }
            let got = roundtrip(&to_f32(&p), &t, format, encoding);
            let mesh = io::build(got, Path::new("roundtrip")).unwrap();
            assert_eq!(mesh.mesh.n_faces(), t.len(), "{what}");
            assert_eq!(mesh.mesh.is_closed(), name == "octahedron", "{what}");
        }
    }
}

#[test]
fn text_formats_print_the_shortest_round_trip_decimal() {
    let (p, t) = octahedron();
    let obj = String::from_utf8(io::encode(&p, &t, Format::Obj, WriteOptions::default())).unwrap();
    assert!(obj.starts_with(&format!("v {} ", 1.0 + (0.1 + 1.0 / 3.0))));
    assert!(obj.contains("\nf 1 3 5\n"));
    let stl = io::encode(
        &to_f32(&p),
        &t,
        Format::Stl,
        WriteOptions {
            encoding: Encoding::Ascii,
        },
    );
    let stl = String::from_utf8(stl).unwrap();
    assert!(stl.contains(&format!("vertex {} ", (1.0 + (0.1 + 1.0 / 3.0)) as f32)));
}

/// The L-shaped hexagon of the triangulation tests, as a single face, in the polygon formats.
fn l_shape_files() -> Vec<(Format, Vec<u8>)> {
    let v = "0 0 0\n2 0 0\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n";
    let obj = format!(
        "{}f 1 2 3 4 5 6\n",
        v.lines().map(|l| format!("v {l}\n")).collect::<String>()
    );
    let off = format!("OFF\n6 1 0\n{v}6 0 1 2 3 4 5\n");
    let ply_ascii = format!(
        "ply\nformat ascii 1.0\nelement vertex 6\nproperty double x\nproperty double y\n\
         property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
         {v}6 0 1 2 3 4 5\n"
    );
    let mut ply_bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 6\nproperty float x\n\
        property float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_indices\n\
        end_header\n"
        .to_vec();
    for l in v.lines() {
        for x in l.split(' ') {
            ply_bin.extend_from_slice(&x.parse::<f32>().unwrap().to_le_bytes());
        }
    }
    ply_bin.push(6);
    for i in 0u32..6 {
        ply_bin.extend_from_slice(&i.to_le_bytes());
    }
    let jvx = format!(
        "<jvx-model><geometries><geometry><pointSet><points>{}</points></pointSet>\
         <faceSet><faces><f>0 1 2 3 4 5</f></faces></faceSet></geometry></geometries></jvx-model>",
        v.lines().map(|l| format!("<p>{l}</p>")).collect::<String>()
    );
    vec![
        (Format::Obj, obj.into_bytes()),
        (Format::Off, off.into_bytes()),
        (Format::Ply, ply_ascii.into_bytes()),
        (Format::Ply, ply_bin),
        (Format::Jvx, jvx.into_bytes()),
    ]
}

#[test]
fn non_convex_hexagon_is_cut_into_four_triangles_inside_it() {
    for (format, bytes) in l_shape_files() {
        let b = io::parse_bytes(&bytes, format, Path::new("l-shape")).unwrap();
        assert_eq!(b.n_polygons, 1, "{format}");
        assert_eq!(b.triangles.len(), 4, "{format}");
        assert_eq!(b.triangle_polygon, vec![0; 4], "{format}");
        let mut area = 0.0;
        for t in &b.triangles {
            let [a, c, d] = t.map(|i| b.positions[i as usize]);
            let signed = (c - a).cross(d - a).z / 2.0;
            assert!(signed > 0.0, "{format}: {t:?} is flipped");
            area += signed;
            let m = (a + c + d) / 3.0;
            assert!(
                !(m.x > 1.0 && m.y > 1.0),
                "{format}: {t:?} lies in the notch of the L"
            );
        }
        assert_eq!(area, 3.0, "{format}");
        let mesh = io::build(b, Path::new("l-shape")).unwrap();
        assert_eq!(mesh.n_polygons, 1);
        assert_eq!(mesh.mesh.n_faces(), 4);
    }
}

#[test]
fn quad_meshes_are_triangulated_and_keep_their_face_count() {
    // A 2×2 grid of quads: 9 vertices, 4 faces, 8 triangles, a disk.
    let mut obj = String::new();
    let mut off = String::from("OFF\n9 4 0\n");
    for j in 0..3 {
        for i in 0..3 {
            let (x, y, z) = (
                f64::from(i) + 0.1,
                f64::from(j) / 3.0,
                f64::from(i * j) / 7.0,
            );
            obj += &format!("v {x} {y} {z}\n");
            off += &format!("{x} {y} {z}\n");
        }
    }
    for j in 0..2 {
        for i in 0..2 {
            let v = 3 * j + i;
            obj += &format!("f {} {} {} {}\n", v + 1, v + 2, v + 5, v + 4);
            off += &format!("4 {} {} {} {}\n", v, v + 1, v + 4, v + 3);
        }
    }
    for (format, bytes) in [(Format::Obj, obj), (Format::Off, off)] {
        let b = io::parse_bytes(bytes.as_bytes(), format, Path::new("quads")).unwrap();
        assert_eq!(b.triangle_polygon, vec![0, 0, 1, 1, 2, 2, 3, 3], "{format}");
        let m = io::build(b, Path::new("quads")).unwrap();
        assert_eq!((m.n_polygons, m.mesh.n_faces()), (4, 8), "{format}");
        assert_eq!(m.mesh.euler_characteristic(), 1, "{format}");
    }
}

fn build_error(src: &str) -> IoError {
    let b = io::parse_bytes(src.as_bytes(), Format::Obj, Path::new("bad.obj")).unwrap();
    io::build(b, Path::new("bad.obj")).unwrap_err()
}

#[test]
fn build_errors_name_the_line_of_the_face() {
    let head = "# eight vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n\
                v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\nf 1 2 3\n";
    // A quad before the bad face shifts triangle indices against polygon indices.
    let e = build_error(&format!("{head}f 5 6 7 8\ng x\nf 2 4 3\nf 2 4 9\n"));
    match &e {
        IoError::InvalidMesh { line, .. } => assert_eq!(*line, Some(15), "{e}"),
        other => panic!("expected InvalidMesh, got {other}"),
    }
    assert!(e.to_string().starts_with("bad.obj:15: "), "{e}");

    let e = build_error(&format!("{head}f 2 4 3\n# again\nf 3 1 2\n"));
    match &e {
        IoError::InvalidMesh { line, source, .. } => {
            assert_eq!(*line, Some(14), "{e}");
            assert!(
                matches!(source, plateau::mesh::MeshError::DuplicateFace { .. }),
                "{e}"
            );
        }
        other => panic!("expected InvalidMesh, got {other}"),
    }
}

fn tmp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".plateau-") && n.ends_with(".tmp"))
        .collect()
}

#[test]
fn writes_are_atomic_and_leave_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let (p, t) = octahedron();

    // Into a directory that does not exist: an error, and nothing is created.
    let missing = dir.path().join("no/such/dir/mesh.obj");
    let e = io::write_triangles(&missing, None, &p, &t, WriteOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::Os { .. }), "{e}");
    assert!(!dir.path().join("no").exists());

    // Over an existing, longer file: replaced completely.
    let path = dir.path().join("mesh.off");
    std::fs::write(&path, vec![b'#'; 1 << 16]).unwrap();
    io::write_triangles(&path, None, &p, &t, WriteOptions::default()).unwrap();
    let written = std::fs::read(&path).unwrap();
    assert_eq!(
        written,
        io::encode(&p, &t, Format::Off, WriteOptions::default())
    );
    let back = io::load(&path, None).unwrap();
    assert_eq!(back.positions.as_slice(), &p[..]);
    assert!(tmp_files(dir.path()).is_empty());

    // Every format through `save`.
    for format in Format::ALL {
        let path = dir.path().join(format!("octahedron.{format}"));
        io::save(
            &path,
            None,
            &back.mesh,
            &back.positions,
            WriteOptions::default(),
        )
        .unwrap();
        let again = io::load(&path, None).unwrap();
        assert_eq!(again.mesh.n_faces(), 8, "{format}");
    }
    assert!(tmp_files(dir.path()).is_empty());

    // A triangle outside the positions is refused before anything is written.
    let path = dir.path().join("bad.stl");
    let e =
        io::write_triangles(&path, None, &p, &[[0, 1, 6]], WriteOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::InvalidMesh { .. }), "{e}");
    assert!(!path.exists());
    assert!(tmp_files(dir.path()).is_empty());
}

#[cfg(unix)]
#[test]
fn atomic_writes_keep_the_permissions_of_the_replaced_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("x.bin");
    plateau::io::write_atomic(&f, b"one").unwrap();
    let fresh = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
    assert_ne!(
        fresh, 0o600,
        "a new file gets the usual 0666 less umask, not tempfile's 0600"
    );
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
    plateau::io::write_atomic(&f, b"two").unwrap();
    assert_eq!(
        std::fs::metadata(&f).unwrap().permissions().mode() & 0o777,
        0o640
    );
    assert_eq!(std::fs::read(&f).unwrap(), b"two");
}
