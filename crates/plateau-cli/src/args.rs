//! Command-line flags. clap parses the raw flags here; each command validates its own arguments
//! into the library's types before doing any work.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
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
    /// Export a discrete operator (stiffness, mass, Laplacian) as a Matrix Market file.
    #[command(
        after_help = "Sign convention: stiffness matrices are positive semidefinite (E_D(u) = ½uᵀLu);\n\
        symmetric matrices are written as their lower triangle with a `symmetric` header.\n\
        P1 operators are indexed by vertex (0-based ids = file order), Crouzeix–Raviart ones by edge.\n\
        Example:\n  plateau operator cotan surface.obj -o L.mtx"
    )]
    Operator(OperatorArgs),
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
pub struct OperatorArgs {
    /// Which operator.
    #[arg(value_enum)]
    pub kind: OperatorKind,
    /// Mesh file.
    pub mesh: PathBuf,
    /// Output Matrix Market file.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub format: Option<Format>,
    /// Intrinsic mollification (Sharp–Crane): lengthen every edge so each triangle satisfies the
    /// triangle inequality with margin DELTA (relative to the mean edge length); for cotan and idt-cotan.
    #[arg(long, value_name = "DELTA")]
    pub mollify: Option<f64>,
}

/// The operators `plateau operator` exports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OperatorKind {
    /// P1 cotangent stiffness L (Polthier eq. 2.7–2.8), PSD.
    Cotan,
    /// P1 Galerkin mass matrix.
    MassFull,
    /// P1 barycentric lumped mass (diagonal).
    MassLumped,
    /// P1 circumcentric (Voronoi) lumped mass with the obtuse-triangle rule (diagonal).
    MassVoronoi,
    /// Crouzeix–Raviart stiffness on edge midpoints (Polthier eq. 2.10–2.11), PSD.
    CrCotan,
    /// Crouzeix–Raviart mass on edge midpoints (diagonal).
    CrMass,
    /// Combinatorial (graph) Laplacian D − A (Polthier Def. 40).
    Combinatorial,
    /// Distance-weighted graph Laplacian (weights 1/|p_i − p_j|).
    DistanceWeighted,
    /// Five-point Laplacian of a regular grid.
    FivePoint,
    /// Laplace–Beltrami operator M⁻¹L with barycentric lumped mass (Polthier Def. 41).
    LaplaceBeltrami,
    /// Cotangent stiffness of the intrinsic Delaunay triangulation (no negative weights).
    IdtCotan,
}

impl OperatorKind {
    pub fn name(self) -> String {
        self.to_possible_value()
            .map(|v| v.get_name().to_string())
            .unwrap_or_default()
    }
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
