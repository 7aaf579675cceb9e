//! One module per subcommand.

use std::process::ExitCode;

use crate::args::{Cli, Command};

mod checkpoint;
mod conjugate;
mod convergence;
mod convert;
mod curvature;
mod export;
mod extend;
mod generate;
mod harmonic;
mod index;
mod info;
mod operator;
mod plot;
mod render;
mod solve;

/// The N comma-separated numbers of a `flag`'s value, e.g. a plane NX,NY,NZ,D.
pub(crate) fn parse_numbers<const N: usize>(flag: &str, s: &str) -> anyhow::Result<[f64; N]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("{flag} {s}: not a list of numbers"))?;
    <[f64; N]>::try_from(v)
        .map_err(|v| anyhow::anyhow!("{flag} {s}: needs {N} numbers, got {}", v.len()))
}

pub fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Solve(a) => solve::run(&a),
        Command::Conjugate(a) => conjugate::run_conjugate(&a),
        Command::Associate(a) => conjugate::run_associate(&a),
        Command::Extend(a) => extend::run(&a),
        Command::Info(a) => info::run(&a),
        Command::Generate(a) => generate::run(&a),
        Command::Convert(a) => convert::run(&a, false),
        Command::Orient(a) => convert::run(&a, true),
        Command::Operator(a) => operator::run(&a),
        Command::Render(a) => render::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Export(a) => export::run(&a),
        Command::Convergence(a) => convergence::run(&a),
        Command::Curvature(a) => curvature::run(&a),
        Command::Harmonic(a) => harmonic::run(&a),
        Command::Index(a) => index::run(&a),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            let mut cmd = Cli::command();
            clap_complete::generate(shell, &mut cmd, "plateau", &mut std::io::stdout());
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Creates the directory an output file goes into, so `-o out/x.obj` works on a fresh checkout.
pub fn prepare_output(path: &std::path::Path) -> anyhow::Result<()> {
    use anyhow::Context;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the directory {}", dir.display()))?;
    }
    Ok(())
}
