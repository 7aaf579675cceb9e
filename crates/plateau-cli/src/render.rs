//! Headless software renderer for triangle meshes: perspective camera framing the bounding
//! sphere, z-buffered rasterisation with supersampling, two-sided Lambert + Blinn–Phong shading,
//! depth-tested anti-aliased wireframe, and colouring by a per-vertex or per-face scalar field
//! with the viridis colormap and a colour bar.
//!
//! Any list of triangles renders, manifold or not (a triangle soup, a non-conforming mesh, a
//! surface with inconsistent orientation): nothing here needs connectivity beyond the indices.

use std::collections::HashSet;
use std::fmt;

use plateau::geometry::DVec3;

use crate::canvas::{Image, Rgb};
use crate::colormap::{to_rgb8, viridis};
use crate::text::{draw_text, text_width, HAlign, VAlign};

/// Where the values of a [`ScalarField`] live.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldLocation {
    /// One value per vertex, interpolated linearly across each triangle.
    Vertex,
    /// One value per triangle, constant on it.
    Face,
}

/// A scalar field to colour the surface by. NaN values are drawn grey.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarField {
    /// The values: one per vertex or one per triangle, see `location`.
    pub values: Vec<f64>,
    /// Whether `values` is indexed by vertex or by triangle.
    pub location: FieldLocation,
    /// Name shown above the colour bar.
    pub label: String,
}

/// How to render: image size, camera, shading and colouring.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// Camera azimuth in degrees, about the z axis from the +x axis.
    pub azimuth_deg: f64,
    /// Camera elevation in degrees above the xy plane.
    pub elevation_deg: f64,
    /// Field of view in degrees across the smaller side of the viewport.
    pub fov_deg: f64,
    /// The bounding sphere's projected disk has radius `fill` × half the viewport's smaller side.
    pub fill: f64,
    /// Samples per pixel along each axis (2 = 4 samples per pixel).
    pub supersample: u32,
    /// Draw the triangle edges.
    pub wireframe: bool,
    /// Edge width in output pixels.
    pub line_width: f64,
    /// Interpolate vertex normals (faces meeting at a crease sharper than about 50° stay flat).
    pub smooth: bool,
    /// Background colour.
    pub background: Rgb,
    /// Colour of the side the triangles' normals point to (counter-clockwise side).
    pub front_color: [f64; 3],
    /// Colour of the other side.
    pub back_color: [f64; 3],
    /// Colour by this field instead of `front_color`/`back_color`.
    pub field: Option<ScalarField>,
    /// Draw a colour bar when `field` is set.
    pub colorbar: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 640,
            height: 480,
            azimuth_deg: -60.0,
            elevation_deg: 25.0,
            fov_deg: 30.0,
            fill: 0.9,
            supersample: 2,
            wireframe: false,
            line_width: 1.0,
            smooth: true,
            background: [255, 255, 255],
            front_color: [0.55, 0.68, 0.88],
            back_color: [0.92, 0.64, 0.42],
            field: None,
            colorbar: true,
        }
    }
}

/// Why a mesh could not be rendered.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RenderError {
    /// The image would have no pixels, or too many.
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// There is no triangle with finite corners to draw.
    NoTriangles,
    /// A triangle refers to a vertex that does not exist.
    VertexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// The field has the wrong number of values.
    FieldLength {
        /// Values expected (vertices or triangles).
        expected: usize,
        /// Values given.
        got: usize,
    },
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RenderError::BadSize { width, height } => write!(
                f,
                "cannot render a {width}x{height} image: each side must be 1..={MAX_SIDE} pixels"
            ),
            RenderError::NoTriangles => write!(f, "the mesh has no triangle to draw"),
            RenderError::VertexOutOfRange {
                triangle,
                vertex,
                n_vertices,
            } => write!(
                f,
                "triangle {triangle} refers to vertex {vertex}, but there are {n_vertices} vertices"
            ),
            RenderError::FieldLength { expected, got } => {
                write!(f, "the colour field has {got} values, {expected} expected")
            }
        }
    }
}

impl std::error::Error for RenderError {}

/// Largest accepted image side in pixels.
pub const MAX_SIDE: u32 = 8192;

/// The camera: an eye point, an orthonormal frame and a focal length in (supersampled) pixels.
#[derive(Clone, Copy, Debug)]
struct Camera {
    eye: DVec3,
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    focal: f64,
    cx: f64,
    cy: f64,
}

impl Camera {
    /// Camera-space depth and screen position of `p`.
    fn project(&self, p: DVec3) -> (f64, [f64; 2]) {
        let q = p - self.eye;
        let z = q.dot(self.forward);
        let x = q.dot(self.right);
        let y = q.dot(self.up);
        (
            z,
            [self.cx + self.focal * x / z, self.cy - self.focal * y / z],
        )
    }
}

/// Renders `triangles` (indices into `positions`) to an RGBA image.
///
/// The camera looks at the centre of the bounding box of the drawn vertices from the direction
/// (`azimuth_deg`, `elevation_deg`), at the distance where the bounding sphere's projection is a
/// disk of radius `fill` × half the viewport's smaller side. Triangles with a non-finite corner are
/// skipped.
///
/// # Errors
/// [`RenderError`] for a bad size, an out-of-range index, a field of the wrong length, or nothing
/// to draw.
pub fn render(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    options: &RenderOptions,
) -> Result<Image, RenderError> {
    let (w, h) = (options.width, options.height);
    if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(RenderError::BadSize {
            width: w,
            height: h,
        });
    }
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= positions.len()) {
            return Err(RenderError::VertexOutOfRange {
                triangle: t,
                vertex: v,
                n_vertices: positions.len(),
            });
        }
    }
    if let Some(field) = &options.field {
        let expected = match field.location {
            FieldLocation::Vertex => positions.len(),
            FieldLocation::Face => triangles.len(),
        };
        if field.values.len() != expected {
            return Err(RenderError::FieldLength {
                expected,
                got: field.values.len(),
            });
        }
    }
    let finite = |t: &[u32; 3]| t.iter().all(|&v| positions[v as usize].is_finite());
    let drawn: Vec<usize> = (0..triangles.len())
        .filter(|&t| finite(&triangles[t]))
        .collect();
    if drawn.is_empty() {
        return Err(RenderError::NoTriangles);
    }

    // Colour range of the field over finite values.
    let range = options.field.as_ref().map(|f| {
        let (lo, hi) = f
            .values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if lo <= hi {
            (lo, hi)
        } else {
            (f64::NAN, f64::NAN)
        }
    });
    let show_bar = options.colorbar && options.field.is_some();
    let font = (h as f64 / 22.0).clamp(9.0, 15.0);
    let bar_labels = range.map(|(lo, hi)| colorbar_labels(lo, hi));
    let bar_panel = if show_bar {
        let label_w = bar_labels
            .as_ref()
            .map(|l| {
                l.iter()
                    .map(|(_, s)| text_width(s, font))
                    .fold(0.0, f64::max)
            })
            .unwrap_or(0.0);
        (label_w + 0.8 * font + 26.0).ceil().min(w as f64 * 0.5) as u32
    } else {
        0
    };

    // Supersampling: cap the sample count so huge images stay within memory.
    let mut ss = options.supersample.clamp(1, 4);
    while ss > 1 && (w as u64 * h as u64 * (ss * ss) as u64) > 40_000_000 {
        ss -= 1;
    }
    let (sw, sh) = (w * ss, h * ss);
    let view_w = (w - bar_panel) * ss;

    // Bounding sphere of the drawn vertices.
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &t in &drawn {
        for &v in &triangles[t] {
            lo = lo.min(positions[v as usize]);
            hi = hi.max(positions[v as usize]);
        }
    }
    let centre = 0.5 * (lo + hi);
    let mut radius = drawn
        .iter()
        .flat_map(|&t| triangles[t])
        .map(|v| (positions[v as usize] - centre).length())
        .fold(0.0, f64::max);
    if radius <= 0.0 || !radius.is_finite() {
        radius = 1.0;
    }
    let cam = camera(options, centre, radius, view_w as f64, sh as f64);

    let n_samples = sw as usize * sh as usize;
    let mut depth = vec![f64::INFINITY; n_samples];
    let bg = options.background.map(|c| c as f64 / 255.0);
    let mut color = vec![bg; n_samples];

    // Per-vertex normals: area-weighted face normals (the cross product's length is 2 × area).
    let mut vertex_normals = vec![DVec3::ZERO; positions.len()];
    if options.smooth {
        for &t in &drawn {
            let [a, b, c] = triangles[t].map(|v| positions[v as usize]);
            let n = (b - a).cross(c - a);
            for &v in &triangles[t] {
                vertex_normals[v as usize] += n;
            }
        }
        for n in &mut vertex_normals {
            *n = n.normalize_or_zero();
        }
    }

    let key = (-0.45 * cam.right + 0.65 * cam.up - 0.6 * cam.forward).normalize();
    let fill = (0.7 * cam.right - 0.15 * cam.up - 0.7 * cam.forward).normalize();
    let near = 1e-6 * radius;

    for &t in &drawn {
        let tri = triangles[t];
        let p = tri.map(|v| positions[v as usize]);
        let face_n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if face_n == DVec3::ZERO {
            continue;
        }
        let proj = p.map(|q| cam.project(q));
        if proj.iter().any(|(z, _)| *z <= near) {
            continue;
        }
        let s = proj.map(|(_, s)| s);
        let inv_z = proj.map(|(z, _)| 1.0 / z);
        let area2 = edge(s[0], s[1], s[2]);
        if area2.abs() < 1e-12 {
            continue;
        }
        // Which side faces the eye is constant over a planar triangle.
        let side = if face_n.dot(cam.eye - p[0]) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let corner_n = tri.map(|v| {
            let n = vertex_normals[v as usize];
            if options.smooth && n.dot(face_n) > 0.65 {
                n
            } else {
                face_n
            }
        });
        let base_const = if side > 0.0 {
            options.front_color
        } else {
            options.back_color
        };
        let field_vals: Option<[f64; 3]> = match (&options.field, range) {
            (Some(f), Some((lo, hi))) => {
                let norm = |v: f64| {
                    if !v.is_finite() || !lo.is_finite() {
                        f64::NAN
                    } else if hi > lo {
                        (v - lo) / (hi - lo)
                    } else {
                        0.5
                    }
                };
                Some(match f.location {
                    FieldLocation::Vertex => tri.map(|v| norm(f.values[v as usize])),
                    FieldLocation::Face => [norm(f.values[t]); 3],
                })
            }
            _ => None,
        };
        let xmin = s.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min);
        let xmax = s.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        let ymin = s.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min);
        let ymax = s.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max);
        let x0 = (xmin - 0.5).floor().max(0.0) as i64;
        let x1 = (xmax + 0.5).ceil().min(view_w as f64 - 1.0) as i64;
        let y0 = (ymin - 0.5).floor().max(0.0) as i64;
        let y1 = (ymax + 0.5).ceil().min(sh as f64 - 1.0) as i64;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = [x as f64 + 0.5, y as f64 + 0.5];
                let b = [
                    edge(s[1], s[2], c) / area2,
                    edge(s[2], s[0], c) / area2,
                    edge(s[0], s[1], c) / area2,
                ];
                if b.iter().any(|&v| v < -1e-9) {
                    continue;
                }
                let iz = b[0] * inv_z[0] + b[1] * inv_z[1] + b[2] * inv_z[2];
                let z = 1.0 / iz;
                let i = y as usize * sw as usize + x as usize;
                if z >= depth[i] {
                    continue;
                }
                depth[i] = z;
                // Perspective-correct barycentric weights.
                let l = [0, 1, 2].map(|k| b[k] * inv_z[k] * z);
                let pos = l[0] * p[0] + l[1] * p[1] + l[2] * p[2];
                let v = (cam.eye - pos).normalize_or_zero();
                let mut n = (l[0] * corner_n[0] + l[1] * corner_n[1] + l[2] * corner_n[2])
                    .normalize_or_zero()
                    * side;
                if n.dot(v) <= 0.0 {
                    n = face_n * side;
                }
                let base = match field_vals {
                    Some(fv) => {
                        let c = viridis(l[0] * fv[0] + l[1] * fv[1] + l[2] * fv[2]);
                        if side > 0.0 {
                            c
                        } else {
                            c.map(|x| 0.55 * x + 0.1)
                        }
                    }
                    None => base_const,
                };
                color[i] = shade(base, n, v, key, fill, field_vals.is_some());
            }
        }
    }

    if options.wireframe {
        draw_edges(
            positions,
            triangles,
            &drawn,
            &cam,
            radius,
            options.line_width * ss as f64,
            (view_w, sh),
            &depth,
            &mut color,
            sw,
        );
    }

    // Resolve: average the ss × ss samples of each pixel.
    let mut img = Image::new(w, h, options.background);
    let inv = 1.0 / (ss * ss) as f64;
    for y in 0..h {
        for x in 0..(w - bar_panel) {
            let mut acc = [0.0; 3];
            for sy in 0..ss {
                for sx in 0..ss {
                    let i = (y * ss + sy) as usize * sw as usize + (x * ss + sx) as usize;
                    for k in 0..3 {
                        acc[k] += color[i][k];
                    }
                }
            }
            let o = (y as usize * w as usize + x as usize) * 4;
            let px = to_rgb8(acc.map(|a| a * inv));
            img.pixels[o..o + 3].copy_from_slice(&px);
        }
    }

    if show_bar {
        if let (Some(field), Some(labels)) = (&options.field, bar_labels) {
            draw_colorbar(&mut img, w - bar_panel, font, &field.label, &labels);
        }
    }
    Ok(img)
}

/// Places the camera so that the sphere (`centre`, `radius`) projects to a disk of radius
/// `fill` × half the smaller viewport side, centred in the viewport.
fn camera(o: &RenderOptions, centre: DVec3, radius: f64, vw: f64, vh: f64) -> Camera {
    let fov = o.fov_deg.clamp(1.0, 150.0).to_radians();
    let half_tan = (0.5 * fov).tan();
    // The silhouette of a sphere seen from distance d has half-angle asin(r/d); its image on the
    // screen plane has radius focal · tan(asin(r/d)). Pick d so that this is fill · (min side)/2.
    let tau = o.fill.clamp(0.05, 1.0) * half_tan;
    let dist = radius * (1.0 + tau * tau).sqrt() / tau;
    let (az, el) = (o.azimuth_deg.to_radians(), o.elevation_deg.to_radians());
    let dir = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let forward = -dir;
    let mut right = forward.cross(DVec3::Z);
    if right.length() < 1e-9 {
        // Looking straight up or down: keep +y pointing up on screen.
        right = forward.cross(DVec3::Y);
    }
    let right = right.normalize();
    let up = right.cross(forward);
    Camera {
        eye: centre + dist * dir,
        right,
        up,
        forward,
        focal: 0.5 * vw.min(vh) / half_tan,
        cx: 0.5 * vw,
        cy: 0.5 * vh,
    }
}

/// Twice the signed area of (a, b, c) in screen coordinates.
fn edge(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Two-light Lambert shading with a white Blinn–Phong highlight from the key light.
fn shade(base: [f64; 3], n: DVec3, v: DVec3, key: DVec3, fill: DVec3, field: bool) -> [f64; 3] {
    let diffuse = 0.8 * n.dot(key).max(0.0) + 0.3 * n.dot(fill).max(0.0);
    // A colour field keeps more ambient light so its values stay readable in shadow.
    let ambient = if field { 0.38 } else { 0.25 };
    let h = (key + v).normalize_or_zero();
    let spec = 0.22 * n.dot(h).max(0.0).powi(48);
    let k = ambient + (1.0 - ambient) * diffuse.min(1.0);
    base.map(|c| (c * k + spec).min(1.0))
}

/// Draws every distinct edge once, depth-tested against the filled surface.
#[allow(clippy::too_many_arguments)]
fn draw_edges(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    drawn: &[usize],
    cam: &Camera,
    radius: f64,
    width: f64,
    (vw, vh): (u32, u32),
    depth: &[f64],
    color: &mut [[f64; 3]],
    stride: u32,
) {
    let mut edges = HashSet::new();
    for &t in drawn {
        let tri = triangles[t];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a != b {
                edges.insert((a.min(b), a.max(b)));
            }
        }
    }
    let mut edges: Vec<_> = edges.into_iter().collect();
    edges.sort_unstable();
    let ink = [0.08, 0.10, 0.16];
    let half = 0.5 * width.max(0.5);
    for (a, b) in edges {
        let (za, sa) = cam.project(positions[a as usize]);
        let (zb, sb) = cam.project(positions[b as usize]);
        if za <= 0.0 || zb <= 0.0 {
            continue;
        }
        let pad = half + 1.0;
        let x0 = (sa[0].min(sb[0]) - pad).floor().max(0.0) as i64;
        let x1 = (sa[0].max(sb[0]) + pad).ceil().min(vw as f64) as i64;
        let y0 = (sa[1].min(sb[1]) - pad).floor().max(0.0) as i64;
        let y1 = (sa[1].max(sb[1]) + pad).ceil().min(vh as f64) as i64;
        let (dx, dy) = (sb[0] - sa[0], sb[1] - sa[1]);
        let len2 = dx * dx + dy * dy;
        for y in y0..y1 {
            for x in x0..x1 {
                let c = [x as f64 + 0.5, y as f64 + 0.5];
                let t = if len2 > 0.0 {
                    (((c[0] - sa[0]) * dx + (c[1] - sa[1]) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (qx, qy) = (sa[0] + t * dx - c[0], sa[1] + t * dy - c[1]);
                let d = (qx * qx + qy * qy).sqrt();
                let cov = (half + 0.5 - d).clamp(0.0, 1.0);
                if cov <= 0.0 {
                    continue;
                }
                // 1/z is affine in screen space along the projected segment.
                let z = 1.0 / ((1.0 - t) / za + t / zb);
                let i = y as usize * stride as usize + x as usize;
                // Bias: a fraction of the model size plus the depth a steep (≈70°) face gains
                // over the line's half-width, so edges are not eaten by their own faces.
                let bias = 0.004 * radius + 3.0 * (half + 1.0) * z / cam.focal;
                if z <= depth[i] + bias {
                    let base = color[i];
                    let a = 0.85 * cov;
                    color[i] = [0, 1, 2].map(|k| base[k] + (ink[k] - base[k]) * a);
                }
            }
        }
    }
}

/// Tick values and labels for a colour bar over [lo, hi].
fn colorbar_labels(lo: f64, hi: f64) -> Vec<(f64, String)> {
    if !lo.is_finite() || !hi.is_finite() {
        return vec![(0.5, "no data".to_string())];
    }
    if hi <= lo {
        return vec![(0.5, format_value(lo, 0.0))];
    }
    let span = hi - lo;
    (0..=4)
        .map(|k| {
            let t = k as f64 / 4.0;
            (t, format_value(lo + t * span, span))
        })
        .collect()
}

/// Formats `v` with enough digits to tell apart values `span` apart (3 significant digits of the
/// span), in scientific notation for very large or small magnitudes.
pub fn format_value(v: f64, span: f64) -> String {
    let mag = v.abs().max(span.abs());
    if mag == 0.0 {
        return "0".to_string();
    }
    if !(1e-3..1e5).contains(&mag) {
        return format!("{v:.2e}");
    }
    let step = if span > 0.0 { span / 4.0 } else { mag };
    let decimals = (-(step.log10().floor()) + 1.0).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

/// Draws the colour bar in the panel starting at column `x0`.
fn draw_colorbar(img: &mut Image, x0: u32, font: f64, label: &str, labels: &[(f64, String)]) {
    let h = img.height as f64;
    let (top, bottom) = ((0.18 * h).max(font * 2.2), h - (0.12 * h).max(font));
    let bar_x = x0 as f64 + 6.0;
    let bar_w = 12.0;
    let ink = [40, 40, 48];
    let (y_top, y_bot) = (top.round() as i64, bottom.round() as i64);
    for y in y_top..y_bot {
        let t = 1.0 - (y - y_top) as f64 / ((y_bot - y_top).max(1) as f64);
        let c = to_rgb8(viridis(t));
        img.fill_rect(bar_x as i64, y, (bar_x + bar_w) as i64, y + 1, c);
    }
    // Frame.
    let (l, r) = (bar_x - 0.5, bar_x + bar_w + 0.5);
    let (t, b) = (y_top as f64 - 0.5, y_bot as f64 + 0.5);
    for (p, q) in [
        ([l, t], [r, t]),
        ([r, t], [r, b]),
        ([r, b], [l, b]),
        ([l, b], [l, t]),
    ] {
        img.line(p, q, 1.0, ink, 1.0);
    }
    for (tv, s) in labels {
        let y = y_bot as f64 - tv * (y_bot - y_top) as f64;
        img.line([r, y], [r + 4.0, y], 1.0, ink, 1.0);
        draw_text(img, s, r + 6.0, y, font, ink, HAlign::Left, VAlign::Middle);
    }
    let right = img.width as f64 - 3.0;
    let lw = text_width(label, font);
    let x = (right - lw).max(1.0).min(bar_x);
    draw_text(
        img,
        label,
        x,
        top - 0.9 * font,
        font,
        ink,
        HAlign::Left,
        VAlign::Baseline,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        (p, vec![[0, 1, 2], [0, 2, 3]])
    }

    fn covered(img: &Image) -> usize {
        img.pixels.chunks(4).filter(|p| p[..3] != [255; 3]).count()
    }

    #[test]
    fn a_square_seen_from_above_is_a_square() {
        let (p, t) = quad();
        let o = RenderOptions {
            width: 100,
            height: 100,
            elevation_deg: 90.0,
            ..RenderOptions::default()
        };
        let img = render(&p, &t, &o).unwrap();
        // The square's half-diagonal is the bounding radius; seen face-on its side is
        // √2 · 45 px ≈ 63.6 px (the camera is close enough that perspective does not matter
        // for a planar square facing it).
        let side =
            2f64.sqrt() * 45.0 * (1.0 / (1.0 + (0.9f64 * 15f64.to_radians().tan()).powi(2)).sqrt());
        let expected = side * side;
        let got = covered(&img) as f64;
        assert!(
            (got - expected).abs() < 0.06 * expected,
            "{got} vs {expected}"
        );
        assert_eq!(img.pixel(0, 0), Some([255, 255, 255, 255]));
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let (p, t) = quad();
        let o = RenderOptions::default();
        assert_eq!(render(&p, &[], &o), Err(RenderError::NoTriangles));
        assert!(matches!(
            render(&p, &[[0, 1, 9]], &o),
            Err(RenderError::VertexOutOfRange { vertex: 9, .. })
        ));
        let zero = RenderOptions {
            width: 0,
            ..o.clone()
        };
        assert!(matches!(
            render(&p, &t, &zero),
            Err(RenderError::BadSize { .. })
        ));
        let nan = vec![DVec3::splat(f64::NAN); 4];
        assert_eq!(render(&nan, &t, &o), Err(RenderError::NoTriangles));
        let field = RenderOptions {
            field: Some(ScalarField {
                values: vec![1.0],
                location: FieldLocation::Vertex,
                label: "x".into(),
            }),
            ..o
        };
        assert!(matches!(
            render(&p, &t, &field),
            Err(RenderError::FieldLength {
                expected: 4,
                got: 1
            })
        ));
    }

    #[test]
    fn constant_and_nan_fields_render() {
        let (p, t) = quad();
        for values in [
            vec![2.0; 4],
            vec![f64::NAN; 4],
            vec![0.0, 1.0, f64::NAN, 3.0],
        ] {
            let o = RenderOptions {
                width: 80,
                height: 60,
                field: Some(ScalarField {
                    values,
                    location: FieldLocation::Vertex,
                    label: "f".into(),
                }),
                ..RenderOptions::default()
            };
            let img = render(&p, &t, &o).unwrap();
            assert!(covered(&img) > 100);
        }
    }

    #[test]
    fn values_format_readably() {
        assert_eq!(format_value(0.5, 1.0), "0.50");
        assert_eq!(format_value(0.0, 0.0), "0");
        assert_eq!(format_value(12345678.0, 1.0), "1.23e7");
        assert_eq!(format_value(-0.0001, 0.1), "0.000");
    }
}
