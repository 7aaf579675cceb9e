//! `plateau operator KIND MESH -o FILE.mtx`: export a discrete operator as Matrix Market.

use std::process::ExitCode;

use anyhow::Context;
use plateau::fem::{self, LumpedMass};
use plateau::geometry;
use plateau::io;
use plateau::linalg::matrix_market::{write_matrix_market, MatrixMarketSymmetry};

use crate::args::{OperatorArgs, OperatorKind};

pub fn run(a: &OperatorArgs) -> anyhow::Result<ExitCode> {
    let m = io::load(&a.mesh, a.format).context("cannot load the mesh")?;
    let (mesh, pos) = (&m.mesh, &m.positions);
    let lengths = || -> anyhow::Result<geometry::EdgeLengths> {
        let l = geometry::edge_lengths(mesh, pos);
        Ok(match a.mollify {
            Some(delta) => {
                let n = l.len().max(1) as f64;
                let mean = l.as_slice().iter().sum::<f64>() / n;
                fem::mollify_edge_lengths(mesh, &l, delta * mean)?
            }
            None => l,
        })
    };
    let matrix = match a.kind {
        OperatorKind::Cotan if a.mollify.is_some() => {
            fem::p1_stiffness_intrinsic(mesh, &lengths()?)?
        }
        OperatorKind::Cotan => fem::p1_stiffness(mesh, pos)?,
        OperatorKind::MassFull => fem::p1_mass_full(mesh, pos)?,
        OperatorKind::MassLumped => fem::p1_mass_lumped_matrix(mesh, pos)?,
        OperatorKind::MassVoronoi => fem::p1_mass_voronoi_matrix(mesh, pos)?,
        OperatorKind::CrCotan => fem::cr_stiffness(mesh, pos)?,
        OperatorKind::CrMass => fem::cr_mass_matrix(mesh, pos)?,
        OperatorKind::Combinatorial => fem::combinatorial_laplacian(mesh),
        OperatorKind::DistanceWeighted => fem::distance_weighted_laplacian(mesh, pos)?,
        OperatorKind::FivePoint => fem::five_point_laplacian(mesh, pos)?,
        OperatorKind::LaplaceBeltrami => {
            fem::laplace_beltrami_p1(mesh, pos, LumpedMass::Barycentric)?
        }
        OperatorKind::IdtCotan => {
            let idt = fem::intrinsic_delaunay_laplacian(mesh, &lengths()?)?;
            eprintln!("intrinsic Delaunay triangulation: {} edge flips", idt.flips);
            idt.stiffness
        }
    };
    super::prepare_output(&a.output)?;
    let symmetry = if a.kind == OperatorKind::LaplaceBeltrami {
        MatrixMarketSymmetry::General
    } else {
        MatrixMarketSymmetry::SymmetricLower
    };
    write_matrix_market(&a.output, matrix.as_ref(), symmetry).context("cannot write the matrix")?;
    let index = match a.kind {
        OperatorKind::CrCotan | OperatorKind::CrMass => "edge midpoints (EdgeId order)",
        _ => "vertices",
    };
    eprintln!(
        "{}: {}×{} on {index}, {} stored entries -> {}",
        a.kind.name(),
        matrix.nrows(),
        matrix.ncols(),
        matrix.compute_nnz(),
        a.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
