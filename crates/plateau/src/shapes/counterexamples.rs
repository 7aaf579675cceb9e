//! Surfaces that show what can go wrong: the Schwarz lantern (pointwise convergence without
//! convergence of normals or area; Wardetzky §1), Wardetzky's 4–8 tessellated cylinder M_n (§3.4:
//! the discrete mean curvature does not converge in L²), and Polthier's counterexample to the
//! maximum principle and convex hull property of discrete minimal surfaces (§3.4).

use super::lattice::{Diagonals, QuadLattice};
use super::{count, face_budget, invalid, positive, Shape, ShapeError, MAX_COUNT};
use crate::geometry::{area_gradient, DVec3, Positions};
use std::f64::consts::{PI, TAU};

// ----- Schwarz lantern -----

/// Parameters of [`schwarz_lantern`].
#[derive(Clone, Debug, PartialEq)]
pub struct SchwarzLantern {
    /// Vertices per circle m ≥ 3.
    pub m: usize,
    /// Layers n ≥ 1 (n + 1 circles).
    pub n: usize,
    /// Cylinder radius R > 0.
    pub radius: f64,
    /// Cylinder height H > 0.
    pub height: f64,
}

impl Default for SchwarzLantern {
    fn default() -> Self {
        SchwarzLantern {
            m: 8,
            n: 8,
            radius: 1.0,
            height: 1.0,
        }
    }
}

/// The Schwarz lantern: n + 1 circles of m vertices on the cylinder of radius R and height H,
/// circle j at height $jH/n$ and rotated by $j\pi/m$ (so alternate layers are offset by half a
/// step), vertex (i, j) at angle $2\pi(i + j/2)/m$; each layer is a band of 2m isosceles triangles,
/// each with its base on one circle and its apex on the next.
///
/// All vertices lie on the cylinder and the lantern converges to it in Hausdorff distance as
/// m, n → ∞, yet with n = m³ its area grows like π³R²m (Schwarz's example, Wardetzky §1).
/// $V = m(n+1)$, $E = m(3n+1)$, $F = 2mn$; χ = 0, two boundary loops, outward normals; vertex
/// (i, j) has index `j m + i`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless m ≥ 3, n ≥ 1, R > 0 and H > 0.
pub fn schwarz_lantern(p: &SchwarzLantern) -> Result<Shape, ShapeError> {
    let m = count("m", p.m, 3, MAX_COUNT, "must be between 3 and 2^24")?;
    let n = count("n", p.n, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    face_budget("n", n, 2 * m as u128 * n as u128)?;
    let big_r = positive("radius", p.radius)?;
    let h = positive("height", p.height)?;
    let lat = QuadLattice {
        nu: m,
        nv: n,
        periodic_u: true,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        let phi = TAU * (i as f64 + 0.5 * j as f64) / m as f64;
        DVec3::new(
            big_r * phi.cos(),
            big_r * phi.sin(),
            h * j as f64 / n as f64,
        )
    });
    // Vertex (i, j+1) lies at the angle halfway between (i, j) and (i+1, j), so the "\" diagonal
    // (i+1, j)–(i, j+1) makes the quad into the two lantern triangles.
    let tris = lat.triangles(|_, _| false, false);
    Shape::new(pos, &tris)
}

// ----- Wardetzky's 4–8 cylinder -----

/// Parameters of [`four_eight_cylinder`]: the index n of Wardetzky's cylinder M_n.
#[derive(Clone, Debug, PartialEq)]
pub struct FourEightCylinder {
    /// Refinement index n ≥ 2: 2n vertices per circle, 2n + 1 circles.
    pub n: usize,
}

impl Default for FourEightCylinder {
    fn default() -> Self {
        FourEightCylinder { n: 4 }
    }
}

/// Wardetzky's polyhedral cylinder M_n of §3.4 (counterexample to L² convergence of discrete mean
/// curvature): vertices $(\cos u_i, \sin u_i, v_j)$ on the unit cylinder of height 2π with
/// $u_i = i\pi/n$, $i = 0..2n-1$, and $v_j = 2j\sin(\pi/2n)$ for $j = 0..2n-1$, $v_{2n} = 2\pi$.
///
/// Every quad except those of the top layer is a square of side $h_n = 2\sin(\pi/2n)$; the quads
/// are split in the 4–8 pattern of Wardetzky Figure 4 ([`Diagonals::FourEight`]), so interior
/// vertices with i + j even have valence 8 and those with i + j odd valence 4.
/// $V = 2n(2n+1)$, $E = 2n(6n+1)$, $F = 8n^2$; χ = 0, two boundary loops, outward normals;
/// vertex (i, j) has index `2n j + i`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless n ≥ 2.
pub fn four_eight_cylinder(p: &FourEightCylinder) -> Result<Shape, ShapeError> {
    let n = count("n", p.n, 2, MAX_COUNT / 2, "must be between 2 and 2^23")?;
    face_budget("n", n, 8 * n as u128 * n as u128)?;
    let h = 2.0 * (PI / (2 * n) as f64).sin();
    let lat = QuadLattice {
        nu: 2 * n,
        nv: 2 * n,
        periodic_u: true,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        let u = i as f64 * PI / n as f64;
        let v = if j == 2 * n { TAU } else { j as f64 * h };
        DVec3::new(u.cos(), u.sin(), v)
    });
    let tris = lat.triangles(|i, j| Diagonals::FourEight.is_right(0, i, j), false);
    Shape::new(pos, &tris)
}

// ----- Polthier's maximum-principle counterexample -----

/// Parameters of [`max_principle_counterexample`].
#[derive(Clone, Debug, PartialEq)]
pub struct MaxPrincipleCounterexample {
    /// The family parameter u > 0; u = 5 is the paper's margin figure.
    pub u: f64,
}

impl Default for MaxPrincipleCounterexample {
    fn default() -> Self {
        MaxPrincipleCounterexample { u: 5.0 }
    }
}

/// The seven vertices of the counterexample with the centre at height `h`, in the paper's order.
fn counterexample_points(u: f64, h: f64) -> Vec<DVec3> {
    vec![
        DVec3::new(-u, 0.0, -u),
        DVec3::new(u, 0.0, -u),
        DVec3::new(-1.0, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(0.0, 0.0, h),
    ]
}

/// The six faces of the counterexample, exactly as listed in Polthier §3.4.
const COUNTEREXAMPLE_FACES: [[u32; 3]; 6] = [
    [0, 6, 2],
    [6, 3, 2],
    [6, 1, 3],
    [0, 4, 6],
    [4, 5, 6],
    [5, 1, 6],
];

/// The height h(u) of the centre vertex of Polthier's counterexample (§3.4): the minimiser of the
/// area over the centre's height.
///
/// The paper gives no closed form. By the symmetries x ↦ −x and y ↦ −y the area gradient at a
/// centre (0, 0, h) is vertical, and the area is a strictly convex function of h (a sum of norms
/// of affine functions), so the z-component of the area gradient (Polthier eq. (3.3)) is
/// increasing in h; h(u) is its zero, found by bracketing and bisection until the bracket
/// cannot be halved in floating point (far below 10⁻¹⁴).
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless u is finite, 0 < u ≤ 10⁶.
pub fn max_principle_centre_height(u: f64) -> Result<f64, ShapeError> {
    let u = positive("u", u)?;
    if u > 1e6 {
        return Err(invalid("u", u, "must be at most 1e6"));
    }
    let mesh = crate::mesh::SurfaceMesh::from_triangles(7, &COUNTEREXAMPLE_FACES)?;
    let centre = crate::mesh::VertexId(6);
    let slope = |h: f64| {
        let pos = Positions::from_vec(counterexample_points(u, h));
        area_gradient(&mesh, &pos)[centre].z // eq. (3.3)
    };
    let mut span = 1.0 + u;
    while !(slope(-span) < 0.0 && slope(span) > 0.0) {
        span *= 2.0;
        if !span.is_finite() {
            return Err(invalid("u", u, "no minimising height was bracketed"));
        }
    }
    let (mut lo, mut hi) = (-span, span);
    // Bisection until the interval cannot be halved in f64 (a few hundred steps at most).
    for _ in 0..2200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if slope(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Polthier's counterexample to the maximum principle and the convex hull property of discrete
/// minimal surfaces (§3.4, with W. Rossman): boundary vertices $(\mp u, 0, -u)$ and
/// $(\pm1, \pm1, 0)$, centre $(0, 0, h(u))$, and the six faces of the paper.
///
/// The centre height h(u) minimises the area ([`max_principle_centre_height`]), so the area
/// gradient vanishes at the only interior vertex. The paper states that the centre lies in the
/// convex hull of its link for u ∈ (0, 2], on its boundary at u = 2, and outside (h(u) > 0, above
/// every boundary vertex) for u > 2. V = 7, E = 12, F = 6; a disk, χ = 1.
///
/// # Errors
/// As [`max_principle_centre_height`].
pub fn max_principle_counterexample(p: &MaxPrincipleCounterexample) -> Result<Shape, ShapeError> {
    let h = max_principle_centre_height(p.u)?;
    Shape::new(counterexample_points(p.u, h), &COUNTEREXAMPLE_FACES)
}
