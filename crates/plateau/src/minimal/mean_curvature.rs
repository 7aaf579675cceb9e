//! Discrete mean curvature (Polthier §3.3, Definition 46, eq. (3.8)–(3.10); Wardetzky §3.4,
//! Lemma 3.6, Definition 3.8).
//!
//! **Integrated vs pointwise.** The discrete mean curvature vector of Polthier Definition 46 is
//! the area gradient $\vec H(p) = \nabla_p \operatorname{area}$, an *integrated* quantity: it
//! measures the total mean curvature near p, scales like length under a homothety, and is the
//! mean curvature functional of Wardetzky Lemma 3.6 evaluated on the hat function $\varphi_p$.
//! The *pointwise* mean curvature function of Wardetzky Definition 3.8 is its Riesz
//! representative $\vec H_{dis} \in (S_{h,0})^3$, obtained by solving with the mass matrix; it
//! scales like 1/length.
//!
//! **Two signs.** Polthier: $\vec H(p) = \nabla_p\operatorname{area} =
//! \tfrac12\sum_j(\cot\alpha_j + \cot\beta_j)(p - q_j)$ (eq. (3.8)), pointing to where area grows
//! (outwards on a sphere). Wardetzky: $\langle\vec H_h|\varphi_p\rangle =
//! \tfrac12\sum_q(\cot\alpha_{pq} + \cot\beta_{pq})(q - p) = -\nabla_p\operatorname{area}$
//! (eq. (3.10)), the Laplace–Beltrami operator applied to the embedding, $\Delta\vec I = 2H\vec N$.
//!
//! **H vs 2H.** On a round sphere of radius r with outward normal N the pointwise vector is
//! $\vec H_{dis} \approx \Delta\vec I = -\tfrac2r N$: its length is 2|H| with H the *mean* of the
//! principal curvatures. The signed scalar of [`scalar_mean_curvature`] is
//! $H = \tfrac12\langle\vec H_{dis}, N\rangle$ (so $\Delta\vec I = 2HN$), which is −1/r on the
//! outward-oriented sphere and +1/r on the inward-oriented one.

use faer::Mat;

use super::MinimalError;
use crate::fem::{self, FemError};
use crate::geometry::{self, DVec3, Positions, DEGENERATE_TOLERANCE};
use crate::linalg::{Condition, DirichletOptions, DirichletSolver};
use crate::mesh::{SurfaceMesh, VertexData, VertexId};

/// Which mass matrix turns the mean curvature functional into a function (Wardetzky Def. 3.8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum MeanCurvatureMass {
    /// The Galerkin mass $\mathcal M_{pq} = \int\varphi_p\varphi_q$ restricted to interior
    /// vertices: eq. (3.12)–(3.13) exactly, one sparse SPD solve (not an inverse).
    Full,
    /// The barycentric lumped mass $m_p = \sum_{T\ni p}|T|/3$ (the row sums of the full mass,
    /// Wardetzky's remark after eq. (3.13)).
    #[default]
    Barycentric,
    /// The circumcentric (Voronoi) lumped mass with the obtuse-triangle rule.
    Voronoi,
}

/// Checks lengths, finiteness and degeneracy of an embedding.
pub(crate) fn check_positions(mesh: &SurfaceMesh, pos: &Positions) -> Result<(), MinimalError> {
    if pos.len() != mesh.n_vertices() {
        return Err(MinimalError::DimensionMismatch {
            what: "positions",
            expected: mesh.n_vertices(),
            got: pos.len(),
        });
    }
    if let Some((v, _)) = pos.iter().find(|(_, p)| !p.is_finite()) {
        return Err(MinimalError::NonFinite { vertex: v });
    }
    Ok(())
}

fn check_nondegenerate(mesh: &SurfaceMesh, pos: &Positions) -> Result<(), MinimalError> {
    check_positions(mesh, pos)?;
    if let Some(&f) = geometry::degenerate_faces(mesh, pos, DEGENERATE_TOLERANCE).first() {
        let area = geometry::face_areas(mesh, pos)[f];
        return Err(FemError::DegenerateFace { face: f, area }.into());
    }
    Ok(())
}

/// The discrete mean curvature vector of Polthier Definition 46, the area gradient
/// $\vec H(p) = \nabla_p\operatorname{area} = \tfrac12\sum_j(\cot\alpha_j+\cot\beta_j)(p-q_j)$
/// (eq. (3.8)), at every vertex. Shape |V|; integrated (scales like length).
///
/// At an interior vertex it vanishes exactly when the surface is minimal there (Corollary 48); at
/// a boundary vertex it is the gradient with respect to moving that vertex. Zero at unreferenced
/// vertices.
///
/// # Errors
/// [`MinimalError::DimensionMismatch`] / [`MinimalError::NonFinite`] for bad positions,
/// [`MinimalError::Fem`] for a degenerate face.
pub fn mean_curvature_vector(
    mesh: &SurfaceMesh,
    pos: &Positions,
) -> Result<VertexData<DVec3>, MinimalError> {
    check_nondegenerate(mesh, pos)?;
    Ok(geometry::area_gradient_cotan(mesh, pos)) // eq. (3.8)
}

/// The mean curvature functional of Wardetzky Lemma 3.6 on the hat functions:
/// $\langle\vec H_h|\varphi_p\rangle = \tfrac12\sum_{q}(\cot\alpha_{pq}+\cot\beta_{pq})(q-p)$
/// (Wardetzky eq. (3.10)) $= -\nabla_p\operatorname{area}$. Shape |V|; integrated.
///
/// # Errors
/// As [`mean_curvature_vector`].
pub fn mean_curvature_functional(
    mesh: &SurfaceMesh,
    pos: &Positions,
) -> Result<VertexData<DVec3>, MinimalError> {
    Ok(mean_curvature_vector(mesh, pos)?.map(|g| -*g))
}

/// The discrete mean curvature function $\vec H_{dis} \in (S_{h,0})^3$ of Wardetzky Definition
/// 3.8: $(\vec H_{dis}, u_h)_{L^2} = \langle\vec H_h|u_h\rangle$ for all $u_h \in S_{h,0}$
/// (eq. (3.12)), i.e. $\mathcal M_{II}\vec H_{dis} = \langle\vec H_h|\varphi_I\rangle$ on the
/// interior vertices I (eq. (3.13), solved, not inverted), with the mass chosen by `mass`.
///
/// Wardetzky's sign: $\vec H_{dis} \approx \Delta\vec I = 2H\vec N$, so about $-\tfrac2r N$ on an
/// outward-oriented sphere of radius r. Pointwise (scales like 1/length). Shape |V|; zero at
/// boundary and unreferenced vertices (the function lies in $S_{h,0}$).
///
/// # Errors
/// As [`mean_curvature_vector`]; [`MinimalError::Fem`] with [`FemError::ZeroMass`] for an
/// interior vertex of zero lumped mass; [`MinimalError::Solve`] if the full mass solve fails.
pub fn mean_curvature_function(
    mesh: &SurfaceMesh,
    pos: &Positions,
    mass: MeanCurvatureMass,
) -> Result<VertexData<DVec3>, MinimalError> {
    let functional = mean_curvature_functional(mesh, pos)?;
    let interior = |v: VertexId| !mesh.is_boundary_vertex(v) && !mesh.is_unreferenced(v);
    let lumped = |m: VertexData<f64>| -> Result<VertexData<DVec3>, MinimalError> {
        let mut h = VertexData::filled(mesh.n_vertices(), DVec3::ZERO);
        for v in mesh.vertices().filter(|&v| interior(v)) {
            if !(m[v] > 0.0 && m[v].is_finite()) {
                return Err(FemError::ZeroMass {
                    vertex: v,
                    mass: m[v],
                }
                .into());
            }
            h[v] = functional[v] / m[v];
        }
        Ok(h)
    };
    match mass {
        MeanCurvatureMass::Barycentric => lumped(fem::p1_mass_lumped(mesh, pos)?),
        MeanCurvatureMass::Voronoi => lumped(fem::p1_mass_voronoi(mesh, pos)?),
        MeanCurvatureMass::Full => {
            let n = mesh.n_vertices();
            let conditions: Vec<Condition> = mesh
                .vertices()
                .map(|v| {
                    if interior(v) {
                        Condition::Free
                    } else {
                        Condition::Fixed(DVec3::ZERO)
                    }
                })
                .collect();
            if conditions.iter().all(|c| *c != Condition::Free) {
                return Ok(VertexData::filled(n, DVec3::ZERO));
            }
            let m = fem::p1_mass_full(mesh, pos)?;
            let mut solver =
                DirichletSolver::new(m.symbolic(), &conditions, 3, &DirichletOptions::default())?;
            let b = Mat::<f64>::from_fn(n, 3, |i, c| functional.as_slice()[i][c]);
            let x = solver.solve(m.as_ref(), b.as_ref())?; // eq. (3.13): M_II H = ⟨H_h|φ_I⟩
            Ok((0..n)
                .map(|i| DVec3::new(x[(i, 0)], x[(i, 1)], x[(i, 2)]))
                .collect())
        }
    }
}

/// Unit vertex normals: the area-weighted sum of the incident face normals,
/// $N_p \propto \sum_{T\ni p}|T|N_T = \tfrac12\sum_{T\ni p}(q-p)\times(r-p)$, normalised.
/// Shape |V|; zero where the sum vanishes (unreferenced vertices, cancelling faces).
///
/// # Errors
/// [`MinimalError::DimensionMismatch`] / [`MinimalError::NonFinite`] for bad positions.
pub fn vertex_normals(
    mesh: &SurfaceMesh,
    pos: &Positions,
) -> Result<VertexData<DVec3>, MinimalError> {
    check_positions(mesh, pos)?;
    let mut n = VertexData::filled(mesh.n_vertices(), DVec3::ZERO);
    for f in mesh.faces() {
        let vs = mesh.face_vertices(f);
        let [p, q, r] = vs.map(|v| pos[v]);
        let w = (q - p).cross(r - p); // 2|T| N_T
        for v in vs {
            n[v] += w;
        }
    }
    Ok(n.map(|x| x.normalize_or_zero()))
}

/// The signed scalar mean curvature $H = \tfrac12\langle\vec H_{dis}, N\rangle$ at every interior
/// vertex, with $\vec H_{dis}$ of [`mean_curvature_function`] (Wardetzky Definition 3.8) and N of
/// [`vertex_normals`]; pointwise, the mean of the principal curvatures in the convention
/// $\Delta\vec I = 2HN$ (−1/r on an outward-oriented sphere of radius r).
///
/// `None` at boundary and unreferenced vertices and where the vertex normal is undefined.
///
/// # Errors
/// As [`mean_curvature_function`].
pub fn scalar_mean_curvature(
    mesh: &SurfaceMesh,
    pos: &Positions,
    mass: MeanCurvatureMass,
) -> Result<VertexData<Option<f64>>, MinimalError> {
    let h = mean_curvature_function(mesh, pos, mass)?;
    let normals = vertex_normals(mesh, pos)?;
    Ok(mesh
        .vertices()
        .map(|v| {
            let defined = !mesh.is_boundary_vertex(v)
                && !mesh.is_unreferenced(v)
                && normals[v] != DVec3::ZERO;
            defined.then(|| 0.5 * h[v].dot(normals[v]))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::{self, Icosphere};

    fn sphere(level: usize, radius: f64) -> shapes::Shape {
        shapes::icosphere(&Icosphere { level, radius }).unwrap()
    }

    /// Deviations of |H_dis| from 2/r and of the scalar H from −1/r: the worst vertex, and the
    /// lumped-mass-weighted L² mean (relative).
    fn sphere_errors(level: usize, r: f64, mass: MeanCurvatureMass) -> [f64; 3] {
        let s = sphere(level, r);
        let h = mean_curvature_function(&s.mesh, &s.positions, mass).unwrap();
        let scalar = scalar_mean_curvature(&s.mesh, &s.positions, mass).unwrap();
        let m = fem::p1_mass_lumped(&s.mesh, &s.positions).unwrap();
        let (mut worst, mut worst_scalar, mut l2) = (0.0f64, 0.0f64, 0.0);
        for v in s.mesh.vertices() {
            let e = h[v].length() * r / 2.0 - 1.0;
            worst = worst.max(e.abs());
            worst_scalar = worst_scalar.max((scalar[v].unwrap() * r + 1.0).abs());
            l2 += m[v] * e * e;
        }
        [
            worst,
            worst_scalar,
            (l2 / (4.0 * std::f64::consts::PI * r * r)).sqrt(),
        ]
    }

    #[test]
    fn lumped_mean_curvature_of_icospheres_tends_to_two_over_r() {
        for r in [1.0, 2.0] {
            // Voronoi masses: pointwise convergence, second order (errors fall by ~4 per level).
            let e: Vec<[f64; 3]> = (2..=5)
                .map(|l| sphere_errors(l, r, MeanCurvatureMass::Voronoi))
                .collect();
            for w in e.windows(2) {
                let rate = (w[0][0] / w[1][0]).log2();
                assert!(rate > 1.8, "Voronoi r = {r}: {e:?}");
            }
            assert!(e[3][0] < 1e-5 && e[3][1] < 1e-5, "Voronoi r = {r}: {e:?}");
            // Barycentric and full masses: the L² error falls at first order, while the error
            // at the twelve valence-5 vertices does not vanish (no pointwise convergence,
            // compare Wardetzky §3.4).
            for mass in [MeanCurvatureMass::Barycentric, MeanCurvatureMass::Full] {
                let e: Vec<[f64; 3]> = (2..=5).map(|l| sphere_errors(l, r, mass)).collect();
                for w in e.windows(2) {
                    let rate = (w[0][2] / w[1][2]).log2();
                    assert!(rate > 0.9, "{mass:?} r = {r}: {e:?}");
                }
                assert!(e[3][2] < 0.015, "{mass:?} r = {r}: {e:?}");
                assert!(e[3][0] > 0.1, "{mass:?} r = {r}: pointwise error {e:?}");
            }
        }
    }

    #[test]
    fn mean_curvature_vector_points_outwards_on_a_sphere_and_scales_like_length() {
        let s = sphere(3, 1.0);
        let h = mean_curvature_vector(&s.mesh, &s.positions).unwrap();
        let f = mean_curvature_functional(&s.mesh, &s.positions).unwrap();
        let scaled = s.positions.map(|p| 2.0 * *p);
        let h2 = mean_curvature_vector(&s.mesh, &scaled).unwrap();
        for v in s.mesh.vertices() {
            assert!(
                h[v].dot(s.positions[v]) > 0.0,
                "∇area points outwards at {v}"
            );
            assert!(
                (f[v] + h[v]).length() < 1e-15,
                "Wardetzky's sign is the opposite"
            );
            assert!(
                (h2[v] - 2.0 * h[v]).length() < 1e-13,
                "integrated: scales like length"
            );
        }
        // The pointwise function scales like 1/length.
        let p1 = mean_curvature_function(&s.mesh, &s.positions, MeanCurvatureMass::Voronoi);
        let p2 = mean_curvature_function(&s.mesh, &scaled, MeanCurvatureMass::Voronoi);
        let (p1, p2) = (p1.unwrap(), p2.unwrap());
        for v in s.mesh.vertices() {
            assert!((2.0 * p2[v] - p1[v]).length() < 1e-12);
        }
    }

    #[test]
    fn full_mass_solve_satisfies_the_weak_equation() {
        // (H_dis, φ_p)_{L²} = ⟨H_h|φ_p⟩ at interior vertices (eq. (3.12)); H_dis = 0 on ∂M.
        let c = shapes::catenoid(&shapes::Catenoid::default()).unwrap();
        let (m, p) = (&c.mesh, &c.positions);
        let h = mean_curvature_function(m, p, MeanCurvatureMass::Full).unwrap();
        let functional = mean_curvature_functional(m, p).unwrap();
        let mass = fem::p1_mass_full(m, p).unwrap();
        let mh = fem::dirichlet_gradient(mass.as_ref(), h.as_slice());
        for v in m.vertices() {
            if m.is_boundary_vertex(v) {
                assert_eq!(h[v], DVec3::ZERO);
            } else {
                assert!((mh[v.idx()] - functional[v]).length() < 1e-13, "{v}");
            }
        }
        // The sampled smooth catenoid is nearly minimal: small H compared to 1/a.
        let s = scalar_mean_curvature(m, p, MeanCurvatureMass::Voronoi).unwrap();
        let worst = m
            .vertices()
            .filter_map(|v| s[v])
            .fold(0.0f64, |w, x| w.max(x.abs()));
        assert!(worst < 0.1, "catenoid samples: |H| ≤ {worst}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let s = sphere(1, 1.0);
        let short = Positions::from_vec(s.positions.as_slice()[1..].to_vec());
        assert!(matches!(
            mean_curvature_vector(&s.mesh, &short),
            Err(MinimalError::DimensionMismatch { .. })
        ));
        let mut nan = s.positions.clone();
        nan[VertexId(3)] = DVec3::NAN;
        assert!(matches!(
            vertex_normals(&s.mesh, &nan),
            Err(MinimalError::NonFinite { .. })
        ));
        let mut flat = s.positions.clone();
        let [a, b, _] = s.mesh.face_vertices(crate::mesh::FaceId(0));
        flat[a] = flat[b];
        assert!(matches!(
            mean_curvature_function(&s.mesh, &flat, MeanCurvatureMass::Full),
            Err(MinimalError::Fem(FemError::DegenerateFace { .. }))
        ));
    }
}
