//! `plateau export MESH --html OUT`.
use std::process::ExitCode;
pub fn run(_a: &crate::args::ExportArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("not yet")
}
