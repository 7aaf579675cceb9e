//! Surfaces of revolution and other smooth parametrised surfaces sampled on lattices: the disk, the
//! annulus, the cylinder band (the standard initial surface of the catenoid problem of Polthier
//! §3.5–3.6), the torus, and vertex samples of the smooth catenoid $x = a\cosh(z/a)$ and helicoid
//! $(s\cos t, s\sin t, ct)$ whose discrete counterparts are Polthier Theorems 63 and 66.

use super::lattice::{Diagonals, QuadLattice};
use super::{count, face_budget, finite, invalid, ordered, positive, Shape, ShapeError, MAX_COUNT};
use crate::geometry::DVec3;
use std::f64::consts::TAU;

const RANGE: &str = "must be finite and larger than the lower bound";

fn ring_point(radius: f64, angle: f64, z: f64) -> DVec3 {
    DVec3::new(radius * angle.cos(), radius * angle.sin(), z)
}

/// Checks a periodic lattice of `m` columns (≥ 3, so no two edges coincide) and `n` rows.
fn periodic_counts(
    m_name: &'static str,
    m: usize,
    n_name: &'static str,
    n: usize,
    n_min: usize,
) -> Result<(), ShapeError> {
    count(m_name, m, 3, MAX_COUNT, "must be between 3 and 2^24")?;
    count(
        n_name,
        n,
        n_min,
        MAX_COUNT,
        if n_min == 3 {
            "must be between 3 and 2^24"
        } else {
            "must be between 1 and 2^24"
        },
    )?;
    face_budget(n_name, n, 2 * m as u128 * n as u128)
}

// ----- disk -----

/// Parameters of [`disk`].
#[derive(Clone, Debug, PartialEq)]
pub struct Disk {
    /// Number of concentric rings R ≥ 1 around the centre.
    pub rings: usize,
    /// Radius of the outer ring, > 0.
    pub radius: f64,
}

impl Default for Disk {
    fn default() -> Self {
        Disk {
            rings: 4,
            radius: 1.0,
        }
    }
}

/// A triangulated disk in the plane z = 0: a centre vertex and R concentric rings, ring i carrying
/// 6i equally spaced vertices at radius $i\rho/R$ and angles $2\pi k/(6i)$ (a hexagonal-style disk:
/// ring 1 is a regular hexagon fan, and every ring is joined to the previous one by the strip that
/// follows the vertex angles).
///
/// $V = 1 + 3R(R+1)$, $E = 3R(3R+1)$, $F = 6R^2$; χ = 1, one boundary loop, normal +z. The centre
/// is vertex 0 and ring i starts at vertex $1 + 3i(i-1)$.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] if `rings` is 0 or too large, or the radius is not a finite
/// positive number.
pub fn disk(p: &Disk) -> Result<Shape, ShapeError> {
    let big = count("rings", p.rings, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    face_budget("rings", big, 6 * big as u128 * big as u128)?;
    let rho = positive("radius", p.radius)?;
    let mut pos = vec![DVec3::ZERO];
    let start = |i: usize| 1 + 3 * i * (i - 1);
    for i in 1..=big {
        for k in 0..6 * i {
            pos.push(ring_point(
                rho * i as f64 / big as f64,
                TAU * k as f64 / (6 * i) as f64,
                0.0,
            ));
        }
    }
    let mut tris = Vec::with_capacity(6 * big * big);
    for k in 0..6u32 {
        tris.push([0, 1 + k, 1 + (k + 1) % 6]);
    }
    for i in 2..=big {
        let (na, nb) = (6 * (i - 1), 6 * i);
        let (a0, b0) = (start(i - 1), start(i));
        let ia = |s: usize| (a0 + s % na) as u32;
        let ib = |s: usize| (b0 + s % nb) as u32;
        let (mut sa, mut sb) = (0, 0);
        // Walk both rings by increasing angle, advancing the ring whose next vertex comes first.
        while sa < na || sb < nb {
            if sa == na || (sb < nb && (sb + 1) * na <= (sa + 1) * nb) {
                tris.push([ia(sa), ib(sb), ib(sb + 1)]);
                sb += 1;
            } else {
                tris.push([ia(sa), ib(sb), ia(sa + 1)]);
                sa += 1;
            }
        }
    }
    Shape::new(pos, &tris)
}

// ----- annulus -----

/// Parameters of [`annulus`].
#[derive(Clone, Debug, PartialEq)]
pub struct Annulus {
    /// Inner radius r₀ > 0.
    pub inner_radius: f64,
    /// Outer radius r₁ > r₀.
    pub outer_radius: f64,
    /// Angular segments m ≥ 3.
    pub m: usize,
    /// Radial segments n ≥ 1.
    pub n: usize,
    /// How each quad is split.
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for Annulus {
    fn default() -> Self {
        Annulus {
            inner_radius: 0.5,
            outer_radius: 1.0,
            m: 16,
            n: 4,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// The planar annulus $r_0 \le |x| \le r_1$ in z = 0 with vertices
/// $r_j(\cos(2\pi i/m), \sin(2\pi i/m), 0)$, $r_j = r_0 + (r_1 - r_0)j/n$, $j = 0..n$.
///
/// $V = m(n+1)$, $E = m(3n+1)$, $F = 2mn$; χ = 0, two boundary loops, normal +z. Vertex
/// `(i, j)` has index `j m + i`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless $0 < r_0 < r_1 < \infty$, m ≥ 3 and n ≥ 1.
pub fn annulus(p: &Annulus) -> Result<Shape, ShapeError> {
    let r0 = positive("inner-radius", p.inner_radius)?;
    let (r0, r1) = ordered(
        "inner-radius",
        r0,
        "outer-radius",
        p.outer_radius,
        "must be finite and larger than inner-radius",
    )?;
    periodic_counts("m", p.m, "n", p.n, 1)?;
    let (m, n) = (p.m, p.n);
    let lat = QuadLattice {
        nu: m,
        nv: n,
        periodic_u: true,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        ring_point(
            r0 + (r1 - r0) * j as f64 / n as f64,
            TAU * i as f64 / m as f64,
            0.0,
        )
    });
    // ∂θ × ∂r = −e_z, so flip for the +z normal.
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), true);
    Shape::new(pos, &tris)
}

// ----- cylinder -----

/// Parameters of [`cylinder`].
#[derive(Clone, Debug, PartialEq)]
pub struct Cylinder {
    /// Radius r > 0.
    pub radius: f64,
    /// Height of the lower circle.
    pub z0: f64,
    /// Height of the upper circle, > z0.
    pub z1: f64,
    /// Vertices per circle m ≥ 3.
    pub m: usize,
    /// Rows of quads n ≥ 1 (n + 1 circles of vertices).
    pub n: usize,
    /// How each quad is split.
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for Cylinder {
    /// Unit circles at z = ±½: the boundary of the default catenoid problem.
    fn default() -> Self {
        Cylinder {
            radius: 1.0,
            z0: -0.5,
            z1: 0.5,
            m: 16,
            n: 4,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// The cylinder band between two coaxial circles of radius r at heights z₀ < z₁: vertices
/// $(r\cos(2\pi i/m), r\sin(2\pi i/m), z_0 + (z_1 - z_0)j/n)$, $i = 0..m-1$, $j = 0..n$.
///
/// The usual initial surface for the catenoid problem (Polthier §3.5, Pinkall–Polthier
/// iteration). $V = m(n+1)$, $E = m(3n+1)$, $F = 2mn$; χ = 0, two boundary loops, outward normals.
/// Vertex `(i, j)` has index `j m + i`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless r > 0, z₀ < z₁ (finite), m ≥ 3 and n ≥ 1.
pub fn cylinder(p: &Cylinder) -> Result<Shape, ShapeError> {
    let r = positive("radius", p.radius)?;
    let (z0, z1) = ordered("z0", p.z0, "z1", p.z1, RANGE)?;
    periodic_counts("m", p.m, "n", p.n, 1)?;
    let (m, n) = (p.m, p.n);
    let lat = QuadLattice {
        nu: m,
        nv: n,
        periodic_u: true,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        ring_point(
            r,
            TAU * i as f64 / m as f64,
            z0 + (z1 - z0) * j as f64 / n as f64,
        )
    });
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), false);
    Shape::new(pos, &tris)
}

// ----- torus -----

/// Parameters of [`torus`].
#[derive(Clone, Debug, PartialEq)]
pub struct Torus {
    /// Distance R from the axis to the tube centre, R > r.
    pub major_radius: f64,
    /// Tube radius r > 0.
    pub minor_radius: f64,
    /// Segments around the axis m ≥ 3.
    pub m: usize,
    /// Segments around the tube n ≥ 3.
    pub n: usize,
    /// How each quad is split.
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for Torus {
    fn default() -> Self {
        Torus {
            major_radius: 1.0,
            minor_radius: 0.4,
            m: 24,
            n: 12,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// The torus of revolution $((R + r\cos v)\cos u, (R + r\cos v)\sin u, r\sin v)$ sampled at
/// $u = 2\pi i/m$, $v = 2\pi j/n$.
///
/// $V = mn$, $E = 3mn$, $F = 2mn$; χ = 0, genus 1, closed with outward normals, enclosed volume
/// tending to $2\pi^2 R r^2$. Vertex `(i, j)` has index `j m + i`. The 4–8 pattern is only
/// consistent across the seams when m and n are even.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless $0 < r < R < \infty$ and m, n ≥ 3.
pub fn torus(p: &Torus) -> Result<Shape, ShapeError> {
    let r = positive("minor-radius", p.minor_radius)?;
    let (r, big) = ordered(
        "minor-radius",
        r,
        "major-radius",
        p.major_radius,
        "must be finite and larger than minor-radius",
    )?;
    periodic_counts("m", p.m, "n", p.n, 3)?;
    let (m, n) = (p.m, p.n);
    let lat = QuadLattice {
        nu: m,
        nv: n,
        periodic_u: true,
        periodic_v: true,
    };
    let pos = lat.positions(|i, j| {
        let (u, v) = (TAU * i as f64 / m as f64, TAU * j as f64 / n as f64);
        ring_point(big + r * v.cos(), u, r * v.sin())
    });
    // ∂u × ∂v is the outward tube normal.
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), false);
    Shape::new(pos, &tris)
}

// ----- smooth catenoid -----

/// The stable smooth catenoid spanning two coaxial circles of radius `r` at heights ±`h`:
/// its waist `a`, the larger root of a·cosh(h/a) = r, and its area π·a·(2h + a·sinh(2h/a)).
///
/// `None` when no catenoid spans the circles (h too large for r) or an input is not positive
/// and finite. The reference for the default Plateau problem (r = 1, h = ½: a ≈ 0.848338).
pub fn spanning_catenoid(r: f64, h: f64) -> Option<(f64, f64)> {
    if !(r.is_finite() && h.is_finite() && r > 0.0 && h > 0.0) {
        return None;
    }
    // a·cosh(h/a) is smallest where tanh(h/a) = a/h, i.e. h/a ≈ 1.19968; above that point it
    // increases with a, so the larger root lies in [a_min, r] (at a = r it is ≥ r).
    let g = |a: f64| a * (h / a).cosh() - r;
    let a_min = h / 1.199_678_640_257_734;
    if g(a_min) > 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (a_min, r);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let a = 0.5 * (lo + hi);
    Some((
        a,
        std::f64::consts::PI * a * (2.0 * h + a * (2.0 * h / a).sinh()),
    ))
}

/// Parameters of [`catenoid`].
#[derive(Clone, Debug, PartialEq)]
pub struct Catenoid {
    /// Waist radius a > 0.
    pub a: f64,
    /// Lowest height.
    pub z0: f64,
    /// Highest height, > z0.
    pub z1: f64,
    /// Vertices per circle m ≥ 3.
    pub m: usize,
    /// Rows of quads n ≥ 1.
    pub n: usize,
    /// How each quad is split.
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for Catenoid {
    fn default() -> Self {
        Catenoid {
            a: 1.0,
            z0: -1.0,
            z1: 1.0,
            m: 16,
            n: 8,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// Vertices sampled on the smooth catenoid with meridian $x = a\cosh(z/a)$: $(x_j\cos(2\pi
/// i/m), x_j\sin(2\pi i/m), z_j)$ with $z_j = z_0 + (z_1 - z_0)j/n$, $x_j = a\cosh(z_j/a)$.
///
/// Not discrete minimal (compare [`discrete_catenoid`](super::discrete_catenoid), Polthier
/// Theorem 63, whose meridian is a *rescaled* cosh curve). $V = m(n+1)$, $E = m(3n+1)$,
/// $F = 2mn$; χ = 0, two boundary loops, outward normals.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless a > 0, z₀ < z₁, the radii are finite, m ≥ 3, n ≥ 1.
pub fn catenoid(p: &Catenoid) -> Result<Shape, ShapeError> {
    let a = positive("a", p.a)?;
    let (z0, z1) = ordered("z0", p.z0, "z1", p.z1, RANGE)?;
    periodic_counts("m", p.m, "n", p.n, 1)?;
    if !(a * (z0.abs().max(z1.abs()) / a).cosh()).is_finite() {
        return Err(invalid("z1", z1, "the radius a cosh(z/a) overflows"));
    }
    let (m, n) = (p.m, p.n);
    let lat = QuadLattice {
        nu: m,
        nv: n,
        periodic_u: true,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        let z = z0 + (z1 - z0) * j as f64 / n as f64;
        ring_point(a * (z / a).cosh(), TAU * i as f64 / m as f64, z)
    });
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), false);
    Shape::new(pos, &tris)
}

// ----- smooth helicoid -----

/// Parameters of [`helicoid`].
#[derive(Clone, Debug, PartialEq)]
pub struct Helicoid {
    /// Pitch c ≠ 0: the height gained per radian.
    pub c: f64,
    /// Lower bound of the radial parameter s.
    pub s0: f64,
    /// Upper bound of s, > s0.
    pub s1: f64,
    /// Lower bound of the angle t.
    pub t0: f64,
    /// Upper bound of t, > t0.
    pub t1: f64,
    /// Segments in s, ≥ 1.
    pub ns: usize,
    /// Segments in t, ≥ 1.
    pub nt: usize,
    /// How each quad is split.
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for Helicoid {
    fn default() -> Self {
        Helicoid {
            c: 0.5,
            s0: -1.0,
            s1: 1.0,
            t0: -std::f64::consts::PI,
            t1: std::f64::consts::PI,
            ns: 8,
            nt: 16,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

/// Vertices sampled on the smooth helicoid $(s\cos t, s\sin t, ct)$ at
/// $s_i = s_0 + (s_1 - s_0)i/n_s$, $t_j = t_0 + (t_1 - t_0)j/n_t$ (the smooth surface behind
/// Polthier Theorem 66).
///
/// $V = (n_s+1)(n_t+1)$, $E = n_s(n_t+1) + n_t(n_s+1) + n_s n_t$, $F = 2n_s n_t$; χ = 1, one
/// boundary loop. Vertex `(i, j)` has index `j (n_s+1) + i`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless c is finite and nonzero, the ranges are finite and
/// increasing, and the counts are positive.
pub fn helicoid(p: &Helicoid) -> Result<Shape, ShapeError> {
    let c = finite("c", p.c)?;
    if c == 0.0 {
        return Err(invalid(
            "c",
            c,
            "must be nonzero (c = 0 is a flat, self-overlapping sheet)",
        ));
    }
    let (s0, s1) = ordered("s0", p.s0, "s1", p.s1, RANGE)?;
    let (t0, t1) = ordered("t0", p.t0, "t1", p.t1, RANGE)?;
    let ns = count("ns", p.ns, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    let nt = count("nt", p.nt, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    face_budget("nt", nt, 2 * ns as u128 * nt as u128)?;
    let lat = QuadLattice {
        nu: ns,
        nv: nt,
        periodic_u: false,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        let s = s0 + (s1 - s0) * i as f64 / ns as f64;
        let t = t0 + (t1 - t0) * j as f64 / nt as f64;
        ring_point(s, t, c * t)
    });
    let tris = lat.triangles(|i, j| p.diagonals.is_right(p.seed, i, j), false);
    Shape::new(pos, &tris)
}
