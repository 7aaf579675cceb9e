//! Planar rectangular grids: the rectangle [0, a] × [0, b] in `nx × ny` quads with a choice of
//! diagonals, and the integer-lattice patch [−n, n]² of Polthier Example 23 (Z × Z grid triangulated
//! along either diagonal, on which Re z, Re z², Re z³ and Im z⁴ interpolate to discrete harmonic
//! maps, and every diagonal has weight cot(π/2) = 0 by Example 24).

use super::lattice::{Diagonals, QuadLattice};
use super::{count, face_budget, positive, Shape, ShapeError, MAX_COUNT};
use crate::geometry::DVec3;

/// Parameters of [`grid`]: the rectangle [0, `width`] × [0, `height`] in the plane z = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Side a along x, > 0.
    pub width: f64,
    /// Side b along y, > 0.
    pub height: f64,
    /// Quads along x, ≥ 1.
    pub nx: usize,
    /// Quads along y, ≥ 1.
    pub ny: usize,
    /// How each quad is split.
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for Grid {
    fn default() -> Self {
        Grid {
            width: 1.0,
            height: 1.0,
            nx: 4,
            ny: 4,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// The rectangle [0, a] × [0, b] × {0} with vertices $(i a/n_x,\ j b/n_y, 0)$, split into
/// $2 n_x n_y$ triangles with normal +z.
///
/// $V = (n_x+1)(n_y+1)$, $E = n_x(n_y+1) + n_y(n_x+1) + n_x n_y$, $F = 2 n_x n_y$; a disk, χ = 1.
/// Vertex `(i, j)` has index `j (n_x + 1) + i`. With [`Diagonals::Alternating`] (or `FourEight`)
/// this is the 4–8 tessellation of Wardetzky §3.4, Figure 4.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] if a side is not a finite positive number, a count is zero or
/// the mesh would exceed [`MAX_FACES`](super::MAX_FACES).
pub fn grid(p: &Grid) -> Result<Shape, ShapeError> {
    let a = positive("width", p.width)?;
    let b = positive("height", p.height)?;
    let nx = count("nx", p.nx, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    let ny = count("ny", p.ny, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    face_budget("ny", ny, 2 * nx as u128 * ny as u128)?;
    let lat = QuadLattice {
        nu: nx,
        nv: ny,
        periodic_u: false,
        periodic_v: false,
    };
    let pos =
        lat.positions(|i, j| DVec3::new(a * i as f64 / nx as f64, b * j as f64 / ny as f64, 0.0));
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), false);
    Shape::new(pos, &tris)
}

/// Parameters of [`z_grid`]: the patch [−n, n]² of the integer lattice Z × Z.
#[derive(Clone, Debug, PartialEq)]
pub struct ZGrid {
    /// Half-width n ≥ 1: the patch has 2n × 2n unit squares.
    pub n: usize,
    /// How each unit square is split (Example 23 allows either diagonal).
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for ZGrid {
    fn default() -> Self {
        ZGrid {
            n: 3,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// The integer grid patch of Polthier Example 23: vertices $(i, j, 0)$ for $i, j \in [-n, n]$ with
/// unit spacing, each unit square split by a diagonal.
///
/// $V = (2n+1)^2$, $E = 2\cdot 2n(2n+1) + 4n^2$, $F = 8n^2$; χ = 1. The vertex at lattice point
/// $(i, j)$ has index $(j+n)(2n+1) + (i+n)$, so the origin is vertex $2n(n+1)$. Quad parity for
/// the alternating pattern is that of $(i+n) + (j+n)$, so the origin has valence 8 there.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] if `n` is 0 or the mesh would be too large.
pub fn z_grid(p: &ZGrid) -> Result<Shape, ShapeError> {
    let n = count("n", p.n, 1, MAX_COUNT / 2, "must be between 1 and 2^23")?;
    face_budget("n", n, 8 * n as u128 * n as u128)?;
    let lat = QuadLattice {
        nu: 2 * n,
        nv: 2 * n,
        periodic_u: false,
        periodic_v: false,
    };
    let o = n as f64;
    let pos = lat.positions(|i, j| DVec3::new(i as f64 - o, j as f64 - o, 0.0));
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), false);
    Shape::new(pos, &tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Id, VertexId};

    #[test]
    fn grid_counts_all_patterns() {
        for d in Diagonals::ALL {
            for (nx, ny) in [(1, 1), (3, 5)] {
                let s = grid(&Grid {
                    nx,
                    ny,
                    diagonals: d,
                    seed: 7,
                    ..Grid::default()
                })
                .unwrap();
                let m = &s.mesh;
                assert_eq!(m.n_vertices(), (nx + 1) * (ny + 1));
                assert_eq!(m.n_edges(), nx * (ny + 1) + ny * (nx + 1) + nx * ny);
                assert_eq!(m.n_faces(), 2 * nx * ny);
                assert_eq!(m.euler_characteristic(), 1);
                assert_eq!(m.boundary_loops().len(), 1);
            }
        }
    }

    #[test]
    fn alternating_is_four_eight() {
        let g = |d| {
            grid(&Grid {
                nx: 6,
                ny: 4,
                diagonals: d,
                ..Grid::default()
            })
            .unwrap()
        };
        let (a, b) = (g(Diagonals::Alternating), g(Diagonals::FourEight));
        assert_eq!(a.mesh.triangles(), b.mesh.triangles());
        for v in a.mesh.vertices().filter(|&v| !a.mesh.is_boundary_vertex(v)) {
            let (i, j) = (v.idx() % 7, v.idx() / 7);
            let want = if (i + j) % 2 == 0 { 8 } else { 4 };
            assert_eq!(a.mesh.valence(v), want, "vertex ({i}, {j})");
        }
    }

    #[test]
    fn z_grid_origin_and_counts() {
        for n in [1, 4] {
            let s = z_grid(&ZGrid {
                n,
                ..ZGrid::default()
            })
            .unwrap();
            let k = 2 * n;
            assert_eq!(s.mesh.n_vertices(), (k + 1) * (k + 1));
            assert_eq!(s.mesh.n_edges(), 2 * k * (k + 1) + k * k);
            assert_eq!(s.mesh.n_faces(), 2 * k * k);
            assert_eq!(s.positions[VertexId::new(2 * n * (n + 1))], DVec3::ZERO);
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let p = Grid {
                width: w,
                ..Grid::default()
            };
            assert!(matches!(
                grid(&p),
                Err(ShapeError::InvalidParameter { name: "width", .. })
            ));
        }
        let p = Grid {
            nx: 0,
            ..Grid::default()
        };
        assert!(grid(&p).is_err());
        let p = Grid {
            nx: 1 << 20,
            ny: 1 << 20,
            ..Grid::default()
        };
        assert!(grid(&p).is_err());
        assert!(z_grid(&ZGrid {
            n: usize::MAX,
            ..ZGrid::default()
        })
        .is_err());
    }
}
