//! Sparse Cholesky timings on the interior cotan Laplacian of a seeded jittered square grid with
//! the boundary fixed: symbolic analysis, numeric factorisation, solve with 3 right-hand sides and
//! numeric-only refactorisation, timed separately, for AMD and geometric nested dissection; plus
//! faer's high-level `solvers::Llt` for comparison with the low-level path used by
//! `linalg::Cholesky`.
//!
//! Sizes: `PLATEAU_BENCH_NX` (comma-separated grid resolutions, default `100,316` ≈ 10k and 100k
//! vertices; `1000` ≈ 1M).

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::SparseColMat;
use faer::{Mat, Par, Side};
use plateau::geometry::DVec3;
use plateau::linalg::nested_dissection::nested_dissection;
use plateau::linalg::{Cholesky, CholeskyOptions, SymbolicCholesky, SymmetricOrdering};

fn problem(nx: u32) -> (SparseColMat<usize, f64>, Vec<DVec3>) {
    let (mesh, pos) = common::grid(nx, nx, 0.6, 42);
    let (a, old) = common::restrict(
        &common::cotan_laplacian(&mesh, &pos),
        &common::interior(&mesh),
    );
    let pts = old.iter().map(|&v| pos.as_slice()[v]).collect();
    (a, pts)
}

fn rhs(n: usize) -> Mat<f64> {
    let mut rng = common::Rng(7);
    Mat::from_fn(n, 3, |_, _| rng.next_f64())
}

fn sizes() -> Vec<u32> {
    std::env::var("PLATEAU_BENCH_NX")
        .unwrap_or_else(|_| "100,316".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

fn bench_cholesky(c: &mut Criterion) {
    faer::set_global_parallelism(Par::Seq);
    for nx in sizes() {
        let (a, pts) = problem(nx);
        let n = a.nrows();
        let b = rhs(n);
        let mut group = c.benchmark_group(format!("cholesky/n={n}"));
        if n > 200_000 {
            group
                .sample_size(10)
                .measurement_time(Duration::from_secs(20));
        } else {
            group.sample_size(20);
        }
        group.bench_function("nd_ordering", |bench| {
            bench.iter(|| nested_dissection(black_box(a.symbolic()), &pts).unwrap())
        });
        let nd = nested_dissection(a.symbolic(), &pts).unwrap();
        for (name, ordering) in [
            ("amd", SymmetricOrdering::Amd),
            ("nd", SymmetricOrdering::Custom(nd)),
        ] {
            let opts = CholeskyOptions {
                ordering,
                ..Default::default()
            };
            group.bench_function(BenchmarkId::new("symbolic", name), |bench| {
                bench.iter(|| SymbolicCholesky::new(black_box(a.symbolic()), &opts).unwrap())
            });
            let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
            eprintln!(
                "n={n} ordering={name}: factor values {} (supernodal: {})",
                sym.factor_len(),
                sym.is_supernodal()
            );
            group.bench_function(BenchmarkId::new("numeric", name), |bench| {
                bench.iter(|| Cholesky::factor(&sym, black_box(a.as_ref())).unwrap())
            });
            let mut chol = Cholesky::factor(&sym, a.as_ref()).unwrap();
            group.bench_function(BenchmarkId::new("solve3", name), |bench| {
                bench.iter(|| {
                    let mut x = b.clone();
                    chol.solve_in_place(x.as_mut()).unwrap();
                    x
                })
            });
            group.bench_function(BenchmarkId::new("refactor", name), |bench| {
                bench.iter(|| chol.refactor(black_box(a.as_ref())).unwrap())
            });
            if n <= 200_000 && name == "amd" {
                // The high-level API: a fresh values buffer per factorisation.
                let hl = SymbolicLlt::try_new(a.symbolic(), Side::Lower).unwrap();
                group.bench_function("refactor_solve3/faer_solvers_llt", |bench| {
                    bench.iter(|| {
                        let llt = Llt::try_new_with_symbolic(hl.clone(), a.as_ref(), Side::Lower)
                            .unwrap();
                        let mut x = b.clone();
                        faer::linalg::solvers::SolveCore::solve_in_place_with_conj(
                            &llt,
                            faer::Conj::No,
                            x.as_mut(),
                        );
                        x
                    })
                });
                group.bench_function("refactor_solve3/plateau_cholesky", |bench| {
                    bench.iter(|| {
                        chol.refactor(a.as_ref()).unwrap();
                        let mut x = b.clone();
                        chol.solve_in_place(x.as_mut()).unwrap();
                        x
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench_cholesky);
criterion_main!(benches);
