//! Boundary curves of a Plateau problem as real curves $c: [t_0, t_1] \to \mathbb R^3$, so that
//! boundary vertices can be placed on (and, after refinement, re-projected onto) the true curve
//! rather than on the polygon through the initial vertices. These are the prescribed boundary
//! curves Γ of Polthier §3.4–3.5 (Definition 47 and the Plateau problem solved by Algorithm 55).
//!
//! A curve is a [`Curve`]: an enum over the concrete kinds [`Circle`], [`Segment`],
//! [`Polyline`], [`Helix`] and [`Parametric`] (coordinates given as expressions in `t`). An enum
//! rather than a trait object, because problems store lists of mixed curves, clone and compare
//! them, and must ask which kind a curve is (a sliding boundary needs a straight segment). Every
//! kind offers the same operations: [`Curve::point`], [`Curve::tangent`], [`Curve::domain`],
//! [`Curve::closed`], the projection [`Curve::closest_parameter`] (in closed form for circles,
//! segments and polylines, by sampling and golden-section refinement otherwise), and sampling
//! evenly in parameter or in arc length ([`Curve::parameters`]).
//!
//! [`matching`] assigns the boundary vertices of a mesh to curves and moves them onto them.
//!
//! Constructors validate their input (finite numbers, positive radii, nonzero directions,
//! well-formed expressions) and return [`CurveError`]; no curve operation panics.

use crate::geometry::DVec3;
use std::f64::consts::TAU;

pub mod matching;
mod parametric;

pub use matching::{
    match_boundary, match_loop, project_boundary, spread_loop, BoundaryAssignment, BoundaryVertex,
};
pub(crate) use parametric::constant_value;
pub use parametric::{Axis, Parametric};

/// An error building a curve or matching a mesh boundary to curves.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CurveError {
    /// A curve parameter is out of range.
    #[error("invalid curve parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as in a problem file.
        name: &'static str,
        /// Its value, printed.
        value: String,
        /// The allowed range.
        reason: &'static str,
    },
    /// A coordinate expression of a parametric curve does not parse.
    #[error("cannot parse the {axis} expression '{expr}': {message}")]
    Expression {
        /// Which coordinate.
        axis: Axis,
        /// The expression text.
        expr: String,
        /// The parser's message.
        message: String,
    },
    /// A coordinate expression uses a variable that is neither `t` nor a given constant.
    #[error("the {axis} expression '{expr}' uses the unknown variable '{name}' (only t and the curve's params are defined)")]
    UnknownVariable {
        /// Which coordinate.
        axis: Axis,
        /// The expression text.
        expr: String,
        /// The unknown variable.
        name: String,
    },
    /// A coordinate expression evaluates to NaN or ±∞.
    #[error("the {axis} expression '{expr}' is not finite at t = {t}")]
    NonFinite {
        /// Which coordinate.
        axis: Axis,
        /// The expression text.
        expr: String,
        /// The parameter where it fails.
        t: f64,
    },
    /// A curve said to be closed has distinct end points.
    #[error("the curve is declared closed but its end points are {gap} apart")]
    NotClosed {
        /// Distance between $c(t_0)$ and $c(t_1)$.
        gap: f64,
    },
    /// A boundary loop has a vertex farther than the tolerance from every curve.
    #[error("boundary loop {loop_index} matches no curve: its vertex {vertex} is {distance:e} from the nearest curve (tolerance {tolerance:e})")]
    Unmatched {
        /// Index of the loop in [`SurfaceMesh::boundary_loops`](crate::mesh::SurfaceMesh::boundary_loops).
        loop_index: usize,
        /// The vertex farthest from the curves (its index).
        vertex: usize,
        /// Its distance to the nearest curve (∞ if there are no curves).
        distance: f64,
        /// The matching tolerance.
        tolerance: f64,
    },
    /// A loop cannot be spread over an open curve, or is too short.
    #[error("cannot spread boundary loop {loop_index} over the curve: {reason}")]
    Spread {
        /// The loop.
        loop_index: usize,
        /// Why.
        reason: &'static str,
    },
}

/// How sample parameters are spaced along a curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Spacing {
    /// Evenly in the curve parameter t.
    #[default]
    Parameter,
    /// Evenly in arc length (approximated on a fine chord polygon).
    ArcLength,
}

impl Spacing {
    /// The names used in problem files.
    pub const NAMES: [&'static str; 2] = ["parameter", "arc-length"];

    /// The spacing called `name`, if any.
    pub fn from_name(name: &str) -> Option<Spacing> {
        match name {
            "parameter" => Some(Spacing::Parameter),
            "arc-length" => Some(Spacing::ArcLength),
            _ => None,
        }
    }
}

// ----- validation helpers -----

fn invalid(name: &'static str, value: impl std::fmt::Display, reason: &'static str) -> CurveError {
    CurveError::InvalidParameter {
        name,
        value: value.to_string(),
        reason,
    }
}

fn finite_vec(name: &'static str, v: DVec3) -> Result<DVec3, CurveError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(name, v, "must have finite coordinates"))
    }
}

fn unit_vec(name: &'static str, v: DVec3) -> Result<DVec3, CurveError> {
    let v = finite_vec(name, v)?;
    let n = v.length();
    if n > 0.0 && n.is_finite() && (v / n).is_finite() {
        Ok(v / n)
    } else {
        Err(invalid(name, v, "must be a nonzero vector"))
    }
}

fn positive(name: &'static str, x: f64) -> Result<f64, CurveError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(invalid(name, x, "must be a finite number > 0"))
    }
}

fn finite(name: &'static str, x: f64) -> Result<f64, CurveError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(invalid(name, x, "must be a finite number"))
    }
}

/// A right-handed orthonormal frame (u, v) of the plane orthogonal to the unit vector `w`, chosen
/// so that `w = e_z` gives `u = e_x`, `v = e_y`.
fn plane_frame(w: DVec3) -> (DVec3, DVec3) {
    let seed = if w.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = (seed - w * w.dot(seed)).normalize();
    (u, w.cross(u))
}

// ----- circle -----

/// The circle $c(t) = center + r(\cos t\,u + \sin t\,v)$, $t \in [0, 2\pi]$, in the plane
/// through `center` with unit normal $w = u \times v$.
///
/// The frame is fixed by the normal: for $w = e_z$, $u = e_x$ and $v = e_y$, so the circle runs
/// counterclockwise seen from $+w$ and starts on the x-axis side.
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    center: DVec3,
    normal: DVec3,
    radius: f64,
    u: DVec3,
    v: DVec3,
}

impl Circle {
    /// The circle of radius `radius` about `center` with normal `normal` (any nonzero length).
    ///
    /// # Errors
    /// [`CurveError::InvalidParameter`] for a non-finite centre, a zero or non-finite normal, or a
    /// radius that is not finite and > 0.
    pub fn new(center: DVec3, normal: DVec3, radius: f64) -> Result<Circle, CurveError> {
        let center = finite_vec("center", center)?;
        let normal = unit_vec("normal", normal)?;
        let radius = positive("radius", radius)?;
        let (u, v) = plane_frame(normal);
        Ok(Circle {
            center,
            normal,
            radius,
            u,
            v,
        })
    }

    /// The centre.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The unit normal.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    fn point(&self, t: f64) -> DVec3 {
        self.center + self.radius * (t.cos() * self.u + t.sin() * self.v)
    }

    fn tangent(&self, t: f64) -> DVec3 {
        self.radius * (-t.sin() * self.u + t.cos() * self.v)
    }

    /// Closed form: the angle of the projection of `p` into the circle's plane; a point on the
    /// axis is equidistant from every point and gets t = 0.
    fn closest_parameter(&self, p: DVec3) -> (f64, f64) {
        let d = p - self.center;
        let h = d.dot(self.normal);
        let (a, b) = (d.dot(self.u), d.dot(self.v));
        let rho = a.hypot(b);
        let t = if rho > 0.0 {
            b.atan2(a).rem_euclid(TAU)
        } else {
            0.0
        };
        (t, h.hypot(rho - self.radius))
    }
}

// ----- segment -----

/// The straight segment $c(t) = a + t(b - a)$, $t \in [0, 1]$.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    a: DVec3,
    b: DVec3,
}

impl Segment {
    /// The segment from `a` to `b`.
    ///
    /// # Errors
    /// [`CurveError::InvalidParameter`] for non-finite or coincident end points.
    pub fn new(a: DVec3, b: DVec3) -> Result<Segment, CurveError> {
        let a = finite_vec("a", a)?;
        let b = finite_vec("b", b)?;
        unit_vec("b", b - a).map_err(|_| invalid("b", b, "must differ from a"))?;
        Ok(Segment { a, b })
    }

    /// The start point.
    pub fn a(&self) -> DVec3 {
        self.a
    }

    /// The end point.
    pub fn b(&self) -> DVec3 {
        self.b
    }

    fn point(&self, t: f64) -> DVec3 {
        self.a + t * (self.b - self.a)
    }

    fn closest_parameter(&self, p: DVec3) -> (f64, f64) {
        let (t, d) = closest_on_segment(self.a, self.b, p);
        (t, d)
    }
}

/// Parameter in [0, 1] and distance of the point of segment ab closest to p.
fn closest_on_segment(a: DVec3, b: DVec3, p: DVec3) -> (f64, f64) {
    let e = b - a;
    let ee = e.length_squared();
    let t = if ee > 0.0 {
        ((p - a).dot(e) / ee).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t, (a + t * e).distance(p))
}

// ----- polyline -----

/// A polygon through `points`; $t \in [0, k]$ for k segments, segment i covering $[i, i+1]$
/// linearly. A closed polyline has a last segment back to the first point.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    points: Vec<DVec3>,
    closed: bool,
}

impl Polyline {
    /// The polyline through `points`, closed back to the first point if `closed`.
    ///
    /// # Errors
    /// [`CurveError::InvalidParameter`] for fewer than two points (three if closed), non-finite
    /// points, or two consecutive equal points.
    pub fn new(points: Vec<DVec3>, closed: bool) -> Result<Polyline, CurveError> {
        let min = if closed { 3 } else { 2 };
        if points.len() < min {
            return Err(invalid(
                "points",
                points.len(),
                "needs at least two points (three if closed)",
            ));
        }
        for &p in &points {
            finite_vec("points", p)?;
        }
        let pl = Polyline { points, closed };
        for i in 0..pl.n_segments() {
            let (a, b) = pl.segment(i);
            if a == b {
                return Err(invalid("points", a, "consecutive points must differ"));
            }
        }
        Ok(pl)
    }

    /// The corner points.
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    fn n_segments(&self) -> usize {
        if self.closed {
            self.points.len()
        } else {
            self.points.len() - 1
        }
    }

    fn segment(&self, i: usize) -> (DVec3, DVec3) {
        let n = self.points.len();
        (self.points[i % n], self.points[(i + 1) % n])
    }

    /// Segment index and local parameter of t, clamped to the domain.
    fn locate(&self, t: f64) -> (usize, f64) {
        let k = self.n_segments();
        let t = if t.is_finite() {
            t.clamp(0.0, k as f64)
        } else {
            0.0
        };
        let i = (t.floor() as usize).min(k - 1);
        (i, t - i as f64)
    }

    fn point(&self, t: f64) -> DVec3 {
        let (i, s) = self.locate(t);
        let (a, b) = self.segment(i);
        a + s * (b - a)
    }

    fn tangent(&self, t: f64) -> DVec3 {
        let (i, _) = self.locate(t);
        let (a, b) = self.segment(i);
        b - a
    }

    fn closest_parameter(&self, p: DVec3) -> (f64, f64) {
        let mut best = (0.0, f64::INFINITY);
        for i in 0..self.n_segments() {
            let (a, b) = self.segment(i);
            let (s, d) = closest_on_segment(a, b, p);
            if d < best.1 {
                best = (i as f64 + s, d);
            }
        }
        best
    }
}

// ----- helix -----

/// The circular helix about the axis through `a` with unit direction w,
/// $c(\theta) = a + r(\cos(\theta + \varphi_0)\,u + \sin(\theta + \varphi_0)\,v) + \tfrac{p\,\theta}{2\pi}\,w$
/// for $\theta \in [0, 2\pi\,turns]$, where (u, v) is the frame of [`Circle`] (for $w = e_z$:
/// $u = e_x$, $v = e_y$).
///
/// p is the pitch, the rise per turn; p > 0 is right-handed about w, p < 0 left-handed.
#[derive(Clone, Debug, PartialEq)]
pub struct Helix {
    axis_point: DVec3,
    axis: DVec3,
    radius: f64,
    pitch: f64,
    turns: f64,
    start_angle: f64,
    u: DVec3,
    v: DVec3,
}

impl Helix {
    /// The helix about the axis through `axis_point` with direction `axis`.
    ///
    /// # Errors
    /// [`CurveError::InvalidParameter`] for non-finite values, a zero axis, a non-positive
    /// radius, a number of turns outside (0, 10⁴], or a zero pitch.
    pub fn new(
        axis_point: DVec3,
        axis: DVec3,
        radius: f64,
        pitch: f64,
        turns: f64,
        start_angle: f64,
    ) -> Result<Helix, CurveError> {
        let axis_point = finite_vec("axis_point", axis_point)?;
        let axis = unit_vec("axis", axis)?;
        let radius = positive("radius", radius)?;
        let pitch = finite("pitch", pitch)?;
        if pitch == 0.0 {
            return Err(invalid("pitch", pitch, "must be nonzero (use a circle)"));
        }
        let turns = positive("turns", turns)?;
        if turns > 1e4 {
            return Err(invalid("turns", turns, "must be at most 1e4"));
        }
        let start_angle = finite("start_angle", start_angle)?;
        let (u, v) = plane_frame(axis);
        Ok(Helix {
            axis_point,
            axis,
            radius,
            pitch,
            turns,
            start_angle,
            u,
            v,
        })
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The unit axis direction.
    pub fn axis(&self) -> DVec3 {
        self.axis
    }

    /// The rise per turn.
    pub fn pitch(&self) -> f64 {
        self.pitch
    }

    fn point(&self, t: f64) -> DVec3 {
        let phi = t + self.start_angle;
        self.axis_point
            + self.radius * (phi.cos() * self.u + phi.sin() * self.v)
            + (self.pitch * t / TAU) * self.axis
    }

    fn tangent(&self, t: f64) -> DVec3 {
        let phi = t + self.start_angle;
        self.radius * (-phi.sin() * self.u + phi.cos() * self.v) + (self.pitch / TAU) * self.axis
    }
}

// ----- the curve enum -----

/// A boundary curve $c: [t_0, t_1] \to \mathbb R^3$ of one of the supported kinds.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Curve {
    /// A circle.
    Circle(Circle),
    /// A straight segment.
    Segment(Segment),
    /// A polygon, open or closed.
    Polyline(Polyline),
    /// A circular helix.
    Helix(Helix),
    /// Coordinates given as expressions in t.
    Parametric(Parametric),
}

/// Samples of a parametric curve used by the numerical projection.
const PROJECTION_SAMPLES: usize = 512;

impl Curve {
    /// The kind's name as in a problem file (`circle`, `segment`, `polyline`, `helix`,
    /// `parametric`).
    pub fn kind(&self) -> &'static str {
        match self {
            Curve::Circle(_) => "circle",
            Curve::Segment(_) => "segment",
            Curve::Polyline(_) => "polyline",
            Curve::Helix(_) => "helix",
            Curve::Parametric(_) => "parametric",
        }
    }

    /// The parameter interval $[t_0, t_1]$.
    pub fn domain(&self) -> (f64, f64) {
        match self {
            Curve::Circle(_) => (0.0, TAU),
            Curve::Segment(_) => (0.0, 1.0),
            Curve::Polyline(p) => (0.0, p.n_segments() as f64),
            Curve::Helix(h) => (0.0, TAU * h.turns),
            Curve::Parametric(p) => p.domain(),
        }
    }

    /// Whether $c(t_0) = c(t_1)$ and the parameter is periodic.
    pub fn closed(&self) -> bool {
        match self {
            Curve::Circle(_) => true,
            Curve::Segment(_) | Curve::Helix(_) => false,
            Curve::Polyline(p) => p.closed,
            Curve::Parametric(p) => p.closed(),
        }
    }

    /// The point $c(t)$. Parameters outside the domain extend analytic curves and are clamped for
    /// polylines. A parametric curve can be NaN at a parameter its construction did not sample;
    /// [`Curve::try_point`] reports that as an error.
    pub fn point(&self, t: f64) -> DVec3 {
        match self {
            Curve::Circle(c) => c.point(t),
            Curve::Segment(s) => s.point(t),
            Curve::Polyline(p) => p.point(t),
            Curve::Helix(h) => h.point(t),
            Curve::Parametric(p) => p.point(t),
        }
    }

    /// The point $c(t)$, or an error if it is not finite.
    ///
    /// # Errors
    /// [`CurveError::NonFinite`] (parametric curves) or [`CurveError::InvalidParameter`] for a
    /// non-finite `t`.
    pub fn try_point(&self, t: f64) -> Result<DVec3, CurveError> {
        finite("t", t)?;
        match self {
            Curve::Parametric(p) => p.try_point(t),
            _ => Ok(self.point(t)),
        }
    }

    /// The derivative $c'(t)$ (not normalised): exact for the analytic kinds, the segment
    /// direction on a polyline, a central difference for parametric curves.
    pub fn tangent(&self, t: f64) -> DVec3 {
        match self {
            Curve::Circle(c) => c.tangent(t),
            Curve::Segment(s) => s.b - s.a,
            Curve::Polyline(p) => p.tangent(t),
            Curve::Helix(h) => h.tangent(t),
            Curve::Parametric(p) => p.tangent(t),
        }
    }

    /// The parameter $t^*$ of the point of the curve closest to `p`, and the distance
    /// $|c(t^*) - p|$.
    ///
    /// Closed form for circles, segments and polylines. Helices and parametric curves are sampled
    /// (64 samples per helix turn, 512 for parametric curves) and the best sample's bracket is
    /// refined by golden-section search on $|c(t) - p|^2$, which finds the global minimum whenever
    /// the sampling resolves the curve's features.
    pub fn closest_parameter(&self, p: DVec3) -> (f64, f64) {
        match self {
            Curve::Circle(c) => c.closest_parameter(p),
            Curve::Segment(s) => s.closest_parameter(p),
            Curve::Polyline(l) => l.closest_parameter(p),
            Curve::Helix(h) => {
                let n = ((64.0 * h.turns).ceil() as usize).clamp(64, 1 << 20);
                self.closest_sampled(p, n)
            }
            Curve::Parametric(_) => self.closest_sampled(p, PROJECTION_SAMPLES),
        }
    }

    fn closest_sampled(&self, p: DVec3, n: usize) -> (f64, f64) {
        let (t0, t1) = self.domain();
        let dt = (t1 - t0) / n as f64;
        let dist2 = |t: f64| {
            let d = (self.point(t) - p).length_squared();
            if d.is_nan() {
                f64::INFINITY
            } else {
                d
            }
        };
        let mut best = (t0, f64::INFINITY);
        for i in 0..=n {
            let t = t0 + i as f64 * dt;
            let d = dist2(t);
            if d < best.1 {
                best = (t, d);
            }
        }
        // Golden-section search on the two sample intervals around the best sample.
        let closed = self.closed();
        let (mut lo, mut hi) = (best.0 - dt, best.0 + dt);
        if !closed {
            lo = lo.max(t0);
            hi = hi.min(t1);
        }
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = hi - g * (hi - lo);
        let mut x2 = lo + g * (hi - lo);
        let (mut f1, mut f2) = (dist2(x1), dist2(x2));
        for _ in 0..200 {
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()).max(1.0) {
                break;
            }
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = dist2(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = dist2(x2);
            }
        }
        let (t, d) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
        let (mut t, d) = if d <= best.1 { (t, d) } else { best };
        if closed {
            t = t0 + (t - t0).rem_euclid(t1 - t0);
        }
        (t, d.sqrt())
    }

    /// `n` parameters spaced by `spacing`: for a closed curve $t_0 + i (t_1 - t_0)/n$, i < n (the
    /// end point is the start point); for an open curve n ≥ 2 values from $t_0$ to $t_1$
    /// inclusive. Arc length is measured on a chord polygon of at least 1024 segments.
    pub fn parameters(&self, n: usize, spacing: Spacing) -> Vec<f64> {
        let (t0, t1) = self.domain();
        let closed = self.closed();
        let steps = if closed {
            n
        } else {
            n.saturating_sub(1).max(1)
        };
        let count = if closed { n } else { n.max(2) };
        let even: Vec<f64> = (0..count)
            .map(|i| t0 + (t1 - t0) * i as f64 / steps as f64)
            .collect();
        if spacing == Spacing::Parameter || n == 0 {
            return even;
        }
        let fine = (64 * n).max(1024);
        let ts: Vec<f64> = (0..=fine)
            .map(|i| t0 + (t1 - t0) * i as f64 / fine as f64)
            .collect();
        let mut s = vec![0.0; fine + 1];
        for i in 1..=fine {
            let d = self.point(ts[i]).distance(self.point(ts[i - 1]));
            s[i] = s[i - 1] + if d.is_finite() { d } else { 0.0 };
        }
        let total = s[fine];
        if total <= 0.0 {
            return even;
        }
        let mut out = Vec::with_capacity(count);
        let mut j = 0;
        for i in 0..count {
            let target = total * i as f64 / steps as f64;
            while j + 1 < fine && s[j + 1] < target {
                j += 1;
            }
            let span = s[j + 1] - s[j];
            let f = if span > 0.0 {
                ((target - s[j]) / span).clamp(0.0, 1.0)
            } else {
                0.0
            };
            out.push(ts[j] + f * (ts[j + 1] - ts[j]));
        }
        out
    }

    /// The points at [`Curve::parameters`]`(n, spacing)`.
    pub fn sample(&self, n: usize, spacing: Spacing) -> Vec<DVec3> {
        self.parameters(n, spacing)
            .into_iter()
            .map(|t| self.point(t))
            .collect()
    }

    /// The length, exact for circles, segments and polylines, else the length of a chord polygon
    /// of 4096 segments.
    pub fn length(&self) -> f64 {
        match self {
            Curve::Circle(c) => TAU * c.radius,
            Curve::Segment(s) => s.a.distance(s.b),
            Curve::Polyline(p) => (0..p.n_segments())
                .map(|i| {
                    let (a, b) = p.segment(i);
                    a.distance(b)
                })
                .sum(),
            _ => {
                let pts = self.sample(4097, Spacing::Parameter);
                pts.windows(2).map(|w| w[0].distance(w[1])).sum()
            }
        }
    }

    /// The supporting line (a point and a direction) if the curve is a straight segment.
    pub fn as_line(&self) -> Option<(DVec3, DVec3)> {
        match self {
            Curve::Segment(s) => Some((s.a, s.b - s.a)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_projection_is_exact() {
        let c = Curve::Circle(Circle::new(DVec3::new(1.0, 2.0, 3.0), DVec3::Z, 2.0).unwrap());
        for k in 0..16 {
            let t = TAU * k as f64 / 16.0;
            let p = c.point(t) + DVec3::new(0.0, 0.0, 0.5);
            let (s, d) = c.closest_parameter(p);
            assert!(
                (s - t).abs() < 1e-12 || (s - t).abs() > TAU - 1e-12,
                "{s} vs {t}"
            );
            assert!((d - 0.5).abs() < 1e-14);
        }
        // Frame: e_z normal gives u = e_x.
        assert!((c.point(0.0) - DVec3::new(3.0, 2.0, 3.0)).length() < 1e-15);
    }

    #[test]
    fn helix_points_lie_on_the_helix() {
        let h = Helix::new(DVec3::ZERO, DVec3::Z, 1.5, 2.0, 2.0, 0.3).unwrap();
        let c = Curve::Helix(h);
        let (t0, t1) = c.domain();
        for k in 0..=40 {
            let t = t0 + (t1 - t0) * k as f64 / 40.0;
            let p = c.point(t);
            assert!((p.truncate().length() - 1.5).abs() < 1e-14);
            assert!((p.z - 2.0 * t / TAU).abs() < 1e-14);
            let (s, d) = c.closest_parameter(p);
            assert!(d < 1e-9, "distance {d} at t = {t}");
            assert!((s - t).abs() < 1e-6, "{s} vs {t}");
        }
        let t = 1.0;
        let fd = (c.point(t + 1e-6) - c.point(t - 1e-6)) / 2e-6;
        assert!((fd - c.tangent(t)).length() < 1e-8);
    }

    #[test]
    fn arc_length_spacing_is_even() {
        let pl = Curve::Polyline(
            Polyline::new(
                vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 3.0, 0.0)],
                false,
            )
            .unwrap(),
        );
        let pts = pl.sample(5, Spacing::ArcLength);
        for w in pts.windows(2) {
            assert!((w[0].distance(w[1]) - 1.0).abs() < 1e-9);
        }
        let ts = pl.parameters(3, Spacing::Parameter);
        assert_eq!(ts, vec![0.0, 1.0, 2.0]);
    }

    #[test]
    fn constructors_reject_bad_input() {
        assert!(Circle::new(DVec3::ZERO, DVec3::ZERO, 1.0).is_err());
        assert!(Circle::new(DVec3::ZERO, DVec3::Z, -1.0).is_err());
        assert!(Circle::new(DVec3::ZERO, DVec3::Z, f64::NAN).is_err());
        assert!(Segment::new(DVec3::X, DVec3::X).is_err());
        assert!(Polyline::new(vec![DVec3::X, DVec3::Y], true).is_err());
        assert!(Helix::new(DVec3::ZERO, DVec3::Z, 1.0, 0.0, 1.0, 0.0).is_err());
    }
}
