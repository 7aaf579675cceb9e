//! Headless software renderer for triangle meshes: perspective camera framing the bounding
//! sphere, z-buffered rasterisation with supersampling, two-sided Lambert + Blinn–Phong shading,
//! depth-tested anti-aliased wireframe, and colouring by a per-vertex or per-face scalar field
//! with the viridis colormap and a colour bar.
//!
//! Any list of triangles renders, manifold or not (a triangle soup, a non-conforming mesh, a
//! surface with inconsistent orientation): nothing here needs connectivity beyond the indices.

use std::fmt;
use std::sync::{Mutex, PoisonError};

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
    render_on(positions, triangles, options, None)
}

/// [`render`] on `threads` threads, or on as many as suit the image and the machine.
fn render_on(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    options: &RenderOptions,
    threads: Option<usize>,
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
    let sh = h * ss;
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

    let scene = Scene {
        positions,
        triangles,
        options,
        field: options.field.as_ref().zip(range),
        vertex_normals,
        proj: positions.iter().map(|&p| cam.project(p)).collect(),
        key: (-0.45 * cam.right + 0.65 * cam.up - 0.6 * cam.forward).normalize(),
        fill: (0.7 * cam.right - 0.15 * cam.up - 0.7 * cam.forward).normalize(),
        near: 1e-6 * radius,
        radius,
        cam,
        ss: ss as usize,
        view_w: view_w as usize,
        view_px: (w - bar_panel) as usize,
        sh: sh as usize,
        half: 0.5 * (options.line_width * ss as f64).max(0.5),
    };
    let mut img = Image::new(w, h, options.background);
    scene.draw(&drawn, &mut img, threads);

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

/// Marks a sample that no triangle covers.
const NO_TRIANGLE: u32 = u32::MAX;

/// Wireframe colour.
const INK: [f64; 3] = [0.08, 0.10, 0.16];

/// Everything the rasteriser needs, fixed for the whole image.
///
/// The image is drawn in horizontal bands of whole pixel rows, small enough for their sample
/// buffers to stay in cache. In each band the fill pass keeps, per sample, the inverse depth 1/z
/// (0 where nothing is drawn) and the index of the nearest triangle; the wireframe pass
/// multiplies, per sample, the fraction of the surface colour that its edges let through; the
/// resolve pass then shades each visible sample once, blends in the ink and averages the samples
/// of each pixel.
struct Scene<'a> {
    positions: &'a [DVec3],
    triangles: &'a [[u32; 3]],
    options: &'a RenderOptions,
    /// The colour field with the range of its finite values.
    field: Option<(&'a ScalarField, (f64, f64))>,
    vertex_normals: Vec<DVec3>,
    /// Camera-space depth and screen position of each vertex.
    proj: Vec<(f64, [f64; 2])>,
    /// Directions towards the key and the fill light.
    key: DVec3,
    fill: DVec3,
    /// Triangles with a corner at this depth or nearer are not drawn.
    near: f64,
    radius: f64,
    cam: Camera,
    /// Samples per pixel along each axis.
    ss: usize,
    /// Width of the 3D view in samples (the colour bar panel is to its right).
    view_w: usize,
    /// Width of the 3D view in pixels.
    view_px: usize,
    /// Height in samples.
    sh: usize,
    /// Half the edge width in samples.
    half: f64,
}

/// A triangle's screen geometry and shading inputs.
struct Tri {
    /// Screen positions of the corners.
    s: [[f64; 2]; 3],
    /// 1 / (twice the signed screen area).
    inv_area2: f64,
    /// Per barycentric coordinate, 1 / its rate of change along x (infinite if it is constant
    /// along rows).
    inv_slope: [f64; 3],
    /// 1 / camera-space depth of the corners.
    inv_z: [f64; 3],
    /// Shading normals at the corners.
    corner_n: [DVec3; 3],
    face_n: DVec3,
    /// +1 if the eye sees the side the normal points to, −1 otherwise.
    side: f64,
    /// Normalised field values at the corners with a field, the side's base colour without.
    color: [f64; 3],
    /// Samples that may be covered: `x0..=x1`, `y0..=y1`.
    x0: i64,
    x1: i64,
    y0: i64,
    y1: i64,
}

impl Tri {
    /// The edge function opposite corner `k` goes from `s[k+1]` to `s[k+2]`.
    fn edge_ends(&self, k: usize) -> ([f64; 2], [f64; 2]) {
        (self.s[(k + 1) % 3], self.s[(k + 2) % 3])
    }

    /// The parts of the three edge functions that are constant along the sample row at `cy`.
    fn row(&self, cy: f64) -> [f64; 3] {
        [0, 1, 2].map(|k| {
            let (a, b) = self.edge_ends(k);
            (b[0] - a[0]) * (cy - a[1])
        })
    }

    /// Screen-space barycentric coordinates of `(cx, cy)`, with `row = self.row(cy)`.
    fn bary(&self, row: &[f64; 3], cx: f64) -> [f64; 3] {
        [0, 1, 2].map(|k| {
            let (a, b) = self.edge_ends(k);
            (row[k] - (b[1] - a[1]) * (cx - a[0])) * self.inv_area2
        })
    }

    /// A range of sample columns, within the bounding box, outside which no sample of the row
    /// passes the coverage test (each barycentric coordinate is affine in x, so each bounds x
    /// on one side; the range is widened by a sample against rounding).
    fn span(&self, row: &[f64; 3]) -> Option<(i64, i64)> {
        let (mut lo, mut hi) = (self.x0 as f64, self.x1 as f64);
        for (k, &r) in row.iter().enumerate() {
            let (a, b) = self.edge_ends(k);
            // b_k(cx) = beta + sigma · (cx − a_x).
            let beta = r * self.inv_area2;
            let sigma = -(b[1] - a[1]) * self.inv_area2;
            let at = a[0] + (-COVER_EPS - beta) * self.inv_slope[k];
            if sigma > 0.0 {
                lo = lo.max(floor(at - 0.5) - 1.0);
            } else if sigma < 0.0 {
                hi = hi.min(ceil(at - 0.5) + 1.0);
            } else if beta < -COVER_EPS {
                return None;
            }
        }
        (lo <= hi).then_some((lo as i64, hi as i64))
    }
}

/// A sample is covered when no barycentric coordinate is below −`COVER_EPS`, so that the
/// triangles sharing an edge leave no gap between them.
const COVER_EPS: f64 = 1e-9;

/// A projected wireframe edge.
struct Segment {
    /// Screen position of the first end.
    sa: [f64; 2],
    /// Screen vector from the first end to the second.
    d: [f64; 2],
    len: f64,
    /// 1 / len², or 0 if the ends project to the same point.
    inv_len2: f64,
    /// 1 / `d`, per axis.
    inv_d: [f64; 2],
    /// 1 / camera-space depth of the ends.
    inv_za: f64,
    inv_zb: f64,
    /// Samples that may be covered: `x0..=x1`, `y0..=y1`.
    x0: i64,
    x1: i64,
    y0: i64,
    y1: i64,
}

/// Rounding allowance, in samples, when bounding the samples a shape can cover.
const SLACK: f64 = 1e-6;

/// `x.floor()` for the finite values of a sample range; saturates far outside it and maps NaN to
/// 0, which the callers then clamp. (Without SSE4.1, `f64::floor` is a library call.)
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `x.ceil()` on the same terms as [`floor`].
fn ceil(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// Item indices grouped by band, each band's items in input order (a counting sort).
struct Bins {
    start: Vec<usize>,
    items: Vec<u32>,
}

impl Bins {
    /// `spans` lists each item with the first and last band it meets.
    fn new(n_bands: usize, spans: &[(u32, usize, usize)]) -> Bins {
        let mut start = vec![0; n_bands + 1];
        for &(_, b0, b1) in spans {
            for b in b0..=b1 {
                start[b + 1] += 1;
            }
        }
        for b in 0..n_bands {
            start[b + 1] += start[b];
        }
        let mut next = start.clone();
        let mut items = vec![0; start[n_bands]];
        for &(item, b0, b1) in spans {
            for b in b0..=b1 {
                items[next[b]] = item;
                next[b] += 1;
            }
        }
        Bins { start, items }
    }

    fn get(&self, band: usize) -> &[u32] {
        &self.items[self.start[band]..self.start[band + 1]]
    }
}

impl Scene<'_> {
    /// Rasterises, shades and resolves the drawn triangles (and their edges) into `img`, on
    /// `threads` threads (`None`: as many as suit the image and the machine).
    fn draw(&self, drawn: &[usize], img: &mut Image, threads: Option<usize>) {
        let (ss, vw) = (self.ss, self.view_w);
        let band_rows = (BAND_ROWS / ss).max(1) * ss;
        let n_bands = self.sh.div_ceil(band_rows);
        let bands = |y0: i64, y1: i64| (y0 as usize / band_rows, y1 as usize / band_rows);

        let tri_spans: Vec<_> = drawn
            .iter()
            .filter_map(|&t| {
                let (_, _, [_, _, y0, y1]) = self.screen(t)?;
                let (b0, b1) = bands(y0, y1);
                Some((t as u32, b0, b1))
            })
            .collect();
        let tri_bins = Bins::new(n_bands, &tri_spans);
        drop(tri_spans);
        let wireframe = self.options.wireframe;
        let edges = if wireframe {
            self.edges(drawn)
        } else {
            Vec::new()
        };
        let edge_spans: Vec<_> = (0..edges.len())
            .filter_map(|e| {
                let seg = self.segment(edges[e])?;
                let (b0, b1) = bands(seg.y0, seg.y1);
                Some((e as u32, b0, b1))
            })
            .collect();
        let edge_bins = Bins::new(n_bands, &edge_spans);
        drop(edge_spans);

        // The bands are independent: the workers take them in turn, each with its own buffers
        // and the band's rows of the image.
        let row_bytes = img.width as usize * 4;
        let work = Mutex::new(
            img.pixels
                .chunks_mut(band_rows / ss * row_bytes)
                .enumerate(),
        );
        let worker = || {
            let n_buf = band_rows * vw;
            let mut buf = BandBuffers {
                inv_depth: vec![0.0; n_buf],
                index: vec![NO_TRIANGLE; n_buf],
                remain: vec![1.0; if wireframe { n_buf } else { 0 }],
                tris: Vec::new(),
            };
            loop {
                let next = work.lock().unwrap_or_else(PoisonError::into_inner).next();
                let Some((band, out)) = next else {
                    break;
                };
                let lo = band * band_rows;
                let hi = (lo + band_rows).min(self.sh);
                self.band(lo, hi, &tri_bins, band, &edges, &edge_bins, &mut buf, out);
            }
        };
        let threads = match threads {
            Some(n) => n,
            None if self.sh * vw < PARALLEL_SAMPLES => 1,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
        .clamp(1, MAX_THREADS.min(n_bands));
        std::thread::scope(|s| {
            for _ in 1..threads {
                // A worker that cannot be started leaves its bands to the others.
                let _ = std::thread::Builder::new().spawn_scoped(s, worker);
            }
            worker();
        });
    }

    /// Draws the sample rows `lo..hi` (band `band` of the bins) into `out`, their pixel rows.
    #[allow(clippy::too_many_arguments)]
    fn band(
        &self,
        lo: usize,
        hi: usize,
        tri_bins: &Bins,
        band: usize,
        edges: &[[u32; 2]],
        edge_bins: &Bins,
        buf: &mut BandBuffers,
        out: &mut [u8],
    ) {
        let n = (hi - lo) * self.view_w;
        buf.inv_depth[..n].fill(0.0);
        buf.index[..n].fill(NO_TRIANGLE);
        let n_remain = n.min(buf.remain.len());
        buf.remain[..n_remain].fill(1.0);
        buf.tris.clear();
        buf.tris.extend(
            tri_bins
                .get(band)
                .iter()
                .filter_map(|&t| self.triangle(t as usize)),
        );
        for (k, tri) in buf.tris.iter().enumerate() {
            self.fill_triangle(tri, k as u32, lo, hi, &mut buf.inv_depth, &mut buf.index);
        }
        for &e in edge_bins.get(band) {
            if let Some(seg) = self.segment(edges[e as usize]) {
                self.draw_segment(&seg, lo, hi, &buf.inv_depth, &mut buf.remain);
            }
        }
        self.resolve(lo, hi, buf, out);
    }

    /// The unit normal, twice the signed screen area and the sample bounding box
    /// `[x0, x1, y0, y1]` of triangle `t`, or `None` if it is degenerate, crosses the near plane
    /// or lies outside the view.
    fn screen(&self, t: usize) -> Option<(DVec3, f64, [i64; 4])> {
        let tri = self.triangles[t];
        let p = tri.map(|v| self.positions[v as usize]);
        let face_n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if face_n == DVec3::ZERO {
            return None;
        }
        let proj = tri.map(|v| self.proj[v as usize]);
        if proj.iter().any(|(z, _)| *z <= self.near) {
            return None;
        }
        let s = proj.map(|(_, s)| s);
        let area2 = edge(s[0], s[1], s[2]);
        if area2.abs() < 1e-12 {
            return None;
        }
        let xmin = s.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min);
        let xmax = s.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        let ymin = s.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min);
        let ymax = s.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max);
        let x0 = floor(xmin - 0.5).max(0.0) as i64;
        let x1 = ceil(xmax + 0.5).min(self.view_w as f64 - 1.0) as i64;
        let y0 = floor(ymin - 0.5).max(0.0) as i64;
        let y1 = ceil(ymax + 0.5).min(self.sh as f64 - 1.0) as i64;
        (x0 <= x1 && y0 <= y1).then_some((face_n, area2, [x0, x1, y0, y1]))
    }

    /// The screen geometry and shading inputs of triangle `t`, or `None` if [`Scene::screen`]
    /// rejects it.
    fn triangle(&self, t: usize) -> Option<Tri> {
        let (face_n, area2, [x0, x1, y0, y1]) = self.screen(t)?;
        let tri = self.triangles[t];
        let proj = tri.map(|v| self.proj[v as usize]);
        let s = proj.map(|(_, s)| s);
        let p0 = self.positions[tri[0] as usize];
        // Which side faces the eye is constant over a planar triangle.
        let side = if face_n.dot(self.cam.eye - p0) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let smooth = self.options.smooth;
        let corner_n = tri.map(|v| {
            let n = self.vertex_normals[v as usize];
            if smooth && n.dot(face_n) > 0.65 {
                n
            } else {
                face_n
            }
        });
        let color = match self.field {
            Some((f, (lo, hi))) => {
                let norm = |v: f64| {
                    if !v.is_finite() || !lo.is_finite() {
                        f64::NAN
                    } else if hi > lo {
                        (v - lo) / (hi - lo)
                    } else {
                        0.5
                    }
                };
                match f.location {
                    FieldLocation::Vertex => tri.map(|v| norm(f.values[v as usize])),
                    FieldLocation::Face => [norm(f.values[t]); 3],
                }
            }
            None if side > 0.0 => self.options.front_color,
            None => self.options.back_color,
        };
        let inv_area2 = 1.0 / area2;
        Some(Tri {
            s,
            inv_area2,
            inv_slope: [0, 1, 2].map(|k| {
                let (a, b) = (s[(k + 1) % 3], s[(k + 2) % 3]);
                1.0 / (-(b[1] - a[1]) * inv_area2)
            }),
            inv_z: proj.map(|(z, _)| 1.0 / z),
            corner_n,
            face_n,
            side,
            color,
            x0,
            x1,
            y0,
            y1,
        })
    }

    /// Depth-tests the samples of `tri` in rows `lo..hi`, recording `k` where it is nearest (the
    /// first triangle drawn wins a tie).
    fn fill_triangle(
        &self,
        tri: &Tri,
        k: u32,
        lo: usize,
        hi: usize,
        inv_depth: &mut [f32],
        index: &mut [u32],
    ) {
        for y in tri.y0.max(lo as i64)..=tri.y1.min(hi as i64 - 1) {
            let row = tri.row(y as f64 + 0.5);
            let Some((xa, xb)) = tri.span(&row) else {
                continue;
            };
            let base = (y as usize - lo) * self.view_w;
            for x in xa..=xb {
                let b = tri.bary(&row, x as f64 + 0.5);
                if b.iter().any(|&v| v < -COVER_EPS) {
                    continue;
                }
                // 1/z is affine in screen space; nearer is larger.
                let iz = (b[0] * tri.inv_z[0] + b[1] * tri.inv_z[1] + b[2] * tri.inv_z[2]) as f32;
                let i = base + x as usize;
                if iz <= inv_depth[i] {
                    continue;
                }
                inv_depth[i] = iz;
                index[i] = k;
            }
        }
    }

    /// The colour of `tri` at the sample centre `(cx, cy)`, seen from the unit direction `v`.
    fn shade_sample(&self, tri: &Tri, cx: f64, cy: f64, v: DVec3) -> [f64; 3] {
        let b = tri.bary(&tri.row(cy), cx);
        let z = 1.0 / (b[0] * tri.inv_z[0] + b[1] * tri.inv_z[1] + b[2] * tri.inv_z[2]);
        // Perspective-correct barycentric weights.
        let l = [0, 1, 2].map(|k| b[k] * tri.inv_z[k] * z);
        let cn = &tri.corner_n;
        let mut n = (l[0] * cn[0] + l[1] * cn[1] + l[2] * cn[2]).normalize_or_zero() * tri.side;
        if n.dot(v) <= 0.0 {
            n = tri.face_n * tri.side;
        }
        let base = if self.field.is_some() {
            let fv = tri.color;
            let c = viridis(l[0] * fv[0] + l[1] * fv[1] + l[2] * fv[2]);
            if tri.side > 0.0 {
                c
            } else {
                c.map(|x| 0.55 * x + 0.1)
            }
        } else {
            tri.color
        };
        shade(base, n, v, self.key, self.fill, self.field.is_some())
    }

    /// The distinct edges of the drawn triangles as (smaller, larger) vertex pairs, sorted.
    fn edges(&self, drawn: &[usize]) -> Vec<[u32; 2]> {
        let sides = |t: usize| {
            let tri = self.triangles[t];
            [0, 1, 2]
                .map(|k| (tri[k], tri[(k + 1) % 3]))
                .into_iter()
                .filter(|(a, b)| a != b)
                .map(|(a, b)| (a.min(b), a.max(b)))
        };
        // Bucket the larger vertex of each edge under the smaller one (a counting sort), then
        // sort and deduplicate within each bucket, which holds a handful of entries.
        let n = self.positions.len();
        let mut start = vec![0usize; n + 1];
        for &t in drawn {
            for (a, _) in sides(t) {
                start[a as usize + 1] += 1;
            }
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut next = start.clone();
        let mut other = vec![0u32; start[n]];
        for &t in drawn {
            for (a, b) in sides(t) {
                other[next[a as usize]] = b;
                next[a as usize] += 1;
            }
        }
        let mut edges = Vec::with_capacity(other.len() / 2 + 1);
        for a in 0..n {
            let bucket = &mut other[start[a]..start[a + 1]];
            bucket.sort_unstable();
            let mut prev = None;
            for &b in bucket.iter() {
                if prev != Some(b) {
                    edges.push([a as u32, b]);
                    prev = Some(b);
                }
            }
        }
        edges
    }

    /// The projected edge `[a, b]` with the samples it may cover, or `None` if it is behind the
    /// eye or outside the view.
    fn segment(&self, [a, b]: [u32; 2]) -> Option<Segment> {
        let (za, sa) = self.proj[a as usize];
        let (zb, sb) = self.proj[b as usize];
        if za <= 0.0 || zb <= 0.0 {
            return None;
        }
        // Coverage is positive at sample centres closer than `reach` to the segment.
        let reach = self.half + 0.5;
        let first = |lo: f64| ceil(lo - reach - 0.5 - SLACK).max(0.0) as i64;
        let last = |hi: f64, n: usize| floor(hi + reach - 0.5 + SLACK).min(n as f64 - 1.0) as i64;
        let (x0, x1) = (first(sa[0].min(sb[0])), last(sa[0].max(sb[0]), self.view_w));
        let (y0, y1) = (first(sa[1].min(sb[1])), last(sa[1].max(sb[1]), self.sh));
        let d = [sb[0] - sa[0], sb[1] - sa[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        (x0 <= x1 && y0 <= y1).then_some(Segment {
            sa,
            d,
            len: len2.sqrt(),
            inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 },
            inv_d: d.map(|v| 1.0 / v),
            inv_za: 1.0 / za,
            inv_zb: 1.0 / zb,
            x0,
            x1,
            y0,
            y1,
        })
    }

    /// Blends the anti-aliased edge `seg` into the samples of rows `lo..hi` where it is not
    /// hidden by the surface.
    ///
    /// Blending ink with opacity a turns a colour c into c + (ink − c)·a, so that after
    /// opacities a₁ … aₙ the colour is ink + (c − ink)·Π(1 − aᵢ): only the product, kept in
    /// `remain`, needs storing, and the surface colour can be shaded afterwards.
    fn draw_segment(
        &self,
        seg: &Segment,
        lo: usize,
        hi: usize,
        inv_depth: &[f32],
        remain: &mut [f32],
    ) {
        let (sa, [dx, dy], len, half) = (seg.sa, seg.d, seg.len, self.half);
        let reach = half + 0.5;
        // The edge shows where z ≤ depth + bias with bias = c + k·z: a fraction of the model size
        // plus the depth a steep (≈70°) face gains over the line's half-width, so edges are not
        // eaten by their own faces. With the inverse depths iz = 1/z of the edge and is of the
        // surface (0 for the background) that is (1 − k)·is ≤ iz·(1 + c·is), without a division.
        let c = 0.004 * self.radius;
        let k = 3.0 * (half + 1.0) / self.cam.focal;
        for y in seg.y0.max(lo as i64)..=seg.y1.min(hi as i64 - 1) {
            let cy = y as f64 + 0.5;
            let ey = cy - sa[1];
            let (mut from, mut to) = (seg.x0 as f64, seg.x1 as f64);
            // Narrows the row to the samples with centre cx between p and q.
            let mut clip = |p: f64, q: f64| {
                from = from.max(ceil(p.min(q) - 0.5 - SLACK));
                to = to.min(floor(p.max(q) - 0.5 + SLACK));
            };
            // The capsule lies in the rectangle −reach < along < len + reach, |across| < reach
            // about the segment, where along·len = (cx − sa)·dx + ey·dy and
            // across·len = (cx − sa)·dy − ey·dx are affine in cx along the row.
            if dy != 0.0 {
                clip(
                    sa[0] + (ey * dx - reach * len) * seg.inv_d[1],
                    sa[0] + (ey * dx + reach * len) * seg.inv_d[1],
                );
            }
            if dx != 0.0 {
                clip(
                    sa[0] + (-reach * len - ey * dy) * seg.inv_d[0],
                    sa[0] + ((len + reach) * len - ey * dy) * seg.inv_d[0],
                );
            }
            if from > to {
                continue;
            }
            let (from, to) = (from as usize, to as usize);
            let base = (y as usize - lo) * self.view_w;
            let range = base + from..=base + to;
            // Without branches: a sample the edge does not cover, or where it is hidden, gets
            // the factor 1, which leaves it unchanged.
            for (x, (r, &is)) in
                (from..).zip(remain[range.clone()].iter_mut().zip(&inv_depth[range]))
            {
                let cx = x as f64 + 0.5;
                // The parameter of the nearest point of the segment (0 for a point).
                let t = (((cx - sa[0]) * dx + ey * dy) * seg.inv_len2).clamp(0.0, 1.0);
                let (qx, qy) = (sa[0] + t * dx - cx, sa[1] + t * dy - cy);
                let cov = (reach - (qx * qx + qy * qy).sqrt()).clamp(0.0, 1.0);
                // 1/z is affine in screen space along the projected segment.
                let iz = (1.0 - t) * seg.inv_za + t * seg.inv_zb;
                let is = is as f64;
                let a = if (1.0 - k) * is <= iz * (1.0 + c * is) {
                    0.85 * cov
                } else {
                    0.0
                };
                *r = (*r as f64 * (1.0 - a)) as f32;
            }
        }
    }

    /// Shades the visible samples of rows `lo..hi`, blends their edges and averages each pixel's
    /// samples into `out`, the band's pixel rows.
    fn resolve(&self, lo: usize, hi: usize, buf: &BandBuffers, out: &mut [u8]) {
        let (ss, vw, cam) = (self.ss, self.view_w, &self.cam);
        let bg = self.options.background.map(|c| c as f64 / 255.0);
        let inv = 1.0 / (ss * ss) as f64;
        let row_bytes = out.len() / ((hi - lo) / ss);
        let inv_focal = 1.0 / cam.focal;
        for py in lo / ss..hi / ss {
            // The eye ray through the sample (cx, cy) has the direction
            // forward + u·right − w·up with u = (cx − cam.cx)/focal and w = (cy − cam.cy)/focal;
            // `ray_row` is its part constant along each sample row.
            let mut ray_row = [DVec3::ZERO; 4];
            for (sy, r) in ray_row.iter_mut().enumerate().take(ss) {
                let cy = (py * ss + sy) as f64 + 0.5;
                *r = cam.forward - ((cy - cam.cy) * inv_focal) * cam.up;
            }
            let o_row = (py - lo / ss) * row_bytes;
            for px in 0..self.view_px {
                let mut acc = [0.0; 3];
                for (sy, &ray_y) in ray_row.iter().enumerate().take(ss) {
                    let y = py * ss + sy;
                    let base = (y - lo) * vw;
                    for x in px * ss..(px + 1) * ss {
                        let i = base + x;
                        let mut c = match buf.index[i] {
                            NO_TRIANGLE => bg,
                            k => {
                                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                                // The shaded point lies on the eye ray through the sample, so the
                                // direction to the eye is the reversed ray direction.
                                let ray = ray_y + ((cx - cam.cx) * inv_focal) * cam.right;
                                let v = -ray.normalize_or_zero();
                                self.shade_sample(&buf.tris[k as usize], cx, cy, v)
                            }
                        };
                        if let Some(&r) = buf.remain.get(i) {
                            let r = r as f64;
                            c = [0, 1, 2].map(|k| INK[k] + (c[k] - INK[k]) * r);
                        }
                        for k in 0..3 {
                            acc[k] += c[k];
                        }
                    }
                }
                let o = o_row + px * 4;
                out[o..o + 3].copy_from_slice(&to_rgb8(acc.map(|a| a * inv)));
            }
        }
    }
}

/// Sample rows per band, rounded down to whole pixels.
const BAND_ROWS: usize = 32;

/// Images with fewer samples are drawn on one thread.
const PARALLEL_SAMPLES: usize = 1 << 18;

/// Most threads drawing one image.
const MAX_THREADS: usize = 8;

/// A worker's buffers for one band of samples.
struct BandBuffers {
    /// 1/z of the nearest triangle, 0 where there is none.
    inv_depth: Vec<f32>,
    /// Index into `tris` of the nearest triangle, or [`NO_TRIANGLE`].
    index: Vec<u32>,
    /// Fraction of the surface colour the edges let through (empty without wireframe).
    remain: Vec<f32>,
    /// The band's triangles.
    tris: Vec<Tri>,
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

    /// The straightforward renderer the banded one must agree with: every triangle shaded into
    /// a colour buffer wherever it passes the depth test, then every edge blended over that
    /// buffer in turn, each over the whole image. Needs `colorbar: false` and a small image.
    fn reference(p: &[DVec3], tris: &[[u32; 3]], o: &RenderOptions) -> Image {
        let ss = o.supersample;
        let (sw, sh) = (o.width * ss, o.height * ss);
        let (mut lo, mut hi) = (p[0], p[0]);
        for &q in p {
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let centre = 0.5 * (lo + hi);
        let radius = p.iter().map(|&q| (q - centre).length()).fold(0.0, f64::max);
        let cam = camera(o, centre, radius, sw as f64, sh as f64);
        let key = (-0.45 * cam.right + 0.65 * cam.up - 0.6 * cam.forward).normalize();
        let fill = (0.7 * cam.right - 0.15 * cam.up - 0.7 * cam.forward).normalize();
        let mut vn = vec![DVec3::ZERO; p.len()];
        for t in tris {
            let n =
                (p[t[1] as usize] - p[t[0] as usize]).cross(p[t[2] as usize] - p[t[0] as usize]);
            for &v in t {
                vn[v as usize] += n;
            }
        }
        let field = o.field.as_ref().map(|f| {
            let finite = f.values.iter().filter(|v| v.is_finite());
            let lo = finite.clone().fold(f64::INFINITY, |a, &b| a.min(b));
            let hi = finite.fold(f64::NEG_INFINITY, |a, &b| a.max(b));
            let norm = move |v: f64| {
                if v.is_finite() {
                    (v - lo) / (hi - lo)
                } else {
                    f64::NAN
                }
            };
            (f, norm)
        });
        let bg = o.background.map(|c| c as f64 / 255.0);
        let n = (sw * sh) as usize;
        let (mut depth, mut color) = (vec![f64::INFINITY; n], vec![bg; n]);
        for (t, tri) in tris.iter().enumerate() {
            let q = tri.map(|v| p[v as usize]);
            let face_n = (q[1] - q[0]).cross(q[2] - q[0]).normalize();
            let (z, s) = (q.map(|x| cam.project(x).0), q.map(|x| cam.project(x).1));
            let area2 = edge(s[0], s[1], s[2]);
            let side = if face_n.dot(cam.eye - q[0]) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            let cn = tri.map(|v| {
                let m = vn[v as usize].normalize();
                if o.smooth && m.dot(face_n) > 0.65 {
                    m
                } else {
                    face_n
                }
            });
            for i in 0..n {
                let c = [(i as u32 % sw) as f64 + 0.5, (i as u32 / sw) as f64 + 0.5];
                let b = [
                    edge(s[1], s[2], c) / area2,
                    edge(s[2], s[0], c) / area2,
                    edge(s[0], s[1], c) / area2,
                ];
                let zs = 1.0 / (b[0] / z[0] + b[1] / z[1] + b[2] / z[2]);
                if b.iter().any(|&v| v < -1e-9) || zs >= depth[i] {
                    continue;
                }
                depth[i] = zs;
                let l = [0, 1, 2].map(|k| b[k] / z[k] * zs);
                let v = (cam.eye - (l[0] * q[0] + l[1] * q[1] + l[2] * q[2])).normalize();
                let mut nn = (l[0] * cn[0] + l[1] * cn[1] + l[2] * cn[2]).normalize() * side;
                if nn.dot(v) <= 0.0 {
                    nn = face_n * side;
                }
                let base = match &field {
                    Some((f, norm)) => {
                        let fv = match f.location {
                            FieldLocation::Vertex => tri.map(|v| norm(f.values[v as usize])),
                            FieldLocation::Face => [norm(f.values[t]); 3],
                        };
                        let c = viridis(l[0] * fv[0] + l[1] * fv[1] + l[2] * fv[2]);
                        if side > 0.0 {
                            c
                        } else {
                            c.map(|x| 0.55 * x + 0.1)
                        }
                    }
                    None if side > 0.0 => o.front_color,
                    None => o.back_color,
                };
                color[i] = shade(base, nn, v, key, fill, field.is_some());
            }
        }
        if o.wireframe {
            let mut edges = std::collections::BTreeSet::new();
            for t in tris {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    edges.insert((a.min(b), a.max(b)));
                }
            }
            let half = 0.5 * (o.line_width * ss as f64).max(0.5);
            for (a, b) in edges {
                let ((za, sa), (zb, sb)) = (cam.project(p[a as usize]), cam.project(p[b as usize]));
                let (dx, dy) = (sb[0] - sa[0], sb[1] - sa[1]);
                for i in 0..n {
                    let c = [(i as u32 % sw) as f64 + 0.5, (i as u32 / sw) as f64 + 0.5];
                    let t = (((c[0] - sa[0]) * dx + (c[1] - sa[1]) * dy) / (dx * dx + dy * dy))
                        .clamp(0.0, 1.0);
                    let d = (sa[0] + t * dx - c[0]).hypot(sa[1] + t * dy - c[1]);
                    let cov = (half + 0.5 - d).clamp(0.0, 1.0);
                    let z = 1.0 / ((1.0 - t) / za + t / zb);
                    let bias = 0.004 * radius + 3.0 * (half + 1.0) * z / cam.focal;
                    if cov > 0.0 && z <= depth[i] + bias {
                        let a = 0.85 * cov;
                        color[i] = [0, 1, 2].map(|k| color[i][k] + (INK[k] - color[i][k]) * a);
                    }
                }
            }
        }
        let mut img = Image::new(o.width, o.height, o.background);
        for y in 0..o.height {
            for x in 0..o.width {
                let mut acc = [0.0; 3];
                for (sx, sy) in (0..ss).flat_map(|sx| (0..ss).map(move |sy| (sx, sy))) {
                    let c = color[((y * ss + sy) * sw + x * ss + sx) as usize];
                    acc = [0, 1, 2].map(|k| acc[k] + c[k]);
                }
                let o = ((y * o.width + x) * 4) as usize;
                let px = to_rgb8(acc.map(|a| a / (ss * ss) as f64));
                img.pixels[o..o + 3].copy_from_slice(&px);
            }
        }
        img
    }

    /// Largest per-channel difference and number of differing pixels.
    fn difference(a: &Image, b: &Image) -> (u8, usize) {
        assert_eq!((a.width, a.height), (b.width, b.height));
        let per_pixel = a
            .pixels
            .chunks(4)
            .zip(b.pixels.chunks(4))
            .map(|(p, q)| p.iter().zip(q).map(|(x, y)| x.abs_diff(*y)).max().unwrap());
        per_pixel.fold((0, 0), |(m, n), d| (m.max(d), n + usize::from(d > 0)))
    }

    /// Three triangles, two sharing an edge, the third floating in front of them facing the
    /// other way, so that the picture has hidden parts, both sides and crossing edges.
    fn overlapping() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.05, 0.0),
            DVec3::new(0.2, 1.0, 0.1),
            DVec3::new(1.1, 0.9, 0.25),
            DVec3::new(0.31, 0.17, 0.33),
            DVec3::new(0.47, 1.13, 0.41),
            DVec3::new(1.23, 0.52, 0.27),
        ];
        (p, vec![[0, 1, 2], [1, 3, 2], [4, 5, 6]])
    }

    #[test]
    fn deferred_shading_matches_a_forward_reference() {
        let (p, t) = overlapping();
        let plain = RenderOptions {
            width: 96,
            height: 72,
            wireframe: true,
            line_width: 1.5,
            colorbar: false,
            ..RenderOptions::default()
        };
        let field = |values: Vec<f64>, location| ScalarField {
            values,
            location,
            label: "f".into(),
        };
        let cases = [
            plain.clone(),
            RenderOptions {
                smooth: false,
                wireframe: false,
                ..plain.clone()
            },
            RenderOptions {
                field: Some(field(
                    vec![0.0, 1.0, 2.0, f64::NAN, 0.5, 3.0, 1.5],
                    FieldLocation::Vertex,
                )),
                ..plain.clone()
            },
            RenderOptions {
                field: Some(field(vec![2.0, -1.0, 0.25], FieldLocation::Face)),
                supersample: 3,
                azimuth_deg: 120.0,
                ..plain.clone()
            },
        ];
        for o in &cases {
            let got = render(&p, &t, o).unwrap();
            let (max, count) = difference(&got, &reference(&p, &t, o));
            // Only rounding may differ: the surface colour is shaded after the edges are known.
            assert!(max <= 1, "{o:?}: a channel differs by {max}");
            assert!(count * 200 <= got.pixels.len() / 4, "{count} pixels differ");
            assert!(covered(&got) > 500);
        }
    }

    #[test]
    fn edge_blending_does_not_depend_on_edge_order() {
        // Relabelling the vertices backwards reverses the order the edges are drawn in; the
        // blended ink only depends on the product of the edges' transparencies.
        let (p, t) = overlapping();
        let n = p.len() as u32;
        let q: Vec<DVec3> = p.iter().rev().copied().collect();
        let u: Vec<[u32; 3]> = t.iter().map(|f| f.map(|v| n - 1 - v)).collect();
        let o = RenderOptions {
            width: 120,
            height: 90,
            wireframe: true,
            line_width: 3.0,
            ..RenderOptions::default()
        };
        let (a, b) = (render(&p, &t, &o).unwrap(), render(&q, &u, &o).unwrap());
        assert_eq!(difference(&a, &b), (0, 0));
    }

    #[test]
    fn threads_do_not_change_the_picture() {
        let (p, t) = overlapping();
        let o = RenderOptions {
            width: 200,
            height: 150,
            wireframe: true,
            ..RenderOptions::default()
        };
        let one = render_on(&p, &t, &o, Some(1)).unwrap();
        for threads in [2, 3, 8] {
            assert_eq!(render_on(&p, &t, &o, Some(threads)).unwrap(), one);
        }
    }

    #[test]
    fn extreme_coordinates_render_without_panicking() {
        let (mut p, t) = overlapping();
        // A corner far away makes the others tiny, one behind the eye is clipped, huge values
        // overflow the projection.
        for far in [1e9, 1e150, 1e300, -1e300] {
            p[6] = DVec3::new(far, 0.5, 0.3);
            let o = RenderOptions {
                width: 64,
                height: 48,
                wireframe: true,
                ..RenderOptions::default()
            };
            assert!(render(&p, &t, &o).is_ok());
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
