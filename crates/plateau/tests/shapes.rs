//! Cross-module checks of the shape generators: exact combinatorics, topology, the convergence of
//! icosphere volumes, and the minimality of the explicit discrete minimal surfaces of Polthier
//! Theorems 63 and 66 measured with `geometry::area_gradient` (Polthier eq. (3.3)).

use plateau::geometry::{self, DVec3, Positions};
use plateau::mesh::{SurfaceMesh, VertexId};
use plateau::shapes::{self, Diagonals, Shape, ShapeError};
use std::f64::consts::{PI, TAU};

fn vef(s: &Shape) -> (usize, usize, usize) {
    (s.mesh.n_vertices(), s.mesh.n_edges(), s.mesh.n_faces())
}

/// χ, genus and number of boundary loops.
fn topology(s: &Shape) -> (i64, i64, usize) {
    (
        s.mesh.euler_characteristic(),
        s.mesh.genus(),
        s.mesh.boundary_loops().len(),
    )
}

fn mean_edge_length(mesh: &SurfaceMesh, pos: &Positions) -> f64 {
    let l = geometry::edge_lengths(mesh, pos);
    l.as_slice().iter().sum::<f64>() / l.len() as f64
}

/// The worst interior area gradient relative to the mean edge length: (vertex, |∇ area| / ℓ̄).
fn worst_interior_gradient(mesh: &SurfaceMesh, pos: &Positions) -> (VertexId, f64) {
    let g = geometry::area_gradient(mesh, pos);
    let l = mean_edge_length(mesh, pos);
    mesh.vertices()
        .filter(|&v| !mesh.is_boundary_vertex(v))
        .map(|v| (v, g[v].length() / l))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("the surface has an interior vertex")
}

// ----- exact counts and topology -----

#[test]
fn grid_counts_and_topology() {
    for (nx, ny) in [(1, 1), (4, 7)] {
        for d in Diagonals::ALL {
            let s = shapes::grid(&shapes::Grid {
                nx,
                ny,
                diagonals: d,
                ..Default::default()
            })
            .unwrap();
            let e = nx * (ny + 1) + ny * (nx + 1) + nx * ny;
            assert_eq!(vef(&s), ((nx + 1) * (ny + 1), e, 2 * nx * ny));
            assert_eq!(topology(&s), (1, 0, 1));
        }
    }
    for n in [1, 3] {
        let s = shapes::z_grid(&shapes::ZGrid {
            n,
            ..Default::default()
        })
        .unwrap();
        let k = 2 * n;
        assert_eq!(
            vef(&s),
            ((k + 1).pow(2), 2 * k * (k + 1) + k * k, 2 * k * k)
        );
        assert_eq!(topology(&s), (1, 0, 1));
    }
}

#[test]
fn disk_and_annulus_counts_and_topology() {
    for rings in [1, 5] {
        let s = shapes::disk(&shapes::Disk { rings, radius: 2.0 }).unwrap();
        assert_eq!(
            vef(&s),
            (
                1 + 3 * rings * (rings + 1),
                3 * rings * (3 * rings + 1),
                6 * rings * rings
            )
        );
        assert_eq!(topology(&s), (1, 0, 1));
        let area = geometry::total_area(&s.mesh, &s.positions);
        // Inscribed polygon of the outer ring: 6R sides of radius 2.
        let n = 6.0 * rings as f64;
        assert!(
            (area - 0.5 * n * 4.0 * (TAU / n).sin()).abs() < 1e-12,
            "{area}"
        );
        for f in s.mesh.faces() {
            let [a, b, c] = s.mesh.face_vertices(f).map(|v| s.positions[v]);
            assert!((b - a).cross(c - a).z > 0.0, "disk normal +z");
        }
    }
    for (m, n) in [(3, 1), (10, 4)] {
        let s = shapes::annulus(&shapes::Annulus {
            m,
            n,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(vef(&s), (m * (n + 1), m * (3 * n + 1), 2 * m * n));
        assert_eq!(topology(&s), (0, 0, 2));
        for f in s.mesh.faces() {
            let [a, b, c] = s.mesh.face_vertices(f).map(|v| s.positions[v]);
            assert!((b - a).cross(c - a).z > 0.0, "annulus normal +z");
        }
    }
}

#[test]
fn cylinder_and_catenoid_counts_and_topology() {
    for (m, n) in [(3, 1), (16, 5)] {
        for d in Diagonals::ALL {
            let c = shapes::cylinder(&shapes::Cylinder {
                m,
                n,
                diagonals: d,
                ..Default::default()
            })
            .unwrap();
            assert_eq!(vef(&c), (m * (n + 1), m * (3 * n + 1), 2 * m * n));
            assert_eq!(topology(&c), (0, 0, 2));
            let k = shapes::catenoid(&shapes::Catenoid {
                m,
                n,
                diagonals: d,
                ..Default::default()
            })
            .unwrap();
            assert_eq!(vef(&k), (m * (n + 1), m * (3 * n + 1), 2 * m * n));
            assert_eq!(topology(&k), (0, 0, 2));
            for v in k.mesh.vertices() {
                let p = k.positions[v];
                assert!((p.truncate().length() - p.z.cosh()).abs() < 1e-14);
            }
        }
    }
    // The default cylinder is the catenoid problem's boundary: unit circles at z = ±1/2.
    let c = shapes::cylinder(&shapes::Cylinder::default()).unwrap();
    for l in c.mesh.boundary_loops() {
        let z: Vec<f64> = l
            .vertices(&c.mesh)
            .iter()
            .map(|&v| c.positions[v].z)
            .collect();
        assert!(z.iter().all(|&z| z == z.signum() * 0.5));
    }
}

#[test]
fn helicoid_sample_counts_and_surface() {
    for (ns, nt) in [(1, 1), (6, 20)] {
        let p = shapes::Helicoid {
            ns,
            nt,
            ..Default::default()
        };
        let s = shapes::helicoid(&p).unwrap();
        let e = ns * (nt + 1) + nt * (ns + 1) + ns * nt;
        assert_eq!(vef(&s), ((ns + 1) * (nt + 1), e, 2 * ns * nt));
        assert_eq!(topology(&s), (1, 0, 1));
        for v in s.mesh.vertices() {
            let q = s.positions[v];
            let t = q.z / p.c;
            assert!(
                (q.x * t.sin() - q.y * t.cos()).abs() < 1e-14,
                "on the helicoid"
            );
        }
    }
}

#[test]
fn torus_is_genus_one_with_positive_volume() {
    for (m, n) in [(3, 3), (24, 10)] {
        let s = shapes::torus(&shapes::Torus {
            m,
            n,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(vef(&s), (m * n, 3 * m * n, 2 * m * n));
        assert_eq!(topology(&s), (0, 1, 0));
        assert!(geometry::enclosed_volume(&s.mesh, &s.positions).unwrap() > 0.0);
    }
    let s = shapes::torus(&shapes::Torus {
        m: 200,
        n: 100,
        ..Default::default()
    })
    .unwrap();
    let vol = geometry::enclosed_volume(&s.mesh, &s.positions).unwrap();
    let exact = 2.0 * PI * PI * 1.0 * 0.4 * 0.4;
    assert!((vol - exact).abs() < 1e-3 * exact, "{vol} vs {exact}");
}

#[test]
fn platonic_counts_and_euler_characteristic() {
    let o = shapes::octahedron(&Default::default()).unwrap();
    assert_eq!(vef(&o), (6, 12, 8));
    assert_eq!(topology(&o), (2, 0, 0));
    for k in 0..=4usize {
        let s = shapes::icosphere(&shapes::Icosphere {
            level: k,
            radius: 1.5,
        })
        .unwrap();
        let q = 4usize.pow(k as u32);
        assert_eq!(vef(&s), (10 * q + 2, 30 * q, 20 * q), "level {k}");
        assert_eq!(topology(&s), (2, 0, 0), "level {k}");
        for v in s.mesh.vertices() {
            assert!((s.positions[v].length() - 1.5).abs() < 1e-14);
        }
        assert!(geometry::enclosed_volume(&s.mesh, &s.positions).unwrap() > 0.0);
    }
}

#[test]
fn icosphere_volume_converges_at_second_order() {
    let exact = 4.0 * PI / 3.0;
    let err: Vec<f64> = (1..=5)
        .map(|level| {
            let s = shapes::icosphere(&shapes::Icosphere { level, radius: 1.0 }).unwrap();
            exact - geometry::enclosed_volume(&s.mesh, &s.positions).unwrap()
        })
        .collect();
    assert!(err.iter().all(|&e| e > 0.0), "inscribed: {err:?}");
    let order: Vec<f64> = err.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    for (k, &o) in order.iter().enumerate().skip(1) {
        assert!(
            (1.8..=2.2).contains(&o),
            "order between levels {} and {}: {o} (all: {order:?})",
            k + 1,
            k + 2
        );
    }
}

// ----- Theorem 63: discrete catenoid -----

fn catenoid_params() -> Vec<shapes::DiscreteCatenoid> {
    let mut out = Vec::new();
    for (k, delta, r, z0, rows) in [
        (3, 0.3, 1.0, -0.6, 4),
        (6, 0.1, 0.5, 0.0, 5),
        (12, 0.25, 1.0, -0.75, 6),
        (17, 0.5, 2.0, 1.3, 7),
        (40, 0.05, 1.0, -1.0, 40),
    ] {
        for diagonals in Diagonals::ALL {
            out.push(shapes::DiscreteCatenoid {
                k,
                delta,
                r,
                z0,
                rows,
                diagonals,
                seed: 3,
            });
        }
    }
    out
}

#[test]
fn discrete_catenoid_counts_and_topology() {
    for p in catenoid_params() {
        let s = shapes::discrete_catenoid(&p).unwrap();
        let (k, n) = (p.k, p.rows);
        assert_eq!(vef(&s), (k * (n + 1), k * (3 * n + 1), 2 * k * n), "{p:?}");
        assert_eq!(topology(&s), (0, 0, 2));
    }
}

#[test]
fn discrete_catenoid_is_minimal_for_every_triangulation() {
    for p in catenoid_params() {
        let s = shapes::discrete_catenoid(&p).unwrap();
        let (v, g) = worst_interior_gradient(&s.mesh, &s.positions);
        assert!(g < 1e-12, "{p:?}: |grad| / mean edge = {g:e} at {v}");
    }
}

#[test]
fn discrete_catenoid_trapezoids_are_planar_and_meridians_cosh() {
    let p = shapes::DiscreteCatenoid::default();
    let s = shapes::discrete_catenoid(&p).unwrap();
    let (k, a) = (p.k, p.a());
    for j in 0..p.rows {
        for l in 0..k {
            let q = |l: usize, j: usize| s.positions[VertexId((j * k + l % k) as u32)];
            let (p00, p10, p01, p11) = (q(l, j), q(l + 1, j), q(l, j + 1), q(l + 1, j + 1));
            let n = (p10 - p00).cross(p01 - p00).normalize();
            assert!(
                n.dot(p11 - p00).abs() < 1e-14,
                "trapezoid ({l}, {j}) is planar"
            );
        }
        let x = s.positions[VertexId((j * k) as u32)];
        assert!((x.x - p.r * (a * x.z / p.r).cosh()).abs() < 1e-14);
        assert!((x.z - (p.z0 + j as f64 * p.delta)).abs() < 1e-15);
    }
}

#[test]
fn perturbed_catenoid_is_not_minimal() {
    for p in catenoid_params()
        .into_iter()
        .filter(|p| p.diagonals == Diagonals::Right)
    {
        let mut s = shapes::discrete_catenoid(&p).unwrap();
        let a = 1.01 * p.a();
        for v in s.mesh.vertices() {
            let q = s.positions[v];
            let x = p.r * (a * q.z / p.r).cosh();
            s.positions[v] = DVec3::new(0.0, 0.0, q.z) + x * q.truncate().normalize().extend(0.0);
        }
        let (_, g) = worst_interior_gradient(&s.mesh, &s.positions);
        assert!(g > 1e-4, "{p:?}: perturbed catenoid gradient only {g:e}");
    }
}

#[test]
fn corollary64_catenoid_interpolates_cosh() {
    for k in [3, 4, 6, 10, 50, 1000] {
        let delta = shapes::corollary64_delta(k).unwrap();
        // 1 + cos θ + δ² − (1 + cos θ) cosh δ, in the cancellation-free form δ² − 2c sinh²(δ/2).
        let c = 2.0 * (PI / k as f64).cos().powi(2);
        let residual = delta * delta - 2.0 * c * (0.5 * delta).sinh().powi(2);
        assert!(
            residual.abs() < 1e-12 * delta * delta,
            "k = {k}: {residual:e}"
        );
        let p = shapes::DiscreteCatenoid::corollary64(k, -1.0, 8).unwrap();
        assert!((p.a() - 1.0).abs() < 1e-9, "k = {k}: a = {}", p.a());
        let s = shapes::discrete_catenoid(&p).unwrap();
        for v in s.mesh.vertices() {
            let q = s.positions[v];
            assert!((q.truncate().length() - q.z.cosh()).abs() < 1e-8 * q.z.cosh());
        }
        let (_, g) = worst_interior_gradient(&s.mesh, &s.positions);
        assert!(g < 1e-12, "k = {k}: {g:e}");
    }
    // Corollary 65: as θ → 0, δ → 0 (the root approaches the small-δ limit a → √2/√(1+cos θ)).
    assert!(shapes::corollary64_delta(1000).unwrap() < shapes::corollary64_delta(10).unwrap());
}

// ----- Theorem 66: discrete helicoid -----

fn helicoid_params() -> Vec<shapes::DiscreteHelicoid> {
    let mut out = Vec::new();
    for (theta, r, delta, x0, i0, i1, j0, j1) in [
        (0.5, 0.25, 0.25, 0.0, -6, 6, -4, 4),
        (0.2, 1.0, 0.1, 0.3, 0, 9, 0, 7),
        (1.2, 0.7, 0.6, -0.4, -3, 4, -2, 5),
        (PI / 4.0, 2.0, -0.3, 1.0, 10, 17, -8, -1),
        (0.05, 0.1, 0.05, 0.0, -20, 20, -10, 10),
    ] {
        for odd_centres in [false, true] {
            out.push(shapes::DiscreteHelicoid {
                theta,
                r,
                delta,
                x0,
                i0,
                i1,
                j0,
                j1,
                odd_centres,
            });
        }
    }
    out
}

fn helicoid_index(p: &shapes::DiscreteHelicoid, i: i64, j: i64) -> VertexId {
    let ni = (p.i1 - p.i0) as usize;
    VertexId(((i - p.i0) as usize + (j - p.j0) as usize * (ni + 1)) as u32)
}

fn is_centre(p: &shapes::DiscreteHelicoid, i: i64, j: i64) -> bool {
    (i + j).rem_euclid(2) == i64::from(p.odd_centres)
}

#[test]
fn discrete_helicoid_counts_positions_and_valences() {
    for p in helicoid_params() {
        let s = shapes::discrete_helicoid(&p).unwrap();
        let (ni, nj) = ((p.i1 - p.i0) as usize, (p.j1 - p.j0) as usize);
        let e = ni * (nj + 1) + nj * (ni + 1) + ni * nj;
        assert_eq!(vef(&s), ((ni + 1) * (nj + 1), e, 2 * ni * nj), "{p:?}");
        assert_eq!(topology(&s), (1, 0, 1));
        for i in p.i0..=p.i1 {
            for j in p.j0..=p.j1 {
                let v = helicoid_index(&p, i, j);
                let rho = p.r * (p.x0 + j as f64 * p.delta).sinh() / p.theta.sin();
                let phi = i as f64 * p.theta;
                let want = DVec3::new(rho * phi.cos(), rho * phi.sin(), i as f64 * p.r);
                assert!((s.positions[v] - want).length() < 1e-14 * (1.0 + want.length()));
                if !s.mesh.is_boundary_vertex(v) {
                    let val = if is_centre(&p, i, j) { 4 } else { 8 };
                    assert_eq!(s.mesh.valence(v), val, "({i}, {j})");
                }
            }
        }
    }
}

#[test]
fn discrete_helicoid_quadrilaterals_are_planar() {
    for p in helicoid_params() {
        let s = shapes::discrete_helicoid(&p).unwrap();
        let at = |i, j| s.positions[helicoid_index(&p, i, j)];
        let scale = mean_edge_length(&s.mesh, &s.positions);
        let mut worst = 0.0f64;
        for i in p.i0 + 1..p.i1 {
            for j in p.j0 + 1..p.j1 {
                if !is_centre(&p, i, j) {
                    continue;
                }
                let (c, a, b, cc, d) = (
                    at(i, j),
                    at(i, j - 1),
                    at(i + 1, j),
                    at(i, j + 1),
                    at(i - 1, j),
                );
                // (i, j±1) share the height ir with the centre.
                assert_eq!(a.z, c.z);
                assert_eq!(cc.z, c.z);
                let n = (cc - a).cross(b - d).normalize();
                for q in [c, b, cc, d] {
                    worst = worst.max(n.dot(q - a).abs() / scale);
                }
                // The two edge pairs meeting at (i, j±1) have equal lengths.
                assert!(((b - a).length() - (d - a).length()).abs() < 1e-12 * scale);
                assert!(((b - cc).length() - (d - cc).length()).abs() < 1e-12 * scale);
            }
        }
        assert!(worst < 1e-13, "{p:?}: non-planarity {worst:e}");
    }
}

#[test]
fn discrete_helicoid_is_minimal() {
    for p in helicoid_params() {
        let s = shapes::discrete_helicoid(&p).unwrap();
        let (v, g) = worst_interior_gradient(&s.mesh, &s.positions);
        assert!(g < 1e-12, "{p:?}: |grad| / mean edge = {g:e} at {v}");
    }
}

#[test]
fn perturbed_helicoid_is_not_minimal() {
    for p in helicoid_params() {
        let mut s = shapes::discrete_helicoid(&p).unwrap();
        for i in p.i0..=p.i1 {
            for j in p.j0..=p.j1 {
                // x_j = x0 + jδ replaced by a non-affine sequence.
                let xj = p.x0 + j as f64 * p.delta + 0.05 * p.delta * (j as f64).powi(2);
                let rho = p.r * xj.sinh() / p.theta.sin();
                let phi = i as f64 * p.theta;
                s.positions[helicoid_index(&p, i, j)] =
                    DVec3::new(rho * phi.cos(), rho * phi.sin(), i as f64 * p.r);
            }
        }
        let (_, g) = worst_interior_gradient(&s.mesh, &s.positions);
        assert!(g > 1e-4, "{p:?}: perturbed helicoid gradient only {g:e}");
    }
}

// ----- counterexamples -----

#[test]
fn max_principle_counterexample() {
    let centre = VertexId(6);
    for u in [0.5, 1.0, 2.0, 3.0, 5.0, 20.0] {
        let s = shapes::max_principle_counterexample(&shapes::MaxPrincipleCounterexample { u })
            .unwrap();
        assert_eq!(vef(&s), (7, 12, 6));
        assert_eq!(topology(&s), (1, 0, 1));
        assert!(!s.mesh.is_boundary_vertex(centre));
        let g = geometry::area_gradient(&s.mesh, &s.positions)[centre];
        assert!(g.length() < 1e-12, "u = {u}: gradient {g}");
        let h = s.positions[centre].z;
        // The link's z-range is [-u, 0]; on the axis x = y = 0 the hull is exactly that range.
        if u < 2.0 {
            assert!(
                -u < h && h < 0.0,
                "u = {u}: h = {h} should be inside the hull"
            );
        } else if u > 2.0 {
            assert!(
                h > 0.0,
                "u = {u}: h = {h} should be above every link vertex"
            );
        } else {
            assert!(h.abs() < 1e-12, "u = 2: h = {h} should be on the hull");
        }
    }
    // The paper gives no closed form for h; numerically h(1) agrees with 1 − √2 to round-off.
    let h1 = shapes::max_principle_centre_height(1.0).unwrap();
    assert!((h1 - (1.0 - 2f64.sqrt())).abs() < 1e-14, "{h1}");
}

#[test]
fn schwarz_lantern_area_grows_with_n_m_cubed() {
    let mut last = 0.0;
    for m in [4, 8, 16, 32] {
        let s = shapes::schwarz_lantern(&shapes::SchwarzLantern {
            m,
            n: m * m * m,
            ..Default::default()
        })
        .unwrap();
        let n = m * m * m;
        assert_eq!(vef(&s), (m * (n + 1), m * (3 * n + 1), 2 * m * n));
        assert_eq!(topology(&s), (0, 0, 2));
        for v in s.mesh.vertices() {
            let p = s.positions[v];
            assert!((p.truncate().length() - 1.0).abs() < 1e-14);
            assert!((0.0..=1.0).contains(&p.z));
        }
        let area = geometry::total_area(&s.mesh, &s.positions);
        // 2mn isosceles triangles: base 2 sin(π/m), height √((H/n)² + (1 − cos(π/m))²).
        let t = PI / m as f64;
        let exact = (m * n) as f64
            * 2.0
            * t.sin()
            * (1.0 / (n * n) as f64 + (1.0 - t.cos()).powi(2)).sqrt();
        assert!(
            (area - exact).abs() < 1e-9 * exact,
            "m = {m}: {area} vs {exact}"
        );
        assert!(area > 1.5 * last, "m = {m}: area {area} after {last}");
        // Asymptotically π³ R² m.
        if m == 32 {
            assert!(
                (area / (PI.powi(3) * m as f64) - 1.0).abs() < 0.05,
                "{area}"
            );
        }
        last = area;
    }
    // With n = m the lantern's area tends to the cylinder's 2π R H.
    let s = shapes::schwarz_lantern(&shapes::SchwarzLantern {
        m: 256,
        n: 256,
        ..Default::default()
    })
    .unwrap();
    let area = geometry::total_area(&s.mesh, &s.positions);
    assert!((area - TAU).abs() < 2e-3, "{area}");
}

#[test]
fn four_eight_cylinder_vertices_and_valences() {
    for n in [2, 6] {
        let s = shapes::four_eight_cylinder(&shapes::FourEightCylinder { n }).unwrap();
        let m = 2 * n;
        assert_eq!(vef(&s), (m * (m + 1), m * (3 * m + 1), 2 * m * m));
        assert_eq!(topology(&s), (0, 0, 2));
        let h = 2.0 * (PI / m as f64).sin();
        for v in s.mesh.vertices() {
            let p = s.positions[v];
            assert!((p.truncate().length() - 1.0).abs() < 1e-14);
            let (i, j) = (v.0 as usize % m, v.0 as usize / m);
            let z = if j == m { TAU } else { j as f64 * h };
            assert_eq!(p.z, z);
            if !s.mesh.is_boundary_vertex(v) {
                let want = if (i + j) % 2 == 0 { 8 } else { 4 };
                assert_eq!(s.mesh.valence(v), want, "({i}, {j})");
            }
        }
        // All faces below the top layer are halves of squares of side h_n.
        for e in s.mesh.edges() {
            let [a, b] = s.mesh.edge_vertices(e);
            let (pa, pb) = (s.positions[a], s.positions[b]);
            if pa.z.max(pb.z) < TAU - 1e-9 {
                let l = (pa - pb).length();
                assert!(
                    (l - h).abs() < 1e-13 || (l - h * 2f64.sqrt()).abs() < 1e-13,
                    "{l}"
                );
            }
        }
    }
}

// ----- robustness -----

#[test]
fn closed_surfaces_have_outward_normals() {
    let closed = [
        shapes::octahedron(&Default::default()).unwrap(),
        shapes::icosphere(&Default::default()).unwrap(),
        shapes::torus(&Default::default()).unwrap(),
    ];
    for s in &closed {
        assert!(geometry::enclosed_volume(&s.mesh, &s.positions).unwrap() > 0.0);
    }
}

#[test]
fn hostile_parameters_never_panic() {
    let floats = [
        0.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        1e308,
        1e-308,
    ];
    let ints = [
        "0",
        "1",
        "2",
        "3",
        "-1",
        "4294967296",
        "18446744073709551615",
        "x",
    ];
    for spec in shapes::catalog() {
        for param in spec.params {
            let values: Vec<String> = match param.kind {
                shapes::ParamKind::Float => floats.iter().map(|x| x.to_string()).collect(),
                shapes::ParamKind::Int => ints.iter().map(|s| s.to_string()).collect(),
                _ => vec!["maybe".into()],
            };
            for v in values {
                let r = shapes::generate(spec.name, &[(param.name.to_string(), v.clone())]);
                if let Err(e) = &r {
                    assert!(!e.to_string().is_empty());
                    assert!(
                        !matches!(e, ShapeError::Mesh(_)),
                        "{} --{} {v}: mesh error {e}",
                        spec.name,
                        param.name
                    );
                }
            }
        }
    }
}
