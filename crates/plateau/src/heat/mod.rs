//! Geodesic distance by the heat method (Crane, Weischedel & Wardetzky, *Geodesics in Heat*,
//! 2013), built on the P1 operators of Polthier §2.2 and Wardetzky §2.1: the cotangent stiffness
//! matrix L (eq. (2.7), positive semidefinite) and a P1 mass matrix M.
//!
//! 1. One backward Euler step of the heat flow from the sources: $(M + tL)\,u = \delta$, δ the
//!    indicator vector of the source vertices.
//! 2. The normalised negative gradient $X = -\nabla u/|\nabla u|$ on each face (eq. (1.3)).
//! 3. Its weak divergence $b_i = \int X\cdot\nabla\varphi_i$
//!    ([`p1_weak_divergence`]).
//! 4. The Poisson problem $L\varphi = b$ (the weak form of $\Delta\varphi = \operatorname{div}X$),
//!    solved with $\int\varphi = 0$ on each component, then shifted so that its minimum over the
//!    component is 0.
//!
//! Both solves use natural (Neumann) boundary conditions on surfaces with boundary.
//!
//! Accuracy (measured by the `geodesics` convergence experiment on icospheres of 162 to 40962
//! vertices): with the default $t = h^2$ the error decreases at an observed order of about 0.7 in
//! h, the local order falling from about 1 to about 0.5 at the finest levels, while $t = 4h^2$
//! keeps it close to 1 over the same levels. The largest error sits at the cut locus (the
//! antipode of the source on the sphere).

use faer::Mat;

use crate::fem::{p1_face_gradients, p1_mass_lumped, p1_weak_divergence, FemError, P1Pattern};
use crate::geometry::{mesh_size, Positions};
use crate::linalg::{
    Cholesky, CholeskyOptions, DirichletOptions, NeumannSolver, SolveError, SymbolicCholesky,
};
use crate::mesh::{Id, SurfaceMesh, VertexData, VertexId};

/// The mass matrix of the heat step $(M + tL)u = \delta$.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HeatMass {
    /// The Galerkin P1 mass matrix $M_{ij} = \int\varphi_i\varphi_j$.
    Full,
    /// The barycentric lumped (row-sum) mass, as in Crane et al.
    #[default]
    Lumped,
}

/// Options of [`heat_geodesic_distance`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeatOptions {
    /// The time step t; `None` = $h^2$ with h the mesh size (longest edge).
    pub time: Option<f64>,
    /// Which mass matrix the heat step uses.
    pub mass: HeatMass,
    /// Options of both sparse Cholesky factorisations.
    pub cholesky: CholeskyOptions,
}

/// The result of [`heat_geodesic_distance`].
#[derive(Clone, Debug)]
pub struct HeatDistance {
    /// The approximate geodesic distance to the nearest source at every vertex; `+∞` on
    /// components with no source and on unreferenced vertices.
    pub distance: VertexData<f64>,
    /// The time step t used.
    pub time: f64,
}

/// Why the heat method could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HeatError {
    /// No source vertex was given.
    #[error("the heat method needs at least one source vertex")]
    NoSources,
    /// A source is not a vertex of the mesh, or is not used by any face.
    #[error("source {vertex} is not a referenced vertex of the mesh ({n_vertices} vertices)")]
    InvalidSource {
        /// The offending source.
        vertex: VertexId,
        /// Number of vertices of the mesh.
        n_vertices: usize,
    },
    /// A vertex is not used by any face, so the heat operator is singular there.
    #[error("{vertex} is not used by any face; the heat operator is singular there")]
    UnreferencedVertex {
        /// The first such vertex.
        vertex: VertexId,
    },
    /// The time step is not a positive finite number.
    #[error("time step {time} must be positive and finite")]
    InvalidTime {
        /// The given time step.
        time: f64,
    },
    /// An operator could not be assembled (e.g. a degenerate face).
    #[error(transparent)]
    Fem(#[from] FemError),
    /// A linear solve failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// Approximate geodesic distance from `sources` by the heat method (module docs; Crane et al.
/// 2013, Algorithm 1, with the PSD cotangent matrix of Polthier eq. (2.7) and the weak divergence
/// of eq. (1.3)). Shape |V|.
///
/// # Errors
/// [`HeatError::NoSources`], [`HeatError::InvalidSource`], [`HeatError::UnreferencedVertex`],
/// [`HeatError::InvalidTime`]; [`HeatError::Fem`] for a degenerate face;
/// [`HeatError::Solve`] if a factorisation fails.
///
/// # Panics
/// If `pos.len() != mesh.n_vertices()`.
#[track_caller]
pub fn heat_geodesic_distance(
    mesh: &SurfaceMesh,
    pos: &Positions,
    sources: &[VertexId],
    options: &HeatOptions,
) -> Result<HeatDistance, HeatError> {
    assert_eq!(
        pos.len(),
        mesh.n_vertices(),
        "one position per vertex expected"
    );
    let n = mesh.n_vertices();
    if sources.is_empty() {
        return Err(HeatError::NoSources);
    }
    if let Some(&s) = sources
        .iter()
        .find(|s| s.idx() >= n || mesh.is_unreferenced(**s))
    {
        return Err(HeatError::InvalidSource {
            vertex: s,
            n_vertices: n,
        });
    }
    if let Some(v) = mesh.vertices().find(|&v| mesh.is_unreferenced(v)) {
        return Err(HeatError::UnreferencedVertex { vertex: v });
    }
    let t = options.time.unwrap_or_else(|| mesh_size(mesh, pos).powi(2));
    if !(t.is_finite() && t > 0.0) {
        return Err(HeatError::InvalidTime { time: t });
    }

    let pattern = P1Pattern::new(mesh);
    let mut l = vec![0.0; pattern.nnz()];
    pattern.stiffness_values(mesh, pos, &mut l)?;
    let lumped = p1_mass_lumped(mesh, pos)?;
    let mut a = match options.mass {
        HeatMass::Full => {
            let mut m = vec![0.0; pattern.nnz()];
            pattern.mass_values(mesh, pos, &mut m)?;
            m
        }
        HeatMass::Lumped => {
            let mut m = vec![0.0; pattern.nnz()];
            for (v, &slot) in pattern.diagonal_slots().iter().enumerate() {
                m[slot as usize] = lumped[VertexId::new(v)];
            }
            m
        }
    };
    // Step 1: (M + tL) u = δ.
    for (ai, li) in a.iter_mut().zip(&l) {
        *ai += t * li;
    }
    let symbolic = SymbolicCholesky::new(pattern.symbolic(), &options.cholesky)?;
    let chol = Cholesky::factor(&symbolic, pattern.matrix(&a))?;
    let mut rhs = Mat::<f64>::zeros(n, 1);
    for s in sources {
        rhs[(s.idx(), 0)] = 1.0;
    }
    chol.solve_in_place(rhs.as_mut())?;
    let u = VertexData::from_vec((0..n).map(|i| rhs[(i, 0)]).collect());

    // Step 2: X = −∇u/|∇u| (zero where the heat has not arrived to machine precision).
    let mut x = p1_face_gradients(mesh, pos, &u)?;
    for g in x.as_mut_slice() {
        let len = g.length();
        *g = if len > 0.0 && len.is_finite() {
            -*g / len
        } else {
            crate::geometry::DVec3::ZERO
        };
    }

    // Steps 3–4: L φ = div X, mean zero per component.
    let b = p1_weak_divergence(mesh, pos, &x)?;
    let mut solver = NeumannSolver::new(
        pattern.symbolic(),
        1,
        &DirichletOptions {
            cholesky: options.cholesky.clone(),
            ..Default::default()
        },
    )?;
    let b = Mat::<f64>::from_fn(n, 1, |i, _| b.as_slice()[i]);
    let phi = solver.solve(pattern.matrix(&l), b.as_ref(), lumped.as_slice())?;

    // Shift so that the smallest value on each component with a source is 0.
    let comps = mesh.components();
    let mut has_source = vec![false; comps.count];
    for s in sources {
        if let Some(c) = comps.vertex[s.idx()] {
            has_source[c as usize] = true;
        }
    }
    let mut min = vec![f64::INFINITY; comps.count];
    for (i, c) in comps.vertex.iter().enumerate() {
        if let Some(c) = c {
            min[*c as usize] = min[*c as usize].min(phi[(i, 0)]);
        }
    }
    let distance = (0..n)
        .map(|i| match comps.vertex[i] {
            Some(c) if has_source[c as usize] => phi[(i, 0)] - min[c as usize],
            _ => f64::INFINITY,
        })
        .collect();
    Ok(HeatDistance {
        distance: VertexData::from_vec(distance),
        time: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    fn great_circle(p: crate::geometry::DVec3, s: crate::geometry::DVec3) -> f64 {
        p.normalize().dot(s.normalize()).clamp(-1.0, 1.0).acos()
    }

    #[test]
    fn sphere_distance_is_close_to_the_great_circle_distance() {
        let sphere = shapes::icosphere(&shapes::Icosphere {
            level: 4,
            radius: 1.0,
        })
        .unwrap();
        let (mesh, pos) = (&sphere.mesh, &sphere.positions);
        let src = VertexId::new(0);
        for mass in [HeatMass::Full, HeatMass::Lumped] {
            let opts = HeatOptions {
                mass,
                ..HeatOptions::default()
            };
            let d = heat_geodesic_distance(mesh, pos, &[src], &opts).unwrap();
            let mut worst: f64 = 0.0;
            for v in mesh.vertices() {
                worst = worst.max((d.distance[v] - great_circle(pos[v], pos[src])).abs());
            }
            // h ≈ 0.08 at level 4: the error is a few per cent of the diameter π.
            assert!(worst < 0.1, "{mass:?}: max error {worst}");
            assert!(d.distance[src] < 0.05, "{mass:?}: {}", d.distance[src]);
        }
    }

    #[test]
    fn planar_disk_distance_is_the_radius_and_other_components_are_unreachable() {
        // A disk (boundary: natural conditions) from its centre: d(p) = |p|.
        let disk = shapes::disk(&shapes::Disk {
            rings: 24,
            radius: 1.0,
        })
        .unwrap();
        let (mesh, pos) = (&disk.mesh, &disk.positions);
        let d = heat_geodesic_distance(mesh, pos, &[VertexId::new(0)], &HeatOptions::default())
            .unwrap();
        let worst = mesh
            .vertices()
            .map(|v| (d.distance[v] - pos[v].length()).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 0.05, "max error {worst}");
        // Two disjoint triangles: the one without a source is at distance +∞.
        let mesh = SurfaceMesh::from_triangles(6, &[[0, 1, 2], [3, 4, 5]]).unwrap();
        let p = |x: f64, y: f64| crate::geometry::DVec3::new(x, y, 0.0);
        let pos = Positions::from_vec(vec![
            p(0.0, 0.0),
            p(1.0, 0.0),
            p(0.0, 1.0),
            p(5.0, 0.0),
            p(6.0, 0.0),
            p(5.0, 1.0),
        ]);
        let d = heat_geodesic_distance(&mesh, &pos, &[VertexId::new(0)], &HeatOptions::default())
            .unwrap();
        assert!(d.distance.as_slice()[..3].iter().all(|x| x.is_finite()));
        assert!(d.distance.as_slice()[3..]
            .iter()
            .all(|x| *x == f64::INFINITY));
    }

    #[test]
    fn bad_input_is_an_error() {
        let sphere = shapes::icosphere(&shapes::Icosphere::default()).unwrap();
        let (mesh, pos) = (&sphere.mesh, &sphere.positions);
        let o = HeatOptions::default();
        assert_eq!(
            heat_geodesic_distance(mesh, pos, &[], &o).unwrap_err(),
            HeatError::NoSources
        );
        let far = VertexId::new(mesh.n_vertices());
        assert!(matches!(
            heat_geodesic_distance(mesh, pos, &[far], &o),
            Err(HeatError::InvalidSource { .. })
        ));
        let o = HeatOptions {
            time: Some(-1.0),
            ..HeatOptions::default()
        };
        assert!(matches!(
            heat_geodesic_distance(mesh, pos, &[VertexId::new(0)], &o),
            Err(HeatError::InvalidTime { .. })
        ));
    }
}
