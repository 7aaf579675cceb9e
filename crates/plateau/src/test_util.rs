//! Small meshes for unit tests, built without the shape generators.

use crate::geometry::{DVec3, Positions};
use crate::mesh::SurfaceMesh;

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
    pub fn vec3(&mut self) -> DVec3 {
        DVec3::new(self.next_f64(), self.next_f64(), self.next_f64())
    }
}

/// The regular tetrahedron with outward orientation.
pub fn tetrahedron() -> (SurfaceMesh, Positions) {
    let p = vec![
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(-1.0, 1.0, -1.0),
        DVec3::new(-1.0, -1.0, 1.0),
    ];
    let t = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
    (
        SurfaceMesh::from_triangles(4, &t).unwrap(),
        Positions::from_vec(p),
    )
}

/// An `nx × ny` torus grid (major radius 2, minor 0.7), outward oriented, optionally jittered.
pub fn torus(nx: u32, ny: u32, jitter: f64, seed: u64) -> (SurfaceMesh, Positions) {
    let mut rng = Rng(seed);
    let mut p = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (u, v) = (
                std::f64::consts::TAU * i as f64 / nx as f64,
                std::f64::consts::TAU * j as f64 / ny as f64,
            );
            let (big, small) = (2.0, 0.7);
            let c = DVec3::new(
                (big + small * v.cos()) * u.cos(),
                (big + small * v.cos()) * u.sin(),
                small * v.sin(),
            );
            p.push(c + jitter * rng.vec3());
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

/// A planar `nx × ny` grid on [0,1]², optionally jittered in the plane and lifted by `lift·f(x,y)`.
pub fn grid(nx: u32, ny: u32, jitter: f64, lift: f64, seed: u64) -> (SurfaceMesh, Positions) {
    let mut rng = Rng(seed);
    let mut p = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (mut x, mut y) = (i as f64 / nx as f64, j as f64 / ny as f64);
            if i > 0 && i < nx && j > 0 && j < ny {
                x += jitter * rng.next_f64() / nx as f64;
                y += jitter * rng.next_f64() / ny as f64;
            }
            let z = lift * (3.0 * x).sin() * (2.0 * y).cos();
            p.push(DVec3::new(x, y, z));
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut t = Vec::new();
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
