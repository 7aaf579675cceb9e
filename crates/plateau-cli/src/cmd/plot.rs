//! `plateau plot CSV -o PNG`.
use std::process::ExitCode;
pub fn run(_a: &crate::args::PlotArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("not yet")
}
