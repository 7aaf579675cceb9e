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
    use crate::shapes::{self, Cylinder, DiscreteCatenoid};

    #[test]
    fn conjugate_of_the_explicit_discrete_catenoid_is_congruent_and_has_the_neck_period() {
        // A discrete minimal surface is a fixed point: F = id, domain = image (Cor. 52).
        let s = shapes::discrete_catenoid(&DiscreteCatenoid {
            k: 20,
            rows: 8,
            delta: 0.15,
            z0: -0.6,
            ..DiscreteCatenoid::default()
        })
        .unwrap();
        let step = HarmonicStep {
            domain: s.positions.clone(),
            image: s.positions.clone(),
            dirichlet_energy: crate::geometry::total_area(&s.mesh, &s.positions),
        };
        let c = conjugate_surface(&s.mesh, &step).unwrap();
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
