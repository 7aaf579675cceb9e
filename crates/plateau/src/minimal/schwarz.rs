//! The conjugate surface construction of Polthier Figure 3.2: the Schwarz P surface from the
//! Plateau solution on the Schwarz D skew quadrilateral (§3.6).
//!
//! The skew quadrilateral A = (0,0,0), B = (1,1,0), C = (1,0,1), D = (0,1,1) (four edges of the
//! regular tetrahedron inscribed in the unit cube) spans a patch of Schwarz's D surface. The two
//! segments joining midpoints of opposite edges lie on that patch and cut it into four congruent
//! quarters; one quarter is the Plateau solution on the skew quadrilateral
//! M_AB = (½,½,0), B, M_BC = (1,½,½), O = (½,½,½) (angles 60°, 90°, 90°, 90°), solved here with
//! the inner boundary vertices sliding on their lines (Definition 47).
//!
//! Conjugation (Algorithm 61) maps each straight boundary line to a planar symmetry curve in the
//! plane normal to the line (Theorem 57.4), with the same angles at the corners (Theorem 57.5):
//! the conjugate quarter is the piece of the P surface in one eighth of its cubic cell, between
//! two coordinate mirror planes (the images of the mid-segments) and two diagonal mirror planes
//! through the centre of the eighth (the images of the half-edges at B, meeting at 60°). Reflecting
//! it in these planes gives the whole surface; the 48 copies inside the cube of edge a (twice the
//! eighth) centred at a corner of the eighth on its diagonal through B* form the unit cell.
//!
//! The conjugate triangles are congruent images of the D triangles by the linear map of each face
//! (Theorem 60.4: −dF∘J), so the conjugate quarter has the area of the D quarter to round-off;
//! the P area per unit cell is 48·area / a². The literature value for the smooth surface is
//! ≈ 2.3451 for a cubic cell of edge 1.
//!
//! **Fine grids.** For n ≥ 10 the discrete area on the grid connectivity has no critical point
//! with non-degenerate triangles: two neighbouring side vertices slide together and the side
//! edge between them shrinks to a point. [`solve_d_quarter`] contracts such edges and solves on
//! the contracted connectivity (its docs give the evidence). Measured with the default settings
//! (`cargo run --release -p plateau --example schwarz_p`), the error of the area per cell times
//! n² stays at 0.11–0.12, second order in h:
//!
//! | n | side edges contracted | iterations | smallest angle | P area per cell |
//! |---:|---:|---:|---:|---:|
//! | 6 | 0 | 17 | 0.52 | 2.341806 |
//! | 8 | 0 | 21 | 0.34 | 2.343281 |
//! | 10 | 2 | 28 | 0.37 | 2.343958 |
//! | 12 | 4 | 40 | 0.38 | 2.344317 |
//! | 16 | 4 | 48 | 0.35 | 2.344667 |
//! | 24 | 8 | 99 | 0.17 | 2.344912 |
//! | 32 | 13 | 115 | 0.02 | 2.344996 |
//!
//! (smallest triangle angle of the solved D quarter in radians). Richardson's extrapolation from
//! n = 16 and 32 gives 2.34511.

use std::ops::ControlFlow;

use super::symmetry_lines::{conjugate_planarity, conjugate_vertex_positions, LineCheck};
use super::{
    conjugate_surface, free_gradient_norm, solve_minimal_controlled, ConjugateSurface,
    MinimalError, MinimalProblem, MinimalSettings, PinkallPolthier, StopReason,
};
use crate::geometry::symmetry::{
    extend_by_isometries, symmetry_orbit, EdgeChain, Extended, Isometry, Plane, SymmetryError,
};
use crate::geometry::{self, DVec3, Positions};
use crate::linalg::Condition;
use crate::mesh::{SurfaceMesh, VertexId};
use crate::shapes::{self, Diagonals, Grid, ShapeError};

/// The smooth Schwarz P surface's area in a cubic cell of edge 1 (the literature value).
pub const SCHWARZ_P_AREA_PER_UNIT_CELL: f64 = 2.3451;

/// The corners of the D quarter in boundary order: M_AB, B, M_BC, O.
pub const D_QUARTER_CORNERS: [DVec3; 4] = [
    DVec3::new(0.5, 0.5, 0.0),
    DVec3::new(1.0, 1.0, 0.0),
    DVec3::new(1.0, 0.5, 0.5),
    DVec3::new(0.5, 0.5, 0.5),
];

/// The D quarter as a Plateau problem: the bilinear patch over [`D_QUARTER_CORNERS`] sampled on an
/// n × n grid (quads split along "\", which makes the mesh symmetric in the D patch's mirror plane
/// x + z = 1 through B and O), corners fixed, the other boundary vertices sliding on their side
/// (Definition 47). Grid vertex (i, j) has index j(n + 1) + i; side k runs from corner k to k + 1.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] for n = 0 or a mesh too large.
pub fn schwarz_d_quarter(n: usize) -> Result<(MinimalProblem, [EdgeChain; 4]), ShapeError> {
    let g = shapes::grid(&Grid {
        nx: n,
        ny: n,
        diagonals: Diagonals::Left,
        ..Grid::default()
    })?;
    let [q0, q1, q2, q3] = D_QUARTER_CORNERS;
    let pos = g.positions.map(|p| {
        let (u, v) = (p.x, p.y);
        (1.0 - u) * (1.0 - v) * q0 + u * (1.0 - v) * q1 + u * v * q2 + (1.0 - u) * v * q3
    });
    let id = |i: usize, j: usize| VertexId((j * (n + 1) + i) as u32);
    // Side k as grid points from corner k to corner k + 1.
    let sides: [Vec<VertexId>; 4] = [
        (0..=n).map(|i| id(i, 0)).collect(),
        (0..=n).map(|j| id(n, j)).collect(),
        (0..=n).rev().map(|i| id(i, n)).collect(),
        (0..=n).rev().map(|j| id(0, j)).collect(),
    ];
    let mut conditions = vec![Condition::Free; g.mesh.n_vertices()];
    for (k, side) in sides.iter().enumerate() {
        let (a, b) = (D_QUARTER_CORNERS[k], D_QUARTER_CORNERS[(k + 1) % 4]);
        for &v in &side[1..n] {
            conditions[v.idx()] = Condition::OnLine {
                point: a,
                direction: b - a,
            };
        }
    }
    for c in [id(0, 0), id(n, 0), id(n, n), id(0, n)] {
        conditions[c.idx()] = Condition::Fixed(pos[c]);
    }
    let chains = sides.map(|side| EdgeChain {
        edges: side
            .windows(2)
            .map(|w| g.mesh.find_edge(w[0], w[1]).expect("grid edge"))
            .collect(),
        vertices: side,
        closed: false,
    });
    let problem =
        MinimalProblem::new(g.mesh, pos, conditions).map_err(|_| ShapeError::InvalidParameter {
            name: "n",
            value: n.to_string(),
            reason: "the D quarter mesh could not be built",
        })?;
    Ok((problem, chains))
}

/// The result of the Figure 3.2 construction.
#[derive(Clone, Debug)]
pub struct SchwarzP {
    /// The computed D quarter M_{i+1} (the image of the last harmonic map).
    pub d_mesh: SurfaceMesh,
    /// Its positions.
    pub d_positions: Positions,
    /// Whether the D solve converged (area gradient ratio ≤ the tolerance).
    pub converged: bool,
    /// Its final gradient ratio (relative to the initial grid surface).
    pub gradient_ratio: f64,
    /// Iterations of the D solve.
    pub d_iterations: usize,
    /// Side edges of the grid contracted by [`solve_d_quarter`].
    pub contracted_side_edges: usize,
    /// The four sides as edge chains of `d_mesh`.
    pub side_chains: [EdgeChain; 4],
    /// Area of the D quarter.
    pub d_area: f64,
    /// The conjugate (Algorithm 61).
    pub conjugate: ConjugateSurface,
    /// Area of the conjugate soup (= `d_area` by Theorem 60.4).
    pub conjugate_area: f64,
    /// The image of each boundary side (planarity check and best-fit mirror plane).
    pub sides: [LineCheck; 4],
    /// The subcube (eighth of the cell) edge from the distance of B* to the two coordinate
    /// mirror planes (images of sides 2 and 3); equal for the smooth surface.
    pub subcube_edges: [f64; 2],
    /// The cell edge a = twice the mean subcube edge.
    pub cell_edge: f64,
    /// The centre of the unit cell.
    pub cell_centre: DVec3,
    /// The conforming conjugate quarter (vertex = mean of its soup corners, boundary vertices
    /// projected onto their mirror planes).
    pub wedge_positions: Positions,
    /// The 48 welded copies filling the unit cell.
    pub cell: Extended,
    /// 48 · `conjugate_area` / a²: the P area per unit cell (cell edge 1).
    pub area_per_unit_cell: f64,
}

/// Errors of the Figure 3.2 construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SchwarzError {
    /// The D mesh could not be built.
    #[error(transparent)]
    Shape(#[from] ShapeError),
    /// The Plateau solve or the conjugation failed.
    #[error(transparent)]
    Minimal(#[from] MinimalError),
    /// The reflected copies do not weld into a surface.
    #[error(transparent)]
    Symmetry(#[from] SymmetryError),
    /// The D solve stopped before converging: its conjugate's sides would not be planar to
    /// solver precision, and the mirror images would not close up.
    #[error("the D quarter on the {n} × {n} grid did not converge (gradient ratio {gradient_ratio:e}, stopped: {stop})")]
    NotConverged {
        /// Grid size.
        n: usize,
        /// The achieved ratio.
        gradient_ratio: f64,
        /// Why the solver stopped.
        stop: String,
    },
    /// A side edge that shrank to a point could not be contracted: its end points have a common
    /// neighbour besides the apex of its triangle (the contraction would not be a surface), or
    /// the side has no other edge left.
    #[error(
        "side edge {a}–{b} of the D quarter on the {n} × {n} grid cannot be contracted: {reason}"
    )]
    Contraction {
        /// Grid size.
        n: usize,
        /// The edge's end points (vertex ids of the mesh being solved).
        a: VertexId,
        /// See `a`.
        b: VertexId,
        /// Why not.
        reason: &'static str,
    },
    /// The reflections did not produce the 48 copies of a unit cell.
    #[error("the mirror images inside the cell are {copies} copies, not 48")]
    Cell {
        /// Copies found.
        copies: usize,
    },
}

/// Projects `x` onto the intersection of one or two planes (least-norm correction).
fn project(x: DVec3, planes: &[Plane]) -> DVec3 {
    match planes {
        [p] => x - p.signed_distance(x) * p.normal,
        [p, q] => {
            let g = p.normal.dot(q.normal);
            let (r1, r2) = (p.signed_distance(x), q.signed_distance(x));
            let det = 1.0 - g * g;
            let a = (r1 - g * r2) / det;
            let b = (r2 - g * r1) / det;
            x - a * p.normal - b * q.normal
        }
        _ => x,
    }
}

/// A side edge shorter than this fraction of the mean edge of its side has shrunk to a point
/// and is contracted (see [`solve_d_quarter`]).
pub const CONTRACTION_RATIO: f64 = 1e-3;

/// The contraction threshold after a solve gave up (stopped on an indefinite Newton system, or
/// failed on a degenerate triangle) while a side edge was shrinking.
const FAILED_CONTRACTION_RATIO: f64 = 1e-2;

/// The D quarter solved by [`solve_d_quarter`].
#[derive(Clone, Debug)]
pub struct SolvedQuarter {
    /// The final connectivity: the grid with the contracted side edges removed.
    pub mesh: SurfaceMesh,
    /// The final positions.
    pub positions: Positions,
    /// The condition of every vertex of `mesh`.
    pub conditions: Vec<Condition>,
    /// The four sides as vertex chains of `mesh`, side k from corner k to corner k + 1.
    pub sides: [EdgeChain; 4],
    /// Whether the free area-gradient norm reached `tolerance` × that of the initial grid
    /// surface.
    pub converged: bool,
    /// The final free area-gradient norm over that of the initial grid surface.
    pub gradient_ratio: f64,
    /// Why the last solve stopped.
    pub stop: StopReason,
    /// Iterations of all solves together.
    pub iterations: usize,
    /// Side edges contracted.
    pub contracted: usize,
}

/// The shortest side edge relative to the mean edge of its side: (ratio, side, index of its
/// first vertex in the side).
fn shortest_side_edge(sides: &[Vec<VertexId>; 4], pos: &Positions) -> Option<(f64, usize, usize)> {
    let mut best: Option<(f64, usize, usize)> = None;
    for (k, side) in sides.iter().enumerate() {
        let lengths: Vec<f64> = side
            .windows(2)
            .map(|w| (pos[w[1]] - pos[w[0]]).length())
            .collect();
        let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
        for (i, l) in lengths.iter().enumerate() {
            let r = l / mean;
            if best.is_none_or(|b| r < b.0) {
                best = Some((r, k, i));
            }
        }
    }
    best
}

/// Contracts side edge `i` of side `k` to a point: its boundary triangle is removed and its end
/// points are merged (at a corner if one is fixed, else at the midpoint, which lies on the side's
/// line); vertex ids above the removed one shift down by one.
fn contract_side_edge(
    n: usize,
    problem: MinimalProblem,
    sides: &mut [Vec<VertexId>; 4],
    k: usize,
    i: usize,
) -> Result<MinimalProblem, SchwarzError> {
    let mesh = &problem.mesh;
    let (a, b) = (sides[k][i], sides[k][i + 1]);
    let fixed = |v: VertexId| matches!(problem.conditions[v.idx()], Condition::Fixed(_));
    let error = |reason| SchwarzError::Contraction { n, a, b, reason };
    let (keep, gone) = match (fixed(a), fixed(b)) {
        (true, true) => return Err(error("both end points are corners")),
        (false, true) => (b, a),
        _ => (a, b),
    };
    // The link condition: a and b share only the apex of their triangle.
    let nb = mesh.vertex_neighbors(b);
    if mesh
        .vertex_neighbors(a)
        .iter()
        .filter(|v| nb.contains(v))
        .count()
        != 1
    {
        return Err(error(
            "its end points have a common neighbour besides the apex",
        ));
    }
    let mut positions = problem.initial.as_slice().to_vec();
    if !fixed(keep) {
        positions[keep.idx()] = 0.5 * (positions[a.idx()] + positions[b.idx()]);
    }
    let id = |v: VertexId| {
        let v = if v == gone { keep } else { v };
        if v.0 > gone.0 {
            v.0 - 1
        } else {
            v.0
        }
    };
    let triangles: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .filter(|t| !(t.contains(&a) && t.contains(&b)))
        .map(|t| t.map(id))
        .collect();
    positions.remove(gone.idx());
    let mut conditions = problem.conditions;
    conditions.remove(gone.idx());
    sides[k].retain(|&v| v != gone);
    for side in sides.iter_mut() {
        for v in side.iter_mut() {
            *v = VertexId(id(*v));
        }
    }
    let mesh = SurfaceMesh::from_triangles(positions.len(), &triangles)
        .map_err(|_| error("the contracted triangles are not a surface"))?;
    Ok(MinimalProblem::new(
        mesh,
        positions.into_iter().collect(),
        conditions,
    )?)
}

/// Solves the D quarter of [`schwarz_d_quarter`] on its grid connectivity (no edge flips; the
/// other fields of `settings` apply), contracting the side edges that shrink to a point.
///
/// **Why contract.** The side vertices slide on their lines (Definition 47), and on the grid
/// connectivity the discrete area has, for n ≥ 10, no critical point with non-degenerate
/// triangles: every minimising path (Pinkall–Polthier steps alone, Newton, with "/", "\\" or
/// alternating diagonals) brings two neighbouring side vertices together, and the area keeps
/// decreasing until the side edge between them has length 0 — a kink of the area (the boundary
/// triangle's area is ½·base·height), where its free gradient stays at 5e-3 of the initial one
/// (n = 10). Interior edge flips do not help: with them the side vertices bunch as well (three
/// within 1e-3 at n = 10, smallest angle 8e-6). So the discrete minimum *is* the surface with
/// that edge contracted. This function contracts it: when a side edge is shorter than
/// [`CONTRACTION_RATIO`] × the mean edge of its side, the solve is interrupted, every such edge is
/// contracted (its boundary triangle removed, its end points merged on the line), and the solve
/// resumes from the current surface on the new connectivity. The result is a critical point of
/// the area on that connectivity in the sense of Corollary 48, side vertices included, so the
/// conjugate's sides are planar (Theorem 57.4); its smallest angle is about 20° for n = 10 … 20
/// (17° at n = 24, 1.0° at n = 32 with the default settings, `examples/schwarz_p.rs`,
/// 2026-12-23).
///
/// The tolerance is relative to the initial grid surface's free area-gradient norm throughout;
/// `settings.max_iterations` bounds all solves together.
///
/// # Errors
/// [`SchwarzError::Shape`] for n = 0; [`SchwarzError::Minimal`] if a solve fails otherwise than
/// by a side edge shrinking to a point; [`SchwarzError::Contraction`] if such an edge cannot be
/// contracted.
pub fn solve_d_quarter(
    n: usize,
    settings: &MinimalSettings,
) -> Result<SolvedQuarter, SchwarzError> {
    let (mut problem, chains) = schwarz_d_quarter(n)?;
    let mut sides = chains.map(|c| c.vertices);
    let norm = |p: &MinimalProblem, x: &Positions| {
        free_gradient_norm(&p.conditions, &geometry::area_gradient(&p.mesh, x))
    };
    let g0 = norm(&problem, &problem.initial);
    let mut iterations = 0;
    let mut contracted = 0;
    loop {
        let g = norm(&problem, &problem.initial);
        let level = MinimalSettings {
            delaunay_flips: false,
            refinement_levels: 0,
            tolerance: if g > 0.0 {
                (settings.tolerance * g0 / g).min(1.0)
            } else {
                settings.tolerance
            },
            max_iterations: settings.max_iterations.saturating_sub(iterations),
            ..settings.clone()
        };
        let mut last: Option<Positions> = None;
        let mut done = 0;
        let outcome = solve_minimal_controlled(&problem, &level, |_, _, x| {
            done += 1;
            let short =
                shortest_side_edge(&sides, x).is_some_and(|(r, _, _)| r < CONTRACTION_RATIO);
            last = Some(x.clone());
            if short {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        iterations += done;
        // The solve may give up on the shrinking edge before the observer sees it short.
        let gave_up_on_it = |x: &Positions| {
            shortest_side_edge(&sides, x).is_some_and(|(q, _, _)| q < FAILED_CONTRACTION_RATIO)
        };
        let (current, threshold) = match outcome {
            Ok(r) if r.stop == StopReason::Indefinite && gave_up_on_it(&r.positions) => {
                (r.positions, FAILED_CONTRACTION_RATIO)
            }
            Ok(r) => {
                let short = shortest_side_edge(&sides, &r.positions)
                    .is_some_and(|(q, _, _)| q < CONTRACTION_RATIO);
                if r.converged || !short || iterations >= settings.max_iterations {
                    let chains = side_chains(n, &r.mesh, sides)?;
                    return Ok(SolvedQuarter {
                        converged: r.converged,
                        gradient_ratio: if g0 > 0.0 {
                            r.final_gradient_norm / g0
                        } else {
                            0.0
                        },
                        stop: r.stop,
                        iterations,
                        contracted,
                        mesh: r.mesh,
                        positions: r.positions,
                        conditions: r.conditions,
                        sides: chains,
                    });
                }
                (r.positions, CONTRACTION_RATIO)
            }
            Err(e @ MinimalError::Degenerate { .. }) => match last {
                Some(x) if gave_up_on_it(&x) => (x, FAILED_CONTRACTION_RATIO),
                _ => return Err(e.into()),
            },
            Err(e) => return Err(e.into()),
        };
        problem = MinimalProblem::new(problem.mesh, current, problem.conditions)?;
        while let Some((r, k, i)) = shortest_side_edge(&sides, &problem.initial) {
            if r >= threshold {
                break;
            }
            problem = contract_side_edge(n, problem, &mut sides, k, i)?;
            contracted += 1;
        }
    }
}

/// The side vertex chains as edge chains of `mesh`.
fn side_chains(
    n: usize,
    mesh: &SurfaceMesh,
    sides: [Vec<VertexId>; 4],
) -> Result<[EdgeChain; 4], SchwarzError> {
    let chain = |side: Vec<VertexId>| -> Result<EdgeChain, SchwarzError> {
        let edges = side
            .windows(2)
            .map(|w| {
                mesh.find_edge(w[0], w[1]).ok_or(SchwarzError::Contraction {
                    n,
                    a: w[0],
                    b: w[1],
                    reason: "the side is no longer a chain of edges",
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(EdgeChain {
            edges,
            vertices: side,
            closed: false,
        })
    };
    let [s0, s1, s2, s3] = sides;
    Ok([chain(s0)?, chain(s1)?, chain(s2)?, chain(s3)?])
}

/// Figure 3.2: solve the D quarter on an n × n grid ([`solve_d_quarter`]: grid connectivity,
/// side edges that shrink to a point contracted; `settings.delaunay_flips` is ignored),
/// conjugate it and reflect the conjugate into the unit cell of the P surface.
///
/// # Errors
/// [`SchwarzError`] if a step fails (see its variants).
pub fn schwarz_p_from_d(n: usize, settings: &MinimalSettings) -> Result<SchwarzP, SchwarzError> {
    let q = solve_d_quarter(n, settings)?;
    if !q.converged {
        return Err(SchwarzError::NotConverged {
            n,
            gradient_ratio: q.gradient_ratio,
            stop: format!("{:?}", q.stop),
        });
    }
    // Everything below lives on the solved connectivity `q.mesh`.
    let mesh = &q.mesh;
    let chains = q.sides.clone();
    // Algorithm 61 conjugates the harmonic map of one more step from the converged surface.
    let mut pp = PinkallPolthier::new(mesh, &q.conditions)?;
    let step = pp.step(mesh, &q.positions)?;
    let conj = conjugate_surface(mesh, &step)?;
    let d_area = geometry::total_area(mesh, &step.image);
    let conjugate_area: f64 = conj
        .soup_triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| conj.soup_positions[i as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    let sides = chains.clone().map(|c| conjugate_planarity(mesh, &conj, &c));
    let planes = sides.clone().map(|s| s.image_plane());

    // B* (the hexagon centre) lies on the images of sides 0 and 1; take the mean of its soup
    // corners, projected onto their intersection.
    let b = chains[1].vertices[0];
    let mut corners = Vec::new();
    let mut normal = DVec3::ZERO;
    for f in mesh.faces() {
        if let Some(k) = mesh.face_vertices(f).iter().position(|&v| v == b) {
            corners.push(conj.soup_positions[3 * f.idx() + k]);
            let [p, q, s] = [0, 1, 2].map(|j| conj.soup_positions[3 * f.idx() + j]);
            normal += (q - p).cross(s - p);
        }
    }
    let c = project(
        corners.iter().copied().sum::<DVec3>() / corners.len() as f64,
        &planes[0..2],
    );
    let subcube_edges = [
        2.0 * planes[2].signed_distance(c).abs(),
        2.0 * planes[3].signed_distance(c).abs(),
    ];
    let s = 0.5 * (subcube_edges[0] + subcube_edges[1]);
    let sigma = DVec3::new(normal.x.signum(), normal.y.signum(), normal.z.signum());
    let cell_centre = c + 0.5 * s * sigma;

    // The conforming wedge, its boundary exactly on the mirror planes.
    let mut wedge = conjugate_vertex_positions(mesh, &conj);
    for v in mesh.vertices() {
        let on: Vec<Plane> = chains
            .iter()
            .zip(&planes)
            .filter(|(ch, _)| ch.vertices.contains(&v))
            .map(|(_, p)| *p)
            .collect();
        wedge[v] = project(wedge[v], &on);
    }
    let generators = planes.map(|p| Isometry::reflection(&p));
    let keep = |x: DVec3| (x - cell_centre).abs().max_element() < s;
    let copies = symmetry_orbit(mesh, &wedge, &generators, keep, 1e-6, 64);
    if copies.len() != 48 {
        return Err(SchwarzError::Cell {
            copies: copies.len(),
        });
    }
    let cell = extend_by_isometries(mesh, &wedge, &copies, 1e-6)?;
    let a = 2.0 * s;
    Ok(SchwarzP {
        d_mesh: mesh.clone(),
        d_positions: step.image.clone(),
        converged: q.converged,
        gradient_ratio: q.gradient_ratio,
        d_iterations: q.iterations,
        contracted_side_edges: q.contracted,
        side_chains: chains,
        d_area,
        conjugate: conj,
        conjugate_area,
        sides,
        subcube_edges,
        cell_edge: a,
        cell_centre,
        wedge_positions: wedge,
        cell,
        area_per_unit_cell: 48.0 * conjugate_area / (a * a),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::symmetry::mean_edge_length;

    /// Solves, conjugates and reflects at grid size n, and checks Theorems 60.4 and 57.4 and the
    /// cell's topology and periodicity; returns the construction.
    fn checked_cell(n: usize) -> SchwarzP {
        let p = schwarz_p_from_d(n, &MinimalSettings::default()).unwrap();
        assert!(p.converged, "n = {n}: ratio {}", p.gradient_ratio);
        // Theorem 60.4: the conjugate is isometric, face by face.
        assert!(
            (p.conjugate_area - p.d_area).abs() < 1e-13 * p.d_area,
            "{} vs {}",
            p.conjugate_area,
            p.d_area
        );
        // Theorem 57.4: every straight side becomes planar, normal to the side.
        for (k, side) in p.sides.iter().enumerate() {
            assert!(
                side.relative_deviation < 1e-10,
                "side {k}: {}",
                side.relative_deviation
            );
            let d = D_QUARTER_CORNERS[(k + 1) % 4] - D_QUARTER_CORNERS[k];
            assert!(
                side.fit.plane_normal.dot(d.normalize()).abs() > 1.0 - 1e-9,
                "side {k}: normal {}",
                side.fit.plane_normal
            );
        }
        // The cell: 48 copies, a sphere with six holes (χ = −4; genus 3 once opposite faces
        // are identified), its boundary on the six faces and periodic across them.
        let cell = &p.cell;
        assert_eq!(cell.copies, 48);
        assert_eq!(cell.mesh.euler_characteristic(), -4);
        let loops = cell.mesh.boundary_loops();
        assert_eq!(loops.len(), 6);
        let s = 0.5 * p.cell_edge;
        let tol = 1e-9 * mean_edge_length(&cell.mesh, &cell.positions);
        let o = p.cell_centre;
        let mut on_face = [[0usize; 2]; 3];
        let boundary: Vec<DVec3> = cell
            .mesh
            .vertices()
            .filter(|&v| cell.mesh.is_boundary_vertex(v))
            .map(|v| cell.positions[v])
            .collect();
        for &x in &boundary {
            let r = x - o;
            let faces: Vec<(usize, usize)> = (0..3)
                .flat_map(|i| [(i, 0, -s), (i, 1, s)])
                .filter(|&(i, _, f)| (r[i] - f).abs() < tol)
                .map(|(i, side, _)| (i, side))
                .collect();
            assert!(
                !faces.is_empty(),
                "boundary vertex {x} off the cell's faces"
            );
            for (i, side) in faces {
                on_face[i][side] += 1;
                // Its translate by the period lies on the cell's boundary too.
                let mut t = x;
                t[i] += if side == 0 { p.cell_edge } else { -p.cell_edge };
                assert!(
                    boundary.iter().any(|&y| (y - t).length() < tol),
                    "no periodic partner for {x}"
                );
            }
        }
        for (i, f) in on_face.iter().enumerate() {
            assert!(f[0] > 0 && f[0] == f[1], "axis {i}: {f:?}");
        }
        let welded = 48 * p.d_mesh.n_vertices() - cell.mesh.n_vertices();
        assert_eq!(welded, cell.welded);
        p
    }

    #[test]
    fn schwarz_p_unit_cell_from_the_d_quarter() {
        let mut errors = Vec::new();
        for n in [6, 8] {
            let p = checked_cell(n);
            errors.push((p.area_per_unit_cell - SCHWARZ_P_AREA_PER_UNIT_CELL).abs());
            eprintln!(
                "n = {n}: D quarter area {:.8}, cell edge {:.8} (subcube {:?}), P area per cell {:.6}",
                p.d_area, p.cell_edge, p.subcube_edges, p.area_per_unit_cell
            );
        }
        // The discretisation error shrinks under refinement (about 4× per halving of h).
        // Second order: (6/8)² = 0.5625.
        assert!(errors[1] < 0.65 * errors[0], "{errors:?}");
        assert!(errors[1] < 2e-2, "{errors:?}");
    }

    /// Fine grids (n ≥ 10), where side edges shrink to a point and are contracted: the solve
    /// converges to a critical point with non-degenerate triangles, every check of
    /// [`checked_cell`] holds on the contracted connectivity, and the area per cell continues
    /// the second-order sequence to Schwarz's value.
    #[test]
    fn fine_grids_converge_after_contracting_side_edges() {
        let ns = [12, 16];
        let mut areas = Vec::new();
        for n in ns {
            let p = checked_cell(n);
            assert!(p.contracted_side_edges > 0, "n = {n}: nothing contracted");
            // A disk still, with four sides of n edges less the contracted ones.
            assert_eq!(p.d_mesh.euler_characteristic(), 1);
            let side_edges: usize = p.side_chains.iter().map(|c| c.edges.len()).sum();
            assert_eq!(side_edges + p.contracted_side_edges, 4 * n);
            assert_eq!(p.d_mesh.n_boundary_edges(), side_edges);
            let min_angle = geometry::min_angle(&p.d_mesh, &p.d_positions).unwrap();
            assert!(min_angle > 0.1, "n = {n}: smallest angle {min_angle}");
            let error = p.area_per_unit_cell - SCHWARZ_P_AREA_PER_UNIT_CELL;
            assert!(
                error.abs() < 2e-3,
                "n = {n}: area per cell {}",
                p.area_per_unit_cell
            );
            areas.push(p.area_per_unit_cell);
        }
        // Second order in h ~ 1/n: the errors scale like (12/16)², and Richardson's
        // extrapolation A∞ ≈ (n₂²A₂ − n₁²A₁)/(n₂² − n₁²) recovers the smooth value 2.3451.
        let e: Vec<f64> = areas
            .iter()
            .map(|a| (a - SCHWARZ_P_AREA_PER_UNIT_CELL).abs())
            .collect();
        let q = e[1] / e[0];
        let expected = (12.0f64 / 16.0).powi(2);
        assert!(
            (q / expected - 1.0).abs() < 0.15,
            "error ratio {q} vs {expected}"
        );
        let (w1, w2) = (144.0, 256.0);
        let extrapolated = (w2 * areas[1] - w1 * areas[0]) / (w2 - w1);
        assert!(
            (extrapolated - SCHWARZ_P_AREA_PER_UNIT_CELL).abs() < 1e-4,
            "extrapolated {extrapolated}"
        );
    }
}
