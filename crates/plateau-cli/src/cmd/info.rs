//! `plateau info`: counts, topology, boundary and measurements of a mesh.

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use plateau::geometry::{self, Positions};
use plateau::io::{self, MeshBuffers};
use plateau::mesh::{orient_triangles, MeshError, SurfaceMesh};
use serde::Serialize;

use crate::args::InfoArgs;

/// Everything `info` reports. Fields that do not apply are `null` in JSON.
#[derive(Serialize, Debug)]
pub struct Info {
    pub file: String,
    pub vertices: usize,
    pub edges: Option<usize>,
    pub faces: usize,
    /// Faces in the file before polygons were triangulated.
    pub polygons: usize,
    pub unreferenced_vertices: Option<usize>,
    pub manifold: bool,
    pub orientable: Option<bool>,
    /// Whether the file's own face orientations are coherent.
    pub coherently_oriented: bool,
    pub components: Option<usize>,
    pub euler_characteristic: Option<i64>,
    pub genus: Option<i64>,
    pub closed: Option<bool>,
    pub boundary_loops: Option<usize>,
    /// Number of edges in each boundary loop.
    pub boundary_loop_edges: Vec<usize>,
    /// Euclidean length of each boundary loop.
    pub boundary_loop_lengths: Vec<f64>,
    pub area: Option<f64>,
    /// Enclosed volume, for closed surfaces only.
    pub volume: Option<f64>,
    pub min_angle_degrees: Option<f64>,
    /// Longest edge (mesh size h).
    pub mesh_size: Option<f64>,
    pub degenerate_faces: Option<usize>,
    /// Interior edges whose opposite angles sum to more than π + 1e-3 (a negative cotan weight,
    /// Polthier eq. (2.7)): 0 on a Delaunay mesh.
    pub non_delaunay_edges: Option<usize>,
    /// Largest norm of the area gradient (the integrated mean curvature vector, Polthier Def. 46)
    /// over interior vertices: zero for a discrete minimal surface.
    pub max_interior_area_gradient: Option<f64>,
    pub bounding_box: Option<[[f64; 3]; 2]>,
    /// Why the mesh is not a simplicial surface, or what had to be repaired to analyse it.
    pub problem: Option<String>,
}

pub fn run(a: &InfoArgs) -> anyhow::Result<ExitCode> {
    let buf = io::read(&a.mesh, a.format).context("cannot read the mesh")?;
    let info = analyse(&a.mesh.display().to_string(), buf);
    let mut out = std::io::stdout().lock();
    if a.json {
        serde_json::to_writer_pretty(&mut out, &info)?;
        writeln!(out)?;
    } else {
        write_text(&mut out, &info)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Analyses buffers that may or may not form a simplicial surface.
pub fn analyse(file: &str, buf: MeshBuffers) -> Info {
    let mut info = Info {
        file: file.to_string(),
        vertices: buf.positions.len(),
        edges: None,
        faces: buf.triangles.len(),
        polygons: buf.n_polygons,
        unreferenced_vertices: None,
        manifold: false,
        orientable: None,
        coherently_oriented: false,
        components: None,
        euler_characteristic: None,
        genus: None,
        closed: None,
        boundary_loops: None,
        boundary_loop_edges: Vec::new(),
        boundary_loop_lengths: Vec::new(),
        area: None,
        volume: None,
        min_angle_degrees: None,
        mesh_size: None,
        degenerate_faces: None,
        non_delaunay_edges: None,
        max_interior_area_gradient: None,
        bounding_box: bounding_box(&buf.positions),
        problem: None,
    };
    let n = buf.positions.len();
    let describe = |e: &MeshError| match buf.triangle_line(e.face().map_or(usize::MAX, |f| f.idx()))
    {
        Some(line) => format!("{e} (line {line})"),
        None => e.to_string(),
    };
    let mesh = match SurfaceMesh::from_triangles(n, &buf.triangles) {
        Ok(m) => {
            info.coherently_oriented = true;
            m
        }
        Err(e @ MeshError::InconsistentOrientation { .. }) => {
            let mut tris = buf.triangles.clone();
            match orient_triangles(n, &mut tris) {
                Ok(_) => match SurfaceMesh::from_triangles(n, &tris) {
                    Ok(m) => {
                        info.problem = Some(format!(
                            "{}; analysed after reorienting faces (plateau orient repairs the file)",
                            describe(&e)
                        ));
                        m
                    }
                    Err(e2) => {
                        info.problem = Some(describe(&e2));
                        return info;
                    }
                },
                Err(e2 @ MeshError::NonOrientable { .. }) => {
                    info.manifold = true;
                    info.orientable = Some(false);
                    let e = count_edges(&buf.triangles);
                    info.edges = Some(e);
                    info.euler_characteristic = Some(
                        referenced(n, &buf.triangles) as i64 - e as i64
                            + buf.triangles.len() as i64,
                    );
                    info.problem = Some(e2.to_string());
                    return info;
                }
                Err(e2) => {
                    info.problem = Some(describe(&e2));
                    return info;
                }
            }
        }
        Err(e) => {
            info.problem = Some(describe(&e));
            return info;
        }
    };
    let pos = Positions::from_vec(buf.positions);
    fill(&mut info, &mesh, &pos);
    info
}

fn fill(info: &mut Info, mesh: &SurfaceMesh, pos: &Positions) {
    info.manifold = true;
    info.orientable = Some(true);
    info.edges = Some(mesh.n_edges());
    info.unreferenced_vertices = Some(mesh.n_unreferenced_vertices());
    info.components = Some(mesh.components().count);
    info.euler_characteristic = Some(mesh.euler_characteristic());
    info.genus = Some(mesh.genus());
    info.closed = Some(mesh.is_closed());
    let loops = mesh.boundary_loops();
    info.boundary_loops = Some(loops.len());
    info.boundary_loop_edges = loops.iter().map(|l| l.len()).collect();
    info.boundary_loop_lengths = loops
        .iter()
        .map(|l| {
            l.halfedges
                .iter()
                .map(|&h| (pos[mesh.head(h)] - pos[mesh.tail(h)]).length())
                .sum()
        })
        .collect();
    info.area = Some(geometry::total_area(mesh, pos));
    info.volume = geometry::enclosed_volume(mesh, pos);
    info.min_angle_degrees = geometry::min_angle(mesh, pos).map(f64::to_degrees);
    info.mesh_size = Some(geometry::mesh_size(mesh, pos));
    info.degenerate_faces =
        Some(geometry::degenerate_faces(mesh, pos, geometry::DEGENERATE_TOLERANCE).len());
    info.non_delaunay_edges =
        Some(geometry::non_delaunay_edges(mesh, pos, geometry::NON_DELAUNAY_TOLERANCE).len());
    let grad = geometry::area_gradient(mesh, pos);
    info.max_interior_area_gradient = mesh
        .vertices()
        .filter(|&v| !mesh.is_boundary_vertex(v) && !mesh.is_unreferenced(v))
        .map(|v| grad[v].length())
        .max_by(f64::total_cmp);
}

/// Number of distinct unoriented edges of a triangle list.
fn count_edges(tris: &[[u32; 3]]) -> usize {
    let mut e: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]))))
        .collect();
    e.sort_unstable();
    e.dedup();
    e.len()
}

fn referenced(n: usize, tris: &[[u32; 3]]) -> usize {
    let mut used = vec![false; n];
    for t in tris {
        for &v in t {
            if let Some(u) = used.get_mut(v as usize) {
                *u = true;
            }
        }
    }
    used.iter().filter(|&&u| u).count()
}

fn bounding_box(p: &[plateau::geometry::DVec3]) -> Option<[[f64; 3]; 2]> {
    let first = *p.first()?;
    let (lo, hi) = p
        .iter()
        .fold((first, first), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    Some([lo.to_array(), hi.to_array()])
}

fn write_text(out: &mut impl Write, i: &Info) -> std::io::Result<()> {
    let opt = |x: Option<String>| x.unwrap_or_else(|| "-".to_string());
    writeln!(out, "file                  {}", i.file)?;
    writeln!(
        out,
        "vertices              {}{}",
        i.vertices,
        i.unreferenced_vertices
            .filter(|&u| u > 0)
            .map(|u| format!(" ({u} unreferenced)"))
            .unwrap_or_default()
    )?;
    writeln!(
        out,
        "edges                 {}",
        opt(i.edges.map(|e| e.to_string()))
    )?;
    if i.polygons != i.faces {
        writeln!(
            out,
            "faces                 {} (from {} polygons)",
            i.faces, i.polygons
        )?;
    } else {
        writeln!(out, "faces                 {}", i.faces)?;
    }
    writeln!(out, "manifold              {}", i.manifold)?;
    writeln!(
        out,
        "orientable            {}",
        opt(i.orientable.map(|o| o.to_string()))
    )?;
    writeln!(
        out,
        "components            {}",
        opt(i.components.map(|c| c.to_string()))
    )?;
    writeln!(
        out,
        "euler characteristic  {}",
        opt(i.euler_characteristic.map(|c| c.to_string()))
    )?;
    writeln!(
        out,
        "genus                 {}",
        opt(i.genus.map(|g| g.to_string()))
    )?;
    if let Some(b) = i.boundary_loops {
        let detail = i
            .boundary_loop_edges
            .iter()
            .zip(&i.boundary_loop_lengths)
            .map(|(e, l)| format!("{e} edges, length {l:.6}"))
            .collect::<Vec<_>>()
            .join("; ");
        if b == 0 {
            writeln!(out, "boundary loops        0 (closed)")?;
        } else {
            writeln!(out, "boundary loops        {b}: {detail}")?;
        }
    }
    writeln!(
        out,
        "area                  {}",
        opt(i.area.map(|a| format!("{a:.12}")))
    )?;
    writeln!(
        out,
        "volume                {}",
        opt(i.volume.map(|v| format!("{v:.12}")))
    )?;
    writeln!(
        out,
        "min angle             {}",
        opt(i.min_angle_degrees.map(|a| format!("{a:.4}°")))
    )?;
    writeln!(
        out,
        "mesh size h           {}",
        opt(i.mesh_size.map(|h| format!("{h:.6}")))
    )?;
    writeln!(
        out,
        "degenerate faces      {}",
        opt(i.degenerate_faces.map(|d| d.to_string()))
    )?;
    writeln!(
        out,
        "non-Delaunay edges    {}",
        opt(i.non_delaunay_edges.map(|d| d.to_string()))
    )?;
    writeln!(
        out,
        "max |∇area| interior  {}",
        opt(i.max_interior_area_gradient.map(|g| format!("{g:.3e}")))
    )?;
    if let Some(p) = &i.problem {
        writeln!(out, "problem               {p}")?;
    }
    Ok(())
}
