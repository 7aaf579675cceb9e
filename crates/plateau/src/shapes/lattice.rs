//! Quadrilateral lattices split into triangles: the combinatorics shared by the grid, the surfaces
//! of revolution, the torus and the discrete catenoids and helicoids.
//!
//! A lattice has `nu × nv` quads with corners `(i, j)`, `(i+1, j)`, `(i+1, j+1)`, `(i, j+1)`; the
//! `u` direction (and independently `v`) may be periodic. Triangles are counter-clockwise in the
//! `(u, v)` parameter plane, so a surface parametrised by `(u, v)` gets the normal `∂u × ∂v`.

use crate::geometry::DVec3;

/// How each quadrilateral of a lattice is split into two triangles.
///
/// "Right" is the diagonal from the quad's corner `(i, j)` to `(i+1, j+1)` ("/" in the parameter
/// plane), "left" the diagonal from `(i+1, j)` to `(i, j+1)` ("\\"). Either choice keeps a
/// discrete catenoid of Polthier Theorem 63 minimal (item 4 of the theorem); on a planar grid both
/// diagonals have cotangent weight cot(π/2) = 0 (Polthier Example 24).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Diagonals {
    /// Every quad split by its "/" diagonal `(i, j)`–`(i+1, j+1)`: interior valence 6.
    #[default]
    Right,
    /// Every quad split by its "\\" diagonal `(i+1, j)`–`(i, j+1)`: interior valence 6.
    Left,
    /// Checkerboard of diagonals: "/" where `i + j` is even, "\\" where it is odd (a union-jack
    /// pattern without centre vertices). Interior vertices with `i + j` even have valence 8, those
    /// with `i + j` odd valence 4: this is the 4–8 tessellation of Wardetzky §3.4.
    Alternating,
    /// The 4–8 tessellation (Wardetzky §3.4, Figure 4). The same split as
    /// [`Diagonals::Alternating`]: on a square lattice the checkerboard of diagonals *is* the 4–8
    /// tessellation; the name is kept for readers coming from that paper.
    FourEight,
    /// Each quad's diagonal chosen by a hash of `(seed, i, j)`: reproducible, and independent per
    /// quad as Theorem 63 item 4 allows.
    Random,
}

impl Diagonals {
    /// Every variant, in the order of [`Diagonals::NAMES`].
    pub const ALL: [Diagonals; 5] = [
        Diagonals::Right,
        Diagonals::Left,
        Diagonals::Alternating,
        Diagonals::FourEight,
        Diagonals::Random,
    ];
    /// Command-line names of the variants.
    pub const NAMES: [&'static str; 5] = ["right", "left", "alternating", "4-8", "random"];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Diagonals::Right => "right",
            Diagonals::Left => "left",
            Diagonals::Alternating => "alternating",
            Diagonals::FourEight => "4-8",
            Diagonals::Random => "random",
        }
    }

    /// Parses a command-line name.
    pub fn from_name(s: &str) -> Option<Diagonals> {
        Self::NAMES
            .iter()
            .position(|&n| n == s)
            .map(|k| Self::ALL[k])
    }

    /// Whether quad `(i, j)` takes the "/" diagonal.
    pub(crate) fn is_right(self, seed: u64, i: usize, j: usize) -> bool {
        match self {
            Diagonals::Right => true,
            Diagonals::Left => false,
            Diagonals::Alternating | Diagonals::FourEight => (i + j) % 2 == 0,
            Diagonals::Random => {
                let h = splitmix(splitmix(seed ^ splitmix(i as u64)) ^ j as u64);
                h >> 63 == 0
            }
        }
    }
}

/// SplitMix64 finaliser: a fixed, platform-independent hash.
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A lattice of `nu × nv` quads, optionally periodic in `u` and/or `v`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct QuadLattice {
    pub nu: usize,
    pub nv: usize,
    pub periodic_u: bool,
    pub periodic_v: bool,
}

impl QuadLattice {
    pub fn cols(&self) -> usize {
        self.nu + usize::from(!self.periodic_u)
    }

    pub fn rows(&self) -> usize {
        self.nv + usize::from(!self.periodic_v)
    }

    /// Vertex index of lattice point `(i, j)`, wrapping periodic directions: row-major in `v`.
    pub fn index(&self, i: usize, j: usize) -> u32 {
        ((j % self.rows()) * self.cols() + i % self.cols()) as u32
    }

    /// Positions of the lattice points, row by row (`j` outer, `i` inner), as [`Self::index`].
    pub fn positions(&self, mut f: impl FnMut(usize, usize) -> DVec3) -> Vec<DVec3> {
        let mut out = Vec::with_capacity(self.rows() * self.cols());
        for j in 0..self.rows() {
            for i in 0..self.cols() {
                out.push(f(i, j));
            }
        }
        out
    }

    /// Two triangles per quad, counter-clockwise in `(u, v)` (clockwise if `flip`); `right(i, j)`
    /// picks the "/" diagonal of quad `(i, j)`.
    pub fn triangles(&self, right: impl Fn(usize, usize) -> bool, flip: bool) -> Vec<[u32; 3]> {
        let mut t = Vec::with_capacity(2 * self.nu * self.nv);
        for j in 0..self.nv {
            for i in 0..self.nu {
                let v00 = self.index(i, j);
                let v10 = self.index(i + 1, j);
                let v11 = self.index(i + 1, j + 1);
                let v01 = self.index(i, j + 1);
                let pair = if right(i, j) {
                    [[v00, v10, v11], [v00, v11, v01]]
                } else {
                    [[v00, v10, v01], [v10, v11, v01]]
                };
                for [a, b, c] in pair {
                    t.push(if flip { [a, c, b] } else { [a, b, c] });
                }
            }
        }
        t
    }
}
