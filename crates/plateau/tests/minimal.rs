//! Discrete minimal surfaces end to end: fixed points (Polthier Theorems 63 and 66, Corollary
//! 52), planar meshes, the monotonicity of Proposition 56 and Corollary 54, the catenoid problem
//! of Algorithm 55 under refinement, a free boundary on a mirror plane (Definition 47), and the
//! non-converged and error paths.

use plateau::geometry::{self, DVec3, Positions};
use plateau::linalg::{Condition, DirichletOptions, DirichletSolver};
use plateau::mesh::{SurfaceMesh, VertexId};
use plateau::minimal::{
    self, pinkall_polthier, solve_minimal, MinimalError, MinimalProblem, MinimalSettings, Phase,
    PinkallPolthier, StopReason,
};
use plateau::shapes::{self, Cylinder, Shape};
use std::f64::consts::PI;

/// The larger root a of a·cosh(h/a) = 1 (the stable catenoid through unit circles at z = ±h).
fn catenoid_waist(h: f64) -> f64 {
    shapes::spanning_catenoid(1.0, h).unwrap().0
}

/// Area of the smooth catenoid x = a cosh(z/a) for |z| ≤ h: π a (2h + a sinh(2h/a)).
fn catenoid_area(h: f64) -> f64 {
    shapes::spanning_catenoid(1.0, h).unwrap().1
}

fn cylinder(m: usize, n: usize, z0: f64, z1: f64) -> Shape {
    shapes::cylinder(&Cylinder {
        m,
        n,
        z0,
        z1,
        ..Default::default()
    })
    .unwrap()
}

/// The catenoid problem: the cylinder between unit circles at z = ±½, boundary fixed.
fn catenoid_problem(m: usize, n: usize) -> MinimalProblem {
    let s = cylinder(m, n, -0.5, 0.5);
    MinimalProblem::fixed_boundary(s.mesh, s.positions).unwrap()
}

fn max_displacement(a: &Positions, b: &Positions) -> f64 {
    a.as_slice()
        .iter()
        .zip(b.as_slice())
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max)
}

fn mean_edge(s: &MinimalProblem) -> f64 {
    let l = geometry::edge_lengths(&s.mesh, &s.initial);
    l.as_slice().iter().sum::<f64>() / l.len() as f64
}

#[test]
fn discrete_catenoid_and_helicoid_are_fixed_points() {
    let mut cases = Vec::new();
    for diagonals in [shapes::Diagonals::Right, shapes::Diagonals::Random] {
        let c = shapes::discrete_catenoid(&shapes::DiscreteCatenoid {
            diagonals,
            seed: 7,
            ..Default::default()
        })
        .unwrap();
        cases.push(("catenoid", c));
    }
    cases.push((
        "corollary 64 catenoid",
        shapes::discrete_catenoid(&shapes::DiscreteCatenoid::corollary64(16, -1.0, 8).unwrap())
            .unwrap(),
    ));
    cases.push((
        "helicoid",
        shapes::discrete_helicoid(&Default::default()).unwrap(),
    ));
    for (name, s) in cases {
        let p = MinimalProblem::fixed_boundary(s.mesh, s.positions).unwrap();
        let scale = mean_edge(&p);
        let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
        assert!(r.converged, "{name}");
        assert_eq!(r.stop, StopReason::AlreadyConverged, "{name}");
        assert_eq!(r.iterations, 0, "{name}");
        assert!(r.initial_gradient_norm <= 1e-12 * scale, "{name}");
        assert_eq!(r.positions.as_slice(), p.initial.as_slice(), "{name}");
        // One Pinkall–Polthier step: the harmonic map of a minimal surface is the identity (Cor. 52).
        let mut pp = PinkallPolthier::new(&p.mesh, &p.conditions).unwrap();
        let f = pp.step(&p.mesh, &p.initial).unwrap();
        let moved = max_displacement(&f.image, &p.initial) / scale;
        assert!(
            moved < 1e-10,
            "{name}: one step moved a vertex by {moved:e} edge lengths"
        );
        // E_D(id) = area (Lemma 51).
        let area = geometry::total_area(&p.mesh, &p.initial);
        assert!((f.dirichlet_energy - area).abs() < 1e-12 * area, "{name}");
    }
}

#[test]
fn a_large_discrete_catenoid_is_fixed_by_a_split_pinkall_polthier_step() {
    // 400 meridians × 61 rows: 23,600 free vertices, above the default split threshold, so that
    // the step's Dirichlet system is split across a separator into two halves.
    let s = shapes::discrete_catenoid(&shapes::DiscreteCatenoid {
        k: 400,
        delta: 0.025,
        z0: -0.75,
        rows: 60,
        ..Default::default()
    })
    .unwrap();
    let p = MinimalProblem::fixed_boundary(s.mesh, s.positions).unwrap();
    let pattern = plateau::fem::P1Pattern::new(&p.mesh);
    let solver = DirichletSolver::new(
        pattern.symbolic(),
        &p.conditions,
        3,
        &DirichletOptions::default(),
    )
    .unwrap();
    assert_eq!(solver.n_reduced(), 400 * 59);
    assert!(solver.separator_len().is_some_and(|s| s < 2 * 400));
    let scale = mean_edge(&p);
    let mut pp = PinkallPolthier::new(&p.mesh, &p.conditions).unwrap();
    // The harmonic map of a discrete minimal surface is the identity (Cor. 52), and
    // E_D(id) = area (Lemma 51).
    let f = pp.step(&p.mesh, &p.initial).unwrap();
    let moved = max_displacement(&f.image, &p.initial) / scale;
    assert!(
        moved < 1e-10,
        "one step moved a vertex by {moved:e} edge lengths"
    );
    let area = geometry::total_area(&p.mesh, &p.initial);
    assert!((f.dirichlet_energy - area).abs() < 1e-12 * area);
    // From a perturbed surface the split step is the unsplit one, up to rounding.
    let mut start = p.initial.clone();
    for v in p.mesh.vertices() {
        if !p.mesh.is_boundary_vertex(v) {
            let k = v.idx() as f64;
            start[v] += DVec3::new(0.1 * (0.37 * k).sin(), 0.1 * (0.11 * k).cos(), 0.05) * scale;
        }
    }
    let split = pp.step(&p.mesh, &start).unwrap().image;
    let whole = DirichletOptions {
        split_min: None,
        ..Default::default()
    };
    let unsplit = PinkallPolthier::with_options(&p.mesh, &p.conditions, &whole)
        .unwrap()
        .step(&p.mesh, &start)
        .unwrap()
        .image;
    let differ = max_displacement(&split, &unsplit) / scale;
    assert!(
        differ < 1e-11,
        "split and unsplit steps differ by {differ:e} edge lengths"
    );
}

#[test]
fn planar_meshes_stay_planar_and_converge() {
    let s = shapes::grid(&shapes::Grid {
        nx: 8,
        ny: 6,
        diagonals: shapes::Diagonals::Random,
        seed: 3,
        ..Default::default()
    })
    .unwrap();
    // Jitter the interior in the plane: a planar mesh is discrete minimal (its area is constant
    // under in-plane motions of interior vertices).
    let mut pos = s.positions.clone();
    for v in s.mesh.vertices().filter(|&v| !s.mesh.is_boundary_vertex(v)) {
        let k = v.idx() as f64;
        pos[v] += DVec3::new(0.02 * (3.1 * k).sin(), 0.02 * (1.7 * k).cos(), 0.0);
    }
    let p = MinimalProblem::fixed_boundary(s.mesh.clone(), pos.clone()).unwrap();
    let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(r.converged && r.iterations == 0);
    // Forced steps (no tolerance can be met below round-off): z stays 0.
    let forced = MinimalSettings {
        max_iterations: 3,
        tolerance: 0.0,
        absolute_tolerance: 0.0,
        ..Default::default()
    };
    let r = pinkall_polthier(&p, &forced).unwrap();
    assert_eq!(r.iterations, 3);
    assert!(r.positions.as_slice().iter().all(|x| x.z.abs() <= 1e-14));
    let area = geometry::total_area(&p.mesh, &pos);
    assert!((r.final_area - area).abs() < 1e-13);
    // Lifted interior, planar boundary: converges to the plane.
    let mut lifted = pos.clone();
    for v in s.mesh.vertices().filter(|&v| !s.mesh.is_boundary_vertex(v)) {
        let q = lifted[v];
        lifted[v].z = 0.3 * (PI * q.x).sin() * (PI * q.y).sin();
    }
    let p = MinimalProblem::fixed_boundary(s.mesh, lifted).unwrap();
    let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(r.converged, "ratio {}", r.gradient_ratio);
    assert!(r.gradient_ratio <= 1e-10);
    let zmax = r
        .positions
        .as_slice()
        .iter()
        .map(|x| x.z.abs())
        .fold(0.0, f64::max);
    assert!(zmax < 1e-10, "z = {zmax:e}");
    assert!((r.final_area - 1.0).abs() < 1e-12);
}

#[test]
fn pinkall_polthier_area_is_monotone_and_conformal_energy_nonnegative() {
    let p = catenoid_problem(24, 6);
    let settings = MinimalSettings {
        max_iterations: 60,
        newton: false,
        ..Default::default()
    };
    let r = pinkall_polthier(&p, &settings).unwrap();
    assert!(r.iterations > 5);
    assert!(
        r.area_increases.is_empty(),
        "Prop. 56 violated: {:?}",
        r.area_increases
    );
    let mut previous = r.initial_area;
    for rec in &r.history {
        assert_eq!(rec.phase, Phase::PinkallPolthier);
        let (ed, ec) = (rec.dirichlet_energy.unwrap(), rec.conformal_energy.unwrap());
        // Prop. 56: area M_i ≥ E_D(F_i) ≥ area M_{i+1}; Cor. 54: E_C ≥ 0.
        assert!(
            ed <= previous * (1.0 + 1e-14),
            "iteration {}",
            rec.iteration
        );
        assert!(
            ec >= -1e-13 * rec.area,
            "iteration {}: E_C = {ec:e}",
            rec.iteration
        );
        assert!(rec.area <= previous * (1.0 + 1e-14));
        assert!(rec.min_angle > 0.0 && rec.step >= 0.0);
        previous = rec.area;
    }
    // The kept harmonic map is the last step: F_i(M_i) = M_{i+1}.
    let f = r.last_harmonic_map.as_ref().unwrap();
    assert_eq!(f.image.as_slice(), r.positions.as_slice());
    let ed = r.history.last().unwrap().dirichlet_energy.unwrap();
    assert_eq!(f.dirichlet_energy, ed);
}

struct CatenoidRun {
    area: f64,
    iterations: usize,
    pp: usize,
    seconds: f64,
}

fn solve_catenoid(m: usize, n: usize) -> CatenoidRun {
    let p = catenoid_problem(m, n);
    let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(
        r.converged,
        "{m}×{n}: ratio {:e}, {:?}",
        r.gradient_ratio, r.stop
    );
    assert!(r.gradient_ratio <= 1e-10);
    assert!(r.area_increases.is_empty());
    // Phases: Pinkall–Polthier first, then Newton (normal and full steps), ending on full ones.
    let pp = r
        .history
        .iter()
        .take_while(|h| h.phase == Phase::PinkallPolthier)
        .count();
    assert!(r.history[pp..]
        .iter()
        .all(|h| matches!(h.phase, Phase::Newton | Phase::NormalNewton)));
    assert!(r.history.iter().any(|h| h.phase == Phase::Newton));
    // The boundary stays on the circles.
    for v in p.mesh.vertices().filter(|&v| p.mesh.is_boundary_vertex(v)) {
        assert_eq!(r.positions[v], p.initial[v]);
    }
    CatenoidRun {
        area: r.final_area,
        iterations: r.iterations,
        pp,
        seconds: r.pinkall_polthier_seconds + r.newton_seconds,
    }
}

#[test]
fn catenoid_problem_converges_to_the_catenoid_area_at_second_order() {
    let exact = catenoid_area(0.5);
    let a = catenoid_waist(0.5);
    assert!((a - 0.848).abs() < 1e-3 && (a * (0.5 / a).cosh() - 1.0).abs() < 1e-14);
    let runs: Vec<(usize, CatenoidRun)> = [(32, 8), (64, 16), (128, 32)]
        .into_iter()
        .map(|(m, n)| (m, solve_catenoid(m, n)))
        .collect();
    let errors: Vec<f64> = runs.iter().map(|(_, r)| (r.area - exact).abs()).collect();
    for (m, r) in &runs {
        eprintln!(
            "m = {m}: area {:.12} error {:.3e}, {} iterations ({} PP), {:.2} s",
            r.area,
            r.area - exact,
            r.iterations,
            r.pp,
            r.seconds
        );
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.7..=2.3).contains(&order),
            "observed order {order}: errors {errors:?}"
        );
    }
}

#[test]
fn free_boundary_on_a_mirror_plane_gives_half_the_catenoid() {
    let (m, n) = (32, 4);
    let half = cylinder(m, n, 0.0, 0.5);
    let conditions: Vec<Condition> = half
        .mesh
        .vertices()
        .map(|v| {
            let q = half.positions[v];
            if !half.mesh.is_boundary_vertex(v) {
                Condition::Free
            } else if q.z == 0.0 {
                Condition::InPlane {
                    point: DVec3::ZERO,
                    normal: DVec3::Z,
                }
            } else {
                Condition::Fixed(q)
            }
        })
        .collect();
    let p = MinimalProblem::new(half.mesh, half.positions, conditions).unwrap();
    let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(r.converged, "ratio {:e}", r.gradient_ratio);
    for (v, c) in p.mesh.vertices().zip(&p.conditions) {
        if let Condition::InPlane { .. } = c {
            assert!(r.positions[v].z.abs() <= 1e-14, "{v} left the plane");
            // The sliding vertices moved inwards, towards the waist.
            assert!(r.positions[v].truncate().length() < 0.9);
        }
    }
    let full = solve_catenoid(m, 2 * n);
    let (h2, f) = (2.0 * r.final_area, full.area);
    assert!((h2 - f).abs() < 2e-3 * f, "2 × half {h2} vs full {f}");
    assert!((h2 - catenoid_area(0.5)).abs() < 1e-2 * f);
}

#[test]
fn a_small_iteration_limit_reports_the_ratio_without_converging() {
    let p = catenoid_problem(16, 4);
    for newton in [false, true] {
        let settings = MinimalSettings {
            max_iterations: 2,
            newton,
            ..Default::default()
        };
        let r = solve_minimal(&p, &settings).unwrap();
        assert!(!r.converged);
        assert_eq!(r.stop, StopReason::MaxIterations);
        assert_eq!(r.iterations, 2);
        assert!(r.gradient_ratio > 1e-10);
        assert_eq!(
            r.gradient_ratio,
            r.final_gradient_norm / r.initial_gradient_norm
        );
    }
}

#[test]
fn bad_input_gives_errors() {
    let s = cylinder(8, 2, -0.5, 0.5);
    // Wrong number of conditions.
    let e = MinimalProblem::new(s.mesh.clone(), s.positions.clone(), vec![Condition::Free]);
    assert!(matches!(e, Err(MinimalError::DimensionMismatch { .. })));
    // A zero plane normal.
    let mut c = vec![Condition::Free; s.mesh.n_vertices()];
    c[0] = Condition::InPlane {
        point: DVec3::ZERO,
        normal: DVec3::ZERO,
    };
    assert!(MinimalProblem::new(s.mesh.clone(), s.positions.clone(), c).is_err());
    // Non-finite positions.
    let mut nan = s.positions.clone();
    nan[VertexId(3)] = DVec3::NAN;
    assert!(matches!(
        MinimalProblem::fixed_boundary(s.mesh.clone(), nan),
        Err(MinimalError::NonFinite { .. })
    ));
    // A degenerate initial triangle is named, at iteration 0.
    let mut flat = s.positions.clone();
    let [a, b, _] = s.mesh.face_vertices(plateau::mesh::FaceId(5));
    flat[a] = flat[b];
    let p = MinimalProblem::fixed_boundary(s.mesh.clone(), flat).unwrap();
    let e = solve_minimal(&p, &MinimalSettings::default());
    assert!(
        matches!(e, Err(MinimalError::Degenerate { iteration: 0, .. })),
        "{e:?}"
    );
    // Invalid settings.
    let p = MinimalProblem::fixed_boundary(s.mesh, s.positions).unwrap();
    let bad = MinimalSettings {
        tolerance: f64::NAN,
        ..Default::default()
    };
    assert!(matches!(
        solve_minimal(&p, &bad),
        Err(MinimalError::InvalidSetting { .. })
    ));
    // The top-level error wraps the module error.
    let top: plateau::Error = solve_minimal(&p, &bad).unwrap_err().into();
    assert!(top.to_string().contains("tolerance"));
    // A damping above the largest one Newton tries would end it before its first step; the
    // largest one itself is accepted.
    let damping = |initial_damping| {
        solve_minimal(
            &p,
            &MinimalSettings {
                initial_damping,
                ..Default::default()
            },
        )
    };
    assert!(matches!(
        damping(2e8),
        Err(MinimalError::InvalidSetting {
            name: "initial_damping",
            ..
        })
    ));
    assert!(damping(1e8).is_ok());
}

#[test]
fn newton_hessian_matches_finite_differences_on_a_catenoid_sample() {
    let s = shapes::catenoid(&shapes::Catenoid {
        m: 8,
        n: 3,
        ..Default::default()
    })
    .unwrap();
    let h = minimal::area_hessian(&s.mesh, &s.positions).unwrap();
    // Directional derivative of geometry::area_gradient along a fixed pseudo-random field.
    let d: Positions = s
        .mesh
        .vertices()
        .map(|v| {
            let k = v.idx() as f64;
            DVec3::new((1.3 * k).sin(), (2.1 * k).cos(), (0.7 * k + 1.0).sin())
        })
        .collect();
    let eps = 1e-6;
    let shift = |t: f64| -> Positions {
        s.positions
            .as_slice()
            .iter()
            .zip(d.as_slice())
            .map(|(x, y)| *x + t * *y)
            .collect()
    };
    let (gu, gd) = (
        geometry::area_gradient(&s.mesh, &shift(eps)),
        geometry::area_gradient(&s.mesh, &shift(-eps)),
    );
    let hd = h.apply(&d);
    for v in s.mesh.vertices() {
        let fd = (gu[v] - gd[v]) / (2.0 * eps);
        assert!((fd - hd[v]).length() < 1e-6, "{v}: {fd} vs {}", hd[v]);
    }
}

#[test]
fn pinkall_polthier_alone_converges_and_agrees_with_the_newton_finish() {
    let p = catenoid_problem(16, 4);
    let settings = MinimalSettings {
        newton: false,
        ..Default::default()
    };
    let pp = pinkall_polthier(&p, &settings).unwrap();
    assert!(pp.converged, "ratio {:e}", pp.gradient_ratio);
    assert!(pp.history.iter().all(|h| h.phase == Phase::PinkallPolthier));
    let both = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(both.converged && both.iterations < pp.iterations);
    assert!(both.newton_seconds > 0.0 && both.history.last().unwrap().phase == Phase::Newton);
    // The same critical point (the discrete minimal surface is locally unique here).
    let d = max_displacement(&pp.positions, &both.positions);
    assert!(d < 1e-7, "PP and Newton limits differ by {d:e}");
    assert!((pp.final_area - both.final_area).abs() < 1e-12);
}

#[test]
fn sliding_boundary_vertices_stay_on_their_line() {
    // A lifted square with its left side free to slide along the y-axis (Definition 47: a
    // straight boundary arc) and the rest of the boundary fixed in the plane z = 0.
    let s = shapes::grid(&shapes::Grid {
        nx: 8,
        ny: 8,
        ..Default::default()
    })
    .unwrap();
    let mut start = s.positions.clone();
    let conditions: Vec<Condition> = s
        .mesh
        .vertices()
        .map(|v| {
            let q = s.positions[v];
            if !s.mesh.is_boundary_vertex(v) {
                start[v].z = 0.2 * (PI * q.x).sin() * (PI * q.y).sin();
                start[v].y += 0.03 * (PI * q.x).sin();
                Condition::Free
            } else if q.x == 0.0 && q.y > 0.0 && q.y < 1.0 {
                // Start off the line: the solver projects onto it.
                start[v] += DVec3::new(0.05, 0.02 * (PI * q.y).sin(), 0.1);
                Condition::OnLine {
                    point: DVec3::ZERO,
                    direction: DVec3::Y,
                }
            } else {
                Condition::Fixed(q)
            }
        })
        .collect();
    let p = MinimalProblem::new(s.mesh, start, conditions).unwrap();
    let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(r.converged, "ratio {:e}, {:?}", r.gradient_ratio, r.stop);
    for (v, c) in p.mesh.vertices().zip(&p.conditions) {
        let q = r.positions[v];
        if let Condition::OnLine { .. } = c {
            assert!(
                q.x.abs() <= 1e-15 && q.z.abs() <= 1e-15,
                "{v} left its line: {q}"
            );
        }
        assert!(q.z.abs() < 1e-9, "{v}: z = {:e}", q.z);
    }
    assert!((r.final_area - 1.0).abs() < 1e-12);
}

/// The problem file `examples/problems/{name}.toml` with its initial surface.
fn example_problem(name: &str) -> (plateau::problem::Problem, plateau::problem::InitialSurface) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems");
    let p = plateau::problem::Problem::from_file(&dir.join(format!("{name}.toml"))).unwrap();
    let s = p.initial_surface(&dir).unwrap();
    (p, s)
}

fn minimal_problem(s: &plateau::problem::InitialSurface) -> MinimalProblem {
    MinimalProblem::new(s.mesh.clone(), s.positions.clone(), s.conditions.clone()).unwrap()
}

/// The helicoid example (`examples/problems/helicoid.toml`) on an `nt × ns` grid.
fn helicoid_example_on_grid(
    nt: usize,
    ns: usize,
) -> (plateau::problem::Problem, plateau::problem::InitialSurface) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems");
    let src = std::fs::read_to_string(dir.join("helicoid.toml")).unwrap();
    let grid = format!("ns = {ns}, nt = {nt}");
    let src = src.replace("ns = 8, nt = 32", &grid);
    assert!(src.contains(&grid), "helicoid.toml changed");
    let problem = plateau::problem::Problem::from_toml_str(&src).unwrap();
    let s = problem.initial_surface(&dir).unwrap();
    (problem, s)
}

/// The default settings with the problem file's iteration limit and tolerance.
fn solver_settings(problem: &plateau::problem::Problem) -> MinimalSettings {
    MinimalSettings {
        max_iterations: problem.solver.max_iterations,
        tolerance: problem.solver.tolerance,
        ..Default::default()
    }
}

/// The coarse-to-fine schedule as `plateau solve` runs it: each refinement places the new
/// boundary vertices on the problem's true curves.
fn solve_on_curves(
    problem: &plateau::problem::Problem,
    s: &plateau::problem::InitialSurface,
    settings: &MinimalSettings,
) -> Result<plateau::minimal::MinimalResult, MinimalError> {
    let mut surface = s.clone();
    minimal::solve_minimal_schedule(
        &minimal_problem(s),
        settings,
        |level, r| {
            surface.mesh = r.mesh.clone();
            surface.conditions = r.conditions.clone();
            surface = problem
                .refine_surface(&surface, &r.positions)
                .map_err(|e| MinimalError::Refine {
                    level,
                    reason: e.to_string(),
                })?;
            Ok(minimal_problem(&surface))
        },
        |_, _, _| std::ops::ControlFlow::Continue(()),
    )
}

#[test]
fn enneper_helicoid_and_skew_quadrilateral_converge_with_delaunay_flips() {
    for name in ["enneper", "helicoid", "skew-quadrilateral"] {
        let (_, s) = example_problem(name);
        let p = minimal_problem(&s);
        let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
        assert!(
            r.converged && r.gradient_ratio <= 1e-10,
            "{name}: ratio {:e}, {:?}",
            r.gradient_ratio,
            r.stop
        );
        assert!(r.flips > 0, "{name}: converged without flips");
        // The gradient ratio is measured on the final connectivity.
        let g = geometry::area_gradient(&r.mesh, &r.positions);
        let gn = minimal::free_gradient_norm(&r.conditions, &g);
        assert!((gn - r.final_gradient_norm).abs() <= 1e-15 * r.initial_gradient_norm);
        // Flips keep the vertices, their conditions and the boundary.
        assert_eq!(r.mesh.n_vertices(), p.mesh.n_vertices());
        assert_eq!(r.mesh.n_faces(), p.mesh.n_faces());
        for v in p.mesh.vertices() {
            if let Condition::Fixed(x) = p.conditions[v.idx()] {
                assert_eq!(r.positions[v], x, "{name}: fixed {v} moved");
            }
            assert_eq!(
                r.mesh.is_boundary_vertex(v),
                p.mesh.is_boundary_vertex(v),
                "{name}"
            );
        }
        assert!(
            r.area_increases.is_empty(),
            "{name}: {:?}",
            r.area_increases
        );
        // Without flips Enneper's and the helicoid's problems stall on collapsing triangles: the
        // reason for them. (The skew quadrilateral converges either way.)
        if name == "skew-quadrilateral" {
            continue;
        }
        let fixed = solve_minimal(
            &p,
            &MinimalSettings {
                delaunay_flips: false,
                max_iterations: 300,
                ..Default::default()
            },
        );
        match fixed {
            Ok(f) => {
                assert!(!f.converged, "{name} converged without flips");
                assert!(f.gradient_ratio > 1e-6, "{name}: {:e}", f.gradient_ratio);
                let angle = geometry::min_angle(&f.mesh, &f.positions).unwrap();
                assert!(
                    angle < 0.5f64.to_radians(),
                    "{name}: smallest angle {angle}"
                );
            }
            // A collapsing triangle ends the run as a degenerate face (or, above, as a Hessian
            // ∝ 1/area that no damping makes positive definite: `StopReason::Indefinite`).
            Err(MinimalError::Degenerate { .. }) => {}
            Err(e) => panic!("{name}: {e}"),
        }
    }
}

#[test]
fn converged_surfaces_have_no_sliver_on_a_non_delaunay_connectivity() {
    // The helicoid example on a 40 × 4 grid: Newton converges quadratically onto a surface with
    // a triangle of smallest angle 0.07° (a vertex pressed onto the opposite edge) on a
    // non-Delaunay connectivity, without the crawl that would flip it. Such a critical point is
    // not accepted: the solver flips and solves on, and ends on shape-regular triangles.
    let (_, s) = helicoid_example_on_grid(40, 4);
    let p = minimal_problem(&s);
    let r = solve_minimal(&p, &MinimalSettings::default()).unwrap();
    assert!(r.converged && r.gradient_ratio <= 1e-10, "{:?}", r.stop);
    let angle = geometry::min_angle(&r.mesh, &r.positions).unwrap();
    let delaunay = geometry::is_delaunay(&r.mesh, &r.positions, 1e-3);
    assert!(
        angle >= 5f64.to_radians() || delaunay,
        "smallest angle {:.4}° on a non-Delaunay mesh",
        angle.to_degrees()
    );
    assert!(angle > 5f64.to_radians(), "{}°", angle.to_degrees());
    // Flips keep the vertices and the area only falls.
    assert_eq!(r.mesh.n_vertices(), p.mesh.n_vertices());
    assert!(r.area_increases.is_empty(), "{:?}", r.area_increases);
}

/// The boundary vertices of `r.mesh` that were interior in `problem_mesh`, asserting that each
/// such opened apex is fixed on the chord between its neighbours on the boundary loop (so the
/// boundary polygon is the problem's, as a point set).
fn opened_apexes_on_their_chords(problem_mesh: &SurfaceMesh, r: &minimal::MinimalResult) -> usize {
    let mut apexes = 0;
    for lp in r.mesh.boundary_loops() {
        let vs = lp.vertices(&r.mesh);
        for (i, &v) in vs.iter().enumerate() {
            if problem_mesh.is_boundary_vertex(v) {
                continue;
            }
            apexes += 1;
            let (a, b) = (
                r.positions[vs[(i + vs.len() - 1) % vs.len()]],
                r.positions[vs[(i + 1) % vs.len()]],
            );
            let x = r.positions[v];
            let t = (x - a).dot(b - a) / (b - a).length_squared();
            assert!(t > 0.0 && t < 1.0, "apex {v:?} at t = {t}");
            assert!(
                (a + t * (b - a) - x).length() < 1e-14,
                "apex {v:?} off its chord"
            );
            assert_eq!(r.conditions[v.idx()], Condition::Fixed(x));
        }
    }
    apexes
}

#[test]
fn a_triangle_collapsed_onto_the_boundary_is_opened_and_the_solve_converges() {
    // The helicoid example on a 39 × 4 grid: minimising area presses interior vertices onto
    // fixed boundary edges of their triangles. No flip changes a boundary edge; without the
    // opening, the coarse level converged onto such slivers and the refined level ended with
    // a triangle at 1e-8° and an indefinite Newton system.
    let (problem, s) = helicoid_example_on_grid(39, 4);
    let p = minimal_problem(&s);
    let settings = solver_settings(&problem);
    let r = solve_minimal(&p, &settings).unwrap();
    assert!(
        r.converged && r.gradient_ratio <= 1e-10,
        "{:?} {:e}",
        r.stop,
        r.gradient_ratio
    );
    assert!(r.opened_triangles >= 1);
    assert_eq!(r.mesh.n_faces() + r.opened_triangles, p.mesh.n_faces());
    assert_eq!(r.mesh.n_vertices(), p.mesh.n_vertices());
    // The ratio is relative to the level's initial surface, and is that of the final one.
    let g = geometry::area_gradient(&r.mesh, &r.positions);
    let gn = minimal::free_gradient_norm(&r.conditions, &g);
    assert!((gn - r.final_gradient_norm).abs() <= 1e-12 * gn.max(1e-300));
    assert!((r.final_gradient_norm / r.initial_gradient_norm - r.gradient_ratio).abs() < 1e-20);
    assert_eq!(
        opened_apexes_on_their_chords(&p.mesh, &r),
        r.opened_triangles
    );
    let angle = geometry::min_angle(&r.mesh, &r.positions)
        .unwrap()
        .to_degrees();
    assert!(angle > 5.0, "smallest angle {angle}°");
    // Refined once on the true curves (the apexes join the boundary curve their neighbours
    // share), the fine level converges too, without slivers.
    let fine = solve_on_curves(
        &problem,
        &s,
        &MinimalSettings {
            refinement_levels: 1,
            ..settings.clone()
        },
    )
    .unwrap();
    assert!(
        fine.converged && fine.levels.iter().all(|l| l.converged),
        "{:?}",
        fine.levels
    );
    assert!(fine.opened_triangles >= r.opened_triangles);
    let angle = geometry::min_angle(&fine.mesh, &fine.positions)
        .unwrap()
        .to_degrees();
    assert!(angle > 5.0, "smallest angle {angle}°");
    assert!(fine.area_increases.is_empty(), "{:?}", fine.area_increases);
}

#[test]
fn newton_crawling_onto_a_collapsing_boundary_triangle_opens_it_without_waiting() {
    // The helicoid example on a 41 × 4 grid, refined once: on the fine level Newton crawls
    // (damped steps) while a triangle collapses onto a boundary ruling, on a Delaunay mesh. The
    // level opens it when the crawl shows instead of at its end, which the crawl would only reach
    // at the iteration limit (492 iterations, smallest angle 1e-8°, before the opening existed):
    // within 300 iterations the schedule converges.
    let (problem, s) = helicoid_example_on_grid(41, 4);
    let settings = MinimalSettings {
        max_iterations: 300,
        refinement_levels: 1,
        ..solver_settings(&problem)
    };
    let r = solve_on_curves(&problem, &s, &settings).unwrap();
    assert!(
        r.converged && r.levels.iter().all(|l| l.converged),
        "{:?} {:?}",
        r.stop,
        r.levels
    );
    assert!(r.opened_triangles >= 1);
    assert!(r.iterations <= 300);
    let angle = geometry::min_angle(&r.mesh, &r.positions)
        .unwrap()
        .to_degrees();
    assert!(angle > 5.0, "smallest angle {angle}°");
}

#[test]
fn flipping_after_convergence_reaches_a_lower_critical_point_on_a_more_delaunay_mesh() {
    // The helicoid example on a 39 × 4 grid converges on a connectivity with edges that are not
    // Delaunay (opposite angles above π). With `delaunay_at_convergence` the level flips them and
    // solves on: another critical point of the area, lower, on a mesh closer to Delaunay. (Which
    // critical points the two runs reach depends on the path of flips: 9.254647 with 5 such
    // edges against 9.254233 with 2 before Newton's second-order correction of full steps,
    // 9.254813 with 9 against 9.254782 with none after it.)
    let (problem, s) = helicoid_example_on_grid(39, 4);
    let p = minimal_problem(&s);
    let plain = solver_settings(&problem);
    let flipping = MinimalSettings {
        delaunay_at_convergence: true,
        ..plain.clone()
    };
    let (a, b) = (
        solve_minimal(&p, &plain).unwrap(),
        solve_minimal(&p, &flipping).unwrap(),
    );
    assert!(a.converged && b.converged);
    let bad = |r: &plateau::minimal::MinimalResult| {
        geometry::non_delaunay_edges(&r.mesh, &r.positions, 1e-3).len()
    };
    assert!(
        bad(&a) > 0,
        "the plain run ends on a Delaunay mesh: nothing to test"
    );
    assert!(bad(&b) < bad(&a), "{} vs {}", bad(&b), bad(&a));
    assert!(
        b.final_area < a.final_area - 1e-6 * a.final_area,
        "{} vs {}",
        b.final_area,
        a.final_area
    );
    assert!(b.gradient_ratio <= 1e-10 && b.area_increases.is_empty());
}

#[test]
fn a_collapse_against_the_boundary_without_flips_ends_the_run_with_its_surface() {
    // The same helicoid without edge flips (and so without opening collapsed boundary
    // triangles): a triangle collapses against a fixed boundary edge (smallest angle ~1e-8°),
    // and Newton crawls with ever more damping. That is not an error that loses the run: the
    // result is not converged, says why, and holds the last surface, whose gradient ratio it
    // reports. Newton stops once it has gone 200 iterations without halving the gradient
    // (`Stalled`), long before the iteration limit; or, where round-off makes the numerically
    // singular system fail to factor at every damping, earlier still (`Indefinite`).
    let (problem, s) = helicoid_example_on_grid(39, 4);
    let settings = MinimalSettings {
        delaunay_flips: false,
        ..solver_settings(&problem)
    };
    let r = solve_minimal(&minimal_problem(&s), &settings)
        .expect("a collapsing triangle is a stop reason, not an error");
    assert!(
        matches!(r.stop, StopReason::Indefinite | StopReason::Stalled),
        "{:?} after {} iterations",
        r.stop,
        r.iterations
    );
    assert!(
        r.iterations < settings.max_iterations / 2,
        "{} iterations",
        r.iterations
    );
    if r.stop == StopReason::Stalled {
        // The last 200 iterations did not halve the smallest ratio reached before them.
        let ratios: Vec<f64> = r.history.iter().map(|h| h.gradient_ratio).collect();
        let (before, last) = ratios.split_at(ratios.len() - 200);
        let best = before.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(last.iter().all(|&q| q > 0.5 * best), "best before {best:e}");
    }
    assert!(!r.converged && !r.levels[0].converged);
    assert_eq!(r.opened_triangles, 0);
    // The surface is the last iterate: its own gradient gives the reported ratio.
    let g = geometry::area_gradient(&r.mesh, &r.positions);
    let gn = minimal::free_gradient_norm(&r.conditions, &g);
    assert!(
        (gn - r.final_gradient_norm).abs() <= 1e-12 * gn.max(1e-300),
        "{gn} vs {}",
        r.final_gradient_norm
    );
    assert!(r.gradient_ratio > 1e-10);
    let angle = geometry::min_angle(&r.mesh, &r.positions).unwrap();
    assert!(
        angle < 1e-3f64.to_radians(),
        "smallest angle {}°",
        angle.to_degrees()
    );
}

/// The helicoid example on an `nt` × 4 grid at the given volume about the origin.
fn helicoid_at_volume(nt: usize, volume: f64) -> (plateau::problem::Problem, minimal::CmcProblem) {
    let (problem, s) = helicoid_example_on_grid(nt, 4);
    let cmc = minimal::CmcProblem::new(minimal_problem(&s), volume, DVec3::ZERO).unwrap();
    (problem, cmc)
}

/// The run ended on the volume level set, and reports its surface's volume.
fn assert_on_volume(r: &minimal::CmcResult, volume: f64) {
    assert!((r.volume - volume).abs() < 1e-12, "volume {}", r.volume);
    let measured = geometry::cone_volume(&r.result.mesh, &r.result.positions);
    assert!(
        (measured - r.volume).abs() < 1e-12,
        "the reported volume {} is not the surface's {measured}",
        r.volume
    );
}

#[test]
fn an_indefinite_newton_system_under_a_volume_constraint_ends_the_run_with_its_surface() {
    // The 39 × 4 helicoid at volume 0.05 about the origin, without edge flips: Newton at fixed
    // volume presses a triangle flat against the boundary until no damping makes its system
    // definite. The run stops there with its last surface, on the level set.
    let (problem, cmc) = helicoid_at_volume(39, 0.05);
    let settings = MinimalSettings {
        delaunay_flips: false,
        ..solver_settings(&problem)
    };
    let r = minimal::solve_cmc(&cmc, &settings)
        .expect("an indefinite Newton system is a stop reason, not an error");
    assert_eq!(r.result.stop, StopReason::Indefinite);
    assert!(!r.result.converged);
    assert!(r.result.iterations > 0 && r.result.iterations < problem.solver.max_iterations);
    assert_on_volume(&r, 0.05);
    let angle = geometry::min_angle(&r.result.mesh, &r.result.positions).unwrap();
    assert!(
        angle < 1e-3f64.to_radians(),
        "smallest angle {}°",
        angle.to_degrees()
    );
}

#[test]
fn edge_flips_let_the_volume_constrained_helicoid_converge() {
    // The same problem with flips (the default): when Newton's system stays indefinite or
    // Newton crawls on a non-Delaunay connectivity, the edges are flipped towards Delaunay and
    // the surface is brought back to the volume. It converges, with healthy triangles and a
    // lower area than the collapsed surface the run without flips stops on.
    let (problem, cmc) = helicoid_at_volume(39, 0.05);
    let settings = solver_settings(&problem);
    let r = minimal::solve_cmc(&cmc, &settings).unwrap();
    let stuck = minimal::solve_cmc(
        &cmc,
        &MinimalSettings {
            delaunay_flips: false,
            ..settings.clone()
        },
    )
    .unwrap();
    assert!(r.result.converged, "{:?}", r.result.stop);
    assert!(r.result.gradient_ratio <= problem.solver.tolerance);
    assert!(r.result.flips > 0 && r.result.levels[0].flips == r.result.flips);
    assert_eq!(r.result.mesh.n_faces(), cmc.minimal.mesh.n_faces());
    assert_on_volume(&r, 0.05);
    let angle = geometry::min_angle(&r.result.mesh, &r.result.positions).unwrap();
    assert!(
        angle > 1f64.to_radians(),
        "smallest angle {}°",
        angle.to_degrees()
    );
    assert!(
        r.result.final_area < stuck.result.final_area - 1e-3,
        "{} vs {}",
        r.result.final_area,
        stuck.result.final_area
    );
}

#[test]
fn flattened_stars_are_removed_and_the_volume_constrained_helicoid_converges() {
    // The 37 × 4 helicoid at volume 0.1: Newton pulls two interior vertices of valence three
    // (after flips) onto the line through their neighbours, a flat star no flip can change, and
    // without the removal the run went to the iteration limit with a smallest angle of 7e-9°.
    // Each such star becomes the triangle of its link; the vertex stays, on no triangle, fixed.
    let (problem, cmc) = helicoid_at_volume(37, 0.1);
    let settings = solver_settings(&problem);
    let r = minimal::solve_cmc(&cmc, &settings).unwrap();
    let res = &r.result;
    assert!(res.converged, "{:?} {:e}", res.stop, res.gradient_ratio);
    assert!(res.gradient_ratio <= problem.solver.tolerance);
    assert_on_volume(&r, 0.1);
    assert!(res.removed_vertices >= 1);
    let mesh = &res.mesh;
    assert_eq!(mesh.n_vertices(), cmc.minimal.mesh.n_vertices());
    assert_eq!(
        mesh.n_faces() + 2 * res.removed_vertices,
        cmc.minimal.mesh.n_faces()
    );
    assert_eq!(mesh.n_unreferenced_vertices(), res.removed_vertices);
    for v in mesh.vertices().filter(|&v| mesh.is_unreferenced(v)) {
        assert!(!cmc.minimal.mesh.is_boundary_vertex(v));
        assert_eq!(res.conditions[v.idx()], Condition::Fixed(res.positions[v]));
    }
    // The surface is still a disk (Euler characteristic 1 over the referenced vertices).
    assert_eq!(mesh.euler_characteristic(), 1);
    let angle = geometry::min_angle(mesh, &res.positions).unwrap();
    assert!(
        angle > 1f64.to_radians(),
        "smallest angle {}°",
        angle.to_degrees()
    );
    // At a critical point of A − λ V the area gradient is λ times the volume gradient at the
    // free vertices.
    let ga = geometry::area_gradient(mesh, &res.positions);
    let gv = geometry::volume_gradient(mesh, &res.positions);
    let mut worst: f64 = 0.0;
    for v in mesh.vertices() {
        if res.conditions[v.idx()] == Condition::Free {
            worst = worst.max((ga[v] - r.multiplier * gv[v]).length());
        }
    }
    assert!(worst <= 1e-9, "{worst:e}");
}

#[test]
fn an_indefinite_end_on_a_collapsed_boundary_triangle_opens_it_and_the_run_converges() {
    // The 42 × 5 helicoid at volume 0.15: Newton presses interior vertices onto fixed boundary
    // edges until no damping makes its system definite, where the run used to end. Opened there
    // (and only there: a run that converges keeps its triangles), it converges.
    let (problem, s) = helicoid_example_on_grid(42, 5);
    let cmc = minimal::CmcProblem::new(minimal_problem(&s), 0.15, DVec3::ZERO).unwrap();
    let settings = solver_settings(&problem);
    let r = minimal::solve_cmc(&cmc, &settings).unwrap();
    let res = &r.result;
    assert!(res.converged, "{:?} {:e}", res.stop, res.gradient_ratio);
    assert_on_volume(&r, 0.15);
    assert!(res.opened_triangles >= 1);
    assert_eq!(
        res.mesh.n_faces() + res.opened_triangles + 2 * res.removed_vertices,
        cmc.minimal.mesh.n_faces()
    );
    assert_eq!(
        opened_apexes_on_their_chords(&cmc.minimal.mesh, res),
        res.opened_triangles
    );
    let angle = geometry::min_angle(&res.mesh, &res.positions).unwrap();
    assert!(
        angle > 1f64.to_radians(),
        "smallest angle {}°",
        angle.to_degrees()
    );
}

#[test]
fn enneper_area_converges_to_the_smooth_disk_area_at_second_order() {
    // Enneper's surface over |w| < R has area π (R² + R⁴ + R⁶/3): the metric of the Enneper map
    // is (1 + |w|²)² |dw|², and ∫₀^R (1 + r²)² 2π r dr = π (R² + R⁴ + R⁶/3).
    let r0: f64 = 0.8;
    let exact = PI * (r0.powi(2) + r0.powi(4) + r0.powi(6) / 3.0);
    let (problem, s) = example_problem("enneper");
    let settings = MinimalSettings {
        refinement_levels: 2,
        ..Default::default()
    };
    let r = solve_on_curves(&problem, &s, &settings).unwrap();
    assert!(r.converged, "ratio {:e}", r.gradient_ratio);
    assert_eq!(r.levels.len(), 3);
    let errors: Vec<f64> = r.levels.iter().map(|l| exact - l.area).collect();
    for l in &r.levels {
        assert!(l.converged && l.gradient_ratio <= 1e-10, "{l:?}");
    }
    // The inscribed boundary polygon makes every discrete area smaller than the smooth one.
    assert!(errors.iter().all(|&e| e > 0.0), "{errors:?}");
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.8..=2.2).contains(&order),
            "observed order {order}: errors {errors:?}"
        );
    }
    // The boundary stays on Enneper's curve: (R cos t − R³/3 cos 3t, R sin t + R³/3 sin 3t, R² cos 2t).
    let curve = &problem.curves()[0];
    for v in r.mesh.vertices().filter(|&v| r.mesh.is_boundary_vertex(v)) {
        let (_, d) = curve.closest_parameter(r.positions[v]);
        assert!(d < 1e-12, "{v} is {d:e} off the curve");
    }
}

#[test]
fn catenoid_schedule_refines_onto_the_circles_and_converges_at_second_order() {
    let exact = catenoid_area(0.5);
    let problem = plateau::problem::Problem {
        surface: plateau::problem::SurfaceSource::Generator {
            name: "cylinder".into(),
            params: vec![
                ("m".into(), "32".into()),
                ("n".into(), "8".into()),
                ("radius".into(), "1.0".into()),
                ("z0".into(), "-0.5".into()),
                ("z1".into(), "0.5".into()),
            ],
        },
        ..plateau::problem::Problem::default_catenoid()
    };
    let s = problem.initial_surface(std::path::Path::new(".")).unwrap();
    let settings = MinimalSettings {
        refinement_levels: 2,
        ..Default::default()
    };
    let r = solve_on_curves(&problem, &s, &settings).unwrap();
    assert!(r.converged);
    assert_eq!(r.mesh.n_vertices(), 128 * 33);
    for v in r.mesh.vertices().filter(|&v| r.mesh.is_boundary_vertex(v)) {
        let q = r.positions[v];
        assert!((q.truncate().length() - 1.0).abs() <= 1e-15 && (q.z.abs() - 0.5).abs() <= 1e-15);
    }
    let errors: Vec<f64> = r.levels.iter().map(|l| (l.area - exact).abs()).collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.8..=2.2).contains(&order),
            "observed order {order}: errors {errors:?}"
        );
    }
    // The schedule's history numbers iterations on across levels.
    assert!(r
        .history
        .windows(2)
        .all(|w| w[1].iteration == w[0].iteration + 1));
    assert_eq!(r.iterations, r.levels.iter().map(|l| l.iterations).sum());
}

#[test]
fn generic_midpoint_refinement_keeps_straight_boundaries_and_conditions() {
    // The skew quadrilateral's sides are straight: midpoints of fixed boundary edges are on them.
    let (_, s) = example_problem("skew-quadrilateral");
    let p = minimal_problem(&s);
    let fine = minimal::refine_midpoints(&p.mesh, &p.initial, &p.conditions).unwrap();
    assert_eq!(
        fine.mesh.n_vertices(),
        p.mesh.n_vertices() + p.mesh.n_edges()
    );
    let corners = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.5),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.5),
    ];
    for v in fine.mesh.vertices() {
        let c = fine.conditions[v.idx()];
        if fine.mesh.is_boundary_vertex(v) {
            let Condition::Fixed(x) = c else {
                panic!("{v}: boundary vertex not fixed")
            };
            assert_eq!(x, fine.initial[v]);
            let off = (0..4)
                .map(|k| {
                    let (a, b) = (corners[k], corners[(k + 1) % 4]);
                    let t = ((x - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                    (a + t * (b - a) - x).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(off < 1e-15, "{v} is {off:e} off the polygon");
        } else {
            assert_eq!(c, Condition::Free);
        }
    }
    let r = solve_minimal(
        &p,
        &MinimalSettings {
            refinement_levels: 1,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.converged && r.levels.len() == 2);
    assert_eq!(r.mesh.n_vertices(), fine.mesh.n_vertices());
}
