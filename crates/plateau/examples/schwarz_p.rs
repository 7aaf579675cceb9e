//! Polthier Figure 3.2: the Schwarz P surface by the conjugate surface construction.
//!
//! Solves the Plateau problem on the quarter of Schwarz's D skew quadrilateral (corners
//! (½,½,0), (1,1,0), (1,½,½), (½,½,½), sides sliding on their lines), conjugates it (Algorithm 61)
//! and reflects the conjugate in its four mirror planes into the 48 copies of a unit cell of the P
//! surface. Prints, per grid size n, the D quarter's area, the conjugate's area (equal: Theorem
//! 60.4), the planarity of the images of the straight sides (Theorem 57.4), the cell edge, and the
//! P area per unit cell against the literature's 2.3451; the D area per unit cube (6 quarters)
//! is printed beside the literature's 1.9193, and the side edges contracted for n ≥ 10 (see
//! `plateau::minimal::schwarz::solve_d_quarter`) with the smallest angle of the D quarter.
//!
//! ```sh
//! cargo run --release -p plateau --example schwarz_p -- out 6 8 12 16
//! plateau render out/schwarz-p-cell.obj -o docs/images/schwarz-p-cell.png --view -60,25
//! ```
//!
//! Writes DIR/schwarz-d-quarter.obj, DIR/schwarz-p-quarter.obj (the conjugate soup) and
//! DIR/schwarz-p-cell.obj (the welded cell) for the finest n.

use std::path::PathBuf;
use std::process::ExitCode;

use plateau::geometry;
use plateau::io::{self, WriteOptions};
use plateau::minimal::schwarz::{schwarz_p_from_d, SCHWARZ_P_AREA_PER_UNIT_CELL};
use plateau::minimal::MinimalSettings;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "out".into()));
    let sizes: Vec<usize> = args.filter_map(|a| a.parse().ok()).collect();
    let sizes = if sizes.is_empty() { vec![6, 8] } else { sizes };
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("cannot create {}: {e}", dir.display());
        return ExitCode::from(2);
    }
    println!("n,vertices,d_quarter_area,conjugate_area,max_side_planarity,cell_edge,p_area_per_cell,p_error,d_area_per_unit_cube,contracted,iterations,min_angle");
    let mut last = None;
    for &n in &sizes {
        let p = match schwarz_p_from_d(n, &MinimalSettings::default()) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("n = {n}: {e}");
                return ExitCode::from(2);
            }
        };
        let planarity = p
            .sides
            .iter()
            .map(|s| s.relative_deviation)
            .fold(0.0, f64::max);
        println!(
            "{n},{},{:.12},{:.12},{:.2e},{:.10},{:.8},{:.2e},{:.8},{},{},{:.4}",
            p.d_mesh.n_vertices(),
            p.d_area,
            p.conjugate_area,
            planarity,
            p.cell_edge,
            p.area_per_unit_cell,
            p.area_per_unit_cell - SCHWARZ_P_AREA_PER_UNIT_CELL,
            6.0 * p.d_area,
            p.contracted_side_edges,
            p.d_iterations,
            geometry::min_angle(&p.d_mesh, &p.d_positions).unwrap_or(0.0),
        );
        last = Some(p);
    }
    let Some(p) = last else {
        return ExitCode::SUCCESS;
    };
    let cell_area = geometry::total_area(&p.cell.mesh, &p.cell.positions);
    eprintln!(
        "cell: {} vertices, {} faces, χ = {}, {} boundary loops, conforming area / a² = {:.8}",
        p.cell.mesh.n_vertices(),
        p.cell.mesh.n_faces(),
        p.cell.mesh.euler_characteristic(),
        p.cell.mesh.boundary_loops().len(),
        cell_area / (p.cell_edge * p.cell_edge)
    );
    let opts = WriteOptions::default();
    let results = [
        io::save(
            &dir.join("schwarz-d-quarter.obj"),
            None,
            &p.d_mesh,
            &p.d_positions,
            opts,
        ),
        io::write_triangles(
            &dir.join("schwarz-p-quarter.obj"),
            None,
            &p.conjugate.soup_positions,
            &p.conjugate.soup_triangles,
            opts,
        ),
        io::save(
            &dir.join("schwarz-p-cell.obj"),
            None,
            &p.cell.mesh,
            &p.cell.positions,
            opts,
        ),
    ];
    for r in results {
        if let Err(e) = r {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    }
    eprintln!(
        "wrote {}/schwarz-{{d-quarter,p-quarter,p-cell}}.obj",
        dir.display()
    );
    ExitCode::SUCCESS
}
