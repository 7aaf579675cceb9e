//! Triangulation of the polygon faces read from mesh files.
//!
//! A triangle passes through unchanged. A polygon with more corners is projected onto the plane
//! through the origin perpendicular to its Newell normal (the area-weighted normal
//! $n = \tfrac12\sum_i p_i \times p_{i+1}$, well defined for non-planar and non-convex polygons)
//! and cut by ear clipping: repeatedly remove a convex corner whose triangle contains no other
//! corner. A polygon of k corners gives k − 2 triangles, all oriented like the polygon, and for a
//! simple polygon none of them leaves it (so a non-convex L-shape is cut correctly).
//!
//! When ear clipping fails — the Newell normal vanishes or is not finite, the polygon crosses
//! itself, or no ear is left (e.g. all remaining corners collinear) — the polygon is cut into a fan
//! from its first corner instead. A fan is also used for polygons of more than
//! [`MAX_EAR_CLIPPING_CORNERS`] corners, to bound the quadratic-to-cubic cost of ear clipping on
//! hostile input; mesh files in practice have far smaller faces.

use crate::geometry::DVec3;

/// Polygons with more corners than this are cut into a fan without trying ear clipping.
pub const MAX_EAR_CLIPPING_CORNERS: usize = 256;

/// Why a polygon cannot be triangulated.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PolygonError {
    /// A face needs at least three corners.
    #[error("a face needs at least 3 vertices, this one has {0}")]
    TooFewCorners(usize),
    /// A corner refers to a vertex that does not exist.
    #[error("face refers to vertex {vertex}, but there are only {n_vertices} vertices")]
    VertexOutOfRange {
        /// The index used (0-based).
        vertex: u32,
        /// The number of vertices.
        n_vertices: usize,
    },
}

/// How a polygon was cut, as reported by [`triangulate_polygon`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The polygon was a triangle.
    Triangle,
    /// Ear clipping in the plane of the Newell normal.
    EarClipping,
    /// A fan from the first corner (ear clipping failed or the polygon is very large).
    Fan,
}

/// Appends the triangulation of `polygon` (vertex indices into `positions`) to `out`.
///
/// A polygon of k ≥ 3 corners gives k − 2 triangles with the polygon's orientation; see the
/// module documentation for the method and its fallback.
///
/// # Errors
/// [`PolygonError`] if the polygon has fewer than three corners or refers to a vertex outside
/// `positions`; `out` is then unchanged.
pub fn triangulate_polygon(
    positions: &[DVec3],
    polygon: &[u32],
    out: &mut Vec<[u32; 3]>,
) -> Result<Method, PolygonError> {
    if polygon.len() < 3 {
        return Err(PolygonError::TooFewCorners(polygon.len()));
    }
    if let Some(&vertex) = polygon.iter().find(|&&v| v as usize >= positions.len()) {
        return Err(PolygonError::VertexOutOfRange {
            vertex,
            n_vertices: positions.len(),
        });
    }
    if polygon.len() == 3 {
        out.push([polygon[0], polygon[1], polygon[2]]);
        return Ok(Method::Triangle);
    }
    if polygon.len() <= MAX_EAR_CLIPPING_CORNERS {
        let start = out.len();
        if ear_clip(positions, polygon, out) {
            return Ok(Method::EarClipping);
        }
        out.truncate(start);
    }
    fan(polygon, out);
    Ok(Method::Fan)
}

fn fan(polygon: &[u32], out: &mut Vec<[u32; 3]>) {
    for w in polygon[1..].windows(2) {
        out.push([polygon[0], w[0], w[1]]);
    }
}

/// The Newell normal of a polygon, twice its vector area.
pub fn newell_normal(points: impl ExactSizeIterator<Item = DVec3> + Clone) -> DVec3 {
    let mut n = DVec3::ZERO;
    let first = points.clone().next();
    let mut prev: Option<DVec3> = None;
    for p in points {
        if let Some(q) = prev {
            n += q.cross(p);
        }
        prev = Some(p);
    }
    if let (Some(q), Some(p)) = (prev, first) {
        n += q.cross(p);
    }
    n
}

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Ear clipping in the plane of the Newell normal; false if it cannot finish.
fn ear_clip(positions: &[DVec3], polygon: &[u32], out: &mut Vec<[u32; 3]>) -> bool {
    // Centre the corners first so the normal and projection do not lose digits far from the origin.
    let centre = polygon
        .iter()
        .map(|&v| positions[v as usize])
        .sum::<DVec3>()
        / polygon.len() as f64;
    let pts = polygon.iter().map(|&v| positions[v as usize] - centre);
    let n = newell_normal(pts.clone());
    let len = n.length();
    if !(len.is_finite() && len > 0.0) {
        return false;
    }
    let n = n / len;
    let u = n.any_orthonormal_vector();
    // u × v = n, so a polygon oriented along n runs counter-clockwise in (u, v).
    let v = n.cross(u);
    let p2: Vec<[f64; 2]> = pts.map(|p| [p.dot(u), p.dot(v)]).collect();

    let k = polygon.len();
    let mut next: Vec<usize> = (1..=k).map(|i| i % k).collect();
    let mut prev: Vec<usize> = (0..k).map(|i| (i + k - 1) % k).collect();
    let mut remaining = k;
    let mut i = 0;
    // Corners tried since the last ear was cut; a full round without an ear means failure.
    let mut tried = 0;
    while remaining > 3 {
        if tried > remaining {
            return false;
        }
        let (a, b, c) = (prev[i], i, next[i]);
        if is_ear(&p2, &next, a, b, c) {
            out.push([polygon[a], polygon[b], polygon[c]]);
            next[a] = c;
            prev[c] = a;
            remaining -= 1;
            tried = 0;
            i = a;
        } else {
            tried += 1;
            i = c;
        }
    }
    let (a, b, c) = (prev[i], i, next[i]);
    if cross2(p2[a], p2[b], p2[c]) <= 0.0 {
        return false;
    }
    out.push([polygon[a], polygon[b], polygon[c]]);
    true
}

fn is_ear(p: &[[f64; 2]], next: &[usize], a: usize, b: usize, c: usize) -> bool {
    let (pa, pb, pc) = (p[a], p[b], p[c]);
    if cross2(pa, pb, pc) <= 0.0 {
        return false;
    }
    let mut j = next[c];
    while j != a {
        let q = p[j];
        if q != pa && q != pb && q != pc {
            // Inside or on the boundary of the candidate ear: it would overlap the rest.
            if cross2(pa, pb, q) >= 0.0 && cross2(pb, pc, q) >= 0.0 && cross2(pc, pa, q) >= 0.0 {
                return false;
            }
        }
        j = next[j];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area2(p: &[DVec3], t: [u32; 3]) -> f64 {
        let [a, b, c] = t.map(|i| p[i as usize]);
        (b - a).cross(c - a).z
    }

    /// An L-shaped hexagon in the plane z = 0, counter-clockwise: the reflex corner is 3.
    fn l_shape() -> Vec<DVec3> {
        [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]
        .iter()
        .map(|&(x, y)| DVec3::new(x, y, 0.0))
        .collect()
    }

    fn inside_l(x: f64, y: f64) -> bool {
        (0.0..=2.0).contains(&x) && (0.0..=2.0).contains(&y) && !(x > 1.0 && y > 1.0)
    }

    #[test]
    fn l_shaped_hexagon_gives_four_triangles_inside_it() {
        let p = l_shape();
        // Start at every corner so each rotation of the polygon is tried.
        for s in 0..6u32 {
            let poly: Vec<u32> = (0..6).map(|i| (i + s) % 6).collect();
            let mut out = Vec::new();
            assert_eq!(
                triangulate_polygon(&p, &poly, &mut out),
                Ok(Method::EarClipping)
            );
            assert_eq!(out.len(), 4);
            let total: f64 = out.iter().map(|&t| area2(&p, t) / 2.0).sum();
            assert_eq!(total, 3.0, "rotation {s}: {out:?}");
            for &t in &out {
                assert!(area2(&p, t) > 0.0, "rotation {s}: {t:?} is flipped");
                let c = t.map(|i| p[i as usize]).iter().sum::<DVec3>() / 3.0;
                assert!(inside_l(c.x, c.y), "rotation {s}: {t:?} leaves the L");
            }
        }
    }

    #[test]
    fn reversed_polygon_keeps_its_orientation() {
        let p = l_shape();
        let poly: Vec<u32> = (0..6).rev().collect();
        let mut out = Vec::new();
        triangulate_polygon(&p, &poly, &mut out).unwrap();
        assert_eq!(out.len(), 4);
        assert!(out.iter().all(|&t| area2(&p, t) < 0.0));
    }

    #[test]
    fn non_planar_quad_and_tilted_pentagon() {
        let q = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.1),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.1),
        ];
        let mut out = Vec::new();
        triangulate_polygon(&q, &[0, 1, 2, 3], &mut out).unwrap();
        assert_eq!(out.len(), 2);
        // A regular pentagon in a tilted plane.
        let (u, v) = (
            DVec3::new(1.0, 0.0, 1.0).normalize(),
            DVec3::new(0.0, 1.0, 0.0),
        );
        let pent: Vec<DVec3> = (0..5)
            .map(|i| {
                let t = i as f64 * std::f64::consts::TAU / 5.0;
                u * t.cos() + v * t.sin() + DVec3::splat(100.0)
            })
            .collect();
        let mut out = Vec::new();
        assert_eq!(
            triangulate_polygon(&pent, &[0, 1, 2, 3, 4], &mut out),
            Ok(Method::EarClipping)
        );
        assert_eq!(out.len(), 3);
    }

    #[test]
    fn degenerate_polygons_fall_back_to_a_fan() {
        // All corners collinear: the Newell normal vanishes.
        let p: Vec<DVec3> = (0..4).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let mut out = Vec::new();
        assert_eq!(
            triangulate_polygon(&p, &[0, 1, 2, 3], &mut out),
            Ok(Method::Fan)
        );
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3]]);
        // A bow tie crosses itself: its Newell normal is zero too.
        let b = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let mut out = Vec::new();
        assert_eq!(
            triangulate_polygon(&b, &[0, 1, 2, 3], &mut out),
            Ok(Method::Fan)
        );
        // Non-finite coordinates.
        let n = vec![DVec3::splat(f64::NAN); 4];
        let mut out = Vec::new();
        assert_eq!(
            triangulate_polygon(&n, &[0, 1, 2, 3], &mut out),
            Ok(Method::Fan)
        );
    }

    #[test]
    fn bad_polygons_are_errors() {
        let p = l_shape();
        let mut out = Vec::new();
        assert_eq!(
            triangulate_polygon(&p, &[0, 1], &mut out),
            Err(PolygonError::TooFewCorners(2))
        );
        assert_eq!(
            triangulate_polygon(&p, &[0, 1, 2, 6], &mut out),
            Err(PolygonError::VertexOutOfRange {
                vertex: 6,
                n_vertices: 6
            })
        );
        assert!(out.is_empty());
    }
}
