//! Plateau problems as data: the TOML problem-file schema behind `plateau solve [PROBLEM.toml]`,
//! its validation, and the construction of the initial surface with per-vertex boundary
//! conditions. No solving happens here.
//!
//! A problem names an initial surface (a [`shapes`](crate::shapes) generator or a mesh file), the
//! boundary curves Γ with a condition each — fixed, sliding along a straight line, or free on a
//! mirror plane: the boundary conditions of Polthier Definition 47 — and the settings of the
//! minimisation (Algorithm 55 or another method), refinement, an optional volume constraint and
//! the output. The full schema, with a complete example, is in `docs/problem-files.md`.
//!
//! [`Problem::from_toml_str`] parses and validates; every error is a [`ProblemError`] naming the
//! key path (e.g. `boundary[1].curve.radius`, array tables counted from 0) and, where the file
//! gives one, the line. [`Problem::build_initial_surface`] generates or loads the mesh, matches
//! its boundary loops to the curves, projects the boundary vertices onto them and returns the
//! [`Condition`] of every vertex.

mod error;
mod schema;

pub use error::ProblemError;

use std::path::{Path, PathBuf};

use crate::curves::{
    match_loop, project_boundary, spread_loop, BoundaryAssignment, BoundaryVertex, Circle, Curve,
    CurveError, Spacing,
};
use crate::geometry::{subdivide_positions, DVec3, Positions};
use crate::io::Format;
use crate::linalg::Condition;
use crate::mesh::{subdivide, SurfaceMesh};

/// Angular resolution (vertices per circle) of [`Problem::default_catenoid`].
pub const DEFAULT_CATENOID_M: usize = 64;
/// Rows of quads between the two circles of [`Problem::default_catenoid`].
pub const DEFAULT_CATENOID_N: usize = 16;
/// Default distance within which a boundary vertex counts as lying on a curve.
pub const DEFAULT_MATCH_TOLERANCE: f64 = 1e-6;
/// Largest number of uniform refinement levels a problem may ask for (each multiplies the face
/// count by 4).
pub const MAX_REFINEMENT_LEVELS: u32 = 8;

/// Where the initial surface comes from.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SurfaceSource {
    /// A catalog generator ([`crate::shapes::generate`]) with `(parameter, value)` pairs, checked
    /// against the catalog's names and kinds, sorted by name (floats printed in Rust's shortest
    /// round-trip form, e.g. `1.0`).
    Generator {
        /// The catalog name.
        name: String,
        /// Parameter values as text, in the catalog's kebab-case names.
        params: Vec<(String, String)>,
    },
    /// A mesh file, relative to the problem file's directory unless absolute.
    Mesh(PathBuf),
}

/// The condition on the boundary vertices that lie on one curve (Polthier Definition 47).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum BoundaryCondition {
    /// Dirichlet: the vertices stay where they are on the curve.
    Fixed,
    /// The vertices slide along the curve's straight line (segment curves only).
    Slide,
    /// Free boundary on a mirror plane: the vertices move within the plane.
    Plane {
        /// A point of the plane.
        point: DVec3,
        /// Its unit normal.
        normal: DVec3,
    },
}

/// How the initial surface's boundary is brought onto a curve.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Fit {
    /// Every vertex of the loop already lies within the match tolerance of a curve; it is
    /// projected onto the nearest one.
    Match,
    /// A whole boundary loop that matches no `Match` curve is laid out along this closed curve in
    /// its cyclic order ([`spread_loop`]), e.g. a planar disk spanning a space curve.
    Spread(Spacing),
}

/// One `[[boundary]]` table: a curve, its condition and how the mesh is fitted to it.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundarySpec {
    /// The curve.
    pub curve: Curve,
    /// The condition on its vertices.
    pub condition: BoundaryCondition,
    /// How the initial boundary is fitted to it.
    pub fit: Fit,
}

/// The minimisation method a solver should use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Pinkall–Polthier iteration (Polthier Algorithm 55).
    #[default]
    PinkallPolthier,
    /// Newton's method on the area.
    Newton,
    /// Gradient descent on the area.
    GradientDescent,
    /// Nonlinear conjugate gradients on the area.
    Ncg,
    /// Mean curvature flow.
    Mcf,
}

impl Method {
    /// Names in problem files, in the order of the variants.
    pub const NAMES: [&'static str; 5] = [
        "pinkall-polthier",
        "newton",
        "gradient-descent",
        "ncg",
        "mcf",
    ];

    /// The method called `name`, if any.
    pub fn from_name(name: &str) -> Option<Method> {
        Some(match name {
            "pinkall-polthier" => Method::PinkallPolthier,
            "newton" => Method::Newton,
            "gradient-descent" => Method::GradientDescent,
            "ncg" => Method::Ncg,
            "mcf" => Method::Mcf,
            _ => return None,
        })
    }

    /// The name in problem files.
    pub fn name(self) -> &'static str {
        match self {
            Method::PinkallPolthier => "pinkall-polthier",
            Method::Newton => "newton",
            Method::GradientDescent => "gradient-descent",
            Method::Ncg => "ncg",
            Method::Mcf => "mcf",
        }
    }
}

/// `[solver]`: method and stopping rule.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// The method (default Pinkall–Polthier).
    pub method: Method,
    /// Iteration limit, ≥ 1 (default 1000).
    pub max_iterations: usize,
    /// Stop when the area-gradient norm relative to its initial value is below this, in (0, 1)
    /// (default 1e-10).
    pub tolerance: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            method: Method::PinkallPolthier,
            max_iterations: 1000,
            tolerance: 1e-10,
        }
    }
}

/// `[refinement]`: the coarse-to-fine schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Refinement {
    /// Uniform 1-to-4 refinements after the first solve, 0..=[`MAX_REFINEMENT_LEVELS`]
    /// (default 0).
    pub levels: u32,
    /// Whether to restore the Delaunay property by edge flips between levels (default true).
    pub delaunay_flips: bool,
    /// Whether to flip and solve on when a level converges on a non-Delaunay connectivity
    /// (default false; see `MinimalSettings::delaunay_at_convergence`).
    pub delaunay_at_convergence: bool,
}

impl Default for Refinement {
    fn default() -> Self {
        Refinement {
            levels: 0,
            delaunay_flips: true,
            delaunay_at_convergence: false,
        }
    }
}

/// `[constraint]`: side conditions of the minimisation.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Constraint {
    /// Prescribed oriented volume (a constant-mean-curvature problem), if any: the volume of
    /// the cone over `reference`, $\operatorname{vol}_c = \tfrac16\sum_T\langle p - c,
    /// (q - c)\times(r - c)\rangle$ ([`CmcProblem`](crate::minimal::CmcProblem)). For a closed
    /// surface it is the enclosed volume, positive when the faces are oriented outwards; for a
    /// surface with boundary it depends on `reference`, and either sign is meaningful.
    pub volume: Option<f64>,
    /// The apex c of the volume cone (default the origin).
    pub reference: DVec3,
}

/// `[output]`: what a solve writes.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputSettings {
    /// Mesh formats of the result, without duplicates (default OBJ).
    pub formats: Vec<Format>,
    /// Whether to write an HTML viewer page (default false).
    pub html: bool,
}

impl Default for OutputSettings {
    fn default() -> Self {
        OutputSettings {
            formats: vec![Format::Obj],
            html: false,
        }
    }
}

/// A validated Plateau problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Optional name.
    pub name: Option<String>,
    /// The initial surface.
    pub surface: SurfaceSource,
    /// Distance within which a boundary vertex lies on a curve (`surface.match_tolerance`).
    pub match_tolerance: f64,
    /// The boundary curves, in file order.
    pub boundaries: Vec<BoundarySpec>,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Refinement schedule.
    pub refinement: Refinement,
    /// Constraints.
    pub constraint: Constraint,
    /// Output settings.
    pub output: OutputSettings,
}

/// The initial surface of a problem with its boundary placed on the curves.
#[derive(Clone, Debug)]
pub struct InitialSurface {
    /// Connectivity.
    pub mesh: SurfaceMesh,
    /// Positions, boundary vertices on their curves.
    pub positions: Positions,
    /// The condition of every vertex, indexed by vertex: interior vertices are
    /// [`Condition::Free`].
    pub conditions: Vec<Condition>,
    /// Which curve and parameter every boundary vertex has, one entry per boundary loop.
    pub assignments: Vec<BoundaryAssignment>,
}

impl Problem {
    /// Parses and validates a problem file's text.
    ///
    /// # Errors
    /// [`ProblemError::Parse`] for invalid TOML, unknown keys, wrong types and missing keys (with
    /// line, column and key path); [`ProblemError::Invalid`] and [`ProblemError::Curve`] for
    /// values out of range or inconsistent with each other.
    pub fn from_toml_str(src: &str) -> Result<Problem, ProblemError> {
        schema::parse(src)
    }

    /// Reads and validates a problem file.
    ///
    /// # Errors
    /// [`ProblemError::Read`] if the file cannot be read, else as [`Problem::from_toml_str`].
    pub fn from_file(path: &Path) -> Result<Problem, ProblemError> {
        let src = std::fs::read_to_string(path).map_err(|source| ProblemError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Problem::from_toml_str(&src)
    }

    /// The built-in problem: the catenoid spanning two coaxial unit circles at z = ±0.5
    /// (Polthier Fig. 3.3), starting from the cylinder between them with
    /// [`DEFAULT_CATENOID_M`] × [`DEFAULT_CATENOID_N`] quads, both circles fixed.
    pub fn default_catenoid() -> Problem {
        let circle = |z: f64| BoundarySpec {
            curve: Curve::Circle(
                Circle::new(DVec3::new(0.0, 0.0, z), DVec3::Z, 1.0)
                    .expect("the default circles are valid"),
            ),
            condition: BoundaryCondition::Fixed,
            fit: Fit::Match,
        };
        Problem {
            name: Some("catenoid".into()),
            surface: SurfaceSource::Generator {
                name: "cylinder".into(),
                params: vec![
                    ("m".into(), DEFAULT_CATENOID_M.to_string()),
                    ("n".into(), DEFAULT_CATENOID_N.to_string()),
                    ("radius".into(), "1.0".into()),
                    ("z0".into(), "-0.5".into()),
                    ("z1".into(), "0.5".into()),
                ],
            },
            match_tolerance: DEFAULT_MATCH_TOLERANCE,
            boundaries: vec![circle(-0.5), circle(0.5)],
            solver: SolverSettings::default(),
            refinement: Refinement::default(),
            constraint: Constraint::default(),
            output: OutputSettings::default(),
        }
    }

    /// The curves of the `[[boundary]]` tables, in file order.
    pub fn curves(&self) -> Vec<Curve> {
        self.boundaries.iter().map(|b| b.curve.clone()).collect()
    }

    /// The initial mesh, its positions with the boundary on the curves, and the [`Condition`] of
    /// every vertex; `base_dir` resolves a relative `surface.mesh` path. See
    /// [`Problem::initial_surface`].
    ///
    /// # Errors
    /// As [`Problem::initial_surface`].
    pub fn build_initial_surface(
        &self,
        base_dir: &Path,
    ) -> Result<(SurfaceMesh, Positions, Vec<Condition>), ProblemError> {
        let s = self.initial_surface(base_dir)?;
        Ok((s.mesh, s.positions, s.conditions))
    }

    /// Generates or loads the initial surface, matches each boundary loop to the curves (every
    /// vertex within the match tolerance of a `Match` curve; a loop matching none is laid along
    /// a `Spread` curve instead, the nearest by centroid), projects the boundary vertices onto
    /// their curves, and sets the conditions: interior vertices `Free`, `fixed` →
    /// [`Condition::Fixed`] at the projected position, `slide` → [`Condition::OnLine`] along the
    /// segment, `plane` → [`Condition::InPlane`]. A vertex within tolerance of several curves (a
    /// corner) keeps their common condition if they agree, else it is fixed.
    ///
    /// # Errors
    /// [`ProblemError::Shape`] or [`ProblemError::Mesh`] if the surface cannot be made;
    /// [`ProblemError::Boundary`] with [`CurveError::Unmatched`] (loop index and distance) for a
    /// loop that matches no curve; [`ProblemError::Invalid`] for a curve that no boundary vertex
    /// lies on, or a `spread` curve left without a loop.
    pub fn initial_surface(&self, base_dir: &Path) -> Result<InitialSurface, ProblemError> {
        let (mesh, mut positions) = self.load_surface(base_dir)?;
        let curves = self.curves();
        let tol = self.match_tolerance;
        let match_idx: Vec<usize> = (0..curves.len())
            .filter(|&i| self.boundaries[i].fit == Fit::Match)
            .collect();
        let match_curves: Vec<Curve> = match_idx.iter().map(|&i| curves[i].clone()).collect();
        let loops = mesh.boundary_loops();
        let mut assignments = Vec::with_capacity(loops.len());
        let mut unmatched: Vec<(usize, CurveError)> = Vec::new();
        for (li, lp) in loops.iter().enumerate() {
            match match_loop(&mesh, &positions, lp, li, &match_curves, tol) {
                Ok(mut a) => {
                    for bv in &mut a.vertices {
                        bv.curve = match_idx[bv.curve];
                        for o in &mut bv.others {
                            *o = match_idx[*o];
                        }
                    }
                    assignments.push(a);
                }
                Err(e) => unmatched.push((li, e)),
            }
        }
        // Spread curves take the loops that matched nothing, nearest centroid first.
        for (ci, b) in self.boundaries.iter().enumerate() {
            let Fit::Spread(spacing) = b.fit else {
                continue;
            };
            let cc = centroid(&b.curve.sample(256, Spacing::Parameter));
            let pick = unmatched
                .iter()
                .enumerate()
                .map(|(k, (li, _))| {
                    let pts: Vec<DVec3> = loops[*li]
                        .vertices(&mesh)
                        .iter()
                        .map(|&v| positions[v])
                        .collect();
                    (k, centroid(&pts).distance(cc))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let Some((k, _)) = pick else {
                return Err(ProblemError::Invalid {
                    key_path: format!("boundary[{ci}].fit"),
                    line: None,
                    message: "fit = \"spread\" but every boundary loop already lies on a curve"
                        .into(),
                });
            };
            let (li, _) = unmatched.remove(k);
            let a = spread_loop(&mesh, &positions, &loops[li], li, ci, &b.curve, spacing)
                .map_err(|source| ProblemError::Boundary { source })?;
            assignments.push(a);
        }
        if let Some((_, e)) = unmatched.into_iter().next() {
            return Err(ProblemError::Boundary { source: e });
        }
        assignments.sort_by_key(|a| a.loop_index);
        let mut used = vec![false; curves.len()];
        for bv in assignments.iter().flat_map(|a| &a.vertices) {
            used[bv.curve] = true;
            for &o in &bv.others {
                used[o] = true;
            }
        }
        if let Some(ci) = used.iter().position(|u| !u) {
            return Err(ProblemError::Invalid {
                key_path: format!("boundary[{ci}].curve"),
                line: None,
                message: format!(
                    "no boundary vertex of the initial surface lies within {tol:e} of this {} curve",
                    curves[ci].kind()
                ),
            });
        }
        project_boundary(&mut positions, &curves, &assignments);
        let mut conditions = vec![Condition::Free; mesh.n_vertices()];
        for bv in assignments.iter().flat_map(|a| &a.vertices) {
            let p = positions[bv.vertex];
            let mut c = self.condition_of(bv.curve, p);
            for &o in &bv.others {
                if self.condition_of(o, p) != c {
                    c = Condition::Fixed(p);
                }
            }
            conditions[bv.vertex.idx()] = c;
        }
        Ok(InitialSurface {
            mesh,
            positions,
            conditions,
            assignments,
        })
    }

    /// One uniform 1-to-4 refinement of a surface of this problem ([`subdivide`]) with its
    /// boundary on the true curves: `coarse` gives the connectivity (the initial one, or after
    /// edge flips — they keep the boundary), the positions and the boundary assignment of the
    /// level before. Interior vertices start at edge midpoints. A new vertex on a boundary edge
    /// whose endpoints share a curve takes the midpoint of their curve parameters (across the
    /// seam of a closed curve the shorter way round) and, if that curve's condition is `fixed`,
    /// sits exactly at the curve point there — a circle boundary stays on the circle; under a
    /// `slide` or `plane` condition it starts at the edge midpoint projected onto the line or
    /// plane. Conditions follow the same rules as [`Problem::initial_surface`]. A boundary vertex
    /// of `coarse.mesh` without an assignment — an interior vertex the solver moved onto a
    /// boundary chord ([`open_collapsed_triangles`](crate::minimal::boundary_collapse::open_collapsed_triangles))
    /// — is assigned to the curve shared by its nearest assigned neighbours along the boundary,
    /// at its closest parameter there, and treated like a new vertex: on a `fixed` curve it moves
    /// onto the curve point.
    ///
    /// # Errors
    /// [`ProblemError::Invalid`] (key `refinement.levels`) if the refined mesh is too large or a
    /// boundary edge's endpoints share no curve.
    pub fn refine_surface(
        &self,
        coarse: &InitialSurface,
        positions: &Positions,
    ) -> Result<InitialSurface, ProblemError> {
        let invalid = |message: String| ProblemError::Invalid {
            key_path: "refinement.levels".into(),
            line: None,
            message,
        };
        let mesh = &coarse.mesh;
        let sub = subdivide(mesh).map_err(|e| invalid(e.to_string()))?;
        let mut pos = subdivide_positions(mesh, &sub, positions);
        let curves = self.curves();
        let mut on: Vec<Option<BoundaryVertex>> = vec![None; sub.mesh.n_vertices()];
        for bv in coarse.assignments.iter().flat_map(|a| &a.vertices) {
            on[bv.vertex.idx()] = Some(bv.clone());
        }
        // A boundary vertex without an assignment is one the solver placed on a boundary chord
        // (an opened collapsed triangle, `minimal::boundary_collapse`): it belongs to the curve
        // shared by the nearest assigned vertices before and after it along its loop, and on
        // the refined level it moves onto that curve like the new boundary vertices.
        let mut placed = vec![false; sub.mesh.n_vertices()];
        for lp in mesh.boundary_loops() {
            let vs = lp.vertices(mesh);
            let len = vs.len();
            let nearest = |i: usize, step: usize| {
                (1..len)
                    .map(|k| vs[(i + step * k) % len])
                    .find_map(|u| on[u.idx()].clone())
            };
            let mut found = Vec::new();
            for i in (0..len).filter(|&i| on[vs[i].idx()].is_none()) {
                let (Some(before), Some(after)) = (nearest(i, len - 1), nearest(i, 1)) else {
                    continue;
                };
                let curves_of = |x: &BoundaryVertex| {
                    std::iter::once(x.curve)
                        .chain(x.others.clone())
                        .collect::<Vec<_>>()
                };
                let after = curves_of(&after);
                if let Some(c) = curves_of(&before).into_iter().find(|c| after.contains(c)) {
                    let (parameter, distance) = curves[c].closest_parameter(positions[vs[i]]);
                    found.push(BoundaryVertex {
                        vertex: vs[i],
                        curve: c,
                        parameter,
                        distance,
                        others: Vec::new(),
                    });
                }
            }
            for bv in found {
                let v = bv.vertex.idx();
                placed[v] = true;
                on[v] = Some(bv);
            }
        }
        for e in mesh.edges().filter(|&e| mesh.is_boundary_edge(e)) {
            let [a, b] = mesh.edge_vertices(e);
            let (Some(ba), Some(bb)) = (&on[a.idx()], &on[b.idx()]) else {
                return Err(invalid(format!(
                    "boundary edge ({}, {}) has an endpoint on no curve",
                    a.0, b.0
                )));
            };
            let member = |x: &BoundaryVertex, c: usize| x.curve == c || x.others.contains(&c);
            let Some(c) = std::iter::once(ba.curve)
                .chain(ba.others.iter().copied())
                .find(|&c| member(bb, c))
            else {
                return Err(invalid(format!(
                    "the endpoints of boundary edge ({}, {}) lie on no common curve",
                    a.0, b.0
                )));
            };
            let param = |x: &BoundaryVertex| {
                if x.curve == c {
                    x.parameter
                } else {
                    curves[c].closest_parameter(positions[x.vertex]).0
                }
            };
            let (ta, mut tb) = (param(ba), param(bb));
            if curves[c].closed() {
                let (t0, t1) = curves[c].domain();
                let period = t1 - t0;
                if tb - ta > 0.5 * period {
                    tb -= period;
                } else if ta - tb > 0.5 * period {
                    tb += period;
                }
            }
            let t = 0.5 * (ta + tb);
            let v = sub.edge_vertex[e];
            if self.boundaries[c].condition == BoundaryCondition::Fixed {
                let p = curves[c].point(t);
                if p.is_finite() {
                    pos[v] = p;
                }
            }
            on[v.idx()] = Some(BoundaryVertex {
                vertex: v,
                curve: c,
                parameter: t,
                distance: 0.0,
                others: Vec::new(),
            });
        }
        let assignments: Vec<BoundaryAssignment> = sub
            .mesh
            .boundary_loops()
            .iter()
            .enumerate()
            .map(|(loop_index, lp)| BoundaryAssignment {
                loop_index,
                vertices: lp
                    .vertices(&sub.mesh)
                    .iter()
                    .filter_map(|v| on[v.idx()].clone())
                    .collect(),
            })
            .collect();
        let mut conditions = vec![Condition::Free; sub.mesh.n_vertices()];
        for bv in assignments.iter().flat_map(|a| &a.vertices) {
            let v = bv.vertex;
            let c = match coarse.conditions.get(v.idx()) {
                Some(c) if !placed[v.idx()] => *c,
                _ if placed[v.idx()]
                    && self.boundaries[bv.curve].condition == BoundaryCondition::Fixed =>
                {
                    let p = curves[bv.curve].point(bv.parameter);
                    if p.is_finite() {
                        pos[v] = p;
                    }
                    Condition::Fixed(pos[v])
                }
                _ => {
                    let c = self.condition_of(bv.curve, pos[v]);
                    pos[v] = crate::minimal::project_onto(&c, pos[v]);
                    c
                }
            };
            conditions[v.idx()] = c;
        }
        Ok(InitialSurface {
            mesh: sub.mesh,
            positions: pos,
            conditions,
            assignments,
        })
    }

    fn condition_of(&self, curve: usize, p: DVec3) -> Condition {
        let b = &self.boundaries[curve];
        match &b.condition {
            BoundaryCondition::Fixed => Condition::Fixed(p),
            BoundaryCondition::Slide => match b.curve.as_line() {
                Some((point, direction)) => Condition::OnLine { point, direction },
                None => Condition::Fixed(p),
            },
            BoundaryCondition::Plane { point, normal } => Condition::InPlane {
                point: *point,
                normal: *normal,
            },
        }
    }

    fn load_surface(&self, base_dir: &Path) -> Result<(SurfaceMesh, Positions), ProblemError> {
        match &self.surface {
            SurfaceSource::Generator { name, params } => {
                let s = crate::shapes::generate(name, params).map_err(|source| {
                    let key_path = match &source {
                        crate::shapes::ShapeError::InvalidParameter { name, .. }
                        | crate::shapes::ShapeError::ParseValue { name, .. } => {
                            format!("surface.params.{name}")
                        }
                        _ => "surface.generator".to_string(),
                    };
                    ProblemError::Shape { key_path, source }
                })?;
                Ok((s.mesh, s.positions))
            }
            SurfaceSource::Mesh(path) => {
                let path = if path.is_absolute() {
                    path.clone()
                } else {
                    base_dir.join(path)
                };
                let m =
                    crate::io::load(&path, None).map_err(|source| ProblemError::Mesh { source })?;
                Ok((m.mesh, m.positions))
            }
        }
    }
}

fn centroid(pts: &[DVec3]) -> DVec3 {
    let finite: Vec<DVec3> = pts.iter().copied().filter(|p| p.is_finite()).collect();
    if finite.is_empty() {
        DVec3::ZERO
    } else {
        finite.iter().sum::<DVec3>() / finite.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_catenoid_builds() {
        let p = Problem::default_catenoid();
        let (mesh, pos, cond) = p.build_initial_surface(Path::new(".")).unwrap();
        assert_eq!(
            mesh.n_vertices(),
            DEFAULT_CATENOID_M * (DEFAULT_CATENOID_N + 1)
        );
        let fixed = cond
            .iter()
            .filter(|c| matches!(c, Condition::Fixed(_)))
            .count();
        assert_eq!(fixed, 2 * DEFAULT_CATENOID_M);
        for v in mesh.vertices() {
            if let Condition::Fixed(x) = cond[v.idx()] {
                assert_eq!(x, pos[v]);
                assert!((x.z.abs() - 0.5).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn a_volume_problem_defaults_to_newton_unless_the_file_names_a_method() {
        let base = "[surface]\nmesh = \"cube.obj\"\n[constraint]\nvolume = 1.0\n";
        let p = Problem::from_toml_str(base).unwrap();
        assert_eq!(p.solver.method, Method::Newton);
        let ncg = format!("{base}[solver]\nmethod = \"ncg\"\n");
        assert_eq!(
            Problem::from_toml_str(&ncg).unwrap().solver.method,
            Method::Ncg
        );
        let plain = "[surface]\nmesh = \"cube.obj\"\n";
        assert_eq!(
            Problem::from_toml_str(plain).unwrap().solver.method,
            Method::PinkallPolthier
        );
    }
}
