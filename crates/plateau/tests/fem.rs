//! Identities of the finite-element operators (Polthier §2, Wardetzky §2), looped over a family of
//! generated meshes: closed, with boundary, planar, jittered, and with obtuse triangles.

#![allow(non_snake_case, clippy::needless_range_loop)]

use faer::Side;
use plateau::fem::{self, Csc, FemError, LumpedMass};
use plateau::geometry::{self, DVec3, EdgeLengths, Positions};
use plateau::mesh::{EdgeData, FaceId, Id, SurfaceMesh, VertexData, VertexId};
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

// ---------------------------------------------------------------- meshes

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Diag {
    /// Every square cut from (i, j) to (i+1, j+1).
    Main,
    /// Every square cut from (i+1, j) to (i, j+1).
    Anti,
    /// Alternating.
    Mixed,
}

struct M {
    name: &'static str,
    mesh: SurfaceMesh,
    pos: Positions,
    planar: bool,
    closed: bool,
}

fn build(name: &'static str, p: Vec<DVec3>, t: &[[u32; 3]], planar: bool) -> M {
    let mesh = SurfaceMesh::from_triangles(p.len(), t).unwrap();
    let closed = mesh.is_closed();
    M {
        name,
        mesh,
        pos: Positions::from_vec(p),
        planar,
        closed,
    }
}

/// Grid triangles of an (nx+1)×(ny+1) vertex lattice.
fn grid_triangles(nx: u32, ny: u32, diag: Diag) -> Vec<[u32; 3]> {
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut t = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            let main = match diag {
                Diag::Main => true,
                Diag::Anti => false,
                Diag::Mixed => (i + j) % 2 == 0,
            };
            if main {
                t.push([a, b, c]);
                t.push([a, c, d]);
            } else {
                t.push([a, b, d]);
                t.push([b, c, d]);
            }
        }
    }
    t
}

/// Integer grid points (i + x0, j + y0) of Z×Z.
fn z_grid(nx: u32, ny: u32, x0: f64, y0: f64, diag: Diag) -> (SurfaceMesh, Positions) {
    let mut p = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            p.push(DVec3::new(i as f64 + x0, j as f64 + y0, 0.0));
        }
    }
    let t = grid_triangles(nx, ny, diag);
    (
        SurfaceMesh::from_triangles(p.len(), &t).unwrap(),
        Positions::from_vec(p),
    )
}

/// A grid on [0,1]² with interior jitter, shear and lift.
fn grid(nx: u32, ny: u32, jitter: f64, shear: f64, lift: f64, seed: u64) -> Positions {
    let mut rng = Rng(seed);
    let mut p = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (mut x, mut y) = (i as f64 / nx as f64, j as f64 / ny as f64);
            if i > 0 && i < nx && j > 0 && j < ny {
                x += jitter * rng.next() / nx as f64;
                y += jitter * rng.next() / ny as f64;
            }
            let z = lift * (3.0 * x).sin() * (2.0 * y).cos();
            p.push(DVec3::new(x + shear * y, y, z));
        }
    }
    Positions::from_vec(p)
}

fn grid_mesh(
    name: &'static str,
    n: u32,
    jitter: f64,
    shear: f64,
    lift: f64,
    seed: u64,
    diag: Diag,
) -> M {
    let p = grid(n, n, jitter, shear, lift, seed);
    build(name, p.into_vec(), &grid_triangles(n, n, diag), lift == 0.0)
}

fn torus(nx: u32, ny: u32, jitter: f64, seed: u64) -> M {
    let mut rng = Rng(seed);
    let mut p = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (u, v) = (TAU * i as f64 / nx as f64, TAU * j as f64 / ny as f64);
            let c = DVec3::new(
                (2.0 + 0.7 * v.cos()) * u.cos(),
                (2.0 + 0.7 * v.cos()) * u.sin(),
                0.7 * v.sin(),
            );
            p.push(c + jitter * DVec3::new(rng.next(), rng.next(), rng.next()));
        }
    }
    let id = |i: u32, j: u32| (j % ny) * nx + (i % nx);
    let mut t = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    build("jittered torus", p, &t, false)
}

fn icosahedron(jitter: f64, seed: u64) -> M {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut p = vec![
        DVec3::new(-1.0, g, 0.0),
        DVec3::new(1.0, g, 0.0),
        DVec3::new(-1.0, -g, 0.0),
        DVec3::new(1.0, -g, 0.0),
        DVec3::new(0.0, -1.0, g),
        DVec3::new(0.0, 1.0, g),
        DVec3::new(0.0, -1.0, -g),
        DVec3::new(0.0, 1.0, -g),
        DVec3::new(g, 0.0, -1.0),
        DVec3::new(g, 0.0, 1.0),
        DVec3::new(-g, 0.0, -1.0),
        DVec3::new(-g, 0.0, 1.0),
    ];
    let mut rng = Rng(seed);
    for x in &mut p {
        *x += jitter * DVec3::new(rng.next(), rng.next(), rng.next());
    }
    let t = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    build("jittered icosahedron", p, &t, false)
}

/// A fan of `n` triangles around a centre at height `apex` over a regular n-gon of radius 1.
fn fan(n: u32, apex: f64) -> (SurfaceMesh, Positions) {
    let mut p = vec![DVec3::new(0.0, 0.0, apex)];
    for k in 0..n {
        let a = TAU * k as f64 / n as f64;
        p.push(DVec3::new(a.cos(), a.sin(), 0.0));
    }
    let t: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    (
        SurfaceMesh::from_triangles(p.len(), &t).unwrap(),
        Positions::from_vec(p),
    )
}

/// Polthier §3.4: the 7-point configuration with parameter u, centre at height `h`.
fn counterexample(u: f64, h: f64) -> (SurfaceMesh, Positions) {
    let p = vec![
        DVec3::new(-u, 0.0, -u),
        DVec3::new(u, 0.0, -u),
        DVec3::new(-1.0, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(0.0, 0.0, h),
    ];
    let t = [
        [0, 6, 2],
        [6, 3, 2],
        [6, 1, 3],
        [0, 4, 6],
        [4, 5, 6],
        [5, 1, 6],
    ];
    (
        SurfaceMesh::from_triangles(7, &t).unwrap(),
        Positions::from_vec(p),
    )
}

fn family() -> Vec<M> {
    let (h, hp) = fan(6, 0.0);
    vec![
        grid_mesh("planar grid", 5, 0.0, 0.0, 0.0, 1, Diag::Mixed),
        grid_mesh("jittered planar grid", 6, 0.35, 0.0, 0.0, 2, Diag::Main),
        grid_mesh("sheared grid (obtuse)", 5, 0.0, 1.6, 0.0, 3, Diag::Main),
        grid_mesh("lifted jittered grid", 6, 0.3, 0.2, 0.4, 4, Diag::Anti),
        M {
            name: "hexagon fan",
            closed: false,
            planar: true,
            mesh: h,
            pos: hp,
        },
        torus(8, 6, 0.08, 5),
        icosahedron(0.15, 6),
    ]
}

// ---------------------------------------------------------------- helpers

fn dense(a: &Csc) -> Vec<Vec<f64>> {
    let mut d = vec![vec![0.0; a.ncols()]; a.nrows()];
    let (cp, ri, v) = (a.col_ptr(), a.row_idx(), a.val());
    for j in 0..a.ncols() {
        for s in cp[j]..cp[j + 1] {
            d[ri[s]][j] += v[s];
        }
    }
    d
}

fn mul(a: &Csc, x: &[f64]) -> Vec<f64> {
    fem::dirichlet_gradient(a.as_ref(), x)
}

fn norm_inf(a: &Csc) -> f64 {
    a.val().iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Asserts `|expected - got| <= tol` entrywise, reporting the worst entry.
#[track_caller]
fn assert_close(what: &str, expected: &[f64], got: &[f64], tol: f64) {
    assert_eq!(expected.len(), got.len(), "{what}: lengths differ");
    let (mut worst, mut at) = (-1.0, 0);
    for (i, (e, g)) in expected.iter().zip(got).enumerate() {
        let d = (e - g).abs();
        if d > worst || d.is_nan() {
            worst = d;
            at = i;
        }
    }
    if expected.is_empty() {
        return;
    }
    assert!(
        worst <= tol,
        "{what}: worst entry {at}: expected {}, got {} (|diff| {worst:e} > {tol:e})",
        expected[at],
        got[at]
    );
}

/// Asserts symmetry, L·1 = 0 and positive semidefiniteness (dense eigenvalues).
#[track_caller]
fn assert_stiffness(what: &str, L: &Csc) {
    let n = L.ncols();
    assert_eq!(L.nrows(), n, "{what}: not square");
    let d = dense(L);
    let scale = norm_inf(L).max(1e-300);
    let flat: Vec<f64> = d.iter().flatten().copied().collect();
    let flat_t: Vec<f64> = (0..n * n).map(|k| d[k % n][k / n]).collect();
    assert_close(&format!("{what}: L = Lᵀ"), &flat_t, &flat, 1e-14 * scale);
    let ones = vec![1.0; n];
    assert_close(
        &format!("{what}: L·1 = 0"),
        &vec![0.0; n],
        &mul(L, &ones),
        1e-12 * scale,
    );
    let mat = faer::Mat::<f64>::from_fn(n, n, |i, j| d[i][j]);
    let ev = mat.self_adjoint_eigenvalues(Side::Lower).unwrap();
    let min = ev.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        min >= -1e-12 * scale,
        "{what}: smallest eigenvalue {min:e} (‖L‖∞ {scale:e})"
    );
}

fn area(m: &M) -> f64 {
    geometry::total_area(&m.mesh, &m.pos)
}

fn xs(m: &M, a: DVec3) -> Vec<f64> {
    m.pos.as_slice().iter().map(|p| p.dot(a)).collect()
}

// ---------------------------------------------------------------- identities

#[test]
fn every_stiffness_matrix_is_symmetric_psd_with_constants_in_its_kernel() {
    for m in family() {
        let l = geometry::edge_lengths(&m.mesh, &m.pos);
        let ops: Vec<(&str, Csc)> = vec![
            ("P1", fem::p1_stiffness(&m.mesh, &m.pos).unwrap()),
            (
                "P1 intrinsic",
                fem::p1_stiffness_intrinsic(&m.mesh, &l).unwrap(),
            ),
            ("CR", fem::cr_stiffness(&m.mesh, &m.pos).unwrap()),
            (
                "CR intrinsic",
                fem::cr_stiffness_intrinsic(&m.mesh, &l).unwrap(),
            ),
            ("combinatorial", fem::combinatorial_laplacian(&m.mesh)),
            (
                "distance-weighted",
                fem::distance_weighted_laplacian(&m.mesh, &m.pos).unwrap(),
            ),
            (
                "IDT",
                fem::intrinsic_delaunay_laplacian(&m.mesh, &l)
                    .unwrap()
                    .stiffness,
            ),
        ];
        for (op, L) in &ops {
            assert_stiffness(&format!("{} / {op}", m.name), L);
        }
    }
}

#[test]
fn every_mass_matrix_sums_to_the_area() {
    for m in family() {
        let a = area(&m);
        let tol = 1e-13 * a;
        let one_v = vec![1.0; m.mesh.n_vertices()];
        let one_e = vec![1.0; m.mesh.n_edges()];
        let sum = |M: &Csc, one: &[f64]| -> f64 { mul(M, one).iter().sum() };
        let l = geometry::edge_lengths(&m.mesh, &m.pos);
        let sums = [
            (
                "full",
                sum(&fem::p1_mass_full(&m.mesh, &m.pos).unwrap(), &one_v),
            ),
            (
                "lumped",
                sum(
                    &fem::p1_mass_lumped_matrix(&m.mesh, &m.pos).unwrap(),
                    &one_v,
                ),
            ),
            (
                "voronoi",
                sum(
                    &fem::p1_mass_voronoi_matrix(&m.mesh, &m.pos).unwrap(),
                    &one_v,
                ),
            ),
            (
                "CR",
                sum(&fem::cr_mass_matrix(&m.mesh, &m.pos).unwrap(), &one_e),
            ),
            (
                "lumped intrinsic",
                fem::p1_mass_lumped_intrinsic(&m.mesh, &l)
                    .unwrap()
                    .as_slice()
                    .iter()
                    .sum(),
            ),
            (
                "voronoi intrinsic",
                fem::p1_mass_voronoi_intrinsic(&m.mesh, &l)
                    .unwrap()
                    .as_slice()
                    .iter()
                    .sum(),
            ),
            (
                "IDT lumped",
                fem::intrinsic_delaunay_laplacian(&m.mesh, &l)
                    .unwrap()
                    .lumped_mass
                    .as_slice()
                    .iter()
                    .sum(),
            ),
        ];
        for (what, s) in sums {
            assert!(
                (s - a).abs() <= tol,
                "{} / {what}: 1ᵀM1 = {s} vs area {a}",
                m.name
            );
        }
        // Galerkin mass is symmetric and its row sums are the barycentric lumped mass.
        let full = fem::p1_mass_full(&m.mesh, &m.pos).unwrap();
        let lumped = fem::p1_mass_lumped(&m.mesh, &m.pos).unwrap();
        assert_close(
            &format!("{}: row sums of M = lumped M", m.name),
            lumped.as_slice(),
            &mul(&full, &one_v),
            1e-15 * a,
        );
        let v = fem::p1_mass_voronoi(&m.mesh, &m.pos).unwrap();
        assert!(
            v.as_slice().iter().all(|&x| x > 0.0),
            "{}: Voronoi mass > 0",
            m.name
        );
    }
}

#[test]
fn p1_energy_equals_cr_energy_of_the_midpoint_interpolant() {
    for m in family() {
        let L = fem::p1_stiffness(&m.mesh, &m.pos).unwrap();
        let Lcr = fem::cr_stiffness(&m.mesh, &m.pos).unwrap();
        let mut rng = Rng(99);
        let u: VertexData<f64> = m.mesh.vertices().map(|_| rng.next()).collect();
        let w: VertexData<DVec3> = m
            .mesh
            .vertices()
            .map(|_| DVec3::new(rng.next(), rng.next(), rng.next()))
            .collect();
        let (ucr, wcr) = (
            fem::interpolate_p1_to_cr(&m.mesh, &u),
            fem::interpolate_p1_to_cr(&m.mesh, &w),
        );
        let e1 = fem::dirichlet_energy(L.as_ref(), u.as_slice());
        let e2 = fem::dirichlet_energy(Lcr.as_ref(), ucr.as_slice());
        assert!((e1 - e2).abs() <= 1e-12 * e1, "{}: {e1} vs {e2}", m.name);
        let v1 = fem::dirichlet_energy(L.as_ref(), w.as_slice());
        let v2 = fem::dirichlet_energy(Lcr.as_ref(), wcr.as_slice());
        assert!(
            (v1 - v2).abs() <= 1e-12 * v1,
            "{} vector: {v1} vs {v2}",
            m.name
        );
        // Matrix-free paths of Theorems 20 and 32 agree with the matrices.
        let d1 = fem::p1_dirichlet_energy(&m.mesh, &m.pos, &u).unwrap();
        let d2 = fem::cr_dirichlet_energy(&m.mesh, &m.pos, &ucr).unwrap();
        assert!(
            (d1 - e1).abs() <= 1e-12 * e1,
            "{}: eq. (2.7) {d1} vs {e1}",
            m.name
        );
        assert!(
            (d2 - e2).abs() <= 1e-12 * e2,
            "{}: eq. (2.10) {d2} vs {e2}",
            m.name
        );
        let dw = fem::p1_dirichlet_energy(&m.mesh, &m.pos, &w).unwrap();
        assert!((dw - v1).abs() <= 1e-12 * v1);
        let g = fem::p1_dirichlet_gradient(&m.mesh, &m.pos, &u).unwrap();
        assert_close(
            &format!("{}: eq. (2.8) vs L u", m.name),
            &mul(&L, u.as_slice()),
            g.as_slice(),
            1e-12 * norm_inf(&L),
        );
        let gcr = fem::cr_dirichlet_gradient(&m.mesh, &m.pos, &ucr).unwrap();
        assert_close(
            &format!("{}: eq. (2.11) vs L* v", m.name),
            &mul(&Lcr, ucr.as_slice()),
            gcr.as_slice(),
            1e-12 * norm_inf(&Lcr),
        );
        let gw = fem::p1_dirichlet_gradient(&m.mesh, &m.pos, &w).unwrap();
        let lw = fem::dirichlet_gradient(L.as_ref(), w.as_slice());
        for (a, b) in gw.as_slice().iter().zip(&lw) {
            assert!((*a - *b).length() <= 1e-12 * norm_inf(&L));
        }
    }
}

#[test]
fn linear_functions_on_planar_meshes() {
    let a = DVec3::new(0.7, -1.3, 0.0);
    for m in family().into_iter().filter(|m| m.planar) {
        let L = fem::p1_stiffness(&m.mesh, &m.pos).unwrap();
        let Lcr = fem::cr_stiffness(&m.mesh, &m.pos).unwrap();
        let u = xs(&m, a);
        let expected = 0.5 * a.length_squared() * area(&m);
        let e = fem::dirichlet_energy(L.as_ref(), &u);
        assert!(
            (e - expected).abs() <= 1e-13 * expected,
            "{}: E_D(a·x) = {e} vs {expected}",
            m.name
        );
        // Linear precision: interior rows of L x vanish, for P1 and for CR.
        for (what, op, vals, interior) in [
            (
                "P1",
                &L,
                u.clone(),
                m.mesh
                    .vertices()
                    .map(|v| !m.mesh.is_boundary_vertex(v))
                    .collect::<Vec<_>>(),
            ),
            (
                "CR",
                &Lcr,
                fem::interpolate_p1_to_cr(&m.mesh, &VertexData::from_vec(u.clone())).into_vec(),
                m.mesh
                    .edges()
                    .map(|e| !m.mesh.is_boundary_edge(e))
                    .collect(),
            ),
        ] {
            let r = mul(op, &vals);
            let got: Vec<f64> = r
                .iter()
                .zip(&interior)
                .filter(|(_, &i)| i)
                .map(|(x, _)| *x)
                .collect();
            assert_close(
                &format!("{} / {what}: interior rows of L·x", m.name),
                &vec![0.0; got.len()],
                &got,
                1e-12 * norm_inf(op),
            );
        }
    }
}

#[test]
fn stiffness_is_scale_invariant_and_mass_scales_quadratically() {
    for m in family() {
        let s = 3.7;
        let q = m.pos.map(|p| *p * s);
        let (L, Ls) = (
            fem::p1_stiffness(&m.mesh, &m.pos).unwrap(),
            fem::p1_stiffness(&m.mesh, &q).unwrap(),
        );
        assert_close(
            &format!("{}: L(s p)", m.name),
            L.val(),
            Ls.val(),
            1e-12 * norm_inf(&L),
        );
        let (C, Cs) = (
            fem::cr_stiffness(&m.mesh, &m.pos).unwrap(),
            fem::cr_stiffness(&m.mesh, &q).unwrap(),
        );
        assert_close(
            &format!("{}: L*(s p)", m.name),
            C.val(),
            Cs.val(),
            1e-12 * norm_inf(&C),
        );
        for (what, a, b) in [
            (
                "full",
                fem::p1_mass_full(&m.mesh, &m.pos).unwrap().val().to_vec(),
                fem::p1_mass_full(&m.mesh, &q).unwrap().val().to_vec(),
            ),
            (
                "voronoi",
                fem::p1_mass_voronoi(&m.mesh, &m.pos).unwrap().into_vec(),
                fem::p1_mass_voronoi(&m.mesh, &q).unwrap().into_vec(),
            ),
            (
                "CR",
                fem::cr_mass(&m.mesh, &m.pos).unwrap().into_vec(),
                fem::cr_mass(&m.mesh, &q).unwrap().into_vec(),
            ),
        ] {
            let scaled: Vec<f64> = a.iter().map(|x| x * s * s).collect();
            assert_close(
                &format!("{}: M(s p) = s² M, {what}", m.name),
                &scaled,
                &b,
                1e-13 * area(&m) * s * s,
            );
        }
    }
}

#[test]
fn extrinsic_and_intrinsic_paths_agree() {
    for m in family() {
        let l = geometry::edge_lengths(&m.mesh, &m.pos);
        let (a, b) = (
            fem::p1_stiffness(&m.mesh, &m.pos).unwrap(),
            fem::p1_stiffness_intrinsic(&m.mesh, &l).unwrap(),
        );
        assert_close(
            &format!("{}: P1", m.name),
            a.val(),
            b.val(),
            1e-10 * norm_inf(&a),
        );
        let (a, b) = (
            fem::cr_stiffness(&m.mesh, &m.pos).unwrap(),
            fem::cr_stiffness_intrinsic(&m.mesh, &l).unwrap(),
        );
        assert_close(
            &format!("{}: CR", m.name),
            a.val(),
            b.val(),
            1e-10 * norm_inf(&a),
        );
        let (a, b) = (
            fem::p1_mass_voronoi(&m.mesh, &m.pos).unwrap(),
            fem::p1_mass_voronoi_intrinsic(&m.mesh, &l).unwrap(),
        );
        assert_close(
            &format!("{}: Voronoi", m.name),
            a.as_slice(),
            b.as_slice(),
            1e-13 * area(&m),
        );
    }
}

#[test]
fn refilling_a_pattern_matches_assembly_from_scratch() {
    for m in family() {
        let p1 = fem::P1Pattern::new(&m.mesh);
        let cr = fem::CrPattern::new(&m.mesh);
        assert_eq!(p1.nnz(), m.mesh.n_vertices() + 2 * m.mesh.n_edges());
        assert_eq!(cr.nnz(), m.mesh.n_edges() + 6 * m.mesh.n_faces());
        let (mut v1, mut v2) = (vec![f64::NAN; p1.nnz()], vec![f64::NAN; cr.nnz()]);
        let mut rng = Rng(17);
        for _ in 0..3 {
            let q = m
                .pos
                .map(|p| *p + 0.01 * DVec3::new(rng.next(), rng.next(), rng.next()));
            p1.stiffness_values(&m.mesh, &q, &mut v1).unwrap();
            let fresh = fem::p1_stiffness(&m.mesh, &q).unwrap();
            assert_eq!(p1.matrix(&v1).row_idx(), fresh.row_idx());
            assert_close(&format!("{}: P1 refill", m.name), fresh.val(), &v1, 0.0);
            cr.stiffness_values(&m.mesh, &q, &mut v2).unwrap();
            assert_close(
                &format!("{}: CR refill", m.name),
                fem::cr_stiffness(&m.mesh, &q).unwrap().val(),
                &v2,
                0.0,
            );
            p1.mass_values(&m.mesh, &q, &mut v1).unwrap();
            assert_close(
                &format!("{}: mass refill", m.name),
                fem::p1_mass_full(&m.mesh, &q).unwrap().val(),
                &v1,
                0.0,
            );
        }
    }
}

// ---------------------------------------------------------------- exact values

fn entry(a: &Csc, i: usize, j: usize) -> f64 {
    dense(a)[i][j]
}

#[test]
fn equilateral_triangle_weights() {
    let m = SurfaceMesh::from_triangles(3, &[[0, 1, 2]]).unwrap();
    let p = Positions::from_vec(vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(0.5, 3f64.sqrt() / 2.0, 0.0),
    ]);
    let L = fem::p1_stiffness(&m, &p).unwrap();
    let w = 1.0 / (2.0 * 3f64.sqrt());
    for i in 0..3 {
        for j in 0..3 {
            let e = if i == j { 2.0 * w } else { -w };
            assert!((entry(&L, i, j) - e).abs() < 1e-15, "({i},{j})");
        }
    }
    // CR: the three midpoints are pairwise joined by -2 cot(π/3).
    let C = fem::cr_stiffness(&m, &p).unwrap();
    let c = 2.0 / 3f64.sqrt();
    for i in 0..3 {
        for j in 0..3 {
            let e = if i == j { 2.0 * c } else { -c };
            assert!((entry(&C, i, j) - e).abs() < 1e-14, "CR ({i},{j})");
        }
    }
    let a = 3f64.sqrt() / 4.0;
    for x in fem::p1_mass_voronoi(&m, &p).unwrap().as_slice() {
        assert!((x - a / 3.0).abs() < 1e-15);
    }
}

#[test]
fn unit_square_diagonal_has_zero_weight() {
    let m = SurfaceMesh::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).unwrap();
    let p = Positions::from_vec(vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::Y,
    ]);
    let L = fem::p1_stiffness(&m, &p).unwrap();
    assert!(entry(&L, 0, 2).abs() < 1e-16);
    assert!((entry(&L, 0, 1) + 0.5).abs() < 1e-15);
    assert!((entry(&L, 0, 0) - 1.0).abs() < 1e-15);
    // Right triangles: Voronoi gives A/2 to the right-angle corner, A/4 to the others.
    let v = fem::p1_mass_voronoi(&m, &p).unwrap();
    let expected = [0.25, 0.25, 0.25, 0.25]; // corners 1 and 3 get 1/4, corners 0 and 2 get 2·1/8
    assert_close("square Voronoi", &expected, v.as_slice(), 1e-15);
}

#[test]
fn regular_hexagon_fan_centre_row() {
    let (m, p) = fan(6, 0.0);
    let L = fem::p1_stiffness(&m, &p).unwrap();
    let d = dense(&L);
    assert!((d[0][0] - 2.0 * 3f64.sqrt()).abs() < 1e-14, "{}", d[0][0]);
    for j in 1..7 {
        assert!((d[0][j] + 1.0 / 3f64.sqrt()).abs() < 1e-15, "{}", d[0][j]);
    }
}

#[test]
fn cr_stiffness_is_four_times_the_medial_p1_stiffness() {
    // Per triangle, the CR element matrix equals 4× the P1 element matrix of the medial triangle.
    for m in family() {
        let C = fem::cr_stiffness(&m.mesh, &m.pos).unwrap();
        let mut acc = vec![vec![0.0; m.mesh.n_edges()]; m.mesh.n_edges()];
        for f in m.mesh.faces() {
            let es = m.mesh.face_edges(f);
            let mid = es.map(|e| {
                let [a, b] = m.mesh.edge_vertices(e);
                (m.pos[a] + m.pos[b]) * 0.5
            });
            let tri = SurfaceMesh::from_triangles(3, &[[0, 1, 2]]).unwrap();
            let Lm = dense(&fem::p1_stiffness(&tri, &Positions::from_vec(mid.to_vec())).unwrap());
            for i in 0..3 {
                for j in 0..3 {
                    acc[es[i].idx()][es[j].idx()] += 4.0 * Lm[i][j];
                }
            }
        }
        let got: Vec<f64> = dense(&C).into_iter().flatten().collect();
        let exp: Vec<f64> = acc.into_iter().flatten().collect();
        assert_close(
            &format!("{}: CR = 4 × medial P1", m.name),
            &exp,
            &got,
            1e-12 * norm_inf(&C),
        );
    }
}

#[test]
fn midpoint_and_corner_values_correspond() {
    for m in family() {
        let mut rng = Rng(5);
        let u: VertexData<f64> = m.mesh.vertices().map(|_| rng.next()).collect();
        let ucr = fem::interpolate_p1_to_cr(&m.mesh, &u);
        // Eq. (1.6) recovers the vertex values of a P1 function.
        let corners = fem::cr_corner_values(&m.mesh, &ucr);
        for f in m.mesh.faces() {
            let exp = m.mesh.face_vertices(f).map(|v| u[v]);
            assert_close(&format!("{} {f}", m.name), &exp, &corners[f], 1e-15);
        }
        // Eq. (1.5) ∘ (1.6) is the identity on S*_h.
        let v: EdgeData<f64> = m.mesh.edges().map(|_| rng.next()).collect();
        let back = fem::cr_midpoints_from_corners(&m.mesh, &fem::cr_corner_values(&m.mesh, &v));
        assert_close(
            &format!("{}: (1.5)∘(1.6)", m.name),
            v.as_slice(),
            back.as_slice(),
            1e-15,
        );
    }
}

#[test]
fn cr_map_writes_as_a_triangle_soup() {
    let m = torus(6, 5, 0.05, 3);
    let mid = fem::interpolate_p1_to_cr(&m.mesh, &m.pos);
    let soup = fem::cr_triangle_soup(&m.mesh, &mid);
    assert_eq!(soup.positions.len(), 3 * m.mesh.n_faces());
    for f in m.mesh.faces() {
        for (k, v) in m.mesh.face_vertices(f).into_iter().enumerate() {
            assert!((soup.positions[3 * f.idx() + k] - m.pos[v]).length() < 1e-15);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cr.obj");
    plateau::io::write_triangles(
        &path,
        None,
        &soup.positions,
        &soup.triangles,
        Default::default(),
    )
    .unwrap();
    assert!(path.exists());
}

// ---------------------------------------------------------------- Example 23, Lemmas 27–28, §3.4

#[test]
fn example_23_harmonic_polynomials_on_the_integer_grid() {
    type F = fn(f64, f64) -> f64;
    let harmonic: [(&str, F); 4] = [
        ("Re z", |x, _| x),
        ("Re z²", |x, y| x * x - y * y),
        ("Re z³", |x, y| x * x * x - 3.0 * x * y * y),
        ("Im z⁴", |x, y| 4.0 * x * x * x * y - 4.0 * x * y * y * y),
    ];
    for diag in [Diag::Main, Diag::Anti, Diag::Mixed] {
        let (m, p) = z_grid(7, 6, -3.0, -2.0, diag);
        let L = fem::p1_stiffness(&m, &p).unwrap();
        let interior: Vec<usize> = m
            .vertices()
            .filter(|&v| !m.is_boundary_vertex(v))
            .map(|v| v.idx())
            .collect();
        let eval = |f: F| -> Vec<f64> { p.as_slice().iter().map(|q| f(q.x, q.y)).collect() };
        for (name, f) in harmonic {
            let u = eval(f);
            let r = mul(&L, &u);
            let scale = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let got: Vec<f64> = interior.iter().map(|&i| r[i]).collect();
            assert_close(name, &vec![0.0; got.len()], &got, 1e-12 * scale);
        }
        // Re z⁴: the five-point stencil gives Δ₅(x⁴ − 6x²y² + y⁴) = 4, so (L u)_i = −4.
        let u = eval(|x, y| x.powi(4) - 6.0 * x * x * y * y + y.powi(4));
        let r = mul(&L, &u);
        for &i in &interior {
            assert!((r[i] + 4.0).abs() < 1e-9, "Re z⁴ residual at {i}: {}", r[i]);
        }
        // The five-point Laplacian coincides with the cotangent matrix on such grids (Example 24).
        let F5 = fem::five_point_laplacian(&m, &p).unwrap();
        let (a, b): (Vec<f64>, Vec<f64>) = (
            dense(&L).into_iter().flatten().collect(),
            dense(&F5).into_iter().flatten().collect(),
        );
        assert_close("five-point = cotan on Z×Z", &a, &b, 1e-15);
    }
    let scaled = grid_mesh("scaled", 4, 0.0, 0.0, 0.0, 0, Diag::Mixed);
    assert!(fem::five_point_laplacian(&scaled.mesh, &scaled.pos).is_ok());
    let jit = grid_mesh("jittered", 4, 0.3, 0.0, 0.0, 1, Diag::Mixed);
    assert!(matches!(
        fem::five_point_laplacian(&jit.mesh, &jit.pos),
        Err(FemError::NotAGrid { .. })
    ));
}

/// The harmonic extension to vertex `c` of the values on its link, with `L` held fixed:
/// $u_c = -\sum_j L_{cj}u_j / L_{cc}$.
fn harmonic_centre(L: &Csc, c: usize, u: &[DVec3]) -> DVec3 {
    let d = dense(L);
    let mut acc = DVec3::ZERO;
    for (j, &uj) in u.iter().enumerate() {
        if j != c {
            acc -= uj * d[c][j];
        }
    }
    acc / d[c][c]
}

#[test]
fn lemma_27_mean_value_property_on_congruent_isosceles_stars() {
    for (n, apex) in [(5, 0.0), (6, 0.4), (7, -1.2), (9, 2.0)] {
        let (m, p) = fan(n, apex);
        let L = fem::p1_stiffness(&m, &p).unwrap();
        let mut rng = Rng(n as u64);
        let u: Vec<DVec3> = (0..=n)
            .map(|_| DVec3::new(rng.next(), rng.next(), rng.next()))
            .collect();
        let mean = u[1..].iter().fold(DVec3::ZERO, |a, b| a + *b) / n as f64;
        let c = harmonic_centre(&L, 0, &u);
        assert!((c - mean).length() < 1e-14, "n = {n}: {c} vs {mean}");
    }
}

#[test]
fn lemma_28_convex_hull_property_on_acute_stars() {
    // A star of acute (non-isosceles) triangles: an irregular hexagon around an off-centre point.
    let ring = [
        (1.0, 0.1),
        (0.6, 0.9),
        (-0.5, 1.0),
        (-1.1, 0.0),
        (-0.4, -0.9),
        (0.6, -0.8),
    ];
    let mut p = vec![DVec3::new(0.05, 0.02, 0.3)];
    p.extend(ring.iter().map(|&(x, y)| DVec3::new(x, y, 0.0)));
    let t: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
    let m = SurfaceMesh::from_triangles(7, &t).unwrap();
    let p = Positions::from_vec(p);
    let angles = geometry::face_angles(&m, &p);
    assert!(
        angles.as_slice().iter().flatten().all(|&a| a < PI / 2.0),
        "star is acute"
    );
    let L = fem::p1_stiffness(&m, &p).unwrap();
    let d = dense(&L);
    // The harmonic value at the centre is a convex combination of the link values.
    let lambda: Vec<f64> = (1..7).map(|j| -d[0][j] / d[0][0]).collect();
    assert!(lambda.iter().all(|&l| l > 0.0 && l < 1.0), "{lambda:?}");
    assert!((lambda.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    let mut rng = Rng(3);
    for _ in 0..10 {
        let u: Vec<DVec3> = (0..7)
            .map(|_| DVec3::new(rng.next(), rng.next(), 0.0))
            .collect();
        let c = harmonic_centre(&L, 0, &u);
        // Inside every supporting half-plane of the image points: max over the link ≥ c·n.
        for k in 0..32 {
            let nrm = DVec3::new(
                (TAU * k as f64 / 32.0).cos(),
                (TAU * k as f64 / 32.0).sin(),
                0.0,
            );
            let sup = u[1..]
                .iter()
                .map(|q| q.dot(nrm))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(c.dot(nrm) <= sup + 1e-14);
        }
    }
}

/// Fixed point of the one-vertex harmonic problem for the z-coordinate of vertex 6.
fn counterexample_height(u: f64) -> (f64, SurfaceMesh, Positions) {
    let mut h = 0.0;
    for _ in 0..500 {
        let (m, p) = counterexample(u, h);
        let L = fem::p1_stiffness(&m, &p).unwrap();
        let next = harmonic_centre(&L, 6, p.as_slice()).z;
        if (next - h).abs() < 1e-15 {
            h = next;
            break;
        }
        h = next;
    }
    let (m, p) = counterexample(u, h);
    (h, m, p)
}

#[test]
fn section_3_4_counterexample_leaves_the_convex_hull() {
    let (h, m, p) = counterexample_height(5.0);
    let L = fem::p1_stiffness(&m, &p).unwrap();
    // The identity is harmonic at the centre: all three coordinates are fixed points ...
    let c = harmonic_centre(&L, 6, p.as_slice());
    assert!(
        (c - p[VertexId(6)]).length() < 1e-13,
        "{c} vs {}",
        p[VertexId(6)]
    );
    // ... and the configuration is minimal there (vanishing area gradient, Corollary 48).
    assert!(geometry::area_gradient(&m, &p)[VertexId(6)].length() < 1e-13);
    // The two outer link vertices get negative weights (positive entries of our L) ...
    let d = dense(&L);
    assert!(d[6][0] > 0.0 && d[6][1] > 0.0, "{:?}", &d[6]);
    // ... and the centre rises above every link vertex (z ≤ 0): outside the convex hull.
    assert!(h > 0.6, "h(5) = {h}");
    let zmax = p.as_slice()[..6]
        .iter()
        .map(|q| q.z)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(h > zmax + 0.5);
    // For u ≤ 2 the centre stays in the hull; u = 2 touches it (the first right angle).
    let (h1, ..) = counterexample_height(1.0);
    assert!(h1 < 0.0, "h(1) = {h1}");
    let (h2, ..) = counterexample_height(2.0);
    assert!(h2.abs() < 1e-12, "h(2) = {h2}");
}

// ---------------------------------------------------------------- IDT

#[test]
fn intrinsic_delaunay_removes_negative_weights() {
    let sheared = grid_mesh("sheared grid", 6, 0.0, 1.6, 0.0, 0, Diag::Main);
    let tor = torus(9, 7, 0.25, 11);
    for m in [&sheared, &tor] {
        let L = fem::p1_stiffness(&m.mesh, &m.pos).unwrap();
        let positive = dense(&L)
            .iter()
            .enumerate()
            .flat_map(|(i, r)| {
                r.iter()
                    .enumerate()
                    .filter(move |(j, _)| *j != i)
                    .map(|(_, x)| *x)
            })
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            positive > 1e-3,
            "{}: the cotan matrix has a negative weight to remove",
            m.name
        );
        let l = geometry::edge_lengths(&m.mesh, &m.pos);
        let idt = fem::intrinsic_delaunay_laplacian(&m.mesh, &l).unwrap();
        assert!(idt.flips > 0, "{}", m.name);
        let d = dense(&idt.stiffness);
        let n = d.len();
        // Interior edges end up with weight ≥ 0. A boundary edge cannot flip and keeps ½ cot of
        // its one opposite angle, which may be obtuse: only boundary pairs may stay positive.
        let mut worst = (f64::NEG_INFINITY, 0, 0);
        for (i, row) in d.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                let on_boundary = m
                    .mesh
                    .find_edge(VertexId::new(i), VertexId::new(j))
                    .is_some_and(|e| m.mesh.is_boundary_edge(e));
                if i != j && !on_boundary && x > worst.0 {
                    worst = (x, i, j);
                }
            }
        }
        assert!(
            worst.0 <= 1e-12,
            "{}: positive off-diagonal {:e} at ({}, {})",
            m.name,
            worst.0,
            worst.1,
            worst.2
        );
        if m.closed {
            let max_off = d
                .iter()
                .enumerate()
                .flat_map(|(i, r)| {
                    r.iter()
                        .enumerate()
                        .filter(move |(j, _)| *j != i)
                        .map(|(_, x)| *x)
                })
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                max_off <= 1e-12,
                "{}: closed, so every off-diagonal is ≤ 0",
                m.name
            );
        }
        let obtuse = geometry::face_angles(&m.mesh, &m.pos)
            .as_slice()
            .iter()
            .flatten()
            .any(|&a| a > PI / 2.0);
        assert!(obtuse, "{} has obtuse triangles", m.name);
        assert_stiffness(&format!("{} / IDT", m.name), &idt.stiffness);
        // Same metric: the total area and the Dirichlet energy of constants are unchanged.
        let mass: f64 = idt.lumped_mass.as_slice().iter().sum();
        assert!((mass - area(m)).abs() < 1e-12 * area(m));
        assert_eq!(n, m.mesh.n_vertices());
        // The Delaunay Dirichlet energy never exceeds the original one (Rippa's theorem, planar).
        if m.planar {
            let mut rng = Rng(8);
            let u: Vec<f64> = (0..n).map(|_| rng.next()).collect();
            let (e0, e1) = (
                fem::dirichlet_energy(L.as_ref(), &u),
                fem::dirichlet_energy(idt.stiffness.as_ref(), &u),
            );
            assert!(e1 <= e0 + 1e-12, "{e1} > {e0}");
        }
    }
}

#[test]
fn intrinsic_delaunay_is_plain_cotan_on_a_delaunay_mesh() {
    for diag in [Diag::Main, Diag::Mixed] {
        let (m, p) = z_grid(5, 4, 0.0, 0.0, diag);
        let l = geometry::edge_lengths(&m, &p);
        let idt = fem::intrinsic_delaunay_laplacian(&m, &l).unwrap();
        assert_eq!(idt.flips, 0);
        let L = fem::p1_stiffness(&m, &p).unwrap();
        let (a, b): (Vec<f64>, Vec<f64>) = (
            dense(&L).into_iter().flatten().collect(),
            dense(&idt.stiffness).into_iter().flatten().collect(),
        );
        assert_close("IDT = cotan", &a, &b, 1e-14);
    }
    let ico = icosahedron(0.0, 0);
    let l = geometry::edge_lengths(&ico.mesh, &ico.pos);
    let idt = fem::intrinsic_delaunay_laplacian(&ico.mesh, &l).unwrap();
    assert_eq!(idt.flips, 0);
    let L = fem::p1_stiffness(&ico.mesh, &ico.pos).unwrap();
    assert_close(
        "IDT = cotan, icosahedron",
        L.val(),
        idt.stiffness.val(),
        1e-13,
    );
}

// ---------------------------------------------------------------- degenerate input

#[test]
fn degenerate_faces_are_reported_and_mollification_repairs_them() {
    let m = SurfaceMesh::from_triangles(4, &[[0, 1, 2], [0, 2, 3], [0, 3, 1]]).unwrap();
    // Face 1 collapses: vertex 3 on the segment from 0 to 2.
    let p = Positions::from_vec(vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(0.0, 2.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ]);
    for r in [
        fem::p1_stiffness(&m, &p).map(|_| ()),
        fem::cr_stiffness(&m, &p).map(|_| ()),
        fem::p1_stiffness_intrinsic(&m, &geometry::edge_lengths(&m, &p)).map(|_| ()),
        fem::intrinsic_delaunay_laplacian(&m, &geometry::edge_lengths(&m, &p)).map(|_| ()),
        fem::p1_dirichlet_energy(&m, &p, &VertexData::filled(4, 1.0)).map(|_| ()),
    ] {
        match r {
            Err(FemError::DegenerateFace { face, area }) => {
                assert_eq!(face, FaceId(1));
                assert!(area.abs() < 1e-15);
            }
            other => panic!("expected a degenerate face, got {other:?}"),
        }
    }
    let err = plateau::Error::from(fem::p1_stiffness(&m, &p).unwrap_err());
    assert!(err.to_string().contains("face 1"), "{err}");
    // NaN coordinates are an error, never a panic.
    let mut q = p.clone();
    q[VertexId(1)] = DVec3::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        fem::p1_stiffness(&m, &q),
        Err(FemError::DegenerateFace {
            face: FaceId(0),
            ..
        })
    ));
    assert!(fem::p1_mass_lumped(&m, &q).is_err());
    assert!(fem::cr_mass(&m, &q).is_err());
    assert!(fem::distance_weighted_laplacian(&m, &q).is_err());
    // Mollified metric: finite, symmetric PSD operators.
    let l = geometry::edge_lengths(&m, &p);
    let lm: EdgeLengths = fem::mollify_edge_lengths(&m, &l, 1e-4).unwrap();
    for f in m.faces() {
        let e = m.face_edges(f).map(|e| lm[e]);
        for i in 0..3 {
            assert!(e[(i + 1) % 3] + e[(i + 2) % 3] - e[i] >= 1e-4 - 1e-15);
        }
    }
    for (what, L) in [
        (
            "P1 mollified",
            fem::p1_stiffness_intrinsic(&m, &lm).unwrap(),
        ),
        (
            "CR mollified",
            fem::cr_stiffness_intrinsic(&m, &lm).unwrap(),
        ),
        (
            "IDT mollified",
            fem::intrinsic_delaunay_laplacian(&m, &lm)
                .unwrap()
                .stiffness,
        ),
    ] {
        assert!(L.val().iter().all(|x| x.is_finite()), "{what}");
        assert_stiffness(what, &L);
    }
    // Mollifying a good mesh changes nothing when the margin already holds.
    let g = grid_mesh("grid", 3, 0.0, 0.0, 0.0, 0, Diag::Main);
    let lg = geometry::edge_lengths(&g.mesh, &g.pos);
    assert_eq!(fem::mollify_edge_lengths(&g.mesh, &lg, 1e-6).unwrap(), lg);
    assert!(fem::mollify_edge_lengths(&g.mesh, &lg, f64::NAN).is_err());
}

// ---------------------------------------------------------------- §2.6 operators

#[test]
fn section_2_6_laplacians_relate_as_documented() {
    for m in family() {
        let n = m.mesh.n_vertices();
        let comb = dense(&fem::combinatorial_laplacian(&m.mesh));
        let norm = dense(&fem::combinatorial_laplacian_normalized(&m.mesh));
        for i in 0..n {
            let di = m.mesh.valence(VertexId::new(i)) as f64;
            assert_eq!(comb[i][i], di);
            for j in 0..n {
                assert!(
                    (norm[i][j] - comb[i][j] / di).abs() < 1e-15,
                    "Def. 40 at ({i},{j})"
                );
            }
        }
        // Karni–Gotsman: diag(L)⁻¹ L p = p − weighted mean of the neighbours.
        let kg = fem::distance_weighted_laplacian(&m.mesh, &m.pos).unwrap();
        let kd = dense(&kg);
        let gl = fem::dirichlet_gradient(kg.as_ref(), m.pos.as_slice());
        for v in m.mesh.vertices() {
            let nb = m.mesh.vertex_neighbors(v);
            let (mut s, mut w) = (DVec3::ZERO, 0.0);
            for q in nb {
                let wq = 1.0 / (m.pos[q] - m.pos[v]).length();
                s += m.pos[q] * wq;
                w += wq;
            }
            let exp = m.pos[v] - s / w;
            assert!((gl[v.idx()] / kd[v.idx()][v.idx()] - exp).length() < 1e-13);
        }
        // Laplace–Beltrami: M (M⁻¹ L) = L, for both lumped masses and for CR.
        let L = fem::p1_stiffness(&m.mesh, &m.pos).unwrap();
        for (mass, mv) in [
            (
                LumpedMass::Barycentric,
                fem::p1_mass_lumped(&m.mesh, &m.pos).unwrap(),
            ),
            (
                LumpedMass::Voronoi,
                fem::p1_mass_voronoi(&m.mesh, &m.pos).unwrap(),
            ),
        ] {
            let lb = dense(&fem::laplace_beltrami_p1(&m.mesh, &m.pos, mass).unwrap());
            let ld = dense(&L);
            for i in 0..n {
                for j in 0..n {
                    let back = lb[i][j] * mv.as_slice()[i];
                    assert!((back - ld[i][j]).abs() < 1e-12 * norm_inf(&L));
                }
            }
        }
        let C = fem::cr_stiffness(&m.mesh, &m.pos).unwrap();
        let cm = fem::cr_mass(&m.mesh, &m.pos).unwrap();
        let lbc = fem::laplace_beltrami_cr(&m.mesh, &m.pos).unwrap();
        let (cd, lcd) = (dense(&C), dense(&lbc));
        for i in 0..cd.len() {
            for j in 0..cd.len() {
                assert!((lcd[i][j] * cm.as_slice()[i] - cd[i][j]).abs() < 1e-12 * norm_inf(&C));
            }
        }
    }
}

// ---------------------------------------------------------------- property tests

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_jitter_keeps_symmetry_null_space_and_mass(seed in 1u64..u64::MAX, jitter in 0.0f64..0.45, lift in 0.0f64..0.5) {
        let m = grid_mesh("random grid", 5, jitter, 0.0, lift, seed, Diag::Mixed);
        let a = area(&m);
        let L = fem::p1_stiffness(&m.mesh, &m.pos).unwrap();
        let C = fem::cr_stiffness(&m.mesh, &m.pos).unwrap();
        for (what, op) in [("P1", &L), ("CR", &C)] {
            let d = dense(op);
            let n = d.len();
            for i in 0..n {
                for j in 0..n {
                    prop_assert!((d[i][j] - d[j][i]).abs() <= 1e-14 * norm_inf(op), "{} asymmetric at ({},{})", what, i, j);
                }
            }
            let r = mul(op, &vec![1.0; n]);
            prop_assert!(r.iter().all(|x| x.abs() <= 1e-12 * norm_inf(op)), "{} L·1 ≠ 0", what);
        }
        let sums = [
            fem::p1_mass_lumped(&m.mesh, &m.pos).unwrap().as_slice().iter().sum::<f64>(),
            fem::p1_mass_voronoi(&m.mesh, &m.pos).unwrap().as_slice().iter().sum::<f64>(),
            fem::cr_mass(&m.mesh, &m.pos).unwrap().as_slice().iter().sum::<f64>(),
            mul(&fem::p1_mass_full(&m.mesh, &m.pos).unwrap(), &vec![1.0; m.mesh.n_vertices()]).iter().sum::<f64>(),
        ];
        for s in sums {
            prop_assert!((s - a).abs() <= 1e-13 * a, "mass sum {} vs area {}", s, a);
        }
    }
}
