//! Assigning the boundary of a mesh to prescribed curves: each boundary vertex gets the nearest
//! curve and its parameter there ([`match_boundary`], [`match_loop`]), or a whole loop is laid out
//! along a closed curve ([`spread_loop`], for an initial surface whose boundary is not yet on the
//! curve, e.g. a planar disk spanning Enneper's curve); [`project_boundary`] then moves the
//! vertices onto their curves. This sets up the boundary Γ of the Plateau problem of Polthier
//! §3.5 (Algorithm 55 keeps these vertices fixed, or constrained per Definition 47).

use super::{Curve, CurveError, Spacing};
use crate::geometry::Positions;
use crate::mesh::{BoundaryLoop, SurfaceMesh, VertexId};

/// One boundary vertex assigned to a curve.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryVertex {
    /// The vertex.
    pub vertex: VertexId,
    /// Index of its curve in the slice given to the matcher.
    pub curve: usize,
    /// Its parameter on that curve.
    pub parameter: f64,
    /// Distance from the vertex's position to the curve point.
    pub distance: f64,
    /// Other curves within the tolerance (a corner shared by two curves), nearest first.
    pub others: Vec<usize>,
}

/// The assignment of one boundary loop's vertices, in the loop's cyclic order.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryAssignment {
    /// Index of the loop in [`SurfaceMesh::boundary_loops`].
    pub loop_index: usize,
    /// Its vertices with their curves.
    pub vertices: Vec<BoundaryVertex>,
}

impl BoundaryAssignment {
    /// The largest vertex-to-curve distance of the loop.
    pub fn max_distance(&self) -> f64 {
        self.vertices.iter().map(|v| v.distance).fold(0.0, f64::max)
    }
}

/// Matches every boundary loop of `mesh` to `curves` with [`match_loop`].
///
/// # Errors
/// [`CurveError::Unmatched`] for the first loop with a vertex farther than `tol` from every curve
/// (including any loop at all when `curves` is empty).
pub fn match_boundary(
    mesh: &SurfaceMesh,
    positions: &Positions,
    curves: &[Curve],
    tol: f64,
) -> Result<Vec<BoundaryAssignment>, CurveError> {
    mesh.boundary_loops()
        .iter()
        .enumerate()
        .map(|(i, l)| match_loop(mesh, positions, l, i, curves, tol))
        .collect()
}

/// Assigns each vertex of the boundary loop `lp` (number `loop_index`) to the nearest of
/// `curves`, recording every other curve within `tol` of it.
///
/// # Errors
/// [`CurveError::Unmatched`] naming the loop, its vertex farthest from the curves and that
/// distance, if that distance exceeds `tol` (or is NaN).
pub fn match_loop(
    mesh: &SurfaceMesh,
    positions: &Positions,
    lp: &BoundaryLoop,
    loop_index: usize,
    curves: &[Curve],
    tol: f64,
) -> Result<BoundaryAssignment, CurveError> {
    let mut out = Vec::with_capacity(lp.len());
    let mut worst: Option<(VertexId, f64)> = None;
    for v in lp.vertices(mesh) {
        let p = positions[v];
        let mut near: Vec<(usize, f64, f64)> = curves
            .iter()
            .enumerate()
            .map(|(c, curve)| {
                let (t, d) = curve.closest_parameter(p);
                (c, t, if d.is_nan() { f64::INFINITY } else { d })
            })
            .collect();
        near.sort_by(|a, b| a.2.total_cmp(&b.2));
        let best_d = near.first().map_or(f64::INFINITY, |n| n.2);
        if worst.is_none_or(|(_, d)| best_d > d) {
            worst = Some((v, best_d));
        }
        if let Some(&(c, t, d)) = near.first() {
            out.push(BoundaryVertex {
                vertex: v,
                curve: c,
                parameter: t,
                distance: d,
                others: near[1..]
                    .iter()
                    .filter(|n| n.2 <= tol)
                    .map(|n| n.0)
                    .collect(),
            });
        }
    }
    if let Some((v, d)) = worst {
        if d.is_nan() || d > tol {
            return Err(CurveError::Unmatched {
                loop_index,
                vertex: v.idx(),
                distance: d,
                tolerance: tol,
            });
        }
    }
    Ok(BoundaryAssignment {
        loop_index,
        vertices: out,
    })
}

/// Lays the vertices of loop `lp` out along the closed `curve` (index `curve_index`) in the
/// loop's cyclic order, at [`Curve::parameters`]`(n, spacing)` for a loop of n vertices.
///
/// The loop vertex nearest to $c(t_0)$ gets $t_0$, and the loop is walked in the direction whose
/// next vertex is nearer to the curve's second sample, so a planar disk whose boundary
/// vertices sit at the angles $2\pi k/n$ is mapped to $c(2\pi k/n)$ when the curve is the image of
/// that circle. The `distance` of each [`BoundaryVertex`] is how far it will move.
///
/// # Errors
/// [`CurveError::Spread`] if the curve is open or the loop has fewer than three vertices.
pub fn spread_loop(
    mesh: &SurfaceMesh,
    positions: &Positions,
    lp: &BoundaryLoop,
    loop_index: usize,
    curve_index: usize,
    curve: &Curve,
    spacing: Spacing,
) -> Result<BoundaryAssignment, CurveError> {
    if !curve.closed() {
        return Err(CurveError::Spread {
            loop_index,
            reason: "the curve is not closed",
        });
    }
    let vs = lp.vertices(mesh);
    let n = vs.len();
    if n < 3 {
        return Err(CurveError::Spread {
            loop_index,
            reason: "the loop has fewer than three vertices",
        });
    }
    let ts = curve.parameters(n, spacing);
    let c0 = curve.point(ts[0]);
    let c1 = curve.point(ts[1]);
    let start = (0..n)
        .min_by(|&a, &b| {
            positions[vs[a]]
                .distance_squared(c0)
                .total_cmp(&positions[vs[b]].distance_squared(c0))
        })
        .unwrap_or(0);
    let fwd = positions[vs[(start + 1) % n]].distance_squared(c1);
    let bwd = positions[vs[(start + n - 1) % n]].distance_squared(c1);
    let step = if bwd < fwd { n - 1 } else { 1 };
    let mut out = vec![None; n];
    for (k, &t) in ts.iter().enumerate() {
        let i = (start + k * step) % n;
        let v = vs[i];
        out[i] = Some(BoundaryVertex {
            vertex: v,
            curve: curve_index,
            parameter: t,
            distance: positions[v].distance(curve.point(t)),
            others: Vec::new(),
        });
    }
    Ok(BoundaryAssignment {
        loop_index,
        vertices: out.into_iter().flatten().collect(),
    })
}

/// Moves every assigned vertex to its curve point $c(t)$; a vertex whose curve point is not
/// finite, or whose curve index is out of range, is left where it is.
pub fn project_boundary(
    positions: &mut Positions,
    curves: &[Curve],
    assignments: &[BoundaryAssignment],
) {
    for a in assignments {
        for bv in &a.vertices {
            if let Some(c) = curves.get(bv.curve) {
                let p = c.point(bv.parameter);
                if p.is_finite() && bv.vertex.idx() < positions.len() {
                    positions[bv.vertex] = p;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curves::Circle;
    use crate::geometry::DVec3;
    use crate::shapes::{cylinder, Cylinder};

    fn circles(z0: f64, z1: f64) -> Vec<Curve> {
        [z0, z1]
            .map(|z| Curve::Circle(Circle::new(DVec3::new(0.0, 0.0, z), DVec3::Z, 1.0).unwrap()))
            .to_vec()
    }

    #[test]
    fn cylinder_loops_match_their_circles() {
        let s = cylinder(&Cylinder::default()).unwrap();
        let a = match_boundary(&s.mesh, &s.positions, &circles(-0.5, 0.5), 1e-9).unwrap();
        assert_eq!(a.len(), 2);
        for l in &a {
            let c = l.vertices[0].curve;
            assert!(l
                .vertices
                .iter()
                .all(|v| v.curve == c && v.others.is_empty()));
            assert!(l.max_distance() < 1e-12);
        }
        assert_ne!(a[0].vertices[0].curve, a[1].vertices[0].curve);
    }

    #[test]
    fn unmatched_loop_names_loop_and_distance() {
        let s = cylinder(&Cylinder::default()).unwrap();
        let e = match_boundary(&s.mesh, &s.positions, &circles(-0.5, 2.0), 1e-6).unwrap_err();
        match e {
            CurveError::Unmatched { distance, .. } => assert!((distance - 1.0).abs() < 1e-9),
            e => panic!("{e}"),
        }
        let e = match_boundary(&s.mesh, &s.positions, &[], 1e-6).unwrap_err();
        assert!(matches!(e, CurveError::Unmatched { loop_index: 0, .. }));
    }

    #[test]
    fn projection_moves_vertices_onto_the_curve() {
        let mut s = cylinder(&Cylinder::default()).unwrap();
        let cs = vec![
            Curve::Circle(Circle::new(DVec3::new(0.0, 0.0, -0.5), DVec3::Z, 1.1).unwrap()),
            Curve::Circle(Circle::new(DVec3::new(0.0, 0.0, 0.5), DVec3::Z, 1.1).unwrap()),
        ];
        let a = match_boundary(&s.mesh, &s.positions, &cs, 0.2).unwrap();
        project_boundary(&mut s.positions, &cs, &a);
        let b = match_boundary(&s.mesh, &s.positions, &cs, 1e-12).unwrap();
        assert!(b.iter().all(|l| l.max_distance() < 1e-12));
    }
}
