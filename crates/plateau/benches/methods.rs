//! The minimisers of `plateau::minimal` compared on the default catenoid problem (the cylinder
//! between unit circles at z = ±½, 64 vertices per circle, 16 rows): iterations and wall time
//! until the free area-gradient ratio (Corollary 48) is ≤ 1e-6, and the final area.
//!
//! Not a criterion bench: each method runs once per round (`PLATEAU_BENCH_ROUNDS`, default 3) and
//! the median time is printed as a Markdown table. `PLATEAU_BENCH_M` / `PLATEAU_BENCH_N` change the
//! cylinder, `PLATEAU_BENCH_TAU` (comma-separated multiples of the initial area) the MCF time steps.
//!
//! With `PLATEAU_BENCH_CMC=1` it instead relaxes the unit cube (n × n squares per face) at volume 1
//! with [`minimal::solve_cmc`] (Newton on the Lagrangian; `PLATEAU_BENCH_CMC_METHOD=ncg` for the
//! conjugate gradients, which stall from n = 16 on) for n = 2, 4, 8, 16, 32 to a ratio of 1e-8 and
//! prints area, multiplier and time against the round sphere of volume 1.
//!
//! Run: `cargo bench -p plateau --bench methods`.

use std::time::Instant;

use plateau::minimal::{self, default_time_step, MinimalProblem, MinimalResult, MinimalSettings};
use plateau::shapes::{self, Cylinder};

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn cmc_table() {
    use plateau::geometry::DVec3;
    use plateau::linalg::Condition;
    let sphere_area = (36.0 * std::f64::consts::PI).cbrt();
    let lambda = 2.0 / (3.0 / (4.0 * std::f64::consts::PI)).cbrt();
    println!("unit cube at volume 1, tolerance 1e-8; round sphere: area {sphere_area:.6}, λ = 2/R = {lambda:.6}\n");
    println!(
        "| n | vertices | stop | ratio | iterations | time (s) | area | area − sphere | λ | λ − 2/R | V − 1 |"
    );
    println!("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let method = match std::env::var("PLATEAU_BENCH_CMC_METHOD").as_deref() {
        Ok("ncg") => minimal::CmcMethod::Ncg,
        _ => minimal::CmcMethod::Newton,
    };
    println!("method {method:?}\n");
    for n in [2, 4, 8, 16, 32] {
        let c = shapes::cube(&shapes::Cube { n, size: 1.0 }).unwrap();
        let free = vec![Condition::Free; c.mesh.n_vertices()];
        let nv = c.mesh.n_vertices();
        let mp = MinimalProblem::new(c.mesh, c.positions, free).unwrap();
        let p = minimal::CmcProblem::new(mp, 1.0, DVec3::ZERO).unwrap();
        let settings = MinimalSettings {
            tolerance: 1e-8,
            max_iterations: 100_000,
            ..Default::default()
        };
        let t = Instant::now();
        let r = minimal::solve_cmc_using(&p, &settings, method, |_| {}).unwrap();
        let secs = t.elapsed().as_secs_f64();
        println!(
            "| {n} | {nv} | {:?} | {:.1e} | {} | {secs:.3} | {:.6} | {:.2e} | {:.6} | {:.2e} | {:.1e} |",
            r.result.stop,
            r.result.gradient_ratio,
            r.result.iterations,
            r.result.final_area,
            r.result.final_area - sphere_area,
            r.multiplier,
            r.multiplier - lambda,
            (r.volume - 1.0).abs()
        );
    }
}

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    if std::env::var("PLATEAU_BENCH_CMC").is_ok_and(|v| v == "1") {
        cmc_table();
        return;
    }
    let m = env_or("PLATEAU_BENCH_M", 64usize);
    let n = env_or("PLATEAU_BENCH_N", 16usize);
    let rounds = env_or("PLATEAU_BENCH_ROUNDS", 3usize).max(1);
    let taus: Vec<f64> = std::env::var("PLATEAU_BENCH_TAU")
        .unwrap_or_else(|_| "1".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let s = shapes::cylinder(&Cylinder {
        m,
        n,
        ..Default::default()
    })
    .expect("valid cylinder");
    let p = MinimalProblem::fixed_boundary(s.mesh, s.positions).expect("valid problem");
    let tol = 1e-6;
    let base = MinimalSettings {
        tolerance: tol,
        max_iterations: 200_000,
        ..Default::default()
    };
    let area0 = default_time_step(&p.mesh, &p.initial);
    type Method<'a> = (String, Box<dyn Fn() -> MinimalResult + 'a>);
    let mut methods: Vec<Method<'_>> = vec![
        (
            "Pinkall–Polthier + Newton".into(),
            Box::new(|| minimal::solve_minimal(&p, &base).unwrap()),
        ),
        (
            "Pinkall–Polthier alone".into(),
            Box::new(|| {
                minimal::pinkall_polthier(
                    &p,
                    &MinimalSettings {
                        newton: false,
                        ..base.clone()
                    },
                )
                .unwrap()
            }),
        ),
        (
            "Newton from the start".into(),
            Box::new(|| {
                minimal::solve_minimal(
                    &p,
                    &MinimalSettings {
                        switch_ratio: 1.0,
                        ..base.clone()
                    },
                )
                .unwrap()
            }),
        ),
        (
            "nonlinear CG (Polak–Ribière+)".into(),
            Box::new(|| minimal::nonlinear_cg(&p, &base).unwrap()),
        ),
        (
            "gradient descent (Armijo)".into(),
            Box::new(|| minimal::gradient_descent(&p, &base).unwrap()),
        ),
    ];
    for &k in &taus {
        let base = &base;
        let p = &p;
        methods.push((
            format!("implicit MCF, τ = {k}·area₀"),
            Box::new(move || minimal::mean_curvature_flow(p, base, k * area0).unwrap()),
        ));
    }
    println!(
        "catenoid problem: {} vertices, {} faces, tolerance {tol:e}, {rounds} round(s)\n",
        p.mesh.n_vertices(),
        p.mesh.n_faces()
    );
    println!("| method | converged | iterations | time (median, s) | final area | ratio |");
    println!("|---|---|---:|---:|---:|---:|");
    for (name, f) in &methods {
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..rounds {
            let t = Instant::now();
            let r = f();
            times.push(t.elapsed().as_secs_f64());
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let r = last.expect("at least one round");
        println!(
            "| {name} | {} | {} | {:.3} | {:.12} | {:.2e} |",
            r.converged,
            r.iterations,
            times[times.len() / 2],
            r.final_area,
            r.gradient_ratio
        );
    }
}
