//! Opening boundary triangles whose interior vertex the minimisation has pressed onto their
//! boundary edge.
//!
//! Minimising area can push an interior vertex v onto a boundary edge $b_1 b_2$ of its triangle
//! $(b_1, b_2, v)$: the triangle's area tends to zero, its angle at v to π, and no edge flip
//! removes it, since a boundary edge has no second triangle to flip with. Newton then converges
//! onto the sliver, or its system stays indefinite at every damping
//! ([`StopReason::Indefinite`](super::StopReason::Indefinite)). The discrete surface the
//! minimisation is heading for has v *on* the boundary polygon. [`open_collapsed_triangles`]
//! makes that explicit: it removes the triangle, so v becomes a boundary vertex between $b_1$ and
//! $b_2$, placed on the chord $b_1 b_2$ under the boundary condition of its neighbours (fixed on
//! the chord between two fixed vertices). The boundary polygon is the same point set as before,
//! with one more vertex on it, so the Plateau problem (Definition 47) is unchanged; its solution is
//! now sought on a connectivity that can represent it.
//!
//! [`solve_minimal`](super::solve_minimal) opens such triangles (with `delaunay_flips`) when a
//! level ends on them and when Newton crawls towards them, and continues the level on the opened
//! connectivity; `benches/results/2026-12-20-boundary-collapse.md` has the measurements.

use super::pinkall_polthier::{project_onto, MinimalProblem};
use super::MinimalError;
use crate::geometry::{self, Positions};
use crate::linalg::Condition;
use crate::mesh::{FaceId, SurfaceMesh, VertexId};

/// A boundary triangle whose angle at its interior vertex is at least this (radians, 175°) has
/// collapsed onto its boundary edge: both of its other angles are below 5°, the sliver angle of
/// the solver's flip rule.
pub const COLLAPSED_APEX_ANGLE: f64 = 175.0 * std::f64::consts::PI / 180.0;

/// A triangle opened by [`open_collapsed_triangles`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenedTriangle {
    /// The triangle, in the mesh it was found in.
    pub face: FaceId,
    /// The end points of its boundary edge.
    pub edge: [VertexId; 2],
    /// Its interior vertex, now on the boundary between them.
    pub apex: VertexId,
    /// Its angle at the apex before opening (radians).
    pub apex_angle: f64,
}

/// The condition of a vertex `at` a point of the boundary edge between vertices with conditions
/// `a` and `b` (a vertex [`refine_midpoints`](super::refine_midpoints) inserts, or an opened
/// apex): fixed there between two fixed vertices; the other end's line or plane next to a fixed
/// one (a corner); their common one if they agree; fixed there otherwise.
pub(crate) fn edge_condition(a: Condition, b: Condition, at: geometry::DVec3) -> Condition {
    match (a, b) {
        (Condition::Fixed(_), Condition::Fixed(_)) => Condition::Fixed(at),
        (Condition::Fixed(_), c) | (c, Condition::Fixed(_)) => c,
        (a, b) if a == b => a,
        _ => Condition::Fixed(at),
    }
}

/// The collapsed boundary triangles of the surface (`mesh`, `pos`, `conditions`) that
/// [`open_collapsed_triangles`] opens: a triangle with exactly one boundary edge, an interior third
/// vertex that is not fixed, and an angle there of at least [`COLLAPSED_APEX_ANGLE`]; at most one
/// per apex, in face order.
pub fn collapsed_triangles(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
) -> Vec<OpenedTriangle> {
    let mut found = Vec::new();
    let mut apex_used = vec![false; mesh.n_vertices()];
    for f in mesh.faces() {
        let edges = mesh.face_edges(f);
        let mut boundary = edges.iter().filter(|&&e| mesh.is_boundary_edge(e));
        let (Some(&e), None) = (boundary.next(), boundary.next()) else {
            continue;
        };
        let corners = mesh.face_vertices(f);
        let ends = mesh.edge_vertices(e);
        // The corner opposite the boundary edge.
        let Some(k) = (0..3).find(|&k| !ends.contains(&corners[k])) else {
            continue;
        };
        let apex = corners[k];
        if mesh.is_boundary_vertex(apex)
            || apex_used[apex.idx()]
            || matches!(conditions[apex.idx()], Condition::Fixed(_))
        {
            continue;
        }
        let c = corners.map(|v| pos[v]);
        let angle = geometry::angle_at(c[(k + 1) % 3], c[(k + 2) % 3], c[k]);
        // (False for a NaN angle of a degenerate triangle, which is left to the solver's error.)
        if angle >= COLLAPSED_APEX_ANGLE {
            apex_used[apex.idx()] = true;
            found.push(OpenedTriangle {
                face: f,
                edge: [corners[(k + 1) % 3], corners[(k + 2) % 3]],
                apex,
                apex_angle: angle,
            });
        }
    }
    found
}

/// The problem with every collapsed boundary triangle of the surface (`mesh`, `pos`,
/// `conditions`) opened — a triangle with exactly one boundary edge, an interior third vertex
/// that is not fixed, and an angle there of at least [`COLLAPSED_APEX_ANGLE`] — together with the
/// triangles opened; `None` if there is none. Vertex ids are kept; the apex moves onto the
/// chord (its closest point there) and takes the condition of the edge, as a vertex inserted by
/// refinement would. At most one triangle per apex is opened (a second one would make the apex a
/// bow tie).
///
/// # Errors
/// [`MinimalError::Flip`] if the remaining triangles are not a surface (cannot happen for the
/// triangles chosen here, which keep every vertex's star a fan), or as [`MinimalProblem::new`].
pub fn open_collapsed_triangles(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
) -> Result<Option<(MinimalProblem, Vec<OpenedTriangle>)>, MinimalError> {
    let opened = collapsed_triangles(mesh, pos, conditions);
    if opened.is_empty() {
        return Ok(None);
    }
    Ok(Some((
        open_triangles(mesh, pos, conditions, &opened)?,
        opened,
    )))
}

/// The problem with the triangles `opened` (some of [`collapsed_triangles`]) opened, as
/// [`open_collapsed_triangles`] opens them.
///
/// # Errors
/// As [`open_collapsed_triangles`].
pub fn open_triangles(
    mesh: &SurfaceMesh,
    pos: &Positions,
    conditions: &[Condition],
    opened: &[OpenedTriangle],
) -> Result<MinimalProblem, MinimalError> {
    let removed: std::collections::HashSet<FaceId> = opened.iter().map(|o| o.face).collect();
    let mut positions = pos.clone();
    let mut conds = conditions.to_vec();
    for o in opened {
        let [a, b] = o.edge.map(|v| pos[v]);
        let d = b - a;
        let t = ((pos[o.apex] - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        let on_chord = a + t * d;
        let c = edge_condition(
            conditions[o.edge[0].idx()],
            conditions[o.edge[1].idx()],
            on_chord,
        );
        positions[o.apex] = project_onto(&c, on_chord);
        conds[o.apex.idx()] = c;
    }
    let triangles: Vec<[u32; 3]> = mesh
        .faces()
        .filter(|f| !removed.contains(f))
        .map(|f| mesh.face_vertices(f).map(|v| v.0))
        .collect();
    let opened_mesh = SurfaceMesh::from_triangles(mesh.n_vertices(), &triangles)
        .map_err(|e| MinimalError::Flip(format!("opening a collapsed boundary triangle: {e}")))?;
    MinimalProblem::new(opened_mesh, positions, conds)
}

/// The conditions on `mesh`, a connectivity the solver reached from `problem_mesh` (same
/// vertices) by edge flips and [`open_collapsed_triangles`], given the problem's `conditions`:
/// a vertex interior in `problem_mesh` but on the boundary of `mesh` is the apex of an opened
/// triangle and gets the condition the opening gave it, from the nearest original boundary
/// vertices before and after it along its boundary loop, at its position in `pos`. Other
/// vertices keep theirs. For resuming a run from a checkpoint written after an opening.
pub fn conditions_after_opening(
    problem_mesh: &SurfaceMesh,
    conditions: &[Condition],
    mesh: &SurfaceMesh,
    pos: &Positions,
) -> Vec<Condition> {
    let mut out = conditions.to_vec();
    let opened = |v: VertexId| mesh.is_boundary_vertex(v) && !problem_mesh.is_boundary_vertex(v);
    for lp in mesh.boundary_loops() {
        let vs = lp.vertices(mesh);
        let len = vs.len();
        for (i, &v) in vs.iter().enumerate() {
            if !opened(v) {
                continue;
            }
            let nearest = |step: usize| {
                (1..len)
                    .map(|k| vs[(i + step * k) % len])
                    .find(|&u| !opened(u))
            };
            out[v.idx()] = match (nearest(len - 1), nearest(1)) {
                (Some(a), Some(b)) => {
                    edge_condition(conditions[a.idx()], conditions[b.idx()], pos[v])
                }
                _ => Condition::Fixed(pos[v]),
            };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::DVec3;

    /// A unit square split at an interior vertex c into four triangles, with c at height `h`
    /// above the bottom edge (0,0)–(1,0).
    fn square(h: f64) -> (SurfaceMesh, Positions, Vec<Condition>) {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.4, h, 0.0),
        ];
        let mesh =
            SurfaceMesh::from_triangles(5, &[[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]).unwrap();
        let conds = (0..5)
            .map(|i| {
                if i < 4 {
                    Condition::Fixed(p[i])
                } else {
                    Condition::Free
                }
            })
            .collect();
        (mesh, p.into_iter().collect(), conds)
    }

    /// Sliding on the line of the square's bottom edge.
    fn x_axis() -> Condition {
        Condition::OnLine {
            point: DVec3::ZERO,
            direction: DVec3::X,
        }
    }

    #[test]
    fn a_vertex_pressed_onto_a_boundary_edge_joins_the_boundary_on_the_chord() {
        // Angle at c: π − atan(h/0.4) − atan(h/0.6) ≈ π − 4.2e-3 for h = 1e-3, above 175°.
        let (mesh, pos, conds) = square(1e-3);
        let (p, opened) = open_collapsed_triangles(&mesh, &pos, &conds)
            .unwrap()
            .expect("the bottom triangle has collapsed");
        assert_eq!(opened.len(), 1);
        assert_eq!(opened[0].apex, VertexId(4));
        let expected = std::f64::consts::PI - (1e-3f64 / 0.4).atan() - (1e-3f64 / 0.6).atan();
        assert!((opened[0].apex_angle - expected).abs() < 1e-12);
        assert_eq!(p.mesh.n_faces(), 3);
        assert!(p.mesh.is_boundary_vertex(VertexId(4)));
        // The boundary is the square's polygon with c on its bottom side, at c's foot point.
        assert_eq!(p.mesh.boundary_loops().len(), 1);
        let c = p.initial[VertexId(4)];
        assert!((c - DVec3::new(0.4, 0.0, 0.0)).length() < 1e-15);
        assert_eq!(p.conditions[4], Condition::Fixed(c));
        // The area is that of the square: the opened triangle had area h/2.
        assert!((geometry::total_area(&p.mesh, &p.initial) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_conditions_after_opening_are_the_ones_the_opening_chose() {
        let (mesh, pos, conds) = square(1e-3);
        let (p, _) = open_collapsed_triangles(&mesh, &pos, &conds)
            .unwrap()
            .unwrap();
        let again = conditions_after_opening(&mesh, &conds, &p.mesh, &p.initial);
        assert_eq!(again, p.conditions);
        // On the problem's own connectivity nothing changes.
        assert_eq!(conditions_after_opening(&mesh, &conds, &mesh, &pos), conds);
    }

    #[test]
    fn next_to_a_fixed_corner_the_apex_slides_on_the_other_end_s_line() {
        let (mesh, pos, mut conds) = square(1e-4);
        let line = x_axis();
        conds[1] = line;
        let (p, _) = open_collapsed_triangles(&mesh, &pos, &conds)
            .unwrap()
            .unwrap();
        assert_eq!(p.conditions[4], line);
    }

    #[test]
    fn a_flat_but_not_collapsed_triangle_is_kept() {
        // h = 0.03: the angle at c is about 172.9°, below 175°.
        let (mesh, pos, conds) = square(0.03);
        assert!(open_collapsed_triangles(&mesh, &pos, &conds)
            .unwrap()
            .is_none());
    }

    #[test]
    fn the_apex_takes_the_common_line_of_two_sliding_neighbours() {
        let (mesh, pos, mut conds) = square(1e-4);
        let line = x_axis();
        conds[0] = line;
        conds[1] = line;
        let (p, _) = open_collapsed_triangles(&mesh, &pos, &conds)
            .unwrap()
            .unwrap();
        assert_eq!(p.conditions[4], line);
        assert_eq!(p.initial[VertexId(4)].y, 0.0);
    }
}
