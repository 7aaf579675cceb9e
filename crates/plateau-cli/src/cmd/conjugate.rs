//! `plateau conjugate` and `plateau associate`: the conjugate minimal surface (Polthier
//! Algorithm 61, Theorem 60) and the associate family F^φ = cos φ · F + sin φ · F* (§3.6) of a
//! discrete minimal surface, written as triangle soups (non-conforming meshes, S*_h).

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use plateau::geometry::symmetry::{curves_in_plane, Plane};
use plateau::geometry::DVec3;
use plateau::io::{self, WriteOptions};
use plateau::minimal::symmetry_lines::{conjugate_straightness, symmetry_report, SymmetryReport};
use plateau::minimal::{self, ConjugateSurface, MinimalProblem, PinkallPolthier};

use crate::args::{AssociateArgs, ConjugateArgs};

/// Loads a surface, takes one Pinkall–Polthier step from it with its boundary held (the harmonic
/// map Algorithm 61 conjugates; the identity for an exactly minimal surface) and conjugates it.
fn conjugate_of(
    path: &Path,
) -> anyhow::Result<(plateau::io::LoadedMesh, ConjugateSurface, SymmetryReport)> {
    let m = io::load(path, None).context("cannot load the surface")?;
    let problem = MinimalProblem::fixed_boundary(m.mesh.clone(), m.positions.clone())?;
    let mut pp = PinkallPolthier::new(&problem.mesh, &problem.conditions)?;
    let step = pp.step(&problem.mesh, &problem.initial)?;
    let c = minimal::conjugate_surface(&problem.mesh, &step)?;
    let report = symmetry_report(&problem.mesh, &step.image, &c, SYMMETRY_TOLERANCE);
    Ok((m, c, report))
}

/// Tolerance (in mean edge lengths) for detecting mirror planes and straight boundary runs.
const SYMMETRY_TOLERANCE: f64 = 1e-8;

fn parse_plane(s: &str) -> anyhow::Result<Plane> {
    let [nx, ny, nz, d] = super::parse_numbers("--mirror-plane", s)?;
    Ok(Plane::new(DVec3::new(nx, ny, nz), d)?)
}

fn describe_symmetry(r: &SymmetryReport) {
    let planes: Vec<_> = r.planar_curves.iter().map(|(p, _)| p).collect();
    let mut distinct: Vec<&Plane> = Vec::new();
    for p in planes {
        if !distinct.iter().any(|q| {
            q.normal.dot(p.normal).abs() > 1.0 - 1e-9 && q.signed_distance(p.point).abs() < 1e-9
        }) {
            distinct.push(p);
        }
    }
    eprintln!(
        "planar symmetry curves: {} in {} mirror planes; conjugate images straight to {:.2e} (Thm 57.4: max distance from the best-fit line / its length)",
        r.planar_curves.len(),
        distinct.len(),
        r.worst_straightness()
    );
    eprintln!(
        "straight boundary lines (≥ 3 edges): {}; conjugate images planar to {:.2e} (max distance from the best-fit plane / length)",
        r.straight_lines.len(),
        r.worst_planarity()
    );
}

fn describe(c: &ConjugateSurface) {
    eprintln!(
        "closedness defect {:.2e}; edge lengths kept to {:.2e} (Thm 60.4); M** = −M to {:.2e} (Thm 60.5)",
        c.closedness_defect, c.max_edge_length_error, c.double_conjugate_error
    );
    for (k, p) in c.periods.iter().enumerate() {
        eprintln!(
            "period around boundary loop {k}: ({:.6e}, {:.6e}, {:.6e})",
            p.x, p.y, p.z
        );
    }
}

/// Edge-midpoint images closer than this (relative to the surface's size) are one vertex.
const MERGE_TOLERANCE: f64 = 1e-9;

pub fn run_conjugate(a: &ConjugateArgs) -> anyhow::Result<ExitCode> {
    let planes = a
        .mirror_plane
        .iter()
        .map(|s| parse_plane(s))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (m, c, report) = conjugate_of(&a.input)?;
    super::prepare_output(&a.output)?;
    let merged = a
        .merge
        .then(|| c.merged_at_midpoints(&m.mesh, MERGE_TOLERANCE));
    let (positions, triangles) = match &merged {
        Some(g) => (&g.positions, &g.triangles),
        None => (&c.soup_positions, &c.soup_triangles),
    };
    io::write_triangles(
        &a.output,
        None,
        positions,
        triangles,
        WriteOptions::default(),
    )
    .context("cannot write the conjugate surface")?;
    describe(&c);
    describe_symmetry(&report);
    for (k, plane) in planes.iter().enumerate() {
        let curves = curves_in_plane(&m.mesh, &m.positions, plane, SYMMETRY_TOLERANCE);
        anyhow::ensure!(
            !curves.is_empty(),
            "--mirror-plane {}: no interior edge of the surface lies in that plane",
            a.mirror_plane[k]
        );
        for curve in curves {
            let check = conjugate_straightness(&m.mesh, &c, &curve.chain);
            eprintln!(
                "mirror plane {}: curve of {} edges, conjugate image straight to {:.2e}",
                a.mirror_plane[k],
                curve.chain.edges.len(),
                check.relative_deviation
            );
        }
    }
    match &merged {
        Some(g) => eprintln!(
            "conjugate: {} triangles, {} vertices (merged at edge midpoints; {} edges kept open \
             across the period cut; corners moved by at most {:.2e} of the size to merge) -> {}",
            g.triangles.len(),
            g.positions.len(),
            g.unmerged_edges,
            g.max_corner_spread,
            a.output.display()
        ),
        None => eprintln!(
            "conjugate: {} triangles (a triangle soup glued at edge midpoints) -> {}",
            c.soup_triangles.len(),
            a.output.display()
        ),
    }
    Ok(ExitCode::SUCCESS)
}

pub fn run_associate(a: &AssociateArgs) -> anyhow::Result<ExitCode> {
    if !a.output.contains("{}") && a.phi.len() > 1 {
        anyhow::bail!("with several angles the output pattern needs a {{}} for the angle, e.g. assoc-{{}}.obj");
    }
    let (m, c, report) = conjugate_of(&a.input)?;
    describe(&c);
    describe_symmetry(&report);
    for &phi_deg in &a.phi {
        anyhow::ensure!(phi_deg.is_finite(), "--phi {phi_deg} is not a finite angle");
        let phi = phi_deg.to_radians();
        // On each triangle F^φ = cos φ · F + sin φ · F* (Polthier §3.6), F the surface itself.
        let mut soup: Vec<DVec3> = Vec::with_capacity(c.soup_positions.len());
        for f in m.mesh.faces() {
            for (k, v) in m.mesh.face_vertices(f).into_iter().enumerate() {
                let star = c.soup_positions[3 * f.idx() + k];
                soup.push(phi.cos() * m.positions[v] + phi.sin() * star);
            }
        }
        let path = a.output.replace("{}", &format!("{phi_deg}"));
        let path = Path::new(&path);
        super::prepare_output(path)?;
        io::write_triangles(
            path,
            None,
            &soup,
            &c.soup_triangles,
            WriteOptions::default(),
        )
        .with_context(|| format!("cannot write {}", path.display()))?;
        eprintln!("φ = {phi_deg}° -> {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
