//! Mesh-quality control of the Plateau solver (Polthier §3.5): uniform 1-to-4 refinement with
//! exact counts and boundary vertices on the true curves, and edge flips towards the Delaunay
//! criterion (opposite angles summing to at most π) that keep the boundary.

use std::f64::consts::PI;
use std::path::Path;

use plateau::geometry::{self, DVec3, Positions};
use plateau::linalg::Condition;
use plateau::mesh::{subdivide, SurfaceMesh};
use plateau::problem::Problem;
use plateau::shapes::{self, Cylinder};

fn meshes() -> Vec<(&'static str, SurfaceMesh, Positions)> {
    let mut out = Vec::new();
    let c = shapes::cylinder(&Cylinder {
        m: 12,
        n: 3,
        ..Default::default()
    })
    .unwrap();
    out.push(("cylinder", c.mesh, c.positions));
    let d = shapes::disk(&shapes::Disk {
        rings: 3,
        radius: 1.0,
    })
    .unwrap();
    out.push(("disk", d.mesh, d.positions));
    let s = shapes::icosphere(&shapes::Icosphere {
        level: 1,
        ..Default::default()
    })
    .unwrap();
    out.push(("icosphere", s.mesh, s.positions));
    let g = shapes::grid(&shapes::Grid {
        nx: 5,
        ny: 3,
        diagonals: shapes::Diagonals::Random,
        seed: 11,
        ..Default::default()
    })
    .unwrap();
    out.push(("random grid", g.mesh, g.positions));
    out
}

#[test]
fn subdivision_counts_are_exact() {
    for (name, m, _) in meshes() {
        let (v, e, f) = (m.n_vertices(), m.n_edges(), m.n_faces());
        let s = subdivide(&m).unwrap();
        let r = &s.mesh;
        assert_eq!(r.n_vertices(), v + e, "{name}: V' = V + E");
        assert_eq!(r.n_edges(), 2 * e + 3 * f, "{name}: E' = 2E + 3F");
        assert_eq!(r.n_faces(), 4 * f, "{name}: F' = 4F");
        assert_eq!(
            r.n_boundary_edges(),
            2 * m.n_boundary_edges(),
            "{name}: boundary edges double"
        );
        assert_eq!(r.euler_characteristic(), m.euler_characteristic(), "{name}");
        assert_eq!(r.boundary_loops().len(), m.boundary_loops().len(), "{name}");
        // Twice more: the counts compose.
        let s2 = subdivide(r).unwrap();
        assert_eq!(s2.mesh.n_faces(), 16 * f, "{name}");
        assert_eq!(s2.mesh.n_vertices(), r.n_vertices() + r.n_edges(), "{name}");
    }
}

#[test]
fn midpoint_subdivision_keeps_area_of_planar_meshes_and_splits_faces_into_quarters() {
    let (_, m, p) = meshes().pop().unwrap();
    let s = subdivide(&m).unwrap();
    let q = geometry::subdivide_positions(&m, &s, &p);
    let (a, b) = (
        geometry::face_areas(&m, &p),
        geometry::face_areas(&s.mesh, &q),
    );
    for f in m.faces() {
        for k in 0..4 {
            let child = plateau::mesh::FaceId((4 * f.idx() + k) as u32);
            assert!(
                (b[child] - 0.25 * a[f]).abs() < 1e-16,
                "{f}: child {k} area {} vs {}",
                b[child],
                a[f]
            );
        }
    }
}

#[test]
fn refined_catenoid_boundary_stays_on_the_circles() {
    let problem = Problem::default_catenoid();
    let mut surface = problem.initial_surface(Path::new(".")).unwrap();
    for level in 1..=2 {
        let pos = surface.positions.clone();
        let fine = problem.refine_surface(&surface, &pos).unwrap();
        assert_eq!(
            fine.mesh.n_vertices(),
            surface.mesh.n_vertices() + surface.mesh.n_edges()
        );
        let mut on_circle = 0;
        for v in fine.mesh.vertices() {
            let q = fine.positions[v];
            if fine.mesh.is_boundary_vertex(v) {
                let r = q.truncate().length();
                assert!((r - 1.0).abs() <= 1e-15, "level {level}: {v} at radius {r}");
                assert!((q.z.abs() - 0.5).abs() <= 1e-15, "level {level}: {v}");
                assert_eq!(fine.conditions[v.idx()], Condition::Fixed(q));
                on_circle += 1;
            } else {
                assert_eq!(fine.conditions[v.idx()], Condition::Free);
            }
        }
        // Two circles of 64·2^level vertices, equally spaced in angle.
        assert_eq!(on_circle, 2 * (64 << level));
        let loops = fine.mesh.boundary_loops();
        for lp in &loops {
            let vs = lp.vertices(&fine.mesh);
            for w in vs.windows(2) {
                let (a, b) = (fine.positions[w[0]], fine.positions[w[1]]);
                let chord = 2.0 * (PI / (64 << level) as f64).sin();
                assert!(((a - b).length() - chord).abs() < 1e-14);
            }
        }
        surface = fine;
    }
}

#[test]
fn delaunay_flips_satisfy_the_criterion_and_keep_the_boundary() {
    // A disk with a jittered interior lifted onto a paraboloid: curved, with many non-Delaunay
    // edges.
    let d = shapes::disk(&shapes::Disk {
        rings: 6,
        radius: 1.0,
    })
    .unwrap();
    let mut pos = d.positions.clone();
    for v in d.mesh.vertices() {
        let k = v.idx() as f64;
        if !d.mesh.is_boundary_vertex(v) {
            pos[v] += DVec3::new(0.06 * (2.3 * k).sin(), 0.06 * (1.1 * k).cos(), 0.0);
        }
        let q = pos[v];
        pos[v].z = 0.3 * (q.x * q.x + q.y * q.y);
    }
    let before = geometry::non_delaunay_edges(&d.mesh, &pos, 0.0).len();
    assert!(before > 0);
    let out = geometry::delaunay_flips(&d.mesh, &pos, 0.0, usize::MAX).unwrap();
    assert!(out.flips >= before);
    for (e, s) in geometry::edge_opposite_angle_sums(&out.mesh, &pos)
        .into_iter()
        .enumerate()
    {
        if let Some(s) = s {
            assert!(s <= PI + 1e-12, "edge {e}: α + β = {s}");
        }
    }
    let boundary = |m: &SurfaceMesh| {
        let mut b: Vec<[u32; 2]> = m
            .edges()
            .filter(|&e| m.is_boundary_edge(e))
            .map(|e| m.edge_vertices(e).map(|v| v.0))
            .collect();
        b.sort_unstable();
        b
    };
    assert_eq!(boundary(&out.mesh), boundary(&d.mesh));
    assert_eq!(out.mesh.n_faces(), d.mesh.n_faces());
    assert_eq!(out.mesh.n_edges(), d.mesh.n_edges());
    assert_eq!(
        out.mesh.euler_characteristic(),
        d.mesh.euler_characteristic()
    );
    // Idempotent: nothing left to flip.
    assert_eq!(
        geometry::delaunay_flips(&out.mesh, &pos, 0.0, usize::MAX)
            .unwrap()
            .flips,
        0
    );
}

#[test]
fn is_delaunay_agrees_with_the_angle_sums() {
    // A jittered, lifted disk: many edges violate the criterion by amounts spread over several
    // orders of magnitude, so each tolerance splits them differently.
    let d = shapes::disk(&shapes::Disk {
        rings: 6,
        radius: 1.0,
    })
    .unwrap();
    for amp in [0.0, 0.02, 0.06, 0.12] {
        let mut pos = d.positions.clone();
        for v in d.mesh.vertices() {
            let k = v.idx() as f64;
            if !d.mesh.is_boundary_vertex(v) {
                pos[v] += DVec3::new(amp * (2.3 * k).sin(), amp * (1.1 * k).cos(), 0.0);
            }
            let q = pos[v];
            pos[v].z = 0.3 * (q.x * q.x + q.y * q.y);
        }
        let sums: Vec<f64> = geometry::edge_opposite_angle_sums(&d.mesh, &pos)
            .into_iter()
            .flatten()
            .collect();
        let worst = sums.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // Tolerances around the worst excess, on both sides of it, and the exact criterion.
        let excess = worst - PI;
        let mut tols = vec![0.0, 1e-12, 1e-3, 0.1];
        if excess > 0.0 {
            tols.extend([0.5 * excess, 0.999 * excess, 1.001 * excess]);
        }
        for tol in tols {
            // Against the angle sums themselves (the two functions share their shortcut).
            let expected: Vec<usize> = geometry::edge_opposite_angle_sums(&d.mesh, &pos)
                .into_iter()
                .enumerate()
                .filter(|(_, s)| s.is_some_and(|s| s > PI + tol))
                .map(|(e, _)| e)
                .collect();
            let got: Vec<usize> = geometry::non_delaunay_edges(&d.mesh, &pos, tol)
                .into_iter()
                .map(|e| e.idx())
                .collect();
            let what = format!("amplitude {amp}, tolerance {tol}, worst excess {excess}");
            assert_eq!(got, expected, "{what}");
            assert_eq!(
                geometry::is_delaunay(&d.mesh, &pos, tol),
                expected.is_empty(),
                "{what}"
            );
        }
        if amp >= 0.06 {
            assert!(
                excess > 1e-3,
                "amplitude {amp}: the test needs violated edges"
            );
        }
    }
    // After the flips nothing violates the criterion they used.
    let mut pos = d.positions.clone();
    for v in d.mesh.vertices() {
        let k = v.idx() as f64;
        if !d.mesh.is_boundary_vertex(v) {
            pos[v] += DVec3::new(0.06 * (2.3 * k).sin(), 0.06 * (1.1 * k).cos(), 0.0);
        }
    }
    assert!(!geometry::is_delaunay(&d.mesh, &pos, 1e-3));
    let out = geometry::delaunay_flips(&d.mesh, &pos, 1e-3, usize::MAX).unwrap();
    assert!(geometry::is_delaunay(&out.mesh, &pos, 1e-3));
}

#[test]
fn an_opened_boundary_vertex_joins_its_circle_on_refinement() {
    // The default catenoid: press one interior vertex onto the chord of the boundary edge of
    // its triangle, open that triangle (the vertex becomes a boundary vertex fixed on the
    // chord, inside the unit circle), then refine on the true curves: the vertex moves onto the
    // circle like the new boundary vertices, and every boundary vertex sits on the circle.
    let problem = Problem::default_catenoid();
    let surface = problem.initial_surface(Path::new(".")).unwrap();
    let (mesh, mut pos) = (&surface.mesh, surface.positions.clone());
    let f = mesh
        .faces()
        .find(|&f| {
            let [e0, e1, e2] = mesh.face_edges(f);
            [e0, e1, e2]
                .iter()
                .filter(|&&e| mesh.is_boundary_edge(e))
                .count()
                == 1
        })
        .unwrap();
    let vs = mesh.face_vertices(f);
    let k = vs
        .iter()
        .position(|&v| !mesh.is_boundary_vertex(v))
        .unwrap();
    let (apex, a, b) = (vs[k], pos[vs[(k + 1) % 3]], pos[vs[(k + 2) % 3]]);
    // Just inside the chord, towards the surface: an angle of about 179.9° at the apex.
    let mid = 0.5 * (a + b);
    pos[apex] = mid + 1e-4 * (pos[apex] - mid).normalize();
    let (opened, triangles) = plateau::minimal::boundary_collapse::open_collapsed_triangles(
        mesh,
        &pos,
        &surface.conditions,
    )
    .unwrap()
    .expect("the triangle has collapsed onto its boundary edge");
    assert_eq!(triangles.len(), 1);
    assert_eq!(triangles[0].apex, apex);
    let chord_point = opened.initial[apex];
    let t = (chord_point - a).dot(b - a) / (b - a).length_squared();
    assert!(
        (a + t * (b - a) - chord_point).length() < 1e-15,
        "on the chord"
    );
    assert!((chord_point - mid).length() <= 1e-4);
    assert!(
        chord_point.truncate().length() < 1.0 - 1e-5,
        "on the chord, inside the circle"
    );
    let coarse = plateau::problem::InitialSurface {
        mesh: opened.mesh.clone(),
        positions: opened.initial.clone(),
        conditions: opened.conditions.clone(),
        assignments: surface.assignments.clone(),
    };
    let fine = problem.refine_surface(&coarse, &opened.initial).unwrap();
    let q = fine.positions[apex];
    assert!((q.truncate().length() - 1.0).abs() <= 1e-15, "{q}");
    assert!((q.z.abs() - 0.5).abs() <= 1e-15);
    assert_eq!(fine.conditions[apex.idx()], Condition::Fixed(q));
    let mut boundary = 0;
    for v in fine
        .mesh
        .vertices()
        .filter(|&v| fine.mesh.is_boundary_vertex(v))
    {
        let p = fine.positions[v];
        assert!((p.truncate().length() - 1.0).abs() <= 1e-15, "{v} at {p}");
        assert_eq!(fine.conditions[v.idx()], Condition::Fixed(p));
        boundary += 1;
    }
    // Two circles of 128 vertices, and the opened vertex with its two new edge vertices.
    assert_eq!(boundary, 2 * 128 + 2);
    assert_eq!(
        fine.assignments
            .iter()
            .map(|a| a.vertices.len())
            .sum::<usize>(),
        boundary
    );
}
