//! Closed convex polyhedra: the regular octahedron and the icospheres (icosahedron refined by
//! repeated 1-to-4 subdivision with the new vertices projected to the unit sphere). Used for the
//! closed-surface identities of Polthier §3.2 (enclosed volume, its gradient (3.5)) and
//! Gauss–Bonnet.

use super::{count, positive, Shape, ShapeError};
use crate::geometry::DVec3;
use std::collections::HashMap;

/// Parameters of [`octahedron`]: the regular octahedron with vertices ±r eₖ.
#[derive(Clone, Debug, PartialEq)]
pub struct Octahedron {
    /// Circumradius r > 0.
    pub radius: f64,
}

impl Default for Octahedron {
    fn default() -> Self {
        Octahedron { radius: 1.0 }
    }
}

/// The regular octahedron with vertices $\pm r e_k$: V = 6, E = 12, F = 8, χ = 2, outward
/// normals, enclosed volume $\tfrac43 r^3$.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] if the radius is not a finite positive number.
pub fn octahedron(p: &Octahedron) -> Result<Shape, ShapeError> {
    let r = positive("radius", p.radius)?;
    let mut pos = vec![
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ];
    // One face per octant: (±x, ±y, ±z), oriented outward below.
    let mut tris = Vec::with_capacity(8);
    for sx in [0u32, 1] {
        for sy in [2u32, 3] {
            for sz in [4u32, 5] {
                tris.push([sx, sy, sz]);
            }
        }
    }
    // Orient on the unit octahedron: with a tiny radius the orientation test would underflow.
    orient_outward(&pos, &mut tris);
    for p in &mut pos {
        *p *= r;
    }
    Shape::new(pos, &tris)
}

/// Parameters of [`icosphere`].
#[derive(Clone, Debug, PartialEq)]
pub struct Icosphere {
    /// Subdivision level k ∈ [0, 10]; level 0 is the icosahedron.
    pub level: usize,
    /// Radius r > 0 of the sphere all vertices lie on.
    pub radius: f64,
}

impl Default for Icosphere {
    fn default() -> Self {
        Icosphere {
            level: 2,
            radius: 1.0,
        }
    }
}

/// Largest icosphere level: $20 \cdot 4^{10} \approx 2 \cdot 10^7$ faces.
pub const MAX_ICOSPHERE_LEVEL: usize = 10;

/// The icosphere of level k: the regular icosahedron (vertices the cyclic permutations of
/// $(0, \pm1, \pm\varphi)$, scaled to radius r), refined k times by splitting each triangle into
/// four at its edge midpoints and projecting the midpoints radially onto the sphere.
///
/// $V = 10\cdot4^k + 2$, $E = 30\cdot4^k$, $F = 20\cdot4^k$; χ = 2, outward normals. The enclosed
/// volume tends to $\tfrac43\pi r^3$ with error $O(4^{-k}) = O(h^2)$.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] if the level exceeds [`MAX_ICOSPHERE_LEVEL`] or the radius is
/// not a finite positive number.
pub fn icosphere(p: &Icosphere) -> Result<Shape, ShapeError> {
    let level = count(
        "level",
        p.level,
        0,
        MAX_ICOSPHERE_LEVEL,
        "must be between 0 and 10",
    )?;
    let r = positive("radius", p.radius)?;
    let phi = 0.5 * (1.0 + 5f64.sqrt());
    let mut pos = Vec::with_capacity(10 * (1 << (2 * level)) + 2);
    for a in [-1.0, 1.0] {
        for b in [-phi, phi] {
            pos.push(DVec3::new(0.0, a, b));
            pos.push(DVec3::new(a, b, 0.0));
            pos.push(DVec3::new(b, 0.0, a));
        }
    }
    // The 20 faces are the triples of mutually adjacent vertices (edge length 2).
    let adjacent = |a: DVec3, b: DVec3| ((a - b).length() - 2.0).abs() < 1e-9;
    let mut tris = Vec::with_capacity(20);
    for a in 0..12 {
        for b in a + 1..12 {
            for c in b + 1..12 {
                let (pa, pb, pc) = (pos[a], pos[b], pos[c]);
                if adjacent(pa, pb) && adjacent(pb, pc) && adjacent(pa, pc) {
                    tris.push([a as u32, b as u32, c as u32]);
                }
            }
        }
    }
    debug_assert_eq!(tris.len(), 20);
    orient_outward(&pos, &mut tris);
    for p in &mut pos {
        *p = p.normalize();
    }
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 3 / 2);
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let mut m = |u: u32, v: u32| {
                *mid.entry((u.min(v), u.max(v))).or_insert_with(|| {
                    pos.push((pos[u as usize] + pos[v as usize]).normalize());
                    (pos.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        tris = next;
    }
    for p in &mut pos {
        *p *= r;
    }
    Shape::new(pos, &tris)
}

/// Reorders each triangle of a convex polyhedron containing the origin so its normal points away
/// from the origin.
fn orient_outward(pos: &[DVec3], tris: &mut [[u32; 3]]) {
    for t in tris {
        let [a, b, c] = t.map(|v| pos[v as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::enclosed_volume;

    #[test]
    fn octahedron_counts_and_volume() {
        let s = octahedron(&Octahedron { radius: 2.0 }).unwrap();
        assert_eq!(
            (s.mesh.n_vertices(), s.mesh.n_edges(), s.mesh.n_faces()),
            (6, 12, 8)
        );
        let vol = enclosed_volume(&s.mesh, &s.positions).unwrap();
        assert!((vol - 4.0 / 3.0 * 8.0).abs() < 1e-12, "{vol}");
    }

    #[test]
    fn icosahedron_is_regular() {
        let s = icosphere(&Icosphere {
            level: 0,
            radius: 1.0,
        })
        .unwrap();
        let l = crate::geometry::edge_lengths(&s.mesh, &s.positions);
        let (lo, hi) = l
            .as_slice()
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(hi - lo < 1e-14);
        for v in s.mesh.vertices() {
            assert_eq!(s.mesh.valence(v), 5);
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(icosphere(&Icosphere {
            level: 11,
            radius: 1.0
        })
        .is_err());
        assert!(icosphere(&Icosphere {
            level: 1,
            radius: f64::NAN
        })
        .is_err());
        assert!(octahedron(&Octahedron { radius: -1.0 }).is_err());
    }
}
