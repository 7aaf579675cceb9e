//! Pinkall–Polthier steps (Polthier Algorithm 55) on the catenoid problem: one step
//! $M_i \mapsto F_i(M_i)$ (cotangent refill, numeric refactorisation, solve with 3 right-hand
//! sides) on a cylinder between unit circles at z = ±½, and the whole solve (Pinkall–Polthier
//! phase, then Newton) to a gradient ratio of 1e-10.
//!
//! Sizes: `PLATEAU_BENCH_M` (comma-separated vertices per circle, default `200,448`; the cylinder
//! has m/4 rows, so ≈ 10k and 50k vertices).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use plateau::minimal::{solve_minimal, MinimalProblem, MinimalSettings, PinkallPolthier};
use plateau::shapes::{self, Cylinder};

fn sizes() -> Vec<usize> {
    std::env::var("PLATEAU_BENCH_M")
        .unwrap_or_else(|_| "200,448".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

fn problem(m: usize) -> MinimalProblem {
    let s = shapes::cylinder(&Cylinder {
        m,
        n: m / 4 - 1,
        ..Default::default()
    })
    .unwrap();
    MinimalProblem::fixed_boundary(s.mesh, s.positions).unwrap()
}

fn bench_minimal(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    for m in sizes() {
        let p = problem(m);
        let n = p.mesh.n_vertices();
        let mut group = c.benchmark_group(format!("minimal/V={n}"));
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(10));
        let t = Instant::now();
        let mut pp = PinkallPolthier::new(&p.mesh, &p.conditions).unwrap();
        eprintln!(
            "V={n}: analysis (pattern + symbolic) {:.3} s",
            t.elapsed().as_secs_f64()
        );
        // Step from an iterate a few steps in, so the timed metric is not the flat cylinder's.
        let mut m_i = p.initial.clone();
        for _ in 0..3 {
            m_i = pp.step(&p.mesh, &m_i).unwrap().image;
        }
        group.bench_function("pinkall_polthier_step", |b| {
            b.iter(|| pp.step(&p.mesh, black_box(&m_i)).unwrap())
        });
        group.finish();
        let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
        let pp_steps = r
            .history
            .iter()
            .filter(|h| h.phase == plateau::minimal::Phase::PinkallPolthier)
            .count();
        eprintln!(
            "V={n}: solve_minimal converged={} ratio {:.2e}: {} PP steps in {:.3} s, {} Newton steps in {:.3} s, area {:.12}",
            r.converged,
            r.gradient_ratio,
            pp_steps,
            r.pinkall_polthier_seconds,
            r.iterations - pp_steps,
            r.newton_seconds,
            r.final_area
        );
    }
}

criterion_group!(benches, bench_minimal);
criterion_main!(benches);
