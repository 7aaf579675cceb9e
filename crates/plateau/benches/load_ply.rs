//! Reading a binary PLY and building the validated [`SurfaceMesh`], phase by phase.
//!
//! The input is a closed torus grid of `n × n` vertices and `2n²` triangles with seeded jitter,
//! written once per run by `plateau::io::write_triangles` as binary little-endian PLY (`double x y
//! z`, `list uchar int vertex_indices`). The largest size goes to `$PLATEAU_BENCH_PLY` if set
//! (the other sizes beside it as `<stem>-<n>x<n>.ply`), otherwise into a temporary directory.
//! Three phases are timed separately for each size:
//!
//! - `read`: `plateau::io::read`, the file read and the parse into buffers;
//! - `from_triangles`: `SurfaceMesh::from_triangles` on triangles already in memory;
//! - `load`: `plateau::io::load`, both of the above plus the move into `Positions`.
//!
//! Throughput is reported per vertex. `benches/mesh_load_vs_libigl.sh` runs this bench and
//! libigl's Python bindings on the same file.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use plateau::geometry::DVec3;
use plateau::io::{self, Format, WriteOptions};
use plateau::mesh::SurfaceMesh;

/// Grid sizes of the sweep: about 100k and 1M vertices.
const SIZES: [usize; 2] = [316, 1000];

/// A torus grid with `n × n` vertices, closed, coherently oriented, jittered by a seeded xorshift.
fn torus(n: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64 ^ n as u64;
    let mut jitter = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e-4
    };
    let (big, small) = (1.0, 0.3);
    let tau = std::f64::consts::TAU;
    let mut positions = Vec::with_capacity(n * n);
    for i in 0..n {
        let u = tau * i as f64 / n as f64;
        for j in 0..n {
            let v = tau * j as f64 / n as f64;
            let rho = big + small * v.cos();
            positions.push(DVec3::new(
                rho * u.cos() + jitter(),
                rho * u.sin() + jitter(),
                small * v.sin() + jitter(),
            ));
        }
    }
    let id = |i: usize, j: usize| ((i % n) * n + j % n) as u32;
    let mut triangles = Vec::with_capacity(2 * n * n);
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    (positions, triangles)
}

/// Where the file of grid size `n` goes.
fn ply_path(n: usize, tmp: &Path) -> PathBuf {
    let largest = *SIZES.iter().max().expect("sizes");
    match std::env::var_os("PLATEAU_BENCH_PLY") {
        Some(p) if n == largest => PathBuf::from(p),
        Some(p) => {
            let p = PathBuf::from(p);
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("torus");
            p.with_file_name(format!("{stem}-{n}x{n}.ply"))
        }
        None => tmp.join(format!("torus-{n}x{n}.ply")),
    }
}

fn bench_load_ply(c: &mut Criterion) {
    let tmp = tempfile::tempdir().expect("temporary directory");
    let mut group = c.benchmark_group("load_ply");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(2));
    group.measurement_time(Duration::from_secs(10));
    for n in SIZES {
        let (positions, triangles) = torus(n);
        let n_vertices = positions.len();
        let path = ply_path(n, tmp.path());
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).expect("create the directory for the PLY file");
        }
        let binary = WriteOptions::default();
        io::write_triangles(&path, Some(Format::Ply), &positions, &triangles, binary)
            .expect("write the PLY file");
        eprintln!(
            "{}: {} vertices, {} triangles",
            path.display(),
            n_vertices,
            triangles.len()
        );
        let id = format!("{n_vertices}v");
        group.throughput(Throughput::Elements(n_vertices as u64));

        // The PLY reader may be missing from this build; then only the connectivity is timed.
        let parsed = io::read(&path, Some(Format::Ply));
        match &parsed {
            Ok(b) => {
                assert_eq!(b.positions.len(), n_vertices, "vertices read back");
                assert_eq!(b.triangles, triangles, "triangles read back");
                group.bench_with_input(BenchmarkId::new("read", &id), &path, |bench, path| {
                    bench.iter(|| io::read(black_box(path), Some(Format::Ply)).expect("read"))
                });
            }
            Err(e) => eprintln!("skipping read and load: {e}"),
        }

        group.bench_with_input(
            BenchmarkId::new("from_triangles", &id),
            &triangles,
            |bench, tris| {
                bench.iter(|| {
                    SurfaceMesh::from_triangles(n_vertices, black_box(tris)).expect("valid torus")
                })
            },
        );

        if parsed.is_ok() {
            group.bench_with_input(BenchmarkId::new("load", &id), &path, |bench, path| {
                bench.iter(|| io::load(black_box(path), Some(Format::Ply)).expect("load"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_load_ply);
criterion_main!(benches);
