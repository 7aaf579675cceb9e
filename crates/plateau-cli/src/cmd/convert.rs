//! `plateau convert` and `plateau orient`.

use std::process::ExitCode;

use anyhow::Context;
use plateau::io::{self, WriteOptions};
use plateau::mesh::orient_triangles;

use crate::args::{encoding, ConvertArgs};

pub fn run(a: &ConvertArgs, orient: bool) -> anyhow::Result<ExitCode> {
    let mut buf = io::read(&a.input, a.from).context("cannot read the input mesh")?;
    if orient {
        let report = orient_triangles(buf.positions.len(), &mut buf.triangles)
            .with_context(|| format!("cannot orient {}", a.input.display()))?;
        eprintln!(
            "flipped {} of {} faces in {} component(s)",
            report.flipped.len(),
            buf.triangles.len(),
            report.components
        );
    }
    // Validate before writing, so a converted file is always a surface plateau can read back.
    let loaded = io::build(buf, &a.input).context("the input is not a simplicial surface")?;
    super::prepare_output(&a.output)?;
    io::save(
        &a.output,
        a.to,
        &loaded.mesh,
        &loaded.positions,
        WriteOptions {
            encoding: encoding(a.ascii),
        },
    )
    .context("cannot write the output mesh")?;
    Ok(ExitCode::SUCCESS)
}
