//! Seeded jittered torus meshes shared by the operator benchmark and the export example.

#![allow(dead_code)]

use plateau::geometry::{DVec3, Positions};
use plateau::mesh::SurfaceMesh;

/// xorshift64* in [-1, 1).
pub struct Rng(pub u64);

impl Rng {
    /// The next value in [-1, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// An `nx × ny` torus (radii 2 and 0.7), each vertex jittered by up to 20% of the grid spacing
/// along both parameter directions. Closed, genus 1, |V| = nx·ny, |F| = 2|V|.
pub fn jittered_torus(nx: u32, ny: u32, seed: u64) -> (SurfaceMesh, Positions) {
    let mut rng = Rng(seed);
    let mut p = Vec::with_capacity((nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let u = std::f64::consts::TAU * (i as f64 + 0.2 * rng.next_f64()) / nx as f64;
            let v = std::f64::consts::TAU * (j as f64 + 0.2 * rng.next_f64()) / ny as f64;
            p.push(DVec3::new(
                (2.0 + 0.7 * v.cos()) * u.cos(),
                (2.0 + 0.7 * v.cos()) * u.sin(),
                0.7 * v.sin(),
            ));
        }
    }
    let id = |i: u32, j: u32| (j % ny) * nx + (i % nx);
    let mut t = Vec::with_capacity(2 * p.len());
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    let mesh = SurfaceMesh::from_triangles(p.len(), &t).expect("a torus grid is a surface");
    (mesh, Positions::from_vec(p))
}

/// Benchmark sizes: (label, nx, ny) for about 10k, 100k and 1M vertices.
pub const SIZES: [(&str, u32, u32); 3] = [("10k", 142, 71), ("100k", 448, 224), ("1M", 1414, 707)];
