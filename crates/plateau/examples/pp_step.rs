//! Times one Pinkall–Polthier step (Polthier Algorithm 55: the discrete harmonic map
//! $F_i: M_i \to M_{i+1}$ with the boundary held, eq. (2.7)–(2.8) stiffness on the metric of
//! $M_i$) on a mesh read from a file, for comparison with `benches/pp_step_python.py` on the
//! same file.
//!
//! `cargo run --release -p plateau --example pp_step -- MESH [WARM] [REPS]`
//!
//! Every boundary vertex is fixed. After the analysis (stiffness pattern and symbolic
//! factorisation, once per mesh) it takes WARM steps (default 3) from the mesh, printing the area
//! after each so the two implementations can be checked against each other, then times REPS
//! (default 11) consecutive steps of the iteration from that iterate (M_i → M_{i+1} → …), twice:
//! as `plateau solve` runs them, refactoring numerically on every step (`step_s`), and with the
//! last factorisation preconditioning CG on the next matrix (`FactorReuse`: `reuse_step_s`, with
//! how many steps had to factor and the CG iterations). Each step is
//! cotangent refill + solve with 3 right-hand sides. faer runs `Par::Seq`; a reduced system of
//! `DirichletOptions::split_min` unknowns or more (5k by default, as in `plateau solve`) is split
//! at the first cut of a nested dissection of the mesh into two halves on two threads. Prints one
//! JSON object.

use std::path::PathBuf;
use std::time::Instant;

use plateau::geometry;
use plateau::linalg::dirichlet::DISSECTION_SPLIT_MIN_UNKNOWNS;
use plateau::linalg::{DirichletOptions, FactorReuse};
use plateau::minimal::{MinimalProblem, PinkallPolthier};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = PathBuf::from(args.first().ok_or("usage: pp_step MESH [WARM] [REPS]")?);
    let warm: usize = args.get(1).map_or(Ok(3), |s| s.parse())?;
    let reps: usize = args.get(2).map_or(Ok(11), |s| s.parse())?;
    faer::set_global_parallelism(faer::Par::Seq);

    let m = plateau::io::load(&path, None)?;
    let p = MinimalProblem::fixed_boundary(m.mesh, m.positions)?;
    // PP_STEP_SPLIT_AT=levels splits across a breadth-first level structure with AMD halves
    // instead of at the first cut of a nested dissection of the initial positions (as
    // `plateau solve` does).
    let split_points = match std::env::var("PP_STEP_SPLIT_AT").as_deref() {
        Ok("levels") => None,
        Ok("dissection") | Err(_) => Some(p.initial.as_slice().to_vec()),
        Ok(other) => {
            return Err(format!("PP_STEP_SPLIT_AT: levels or dissection, not {other}").into())
        }
    };
    // PP_STEP_SPLIT_MIN=N splits reduced systems of N unknowns or more across a separator
    // (`DirichletOptions::split_min`), "never" factors them whole; unset, the default for the
    // separator's kind.
    let split_min = match std::env::var("PP_STEP_SPLIT_MIN") {
        Ok(s) if s == "never" => None,
        Ok(s) => Some(s.parse()?),
        Err(_) if split_points.is_some() => Some(DISSECTION_SPLIT_MIN_UNKNOWNS),
        Err(_) => DirichletOptions::default().split_min,
    };
    let split_at = if split_points.is_some() {
        "dissection"
    } else {
        "levels"
    };
    let options = DirichletOptions {
        split_min,
        split_points,
        ..Default::default()
    };
    let t = Instant::now();
    let mut pp = PinkallPolthier::with_options(&p.mesh, &p.conditions, &options)?;
    let analysis = t.elapsed().as_secs_f64();
    let reuse = DirichletOptions {
        reuse: Some(FactorReuse::default()),
        ..options.clone()
    };
    let mut reusing = PinkallPolthier::with_options(&p.mesh, &p.conditions, &reuse)?;

    let mut m_i = p.initial.clone();
    let mut areas = Vec::with_capacity(warm);
    for _ in 0..warm {
        m_i = pp.step(&p.mesh, &m_i)?.image;
        areas.push(geometry::total_area(&p.mesh, &m_i));
    }
    let start = m_i.clone();
    let median = |mut t: Vec<f64>| {
        t.sort_by(f64::total_cmp);
        (
            t.get(t.len() / 2).copied().unwrap_or(f64::NAN),
            t.first().copied().unwrap_or(f64::NAN),
        )
    };
    // As the solver runs them: a numeric refactorisation per step.
    let mut times = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t = Instant::now();
        let s = pp.step(&p.mesh, std::hint::black_box(&m_i))?;
        times.push(t.elapsed().as_secs_f64());
        m_i = s.image;
    }
    let (step, min_step) = median(times);
    // The same iterates with the last factorisation as CG preconditioner.
    let mut m_i = start;
    reusing.step(&p.mesh, &m_i)?; // its first factorisation, as in the warm-up above
    let (mut times, mut factored, mut cg) = (Vec::with_capacity(reps), 0, 0);
    for _ in 0..reps {
        let t = Instant::now();
        let s = reusing.step(&p.mesh, std::hint::black_box(&m_i))?;
        times.push(t.elapsed().as_secs_f64());
        let stats = reusing.last_solve();
        factored += usize::from(stats.factored);
        cg += stats.cg_iterations;
        m_i = s.image;
    }
    let (reuse_step, _) = median(times);
    let areas: Vec<String> = areas.iter().map(|a| format!("{a:.17e}")).collect();
    println!(
        "{{\"impl\": \"plateau\", \"split_min\": {}, \"split_at\": \"{split_at}\", \"vertices\": {}, \"analysis_s\": {analysis:.6}, \"step_s\": {step:.6}, \"min_step_s\": {min_step:.6}, \"reuse_step_s\": {reuse_step:.6}, \"reuse_factored_steps\": {factored}, \"reuse_cg_iterations\": {cg}, \"reps\": {reps}, \"areas\": [{}]}}",
        split_min.map_or("null".to_string(), |m| m.to_string()),
        p.mesh.n_vertices(),
        areas.join(", ")
    );
    Ok(())
}
