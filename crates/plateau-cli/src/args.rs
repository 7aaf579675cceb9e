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
    /// Solve a Plateau problem (default: the catenoid between two unit circles at z = ±0.5).
    #[command(
        after_help = "Writes DIR/surface.obj, DIR/report.json, DIR/surface.png and DIR/convergence.png.\n\
        Exit status: 0 converged, 1 finished without reaching the tolerance or interrupted by Ctrl-C\n\
        (outputs written), 2 error.\n\
        Examples:\n  plateau solve --out out\n  \
        plateau solve examples/problems/half-catenoid.toml --out half --checkpoint-every 10\n  \
        plateau solve examples/problems/half-catenoid.toml --out half --resume half"
    )]
    Solve(SolveArgs),
    /// The conjugate minimal surface (Polthier Algorithm 61), written as a triangle soup.
    #[command(
        after_help = "Reports the closedness defect, Theorem 60.4/60.5 checks and the period around each boundary loop,\n\
        and (Theorem 57.4) how straight the images of planar symmetry curves are and how planar the\n\
        images of straight boundary lines are: largest distance from the best-fit line or plane over the image's length.\n\
        Example:\n  plateau solve --out out && plateau conjugate out/surface.obj -o out/conjugate.obj"
    )]
    Conjugate(ConjugateArgs),
    /// Members F^φ = cos φ·F + sin φ·F* of the associate family of a minimal surface.
    #[command(
        after_help = "Example:\n  plateau associate out/surface.obj --phi 0,30,60,90 -o out/assoc-{}.obj"
    )]
    Associate(AssociateArgs),
    /// Extend a surface by symmetry (Schwarz reflection): mirror it in a plane or turn it by 180°
    /// about a straight boundary line, welding the coincident boundary vertices (a triangle soup,
    /// such as `plateau conjugate`'s output, continues across its edge midpoints, unwelded).
    #[command(
        after_help = "PLANE is NX,NY,NZ,D for the plane NX·x + NY·y + NZ·z = D; LINE is X0,Y0,Z0,X1,Y1,Z1 (two points);\n\
        ARC is FROM,TO: two boundary vertex ids (0-based, file order) bounding a straight boundary arc.\n\
        The part of the boundary to weld along must lie in the plane or on the line (tolerance in mean edge lengths).\n\
        Examples:\n  plateau generate grid -o g.obj && plateau extend g.obj --reflect 1,0,0,1 -o g2.obj\n  \
        plateau extend quarter.obj --rotate-line 0.5,0.5,0,0.5,0.5,1 -o half.obj\n  \
        plateau extend quarter.obj --rotate-arc 0,6 -o half.obj"
    )]
    Extend(ExtendArgs),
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
    /// Render a mesh (or any triangle soup) to a PNG image with a software rasteriser.
    #[command(
        after_help = "The camera looks at the centre of the mesh's bounding box and frames its bounding sphere.\n\
        Examples:\n  plateau render sphere.ply -o sphere.png --size 800x600 --wireframe\n  \
        plateau render catenoid.obj -o h.png --color mean-curvature --view 30,15"
    )]
    Render(RenderArgs),
    /// Plot the columns of a CSV table against its first column as a PNG.
    #[command(
        after_help = "Each column after the first gets its own panel (sharing the x axis), or with\n\
        --loglog all columns share one log–log plot with a fitted slope per column.\n\
        Non-finite and, on log axes, non-positive values are skipped.\n\
        Examples:\n  plateau plot history.csv -o history.png --log-y grad_norm,energy\n  \
        plateau plot table.csv -o rates.png --loglog --columns l2_error,h1_error"
    )]
    Plot(PlotArgs),
    /// Discrete mean curvature per vertex: the area gradient, the mean curvature function, the scalar H.
    #[command(
        after_help = "Conventions (also in the JSON, CSV and PLY headers):\n  \
        mean_curvature_vector = ∇_p area = ½Σ_j(cot α_j + cot β_j)(p − q_j) (Polthier Def. 46, eq. 3.8):\n    \
        INTEGRATED (units of length), pointing to where area grows (outwards on a sphere); it is\n    \
        −⟨H_h|φ_p⟩, Wardetzky's functional of Lemma 3.6. Given at every vertex.\n  \
        mean_curvature_function = H_dis of Wardetzky Def. 3.8: M_II·H_dis = ⟨H_h|φ_I⟩ at interior vertices,\n    \
        solved with the --mass matrix (full: one sparse solve); POINTWISE (1/length), ≈ ΔI = 2H·N\n    \
        (length 2|H|, pointing inwards on a sphere); zero on the boundary.\n  \
        scalar_mean_curvature = H = ½⟨H_dis, N⟩, the MEAN of the principal curvatures (not 2H), N the\n    \
        area-weighted vertex normal of the face orientation: −1/r on an outward-oriented sphere of\n    \
        radius r; null on the boundary.\n\
        Summary statistics are over interior vertices.\n\
        Examples:\n  plateau curvature sphere.ply --mass voronoi\n  \
        plateau curvature out/surface.obj --json > curvature.json\n  \
        plateau curvature out/surface.obj --csv -o curvature.ply > curvature.csv"
    )]
    Curvature(CurvatureArgs),
    /// Harmonic map of a disk-like surface to the plane, or its discrete conformal map (Polthier §2.4).
    #[command(
        after_help = "Without --conformal: the discrete harmonic map F (Polthier Def. 21) sending the boundary\n\
        loop to the unit circle or the unit square by arc length, written as per-vertex texture\n\
        coordinates (OBJ vt).\n\
        With --conformal: z = u + i·u*, u the harmonic function with the first boundary coordinate\n\
        as values and u* its conjugate (eq. 2.12, ∇u* = J∇u on every triangle). Every triangle is\n\
        mapped to a similar triangle (angles exactly preserved), but u* is a Crouzeix–Raviart function,\n\
        continuous only at edge midpoints: the texture coordinates are written per face corner\n\
        (vt index 3f+k+1 for corner k of face f).\n\
        Examples:\n  plateau generate disk --rings 8 -o disk.obj && plateau harmonic disk.obj -o disk-uv.obj\n  \
        plateau harmonic patch.obj --conformal -o patch-conformal.obj --json\n  \
        plateau harmonic patch.obj --boundary square --planar -o flat.obj"
    )]
    Harmonic(HarmonicArgs),
    /// Export a mesh as a self-contained interactive HTML viewer (WebGL, no network access).
    #[command(after_help = "Example:\n  plateau export catenoid.obj --html catenoid.html")]
    Export(ExportArgs),
    /// Morse index of a discrete minimal surface under its boundary conditions (boundary fixed,
    /// or free in mirror planes and along lines): negative eigenvalues of the second variation
    /// of area along normal variations, and its lowest eigenvalues.
    #[command(
        after_help = "The surface should be critical (e.g. the output of `plateau solve`): the report gives\n\
        the largest admissible area gradient over the unfixed vertices. Eigenvalues are those of\n\
        H_N u = λ M u with H_N = Nᵀ(∂²area)N and M the lumped mass (units 1/length²). A boundary\n\
        vertex in a --plane is varied along its normal's part in the plane (Neumann where the surface\n\
        meets the plane orthogonally); one on a --line in the surface is held (its motion is tangential).\n\
        Translations the conditions admit (all three for a closed surface) are excluded. --volume: the\n\
        index of a CMC surface among volume-preserving variations (a round sphere: 0, lowest 4/R²).\n\
        `plateau solve --index` computes the same under the problem file's conditions.\n\
        Examples:\n  plateau solve --out out && plateau index out/surface.obj --k 6 --json\n  \
        plateau solve examples/problems/half-catenoid.toml -o half && plateau index half/surface.obj --plane 0,0,1,0\n  \
        plateau solve examples/problems/cmc-bubble.toml -o bubble && plateau index bubble/surface.obj --volume"
    )]
    Index(IndexArgs),
    /// Run a convergence experiment (Wardetzky's theory measured): table, rates, checks, plot.
    #[command(
        after_help = "Writes DIR/EXPERIMENT.csv, .md, .json and one log-log PNG per figure.\n\
        Exit status: 0 all checks hold, 1 a check fails (outputs written), 2 error.\n\
        `plateau convergence list` names the experiments.\n\
        Example:\n  plateau convergence cylinder-4-8 --levels 4,8,16,32 --out out/convergence"
    )]
    Convergence(ConvergenceArgs),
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
pub struct SolveArgs {
    /// Problem file (TOML); without it, the built-in catenoid problem.
    pub problem: Option<PathBuf>,
    /// Output directory.
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Surface format(s) to write (obj, off, ply, stl, jvx); repeat or separate by commas.
    #[arg(long, value_name = "FMT", value_delimiter = ',')]
    pub format: Vec<Format>,
    /// Largest number of iterations, Pinkall–Polthier and Newton together [default: the problem's, 1000].
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Converged when the max area-gradient norm over free vertices falls below this fraction of
    /// its initial value [default: the problem's, 1e-10].
    #[arg(long, value_name = "TOL")]
    pub tolerance: Option<f64>,
    /// Minimiser, overriding the problem's `solver.method`: pinkall-polthier (then Newton),
    /// newton, gradient-descent, ncg (Polak–Ribière+), mcf (Dziuk's implicit flow).
    #[arg(long, value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(plateau::problem::Method::NAMES))]
    pub method: Option<String>,
    /// Time step τ of `--method mcf` (a length²) [default: the area of the initial surface].
    #[arg(long, value_name = "TAU")]
    pub time_step: Option<f64>,
    /// Also write DIR/viewer.html, a self-contained interactive viewer.
    #[arg(long)]
    pub html: bool,
    /// Print nothing but the final summary.
    #[arg(long, short)]
    pub quiet: bool,
    /// Write one JSON object per iteration to stderr.
    #[arg(long)]
    pub log_json: bool,
    /// Write the surface and report.json into DIR every N iterations (atomically), so that an
    /// interrupted run can be resumed.
    #[arg(long, value_name = "N")]
    pub checkpoint_every: Option<std::num::NonZeroUsize>,
    /// Continue from the surface and report.json that a run of the same problem wrote into DIR
    /// (checkpoint, interruption or iteration limit); iteration numbers and --max-iterations
    /// count on from that run.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// After a converged solve, also compute the Morse index under the problem's boundary
    /// conditions (and its volume constraint: among volume-preserving variations) and the K
    /// lowest eigenvalues of the second variation (report.json `morse_index`, as `plateau
    /// index`); `--index` alone reports 6.
    #[arg(long, value_name = "K", num_args = 0..=1, require_equals = true, default_missing_value = "6",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    pub index: Option<usize>,
}

#[derive(Args, Debug)]
pub struct ConjugateArgs {
    /// A discrete minimal surface (e.g. `plateau solve`'s surface.obj).
    pub input: PathBuf,
    /// Output mesh file for the conjugate (a triangle soup).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Write a conforming mesh instead of the soup: the triangles glued at their shared edge
    /// midpoints, on the 1-to-4 subdivision, each corner the mean of the soup corners meeting
    /// there; edges across a period cut stay open.
    #[arg(long)]
    pub merge: bool,
    /// A mirror plane NX·x + NY·y + NZ·z = D of the surface whose edges' conjugate images are
    /// checked for straightness (repeatable; mirror planes are also detected automatically).
    #[arg(long, value_name = "NX,NY,NZ,D", allow_hyphen_values = true)]
    pub mirror_plane: Vec<String>,
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("operation").required(true).args(["reflect", "rotate_line", "rotate_arc"])))]
pub struct ExtendArgs {
    /// The surface to extend.
    pub input: PathBuf,
    /// Output mesh file.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Mirror in the plane NX·x + NY·y + NZ·z = D.
    #[arg(
        long,
        value_name = "NX,NY,NZ,D",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1
    )]
    pub reflect: Option<Vec<f64>>,
    /// Turn by 180° about the line through two points.
    #[arg(
        long,
        value_name = "X0,Y0,Z0,X1,Y1,Z1",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1
    )]
    pub rotate_line: Option<Vec<f64>>,
    /// Turn by 180° about the straight boundary arc between two boundary vertices (checked straight).
    #[arg(long, value_name = "FROM,TO", value_delimiter = ',', num_args = 1)]
    pub rotate_arc: Option<Vec<u32>>,
    /// Weld and on-plane tolerance, in mean edge lengths.
    #[arg(long, value_name = "REL", default_value_t = 1e-6)]
    pub tolerance: f64,
}

#[derive(Args, Debug)]
pub struct AssociateArgs {
    /// A discrete minimal surface.
    pub input: PathBuf,
    /// Angles φ in degrees, comma-separated (0 = the surface, 90 = its conjugate).
    #[arg(
        long,
        value_name = "DEG",
        value_delimiter = ',',
        required = true,
        allow_hyphen_values = true
    )]
    pub phi: Vec<f64>,
    /// Output pattern; `{}` is replaced by the angle.
    #[arg(short, long, value_name = "PATTERN")]
    pub output: String,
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
pub struct IndexArgs {
    /// Mesh file of a discrete minimal surface with boundary.
    pub mesh: PathBuf,
    /// A mirror plane NX·x + NY·y + NZ·z = D: the boundary vertices in it are free to move in it
    /// (a free boundary, Definition 47) instead of fixed (repeatable).
    #[arg(long, value_name = "NX,NY,NZ,D", allow_hyphen_values = true)]
    pub plane: Vec<String>,
    /// A straight line through two points: the boundary vertices on it are free to slide along
    /// it (repeatable).
    #[arg(long, value_name = "X0,Y0,Z0,X1,Y1,Z1", allow_hyphen_values = true)]
    pub line: Vec<String>,
    /// How close to a plane or line a boundary vertex must be, in mean edge lengths.
    #[arg(long, value_name = "REL", default_value_t = 1e-6)]
    pub tolerance: f64,
    /// A constant-mean-curvature surface: the index of area − λ·vol among volume-preserving
    /// variations, λ the least-squares multiplier of ∇area = λ∇vol at the surface.
    #[arg(long)]
    pub volume: bool,
    /// With --volume: the multiplier λ (= 2H) instead of the least-squares one.
    #[arg(
        long,
        value_name = "LAMBDA",
        requires = "volume",
        allow_hyphen_values = true
    )]
    pub multiplier: Option<f64>,
    /// With --volume: the apex of the volume cone (for a surface with boundary).
    #[arg(
        long,
        value_name = "X,Y,Z",
        requires = "volume",
        allow_hyphen_values = true
    )]
    pub reference: Option<String>,
    /// Number of lowest eigenvalues to report.
    #[arg(long, default_value_t = 6, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    pub k: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub format: Option<Format>,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Mesh file.
    pub mesh: PathBuf,
    /// Output PNG file.
    #[arg(short, long, value_name = "PNG")]
    pub output: PathBuf,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "640x480")]
    pub size: String,
    /// Camera azimuth and elevation in degrees.
    #[arg(
        long,
        value_name = "AZ,EL",
        default_value = "-60,25",
        allow_hyphen_values = true
    )]
    pub view: String,
    /// Draw the triangle edges.
    #[arg(long)]
    pub wireframe: bool,
    /// Colour the surface by a scalar field.
    #[arg(long, value_enum, value_name = "FIELD", default_value = "none")]
    pub color: ColorField,
    /// Shade each triangle flat instead of interpolating vertex normals.
    #[arg(long)]
    pub flat: bool,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub format: Option<Format>,
}

/// The scalar fields `plateau render --color` can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ColorField {
    /// Plain two-sided shading.
    None,
    /// |area gradient| / lumped vertex area ≈ 2|H| (Polthier Def. 46), interior vertices.
    MeanCurvature,
    /// Height: the z coordinate.
    Z,
    /// Angle defect / lumped vertex area ≈ Gauss curvature K, interior vertices.
    Gauss,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// CSV file: a header row of column names, then numbers; the first column is x.
    pub csv: PathBuf,
    /// Output PNG file.
    #[arg(short, long, value_name = "PNG")]
    pub output: PathBuf,
    /// Columns to draw on a logarithmic y axis (names or 1-based numbers, comma-separated).
    #[arg(long, value_name = "COL,...", value_delimiter = ',')]
    pub log_y: Vec<String>,
    /// Columns to plot (names or 1-based numbers); all after the first by default.
    #[arg(long, value_name = "COL,...", value_delimiter = ',')]
    pub columns: Vec<String>,
    /// One log–log plot of every column against x, with least-squares slopes.
    #[arg(long)]
    pub loglog: bool,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "800x600")]
    pub size: String,
    /// Title of the figure; the file name by default.
    #[arg(long)]
    pub title: Option<String>,
}

#[derive(Args, Debug)]
pub struct ConvergenceArgs {
    /// The experiment's name, or `list`.
    pub experiment: String,
    /// Refinement levels, comma-separated (their meaning depends on the experiment).
    #[arg(long, value_delimiter = ',', value_name = "N,N,...")]
    pub levels: Option<Vec<usize>>,
    /// Seed for random mesh families.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A small, fast sequence.
    #[arg(long)]
    pub quick: bool,
    /// Mesh files to measure instead of the generated family (experiments that accept them).
    #[arg(long = "mesh", value_name = "FILE", num_args = 1..)]
    pub meshes: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out/convergence", value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct CurvatureArgs {
    /// Mesh file.
    pub mesh: PathBuf,
    /// Mass matrix turning the integrated curvature into a function (Wardetzky Def. 3.8).
    #[arg(long, value_enum, default_value = "voronoi")]
    pub mass: MassKind,
    /// Print JSON (conventions, summary, per-vertex values) on stdout.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print one CSV row per vertex on stdout, after `#` lines stating the conventions.
    #[arg(long)]
    pub csv: bool,
    /// Also write a PLY file with the values as vertex properties.
    #[arg(short, long, value_name = "OUT.ply")]
    pub output: Option<PathBuf>,
    /// Write the PLY file as text rather than binary.
    #[arg(long)]
    pub ascii: bool,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub format: Option<Format>,
}

/// The mass matrices of `plateau curvature --mass`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MassKind {
    /// The Galerkin mass ∫φ_pφ_q (Wardetzky eq. 3.13), one sparse SPD solve.
    Full,
    /// Barycentric lumped mass Σ|T|/3.
    Lumped,
    /// Circumcentric (Voronoi) lumped mass with the obtuse-triangle rule.
    Voronoi,
}

#[derive(Args, Debug)]
pub struct HarmonicArgs {
    /// A disk-like mesh (one boundary loop, Euler characteristic 1).
    pub mesh: PathBuf,
    /// Output OBJ file with texture coordinates.
    #[arg(short, long, value_name = "OUT.obj")]
    pub output: PathBuf,
    /// Where the boundary goes.
    #[arg(long, value_enum, default_value = "circle")]
    pub boundary: BoundaryKind,
    /// The discrete conformal map u + i·u* instead of the harmonic map.
    #[arg(long)]
    pub conformal: bool,
    /// Write the planar image (u, v, 0) as the vertex positions instead of the surface (for
    /// --conformal a triangle soup, one vertex per face corner).
    #[arg(long)]
    pub planar: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Input format, overriding the extension.
    #[arg(long, value_name = "FMT")]
    pub format: Option<Format>,
}

/// The boundary curves of `plateau harmonic --boundary`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BoundaryKind {
    /// The unit circle, by arc length.
    Circle,
    /// The unit square with corners (0, 0) and (1, 1), a quarter of the boundary length per side.
    Square,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Mesh file.
    pub mesh: PathBuf,
    /// Output HTML file: one self-contained page with a WebGL viewer.
    #[arg(long, value_name = "FILE")]
    pub html: PathBuf,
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
