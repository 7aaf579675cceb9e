//! Explicit discrete minimal surfaces: the discrete catenoids of Polthier Theorem 63 (with the
//! special family of Corollary 64) and the discrete helicoids of Polthier Theorem 66, both joint
//! with W. Rossman. Their area gradient (Polthier eq. (3.3), (3.10)) vanishes at every interior
//! vertex up to round-off, which makes them exact fixtures for the minimal-surface code.

use super::lattice::{Diagonals, QuadLattice};
use super::{
    count, face_budget, finite, invalid, positive, Shape, ShapeError, MAX_COUNT, MAX_FACES,
};
use crate::geometry::DVec3;
use std::f64::consts::{PI, TAU};

// ----- Theorem 63: discrete catenoid -----

/// Parameters of [`discrete_catenoid`]: the discrete catenoid C(θ, δ, r, z₀) of Polthier
/// Theorem 63 with θ = 2π/k.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteCatenoid {
    /// Order k ≥ 3 of the dihedral symmetry: there are k meridians, θ = 2π/k.
    pub k: usize,
    /// Vertical spacing δ > 0 of the vertices along a meridian.
    pub delta: f64,
    /// Waist radius r > 0 of the interpolated cosh curve.
    pub r: f64,
    /// Height z₀ of the lowest vertex row.
    pub z0: f64,
    /// Rows of trapezoids n ≥ 1: vertices $z_j = z_0 + j\delta$ for $j = 0..n$.
    pub rows: usize,
    /// How each planar trapezoid is split (item 4 of the theorem: any choice stays minimal).
    pub diagonals: Diagonals,
    /// Seed for [`Diagonals::Random`].
    pub seed: u64,
}

impl Default for DiscreteCatenoid {
    /// k = 12 meridians, δ = 0.25, r = 1, six rows symmetric about z = 0.
    fn default() -> Self {
        DiscreteCatenoid {
            k: 12,
            delta: 0.25,
            r: 1.0,
            z0: -0.75,
            rows: 6,
            diagonals: Diagonals::Right,
            seed: 0,
        }
    }
}

impl DiscreteCatenoid {
    /// The scale $a = \frac{r}{\delta}\operatorname{arccosh}\!\big(1 + \frac{\delta^2}{r^2(1+\cos\theta)}\big)$
    /// of Theorem 63 item 2, so the meridian is $x(z) = r\cosh(az/r)$.
    ///
    /// Computed with $1 + \cos\theta = 2\cos^2(\theta/2)$ to keep precision for large k.
    /// Non-finite or meaningless for parameters [`discrete_catenoid`] would reject.
    pub fn a(&self) -> f64 {
        let theta = TAU / self.k as f64;
        let one_plus_cos = 2.0 * (0.5 * theta).cos().powi(2);
        let arg = self.delta * self.delta / (self.r * self.r * one_plus_cos);
        // arccosh(1 + t) = ln(1 + t + sqrt(t (2 + t))), accurate for small t.
        let acosh1p = (arg + (arg * (2.0 + arg)).sqrt()).ln_1p();
        self.r / self.delta * acosh1p
    }

    /// The member C₁(θ, z₀) of Corollary 64 with k meridians: r = 1 and δ chosen by
    /// [`corollary64_delta`] so that a = 1, i.e. the vertices lie on the smooth catenoid
    /// x = cosh z. The corollary's symmetric choice z₀ = 0 refers to the complete surface; a finite
    /// patch is symmetric under z ↦ −z when its rows are centred, z₀ = −nδ/2.
    ///
    /// # Errors
    /// As [`corollary64_delta`].
    pub fn corollary64(k: usize, z0: f64, rows: usize) -> Result<Self, ShapeError> {
        Ok(DiscreteCatenoid {
            k,
            delta: corollary64_delta(k)?,
            r: 1.0,
            z0,
            rows,
            diagonals: Diagonals::Right,
            seed: 0,
        })
    }
}

/// The vertical spacing δ > 0 of Polthier Corollary 64: the unique positive root of
/// $1 + \cos\theta + \delta^2 = (1 + \cos\theta)\cosh\delta$ with θ = 2π/k, for which the discrete
/// catenoid with r = 1 has a = 1 and interpolates the smooth catenoid x = cosh z.
///
/// With $c = 1 + \cos\theta = 2\cos^2(\theta/2) < 2$ the equation reads
/// $\sinh(\delta/2)/(\delta/2) = \sqrt{2/c} = 1/\cos(\theta/2)$, whose left side increases from 1;
/// it is solved by bisection to full precision.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] if k < 3 or k > 2²⁴.
pub fn corollary64_delta(k: usize) -> Result<f64, ShapeError> {
    let k = count("k", k, 3, MAX_COUNT, "must be between 3 and 2^24")?;
    let target = 1.0 / (PI / k as f64).cos();
    let f = |x: f64| if x == 0.0 { 1.0 } else { x.sinh() / x } - target;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while f(hi) < 0.0 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo + hi) // δ = 2x
}

/// The discrete minimal catenoid C(θ, δ, r, z₀) of Polthier Theorem 63: k planar meridians at
/// angles lθ, θ = 2π/k, with vertices
/// $(x_j\cos l\theta,\ x_j\sin l\theta,\ z_j)$, $z_j = z_0 + j\delta$, $x_j = r\cosh(a z_j/r)$,
/// $a = \frac{r}{\delta}\operatorname{arccosh}\big(1 + \frac{\delta^2}{r^2(1+\cos\theta)}\big)$,
/// for $l = 0..k-1$, $j = 0..n$.
///
/// Consecutive meridians bound planar isosceles trapezoids, each split by one diagonal per
/// `diagonals`; the area gradient (3.10) vanishes at every interior vertex for every choice.
/// $V = k(n+1)$, $E = k(3n+1)$, $F = 2kn$; χ = 0, two boundary loops, outward normals; vertex
/// `(l, j)` has index `j k + l`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless k ∈ [3, 2²⁴], δ > 0, r > 0, z₀ finite, n ≥ 1 and every
/// vertex is finite.
pub fn discrete_catenoid(p: &DiscreteCatenoid) -> Result<Shape, ShapeError> {
    let k = count("k", p.k, 3, MAX_COUNT, "must be between 3 and 2^24")?;
    let delta = positive("delta", p.delta)?;
    let r = positive("r", p.r)?;
    let z0 = finite("z0", p.z0)?;
    let n = count("rows", p.rows, 1, MAX_COUNT, "must be between 1 and 2^24")?;
    face_budget("rows", n, 2 * k as u128 * n as u128)?;
    let a = p.a();
    if !(a.is_finite() && a > 0.0) {
        return Err(invalid(
            "delta",
            delta,
            "the scale a of Theorem 63 is not finite",
        ));
    }
    let theta = TAU / k as f64;
    let z = |j: usize| z0 + j as f64 * delta; // item 3
    let x = |j: usize| r * (a * z(j) / r).cosh(); // item 2
    for j in [0, n] {
        if !(z(j).is_finite() && x(j).is_finite()) {
            return Err(invalid("rows", n, "the meridian leaves the finite range"));
        }
    }
    if x(0).min(x(n)) <= 0.0 {
        return Err(invalid("r", r, "the meridian radius underflows to zero"));
    }
    let lat = QuadLattice {
        nu: k,
        nv: n,
        periodic_u: true,
        periodic_v: false,
    };
    let pos = lat.positions(|l, j| {
        let phi = l as f64 * theta;
        DVec3::new(x(j) * phi.cos(), x(j) * phi.sin(), z(j))
    });
    let tris = lat.triangles(|l, j| p.diagonals.is_right(p.seed, l, j), false);
    Shape::new(pos, &tris)
}

// ----- Theorem 66: discrete helicoid -----

/// Parameters of [`discrete_helicoid`]: a patch $i \in [i_0, i_1]$, $j \in [j_0, j_1]$ of the
/// discrete helicoid of Polthier Theorem 66.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteHelicoid {
    /// Angle θ ∈ (0, π/2) between consecutive horizontal lines of edges.
    pub theta: f64,
    /// Homothety factor r ≠ 0: the vertical distance between consecutive horizontal edge lines.
    pub r: f64,
    /// Horizontal spacing parameter δ ≠ 0.
    pub delta: f64,
    /// Offset x₀ of the vertices from the z-axis (x₀ = 0 puts the axis in the edge set).
    pub x0: f64,
    /// Lowest index i (height i r).
    pub i0: i64,
    /// Highest index i, > i0.
    pub i1: i64,
    /// Lowest index j (radial).
    pub j0: i64,
    /// Highest index j, > j0.
    pub j1: i64,
    /// Whether the centres of the planar quadrilaterals are the vertices with i + j odd (default:
    /// even).
    pub odd_centres: bool,
}

impl Default for DiscreteHelicoid {
    fn default() -> Self {
        DiscreteHelicoid {
            theta: 0.5,
            r: 0.25,
            delta: 0.25,
            x0: 0.0,
            i0: -6,
            i1: 6,
            j0: -4,
            j1: 4,
            odd_centres: false,
        }
    }
}

/// The discrete minimal helicoid of Polthier Theorem 66: vertices
/// $P(i, j) = \frac{r\sinh(x_0 + j\delta)}{\sin\theta}(\cos i\theta, \sin i\theta, 0) + (0, 0, ir)$
/// for $i \in [i_0, i_1]$, $j \in [j_0, j_1]$.
///
/// Connectivity (Polthier Figure 3.5) is the 4–8 pattern of the (i, j) lattice: every vertex c =
/// (i, j) with i + j of the centre parity is the centre of the planar quadrilateral
/// (i, j−1), (i+1, j), (i, j+1), (i−1, j), split into the four triangles around c. Equivalently,
/// each unit lattice square is split by the diagonal joining its two non-centre corners. Centres
/// have valence 4, the other interior vertices valence 8; the edges (i, j)–(i, j±1) are horizontal
/// (height ir). Along the boundary of the index rectangle the quadrilaterals are cut in half.
///
/// $V = (n_i+1)(n_j+1)$, $E = n_i(n_j+1) + n_j(n_i+1) + n_i n_j$, $F = 2 n_i n_j$ with
/// $n_i = i_1 - i_0$, $n_j = j_1 - j_0$; a disk, χ = 1. Vertex (i, j) has index
/// $(i - i_0) + (j - j_0)(n_i + 1)$.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless 0 < θ < π/2, r and δ are finite and nonzero, x₀ is
/// finite, the index ranges are increasing, and every vertex is finite.
pub fn discrete_helicoid(p: &DiscreteHelicoid) -> Result<Shape, ShapeError> {
    let theta = finite("theta", p.theta)?;
    if !(theta > 0.0 && theta < 0.5 * PI) {
        return Err(invalid("theta", theta, "must lie in (0, pi/2)"));
    }
    let r = finite("r", p.r)?;
    if r == 0.0 {
        return Err(invalid("r", r, "must be nonzero"));
    }
    let delta = finite("delta", p.delta)?;
    if delta == 0.0 {
        return Err(invalid(
            "delta",
            delta,
            "must be nonzero (all rows would coincide)",
        ));
    }
    let x0 = finite("x0", p.x0)?;
    let span = |name: &'static str, lo: i64, hi: i64| -> Result<usize, ShapeError> {
        let d = hi as i128 - lo as i128;
        if d >= 1 && d <= MAX_COUNT as i128 {
            Ok(d as usize)
        } else {
            Err(invalid(
                name,
                hi,
                "must exceed the lower index by 1 to 2^24",
            ))
        }
    };
    let ni = span("i1", p.i0, p.i1)?;
    let nj = span("j1", p.j0, p.j1)?;
    if 2 * ni as u128 * nj as u128 > MAX_FACES as u128 {
        return Err(invalid(
            "j1",
            p.j1,
            "the mesh would exceed MAX_FACES = 2^25 triangles",
        ));
    }
    let rho = |j: usize| r * (x0 + (p.j0 + j as i64) as f64 * delta).sinh() / theta.sin();
    let height = |i: usize| (p.i0 + i as i64) as f64 * r;
    for (i, j) in [(0, 0), (ni, nj)] {
        if !(rho(j).is_finite() && height(i).is_finite()) {
            return Err(invalid("j1", p.j1, "the vertices leave the finite range"));
        }
    }
    let lat = QuadLattice {
        nu: ni,
        nv: nj,
        periodic_u: false,
        periodic_v: false,
    };
    let pos = lat.positions(|i, j| {
        let phi = (p.i0 + i as i64) as f64 * theta;
        DVec3::new(rho(j) * phi.cos(), rho(j) * phi.sin(), height(i))
    });
    let centre_parity = i64::from(p.odd_centres);
    // A square whose lower-left corner is a centre takes the diagonal between its two other
    // corners ("\"); otherwise its lower-left and upper-right corners are the non-centres ("/").
    let tris = lat.triangles(
        |i, j| (p.i0 + i as i64 + p.j0 + j as i64).rem_euclid(2) != centre_parity,
        false,
    );
    Shape::new(pos, &tris)
}
