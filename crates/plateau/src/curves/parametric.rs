//! Curves given by coordinate expressions $c(t) = (x(t), y(t), z(t))$, $t \in [t_0, t_1]$, such
//! as the image of a circle under the Enneper map (Polthier §3.5). Expressions are parsed once
//! by the `exmex` crate (operators `+ - * / ^`, functions such as `sin`, `cos`, `tan`, `exp`,
//! `ln`, `sqrt`, `abs`, `sinh`, `cosh`, constants `PI`/`π`, `TAU`, `E`) and may use `t` and
//! named constants of the curve.

use super::{finite, invalid, CurveError};
use crate::geometry::DVec3;
use exmex::Express;
use std::fmt;

/// A coordinate axis of a parametric curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x coordinate.
    X,
    /// The y coordinate.
    Y,
    /// The z coordinate.
    Z,
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        })
    }
}

/// Where a variable of a compiled expression gets its value.
#[derive(Clone, Debug)]
enum Slot {
    T,
    Const(f64),
}

/// One compiled coordinate expression.
#[derive(Clone, Debug)]
struct Expr {
    source: String,
    /// Boxed: a flat expression keeps its operator tables inline and is large.
    flat: Box<exmex::FlatEx<f64>>,
    /// One slot per variable, in the order `exmex` expects (alphabetical).
    slots: Vec<Slot>,
}

impl Expr {
    fn compile(axis: Axis, source: &str, params: &[(String, f64)]) -> Result<Expr, CurveError> {
        let flat = exmex::parse::<f64>(source).map_err(|e| CurveError::Expression {
            axis,
            expr: source.to_string(),
            message: e.msg().to_string(),
        })?;
        let mut slots = Vec::new();
        for name in flat.var_names() {
            if name == "t" {
                slots.push(Slot::T);
            } else if let Some(v) = param(params, name) {
                slots.push(Slot::Const(v));
            } else {
                return Err(CurveError::UnknownVariable {
                    axis,
                    expr: source.to_string(),
                    name: name.clone(),
                });
            }
        }
        Ok(Expr {
            source: source.to_string(),
            flat: Box::new(flat),
            slots,
        })
    }

    /// The value at t; NaN if evaluation fails.
    fn eval(&self, t: f64) -> f64 {
        let mut vals = [0.0; 8];
        let vals: Vec<f64> = if self.slots.len() <= vals.len() {
            for (v, s) in vals.iter_mut().zip(&self.slots) {
                *v = match s {
                    Slot::T => t,
                    Slot::Const(c) => *c,
                };
            }
            vals[..self.slots.len()].to_vec()
        } else {
            self.slots
                .iter()
                .map(|s| match s {
                    Slot::T => t,
                    Slot::Const(c) => *c,
                })
                .collect()
        };
        self.flat.eval(&vals).unwrap_or(f64::NAN)
    }
}

/// The value of the named constant `name` (the last of that name wins).
fn param(params: &[(String, f64)], name: &str) -> Option<f64> {
    params
        .iter()
        .rev()
        .find(|(k, _)| k == name)
        .map(|(_, v)| *v)
}

/// The value of a constant expression (no `t`) over the named `params`; the message of a parse
/// error, an unknown name or a non-finite value otherwise.
pub(crate) fn constant_value(source: &str, params: &[(String, f64)]) -> Result<f64, String> {
    let flat = exmex::parse::<f64>(source)
        .map_err(|e| format!("\"{source}\" is not an expression: {}", e.msg()))?;
    let values = flat
        .var_names()
        .iter()
        .map(|name| {
            param(params, name).ok_or_else(|| {
                format!(
                    "\"{source}\" uses '{name}', which is not one of the curve's params (an \
                         end of the range is a number or a constant expression: PI, TAU, E and \
                         the params, not t)"
                )
            })
        })
        .collect::<Result<Vec<f64>, String>>()?;
    match flat.eval(&values) {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("\"{source}\" does not evaluate to a finite number")),
    }
}

/// Samples checked for finiteness when a parametric curve is built.
const CHECK_SAMPLES: usize = 256;

/// A curve $c(t) = (x(t), y(t), z(t))$, $t \in [t_0, t_1]$, from three expressions.
///
/// Construction parses each expression once, checks that it uses only `t` and the given named
/// constants, and evaluates the curve at 257 evenly spaced parameters (an error if any value is
/// NaN or infinite). A curve declared closed must return to its start point to within $10^{-9}$
/// times its extent.
#[derive(Clone, Debug)]
pub struct Parametric {
    x: Expr,
    y: Expr,
    z: Expr,
    t0: f64,
    t1: f64,
    closed: bool,
}

impl PartialEq for Parametric {
    fn eq(&self, other: &Self) -> bool {
        self.x.source == other.x.source
            && self.y.source == other.y.source
            && self.z.source == other.z.source
            && self.x.slots.len() == other.x.slots.len()
            && self.t0 == other.t0
            && self.t1 == other.t1
            && self.closed == other.closed
    }
}

impl Parametric {
    /// Builds the curve from the expressions `x`, `y`, `z` in `t` over `[t0, t1]`, with named
    /// constants `params` (e.g. `("R", 0.8)`) usable in the expressions.
    ///
    /// # Errors
    /// [`CurveError::Expression`] for an expression that does not parse,
    /// [`CurveError::UnknownVariable`] for a variable other than `t` and the params,
    /// [`CurveError::InvalidParameter`] unless $t_0 < t_1$ are finite,
    /// [`CurveError::NonFinite`] if a sample is NaN or infinite, and [`CurveError::NotClosed`].
    pub fn new(
        x: &str,
        y: &str,
        z: &str,
        (t0, t1): (f64, f64),
        closed: bool,
        params: &[(String, f64)],
    ) -> Result<Parametric, CurveError> {
        for (k, v) in params {
            if !v.is_finite() {
                return Err(CurveError::InvalidParameter {
                    name: "params",
                    value: format!("{k} = {v}"),
                    reason: "constants must be finite",
                });
            }
        }
        let t0 = finite("t0", t0)?;
        let t1 = finite("t1", t1)?;
        if !(t0 < t1 && (t1 - t0).is_finite()) {
            return Err(invalid("t1", t1, "must be greater than t0"));
        }
        let c = Parametric {
            x: Expr::compile(Axis::X, x, params)?,
            y: Expr::compile(Axis::Y, y, params)?,
            z: Expr::compile(Axis::Z, z, params)?,
            t0,
            t1,
            closed,
        };
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for i in 0..=CHECK_SAMPLES {
            let t = t0 + (t1 - t0) * i as f64 / CHECK_SAMPLES as f64;
            let p = c.try_point(t)?;
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if closed {
            let gap = c.point(t0).distance(c.point(t1));
            let extent = (hi - lo).max_element();
            if gap > 1e-9 * extent.max(1e-300) {
                return Err(CurveError::NotClosed { gap });
            }
        }
        Ok(c)
    }

    /// The expression texts (x, y, z).
    pub fn expressions(&self) -> [&str; 3] {
        [&self.x.source, &self.y.source, &self.z.source]
    }

    /// The parameter interval.
    pub fn domain(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }

    /// Whether the curve is closed.
    pub fn closed(&self) -> bool {
        self.closed
    }

    /// The point c(t), NaN where an expression is undefined.
    pub fn point(&self, t: f64) -> DVec3 {
        DVec3::new(self.x.eval(t), self.y.eval(t), self.z.eval(t))
    }

    /// The point c(t).
    ///
    /// # Errors
    /// [`CurveError::NonFinite`] naming the first coordinate expression that is not finite at t.
    pub fn try_point(&self, t: f64) -> Result<DVec3, CurveError> {
        let mut out = [0.0; 3];
        for (o, (axis, e)) in
            out.iter_mut()
                .zip([(Axis::X, &self.x), (Axis::Y, &self.y), (Axis::Z, &self.z)])
        {
            let v = e.eval(t);
            if !v.is_finite() {
                return Err(CurveError::NonFinite {
                    axis,
                    expr: e.source.clone(),
                    t,
                });
            }
            *o = v;
        }
        Ok(DVec3::from_array(out))
    }

    /// $c'(t)$ by central differences with step $10^{-6}(t_1 - t_0)$ (one-sided at the ends of
    /// an open curve).
    pub fn tangent(&self, t: f64) -> DVec3 {
        let h = 1e-6 * (self.t1 - self.t0);
        let (a, b) = if self.closed {
            (t - h, t + h)
        } else {
            ((t - h).max(self.t0), (t + h).min(self.t1))
        };
        (self.point(b) - self.point(a)) / (b - a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curves::Curve;
    use std::f64::consts::TAU;

    #[test]
    fn parametric_circle_projects_onto_itself() {
        let c = Parametric::new(
            "R*cos(t)",
            "R*sin(t)",
            "0",
            (0.0, TAU),
            true,
            &[("R".into(), 2.0)],
        )
        .unwrap();
        let c = Curve::Parametric(c);
        let (t, d) = c.closest_parameter(DVec3::new(0.0, 3.0, 0.0));
        assert!((t - TAU / 4.0).abs() < 1e-7, "{t}");
        assert!((d - 1.0).abs() < 1e-12);
        assert!((c.tangent(0.0) - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn expression_errors_are_typed() {
        let e = Parametric::new("cos(t", "0", "0", (0.0, 1.0), false, &[]).unwrap_err();
        assert!(
            matches!(&e, CurveError::Expression { axis: Axis::X, expr, .. } if expr == "cos(t")
        );
        let e = Parametric::new("t", "s*t", "0", (0.0, 1.0), false, &[]).unwrap_err();
        assert!(
            matches!(&e, CurveError::UnknownVariable { axis: Axis::Y, name, .. } if name == "s")
        );
        let e = Parametric::new("t", "0", "sqrt(t - 0.5)", (0.0, 1.0), false, &[]).unwrap_err();
        assert!(matches!(&e, CurveError::NonFinite { axis: Axis::Z, t, .. } if *t < 0.5));
        let e = Parametric::new("t", "0", "0", (0.0, 1.0), true, &[]).unwrap_err();
        assert!(matches!(e, CurveError::NotClosed { .. }));
        let c = Parametric::new("1/t", "0", "0", (0.1, 1.0), false, &[]).unwrap();
        assert!(matches!(
            c.try_point(0.0),
            Err(CurveError::NonFinite { .. })
        ));
    }
}
