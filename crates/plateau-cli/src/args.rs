//! Command-line flags. clap parses the raw flags here; each command validates its own arguments
//! into the library's types before doing any work.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use plateau::io::{Encoding, Format};

/// Discrete minimal surfaces and discrete differential geometry on simplicial surfaces.
#[derive(Parser, Debug)]
#[command(name = "plateau", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Describe a mesh: counts, topology, boundary, area, volume, angles.
    #[command(after_help = "Example:\n  plateau info surface.obj --json")]
    Info(InfoArgs),
    /// Generate a mesh from a built-in shape; `plateau generate --help` lists the shapes.
    #[command(
        disable_help_flag = true,
        after_help = "Example:\n  plateau generate discrete-catenoid --k 16 --rows 12 -o catenoid.obj"
    )]
    Generate(GenerateArgs),
    /// Convert a mesh between formats (obj, off, ply, stl, jvx).
    #[command(after_help = "Example:\n  plateau convert surface.obj surface.ply --ascii")]
    Convert(ConvertArgs),
    /// Make the face orientations of a mesh coherent, flipping as few components' faces as needed.
    #[command(after_help = "Example:\n  plateau orient soup.off fixed.off")]
    Orient(ConvertArgs),
    /// Print a shell completion script.
    #[command(
        after_help = "Example:\n  plateau completions bash > /etc/bash_completion.d/plateau"
    )]
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Mesh file.
    pub mesh: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub format: Option<Format>,
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// SHAPE [--PARAM VALUE ...] -o FILE
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    pub rest: Vec<String>,
}

#[derive(Args, Debug)]
pub struct ConvertArgs {
    /// Input mesh file.
    pub input: PathBuf,
    /// Output mesh file.
    pub output: PathBuf,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub from: Option<Format>,
    /// Output format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub to: Option<Format>,
    /// Write PLY or STL as text rather than binary.
    #[arg(long)]
    pub ascii: bool,
}

/// The encoding chosen by `--ascii`.
pub fn encoding(ascii: bool) -> Encoding {
    if ascii {
        Encoding::Ascii
    } else {
        Encoding::Binary
    }
}

pub fn parse() -> Cli {
    Cli::parse()
}
