//! Meshes and the cotan Laplacian built in code for the linear-algebra tests and benchmarks.
#![allow(dead_code)]

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use plateau::geometry::{self, DVec3, Positions};
use plateau::mesh::SurfaceMesh;

/// A deterministic pseudo-random sequence in [-1, 1) (xorshift64*).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A planar `nx × ny` grid on [0,1]² with alternating diagonals; interior vertices jittered by
/// `jitter` cells.
pub fn grid(nx: u32, ny: u32, jitter: f64, seed: u64) -> (SurfaceMesh, Positions) {
    let mut rng = Rng(seed);
    let mut p = Vec::with_capacity(((nx + 1) * (ny + 1)) as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            let (mut x, mut y) = (i as f64 / nx as f64, j as f64 / ny as f64);
            if i > 0 && i < nx && j > 0 && j < ny {
                x += 0.5 * jitter * rng.next_f64() / nx as f64;
                y += 0.5 * jitter * rng.next_f64() / ny as f64;
            }
            p.push(DVec3::new(x, y, 0.0));
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut t = Vec::with_capacity((2 * nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                t.push([a, b, c]);
                t.push([a, c, d]);
            } else {
                t.push([a, b, d]);
                t.push([b, c, d]);
            }
        }
    }
    (
        SurfaceMesh::from_triangles(p.len(), &t).unwrap(),
        Positions::from_vec(p),
    )
}

/// An `nx × ny` torus grid (radii 2 and 0.7), optionally jittered: a closed surface.
pub fn torus(nx: u32, ny: u32, jitter: f64, seed: u64) -> (SurfaceMesh, Positions) {
    let mut rng = Rng(seed);
    let mut p = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let u = std::f64::consts::TAU * (i as f64 + 0.3 * jitter * rng.next_f64()) / nx as f64;
            let v = std::f64::consts::TAU * (j as f64 + 0.3 * jitter * rng.next_f64()) / ny as f64;
            p.push(DVec3::new(
                (2.0 + 0.7 * v.cos()) * u.cos(),
                (2.0 + 0.7 * v.cos()) * u.sin(),
                0.7 * v.sin(),
            ));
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
    (
        SurfaceMesh::from_triangles(p.len(), &t).unwrap(),
        Positions::from_vec(p),
    )
}

/// The cotan Laplacian $L_{ij} = -w_{ij}$, $L_{ii} = \sum_j w_{ij}$ (PSD), full symmetric storage
/// with sorted rows, assembled directly in compressed columns.
pub fn cotan_laplacian(mesh: &SurfaceMesh, pos: &Positions) -> SparseColMat<usize, f64> {
    let w = geometry::edge_cot_weights(mesh, pos);
    let n = mesh.n_vertices();
    let mut count = vec![1usize; n];
    for e in mesh.edges() {
        let [a, b] = mesh.edge_vertices(e);
        count[a.idx()] += 1;
        count[b.idx()] += 1;
    }
    let mut col_ptr = vec![0usize; n + 1];
    for v in 0..n {
        col_ptr[v + 1] = col_ptr[v] + count[v];
    }
    let nnz = col_ptr[n];
    let mut row = vec![0usize; nnz];
    let mut val = vec![0.0; nnz];
    let mut fill: Vec<usize> = col_ptr[..n].iter().map(|p| p + 1).collect();
    for v in 0..n {
        row[col_ptr[v]] = v;
    }
    for e in mesh.edges() {
        let [a, b] = mesh.edge_vertices(e);
        let (a, b) = (a.idx(), b.idx());
        let we = w[e];
        val[col_ptr[a]] += we;
        val[col_ptr[b]] += we;
        row[fill[a]] = b;
        val[fill[a]] = -we;
        fill[a] += 1;
        row[fill[b]] = a;
        val[fill[b]] = -we;
        fill[b] += 1;
    }
    let mut tmp: Vec<(usize, f64)> = Vec::new();
    for v in 0..n {
        let r = col_ptr[v]..col_ptr[v + 1];
        tmp.clear();
        tmp.extend(
            row[r.clone()]
                .iter()
                .copied()
                .zip(val[r.clone()].iter().copied()),
        );
        tmp.sort_unstable_by_key(|e| e.0);
        for (k, (i, x)) in r.zip(tmp.iter()) {
            row[k] = *i;
            val[k] = *x;
        }
    }
    SparseColMat::new(
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row),
        val,
    )
}

/// The principal submatrix on the vertices with `keep[v]`, and the kept vertex of each new index.
pub fn restrict(
    a: &SparseColMat<usize, f64>,
    keep: &[bool],
) -> (SparseColMat<usize, f64>, Vec<usize>) {
    let n = a.ncols();
    let mut new_index = vec![usize::MAX; n];
    let mut old = Vec::new();
    for v in 0..n {
        if keep[v] {
            new_index[v] = old.len();
            old.push(v);
        }
    }
    let mut col_ptr = vec![0usize];
    let (mut row, mut val) = (Vec::new(), Vec::new());
    for &j in &old {
        for (&i, &x) in a
            .symbolic()
            .row_idx_of_col_raw(j)
            .iter()
            .zip(a.val_of_col(j))
        {
            if keep[i] {
                row.push(new_index[i]);
                val.push(x);
            }
        }
        col_ptr.push(row.len());
    }
    let m = old.len();
    (
        SparseColMat::new(
            SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row),
            val,
        ),
        old,
    )
}

/// Lumped (barycentric) vertex masses: a third of the area of each incident triangle.
pub fn lumped_mass(mesh: &SurfaceMesh, pos: &Positions) -> Vec<f64> {
    let areas = geometry::face_areas(mesh, pos);
    let mut m = vec![0.0; mesh.n_vertices()];
    for f in mesh.faces() {
        for v in mesh.face_vertices(f) {
            m[v.idx()] += areas[f] / 3.0;
        }
    }
    m
}

/// Interior (non-boundary) mask.
pub fn interior(mesh: &SurfaceMesh) -> Vec<bool> {
    mesh.vertices()
        .map(|v| !mesh.is_boundary_vertex(v))
        .collect()
}
