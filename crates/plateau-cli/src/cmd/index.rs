//! `plateau index`: the Morse index of a discrete minimal surface under its boundary conditions —
//! the number of negative eigenvalues of the second variation of area restricted to normal
//! variations — and the lowest eigenvalues of that second variation.

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use plateau::geometry::symmetry::{Line, Plane};
use plateau::geometry::DVec3;
use plateau::io;
use plateau::linalg::Condition;
use plateau::minimal::{morse_index, symmetry_conditions, IndexOptions, VolumeConstraint};

use super::parse_numbers;
use crate::args::IndexArgs;

pub fn run(a: &IndexArgs) -> anyhow::Result<ExitCode> {
    let m = io::load(&a.mesh, a.format).context("cannot load the surface")?;
    let planes = a
        .plane
        .iter()
        .map(|s| {
            let [nx, ny, nz, d] = parse_numbers("--plane", s)?;
            Plane::new(DVec3::new(nx, ny, nz), d).with_context(|| format!("--plane {s}"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let lines = a
        .line
        .iter()
        .map(|s| {
            let [x0, y0, z0, x1, y1, z1] = parse_numbers("--line", s)?;
            Line::through(DVec3::new(x0, y0, z0), DVec3::new(x1, y1, z1))
                .with_context(|| format!("--line {s}"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    if !(a.tolerance.is_finite() && a.tolerance >= 0.0) {
        anyhow::bail!("--tolerance {} must be a finite number ≥ 0", a.tolerance);
    }
    let reference = match &a.reference {
        Some(s) => DVec3::from_array(parse_numbers("--reference", s)?),
        None => DVec3::ZERO,
    };
    let conditions = (!planes.is_empty() || !lines.is_empty())
        .then(|| symmetry_conditions(&m.mesh, &m.positions, &planes, &lines, a.tolerance));
    let (mut in_planes, mut on_lines) = (0, 0);
    for c in conditions.iter().flatten() {
        match c {
            Condition::InPlane { .. } => in_planes += 1,
            Condition::OnLine { .. } => on_lines += 1,
            _ => {}
        }
    }
    if let (Some(_), 0, 0) = (&conditions, in_planes, on_lines) {
        anyhow::bail!(
            "no boundary vertex lies within {} mean edge lengths of the given planes and lines \
             (a vertex on two of them is fixed)",
            a.tolerance
        );
    }
    let options = IndexOptions {
        k: a.k,
        conditions,
        volume: a.volume.then_some(VolumeConstraint {
            multiplier: a.multiplier,
            reference,
        }),
        ..Default::default()
    };
    let r = morse_index(&m.mesh, &m.positions, &options)
        .with_context(|| format!("cannot compute the Morse index of {}", a.mesh.display()))?;
    let mut out = std::io::stdout().lock();
    if a.json {
        serde_json::to_writer_pretty(&mut out, &r)?;
        writeln!(out)?;
    } else {
        writeln!(out, "Morse index: {}", r.index)?;
        let conditions = if options.conditions.is_some() {
            format!(
                "{in_planes} boundary vertices in a plane, {on_lines} on a line, {} of them held; \
                 the rest of the boundary fixed",
                r.held_vertices
            )
        } else if m.mesh.is_closed() {
            "a closed surface: every vertex free".into()
        } else {
            "boundary fixed".into()
        };
        writeln!(
            out,
            "varied vertices: {} ({conditions}); normal variations, lumped mass",
            r.free_vertices
        )?;
        let values: Vec<String> = r.lowest.iter().map(|v| format!("{v:.6e}")).collect();
        writeln!(out, "lowest eigenvalues (1/length²): {}", values.join(", "))?;
        if let Some(lambda) = r.multiplier {
            writeln!(
                out,
                "volume-preserving variations of area − λ·vol, λ = {lambda:.12} (H = λ/2)"
            )?;
        }
        if r.excluded_translations > 0 {
            writeln!(
                out,
                "translations excluded (the conditions admit them): {}",
                r.excluded_translations
            )?;
        }
        let of = if r.multiplier.is_some() {
            "area − λ·vol"
        } else {
            "area"
        };
        writeln!(
            out,
            "max free gradient of {of}: {:.3e}",
            r.max_free_gradient
        )?;
        writeln!(out, "LDLᵀ pivot ratio: {:.3e}", r.pivot_ratio)?;
    }
    Ok(ExitCode::SUCCESS)
}
