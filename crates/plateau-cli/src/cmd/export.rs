//! `plateau export MESH --html OUT.html`: a self-contained interactive viewer page.

use std::process::ExitCode;

use anyhow::{bail, Context};
use plateau::io;
use plateau_cli::viewer;

use crate::args::ExportArgs;

pub fn run(a: &ExportArgs) -> anyhow::Result<ExitCode> {
    let buf = io::read(&a.mesh, a.format).context("cannot read the mesh")?;
    if buf.triangles.is_empty() {
        bail!("{} has no triangles to show", a.mesh.display());
    }
    let name = a
        .mesh
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| a.mesh.display().to_string());
    let html = viewer::viewer_html(&name, &buf.positions, &buf.triangles)
        .with_context(|| format!("cannot export {}", a.mesh.display()))?;
    super::prepare_output(&a.html)?;
    io::write_atomic(&a.html, html.as_bytes()).context("cannot write the HTML file")?;
    eprintln!(
        "{} vertices, {} triangles -> {} ({} KiB)",
        buf.positions.len(),
        buf.triangles.len(),
        a.html.display(),
        html.len().div_ceil(1024)
    );
    Ok(ExitCode::SUCCESS)
}
