//! `plateau render MESH -o PNG`: a shaded picture of a mesh, optionally with its edges and
//! coloured by a curvature or height field.

use std::process::ExitCode;

use anyhow::{bail, Context};
use plateau::fem;
use plateau::geometry::{self, DVec3};
use plateau::io;
use plateau_cli::canvas::parse_size;
use plateau_cli::render::{self, FieldLocation, RenderOptions, ScalarField};

use crate::args::{ColorField, RenderArgs};

pub fn run(a: &RenderArgs) -> anyhow::Result<ExitCode> {
    let (width, height) = parse_size(&a.size, render::MAX_SIDE).map_err(anyhow::Error::msg)?;
    let (az, el) = parse_view(&a.view)?;
    let buf = io::read(&a.mesh, a.format).context("cannot read the mesh")?;
    if buf.triangles.is_empty() {
        bail!("{} has no triangles to render", a.mesh.display());
    }
    let field = match a.color {
        ColorField::None => None,
        ColorField::Z => Some(ScalarField {
            values: buf.positions.iter().map(|p| p.z).collect(),
            location: FieldLocation::Vertex,
            label: "z".to_string(),
        }),
        ColorField::MeanCurvature | ColorField::Gauss => {
            let loaded = io::build(buf.clone(), &a.mesh).with_context(|| {
                format!(
                    "--color {} needs a simplicial surface",
                    if a.color == ColorField::Gauss {
                        "gauss"
                    } else {
                        "mean-curvature"
                    }
                )
            })?;
            Some(curvature_field(&loaded, a.color)?)
        }
    };
    let options = RenderOptions {
        width,
        height,
        azimuth_deg: az,
        elevation_deg: el,
        wireframe: a.wireframe,
        smooth: !a.flat,
        field,
        ..RenderOptions::default()
    };
    let img = render::render(&buf.positions, &buf.triangles, &options)
        .with_context(|| format!("cannot render {}", a.mesh.display()))?;
    let png = img.to_png().context("cannot encode the PNG")?;
    super::prepare_output(&a.output)?;
    io::write_atomic(&a.output, &png).context("cannot write the image")?;
    eprintln!(
        "{} triangles -> {} ({width}x{height})",
        buf.triangles.len(),
        a.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Parses `AZ,EL` in degrees.
fn parse_view(s: &str) -> anyhow::Result<(f64, f64)> {
    let parsed = s.split_once(',').and_then(|(a, e)| {
        let a: f64 = a.trim().parse().ok()?;
        let e: f64 = e.trim().parse().ok()?;
        (a.is_finite() && e.is_finite()).then_some((a, e))
    });
    parsed.ok_or_else(|| {
        anyhow::anyhow!("--view {s:?} is not AZIMUTH,ELEVATION in degrees, e.g. -60,25")
    })
}

/// Per-vertex curvature: `|∇A| / A_v` (≈ 2|H|, the area gradient is the integrated mean
/// curvature vector, Polthier Def. 46) or angle defect / `A_v` (≈ K), with the barycentric lumped
/// area `A_v`. Boundary and isolated vertices get NaN (drawn grey), since there both quantities
/// measure the boundary curve rather than the surface.
fn curvature_field(m: &io::LoadedMesh, which: ColorField) -> anyhow::Result<ScalarField> {
    let (mesh, pos) = (&m.mesh, &m.positions);
    let area = fem::p1_mass_lumped(mesh, pos).context("cannot compute vertex areas")?;
    let (numerator, label): (Vec<f64>, &str) = match which {
        ColorField::Gauss => (
            geometry::vertex_angle_defects(mesh, pos).into_vec(),
            "angle defect / area",
        ),
        _ => (
            geometry::area_gradient(mesh, pos)
                .as_slice()
                .iter()
                .map(|g: &DVec3| g.length())
                .collect(),
            "|area gradient| / area",
        ),
    };
    let values = mesh
        .vertices()
        .map(|v| {
            let a = area[v];
            if mesh.is_boundary_vertex(v) || mesh.is_unreferenced(v) || a <= 0.0 {
                f64::NAN
            } else {
                numerator[v.idx()] / a
            }
        })
        .collect();
    Ok(ScalarField {
        values,
        location: FieldLocation::Vertex,
        label: label.to_string(),
    })
}
