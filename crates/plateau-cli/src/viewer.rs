//! A self-contained HTML page that shows a triangle mesh interactively: WebGL with two-sided
//! lighting, drag to rotate, wheel to zoom, edges and smooth shading toggled by key or checkbox.
//! The mesh travels inside the page as base64 little-endian `Float32Array` (positions) and
//! `Uint32Array` (triangles); the page loads nothing from anywhere. Where WebGL is unavailable
//! (or the address ends in `#canvas2d`) it draws with a 2D canvas and the painter's algorithm.

use std::fmt;

use plateau::geometry::DVec3;

/// Why a viewer page could not be made.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ViewerError {
    /// No triangle with finite corners.
    NoTriangles,
    /// A triangle names a vertex that does not exist.
    VertexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
    },
}

impl fmt::Display for ViewerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ViewerError::NoTriangles => write!(f, "the mesh has no triangle to show"),
            ViewerError::VertexOutOfRange { triangle, vertex } => {
                write!(f, "triangle {triangle} refers to missing vertex {vertex}")
            }
        }
    }
}

impl std::error::Error for ViewerError {}

/// The HTML page showing `triangles` over `positions`, titled `name` (e.g. the file name).
///
/// Triangles with a non-finite corner are left out; vertex and face counts shown are those of
/// the input.
///
/// # Errors
/// [`ViewerError`] for an out-of-range index or nothing to show.
pub fn viewer_html(
    name: &str,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
) -> Result<String, ViewerError> {
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= positions.len()) {
            return Err(ViewerError::VertexOutOfRange {
                triangle: t,
                vertex: v,
            });
        }
    }
    let kept: Vec<&[u32; 3]> = triangles
        .iter()
        .filter(|t| t.iter().all(|&v| positions[v as usize].is_finite()))
        .collect();
    if kept.is_empty() {
        return Err(ViewerError::NoTriangles);
    }
    let mut pos_bytes = Vec::with_capacity(positions.len() * 12);
    for p in positions {
        for c in [p.x, p.y, p.z] {
            let c = if c.is_finite() { c as f32 } else { 0.0 };
            pos_bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    let mut tri_bytes = Vec::with_capacity(kept.len() * 12);
    for t in &kept {
        for v in t.iter() {
            tri_bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let name_js = js_string(name);
    let name_html = html_escape(name);
    let data = format!(
        "const MESH={{name:{name_js},nv:{},nf:{},pos:\"{}\",tri:\"{}\"}};",
        positions.len(),
        triangles.len(),
        base64(&pos_bytes),
        base64(&tri_bytes)
    );
    Ok(TEMPLATE
        .replace("{{TITLE}}", &name_html)
        .replace("{{DATA}}", &data)
        .replace("{{SCRIPT}}", SCRIPT))
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        out.push(A[(n >> 18) as usize & 63] as char);
        out.push(A[(n >> 12) as usize & 63] as char);
        out.push(if chunk.len() > 1 {
            A[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if chunk.len() > 2 {
            A[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

/// A JavaScript string literal that is also safe inside a `<script>` element.
fn js_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            c if (c as u32) < 0x20 || c == '\u{2028}' || c == '\u{2029}' => {
                out.push_str(&format!("\\u{:04x}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const TEMPLATE: &str = r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{{TITLE}} · plateau</title>
<style>
html,body{margin:0;height:100%;overflow:hidden;background:#fff;color:#222;font:13px/1.4 sans-serif}
canvas{display:block;width:100%;height:100%;touch-action:none;cursor:grab}
#panel{position:absolute;left:8px;top:8px;background:rgba(255,255,255,.85);padding:5px 8px;border:1px solid #ddd;border-radius:4px}
#panel label{margin-right:8px;user-select:none}
.dim{color:#777;font-size:11px}
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="panel">
<b id="name">{{TITLE}}</b>
<div id="counts"></div>
<label><input type="checkbox" id="edges"> edges (e)</label><label><input type="checkbox" id="smooth" checked> smooth (s)</label>
<div class="dim">drag: rotate · wheel: zoom · r: reset · <span id="mode"></span></div>
</div>
<script>
{{DATA}}
{{SCRIPT}}
</script>
</body>
</html>
"#;

const SCRIPT: &str = r##"(function () {
"use strict";
function bytes(s) {
  const bin = atob(s), u = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
  return u.buffer;
}
const P = new Float32Array(bytes(MESH.pos)), T = new Uint32Array(bytes(MESH.tri));
const nv = P.length / 3, nt = T.length / 3;
document.getElementById("counts").textContent =
  MESH.nv + " vertices, " + MESH.nf + " triangles";

// Normalise into the unit sphere around the bounding-box centre.
const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (let i = 0; i < nt * 3; i++) for (let k = 0; k < 3; k++) {
  const v = P[3 * T[i] + k]; lo[k] = Math.min(lo[k], v); hi[k] = Math.max(hi[k], v);
}
const c = [0, 1, 2].map(k => (lo[k] + hi[k]) / 2);
let rad = 0;
for (let i = 0; i < nt * 3; i++) {
  const j = 3 * T[i];
  rad = Math.max(rad, Math.hypot(P[j] - c[0], P[j + 1] - c[1], P[j + 2] - c[2]));
}
rad = rad > 0 ? rad : 1;
const Q = new Float32Array(nv * 3);
for (let i = 0; i < nv * 3; i++) Q[i] = (P[i] - c[i % 3]) / rad;

// Face normals, area-weighted vertex normals, and the distinct edges.
const FN = new Float32Array(nt * 3), VN = new Float32Array(nv * 3);
for (let t = 0; t < nt; t++) {
  const a = 3 * T[3 * t], b = 3 * T[3 * t + 1], d = 3 * T[3 * t + 2];
  const u = [Q[b] - Q[a], Q[b + 1] - Q[a + 1], Q[b + 2] - Q[a + 2]];
  const w = [Q[d] - Q[a], Q[d + 1] - Q[a + 1], Q[d + 2] - Q[a + 2]];
  const n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
  for (const v of [a, b, d]) for (let k = 0; k < 3; k++) VN[v + k] += n[k];
  const l = Math.hypot(n[0], n[1], n[2]) || 1;
  for (let k = 0; k < 3; k++) FN[3 * t + k] = n[k] / l;
}
for (let v = 0; v < nv; v++) {
  const l = Math.hypot(VN[3 * v], VN[3 * v + 1], VN[3 * v + 2]) || 1;
  for (let k = 0; k < 3; k++) VN[3 * v + k] /= l;
}
const edgeSet = new Set(), edgeList = [];
for (let t = 0; t < nt; t++) for (let k = 0; k < 3; k++) {
  const a = T[3 * t + k], b = T[3 * t + (k + 1) % 3];
  if (a === b) continue;
  const key = Math.min(a, b) * nv + Math.max(a, b);
  if (!edgeSet.has(key)) { edgeSet.add(key); edgeList.push(a, b); }
}

// Camera: the unit sphere fills 90% of the smaller side with a 30° field of view.
const FOV = 30 * Math.PI / 180, TAU = 0.9 * Math.tan(FOV / 2);
const D0 = Math.sqrt(1 + TAU * TAU) / TAU;
const view = { az: -60, el: 25, dist: D0, edges: false, smooth: true };
function reset() { view.az = -60; view.el = 25; view.dist = D0; }
function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
function norm(a) { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
function frame() {
  const az = view.az * Math.PI / 180, el = view.el * Math.PI / 180;
  const dir = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
  const eye = dir.map(x => x * view.dist);
  const f = norm(sub([0, 0, 0], eye)), r = norm(cross(f, [0, 0, 1])), u = cross(r, f);
  return { eye, f, r, u };
}
function matrices(w, h) {
  const { eye, f, r, u } = frame();
  // Column-major view matrix (camera looks down -z).
  const V = [r[0], u[0], -f[0], 0, r[1], u[1], -f[1], 0, r[2], u[2], -f[2], 0,
    -dot(r, eye), -dot(u, eye), dot(f, eye), 1];
  const t = Math.tan(FOV / 2), aspect = w / h;
  const sx = aspect >= 1 ? 1 / (t * aspect) : 1 / t, sy = aspect >= 1 ? 1 / t : aspect / t;
  const n = Math.max(0.01, view.dist - 1.5), fa = view.dist + 1.5;
  const Pm = [sx, 0, 0, 0, 0, sy, 0, 0, 0, 0, (fa + n) / (n - fa), -1, 0, 0, 2 * fa * n / (n - fa), 0];
  const M = new Array(16).fill(0);
  for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) for (let k = 0; k < 4; k++)
    M[4 * j + i] += Pm[4 * k + i] * V[4 * j + k];
  return { V, M, sx, sy };
}

const canvas = document.getElementById("view");
const force2d = location.hash === "#canvas2d";
const gl = force2d ? null :
  (canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true }) ||
   canvas.getContext("experimental-webgl", { preserveDrawingBuffer: true }));
const FRONT = [0.55, 0.68, 0.88], BACK = [0.92, 0.64, 0.42];
const KEY = norm([-0.45, 0.65, 0.6]), FILL = norm([0.7, -0.15, 0.7]);
let draw;

function size() {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  return [w, h];
}

if (gl) {
  document.getElementById("mode").textContent = "WebGL";
  const VS = "attribute vec3 aPos;attribute vec3 aFlat;attribute vec3 aSmooth;" +
    "uniform mat4 uM;uniform mat4 uV;uniform float uSmooth;varying vec3 vN;varying vec3 vE;" +
    "void main(){vec3 n=mix(aFlat,aSmooth,uSmooth);vN=(uV*vec4(n,0.0)).xyz;" +
    "vE=-(uV*vec4(aPos,1.0)).xyz;gl_Position=uM*vec4(aPos,1.0);}";
  const FS = "precision mediump float;varying vec3 vN;varying vec3 vE;" +
    "uniform vec3 uFront;uniform vec3 uBack;uniform vec3 uKey;uniform vec3 uFill;" +
    "void main(){vec3 n=normalize(vN);vec3 v=normalize(vE);vec3 base=uFront;" +
    "if(!gl_FrontFacing){n=-n;base=uBack;}if(dot(n,v)<0.0){n=normalize(n-dot(n,v)*v);}" +
    "float d=0.8*max(dot(n,uKey),0.0)+0.3*max(dot(n,uFill),0.0);" +
    "float s=0.22*pow(max(dot(n,normalize(uKey+v)),0.0),48.0);" +
    "gl_FragColor=vec4(min(base*(0.25+0.75*min(d,1.0))+s,1.0),1.0);}";
  const LVS = "attribute vec3 aPos;uniform mat4 uM;void main(){gl_Position=uM*vec4(aPos,1.0);}";
  const LFS = "precision mediump float;void main(){gl_FragColor=vec4(0.08,0.1,0.16,1.0);}";
  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }
  const surf = program(VS, FS), lines = program(LVS, LFS);
  // Unindexed copies: three corners per triangle, each with its face and vertex normal
  // (the face normal where the surface creases by more than about 50 degrees).
  const pos = new Float32Array(nt * 9), fl = new Float32Array(nt * 9), sm = new Float32Array(nt * 9);
  for (let t = 0; t < nt; t++) for (let k = 0; k < 3; k++) {
    const v = T[3 * t + k], o = 9 * t + 3 * k;
    const fn = [FN[3 * t], FN[3 * t + 1], FN[3 * t + 2]], vn = [VN[3 * v], VN[3 * v + 1], VN[3 * v + 2]];
    const sn = dot(fn, vn) > 0.65 ? vn : fn;
    for (let i = 0; i < 3; i++) { pos[o + i] = Q[3 * v + i]; fl[o + i] = fn[i]; sm[o + i] = sn[i]; }
  }
  const epos = new Float32Array(edgeList.length * 3);
  edgeList.forEach((v, i) => { for (let k = 0; k < 3; k++) epos[3 * i + k] = Q[3 * v + k]; });
  function buffer(data) { const b = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, b); gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW); return b; }
  const bPos = buffer(pos), bFlat = buffer(fl), bSmooth = buffer(sm), bEdge = buffer(epos);
  function attrib(prog, name, buf) {
    const loc = gl.getAttribLocation(prog, name);
    if (loc < 0) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, buf); gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0);
  }
  draw = function () {
    const [w, h] = size();
    gl.viewport(0, 0, w, h);
    gl.clearColor(1, 1, 1, 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST); gl.depthFunc(gl.LEQUAL);
    const { V, M } = matrices(w, h);
    gl.useProgram(surf);
    for (let i = 0; i < 8; i++) gl.disableVertexAttribArray(i);
    attrib(surf, "aPos", bPos); attrib(surf, "aFlat", bFlat); attrib(surf, "aSmooth", bSmooth);
    gl.uniformMatrix4fv(gl.getUniformLocation(surf, "uM"), false, M);
    gl.uniformMatrix4fv(gl.getUniformLocation(surf, "uV"), false, V);
    gl.uniform1f(gl.getUniformLocation(surf, "uSmooth"), view.smooth ? 1 : 0);
    gl.uniform3fv(gl.getUniformLocation(surf, "uFront"), FRONT);
    gl.uniform3fv(gl.getUniformLocation(surf, "uBack"), BACK);
    gl.uniform3fv(gl.getUniformLocation(surf, "uKey"), KEY);
    gl.uniform3fv(gl.getUniformLocation(surf, "uFill"), FILL);
    gl.enable(gl.POLYGON_OFFSET_FILL); gl.polygonOffset(1, 1);
    gl.drawArrays(gl.TRIANGLES, 0, nt * 3);
    gl.disable(gl.POLYGON_OFFSET_FILL);
    if (view.edges) {
      gl.useProgram(lines);
      for (let i = 0; i < 8; i++) gl.disableVertexAttribArray(i);
      attrib(lines, "aPos", bEdge);
      gl.uniformMatrix4fv(gl.getUniformLocation(lines, "uM"), false, M);
      gl.drawArrays(gl.LINES, 0, edgeList.length);
    }
  };
} else {
  document.getElementById("mode").textContent = "2D canvas (no WebGL)";
  const ctx = canvas.getContext("2d");
  draw = function () {
    const [w, h] = size();
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
    const { eye, f, r, u } = frame();
    const focal = 0.5 * Math.min(w, h) / Math.tan(FOV / 2);
    const sx = new Float32Array(nv), sy = new Float32Array(nv), sz = new Float32Array(nv);
    for (let v = 0; v < nv; v++) {
      const q = [Q[3 * v] - eye[0], Q[3 * v + 1] - eye[1], Q[3 * v + 2] - eye[2]];
      const z = dot(q, f);
      sz[v] = z; sx[v] = w / 2 + focal * dot(q, r) / z; sy[v] = h / 2 - focal * dot(q, u) / z;
    }
    const order = Array.from({ length: nt }, (_, t) => t);
    const depth = order.map(t => sz[T[3 * t]] + sz[T[3 * t + 1]] + sz[T[3 * t + 2]]);
    order.sort((a, b) => depth[b] - depth[a]);
    ctx.lineJoin = "round";
    for (const t of order) {
      const a = T[3 * t], b = T[3 * t + 1], d = T[3 * t + 2];
      if (sz[a] <= 0 || sz[b] <= 0 || sz[d] <= 0) continue;
      let n = [FN[3 * t], FN[3 * t + 1], FN[3 * t + 2]];
      const toEye = norm(sub(eye, [Q[3 * a], Q[3 * a + 1], Q[3 * a + 2]]));
      const front = dot(n, toEye) >= 0;
      if (!front) n = n.map(x => -x);
      const key = norm([KEY[0] * r[0] + KEY[1] * u[0] - KEY[2] * f[0], KEY[0] * r[1] + KEY[1] * u[1] - KEY[2] * f[1], KEY[0] * r[2] + KEY[1] * u[2] - KEY[2] * f[2]]);
      const fill = norm([FILL[0] * r[0] + FILL[1] * u[0] - FILL[2] * f[0], FILL[0] * r[1] + FILL[1] * u[1] - FILL[2] * f[1], FILL[0] * r[2] + FILL[1] * u[2] - FILL[2] * f[2]]);
      const dif = Math.min(1, 0.8 * Math.max(dot(n, key), 0) + 0.3 * Math.max(dot(n, fill), 0));
      const base = front ? FRONT : BACK;
      const col = base.map(x => Math.round(255 * Math.min(1, x * (0.25 + 0.75 * dif))));
      ctx.beginPath(); ctx.moveTo(sx[a], sy[a]); ctx.lineTo(sx[b], sy[b]); ctx.lineTo(sx[d], sy[d]); ctx.closePath();
      ctx.fillStyle = "rgb(" + col.join(",") + ")"; ctx.fill();
      ctx.strokeStyle = view.edges ? "rgba(20,25,40,0.85)" : ctx.fillStyle;
      ctx.lineWidth = view.edges ? 1 : 0.6; ctx.stroke();
    }
  };
}

let pending = false;
function redraw() { if (!pending) { pending = true; requestAnimationFrame(() => { pending = false; draw(); }); } }
const edgesBox = document.getElementById("edges"), smoothBox = document.getElementById("smooth");
edgesBox.addEventListener("change", () => { view.edges = edgesBox.checked; redraw(); });
smoothBox.addEventListener("change", () => { view.smooth = smoothBox.checked; redraw(); });
window.addEventListener("keydown", e => {
  if (e.key === "e") { edgesBox.checked = !edgesBox.checked; view.edges = edgesBox.checked; }
  else if (e.key === "s") { smoothBox.checked = !smoothBox.checked; view.smooth = smoothBox.checked; }
  else if (e.key === "r") reset();
  else return;
  redraw();
});
let drag = null;
canvas.addEventListener("pointerdown", e => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); canvas.style.cursor = "grabbing"; });
canvas.addEventListener("pointermove", e => {
  if (!drag) return;
  view.az -= 0.4 * (e.clientX - drag[0]);
  view.el = Math.max(-89, Math.min(89, view.el + 0.4 * (e.clientY - drag[1])));
  drag = [e.clientX, e.clientY]; redraw();
});
canvas.addEventListener("pointerup", () => { drag = null; canvas.style.cursor = "grab"; });
canvas.addEventListener("wheel", e => {
  e.preventDefault();
  view.dist = Math.max(1.05, Math.min(40, view.dist * Math.exp(0.001 * e.deltaY))); redraw();
}, { passive: false });
window.addEventListener("resize", redraw);
draw();
})();
"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (raw, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(raw.as_bytes()), enc);
        }
    }

    #[test]
    fn names_cannot_break_out_of_the_page() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let html = viewer_html("</script><b>\"x\"", &p, &[[0, 1, 2]]).unwrap();
        assert_eq!(html.matches("</script>").count(), 1);
        assert!(!html.contains("<b>"));
        assert!(html.contains("nv:3,nf:1"));
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert_eq!(
            viewer_html("x", &p, &[]).unwrap_err(),
            ViewerError::NoTriangles
        );
        assert!(viewer_html("x", &p, &[[0, 1, 3]]).is_err());
    }
}
