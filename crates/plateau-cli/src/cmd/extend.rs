//! `plateau extend`: the Schwarz reflection principle (Polthier §3.6) — a surface and its mirror
//! image in a plane, or its image under the half-turn about a straight boundary line, welded along
//! the shared boundary into one oriented surface. A triangle soup (a conjugate surface of S*_h)
//! continues across its edge midpoints, unwelded.

use std::process::ExitCode;

use anyhow::Context;
use plateau::geometry::symmetry::{self, Line, Plane};
use plateau::geometry::DVec3;
use plateau::io::{self, WriteOptions};
use plateau::mesh::VertexId;

use crate::args::ExtendArgs;

pub fn run(a: &ExtendArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        a.tolerance > 0.0 && a.tolerance < 0.5,
        "--tolerance {} must lie in (0, 0.5) mean edge lengths",
        a.tolerance
    );
    let m = io::load(&a.input, None).context("cannot load the surface")?;
    let (mesh, pos) = (&m.mesh, &m.positions);
    let extended = if let Some(p) = &a.reflect {
        let [nx, ny, nz, d] = p[..] else {
            anyhow::bail!("--reflect needs four numbers NX,NY,NZ,D, got {}", p.len());
        };
        let plane = Plane::new(DVec3::new(nx, ny, nz), d).context("--reflect")?;
        symmetry::reflect_in_plane(mesh, pos, &plane, a.tolerance)?
    } else if let Some(l) = &a.rotate_line {
        let [x0, y0, z0, x1, y1, z1] = l[..] else {
            anyhow::bail!(
                "--rotate-line needs six numbers X0,Y0,Z0,X1,Y1,Z1, got {}",
                l.len()
            );
        };
        let line = Line::through(DVec3::new(x0, y0, z0), DVec3::new(x1, y1, z1))
            .context("--rotate-line")?;
        symmetry::rotate_about_line(mesh, pos, &line, a.tolerance)?
    } else if let Some(arc) = &a.rotate_arc {
        let [from, to] = arc[..] else {
            anyhow::bail!(
                "--rotate-arc needs two vertex ids FROM,TO, got {}",
                arc.len()
            );
        };
        for v in [from, to] {
            anyhow::ensure!(
                (v as usize) < mesh.n_vertices(),
                "--rotate-arc: vertex {v} does not exist (the mesh has {} vertices)",
                mesh.n_vertices()
            );
        }
        let line =
            symmetry::boundary_arc_line(mesh, pos, VertexId(from), VertexId(to), a.tolerance)?;
        symmetry::rotate_about_line(mesh, pos, &line, a.tolerance)?
    } else {
        anyhow::bail!("one of --reflect, --rotate-line, --rotate-arc is required");
    };
    super::prepare_output(&a.output)?;
    io::save(
        &a.output,
        None,
        &extended.mesh,
        &extended.positions,
        WriteOptions::default(),
    )
    .context("cannot write the extended surface")?;
    let joined = if extended.soup {
        "a triangle soup, continued across its edge midpoints (not welded)".to_string()
    } else {
        format!("{} vertices welded", extended.welded)
    };
    eprintln!(
        "extended: {} copies, {joined}; {} vertices, {} faces, χ = {}, {} boundary loops -> {}",
        extended.copies,
        extended.mesh.n_vertices(),
        extended.mesh.n_faces(),
        extended.mesh.euler_characteristic(),
        extended.mesh.boundary_loops().len(),
        a.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
