//! Assembly of the cotangent stiffness and lumped mass from scratch, and re-filling stiffness
//! values into an existing pattern, on seeded jittered tori of about 10k, 100k and 1M vertices;
//! plus a plain memory copy of the same byte count as the refill's and the assembly's minimal
//! memory traffic (the memory-traffic floor); and the area gradient (Polthier eq. (3.3)), which
//! the minimal-surface solvers evaluate at every trial surface.

mod bench_mesh;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use plateau::fem;
use plateau::geometry::{self, DVec3};
use std::hint::black_box;
use std::time::Duration;

fn operators(c: &mut Criterion) {
    for (label, nx, ny) in bench_mesh::SIZES {
        let (mesh, pos) = bench_mesh::jittered_torus(nx, ny, 2026);
        let (n, nf, ne) = (mesh.n_vertices(), mesh.n_faces(), mesh.n_edges());
        let moved = pos.map(|p| *p * 1.01 + DVec3::new(0.0, 0.0, 1e-3 * p.x));
        let pattern = fem::P1Pattern::new(&mesh);
        let nnz = pattern.nnz();
        let mut values = vec![0.0; nnz];

        let mut g = c.benchmark_group(format!("operators/{label}"));
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(if n > 500_000 { 8 } else { 3 }))
            .throughput(Throughput::Elements(n as u64));

        g.bench_function(BenchmarkId::new("assemble_cotan_and_lumped_mass", n), |b| {
            b.iter(|| {
                let l = fem::p1_stiffness(black_box(&mesh), black_box(&pos)).unwrap();
                let m = fem::p1_mass_lumped(&mesh, &pos).unwrap();
                black_box((l, m))
            })
        });
        g.bench_function(BenchmarkId::new("refill_cotan", n), |b| {
            b.iter(|| {
                pattern
                    .stiffness_values(black_box(&mesh), black_box(&moved), &mut values)
                    .unwrap();
                black_box(&values);
            })
        });
        g.bench_function(BenchmarkId::new("pattern_only", n), |b| {
            b.iter(|| black_box(fem::P1Pattern::new(black_box(&mesh))))
        });
        g.bench_function(BenchmarkId::new("area_gradient", n), |b| {
            b.iter(|| black_box(geometry::area_gradient(black_box(&mesh), black_box(&moved))))
        });

        // Minimal traffic of a refill: read positions, triangles, halfedge slots, diagonal slots
        // and column pointers; write the values once.
        let refill_bytes = 24 * n + 12 * nf + 24 * nf + 4 * n + 8 * (n + 1) + 8 * nnz;
        // Of an assembly: read positions, triangles and one halfedge per edge; write column
        // pointers, row indices, values and the lumped mass.
        let assemble_bytes = 24 * n + 12 * nf + 4 * ne + 8 * (n + 1) + 16 * nnz + 8 * n;
        for (what, bytes) in [
            ("copy_refill_bytes", refill_bytes),
            ("copy_assemble_bytes", assemble_bytes),
        ] {
            // A copy of B/2 bytes reads B/2 and writes B/2: B bytes of traffic.
            let half = bytes / 16;
            let src = vec![1u64; half];
            let mut dst = vec![0u64; half];
            g.bench_function(BenchmarkId::new(what, n), |b| {
                b.iter(|| {
                    dst.copy_from_slice(black_box(&src));
                    black_box(&dst);
                })
            });
        }
        g.finish();
        println!("{label}: |V| = {n}, |F| = {nf}, nnz = {nnz}, refill traffic {refill_bytes} B, assembly traffic {assemble_bytes} B");
    }
}

criterion_group!(benches, operators);
criterion_main!(benches);
