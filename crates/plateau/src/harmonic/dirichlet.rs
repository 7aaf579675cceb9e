//! Discrete harmonic maps (Polthier §2.2–2.3, Definition 21 and Definition 31): maps
//! u: M_h → R^d in S_h (values at vertices) or S*_h (values at edge midpoints) minimising the
//! Dirichlet energy E_D(u) = ½ Σ_c u_cᵀ L u_c (eq. (2.3), (2.7), (2.10)) under per-DOF
//! conditions: fixed values, a boundary DOF sliding on a straight line, a boundary DOF moving in a
//! plane (a free boundary on a mirror plane), or free (the natural, Neumann, condition).
//!
//! Both spaces use the one solve path of [`crate::linalg::dirichlet`]. [`P1HarmonicSolver`]
//! keeps the stiffness pattern and the symbolic factorisation for repeated solves on the same
//! connectivity with a new metric — one Pinkall–Polthier step each.

use faer::Mat;

use crate::fem::{self, CrPattern, P1Pattern};
use crate::geometry::{DVec3, Positions};
use crate::linalg::dirichlet::{Condition, DirichletOptions, DirichletSolver, SolveStats};
use crate::mesh::{EdgeData, SurfaceMesh, VertexData};

use super::HarmonicError;

/// A discrete harmonic map and its Dirichlet energy.
#[derive(Clone, Debug)]
pub struct HarmonicMap<T> {
    /// The values: per vertex for S_h, per edge midpoint for S*_h. Components beyond the
    /// problem's dimension are zero.
    pub values: T,
    /// E_D = ½ Σ_c u_cᵀ L u_c of the solution (Polthier eq. (2.3)).
    pub energy: f64,
}

fn to_rows(m: &Mat<f64>) -> Vec<DVec3> {
    (0..m.nrows())
        .map(|i| {
            let g = |c: usize| if c < m.ncols() { m[(i, c)] } else { 0.0 };
            DVec3::new(g(0), g(1), g(2))
        })
        .collect()
}

/// The discrete harmonic map u ∈ S_h with `dim` components (1..=3) under one [`Condition`] per
/// vertex (Polthier Definition 21), on the metric of `pos`.
///
/// # Errors
/// [`HarmonicError::Fem`] for a degenerate face, [`HarmonicError::Solve`] for bad conditions or
/// a component with nothing fixed (a singular system).
pub fn harmonic_p1(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
    dim: usize,
) -> Result<HarmonicMap<VertexData<DVec3>>, HarmonicError> {
    let options = DirichletOptions {
        split_min: Some(crate::linalg::dirichlet::DISSECTION_SPLIT_MIN_UNKNOWNS),
        split_points: Some(pos.as_slice().to_vec()),
        ..Default::default()
    };
    P1HarmonicSolver::with_options(mesh, conditions, dim, &options)?.solve(mesh, pos)
}

/// The discrete harmonic map v ∈ S*_h (Crouzeix–Raviart, values at edge midpoints, Polthier
/// Definition 31) with one [`Condition`] per edge midpoint, using the stiffness of eq. (2.10)–(2.11).
///
/// # Errors
/// As [`harmonic_p1`].
pub fn harmonic_cr(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
    dim: usize,
) -> Result<HarmonicMap<EdgeData<DVec3>>, HarmonicError> {
    let pattern = CrPattern::new(mesh);
    let mut values = vec![0.0; pattern.nnz()];
    pattern.stiffness_values(mesh, pos, &mut values)?;
    let a = pattern.matrix(&values);
    let mut solver = DirichletSolver::new(
        pattern.symbolic(),
        conditions,
        dim,
        &DirichletOptions::default(),
    )?;
    let x = to_rows(&solver.solve(a, Mat::<f64>::zeros(mesh.n_edges(), dim).as_ref())?);
    let e = fem::dirichlet_energy(a, &x);
    Ok(HarmonicMap {
        values: EdgeData::from_vec(x),
        energy: e,
    })
}

/// Repeated P1 harmonic solves on one connectivity: the stiffness pattern, its value buffer and
/// the symbolic factorisation are computed once; each [`P1HarmonicSolver::solve`] re-fills the
/// cotangent values for new positions and refactors numerically.
#[derive(Debug)]
pub struct P1HarmonicSolver {
    pattern: P1Pattern,
    values: Vec<f64>,
    solver: DirichletSolver,
    dim: usize,
}

impl P1HarmonicSolver {
    /// Analyses the pattern of `mesh` under the given per-vertex conditions.
    ///
    /// # Errors
    /// [`HarmonicError::Solve`] for conditions of the wrong length or with a zero direction.
    pub fn new(
        mesh: &SurfaceMesh,
        conditions: &[Condition],
        dim: usize,
    ) -> Result<Self, HarmonicError> {
        // Refactor numerically on every solve. Preconditioning CG with the previous step's
        // factorisation (`FactorReuse`) needs about 4 iterations per Pinkall–Polthier step to
        // reach 1e-13, and 4 triangular-solve pairs cost more than one numeric factorisation:
        // measured 230 vs 192 ms per step at 100k vertices, 15.5 vs 10.8 ms at 10k.
        Self::with_options(mesh, conditions, dim, &DirichletOptions::default())
    }

    /// [`P1HarmonicSolver::new`] with explicit options of the Dirichlet solve path.
    ///
    /// # Errors
    /// As [`P1HarmonicSolver::new`].
    pub fn with_options(
        mesh: &SurfaceMesh,
        conditions: &[Condition],
        dim: usize,
        options: &DirichletOptions,
    ) -> Result<Self, HarmonicError> {
        let pattern = P1Pattern::new(mesh);
        let solver = DirichletSolver::new(pattern.symbolic(), conditions, dim, options)?;
        Ok(P1HarmonicSolver {
            values: vec![0.0; pattern.nnz()],
            pattern,
            solver,
            dim,
        })
    }

    /// How the last solve went (factored, or CG preconditioned by an earlier factorisation).
    pub fn last_solve(&self) -> SolveStats {
        self.solver.last_solve()
    }

    /// The harmonic map on the metric of `pos` (the domain M_i of a Pinkall–Polthier step).
    ///
    /// # Errors
    /// [`HarmonicError::Fem`] for a degenerate face, [`HarmonicError::Solve`] for a singular
    /// system or non-finite positions.
    pub fn solve(
        &mut self,
        mesh: &SurfaceMesh,
        pos: &Positions,
    ) -> Result<HarmonicMap<VertexData<DVec3>>, HarmonicError> {
        if pos.len() != mesh.n_vertices() {
            return Err(HarmonicError::DimensionMismatch {
                what: "positions",
                expected: mesh.n_vertices(),
                got: pos.len(),
            });
        }
        self.pattern.stiffness_values(mesh, pos, &mut self.values)?;
        let a = self.pattern.matrix(&self.values);
        let rhs = Mat::<f64>::zeros(mesh.n_vertices(), self.dim);
        // `a` is built on the pattern this solver was analysed for.
        let x = to_rows(&self.solver.solve_analysed(a, rhs.as_ref())?);
        let e = fem::dirichlet_energy(a, &x);
        Ok(HarmonicMap {
            values: VertexData::from_vec(x),
            energy: e,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::{cr_stiffness, interpolate_p1_to_cr, p1_stiffness};
    use crate::harmonic::{conjugate_cr, conjugate_p1};
    use crate::mesh::VertexId;
    use crate::test_util;

    fn fixed_boundary(mesh: &SurfaceMesh, f: impl Fn(VertexId) -> DVec3) -> Vec<Condition> {
        mesh.vertices()
            .map(|v| {
                if mesh.is_boundary_vertex(v) {
                    Condition::Fixed(f(v))
                } else {
                    Condition::Free
                }
            })
            .collect()
    }

    #[test]
    fn linear_boundary_data_extends_to_the_linear_function() {
        let (m, p) = test_util::grid(10, 9, 0.35, 0.0, 8);
        let lin = |x: DVec3| DVec3::new(2.0 * x.x - x.y + 0.5, 3.0 * x.y, -x.x);
        let conds = fixed_boundary(&m, |v| lin(p[v]));
        let h = harmonic_p1(&m, &p, &conds, 3).unwrap();
        for v in m.vertices() {
            assert!((h.values[v] - lin(p[v])).length() < 1e-12, "{v}");
        }
        // E_D(a·x) = ½|a|² area per component: |∇| = (2,−1), (0,3), (−1,0) → ½(5 + 9 + 1).
        assert!((h.energy - 7.5).abs() < 1e-11, "{}", h.energy);
    }

    #[test]
    fn harmonic_on_an_obtuse_irregular_mesh_satisfies_theorem_37() {
        // A lifted, jittered grid has obtuse triangles; the boundary data is not linear.
        let (m, p) = test_util::grid(9, 8, 0.4, 0.25, 13);
        let obtuse = crate::geometry::face_angles(&m, &p)
            .as_slice()
            .iter()
            .flatten()
            .any(|&a| a > std::f64::consts::FRAC_PI_2 + 0.1);
        assert!(obtuse, "the test mesh must contain obtuse triangles");
        let conds = fixed_boundary(&m, |v| {
            let q = p[v];
            DVec3::new((3.0 * q.x).sin() + q.y * q.y, 0.0, 0.0)
        });
        let h = harmonic_p1(&m, &p, &conds, 1).unwrap();
        let u = h.values.map(|x| x.x);
        // 37.1: u* is harmonic in S*_h (its conjugate closes up), with the same energy.
        let star = conjugate_p1(&m, &p, &u).unwrap();
        assert!(star.closedness_defect < 1e-12, "{}", star.closedness_defect);
        let l = cr_stiffness(&m, &p).unwrap();
        let s: Vec<f64> = star.edge_values.as_slice().to_vec();
        let grad = crate::fem::dirichlet_gradient(l.as_ref(), &s);
        for e in m.edges().filter(|&e| !m.is_boundary_edge(e)) {
            assert!(
                grad[e.idx()].abs() < 1e-11,
                "S*_h gradient at {e}: {}",
                grad[e.idx()]
            );
        }
        let e_star = crate::fem::dirichlet_energy(l.as_ref(), &s);
        assert!(
            (e_star - h.energy).abs() < 1e-11 * h.energy,
            "{e_star} vs {}",
            h.energy
        );
        // 37.3: u** = −u.
        let back = conjugate_cr(&m, &p, &star.face_midpoint_values).unwrap();
        let c = back.vertex_values[VertexId(0)] + u[VertexId(0)];
        for v in m.vertices() {
            assert!((back.vertex_values[v] + u[v] - c).abs() < 1e-11, "{v}");
        }
    }

    #[test]
    fn cr_harmonic_map_matches_p1_on_linear_data_and_energies_agree() {
        let (m, p) = test_util::grid(7, 7, 0.3, 0.0, 2);
        let lin = |x: DVec3| DVec3::new(x.x + 2.0 * x.y, 0.0, 0.0);
        let conds: Vec<Condition> = m
            .edges()
            .map(|e| {
                if m.is_boundary_edge(e) {
                    let [a, b] = m.edge_vertices(e);
                    Condition::Fixed(lin(0.5 * (p[a] + p[b])))
                } else {
                    Condition::Free
                }
            })
            .collect();
        let v = harmonic_cr(&m, &p, &conds, 1).unwrap();
        let exact = interpolate_p1_to_cr(&m, &p.map(|x| lin(*x)));
        for e in m.edges() {
            assert!((v.values[e] - exact[e]).length() < 1e-12, "{e}");
        }
        assert!((v.energy - 0.5 * 5.0).abs() < 1e-11, "{}", v.energy);
    }

    #[test]
    fn sliding_and_planar_boundary_conditions() {
        // A unit-square map whose left side may slide along the y-axis line and whose right
        // side may move in the plane x = 1: the minimiser is the identity (zero natural
        // gradient), from a distorted start.
        let (m, p) = test_util::grid(6, 6, 0.3, 0.0, 4);
        let conds: Vec<Condition> = m
            .vertices()
            .map(|v| {
                let q = p[v];
                if !m.is_boundary_vertex(v) {
                    Condition::Free
                } else if q.x == 0.0 && q.y > 0.0 && q.y < 1.0 {
                    Condition::OnLine {
                        point: DVec3::ZERO,
                        direction: DVec3::Y,
                    }
                } else if q.x == 1.0 && q.y > 0.0 && q.y < 1.0 {
                    Condition::InPlane {
                        point: DVec3::X,
                        normal: DVec3::X,
                    }
                } else {
                    Condition::Fixed(q)
                }
            })
            .collect();
        let h = harmonic_p1(&m, &p, &conds, 3).unwrap();
        let l = p1_stiffness(&m, &p).unwrap();
        for v in m.vertices() {
            match conds[v.idx()] {
                Condition::OnLine { .. } => assert!(h.values[v].x.abs() < 1e-14),
                Condition::InPlane { .. } => assert!((h.values[v].x - 1.0).abs() < 1e-14),
                _ => {}
            }
        }
        // Natural condition: the energy gradient L·x at a sliding vertex is normal to its line.
        let xs: Vec<f64> = h.values.as_slice().iter().map(|q| q.y).collect();
        let g = crate::fem::dirichlet_gradient(l.as_ref(), &xs);
        for v in m.vertices() {
            if let Condition::OnLine { .. } | Condition::Free = conds[v.idx()] {
                assert!(g[v.idx()].abs() < 1e-11, "{v}: y-gradient {}", g[v.idx()]);
            }
        }
    }

    #[test]
    fn solver_reuses_its_factorisation_for_new_positions() {
        let (m, p) = test_util::grid(8, 8, 0.2, 0.3, 6);
        let conds = fixed_boundary(&m, |v| p[v]);
        let mut s = P1HarmonicSolver::new(&m, &conds, 3).unwrap();
        let first = s.solve(&m, &p).unwrap();
        let again = s.solve(&m, &first.values).unwrap();
        let direct = harmonic_p1(&m, &first.values, &conds, 3).unwrap();
        for v in m.vertices() {
            assert!((again.values[v] - direct.values[v]).length() < 1e-13);
        }
        // Dirichlet energy of F_i on M_i decreases the area: E_D(F_0) ≥ area(M_1) (Cor. 54).
        let area1 = crate::geometry::total_area(&m, &first.values);
        assert!(first.energy >= area1 - 1e-12);
    }
}
