//! Sparse linear algebra against independent references: dense factorisations, linear precision
//! of the cotan Laplacian, the natural boundary conditions of Polthier Definition 21, the
//! mean-zero Neumann problem, iterative vs direct solves, Matrix Market round trips.

mod common;

use common::{cotan_laplacian, grid, interior, lumped_mass, restrict, torus, Rng};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Mat, MatRef, Side};
use plateau::geometry::DVec3;
use plateau::linalg::matrix_market::{
    parse_matrix_market, read_matrix_market, write_matrix_market, MatrixMarketSymmetry,
};
use plateau::linalg::nested_dissection::{dissection, nested_dissection};
use plateau::linalg::*;

/// Worst entry of |a − b| with its index, panicking with the values if above `tol`.
#[track_caller]
fn assert_close(a: MatRef<'_, f64>, b: MatRef<'_, f64>, tol: f64) {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut worst = (0.0, 0, 0);
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let d = (a[(i, j)] - b[(i, j)]).abs();
            // NaN counts as worst.
            if d.is_nan() || d > worst.0 {
                worst = (d, i, j);
            }
        }
    }
    let (d, i, j) = worst;
    assert!(
        d <= tol,
        "entry ({i}, {j}): expected {}, got {} (|diff| = {d:e} > {tol:e})",
        b[(i, j)],
        a[(i, j)]
    );
}

fn random_mat(n: usize, k: usize, seed: u64) -> Mat<f64> {
    let mut rng = Rng(seed);
    Mat::from_fn(n, k, |_, _| rng.next_f64())
}

/// Interior cotan Laplacian of a jittered grid (SPD) and the interior vertices' positions.
fn interior_laplacian(nx: u32, seed: u64) -> (SparseColMat<usize, f64>, Vec<DVec3>) {
    let (mesh, pos) = grid(nx, nx, 0.6, seed);
    let (a, old) = restrict(&cotan_laplacian(&mesh, &pos), &interior(&mesh));
    (a, old.iter().map(|&v| pos.as_slice()[v]).collect())
}

fn dense_solve(a: &SparseColMat<usize, f64>, b: &Mat<f64>) -> Mat<f64> {
    let dense = a.to_dense();
    dense.llt(Side::Lower).expect("SPD").solve(b)
}

fn ordering_variants(a: &SparseColMat<usize, f64>, pts: &[DVec3]) -> Vec<CholeskyOptions> {
    let nd = nested_dissection(a.symbolic(), pts).unwrap();
    let mut v = Vec::new();
    for ordering in [
        SymmetricOrdering::Amd,
        SymmetricOrdering::Identity,
        SymmetricOrdering::Custom(nd),
    ] {
        for supernodal in [
            SupernodalThreshold::FORCE_SUPERNODAL,
            SupernodalThreshold::FORCE_SIMPLICIAL,
        ] {
            v.push(CholeskyOptions {
                ordering: ordering.clone(),
                supernodal,
                par: Par::Seq,
            });
        }
    }
    v
}

mod direct {
    use super::*;

    #[test]
    fn cholesky_matches_dense_llt_with_three_rhs() {
        for (nx, seed) in [(5, 1), (9, 2), (14, 3)] {
            let (a, pts) = interior_laplacian(nx, seed);
            let b = random_mat(a.nrows(), 3, seed);
            let expected = dense_solve(&a, &b);
            for opts in ordering_variants(&a, &pts) {
                let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
                let chol = Cholesky::factor(&sym, a.as_ref()).unwrap();
                let mut x = b.clone();
                chol.solve_in_place(x.as_mut()).unwrap();
                assert_close(x.as_ref(), expected.as_ref(), 1e-10);
            }
        }
    }

    #[test]
    fn single_precision_factor_solves_to_single_precision() {
        // The f32 factor (a preconditioner) solves to ~1e-7 relative, not to ~1e-15: it really
        // is stored in single precision, and still refactors with new values.
        let (a, pts) = interior_laplacian(14, 4);
        let b = random_mat(a.nrows(), 2, 4);
        let expected = dense_solve(&a, &b);
        let scale = (0..expected.nrows())
            .flat_map(|i| (0..2).map(move |j| (i, j)))
            .map(|(i, j)| expected[(i, j)].abs())
            .fold(0.0, f64::max);
        for opts in ordering_variants(&a, &pts) {
            let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
            let mut chol = Cholesky::factor_single(&sym, a.as_ref()).unwrap();
            for round in 0..2 {
                let mut x = b.clone();
                chol.solve_in_place(x.as_mut()).unwrap();
                let err = (0..x.nrows())
                    .flat_map(|i| (0..2).map(move |j| (i, j)))
                    .map(|(i, j)| (x[(i, j)] - expected[(i, j)]).abs())
                    .fold(0.0, f64::max)
                    / scale;
                assert!(err < 1e-5 && err > 1e-12, "round {round}: {err:e}");
                chol.refactor(a.as_ref()).unwrap();
            }
        }
    }

    #[test]
    fn lower_triangle_storage_gives_the_same_solution() {
        let (a, _) = interior_laplacian(8, 4);
        let mut col_ptr = vec![0];
        let (mut row, mut val) = (Vec::new(), Vec::new());
        for j in 0..a.ncols() {
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                if i >= j {
                    row.push(i);
                    val.push(v);
                }
            }
            col_ptr.push(row.len());
        }
        let n = a.nrows();
        let lower = SparseColMat::new(
            SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row),
            val,
        );
        let b = random_mat(n, 2, 5);
        let solve = |m: &SparseColMat<usize, f64>, ordering: SymmetricOrdering| {
            let opts = CholeskyOptions {
                ordering,
                ..Default::default()
            };
            let sym = SymbolicCholesky::new(m.symbolic(), &opts).unwrap();
            let mut x = b.clone();
            Cholesky::factor(&sym, m.as_ref())
                .unwrap()
                .solve_in_place(x.as_mut())
                .unwrap();
            (x, sym.permutation().is_some())
        };
        let (reference, _) = solve(&a, SymmetricOrdering::Amd);
        for ordering in [SymmetricOrdering::Amd, SymmetricOrdering::Identity] {
            let (x, _) = solve(&lower, ordering.clone());
            assert_close(x.as_ref(), reference.as_ref(), 1e-12);
            let (x, _) = solve(&a, ordering);
            assert_close(x.as_ref(), reference.as_ref(), 1e-12);
        }
        // The identity on a lower triangle is factored unpermuted (both triangles need the
        // explicit identity permutation).
        assert!(!solve(&lower, SymmetricOrdering::Identity).1);
        assert!(solve(&a, SymmetricOrdering::Identity).1);
    }

    #[test]
    fn refactor_with_new_values_matches_fresh_factorisation() {
        let (a1, _) = interior_laplacian(12, 10);
        let (a2, _) = interior_laplacian(12, 11); // same connectivity, new jitter
        assert_eq!(a1.symbolic().row_idx(), a2.symbolic().row_idx());
        let b = random_mat(a1.nrows(), 3, 7);
        let opts = CholeskyOptions::default();
        let sym = SymbolicCholesky::new(a1.symbolic(), &opts).unwrap();
        let mut chol = Cholesky::factor(&sym, a1.as_ref()).unwrap();
        chol.refactor(a2.as_ref()).unwrap();
        let mut x = b.clone();
        chol.solve_in_place(x.as_mut()).unwrap();
        let fresh = Cholesky::factor(
            &SymbolicCholesky::new(a2.symbolic(), &opts).unwrap(),
            a2.as_ref(),
        )
        .unwrap();
        let mut y = b.clone();
        fresh.solve_in_place(y.as_mut()).unwrap();
        assert_close(x.as_ref(), y.as_ref(), 1e-13);
        assert_close(x.as_ref(), dense_solve(&a2, &b).as_ref(), 1e-10);
    }

    #[test]
    fn indefinite_matrix_reports_the_original_column() {
        let (mut a, _) = interior_laplacian(7, 3);
        let bad = 11;
        // Make column `bad` strongly negative on the diagonal.
        let range = a.symbolic().col_range(bad);
        let rows = a.symbolic().row_idx()[range.clone()].to_vec();
        for (k, &i) in range.zip(&rows) {
            if i == bad {
                a.val_mut()[k] = -100.0;
            }
        }
        for ordering in [SymmetricOrdering::Amd, SymmetricOrdering::Identity] {
            let opts = CholeskyOptions {
                ordering,
                ..Default::default()
            };
            let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
            match Cholesky::factor(&sym, a.as_ref()) {
                Err(SolveError::NotPositiveDefinite { column }) => {
                    // The first failing pivot in elimination order; with the identity ordering
                    // it is exactly the bad column.
                    if opts.ordering == SymmetricOrdering::Identity {
                        assert_eq!(column, bad);
                    }
                    assert!(column < a.ncols());
                }
                other => panic!("expected NotPositiveDefinite, got {other:?}"),
            }
        }
    }

    #[test]
    fn nan_in_matrix_or_rhs_is_an_error() {
        let (a, _) = interior_laplacian(6, 1);
        let sym = SymbolicCholesky::new(a.symbolic(), &CholeskyOptions::default()).unwrap();
        let mut bad = a.clone();
        let k = bad.symbolic().col_range(3).start;
        let row = bad.symbolic().row_idx()[k];
        bad.val_mut()[k] = f64::NAN;
        assert_eq!(
            Cholesky::factor(&sym, bad.as_ref()).unwrap_err(),
            SolveError::NonFinite {
                what: "matrix",
                row,
                col: 3
            }
        );
        let mut chol = Cholesky::factor(&sym, a.as_ref()).unwrap();
        let mut b = random_mat(a.nrows(), 2, 1);
        b[(4, 1)] = f64::INFINITY;
        assert_eq!(
            chol.solve_in_place(b.as_mut()).unwrap_err(),
            SolveError::NonFinite {
                what: "rhs",
                row: 4,
                col: 1
            }
        );
        // A failed refactor poisons the factor until a good one succeeds.
        assert!(chol.refactor(bad.as_ref()).is_err());
        let mut c = random_mat(a.nrows(), 1, 2);
        assert!(matches!(
            chol.solve_in_place(c.as_mut()),
            Err(SolveError::NonFinite { .. })
        ));
        chol.refactor(a.as_ref()).unwrap();
        chol.solve_in_place(c.as_mut()).unwrap();
    }

    #[test]
    fn mismatched_pattern_dimension_and_ordering_are_rejected() {
        let (a, _) = interior_laplacian(6, 1);
        let (other, _) = interior_laplacian(7, 1);
        let sym = SymbolicCholesky::new(a.symbolic(), &CholeskyOptions::default()).unwrap();
        assert!(matches!(
            Cholesky::factor(&sym, other.as_ref()),
            Err(SolveError::DimensionMismatch { .. })
        ));
        let diag = SparseColMat::<usize, f64>::try_new_from_triplets(
            a.nrows(),
            a.ncols(),
            &(0..a.nrows())
                .map(|i| faer::sparse::Triplet::new(i, i, 1.0))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert_eq!(
            Cholesky::factor(&sym, diag.as_ref()).unwrap_err(),
            SolveError::PatternMismatch
        );
        let chol = Cholesky::factor(&sym, a.as_ref()).unwrap();
        let mut short = Mat::<f64>::zeros(3, 1);
        assert!(matches!(
            chol.solve_in_place(short.as_mut()),
            Err(SolveError::DimensionMismatch { .. })
        ));
        let opts = CholeskyOptions {
            ordering: SymmetricOrdering::Custom(vec![0; a.nrows()]),
            ..Default::default()
        };
        assert_eq!(
            SymbolicCholesky::new(a.symbolic(), &opts).unwrap_err(),
            SolveError::InvalidOrdering { n: a.nrows() }
        );
    }

    #[test]
    fn nested_dissection_is_a_permutation_with_less_fill_than_identity() {
        let (a, pts) = interior_laplacian(40, 9);
        let nd = nested_dissection(a.symbolic(), &pts).unwrap();
        let mut seen = vec![false; a.nrows()];
        for &v in &nd {
            assert!(!seen[v]);
            seen[v] = true;
        }
        let fill = |ordering| {
            SymbolicCholesky::new(
                a.symbolic(),
                &CholeskyOptions {
                    ordering,
                    supernodal: SupernodalThreshold::FORCE_SIMPLICIAL,
                    par: Par::Seq,
                },
            )
            .unwrap()
            .factor_len()
        };
        let (f_nd, f_id) = (
            fill(SymmetricOrdering::Custom(nd)),
            fill(SymmetricOrdering::Identity),
        );
        assert!(
            f_nd < f_id,
            "nested dissection fill {f_nd} vs identity {f_id}"
        );
    }
}

mod dirichlet {
    use super::*;

    /// Boundary vertices fixed to `f`, interior free.
    fn boundary_fixed(
        mesh: &plateau::mesh::SurfaceMesh,
        f: impl Fn(usize) -> DVec3,
    ) -> Vec<Condition> {
        mesh.vertices()
            .map(|v| {
                if mesh.is_boundary_vertex(v) {
                    Condition::Fixed(f(v.idx()))
                } else {
                    Condition::Free
                }
            })
            .collect()
    }

    #[test]
    fn linear_boundary_data_extends_to_the_linear_function() {
        for (nx, seed) in [(6, 1), (13, 2), (20, 3), (24, 4)] {
            let (mesh, pos) = grid(nx, nx + 3, 0.7, seed);
            let l = cotan_laplacian(&mesh, &pos);
            let p = pos.as_slice();
            let lin = |q: DVec3| {
                DVec3::new(
                    0.3 * q.x - 1.7 * q.y + 0.25,
                    2.0 * q.x + 0.5 * q.y - 3.0,
                    -q.x + q.y,
                )
            };
            for dim in 1..=3 {
                for (force_coupled, split_min) in [
                    (false, None),
                    (true, None),
                    (false, Some(0)),
                    (true, Some(0)),
                ] {
                    let cond = boundary_fixed(&mesh, |v| lin(p[v]));
                    let opts = DirichletOptions {
                        force_coupled,
                        split_min,
                        ..Default::default()
                    };
                    let mut s = DirichletSolver::new(l.symbolic(), &cond, dim, &opts).unwrap();
                    assert_eq!(s.is_decoupled(), !force_coupled);
                    if nx == 24 && dim == 1 {
                        assert_eq!(s.separator_len().is_some(), split_min.is_some());
                    }
                    let x = s
                        .solve(l.as_ref(), Mat::zeros(p.len(), dim).as_ref())
                        .unwrap();
                    let expected = Mat::from_fn(p.len(), dim, |i, c| lin(p[i])[c]);
                    assert_close(x.as_ref(), expected.as_ref(), 1e-12);
                }
            }
        }
    }

    #[test]
    fn decoupled_and_coupled_paths_agree_with_loads() {
        let (mesh, pos) = grid(15, 11, 0.8, 5);
        let l = cotan_laplacian(&mesh, &pos);
        let n = l.nrows();
        let cond = boundary_fixed(&mesh, |v| {
            DVec3::new(v as f64 * 0.01, 1.0, -(v as f64).sin())
        });
        let b = random_mat(n, 3, 3);
        let solve = |force_coupled, ordering| {
            let opts = DirichletOptions {
                force_coupled,
                cholesky: CholeskyOptions {
                    ordering,
                    ..Default::default()
                },
                ..Default::default()
            };
            DirichletSolver::new(l.symbolic(), &cond, 3, &opts)
                .unwrap()
                .solve(l.as_ref(), b.as_ref())
                .unwrap()
        };
        let amd = solve(false, SymmetricOrdering::Amd);
        assert_close(
            solve(true, SymmetricOrdering::Amd).as_ref(),
            amd.as_ref(),
            1e-11,
        );
        // The unknowns renumbered by AMD against the vertex order.
        for coupled in [false, true] {
            let natural = solve(coupled, SymmetricOrdering::Identity);
            assert_close(natural.as_ref(), amd.as_ref(), 1e-11);
        }
    }

    #[test]
    fn refactor_across_steps_matches_a_fresh_solver() {
        let (mesh, pos1) = grid(10, 10, 0.5, 1);
        let (_, pos2) = grid(10, 10, 0.5, 2);
        let (l1, l2) = (cotan_laplacian(&mesh, &pos1), cotan_laplacian(&mesh, &pos2));
        let p = pos1.as_slice();
        let cond: Vec<Condition> = mesh
            .vertices()
            .map(|v| match v.idx() {
                i if p[i].y == 0.0 => Condition::InPlane {
                    point: DVec3::ZERO,
                    normal: DVec3::new(0.0, 1.0, 0.3),
                },
                i if mesh.is_boundary_vertex(v) => Condition::Fixed(p[i] + DVec3::Z * p[i].x),
                _ => Condition::Free,
            })
            .collect();
        let b = Mat::zeros(l1.nrows(), 3);
        let opts = DirichletOptions::default();
        let mut s = DirichletSolver::new(l1.symbolic(), &cond, 3, &opts).unwrap();
        s.solve(l1.as_ref(), b.as_ref()).unwrap();
        let again = s.solve(l2.as_ref(), b.as_ref()).unwrap();
        let fresh = DirichletSolver::new(l2.symbolic(), &cond, 3, &opts)
            .unwrap()
            .solve(l2.as_ref(), b.as_ref())
            .unwrap();
        assert_close(again.as_ref(), fresh.as_ref(), 1e-13);
    }

    #[test]
    fn reusing_a_nearby_factorisation_as_preconditioner_gives_the_same_solution() {
        let (mesh, pos) = grid(14, 12, 0.5, 1);
        let (_, near) = grid(14, 12, 0.505, 1);
        let (_, far) = grid(14, 12, 0.5, 9);
        let [l, l_near, l_far] = [&pos, &near, &far].map(|p| cotan_laplacian(&mesh, p));
        let n = l.nrows();
        let p = pos.as_slice();
        let b = random_mat(n, 3, 4);
        for force_coupled in [false, true] {
            let cond: Vec<Condition> = mesh
                .vertices()
                .map(|v| match v.idx() {
                    i if p[i].y == 0.0 && force_coupled => Condition::OnLine {
                        point: DVec3::ZERO,
                        direction: DVec3::new(1.0, 0.0, 0.2),
                    },
                    i if mesh.is_boundary_vertex(v) => {
                        Condition::Fixed(DVec3::new(p[i].x.sin(), p[i].y * p[i].x, 1.0))
                    }
                    _ => Condition::Free,
                })
                .collect();
            let fresh = |a: &SparseColMat<usize, f64>| {
                DirichletSolver::new(a.symbolic(), &cond, 3, &DirichletOptions::default())
                    .unwrap()
                    .solve(a.as_ref(), b.as_ref())
                    .unwrap()
            };
            let opts = DirichletOptions {
                force_coupled,
                reuse: Some(FactorReuse::default()),
                ..Default::default()
            };
            let mut s = DirichletSolver::new(l.symbolic(), &cond, 3, &opts).unwrap();
            let x = s.solve(l.as_ref(), b.as_ref()).unwrap();
            assert!(s.last_solve().factored, "the first solve must factor");
            assert_close(x.as_ref(), fresh(&l).as_ref(), 1e-12);
            // A 1% change of the jitter: CG on the old factorisation converges in a few steps
            // (about a factor 0.01 per iteration, from 1 to 1e-13).
            let x = s.solve(l_near.as_ref(), b.as_ref()).unwrap();
            let stats = s.last_solve();
            assert!(!stats.factored, "{stats:?}");
            assert!((1..=6).contains(&stats.cg_iterations), "{stats:?}");
            assert_close(x.as_ref(), fresh(&l_near).as_ref(), 1e-11);
            // An unrelated matrix on the same pattern: whichever path is taken, the answer is exact.
            let x = s.solve(l_far.as_ref(), b.as_ref()).unwrap();
            assert_close(x.as_ref(), fresh(&l_far).as_ref(), 1e-11);
        }
    }

    #[test]
    fn sliding_vertices_stay_on_their_line_or_plane_with_natural_conditions() {
        let (mesh, pos) = grid(14, 12, 0.6, 8);
        let l = cotan_laplacian(&mesh, &pos);
        let n = l.nrows();
        let p = pos.as_slice();
        let line_point = DVec3::new(0.0, 0.2, 0.1);
        let line_dir = DVec3::new(0.2, 1.0, 0.5);
        let plane_point = DVec3::new(0.0, 0.0, -0.2);
        let plane_normal = DVec3::new(0.1, 1.0, 0.4);
        let cond: Vec<Condition> = (0..n)
            .map(|i| {
                let q = p[i];
                if q.x == 0.0 && q.y > 0.0 {
                    Condition::OnLine {
                        point: line_point,
                        direction: line_dir,
                    }
                } else if q.y == 0.0 {
                    Condition::InPlane {
                        point: plane_point,
                        normal: plane_normal,
                    }
                } else if q.y == 1.0 {
                    Condition::Fixed(q + DVec3::new(0.0, 0.0, (3.0 * q.x).sin()))
                } else {
                    Condition::Free // includes the right edge x = 1: natural boundary
                }
            })
            .collect();
        let b = random_mat(n, 3, 4);
        let mut s =
            DirichletSolver::new(l.symbolic(), &cond, 3, &DirichletOptions::default()).unwrap();
        assert!(!s.is_decoupled());
        let x = s.solve(l.as_ref(), b.as_ref()).unwrap();
        // g = A x − b, the energy gradient.
        let mut g = -&b;
        g += l.as_ref() * x.as_ref();
        let row = |m: &Mat<f64>, i: usize| DVec3::new(m[(i, 0)], m[(i, 1)], m[(i, 2)]);
        let (mut n_line, mut n_plane) = (0, 0);
        for (i, c) in cond.iter().enumerate() {
            let (xi, gi) = (row(&x, i), row(&g, i));
            match *c {
                Condition::OnLine { point, direction } => {
                    n_line += 1;
                    let u = direction.normalize();
                    let off = xi - point;
                    assert!(
                        (off - u * off.dot(u)).length() < 1e-14,
                        "vertex {i} left its line"
                    );
                    assert!(
                        gi.dot(u).abs() < 1e-12,
                        "vertex {i}: gradient along line {}",
                        gi.dot(u)
                    );
                }
                Condition::InPlane { point, normal } => {
                    n_plane += 1;
                    let nn = normal.normalize();
                    assert!(
                        (xi - point).dot(nn).abs() < 1e-14,
                        "vertex {i} left its plane"
                    );
                    let tangential = gi - nn * gi.dot(nn);
                    assert!(
                        tangential.length() < 1e-12,
                        "vertex {i}: tangential gradient {tangential}"
                    );
                }
                Condition::Free => assert!(gi.length() < 1e-12, "vertex {i}: gradient {gi}"),
                Condition::Fixed(v) => assert_eq!(xi, v),
            }
        }
        assert!(n_line > 5 && n_plane > 5);
    }

    #[test]
    fn indefinite_reduced_system_names_the_vertex() {
        let (mesh, pos) = grid(6, 6, 0.3, 1);
        let mut l = cotan_laplacian(&mesh, &pos);
        let bad = 3 * 7 + 3; // an interior vertex
        assert!(!mesh.is_boundary_vertex(plateau::mesh::VertexId(bad as u32)));
        let range = l.symbolic().col_range(bad);
        let k = range.start
            + l.symbolic().row_idx()[range]
                .iter()
                .position(|&i| i == bad)
                .unwrap();
        l.val_mut()[k] = -50.0;
        let cond = boundary_fixed(&mesh, |_| DVec3::ZERO);
        // Every pivot eliminated before the bad one is positive and the bad one is not, so in
        // any order the failure is at the bad vertex: with AMD this checks the DOFs' renumbering.
        for ordering in [SymmetricOrdering::Identity, SymmetricOrdering::Amd] {
            for force_coupled in [false, true] {
                let opts = DirichletOptions {
                    force_coupled,
                    cholesky: CholeskyOptions {
                        ordering: ordering.clone(),
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let mut s = DirichletSolver::new(l.symbolic(), &cond, 2, &opts).unwrap();
                let err = s
                    .solve(l.as_ref(), Mat::zeros(l.nrows(), 2).as_ref())
                    .unwrap_err();
                assert_eq!(
                    err,
                    SolveError::NotPositiveDefinite { column: bad },
                    "{ordering:?}, coupled {force_coupled}"
                );
            }
        }
    }

    /// Options that split every reduced system with a usable separator: a breadth-first level,
    /// or with `points` the first cut of their nested dissection.
    fn split_always(
        force_coupled: bool,
        points: Option<&plateau::geometry::Positions>,
    ) -> DirichletOptions {
        DirichletOptions {
            force_coupled,
            split_min: Some(0),
            split_points: points.map(|p| p.as_slice().to_vec()),
            ..Default::default()
        }
    }

    #[test]
    fn a_system_split_across_a_separator_solves_as_the_whole_one() {
        let (mesh, pos) = grid(60, 20, 0.6, 4);
        let l = cotan_laplacian(&mesh, &pos);
        let n = l.nrows();
        let cond = boundary_fixed(&mesh, |v| {
            DVec3::new((v as f64).cos(), 0.5, v as f64 * 1e-2)
        });
        let b = random_mat(n, 3, 11);
        for (force_coupled, points) in [
            (false, None),
            (true, None),
            (false, Some(&pos)),
            (true, Some(&pos)),
        ] {
            let whole_opts = DirichletOptions {
                force_coupled,
                split_min: None,
                ..Default::default()
            };
            let mut whole = DirichletSolver::new(l.symbolic(), &cond, 3, &whole_opts).unwrap();
            let mut split =
                DirichletSolver::new(l.symbolic(), &cond, 3, &split_always(force_coupled, points))
                    .unwrap();
            assert_eq!(whole.separator_len(), None);
            // One breadth-first level across the 59 × 19 interior grid, or the dissection's cut
            // across its longer side: a curve of 19 to 38 vertices (three unknowns each in the
            // coupled system).
            let sep = split.separator_len().expect("split");
            let per_vertex = if force_coupled { 3 } else { 1 };
            assert!(
                (19 * per_vertex..=38 * per_vertex).contains(&sep),
                "separator of {sep} unknowns"
            );
            if let Some(points) = points {
                // The dissection's cut, its free vertices.
                let cut = dissection(l.symbolic(), points.as_slice()).unwrap();
                let [a, b, _] = cut.top;
                let free = cut.order[a + b..]
                    .iter()
                    .filter(|&&v| !mesh.is_boundary_vertex(plateau::mesh::VertexId(v as u32)))
                    .count();
                assert_eq!(sep, free * per_vertex);
            }
            let xw = whole.solve(l.as_ref(), b.as_ref()).unwrap();
            let xs = split.solve(l.as_ref(), b.as_ref()).unwrap();
            // The halves run one after the other on one thread, with the same bits.
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let x1 = one.install(|| {
                DirichletSolver::new(l.symbolic(), &cond, 3, &split_always(force_coupled, points))
                    .unwrap()
                    .solve(l.as_ref(), b.as_ref())
                    .unwrap()
            });
            assert!((0..n).all(|i| (0..3).all(|c| x1[(i, c)].to_bits() == xs[(i, c)].to_bits())));
            let scale = (0..n)
                .flat_map(|i| (0..3).map(move |c| (i, c)))
                .fold(0.0f64, |m, (i, c)| m.max(xw[(i, c)].abs()));
            assert!(scale > 1.0);
            assert_close(xs.as_ref(), xw.as_ref(), 1e-13 * scale);
            // The split solution satisfies the equations at the free vertices: (L x − b)_v = 0.
            let mut r = b.clone();
            r *= -1.0;
            let mut lx = Mat::<f64>::zeros(n, 3);
            for j in 0..n {
                for (&i, &v) in l
                    .symbolic()
                    .row_idx_of_col_raw(j)
                    .iter()
                    .zip(l.val_of_col(j))
                {
                    for c in 0..3 {
                        lx[(i, c)] += v * xs[(j, c)];
                    }
                }
            }
            r += &lx;
            for v in mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v)) {
                for c in 0..3 {
                    assert!(r[(v.idx(), c)].abs() < 1e-11 * scale, "residual at {v:?}");
                }
            }
        }
    }

    #[test]
    fn two_components_are_split_between_them_and_solve_as_each_alone() {
        let (mesh, pos) = grid(30, 20, 0.5, 7);
        let l = cotan_laplacian(&mesh, &pos);
        let n = l.nrows();
        // Two copies of the mesh's matrix side by side, with different boundary data.
        let mut triplets = Vec::new();
        for j in 0..n {
            for (&i, &v) in l
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(l.val_of_col(j))
            {
                triplets.push(faer::sparse::Triplet::new(i, j, v));
                triplets.push(faer::sparse::Triplet::new(i + n, j + n, v));
            }
        }
        let both =
            SparseColMat::<usize, f64>::try_new_from_triplets(2 * n, 2 * n, &triplets).unwrap();
        let first = boundary_fixed(&mesh, |v| DVec3::new(v as f64 * 1e-3, 1.0, 0.0));
        let second = boundary_fixed(&mesh, |v| DVec3::new(0.0, (v as f64).sin(), -2.0));
        let cond: Vec<Condition> = first.iter().chain(&second).cloned().collect();
        let mut s =
            DirichletSolver::new(both.symbolic(), &cond, 3, &split_always(false, None)).unwrap();
        assert_eq!(s.separator_len(), Some(0));
        let x = s
            .solve(both.as_ref(), Mat::zeros(2 * n, 3).as_ref())
            .unwrap();
        let whole = DirichletOptions {
            split_min: None,
            ..Default::default()
        };
        for (k, c) in [first, second].iter().enumerate() {
            let alone = DirichletSolver::new(l.symbolic(), c, 3, &whole)
                .unwrap()
                .solve(l.as_ref(), Mat::zeros(n, 3).as_ref())
                .unwrap();
            assert_close(x.as_ref().subrows(k * n, n), alone.as_ref(), 1e-13);
        }
    }

    #[test]
    fn a_split_system_refactors_across_steps_as_a_fresh_one() {
        let (mesh, pos1) = grid(30, 24, 0.5, 1);
        let (_, pos2) = grid(30, 24, 0.5, 2);
        let (l1, l2) = (cotan_laplacian(&mesh, &pos1), cotan_laplacian(&mesh, &pos2));
        let p = pos1.as_slice();
        let cond = boundary_fixed(&mesh, |v| p[v] + DVec3::Z * p[v].x * p[v].y);
        let b = Mat::zeros(l1.nrows(), 3);
        let mut s =
            DirichletSolver::new(l1.symbolic(), &cond, 3, &split_always(false, None)).unwrap();
        assert!(s.separator_len().is_some());
        s.solve(l1.as_ref(), b.as_ref()).unwrap();
        let again = s.solve(l2.as_ref(), b.as_ref()).unwrap();
        let whole = DirichletOptions {
            split_min: None,
            ..Default::default()
        };
        let fresh = DirichletSolver::new(l2.symbolic(), &cond, 3, &whole)
            .unwrap()
            .solve(l2.as_ref(), b.as_ref())
            .unwrap();
        assert_close(again.as_ref(), fresh.as_ref(), 1e-13);
    }

    #[test]
    fn an_indefinite_split_system_names_the_vertex_in_either_half_or_the_separator() {
        let (mesh, pos) = grid(24, 24, 0.3, 1);
        let l0 = cotan_laplacian(&mesh, &pos);
        let cond = boundary_fixed(&mesh, |_| DVec3::ZERO);
        let interior: Vec<usize> = mesh
            .vertices()
            .filter(|&v| !mesh.is_boundary_vertex(v))
            .map(|v| v.idx())
            .collect();
        // Every interior vertex in turn, so that the bad one lies in each half and in the
        // separator: as in the unsplit case, every pivot before the bad one is positive.
        for &bad in &interior {
            let mut l = l0.clone();
            let range = l.symbolic().col_range(bad);
            let k = range.start
                + l.symbolic().row_idx()[range]
                    .iter()
                    .position(|&i| i == bad)
                    .unwrap();
            l.val_mut()[k] = -50.0;
            let mut s =
                DirichletSolver::new(l.symbolic(), &cond, 1, &split_always(false, None)).unwrap();
            assert!(s.separator_len().is_some());
            let err = s
                .solve(l.as_ref(), Mat::zeros(l.nrows(), 1).as_ref())
                .unwrap_err();
            assert_eq!(err, SolveError::NotPositiveDefinite { column: bad });
        }
    }

    #[test]
    fn bad_conditions_and_inputs_are_errors() {
        let (mesh, pos) = grid(4, 4, 0.0, 1);
        let l = cotan_laplacian(&mesh, &pos);
        let n = l.nrows();
        let mut cond = vec![Condition::Free; n];
        cond[0] = Condition::OnLine {
            point: DVec3::ZERO,
            direction: DVec3::ZERO,
        };
        let o = DirichletOptions::default();
        assert_eq!(
            DirichletSolver::new(l.symbolic(), &cond, 3, &o).unwrap_err(),
            SolveError::InvalidCondition {
                vertex: 0,
                reason: "zero line direction"
            }
        );
        cond[0] = Condition::Fixed(DVec3::new(f64::NAN, 0.0, 0.0));
        assert!(matches!(
            DirichletSolver::new(l.symbolic(), &cond, 3, &o),
            Err(SolveError::NonFinite { row: 0, .. })
        ));
        assert!(matches!(
            DirichletSolver::new(l.symbolic(), &cond[1..], 3, &o),
            Err(SolveError::DimensionMismatch { .. })
        ));
        cond[0] = Condition::Fixed(DVec3::ZERO);
        let mut s = DirichletSolver::new(l.symbolic(), &cond, 2, &o).unwrap();
        let mut b = Mat::zeros(n, 2);
        b[(3, 1)] = f64::NAN;
        assert_eq!(
            s.solve(l.as_ref(), b.as_ref()).unwrap_err(),
            SolveError::NonFinite {
                what: "rhs",
                row: 3,
                col: 1
            }
        );
        assert!(matches!(
            s.solve(l.as_ref(), Mat::zeros(n, 3).as_ref()),
            Err(SolveError::DimensionMismatch { .. })
        ));
    }
}

mod neumann {
    use super::*;

    #[test]
    fn closed_surface_solution_has_mean_zero_and_solves_the_system() {
        for (nx, ny, seed) in [(12, 7, 1), (20, 9, 2)] {
            let (mesh, pos) = torus(nx, ny, 1.0, seed);
            assert!(mesh.is_closed());
            let l = cotan_laplacian(&mesh, &pos);
            let mass = lumped_mass(&mesh, &pos);
            let n = l.nrows();
            let f = random_mat(n, 2, seed);
            // b = M (f − mean_M f): compatible loads.
            let mut b = Mat::zeros(n, 2);
            for c in 0..2 {
                let mean =
                    (0..n).map(|i| mass[i] * f[(i, c)]).sum::<f64>() / mass.iter().sum::<f64>();
                for i in 0..n {
                    b[(i, c)] = mass[i] * (f[(i, c)] - mean);
                }
            }
            let mut s = NeumannSolver::new(l.symbolic(), 2, &DirichletOptions::default()).unwrap();
            assert_eq!(s.n_components(), 1);
            let x = s.solve(l.as_ref(), b.as_ref(), &mass).unwrap();
            let ax = l.as_ref() * x.as_ref();
            assert_close(ax.as_ref(), b.as_ref(), 1e-11);
            for c in 0..2 {
                let mean: f64 = (0..n).map(|i| mass[i] * x[(i, c)]).sum();
                assert!(mean.abs() < 1e-12, "mass-weighted mean {mean}");
            }
        }
    }

    #[test]
    fn incompatible_loads_are_reported() {
        let (mesh, pos) = torus(10, 6, 0.5, 3);
        let l = cotan_laplacian(&mesh, &pos);
        let mass = lumped_mass(&mesh, &pos);
        let n = l.nrows();
        let b = Mat::from_fn(n, 1, |i, _| mass[i]); // Σ b = area ≠ 0
        let mut s = NeumannSolver::new(l.symbolic(), 1, &DirichletOptions::default()).unwrap();
        match s.solve(l.as_ref(), b.as_ref(), &mass) {
            Err(SolveError::Incompatible { residual }) => assert!((residual - 1.0).abs() < 1e-12),
            other => panic!("expected Incompatible, got {other:?}"),
        }
    }
}

mod iterative {
    use super::*;

    #[test]
    fn pcg_agrees_with_the_direct_solve() {
        let (a, _) = interior_laplacian(25, 6);
        let b = random_mat(a.nrows(), 3, 2);
        let direct = dense_solve(&a, &b);
        for preconditioner in [
            Preconditioner::Identity,
            Preconditioner::Jacobi,
            Preconditioner::IncompleteCholesky,
        ] {
            let mut x = Mat::zeros(a.nrows(), 3);
            let opts = CgOptions {
                tolerance: 1e-12,
                max_iterations: 2000,
                preconditioner,
            };
            let report = conjugate_gradient(a.as_ref(), b.as_ref(), x.as_mut(), &opts).unwrap();
            assert!(report.residuals.iter().all(|&r| r <= 1e-12));
            assert_close(x.as_ref(), direct.as_ref(), 1e-9);
        }
    }

    #[test]
    fn incomplete_cholesky_needs_fewer_iterations_than_jacobi() {
        let (a, _) = interior_laplacian(30, 7);
        let b = random_mat(a.nrows(), 1, 3);
        let its = |preconditioner| {
            let mut x = Mat::zeros(a.nrows(), 1);
            let opts = CgOptions {
                tolerance: 1e-10,
                max_iterations: 5000,
                preconditioner,
            };
            conjugate_gradient(a.as_ref(), b.as_ref(), x.as_mut(), &opts)
                .unwrap()
                .iterations[0]
        };
        let (jac, ic) = (
            its(Preconditioner::Jacobi),
            its(Preconditioner::IncompleteCholesky),
        );
        assert!(ic < jac, "IC(0) {ic} vs Jacobi {jac} iterations");
    }

    #[test]
    fn iteration_cap_returns_not_converged_with_the_residual() {
        let (a, _) = interior_laplacian(20, 6);
        let b = random_mat(a.nrows(), 2, 9);
        let mut x = Mat::zeros(a.nrows(), 2);
        let opts = CgOptions {
            tolerance: 1e-12,
            max_iterations: 3,
            preconditioner: Preconditioner::Jacobi,
        };
        match conjugate_gradient(a.as_ref(), b.as_ref(), x.as_mut(), &opts) {
            Err(SolveError::NotConverged {
                iterations,
                residual,
                tolerance,
            }) => {
                assert_eq!(iterations, 3);
                assert_eq!(tolerance, 1e-12);
                // The reported residual is that of the last iterate left in x (worst column).
                let r = &b - a.as_ref() * x.as_ref();
                let rel = (0..2)
                    .map(|c| r.col(c).norm_l2() / b.col(c).norm_l2())
                    .fold(0.0, f64::max);
                assert!(
                    (rel - residual).abs() <= 1e-12 * rel.max(1.0),
                    "{rel} vs {residual}"
                );
                assert!(residual > 1e-6);
            }
            other => panic!("expected NotConverged, got {other:?}"),
        }
    }

    #[test]
    fn nonlinear_cg_on_a_quadratic_matches_the_direct_solve() {
        let (a, _) = interior_laplacian(12, 2);
        let n = a.nrows();
        let b = random_mat(n, 1, 5);
        let direct = dense_solve(&a, &b);
        for method in [NcgMethod::FletcherReeves, NcgMethod::PolakRibiere] {
            let f = |x: &[f64], g: &mut [f64]| {
                let xm = MatRef::from_column_major_slice(x, n, 1);
                let ax = a.as_ref() * xm;
                let mut e = 0.0;
                for i in 0..n {
                    g[i] = ax[(i, 0)] - b[(i, 0)];
                    e += 0.5 * x[i] * ax[(i, 0)] - b[(i, 0)] * x[i];
                }
                e
            };
            let mut x = vec![0.0; n];
            let opts = NcgOptions {
                method,
                gradient_tolerance: 1e-11,
                ..Default::default()
            };
            let report = nonlinear_conjugate_gradient(f, &mut x, &opts).unwrap();
            assert!(report.gradient_norm <= 1e-11);
            let xm = MatRef::from_column_major_slice(&x, n, 1);
            assert_close(xm, direct.as_ref(), 1e-9);
        }
    }

    fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
        let (a, b) = (x[0], x[1]);
        g[0] = -2.0 * (1.0 - a) - 400.0 * a * (b - a * a);
        g[1] = 200.0 * (b - a * a);
        (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
    }

    #[test]
    fn nonlinear_cg_minimises_rosenbrock() {
        for method in [NcgMethod::PolakRibiere, NcgMethod::FletcherReeves] {
            let mut x = [-1.2, 1.0];
            let opts = NcgOptions {
                method,
                gradient_tolerance: 1e-9,
                max_iterations: 5000,
                ..Default::default()
            };
            let report = nonlinear_conjugate_gradient(rosenbrock, &mut x, &opts)
                .unwrap_or_else(|e| panic!("{method:?}: {e}"));
            assert!(
                (x[0] - 1.0).abs() < 1e-7 && (x[1] - 1.0).abs() < 1e-7,
                "{method:?}: {x:?}"
            );
            assert!(report.value < 1e-14);
        }
    }

    #[test]
    fn nonlinear_cg_reports_not_converged() {
        let mut x = [-1.2, 1.0];
        let opts = NcgOptions {
            max_iterations: 3,
            gradient_tolerance: 1e-12,
            ..Default::default()
        };
        match nonlinear_conjugate_gradient(rosenbrock, &mut x, &opts) {
            Err(SolveError::NotConverged {
                iterations,
                residual,
                ..
            }) => {
                assert_eq!(iterations, 3);
                let mut g = [0.0; 2];
                rosenbrock(&x, &mut g);
                assert!((residual - (g[0].hypot(g[1]))).abs() < 1e-12);
            }
            other => panic!("expected NotConverged, got {other:?}"),
        }
        let nan = |_: &[f64], _: &mut [f64]| f64::NAN;
        assert!(matches!(
            nonlinear_conjugate_gradient(nan, &mut x, &NcgOptions::default()),
            Err(SolveError::NonFinite { .. })
        ));
    }
}

mod matrix_market {
    use super::*;

    #[test]
    fn round_trip_general_and_symmetric() {
        let (a, _) = interior_laplacian(7, 4);
        let dir = tempfile::tempdir().unwrap();
        for symmetry in [
            MatrixMarketSymmetry::General,
            MatrixMarketSymmetry::SymmetricLower,
        ] {
            let path = dir.path().join(format!("{symmetry:?}.mtx"));
            write_matrix_market(&path, a.as_ref(), symmetry).unwrap();
            let back = read_matrix_market(&path).unwrap();
            assert_eq!(back.symbolic().col_ptr(), a.symbolic().col_ptr());
            assert_eq!(back.symbolic().row_idx(), a.symbolic().row_idx());
            assert_eq!(back.val(), a.val(), "values must round-trip bit for bit");
        }
    }

    #[test]
    fn malformed_files_name_the_line() {
        let cases = [
            ("%%MatrixMarket matrix array real general\n2 2\n", 1),
            (
                "%%MatrixMarket matrix coordinate real general\n% c\n2 2 2\n1 1 1.0\n2 3 1.0\n",
                5,
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 x\n",
                3,
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 1\n\n2 2 1\n",
                5,
            ),
            (
                "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1\n2 2 1\n",
                4,
            ),
            (
                "%%MatrixMarket matrix coordinate real symmetric\n2 3 1\n",
                2,
            ),
            ("not a header\n", 1),
        ];
        for (text, line) in cases {
            match parse_matrix_market(text, std::path::Path::new("m.mtx")) {
                Err(plateau::io::IoError::Parse {
                    line: got, message, ..
                }) => {
                    assert_eq!(got, Some(line), "{text:?}: {message}");
                }
                other => panic!("{text:?}: expected a parse error, got {other:?}"),
            }
        }
    }
}
