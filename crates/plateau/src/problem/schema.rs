//! The raw serde schema of a problem file and its validation into a [`Problem`]. Every table
//! denies unknown keys; values that later checks refer to are kept [`Spanned`] so that each error
//! names its line.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::error::{key_path_at, line_col};
use super::*;
use crate::curves::{Circle, Helix, Parametric, Polyline, Segment};
use crate::shapes::{catalog, ParamKind};

type S<T> = Spanned<T>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    name: Option<S<String>>,
    surface: Option<S<RawSurface>>,
    #[serde(default)]
    boundary: Vec<S<RawBoundary>>,
    solver: Option<S<RawSolver>>,
    refinement: Option<S<RawRefinement>>,
    constraint: Option<S<RawConstraint>>,
    output: Option<S<RawOutput>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSurface {
    generator: Option<S<String>>,
    params: Option<S<BTreeMap<String, S<toml::Value>>>>,
    mesh: Option<S<String>>,
    match_tolerance: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBoundary {
    curve: S<RawCurve>,
    condition: Option<S<String>>,
    plane: Option<S<RawPlane>>,
    fit: Option<S<String>>,
    spacing: Option<S<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlane {
    point: S<[f64; 3]>,
    normal: S<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCurve {
    #[serde(rename = "type")]
    kind: S<String>,
    center: Option<S<[f64; 3]>>,
    normal: Option<S<[f64; 3]>>,
    radius: Option<S<f64>>,
    a: Option<S<[f64; 3]>>,
    b: Option<S<[f64; 3]>>,
    points: Option<S<Vec<[f64; 3]>>>,
    closed: Option<S<bool>>,
    axis_point: Option<S<[f64; 3]>>,
    axis: Option<S<[f64; 3]>>,
    pitch: Option<S<f64>>,
    turns: Option<S<f64>>,
    start_angle: Option<S<f64>>,
    x: Option<S<String>>,
    y: Option<S<String>>,
    z: Option<S<String>>,
    t0: Option<S<Bound>>,
    t1: Option<S<Bound>>,
    params: Option<S<BTreeMap<String, f64>>>,
}

/// An end of a parametric curve's range: a number, or a constant expression such as `"TAU"` or
/// `"2*PI*n"` (the curve's `params` and the constants of its coordinate expressions).
#[derive(Deserialize)]
#[serde(untagged)]
enum Bound {
    Number(f64),
    Expression(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    method: Option<S<String>>,
    max_iterations: Option<S<i64>>,
    tolerance: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRefinement {
    levels: Option<S<i64>>,
    delaunay_flips: Option<S<bool>>,
    delaunay_at_convergence: Option<S<bool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstraint {
    volume: Option<S<f64>>,
    reference: Option<S<[f64; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    formats: Option<S<Vec<S<String>>>>,
    html: Option<S<bool>>,
}

/// Validation context: the source text, for spans → lines.
struct Ctx<'a> {
    src: &'a str,
}

impl Ctx<'_> {
    fn line(&self, span: Range<usize>) -> Option<usize> {
        Some(line_col(self.src, span.start).0)
    }

    fn err(&self, key: &str, span: Range<usize>, message: impl Into<String>) -> ProblemError {
        ProblemError::Invalid {
            key_path: key.to_string(),
            line: self.line(span),
            message: message.into(),
        }
    }
}

/// Parses and validates a problem file's text.
pub(super) fn parse(src: &str) -> Result<Problem, ProblemError> {
    let raw: RawProblem = toml::from_str(src).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let (line, column) = line_col(src, span.start);
        ProblemError::Parse {
            line,
            column,
            key_path: key_path_at(src, &span),
            message: e.message().trim().to_string(),
        }
    })?;
    let cx = Ctx { src };
    let surface = match raw.surface {
        Some(s) => s,
        None => {
            return Err(ProblemError::Invalid {
                key_path: "surface".into(),
                line: None,
                message: "missing [surface] table (give a generator or a mesh)".into(),
            })
        }
    };
    let surface_span = surface.span();
    let surface = surface.into_inner();
    let match_tolerance = match surface.match_tolerance {
        Some(t) => {
            let v = *t.get_ref();
            if !(v.is_finite() && v > 0.0) {
                return Err(cx.err(
                    "surface.match_tolerance",
                    t.span(),
                    format!("must be a finite number > 0, got {v}"),
                ));
            }
            v
        }
        None => DEFAULT_MATCH_TOLERANCE,
    };
    let source = match (surface.generator, surface.mesh) {
        (Some(_), Some(m)) => {
            return Err(cx.err(
                "surface.mesh",
                m.span(),
                "give exactly one of surface.generator and surface.mesh, not both",
            ))
        }
        (None, None) => {
            return Err(cx.err(
                "surface",
                surface_span,
                "give exactly one of surface.generator and surface.mesh",
            ))
        }
        (None, Some(m)) => {
            if let Some(p) = &surface.params {
                return Err(cx.err(
                    "surface.params",
                    p.span(),
                    "params apply only to a generator, not to a mesh file",
                ));
            }
            let path = m.get_ref().trim();
            if path.is_empty() {
                return Err(cx.err("surface.mesh", m.span(), "the mesh path is empty"));
            }
            SurfaceSource::Mesh(path.into())
        }
        (Some(g), None) => generator(&cx, g, surface.params)?,
    };

    let mut boundaries = Vec::with_capacity(raw.boundary.len());
    for (i, b) in raw.boundary.into_iter().enumerate() {
        boundaries.push(boundary(&cx, i, b, match_tolerance)?);
    }

    let mut solver = SolverSettings::default();
    let mut method_given = false;
    if let Some(s) = raw.solver {
        let s = s.into_inner();
        if let Some(m) = s.method {
            method_given = true;
            solver.method = Method::from_name(m.get_ref()).ok_or_else(|| {
                cx.err(
                    "solver.method",
                    m.span(),
                    format!(
                        "unknown method '{}' (known: {})",
                        m.get_ref(),
                        Method::NAMES.join(", ")
                    ),
                )
            })?;
        }
        if let Some(n) = s.max_iterations {
            let v = *n.get_ref();
            if v < 1 {
                return Err(cx.err(
                    "solver.max_iterations",
                    n.span(),
                    format!("must be at least 1, got {v}"),
                ));
            }
            solver.max_iterations = usize::try_from(v).unwrap_or(usize::MAX);
        }
        if let Some(t) = s.tolerance {
            let v = *t.get_ref();
            if !(v > 0.0 && v < 1.0) {
                return Err(cx.err(
                    "solver.tolerance",
                    t.span(),
                    format!("must lie in (0, 1), got {v}"),
                ));
            }
            solver.tolerance = v;
        }
    }

    let mut refinement = Refinement::default();
    if let Some(r) = raw.refinement {
        let r = r.into_inner();
        if let Some(l) = r.levels {
            let v = *l.get_ref();
            if !(0..=MAX_REFINEMENT_LEVELS as i64).contains(&v) {
                return Err(cx.err(
                    "refinement.levels",
                    l.span(),
                    format!("must be between 0 and {MAX_REFINEMENT_LEVELS}, got {v}"),
                ));
            }
            refinement.levels = v as u32;
        }
        if let Some(f) = r.delaunay_flips {
            refinement.delaunay_flips = *f.get_ref();
        }
        if let Some(f) = r.delaunay_at_convergence {
            refinement.delaunay_at_convergence = *f.get_ref();
        }
    }

    let mut constraint = Constraint::default();
    if let Some(c) = raw.constraint {
        let c = c.into_inner();
        if let Some(v) = c.volume {
            let x = *v.get_ref();
            if !x.is_finite() {
                return Err(cx.err(
                    "constraint.volume",
                    v.span(),
                    format!("must be a finite number, got {x}"),
                ));
            }
            constraint.volume = Some(x);
        }
        if let Some(r) = c.reference {
            let p = vec3(*r.get_ref());
            if constraint.volume.is_none() {
                return Err(cx.err(
                    "constraint.reference",
                    r.span(),
                    "is the apex of the volume cone: it needs constraint.volume",
                ));
            }
            if !p.is_finite() {
                return Err(cx.err(
                    "constraint.reference",
                    r.span(),
                    format!("must be three finite numbers, got {:?}", r.get_ref()),
                ));
            }
            constraint.reference = p;
        }
    }
    // A volume problem is solved by Newton's method on the Lagrangian unless the file says
    // otherwise (Pinkall–Polthier has no volume constraint).
    if constraint.volume.is_some() && !method_given {
        solver.method = Method::Newton;
    }

    let mut output = OutputSettings::default();
    if let Some(o) = raw.output {
        let o = o.into_inner();
        if let Some(fs) = o.formats {
            output.formats.clear();
            for (i, f) in fs.into_inner().into_iter().enumerate() {
                let fmt = Format::from_extension(f.get_ref()).ok_or_else(|| {
                    cx.err(
                        &format!("output.formats[{i}]"),
                        f.span(),
                        format!(
                            "unknown mesh format '{}' (known: {})",
                            f.get_ref(),
                            Format::ALL.map(|f| f.extension()).join(", ")
                        ),
                    )
                })?;
                if !output.formats.contains(&fmt) {
                    output.formats.push(fmt);
                }
            }
        }
        if let Some(h) = o.html {
            output.html = *h.get_ref();
        }
    }

    Ok(Problem {
        name: raw.name.map(|n| n.into_inner()),
        surface: source,
        match_tolerance,
        boundaries,
        solver,
        refinement,
        constraint,
        output,
    })
}

fn generator(
    cx: &Ctx<'_>,
    g: S<String>,
    params: Option<S<BTreeMap<String, S<toml::Value>>>>,
) -> Result<SurfaceSource, ProblemError> {
    let spec = catalog()
        .iter()
        .find(|s| s.name == g.get_ref().as_str())
        .ok_or_else(|| {
            cx.err(
                "surface.generator",
                g.span(),
                format!(
                    "unknown generator '{}' (known: {})",
                    g.get_ref(),
                    catalog()
                        .iter()
                        .map(|s| s.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
    let mut out = Vec::new();
    for (k, v) in params.map(|p| p.into_inner()).unwrap_or_default() {
        let key = format!("surface.params.{k}");
        let name = k.replace('_', "-");
        let ps = spec.params.iter().find(|p| p.name == name).ok_or_else(|| {
            cx.err(
                &key,
                v.span(),
                format!(
                    "generator '{}' has no parameter '{k}' (its parameters: {})",
                    spec.name,
                    spec.params
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        let text = match (ps.kind, v.get_ref()) {
            (ParamKind::Int, toml::Value::Integer(i)) => Some(i.to_string()),
            (ParamKind::Float, toml::Value::Integer(i)) => Some(i.to_string()),
            (ParamKind::Float, toml::Value::Float(x)) => Some(format!("{x:?}")),
            (ParamKind::Bool, toml::Value::Boolean(b)) => Some(b.to_string()),
            (ParamKind::Choice(names), toml::Value::String(s)) => {
                if names.contains(&s.as_str()) {
                    Some(s.clone())
                } else {
                    return Err(cx.err(
                        &key,
                        v.span(),
                        format!("'{s}' is not one of {}", names.join(", ")),
                    ));
                }
            }
            _ => None,
        };
        let text = text.ok_or_else(|| {
            let want = match ps.kind {
                ParamKind::Int => "an integer".to_string(),
                ParamKind::Float => "a number".to_string(),
                ParamKind::Bool => "true or false".to_string(),
                ParamKind::Choice(n) => format!("a string, one of {}", n.join(", ")),
            };
            cx.err(
                &key,
                v.span(),
                format!("expected {want}, found {}", v.get_ref().type_str()),
            )
        })?;
        out.push((ps.name.to_string(), text));
    }
    Ok(SurfaceSource::Generator {
        name: spec.name.to_string(),
        params: out,
    })
}

fn vec3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

/// A required curve key of the given kind.
fn need<'a, T>(
    cx: &Ctx<'_>,
    base: &str,
    kind: &str,
    span: &Range<usize>,
    name: &str,
    v: &'a Option<S<T>>,
) -> Result<&'a S<T>, ProblemError> {
    v.as_ref().ok_or_else(|| {
        cx.err(
            &format!("{base}.{name}"),
            span.clone(),
            format!("a {kind} curve needs the key '{name}'"),
        )
    })
}

fn boundary(
    cx: &Ctx<'_>,
    i: usize,
    b: S<RawBoundary>,
    match_tolerance: f64,
) -> Result<BoundarySpec, ProblemError> {
    let base = format!("boundary[{i}]");
    let b_span = b.span();
    let b = b.into_inner();
    let curve = curve(cx, &format!("{base}.curve"), b.curve)?;
    let condition = match &b.condition {
        None => "fixed",
        Some(c) => c.get_ref().as_str(),
    };
    let cond_span = b.condition.as_ref().map_or(b_span.clone(), |c| c.span());
    let condition = match condition {
        "fixed" => BoundaryCondition::Fixed,
        "slide" => {
            if curve.as_line().is_none() {
                return Err(cx.err(
                    &format!("{base}.condition"),
                    cond_span,
                    format!(
                        "condition 'slide' moves vertices along a straight line and needs a segment curve, not a {}",
                        curve.kind()
                    ),
                ));
            }
            BoundaryCondition::Slide
        }
        "plane" => {
            let p = b.plane.as_ref().ok_or_else(|| {
                cx.err(
                    &format!("{base}.plane"),
                    cond_span.clone(),
                    "condition 'plane' needs plane = { point = [..], normal = [..] }",
                )
            })?;
            let plane = p.get_ref();
            let point = vec3(*plane.point.get_ref());
            let normal = vec3(*plane.normal.get_ref());
            if !point.is_finite() {
                return Err(cx.err(
                    &format!("{base}.plane.point"),
                    plane.point.span(),
                    "must have finite coordinates",
                ));
            }
            let len = normal.length();
            if !(len.is_finite() && len > 0.0) {
                return Err(cx.err(
                    &format!("{base}.plane.normal"),
                    plane.normal.span(),
                    "must be a finite nonzero vector",
                ));
            }
            let n = normal / len;
            let off = curve
                .sample(64, Spacing::Parameter)
                .iter()
                .map(|q| (*q - point).dot(n).abs())
                .fold(0.0, f64::max);
            if off.is_nan() || off > match_tolerance.max(1e-9 * curve.length()) {
                return Err(cx.err(
                    &format!("{base}.plane"),
                    p.span(),
                    format!("the curve does not lie in the plane (it is {off:e} away)"),
                ));
            }
            BoundaryCondition::Plane { point, normal: n }
        }
        other => {
            return Err(cx.err(
                &format!("{base}.condition"),
                cond_span,
                format!("unknown condition '{other}' (known: fixed, slide, plane)"),
            ))
        }
    };
    if let (Some(p), false) = (
        &b.plane,
        matches!(condition, BoundaryCondition::Plane { .. }),
    ) {
        return Err(cx.err(
            &format!("{base}.plane"),
            p.span(),
            "plane applies only to condition = \"plane\"",
        ));
    }
    let spacing = match &b.spacing {
        None => None,
        Some(s) => Some(Spacing::from_name(s.get_ref()).ok_or_else(|| {
            cx.err(
                &format!("{base}.spacing"),
                s.span(),
                format!(
                    "unknown spacing '{}' (known: {})",
                    s.get_ref(),
                    Spacing::NAMES.join(", ")
                ),
            )
        })?),
    };
    let fit = match b.fit.as_ref().map(|f| (f.get_ref().as_str(), f.span())) {
        None | Some(("match", _)) => {
            if let (Some(s), Some(_)) = (&b.spacing, spacing) {
                return Err(cx.err(
                    &format!("{base}.spacing"),
                    s.span(),
                    "spacing applies only to fit = \"spread\"",
                ));
            }
            Fit::Match
        }
        Some(("spread", span)) => {
            if !curve.closed() {
                return Err(cx.err(
                    &format!("{base}.fit"),
                    span,
                    "fit = \"spread\" lays a whole boundary loop along the curve and needs a closed curve",
                ));
            }
            Fit::Spread(spacing.unwrap_or_default())
        }
        Some((other, span)) => {
            return Err(cx.err(
                &format!("{base}.fit"),
                span,
                format!("unknown fit '{other}' (known: match, spread)"),
            ))
        }
    };
    Ok(BoundarySpec {
        curve,
        condition,
        fit,
    })
}

fn curve(cx: &Ctx<'_>, base: &str, c: S<RawCurve>) -> Result<Curve, ProblemError> {
    let span = c.span();
    let c = c.into_inner();
    let kind = c.kind.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "circle" => &["center", "normal", "radius"],
        "segment" => &["a", "b"],
        "polyline" => &["points", "closed"],
        "helix" => &[
            "axis_point",
            "axis",
            "radius",
            "pitch",
            "turns",
            "start_angle",
        ],
        "parametric" => &["x", "y", "z", "t0", "t1", "closed", "params"],
        other => {
            return Err(cx.err(
                &format!("{base}.type"),
                c.kind.span(),
                format!(
                    "unknown curve type '{other}' (known: circle, segment, polyline, helix, parametric)"
                ),
            ))
        }
    };
    let present: [(&str, Option<Range<usize>>); 19] = [
        ("center", c.center.as_ref().map(|v| v.span())),
        ("normal", c.normal.as_ref().map(|v| v.span())),
        ("radius", c.radius.as_ref().map(|v| v.span())),
        ("a", c.a.as_ref().map(|v| v.span())),
        ("b", c.b.as_ref().map(|v| v.span())),
        ("points", c.points.as_ref().map(|v| v.span())),
        ("closed", c.closed.as_ref().map(|v| v.span())),
        ("axis_point", c.axis_point.as_ref().map(|v| v.span())),
        ("axis", c.axis.as_ref().map(|v| v.span())),
        ("pitch", c.pitch.as_ref().map(|v| v.span())),
        ("turns", c.turns.as_ref().map(|v| v.span())),
        ("start_angle", c.start_angle.as_ref().map(|v| v.span())),
        ("x", c.x.as_ref().map(|v| v.span())),
        ("y", c.y.as_ref().map(|v| v.span())),
        ("z", c.z.as_ref().map(|v| v.span())),
        ("t0", c.t0.as_ref().map(|v| v.span())),
        ("t1", c.t1.as_ref().map(|v| v.span())),
        ("params", c.params.as_ref().map(|v| v.span())),
        ("type", None),
    ];
    for (k, s) in &present {
        if let Some(s) = s {
            if !allowed.contains(k) {
                return Err(cx.err(
                    &format!("{base}.{k}"),
                    s.clone(),
                    format!(
                        "a {kind} curve has no key '{k}' (its keys: type, {})",
                        allowed.join(", ")
                    ),
                ));
            }
        }
    }
    // Curve errors name their parameter; map it back to the key and its line.
    let curve_err = |e: CurveError| {
        let (key, line) = match &e {
            CurveError::InvalidParameter { name, .. } => {
                let s = present
                    .iter()
                    .find(|(k, _)| k == name)
                    .and_then(|(_, s)| s.clone());
                (
                    format!("{base}.{name}"),
                    s.map(|s| line_col(cx.src, s.start).0),
                )
            }
            CurveError::Expression { axis, .. }
            | CurveError::UnknownVariable { axis, .. }
            | CurveError::NonFinite { axis, .. } => {
                let k = axis.to_string();
                let s = present
                    .iter()
                    .find(|(n, _)| *n == k)
                    .and_then(|(_, s)| s.clone());
                (
                    format!("{base}.{k}"),
                    s.map(|s| line_col(cx.src, s.start).0),
                )
            }
            _ => (base.to_string(), Some(line_col(cx.src, span.start).0)),
        };
        ProblemError::Curve {
            key_path: key,
            line,
            source: e,
        }
    };
    let need3 = |name: &str, v: &Option<S<[f64; 3]>>| -> Result<DVec3, ProblemError> {
        Ok(vec3(*need(cx, base, kind, &span, name, v)?.get_ref()))
    };
    let needf = |name: &str, v: &Option<S<f64>>| -> Result<f64, ProblemError> {
        Ok(*need(cx, base, kind, &span, name, v)?.get_ref())
    };
    let closed = c.closed.as_ref().is_some_and(|v| *v.get_ref());
    let curve = match kind {
        "circle" => Curve::Circle(
            Circle::new(
                need3("center", &c.center)?,
                need3("normal", &c.normal)?,
                needf("radius", &c.radius)?,
            )
            .map_err(curve_err)?,
        ),
        "segment" => {
            Curve::Segment(Segment::new(need3("a", &c.a)?, need3("b", &c.b)?).map_err(curve_err)?)
        }
        "polyline" => {
            let pts = need(cx, base, kind, &span, "points", &c.points)?;
            Curve::Polyline(
                Polyline::new(pts.get_ref().iter().copied().map(vec3).collect(), closed)
                    .map_err(curve_err)?,
            )
        }
        "helix" => Curve::Helix(
            Helix::new(
                need3("axis_point", &c.axis_point)?,
                need3("axis", &c.axis)?,
                needf("radius", &c.radius)?,
                needf("pitch", &c.pitch)?,
                needf("turns", &c.turns)?,
                c.start_angle.as_ref().map_or(0.0, |v| *v.get_ref()),
            )
            .map_err(curve_err)?,
        ),
        _ => {
            let x = need(cx, base, kind, &span, "x", &c.x)?;
            let y = need(cx, base, kind, &span, "y", &c.y)?;
            let z = need(cx, base, kind, &span, "z", &c.z)?;
            let params: Vec<(String, f64)> = c
                .params
                .as_ref()
                .map(|p| p.get_ref().iter().map(|(k, v)| (k.clone(), *v)).collect())
                .unwrap_or_default();
            let bound = |name: &str, v: &Option<S<Bound>>| -> Result<f64, ProblemError> {
                let v = need(cx, base, kind, &span, name, v)?;
                match v.get_ref() {
                    Bound::Number(x) => Ok(*x),
                    Bound::Expression(e) => crate::curves::constant_value(e, &params)
                        .map_err(|message| cx.err(&format!("{base}.{name}"), v.span(), message)),
                }
            };
            Curve::Parametric(
                Parametric::new(
                    x.get_ref(),
                    y.get_ref(),
                    z.get_ref(),
                    (bound("t0", &c.t0)?, bound("t1", &c.t1)?),
                    closed,
                    &params,
                )
                .map_err(curve_err)?,
            )
        }
    };
    Ok(curve)
}
