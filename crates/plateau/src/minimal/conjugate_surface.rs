//! The conjugate of a discrete minimal surface (Polthier §3.6, Definition 59, Theorem 60),
//! computed stably by Algorithm 61 from the last discrete harmonic map F_i: M_i → M_{i+1} of the
//! minimisation: M*_h = F_i*(M_i), with F_i* the conjugate harmonic map of F_i on the metric of M_i.
//!
//! The conjugate lives in S*_h: each triangle is placed on its own, glued to its neighbours at edge
//! midpoints, and written as a triangle soup whose corners follow from the midpoint images by
//! eq. (1.6). On a surface that is not simply connected (the catenoid annulus) the integration cuts
//! the surface and the conjugate jumps across the cut by the period, which is reported per
//! boundary loop instead of being smeared over the triangles near the cut.

use crate::geometry::{DVec3, Positions};
use crate::harmonic::{conjugate_cr, conjugate_p1};
use crate::mesh::{FaceData, SurfaceMesh};

use super::{HarmonicStep, MinimalError};

/// A conjugate minimal surface M*_h with the checks of Theorem 60.
#[derive(Clone, Debug)]
pub struct ConjugateSurface {
    /// Images of the three edge midpoints of each face (slot k: edge from corner k to k+1).
    pub face_midpoints: FaceData<[DVec3; 3]>,
    /// Triangle-soup corners: 3 per face, corner k of face f at index 3f + k (eq. (1.6)).
    pub soup_positions: Vec<DVec3>,
    /// Triangle-soup faces, `[3f, 3f+1, 3f+2]`.
    pub soup_triangles: Vec<[u32; 3]>,
    /// Closedness defect of d(F*) over the three coordinates: the largest |(L F_c)_p| at interior
    /// vertices (zero iff F_i is harmonic, which it is up to solver round-off).
    pub closedness_defect: f64,
    /// Period of the conjugate around each boundary loop (order of
    /// [`SurfaceMesh::boundary_loops`]), one vector per loop: the translation across the cut.
    pub periods: Vec<DVec3>,
    /// Largest relative difference between an edge of a conjugate triangle and the same edge of
    /// the image triangle in M_{i+1} (Theorem 60.4: congruent, up to how far F_i is from an isometry).
    pub max_edge_length_error: f64,
    /// Largest distance between the double conjugate and −M_{i+1} (after removing the constant),
    /// relative to the surface's size (Theorem 60.5: M** = −M).
    pub double_conjugate_error: f64,
}

/// Algorithm 61: the conjugate surface F_i*(M_i) of the last harmonic map of a minimisation.
///
/// After a Newton finish, take one more [`PinkallPolthier::step`](super::PinkallPolthier::step)
/// from the converged surface and conjugate that map: it is harmonic to solver precision and
/// differs from the identity only by the remaining distance to the minimum.
///
/// # Errors
/// [`MinimalError::Harmonic`] for a degenerate triangle of M_i or non-finite positions.
pub fn conjugate_surface(
    mesh: &SurfaceMesh,
    step: &HarmonicStep,
) -> Result<ConjugateSurface, MinimalError> {
    let domain = &step.domain;
    let mut mids = FaceData::filled(mesh.n_faces(), [DVec3::ZERO; 3]);
    let mut closedness_defect: f64 = 0.0;
    let mut periods = vec![DVec3::ZERO; mesh.boundary_loops().len()];
    let mut star_values = Vec::with_capacity(3);
    for c in 0..3 {
        let u = step.image.map(|p| p[c]);
        let star = conjugate_p1(mesh, domain, &u)?;
        closedness_defect = closedness_defect.max(star.closedness_defect);
        for (period, value) in periods.iter_mut().zip(&star.boundary_periods) {
            period[c] = *value;
        }
        for f in mesh.faces() {
            for k in 0..3 {
                mids[f][k][c] = star.face_midpoint_values[f][k];
            }
        }
        star_values.push(star.face_midpoint_values);
    }

    // Corner p_k touches edges k and k+2 and is opposite edge k+1: p_k = m_k + m_{k+2} − m_{k+1}.
    let mut soup_positions = Vec::with_capacity(3 * mesh.n_faces());
    let mut soup_triangles = Vec::with_capacity(mesh.n_faces());
    let mut max_edge_length_error: f64 = 0.0;
    for f in mesh.faces() {
        let m = mids[f];
        let corners: [DVec3; 3] = std::array::from_fn(|k| m[k] + m[(k + 2) % 3] - m[(k + 1) % 3]);
        let image = mesh.face_vertices(f).map(|v| step.image[v]);
        for k in 0..3 {
            let a = (corners[(k + 1) % 3] - corners[k]).length();
            let b = (image[(k + 1) % 3] - image[k]).length();
            if b > 0.0 {
                max_edge_length_error = max_edge_length_error.max((a - b).abs() / b);
            }
        }
        let base = soup_positions.len() as u32;
        soup_positions.extend_from_slice(&corners);
        soup_triangles.push([base, base + 1, base + 2]);
    }

    // Theorem 60.5: conjugating back (S*_h → S_h on the same metric) gives −F_i up to a constant.
    let size = bounding_diameter(&step.image).max(f64::MIN_POSITIVE);
    let mut double_conjugate_error: f64 = 0.0;
    for (c, values) in star_values.iter().enumerate() {
        let back = conjugate_cr(mesh, domain, values)?;
        let referenced = mesh.vertices().find(|&v| !mesh.is_unreferenced(v));
        if let Some(v0) = referenced {
            let shift = back.vertex_values[v0] + step.image[v0][c];
            for v in mesh.vertices().filter(|&v| !mesh.is_unreferenced(v)) {
                let e = (back.vertex_values[v] + step.image[v][c] - shift).abs();
                double_conjugate_error = double_conjugate_error.max(e / size);
            }
        }
    }
    Ok(ConjugateSurface {
        face_midpoints: mids,
        soup_positions,
        soup_triangles,
        closedness_defect,
        periods,
        max_edge_length_error,
        double_conjugate_error,
    })
}

/// The conjugate merged at edge midpoints ([`ConjugateSurface::merged_at_midpoints`]): a
/// conforming mesh on the 1-to-4 subdivision of the surface's connectivity.
///
/// Each face becomes its medial triangle (the images of its three edge midpoints, which two
/// neighbouring faces share: the S*_h continuity) and three corner triangles. An edge-midpoint
/// vertex is the midpoint image; a corner vertex is the mean of the soup corners that meet there
/// (eq. (1.6) extrapolates them per face, and they agree only up to the non-conformity, reported
/// as `max_corner_spread`).
#[derive(Clone, Debug, PartialEq)]
pub struct MidpointMesh {
    /// Vertex positions: first the corner vertices, then one per edge (two for an edge kept open).
    pub positions: Vec<DVec3>,
    /// Four triangles per face, `[c₀, m₀₁, m₂₀], [c₁, m₁₂, m₀₁], [c₂, m₂₀, m₁₂], [m₀₁, m₁₂, m₂₀]`,
    /// in the face's orientation.
    pub triangles: Vec<[u32; 3]>,
    /// Interior edges whose two midpoint images differ by more than the tolerance (the cut of a
    /// surface that is not simply connected, where the conjugate jumps by the period), kept apart
    /// together with the corners on them.
    pub unmerged_edges: usize,
    /// Largest distance from a merged corner vertex to one of the soup corners averaged into it,
    /// relative to the surface's diameter.
    pub max_corner_spread: f64,
}

impl ConjugateSurface {
    /// The conjugate as a conforming mesh ([`MidpointMesh`]): an interior edge's two midpoint
    /// images (one from each face) are merged when they agree to `tolerance` × the surface's
    /// diameter, else kept apart (across a period cut). `mesh` is the connectivity the conjugate
    /// was computed on.
    ///
    /// # Panics
    /// If `mesh` does not have one face per conjugate triangle.
    #[track_caller]
    pub fn merged_at_midpoints(&self, mesh: &SurfaceMesh, tolerance: f64) -> MidpointMesh {
        assert_eq!(
            mesh.n_faces(),
            self.face_midpoints.len(),
            "the conjugate's connectivity"
        );
        let mids = self.face_midpoints.as_slice();
        let image = |h: crate::mesh::HalfedgeId| mids[h.idx() / 3][h.idx() % 3];
        let size = bounding_diameter(&Positions::from_vec(self.soup_positions.clone()));
        // Corners (3f + k) that meet across merged edges, by union–find.
        let mut parent: Vec<usize> = (0..self.soup_positions.len()).collect();
        fn root(parent: &mut [usize], mut x: usize) -> usize {
            while parent[x] != x {
                parent[x] = parent[parent[x]];
                x = parent[x];
            }
            x
        }
        let next = |c: usize| 3 * (c / 3) + (c % 3 + 1) % 3;
        let mut edge_vertex = vec![u32::MAX; mesh.n_halfedges()];
        let mut midpoints = Vec::with_capacity(mesh.n_edges());
        let mut unmerged_edges = 0;
        for e in mesh.edges() {
            let (h, twin) = mesh.edge_halfedges(e);
            edge_vertex[h.idx()] = midpoints.len() as u32;
            midpoints.push(image(h));
            let Some(t) = twin else { continue };
            if (image(t) - image(h)).length() <= tolerance * size {
                edge_vertex[t.idx()] = edge_vertex[h.idx()];
                // Halfedge 3f + k runs corner k → k+1; its twin runs the other way.
                for (a, b) in [(h.idx(), next(t.idx())), (next(h.idx()), t.idx())] {
                    let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                    parent[ra] = rb;
                }
            } else {
                unmerged_edges += 1;
                edge_vertex[t.idx()] = midpoints.len() as u32;
                midpoints.push(image(t));
            }
        }
        let mut corner_vertex = vec![u32::MAX; parent.len()];
        let mut sums: Vec<(DVec3, usize)> = Vec::new();
        for c in 0..parent.len() {
            let r = root(&mut parent, c);
            if corner_vertex[r] == u32::MAX {
                corner_vertex[r] = sums.len() as u32;
                sums.push((DVec3::ZERO, 0));
            }
            corner_vertex[c] = corner_vertex[r];
            let s = &mut sums[corner_vertex[c] as usize];
            s.0 += self.soup_positions[c];
            s.1 += 1;
        }
        let mut positions: Vec<DVec3> = sums.iter().map(|(p, n)| *p / *n as f64).collect();
        let spread = (0..parent.len())
            .map(|c| (positions[corner_vertex[c] as usize] - self.soup_positions[c]).length())
            .fold(0.0, f64::max);
        let n_corners = positions.len() as u32;
        positions.extend(midpoints);
        let mut triangles = Vec::with_capacity(4 * mesh.n_faces());
        for f in mesh.faces() {
            let m = mesh
                .face_halfedges(f)
                .map(|h| n_corners + edge_vertex[h.idx()]);
            let c: [u32; 3] = std::array::from_fn(|k| corner_vertex[3 * f.idx() + k]);
            triangles.extend([
                [c[0], m[0], m[2]],
                [c[1], m[1], m[0]],
                [c[2], m[2], m[1]],
                [m[0], m[1], m[2]],
            ]);
        }
        MidpointMesh {
            positions,
            triangles,
            unmerged_edges,
            max_corner_spread: if size > 0.0 { spread / size } else { 0.0 },
        }
    }
}

fn bounding_diameter(p: &Positions) -> f64 {
    let Some(&first) = p.as_slice().first() else {
        return 0.0;
    };
    let (lo, hi) = p
        .as_slice()
        .iter()
        .fold((first, first), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    (hi - lo).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::minimal::{solve_minimal, MinimalProblem, MinimalSettings, PinkallPolthier};
    use crate::shapes::{self, Cylinder, DiscreteCatenoid, Shape};

    /// Theorem 63's discrete catenoid, 20 × 8.
    fn catenoid_annulus() -> Shape {
        shapes::discrete_catenoid(&DiscreteCatenoid {
            k: 20,
            rows: 8,
            delta: 0.15,
            z0: -0.6,
            ..DiscreteCatenoid::default()
        })
        .unwrap()
    }

    /// The conjugate of a surface that is discrete minimal: a fixed point of the iteration,
    /// F = id, domain = image (Cor. 52).
    fn fixed_point_conjugate(s: Shape) -> (Shape, ConjugateSurface) {
        let step = HarmonicStep {
            domain: s.positions.clone(),
            image: s.positions.clone(),
            dirichlet_energy: crate::geometry::total_area(&s.mesh, &s.positions),
        };
        let c = conjugate_surface(&s.mesh, &step).unwrap();
        (s, c)
    }

    #[test]
    fn conjugate_of_the_explicit_discrete_catenoid_is_congruent_and_has_the_neck_period() {
        let (s, c) = fixed_point_conjugate(catenoid_annulus());
        assert!(c.closedness_defect < 1e-12, "{}", c.closedness_defect);
        assert!(
            c.max_edge_length_error < 1e-12,
            "Thm 60.4: {}",
            c.max_edge_length_error
        );
        assert!(
            c.double_conjugate_error < 1e-12,
            "Thm 60.5: {}",
            c.double_conjugate_error
        );
        // The period is vertical: the conjugate helicoid piece is translated along the axis.
        let p = c.periods[0];
        assert!(
            p.z.abs() > 0.5 && p.x.abs() < 1e-12 && p.y.abs() < 1e-12,
            "{p}"
        );
        assert!((c.periods[0] + c.periods[1]).length() < 1e-12);
        assert_eq!(c.soup_positions.len(), 3 * s.mesh.n_faces());
    }

    /// The medial triangle of each soup triangle: m₁₂ − m₀₁ = (c₂ − c₀)/2 and cyclically.
    fn assert_medial(c: &ConjugateSurface, merged: &MidpointMesh) {
        for (f, t) in merged.triangles.iter().skip(3).step_by(4).enumerate() {
            let m = t.map(|i| merged.positions[i as usize]);
            let corner = |k: usize| c.soup_positions[3 * f + k % 3];
            for k in 0..3 {
                let lhs = m[(k + 1) % 3] - m[k];
                let rhs = 0.5 * (corner(k + 2) - corner(k));
                assert!((lhs - rhs).length() < 1e-12, "face {f}: {lhs} vs {rhs}");
            }
        }
    }

    #[test]
    fn merged_conjugate_of_a_flat_disk_is_the_midpoint_mesh_turned_by_a_right_angle() {
        // u = x + iy is holomorphic, so the conjugate of the plane z = 0 is the plane turned by
        // 90° about its normal (x* = ∓y, y* = ±x); merged at midpoints it is a disk again.
        let (s, c) = fixed_point_conjugate(
            shapes::disk(&shapes::Disk {
                rings: 5,
                radius: 1.0,
            })
            .unwrap(),
        );
        let merged = c.merged_at_midpoints(&s.mesh, 1e-9);
        assert_eq!(merged.unmerged_edges, 0);
        // The plane's conjugate is conforming: the corners agree too.
        assert!(
            merged.max_corner_spread < 1e-13,
            "{}",
            merged.max_corner_spread
        );
        let nv = s.mesh.n_vertices();
        assert_eq!(merged.positions.len(), nv + s.mesh.n_edges());
        let m = SurfaceMesh::from_triangles(merged.positions.len(), &merged.triangles).unwrap();
        assert_eq!(m.euler_characteristic(), 1);
        assert_eq!(m.boundary_loops().len(), 1);
        assert_medial(&c, &merged);
        let corners: Vec<DVec3> = s.positions.as_slice().to_vec();
        // The whole merged mesh is the 1-to-4 subdivision of the disk turned by 90°: its
        // vertices, whichever way the corner vertices were numbered, form the turned point set.
        let mut points: Vec<DVec3> = corners.clone();
        points.extend(s.mesh.edges().map(|e| {
            let [a, b] = s.mesh.edge_vertices(e);
            0.5 * (s.positions[a] + s.positions[b])
        }));
        let turn = |p: DVec3, sign: f64| DVec3::new(-sign * p.y, sign * p.x, 0.0);
        let fits = |sign: f64| {
            // A rigid motion maps means to means.
            let mean = |v: &[DVec3]| v.iter().copied().sum::<DVec3>() / v.len() as f64;
            let shift = mean(&merged.positions) - turn(mean(&points), sign);
            let mut a: Vec<[i64; 3]> = points
                .iter()
                .map(|p| {
                    (turn(*p, sign) + shift)
                        .to_array()
                        .map(|x| (x * 1e9).round() as i64)
                })
                .collect();
            let mut b: Vec<[i64; 3]> = merged
                .positions
                .iter()
                .map(|p| p.to_array().map(|x| (x * 1e9).round() as i64))
                .collect();
            a.sort();
            b.sort();
            a == b
        };
        assert!(fits(1.0) || fits(-1.0));
    }

    #[test]
    fn merged_conjugate_of_the_catenoid_keeps_the_period_cut_open() {
        let (s, c) = fixed_point_conjugate(catenoid_annulus());
        let merged = c.merged_at_midpoints(&s.mesh, 1e-9);
        // The edges crossed by the cut keep two images each, one period apart: at least one per
        // row of the annulus, and no more than the edges of a path through it.
        assert!(
            (8..=3 * 8).contains(&merged.unmerged_edges),
            "{}",
            merged.unmerged_edges
        );
        assert_eq!(
            merged.positions.len() - s.mesh.n_edges() - merged.unmerged_edges,
            s.mesh.n_vertices() + (merged.unmerged_edges + 1),
            "the corners on the cut are doubled"
        );
        assert_medial(&c, &merged);
        assert!(
            merged.max_corner_spread < 0.05,
            "{}",
            merged.max_corner_spread
        );
        // Cut open, the conjugate annulus is a disk (the helicoid piece): χ = 1.
        let m = SurfaceMesh::from_triangles(merged.positions.len(), &merged.triangles).unwrap();
        assert_eq!(m.euler_characteristic(), 1);
    }

    #[test]
    fn algorithm_61_on_a_computed_catenoid() {
        let shape = shapes::cylinder(&Cylinder {
            m: 32,
            n: 8,
            ..Cylinder::default()
        })
        .unwrap();
        let problem = MinimalProblem::fixed_boundary(shape.mesh, shape.positions).unwrap();
        let r = solve_minimal(&problem, &MinimalSettings::default()).unwrap();
        assert!(r.converged);
        // Newton's finish leaves no harmonic map behind; one more Pinkall–Polthier step from the
        // converged surface gives the accurate F_i that Algorithm 61 conjugates.
        let mut pp = PinkallPolthier::new(&problem.mesh, &problem.conditions).unwrap();
        let step = &pp.step(&problem.mesh, &r.positions).unwrap();
        let c = conjugate_surface(&problem.mesh, step).unwrap();
        // F_i is harmonic to solver precision, so its conjugate closes up.
        assert!(c.closedness_defect < 1e-10, "{}", c.closedness_defect);
        // F_i is an isometry only up to the remaining distance from the minimum.
        assert!(
            c.max_edge_length_error < 1e-6,
            "{}",
            c.max_edge_length_error
        );
        assert!(
            c.double_conjugate_error < 1e-10,
            "{}",
            c.double_conjugate_error
        );
        assert!(c.periods[0].z.abs() > 0.5);
    }
}
