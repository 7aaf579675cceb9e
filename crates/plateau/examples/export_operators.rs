//! Writes meshes and plateau's operator matrices (Matrix Market) for comparison with libigl.
//!
//! `cargo run --release --example export_operators -- DIR` writes, for a few small test meshes
//! NAME, the files NAME.obj, NAME_edges.txt (one `a b` line per `EdgeId`), and NAME_cot.mtx,
//! NAME_mass_bary.mtx, NAME_mass_voronoi.mtx, NAME_cr.mtx, NAME_cr_mass.mtx. With `--bench` it
//! writes only the benchmark tori bench_10k.obj, bench_100k.obj, bench_1M.obj. Prints the files.

#[path = "../benches/bench_mesh.rs"]
mod bench_mesh;

use plateau::fem::{self, Csc};
use plateau::geometry::{DVec3, Positions};
use plateau::mesh::SurfaceMesh;
use std::io::{BufWriter, Write};
use std::path::Path;

fn write_obj(path: &Path, mesh: &SurfaceMesh, pos: &Positions) -> std::io::Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    for p in pos.as_slice() {
        // `{:e}` of f64 is the shortest representation that round-trips exactly.
        writeln!(w, "v {:e} {:e} {:e}", p.x, p.y, p.z)?;
    }
    for t in mesh.triangles() {
        writeln!(w, "f {} {} {}", t[0].0 + 1, t[1].0 + 1, t[2].0 + 1)?;
    }
    w.flush()
}

fn write_mtx(path: &Path, a: &Csc) -> std::io::Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "%%MatrixMarket matrix coordinate real general")?;
    writeln!(w, "{} {} {}", a.nrows(), a.ncols(), a.val().len())?;
    let (cp, ri, v) = (a.col_ptr(), a.row_idx(), a.val());
    for j in 0..a.ncols() {
        for s in cp[j]..cp[j + 1] {
            writeln!(w, "{} {} {:e}", ri[s] + 1, j + 1, v[s])?;
        }
    }
    w.flush()
}

fn grid(n: u32, shear: f64, lift: f64, jitter: f64, seed: u64) -> (SurfaceMesh, Positions) {
    let mut rng = bench_mesh::Rng(seed);
    let mut p = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (mut x, mut y) = (i as f64 / n as f64, j as f64 / n as f64);
            if i > 0 && i < n && j > 0 && j < n {
                x += jitter * rng.next_f64() / n as f64;
                y += jitter * rng.next_f64() / n as f64;
            }
            let z = lift * (3.0 * x).sin() * (2.0 * y).cos();
            p.push(DVec3::new(x + shear * y, y, z));
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    (
        SurfaceMesh::from_triangles(p.len(), &t).expect("grid"),
        Positions::from_vec(p),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let bench = args.iter().any(|a| a == "--bench");
    let dir = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .ok_or("usage: export_operators [--bench] DIR")?;
    let dir = Path::new(dir);
    std::fs::create_dir_all(dir)?;
    if bench {
        for (label, nx, ny) in bench_mesh::SIZES {
            let (m, p) = bench_mesh::jittered_torus(nx, ny, 2026);
            let path = dir.join(format!("bench_{label}.obj"));
            write_obj(&path, &m, &p)?;
            println!("{} ({} vertices)", path.display(), m.n_vertices());
        }
        return Ok(());
    }
    let meshes = [
        ("torus", bench_mesh::jittered_torus(24, 12, 7)),
        ("lifted_grid", grid(8, 0.0, 0.4, 0.35, 3)),
        ("sheared_grid", grid(7, 1.6, 0.0, 0.0, 1)),
        ("jittered_grid", grid(9, 0.3, 0.0, 0.4, 5)),
    ];
    for (name, (m, p)) in meshes {
        write_obj(&dir.join(format!("{name}.obj")), &m, &p)?;
        let mut w = BufWriter::new(std::fs::File::create(
            dir.join(format!("{name}_edges.txt")),
        )?);
        for e in m.edges() {
            let [a, b] = m.edge_vertices(e);
            writeln!(w, "{} {}", a.0, b.0)?;
        }
        w.flush()?;
        let ops = [
            ("cot", fem::p1_stiffness(&m, &p)?),
            ("mass_bary", fem::p1_mass_lumped_matrix(&m, &p)?),
            ("mass_voronoi", fem::p1_mass_voronoi_matrix(&m, &p)?),
            ("cr", fem::cr_stiffness(&m, &p)?),
            ("cr_mass", fem::cr_mass_matrix(&m, &p)?),
        ];
        for (op, a) in ops {
            let path = dir.join(format!("{name}_{op}.mtx"));
            write_mtx(&path, &a)?;
            println!("{}", path.display());
        }
    }
    Ok(())
}
