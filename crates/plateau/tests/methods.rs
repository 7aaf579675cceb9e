//! The alternative minimisers (gradient descent, Polak–Ribière+ NCG, Dziuk's implicit mean
//! curvature flow) against the Pinkall–Polthier + Newton solver, and constant mean curvature:
//! area minimisation at prescribed volume (Polthier §3.2, eq. (3.3) and (3.5)).

use plateau::geometry::{self, DVec3, Positions};
use plateau::linalg::Condition;
use plateau::minimal::{
    self, area_change, default_time_step, gradient_descent, mean_curvature_flow, nonlinear_cg,
    solve_cmc, solve_cmc_using, solve_minimal, volume_multiplier, CmcMethod, CmcProblem,
    MinimalError, MinimalProblem, MinimalResult, MinimalSettings, Phase, StopReason,
};
use plateau::shapes::{self, Cylinder};
use std::f64::consts::PI;

/// The catenoid problem: the cylinder between unit circles at z = ±½, boundary fixed.
fn catenoid_problem(m: usize, n: usize) -> MinimalProblem {
    let s = shapes::cylinder(&Cylinder {
        m,
        n,
        ..Default::default()
    })
    .unwrap();
    MinimalProblem::fixed_boundary(s.mesh, s.positions).unwrap()
}

fn settings(tolerance: f64) -> MinimalSettings {
    MinimalSettings {
        tolerance,
        max_iterations: 20_000,
        ..Default::default()
    }
}

fn check_run(name: &str, r: &MinimalResult, phase: Phase, reference_area: f64) {
    assert!(
        r.converged && r.stop == StopReason::Converged,
        "{name}: {:?}, ratio {:e}",
        r.stop,
        r.gradient_ratio
    );
    assert!(
        r.gradient_ratio <= 1e-6,
        "{name}: ratio {:e}",
        r.gradient_ratio
    );
    assert!(r.history.iter().all(|h| h.phase == phase), "{name}");
    assert_eq!(r.iterations, r.history.len());
    let rel = (r.final_area - reference_area).abs() / reference_area;
    assert!(
        rel <= 1e-8,
        "{name}: area {} vs Pinkall–Polthier + Newton {reference_area}: relative {rel:e}",
        r.final_area
    );
    // The recorded ratio is the free gradient norm of the final surface over the initial one.
    let g = geometry::area_gradient(&catenoid_problem(16, 4).mesh, &r.positions);
    let gn = minimal::free_gradient_norm(&catenoid_problem(16, 4).conditions, &g);
    assert!(
        (gn - r.final_gradient_norm).abs() <= 1e-15 + 1e-12 * gn,
        "{name}"
    );
}

#[test]
fn every_method_reaches_the_pinkall_polthier_newton_area_on_a_coarse_catenoid() {
    let p = catenoid_problem(16, 4);
    let reference = solve_minimal(&p, &settings(1e-10)).unwrap();
    assert!(reference.converged);
    let s = settings(1e-6);
    let gd = gradient_descent(&p, &s).unwrap();
    check_run(
        "gradient descent",
        &gd,
        Phase::GradientDescent,
        reference.final_area,
    );
    let cg = nonlinear_cg(&p, &s).unwrap();
    check_run("NCG", &cg, Phase::Ncg, reference.final_area);
    let tau = default_time_step(&p.mesh, &p.initial);
    let mcf = mean_curvature_flow(&p, &s, tau).unwrap();
    check_run("MCF", &mcf, Phase::Mcf, reference.final_area);
    // The methods differ as their conditioning says: NCG needs far fewer steps than descent.
    assert!(
        cg.iterations * 5 < gd.iterations,
        "{} vs {}",
        cg.iterations,
        gd.iterations
    );
    // The boundary never moves, and the armijo search keeps descent monotone.
    for r in [&gd, &cg, &mcf] {
        for v in p.mesh.vertices().filter(|&v| p.mesh.is_boundary_vertex(v)) {
            assert_eq!(r.positions[v], p.initial[v]);
        }
        assert!(r.area_increases.is_empty());
    }
}

#[test]
fn implicit_mcf_with_fixed_boundary_decreases_the_area_monotonically() {
    // A coarse and a finer catenoid problem, small and large time steps.
    for (m, n) in [(16, 4), (32, 8)] {
        let p = catenoid_problem(m, n);
        let a0 = geometry::total_area(&p.mesh, &p.initial);
        for tau in [0.01 * a0, a0, 100.0 * a0] {
            let r = mean_curvature_flow(
                &p,
                &MinimalSettings {
                    max_iterations: 40,
                    tolerance: 0.0,
                    ..Default::default()
                },
                tau,
            )
            .unwrap();
            assert_eq!(r.iterations, 40);
            let mut prev = r.initial_area;
            for h in &r.history {
                // E_D(x_{n+1}) + |x_{n+1} − x_n|²/(2τ) ≤ area(M_n) and area(M_{n+1}) ≤ E_D(x_{n+1}).
                let ed = h.dirichlet_energy.unwrap();
                assert!(
                    ed <= prev * (1.0 + 1e-14),
                    "{m}×{n} τ={tau}: E_D {ed} > area {prev}"
                );
                assert!(
                    h.area <= ed * (1.0 + 1e-14),
                    "{m}×{n} τ={tau}: area {} > E_D {ed}",
                    h.area
                );
                assert!(
                    h.area < prev,
                    "{m}×{n} τ={tau}, step {}: area did not decrease",
                    h.iteration
                );
                prev = h.area;
            }
            assert!(r.area_increases.is_empty());
        }
    }
}

/// A lifted unit square whose left side slides on the y-axis (`OnLine`) and whose right side
/// moves in the plane x = 1 (`InPlane`), the rest of the boundary fixed in z = 0.
fn constrained_square() -> MinimalProblem {
    let s = shapes::grid(&shapes::Grid {
        nx: 6,
        ny: 6,
        ..Default::default()
    })
    .unwrap();
    let mut start = s.positions.clone();
    let conditions: Vec<Condition> = s
        .mesh
        .vertices()
        .map(|v| {
            let q = s.positions[v];
            let inner_y = q.y > 0.0 && q.y < 1.0;
            if !s.mesh.is_boundary_vertex(v) {
                start[v].z = 0.2 * (PI * q.x).sin() * (PI * q.y).sin();
                start[v].y += 0.03 * (PI * q.x).sin();
                Condition::Free
            } else if q.x == 0.0 && inner_y {
                start[v] += DVec3::new(0.05, 0.02 * (PI * q.y).sin(), 0.1);
                Condition::OnLine {
                    point: DVec3::ZERO,
                    direction: DVec3::Y,
                }
            } else if q.x == 1.0 && inner_y {
                start[v] += DVec3::new(0.0, 0.04 * (PI * q.y).sin(), 0.15 * (PI * q.y).sin());
                Condition::InPlane {
                    point: DVec3::new(1.0, 0.0, 0.0),
                    normal: DVec3::new(2.0, 0.0, 0.0),
                }
            } else {
                Condition::Fixed(q)
            }
        })
        .collect();
    MinimalProblem::new(s.mesh, start, conditions).unwrap()
}

#[test]
fn gradient_descent_keeps_sliding_and_planar_vertices_on_their_line_and_plane() {
    let p = constrained_square();
    let mut worst = 0.0f64;
    let mut check = |x: &Positions| {
        for (v, c) in p.mesh.vertices().zip(&p.conditions) {
            let q = x[v];
            let off = match c {
                Condition::OnLine { .. } => q.x.abs().max(q.z.abs()),
                Condition::InPlane { .. } => (q.x - 1.0).abs(),
                _ => 0.0,
            };
            worst = worst.max(off);
        }
    };
    let s = settings(1e-6);
    let mut iterates = Vec::new();
    let r = minimal::gradient_descent_observed(&p, &s, |h| iterates.push(h.iteration)).unwrap();
    assert!(r.converged, "ratio {:e}", r.gradient_ratio);
    assert_eq!(iterates.len(), r.iterations);
    check(&r.positions);
    let cg = nonlinear_cg(&p, &s).unwrap();
    assert!(cg.converged);
    check(&cg.positions);
    assert!(
        worst <= 1e-14,
        "a constrained vertex left its line or plane by {worst:e}"
    );
    // The solution is the flat unit square: the free boundary arcs slide back into place.
    assert!((r.final_area - 1.0).abs() < 1e-10, "area {}", r.final_area);
    assert!(
        (cg.final_area - 1.0).abs() < 1e-10,
        "area {}",
        cg.final_area
    );
    // The sliding vertices actually moved along their line and plane (not only projected).
    let moved = p
        .mesh
        .vertices()
        .filter(|&v| !matches!(p.conditions[v.idx()], Condition::Free | Condition::Fixed(_)))
        .map(|v| (r.positions[v] - p.initial[v]).length())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3);
}

#[test]
fn area_change_is_the_area_difference_without_cancellation() {
    let p = catenoid_problem(16, 4);
    let g = geometry::area_gradient(&p.mesh, &p.initial);
    let a0 = geometry::total_area(&p.mesh, &p.initial);
    for t in [1e-2, 1e-1] {
        let y: Positions = p
            .initial
            .as_slice()
            .iter()
            .zip(g.as_slice())
            .map(|(x, g)| *x - t * *g)
            .collect();
        let exact = geometry::total_area(&p.mesh, &y) - a0;
        let fast = area_change(&p.mesh, &p.initial, &y);
        assert!(
            (exact - fast).abs() <= 1e-13,
            "t = {t}: {exact:e} vs {fast:e}"
        );
    }
    // A displacement so small that the difference of totals is pure rounding: the change is the
    // first-order term ⟨∇A, δ⟩ (eq. (3.3)) to many digits.
    let t = 1e-13;
    let y: Positions = p
        .initial
        .as_slice()
        .iter()
        .zip(g.as_slice())
        .map(|(x, g)| *x - t * *g)
        .collect();
    let delta: Vec<DVec3> = y
        .as_slice()
        .iter()
        .zip(p.initial.as_slice())
        .map(|(a, b)| *a - *b)
        .collect();
    let first_order: f64 = g
        .as_slice()
        .iter()
        .zip(&delta)
        .map(|(g, d)| g.dot(*d))
        .sum();
    let fast = area_change(&p.mesh, &p.initial, &y);
    assert!(first_order < 0.0);
    assert!(
        ((fast - first_order) / first_order).abs() < 1e-9,
        "{fast:e} vs {first_order:e}"
    );
}

fn cube(n: usize) -> MinimalProblem {
    let c = shapes::cube(&shapes::Cube { n, size: 1.0 }).unwrap();
    let free = vec![Condition::Free; c.mesh.n_vertices()];
    MinimalProblem::new(c.mesh, c.positions, free).unwrap()
}

#[test]
fn a_cube_relaxed_at_volume_one_tends_to_the_round_sphere() {
    let sphere_area = (36.0 * PI).cbrt(); // area of the ball of volume 1
    let radius = (3.0 / (4.0 * PI)).cbrt();
    let mut areas = Vec::new();
    let mut multipliers = Vec::new();
    for n in [2, 4, 8] {
        let p = CmcProblem::new(cube(n), 1.0, DVec3::ZERO).unwrap();
        // The conjugate-gradient path reaches the same surface as Newton's default.
        let ncg = solve_cmc_using(&p, &settings(1e-8), CmcMethod::Ncg, |_| {}).unwrap();
        assert!(ncg.result.converged, "n = {n}: {:?}", ncg.result.stop);
        assert!(ncg.result.history.iter().all(|h| h.phase == Phase::Ncg));
        let r = solve_cmc(&p, &settings(1e-8)).unwrap();
        let res = &r.result;
        assert!(
            res.converged,
            "n = {n}: {:?} ratio {:e}",
            res.stop, res.gradient_ratio
        );
        assert!(res.history.iter().all(|h| h.phase == Phase::Newton));
        let rel = (ncg.result.final_area - res.final_area).abs() / res.final_area;
        assert!(
            rel < 1e-9,
            "n = {n}: NCG area {} vs Newton {}",
            ncg.result.final_area,
            res.final_area
        );
        assert!((ncg.multiplier - r.multiplier).abs() < 1e-6 * r.multiplier);
        assert!(
            (r.volume - 1.0).abs() <= 1e-12,
            "n = {n}: volume {}",
            r.volume
        );
        // Every accepted iterate holds the volume, not only the last.
        assert!((res.initial_area - 6.0).abs() < 1e-12);
        assert!(res.final_area < 6.0 && res.final_area > sphere_area);
        // Euler's relation at a critical point of a closed surface: λ = 2A/(3V).
        let euler = 2.0 * res.final_area / (3.0 * r.volume);
        assert!(
            (r.multiplier - euler).abs() < 1e-6 * euler,
            "n = {n}: λ {} vs 2A/3V {euler}",
            r.multiplier
        );
        assert_eq!(r.mean_curvature, 0.5 * r.multiplier);
        let discrete = volume_multiplier(
            &p.minimal.mesh,
            &res.positions,
            &p.minimal.conditions,
            DVec3::new(3.0, -1.0, 2.0), // a closed surface: the reference does not matter
        )
        .unwrap();
        assert!((discrete - r.multiplier).abs() < 1e-12 * r.multiplier);
        areas.push(res.final_area);
        multipliers.push(r.multiplier);
    }
    let errs: Vec<f64> = areas.iter().map(|a| a - sphere_area).collect();
    assert!(errs[0] > errs[1] && errs[1] > errs[2], "areas {areas:?}");
    // Second order in h = 1/n: the error falls by about 4 per halving.
    for w in errs.windows(2) {
        let rate = (w[0] / w[1]).log2();
        assert!(
            (1.5..2.6).contains(&rate),
            "observed order {rate} from {errs:?}"
        );
    }
    assert!(errs[2] < 0.01 * sphere_area, "{areas:?}");
    let target = 2.0 / radius; // λ = 2/R = 2H on the sphere
    let lerr: Vec<f64> = multipliers.iter().map(|l| (l - target).abs()).collect();
    assert!(
        lerr[2] < lerr[0] && lerr[2] < 0.01 * target,
        "{multipliers:?} vs {target}"
    );
}

/// The largest $|\nabla_v A - \lambda\nabla_v V|$ over the vertices of a closed free surface,
/// from the gradients of Polthier eq. (3.3) and (3.5) directly.
fn lagrangian_residual(p: &MinimalProblem, pos: &Positions, lambda: f64) -> f64 {
    let ga = geometry::area_gradient(&p.mesh, pos);
    let gv = geometry::volume_gradient(&p.mesh, pos);
    ga.as_slice()
        .iter()
        .zip(gv.as_slice())
        .map(|(a, v)| (*a - lambda * *v).length())
        .fold(0.0, f64::max)
}

#[test]
fn the_finer_cube_at_volume_one_converges_to_the_sphere_with_lambda_two_over_r() {
    // n = 16 (1538 vertices), where the conjugate gradients stall near the cube's corners.
    let radius = (3.0 / (4.0 * PI)).cbrt(); // the ball of volume 1
    let sphere_area = 4.0 * PI * radius * radius;
    let mp = cube(16);
    let p = CmcProblem::new(mp.clone(), 1.0, DVec3::ZERO).unwrap();
    let tolerance = 1e-10;
    let r = solve_cmc(&p, &settings(tolerance)).unwrap();
    let res = &r.result;
    assert!(
        res.stop == StopReason::Converged && res.converged,
        "{:?} after {} iterations, ratio {:e}",
        res.stop,
        res.iterations,
        res.gradient_ratio
    );
    assert!(
        res.gradient_ratio <= tolerance,
        "ratio {:e}",
        res.gradient_ratio
    );
    assert!(res.iterations < 100, "{} iterations", res.iterations);
    assert!((r.volume - 1.0).abs() <= 1e-12, "volume {}", r.volume);
    // Critical at volume 1, measured independently of the solver: the Lagrangian gradient
    // ∇A − λ∇V with the reported λ, against that of the cube (volume 1 already, so the start).
    let lambda0 = volume_multiplier(&mp.mesh, &mp.initial, &mp.conditions, DVec3::ZERO).unwrap();
    let r0 = lagrangian_residual(&mp, &mp.initial, lambda0);
    let r1 = lagrangian_residual(&mp, &res.positions, r.multiplier);
    assert!(
        r1 <= 1.01 * tolerance * r0,
        "residual {r1:e} vs initial {r0:e}"
    );
    // Above the round sphere's area (the isoperimetric inequality) and within 1e-3 of it.
    let rel = (res.final_area - sphere_area) / sphere_area;
    assert!(
        rel > 0.0 && rel < 1e-3,
        "area {} vs sphere {sphere_area}",
        res.final_area
    );
    // λ = 2/R = 2H: a sign error or λ = H = 1/R would be off by 100% or 50%.
    let target = 2.0 / radius;
    assert!(
        (r.multiplier - target).abs() < 1e-2 * target,
        "λ {} vs 2/R = {target}",
        r.multiplier
    );
    assert!((r.mean_curvature - 1.0 / radius).abs() < 1e-2 / radius);
    // Euler's relation for the homogeneous A and V at a critical point: λ = 2A/(3V).
    let euler = 2.0 * res.final_area / (3.0 * r.volume);
    assert!(
        (r.multiplier - euler).abs() < 1e-9 * euler,
        "λ {} vs {euler}",
        r.multiplier
    );
    // The vertices lie near the sphere of radius R about their centroid.
    let n = res.positions.len() as f64;
    let centre = res
        .positions
        .as_slice()
        .iter()
        .fold(DVec3::ZERO, |s, q| s + *q)
        / n;
    let worst = res
        .positions
        .as_slice()
        .iter()
        .map(|q| ((*q - centre).length() - radius).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5e-3 * radius, "distance to the sphere {worst:e}");
}

#[test]
fn symmetric_polyhedra_are_critical_with_the_exact_multiplier() {
    // Regular octahedron of circumradius r: A = 4√3 r², V = 4r³/3, so λ = 2A/(3V) = 2√3/r.
    for r in [1.0, 0.5] {
        let o = shapes::octahedron(&shapes::Octahedron { radius: r }).unwrap();
        let free = vec![Condition::Free; 6];
        let lam = volume_multiplier(&o.mesh, &o.positions, &free, DVec3::ZERO).unwrap();
        assert!((lam - 2.0 * 3f64.sqrt() / r).abs() < 1e-13 / r, "λ {lam}");
        let mp = MinimalProblem::new(o.mesh, o.positions, free).unwrap();
        let p = CmcProblem::new(mp, 4.0 * r * r * r / 3.0, DVec3::ZERO).unwrap();
        let res = solve_cmc(&p, &MinimalSettings::default()).unwrap();
        assert_eq!(res.result.stop, StopReason::AlreadyConverged);
        assert_eq!(res.result.iterations, 0);
        assert!((res.multiplier - lam).abs() < 1e-13 * lam);
    }
    // The icosahedron (icosphere level 0) of circumradius 1, edge a = 4/√(10 + 2√5):
    // A = 5√3 a², V = 5(3 + √5)a³/12.
    let ico = shapes::icosphere(&shapes::Icosphere {
        level: 0,
        ..Default::default()
    })
    .unwrap();
    let a = 4.0 / (10.0 + 2.0 * 5f64.sqrt()).sqrt();
    let (area, vol) = (
        5.0 * 3f64.sqrt() * a * a,
        5.0 * (3.0 + 5f64.sqrt()) * a.powi(3) / 12.0,
    );
    let free = vec![Condition::Free; ico.mesh.n_vertices()];
    let lam = volume_multiplier(&ico.mesh, &ico.positions, &free, DVec3::ZERO).unwrap();
    assert!((lam - 2.0 * area / (3.0 * vol)).abs() < 1e-13, "λ {lam}");
    // Critical: ∇A = λ∇V at every vertex.
    let ga = geometry::area_gradient(&ico.mesh, &ico.positions);
    let gv = geometry::volume_gradient(&ico.mesh, &ico.positions);
    for v in ico.mesh.vertices() {
        assert!((ga[v] - lam * gv[v]).length() < 1e-14, "{v}");
    }
}

#[test]
fn a_finer_icosphere_relaxes_at_fixed_volume_with_the_multiplier_near_two_over_r() {
    let s = shapes::icosphere(&shapes::Icosphere {
        level: 2,
        ..Default::default()
    })
    .unwrap();
    let v0 = geometry::enclosed_volume(&s.mesh, &s.positions).unwrap();
    let a0 = geometry::total_area(&s.mesh, &s.positions);
    let free = vec![Condition::Free; s.mesh.n_vertices()];
    let lam0 = volume_multiplier(&s.mesh, &s.positions, &free, DVec3::ZERO).unwrap();
    let mp = MinimalProblem::new(s.mesh, s.positions, free).unwrap();
    let r = solve_cmc(
        &CmcProblem::new(mp, v0, DVec3::ZERO).unwrap(),
        &settings(1e-9),
    )
    .unwrap();
    assert!(r.result.converged);
    assert!((r.volume - v0).abs() < 1e-12 * v0);
    // Nearly critical already: the area falls only slightly, and λ hardly moves.
    assert!(r.result.final_area <= a0 && r.result.final_area > a0 * (1.0 - 1e-3));
    assert!((r.multiplier - lam0).abs() < 1e-2 * lam0);
    let euler = 2.0 * r.result.final_area / (3.0 * r.volume);
    assert!((r.multiplier - euler).abs() < 1e-7 * euler);
    // The radius of the ball with the same volume: λ ≈ 2/R.
    let radius = (3.0 * v0 / (4.0 * PI)).cbrt();
    assert!((r.multiplier - 2.0 / radius).abs() < 0.02 * (2.0 / radius));
}

#[test]
fn a_disk_at_prescribed_cone_volume_becomes_a_hemisphere() {
    // The unit circle fixed in the plane z = 0, the volume of the cone over the origin (the
    // centre of the circle: the cone over the boundary is flat and adds nothing) prescribed as
    // 2π/3: the solution is the unit hemisphere, λ = 2/R = 2.
    let d = shapes::disk(&shapes::Disk {
        rings: 8,
        ..Default::default()
    })
    .unwrap();
    let mut start = d.positions.clone();
    for p in start.as_mut_slice() {
        p.z = 0.8 * (1.0 - p.x * p.x - p.y * p.y).max(0.0).sqrt();
    }
    let mp = MinimalProblem::fixed_boundary(d.mesh, start).unwrap();
    let target = 2.0 * PI / 3.0;
    let p = CmcProblem::new(mp, target, DVec3::ZERO).unwrap();
    let r = solve_cmc(&p, &settings(1e-8)).unwrap();
    assert!(
        r.result.converged,
        "{:?} ratio {:e}",
        r.result.stop, r.result.gradient_ratio
    );
    assert!((r.volume - target).abs() < 1e-12);
    assert!((r.multiplier - 2.0).abs() < 0.05, "λ {}", r.multiplier);
    assert!((r.result.final_area - 2.0 * PI).abs() < 0.05 * 2.0 * PI);
    for v in p
        .minimal
        .mesh
        .vertices()
        .filter(|&v| p.minimal.mesh.is_boundary_vertex(v))
    {
        assert_eq!(r.result.positions[v], p.minimal.initial[v]);
    }
    // The apex moved up to the hemisphere's pole.
    let top = r
        .result
        .positions
        .as_slice()
        .iter()
        .map(|q| q.z)
        .fold(0.0, f64::max);
    assert!((top - 1.0).abs() < 0.05, "top {top}");
}

#[test]
fn bad_input_gives_typed_errors() {
    let p = catenoid_problem(8, 2);
    assert!(matches!(
        mean_curvature_flow(&p, &MinimalSettings::default(), 0.0),
        Err(MinimalError::InvalidSetting {
            name: "time_step",
            ..
        })
    ));
    assert!(matches!(
        mean_curvature_flow(&p, &MinimalSettings::default(), f64::NAN),
        Err(MinimalError::InvalidSetting { .. })
    ));
    assert!(matches!(
        CmcProblem::new(p.clone(), f64::INFINITY, DVec3::ZERO),
        Err(MinimalError::InvalidSetting { name: "volume", .. })
    ));
    // Every vertex fixed: the volume cannot be changed.
    let fixed: Vec<Condition> = p
        .initial
        .as_slice()
        .iter()
        .map(|q| Condition::Fixed(*q))
        .collect();
    let all_fixed = MinimalProblem::new(p.mesh.clone(), p.initial.clone(), fixed).unwrap();
    let cmc = CmcProblem::new(all_fixed, 1.0, DVec3::ZERO).unwrap();
    assert!(matches!(
        solve_cmc(&cmc, &MinimalSettings::default()),
        Err(MinimalError::VolumeRestoration { iteration: 0, .. })
    ));
    // Nor for the volume-constrained Newton: the stop reason and the ratio reached say how far
    // it got.
    let p = CmcProblem::new(cube(4), 1.0, DVec3::ZERO).unwrap();
    let limited = MinimalSettings {
        max_iterations: 2,
        ..Default::default()
    };
    let r = solve_cmc(&p, &limited).unwrap();
    assert!(!r.result.converged && r.result.stop == StopReason::MaxIterations);
    assert_eq!(r.result.iterations, 2);
    assert!(r.result.gradient_ratio > limited.tolerance && r.result.gradient_ratio < 1.0);
    // An iteration limit is not an error: the ratio is reported.
    let r = gradient_descent(
        &catenoid_problem(16, 4),
        &MinimalSettings {
            max_iterations: 3,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!r.converged && r.stop == StopReason::MaxIterations && r.iterations == 3);
}

#[test]
fn the_area_is_homogeneous_of_degree_two_about_any_point() {
    // Euler's relation Σ_v ⟨∇area_v, x_v − c⟩ = 2·area (eq. (3.3) summed against x − c): the
    // reason a problem whose conditions all survive scaling about c has no critical point.
    let s = shapes::icosphere(&shapes::Icosphere {
        level: 2,
        ..Default::default()
    })
    .unwrap();
    let mut x = s.positions.clone();
    for (k, p) in x.as_mut_slice().iter_mut().enumerate() {
        *p *= 1.0 + 0.2 * ((k * 7919) % 13) as f64 / 13.0;
    }
    let area = geometry::total_area(&s.mesh, &x);
    let g = geometry::area_gradient(&s.mesh, &x);
    for c in [DVec3::ZERO, DVec3::new(0.3, -2.0, 0.7)] {
        let euler: f64 = g
            .as_slice()
            .iter()
            .zip(x.as_slice())
            .map(|(g, p)| g.dot(*p - c))
            .sum();
        assert!(
            (euler - 2.0 * area).abs() < 1e-13 * area,
            "{euler} vs {}",
            2.0 * area
        );
    }
}

#[test]
fn a_problem_that_only_shrinks_is_an_error_for_every_minimiser() {
    // A closed sphere with every vertex free, a disk with one fixed vertex, a disk whose
    // boundary slides on radial lines through the origin, a disk whose boundary is free on one
    // plane: every condition survives scaling about a point c, so the area has no critical
    // point. Each minimiser refuses before its first step and names c.
    let sphere = shapes::icosphere(&shapes::Icosphere {
        level: 1,
        ..Default::default()
    })
    .unwrap();
    let centroid =
        sphere.positions.as_slice().iter().copied().sum::<DVec3>() / sphere.positions.len() as f64;
    let free_sphere = MinimalProblem::new(
        sphere.mesh.clone(),
        sphere.positions.clone(),
        vec![Condition::Free; sphere.mesh.n_vertices()],
    )
    .unwrap();
    let d = shapes::disk(&shapes::Disk {
        rings: 4,
        ..Default::default()
    })
    .unwrap();
    let mut lifted = d.positions.clone();
    for p in lifted.as_mut_slice() {
        p.z = 0.3 * (1.0 - p.x * p.x - p.y * p.y);
    }
    let disk_with = |f: &dyn Fn(DVec3, bool) -> Condition| {
        let conditions = d
            .mesh
            .vertices()
            .map(|v| f(lifted[v], d.mesh.is_boundary_vertex(v)))
            .collect();
        MinimalProblem::new(d.mesh.clone(), lifted.clone(), conditions).unwrap()
    };
    let pinned = d
        .mesh
        .vertices()
        .find(|&v| d.mesh.is_boundary_vertex(v))
        .unwrap();
    let one_fixed = {
        let mut conditions = vec![Condition::Free; d.mesh.n_vertices()];
        conditions[pinned.idx()] = Condition::Fixed(lifted[pinned]);
        MinimalProblem::new(d.mesh.clone(), lifted.clone(), conditions).unwrap()
    };
    let radial = disk_with(&|p, boundary| {
        if boundary {
            Condition::OnLine {
                point: p,
                direction: p,
            }
        } else {
            Condition::Free
        }
    });
    let mirror = disk_with(&|p, boundary| {
        if boundary {
            Condition::InPlane {
                point: p,
                normal: DVec3::Z,
            }
        } else {
            Condition::Free
        }
    });
    // A fixed vertex on no triangle holds nothing: the same sphere with one far away.
    let n = sphere.mesh.n_vertices();
    let triangles: Vec<[u32; 3]> = sphere
        .mesh
        .faces()
        .map(|f| sphere.mesh.face_vertices(f).map(|v| v.0))
        .collect();
    let far = DVec3::new(10.0, 0.0, 0.0);
    let mut with_far = sphere.positions.as_slice().to_vec();
    with_far.push(far);
    let mut conditions = vec![Condition::Free; n];
    conditions.push(Condition::Fixed(far));
    let sphere_and_far = MinimalProblem::new(
        plateau::mesh::SurfaceMesh::from_triangles(n + 1, &triangles).unwrap(),
        with_far.into_iter().collect(),
        conditions,
    )
    .unwrap();
    let cases = [
        ("free sphere", &free_sphere, centroid),
        ("one fixed vertex", &one_fixed, lifted[pinned]),
        ("radial lines", &radial, DVec3::ZERO),
    ];
    let s = settings(1e-8);
    let all = |p: &MinimalProblem| -> Vec<(&str, Result<MinimalResult, MinimalError>)> {
        vec![
            ("pinkall-polthier + newton", solve_minimal(p, &s)),
            ("gradient descent", gradient_descent(p, &s)),
            ("ncg", nonlinear_cg(p, &s)),
            ("mcf", mean_curvature_flow(p, &s, 0.1)),
        ]
    };
    match solve_minimal(&sphere_and_far, &s) {
        Err(MinimalError::ShrinksToPoint { centre }) => {
            // The centroid of the surface's vertices, not of the far one.
            assert!(
                (centre - centroid).length() < 1e-12,
                "{centre} vs {centroid}"
            );
        }
        other => panic!("sphere and a far vertex: {:?}", other.map(|r| r.stop)),
    }
    for (name, p, expected) in cases {
        for (method, r) in all(p) {
            match r {
                Err(MinimalError::ShrinksToPoint { centre }) => assert!(
                    (centre - expected).length() < 1e-12,
                    "{name}, {method}: centre {centre} vs {expected}"
                ),
                other => panic!("{name}, {method}: {:?}", other.map(|r| r.stop)),
            }
        }
    }
    // On the mirror plane z = 0 any point of it will do.
    match solve_minimal(&mirror, &s) {
        Err(MinimalError::ShrinksToPoint { centre }) => assert!(centre.z.abs() < 1e-12),
        other => panic!("mirror: {:?}", other.map(|r| r.stop)),
    }
    // Vertical lines miss a common point, but every translate along z of a solution is one:
    // that is an error as well, naming the direction.
    let vertical = disk_with(&|p, boundary| {
        if boundary {
            Condition::OnLine {
                point: p,
                direction: DVec3::new(0.0, 0.0, -2.0),
            }
        } else {
            Condition::Free
        }
    });
    for (method, r) in all(&vertical) {
        match r {
            Err(MinimalError::TranslationInvariant { direction }) => assert!(
                direction.cross(DVec3::Z).length() < 1e-12
                    && (direction.length() - 1.0).abs() < 1e-12,
                "{method}: {direction}"
            ),
            other => panic!("vertical lines, {method}: {:?}", other.map(|r| r.stop)),
        }
    }
    // The catenoid's circles free on their planes z = ±½ (no common point): the neck may slide
    // sideways, along any horizontal direction.
    let c = catenoid_problem(16, 4);
    let planes = MinimalProblem::new(
        c.mesh.clone(),
        c.initial.clone(),
        c.conditions
            .iter()
            .map(|k| match *k {
                Condition::Fixed(p) => Condition::InPlane {
                    point: p,
                    normal: DVec3::new(0.0, 0.0, 3.0),
                },
                other => other,
            })
            .collect(),
    )
    .unwrap();
    match solve_minimal(&planes, &s) {
        Err(MinimalError::TranslationInvariant { direction }) => {
            assert!(direction.z.abs() < 1e-12 && (direction.length() - 1.0).abs() < 1e-12)
        }
        other => panic!("parallel planes: {:?}", other.map(|r| r.stop)),
    }
    // Lines that are neither concurrent nor parallel (tilted out of the radial planes) leave
    // neither freedom; nor does the fixed circle, whose minimal surface is the flat disk.
    let tilted = disk_with(&|p, boundary| {
        if boundary {
            Condition::OnLine {
                point: p,
                direction: DVec3::new(-p.y, p.x, 1.0),
            }
        } else {
            Condition::Free
        }
    });
    assert!(!matches!(
        solve_minimal(&tilted, &s),
        Err(MinimalError::ShrinksToPoint { .. } | MinimalError::TranslationInvariant { .. })
    ));
    let fixed = MinimalProblem::fixed_boundary(d.mesh.clone(), lifted.clone()).unwrap();
    let r = solve_minimal(&fixed, &s).unwrap();
    assert!(r.converged, "{:?}", r.stop);
    assert!(
        r.positions.as_slice().iter().all(|q| q.z.abs() < 1e-6),
        "the disk is flat"
    );
}

#[test]
fn edge_flips_keep_the_first_order_methods_off_collapsing_triangles() {
    // The Enneper example (a disk spread onto the Enneper curve): on its initial connectivity
    // the minimising sequence collapses triangles, and NCG ends on a degenerate surface. With
    // edge flips towards Delaunay, before the descent and whenever it leaves the connectivity
    // non-Delaunay, NCG converges with healthy triangles and gradient descent keeps them.
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/problems/enneper.toml"
    );
    let spec = plateau::problem::Problem::from_file(std::path::Path::new(example)).unwrap();
    let s = spec.initial_surface(std::path::Path::new(".")).unwrap();
    let p = MinimalProblem::new(s.mesh, s.positions, s.conditions).unwrap();
    let with = |flips: bool, iterations: usize| MinimalSettings {
        tolerance: 1e-10,
        max_iterations: iterations,
        delaunay_flips: flips,
        ..Default::default()
    };
    let min_angle = |r: &MinimalResult| {
        geometry::min_angle(&r.mesh, &r.positions)
            .unwrap()
            .to_degrees()
    };
    let flipped = nonlinear_cg(&p, &with(true, 5000)).unwrap();
    assert!(
        flipped.converged,
        "{:?} {:e}",
        flipped.stop, flipped.gradient_ratio
    );
    assert!(
        flipped.flips > 0 && min_angle(&flipped) > 10.0,
        "{}",
        min_angle(&flipped)
    );
    let fixed = nonlinear_cg(&p, &with(false, 5000)).unwrap();
    assert!(
        !fixed.converged && min_angle(&fixed) < 1.0,
        "{}",
        min_angle(&fixed)
    );
    assert_eq!(fixed.flips, 0);
    // The flipped surface has less area than the collapsed one.
    assert!(flipped.final_area < fixed.final_area);
    let descent = gradient_descent(&p, &with(true, 500)).unwrap();
    assert!(descent.flips > 0 && min_angle(&descent) > 10.0);
    // Implicit mean curvature flow, 2000 steps at the default time step: without flips its
    // smallest angle has fallen to 5.0°, with them it stays above 30° at a lower area.
    let tau = default_time_step(&p.mesh, &p.initial);
    let flow = |flips: bool| mean_curvature_flow(&p, &with(flips, 2000), tau).unwrap();
    let (flowed, kept) = (flow(true), flow(false));
    assert!(
        flowed.flips > 0 && min_angle(&flowed) > 20.0,
        "{} flips, {}°",
        flowed.flips,
        min_angle(&flowed)
    );
    assert!(
        kept.flips == 0 && min_angle(&kept) < 10.0,
        "{}",
        min_angle(&kept)
    );
    assert!(flowed.final_area < kept.final_area);
    assert_eq!(flowed.iterations, 2000);
}
