//! Runs the real `plateau` binary on generated meshes.

use std::path::Path;

mod common;
use common::{ok, ok_stderr, plateau};

fn info(path: &Path) -> serde_json::Value {
    serde_json::from_str(&ok(&["info", path.to_str().unwrap(), "--json"])).unwrap()
}

#[test]
fn icosphere_info_reports_sphere_topology() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("sphere.ply");
    ok(&[
        "generate",
        "icosphere",
        "--level",
        "2",
        "-o",
        f.to_str().unwrap(),
    ]);
    let j = info(&f);
    assert_eq!(j["vertices"], 162);
    assert_eq!(j["non_delaunay_edges"], 0);
    assert_eq!(j["edges"], 480);
    assert_eq!(j["faces"], 320);
    assert_eq!(j["euler_characteristic"], 2);
    assert_eq!(j["genus"], 0);
    assert_eq!(j["boundary_loops"], 0);
    assert_eq!(j["orientable"], true);
    let vol = j["volume"].as_f64().unwrap();
    let sphere = 4.0 * std::f64::consts::PI / 3.0;
    assert!(vol < sphere && vol > 0.95 * sphere, "volume {vol}");
}

#[test]
fn torus_has_genus_one_and_disk_has_boundary() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("torus.obj");
    ok(&["generate", "torus", "-o", t.to_str().unwrap()]);
    let j = info(&t);
    assert_eq!(j["euler_characteristic"], 0);
    assert_eq!(j["genus"], 1);
    let d = dir.path().join("disk.off");
    ok(&["generate", "disk", "-o", d.to_str().unwrap()]);
    let j = info(&d);
    assert_eq!(j["euler_characteristic"], 1);
    assert_eq!(j["boundary_loops"], 1);
    assert!(j["volume"].is_null());
}

#[test]
fn convert_round_trips_through_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("cat.obj");
    ok(&["generate", "discrete-catenoid", "-o", src.to_str().unwrap()]);
    let reference = info(&src);
    for ext in ["off", "ply", "stl", "jvx"] {
        let dst = dir.path().join(format!("cat.{ext}"));
        ok(&["convert", src.to_str().unwrap(), dst.to_str().unwrap()]);
        let j = info(&dst);
        for key in [
            "vertices",
            "edges",
            "faces",
            "boundary_loops",
            "euler_characteristic",
        ] {
            assert_eq!(j[key], reference[key], "{ext}: {key}");
        }
        let (a, b) = (
            j["area"].as_f64().unwrap(),
            reference["area"].as_f64().unwrap(),
        );
        // STL stores single precision.
        assert!((a - b).abs() < 1e-5 * b, "{ext}: area {a} vs {b}");
    }
}

#[test]
fn malformed_file_names_its_line_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.obj");
    std::fs::write(&f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n").unwrap();
    let out = plateau(&["info", f.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.obj:4"), "{err}");
}

#[test]
fn non_manifold_edge_is_reported_with_its_vertices() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("fin.obj");
    std::fs::write(
        &f,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
    )
    .unwrap();
    let j = info(&f);
    assert_eq!(j["manifold"], false);
    let problem = j["problem"].as_str().unwrap();
    assert!(problem.contains("non-manifold edge (0, 1)"), "{problem}");
    assert!(problem.contains("line 8"), "{problem}");
    // Converting it is an error, exit status 2.
    let out = plateau(&[
        "convert",
        f.to_str().unwrap(),
        dir.path().join("x.off").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn orient_repairs_a_flipped_face() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("flip.obj");
    std::fs::write(&f, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 4 3\n").unwrap();
    let j = info(&f);
    assert_eq!(j["coherently_oriented"], false);
    assert_eq!(j["orientable"], true);
    assert_eq!(j["euler_characteristic"], 1);
    let g = dir.path().join("fixed.obj");
    ok(&["orient", f.to_str().unwrap(), g.to_str().unwrap()]);
    assert_eq!(info(&g)["coherently_oriented"], true);
}

#[test]
fn generate_rejects_unknown_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let out = plateau(&[
        "generate",
        "icosphere",
        "--no-such-param",
        "3",
        "-o",
        dir.path().join("x.obj").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = plateau(&["generate", "icosphere", "--level", "-3", "-o", "x.obj"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!Path::new("x.obj").exists());
}

#[test]
fn the_readme_main_job_shows_a_discrete_minimal_catenoid() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("out").join("catenoid.obj");
    let f = f.to_str().unwrap();
    ok(&[
        "generate",
        "discrete-catenoid",
        "--k",
        "24",
        "--rows",
        "12",
        "--delta",
        "0.125",
        "-o",
        f,
    ]);
    let j = info(Path::new(f));
    assert_eq!(j["vertices"], 24 * 13);
    assert_eq!(j["faces"], 2 * 24 * 12);
    assert_eq!(j["boundary_loops"], 2);
    let g = j["max_interior_area_gradient"].as_f64().unwrap();
    assert!(g < 1e-13, "Theorem 63: interior area gradient {g}");
    // The smooth catenoid sampled on a grid is not discrete minimal.
    let s = dir.path().join("smooth.obj");
    ok(&["generate", "catenoid", "-o", s.to_str().unwrap()]);
    let g = info(&s)["max_interior_area_gradient"].as_f64().unwrap();
    assert!(g > 1e-6, "sampled smooth catenoid: {g}");
}

#[test]
fn info_counts_the_edges_that_are_not_delaunay() {
    // A thin rhombus split along its long diagonal: the two angles opposite the diagonal are
    // 2·atan(1/0.2) ≈ 157.4° each, so that edge is not Delaunay; split along the short one it is.
    let dir = tempfile::tempdir().unwrap();
    let v = "v 0 0 0\nv 2 0 0\nv 1 0.2 0\nv 1 -0.2 0\n";
    for (name, faces, bad) in [
        ("long.obj", "f 1 2 3\nf 2 1 4\n", 1),
        ("short.obj", "f 1 4 3\nf 2 3 4\n", 0),
    ] {
        let f = dir.path().join(name);
        std::fs::write(&f, format!("{v}{faces}")).unwrap();
        assert_eq!(info(&f)["non_delaunay_edges"], bad, "{name}");
    }
}

#[test]
fn operator_exports_matrix_market_with_the_documented_sign_and_indexing() {
    use plateau::linalg::matrix_market::read_matrix_market;
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("torus.off");
    ok(&[
        "generate",
        "torus",
        "--m",
        "9",
        "--n",
        "6",
        "-o",
        mesh.to_str().unwrap(),
    ]);
    let area = info(&mesh)["area"].as_f64().unwrap();
    for (kind, rows) in [
        ("cotan", 54),
        ("idt-cotan", 54),
        ("combinatorial", 54),
        ("cr-cotan", 162),
    ] {
        let f = dir.path().join(format!("{kind}.mtx"));
        ok(&[
            "operator",
            kind,
            mesh.to_str().unwrap(),
            "-o",
            f.to_str().unwrap(),
        ]);
        let l = read_matrix_market(&f).unwrap();
        assert_eq!((l.nrows(), l.ncols()), (rows, rows), "{kind}");
        // L·1 = 0 and a positive diagonal (PSD sign convention).
        for j in 0..l.ncols() {
            let col: f64 = l.val_of_col(j).iter().sum();
            assert!(col.abs() < 1e-12, "{kind}: column {j} sums to {col}");
        }
        assert!(l.val_of_col(0).iter().any(|&x| x > 0.0), "{kind}");
    }
    for kind in ["mass-full", "mass-lumped", "mass-voronoi", "cr-mass"] {
        let f = dir.path().join(format!("{kind}.mtx"));
        ok(&[
            "operator",
            kind,
            mesh.to_str().unwrap(),
            "-o",
            f.to_str().unwrap(),
        ]);
        let m = read_matrix_market(&f).unwrap();
        let total: f64 = (0..m.ncols()).flat_map(|j| m.val_of_col(j).to_vec()).sum();
        assert!(
            (total - area).abs() < 1e-12 * area,
            "{kind}: 1ᵀM1 = {total} vs area {area}"
        );
    }
}

#[test]
fn mobius_strip_is_reported_non_orientable_and_orient_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("mobius.obj");
    let n = 5;
    let mut s = String::new();
    for (r, z) in [(1.0f64, 0.3), (1.3, -0.3)] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            s += &format!("v {} {} {z}\n", r * a.cos(), r * a.sin());
        }
    }
    for i in 0..n {
        let (a, b) = (i, i + n);
        let (c, d) = if i + 1 < n {
            (i + 1, i + 1 + n)
        } else {
            (n, 0)
        };
        s += &format!(
            "f {} {} {}\nf {} {} {}\n",
            a + 1,
            c + 1,
            b + 1,
            b + 1,
            c + 1,
            d + 1
        );
    }
    std::fs::write(&f, s).unwrap();
    let j = info(&f);
    assert_eq!(j["orientable"], false);
    assert_eq!(j["euler_characteristic"], 0);
    assert_eq!(j["edges"], 20);
    assert!(j["problem"].as_str().unwrap().contains("not orientable"));
    let out = plateau(&[
        "orient",
        f.to_str().unwrap(),
        dir.path().join("o.obj").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn default_solve_converges_and_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = plateau(&[
        "solve",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "obj,ply",
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for f in [
        "surface.obj",
        "surface.ply",
        "surface.png",
        "convergence.png",
        "report.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    for key in [
        "problem",
        "vertices",
        "faces",
        "iterations",
        "converged",
        "area",
        "volume",
        "max_area_gradient",
        "conformal_energy",
        "history",
        "timings",
        "plateau_version",
    ] {
        assert!(r.get(key).is_some(), "report.json lacks {key}");
    }
    assert_eq!(r["converged"], true);
    assert!(r["volume"].is_null(), "a catenoid has boundary");
    assert!(r["gradient_ratio"].as_f64().unwrap() <= 1e-10);
    // The discrete area lies within discretisation error of the smooth catenoid's
    // π·a·(2h + a·sinh(2h/a)) and never increased along the iteration (Prop. 56).
    let (area, smooth) = (
        r["area"].as_f64().unwrap(),
        r["reference_area"]["value"].as_f64().unwrap(),
    );
    assert!((smooth - 5.991_796_975_8).abs() < 1e-9, "{smooth}");
    assert!((area - smooth).abs() < 5e-3, "{area} vs {smooth}");
    assert_eq!(r["area_increases"], 0);
    // The catenoid's cylinder triangulation stays Delaunay, and nothing collapsed.
    assert_eq!(r["non_delaunay_edges"], 0);
    assert_eq!(r["opened_boundary_triangles"], 0);
    let areas: Vec<f64> = r["history"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h["area"].as_f64().unwrap())
        .collect();
    assert!(areas.windows(2).all(|w| w[1] <= w[0] + 1e-12), "{areas:?}");
    // The written surface reads back with the same counts.
    let j = info(&out.join("surface.ply"));
    assert_eq!(j["vertices"], r["vertices"]);
    assert_eq!(j["boundary_loops"], 2);
}

#[test]
fn too_few_iterations_exit_1_with_outputs_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let run = plateau(&[
        "solve",
        "--out",
        out.to_str().unwrap(),
        "--max-iterations",
        "2",
    ]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("NOT converged"), "{err}");
    assert!(err.contains("--resume"), "{err}");
    // Two steps in, the catenoid's area (5.99) is below that of the two discs (6.27): the
    // surface is connected, not pinched into them, and no hint may say it is.
    assert!(!err.contains("pinched"), "{err}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["converged"], false);
    assert_eq!(r["iterations"], 2);
    assert!(out.join("surface.obj").is_file() && out.join("surface.png").is_file());
}

#[test]
fn malformed_problem_file_exits_2_naming_the_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.toml");
    std::fs::write(
        &f,
        "name = \"x\"\n[surface]\ngenerator = \"cylinder\"\n[[boundary]]\ncurve = { type = \"circle\", center = [0,0,0], normal = [0,0,1], radius = \"big\" }\ncondition = \"fixed\"\n",
    )
    .unwrap();
    let out = plateau(&[
        "solve",
        f.to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("radius"), "{err}");
    assert!(err.contains("line 5") || err.contains(":5"), "{err}");
}

#[test]
fn example_catenoid_problem_file_matches_the_builtin_default() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems/catenoid.toml");
    let out = dir.path().join("o");
    ok(&[
        "solve",
        root.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["converged"], true);
    assert!(
        r["reference_area"]["value"].is_number(),
        "the example is the default problem"
    );
}

#[test]
fn conjugate_of_the_solved_catenoid_is_a_congruent_soup_with_a_vertical_period() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    ok(&["solve", "--out", out.to_str().unwrap(), "--quiet"]);
    let conj = out.join("conjugate.obj");
    let run = plateau(&[
        "conjugate",
        out.join("surface.obj").to_str().unwrap(),
        "-o",
        conj.to_str().unwrap(),
    ]);
    assert!(run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    // "edge lengths kept to X (Thm 60.4)": X must be tiny (Evolver's adjoint keeps them to ~1e-3).
    let kept: f64 = err
        .split("edge lengths kept to ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!(kept < 1e-9, "{err}");
    assert!(err.contains("period around boundary loop 0"), "{err}");
    let surface = info(&out.join("surface.obj"));
    let soup = info(&conj);
    assert_eq!(soup["faces"], surface["faces"]);
    // Every triangle is on its own (glued only at edge midpoints).
    assert_eq!(soup["components"], surface["faces"]);
    let (a, b) = (
        soup["area"].as_f64().unwrap(),
        surface["area"].as_f64().unwrap(),
    );
    assert!(
        (a - b).abs() < 1e-9 * b,
        "congruent triangles have the same total area: {a} vs {b}"
    );
    // Merged at midpoints: one connected, manifold disk (the cut stays open) on the 1-to-4
    // subdivision, with χ = 1 and the area of the congruent triangles up to the corner merge.
    let merged = out.join("conjugate-merged.obj");
    let run = plateau(&[
        "conjugate",
        out.join("surface.obj").to_str().unwrap(),
        "-o",
        merged.to_str().unwrap(),
        "--merge",
    ]);
    assert!(run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("merged at edge midpoints"), "{err}");
    let m = info(&merged);
    assert_eq!(m["faces"], 4 * surface["faces"].as_u64().unwrap());
    assert_eq!(m["components"], 1, "{m}");
    assert_eq!(m["euler_characteristic"], 1, "{m}");
    let am = m["area"].as_f64().unwrap();
    assert!((am - b).abs() < 1e-3 * b, "{am} vs {b}");
    let run = plateau(&[
        "associate",
        out.join("surface.obj").to_str().unwrap(),
        "--phi",
        "0,90",
        "-o",
        out.join("assoc-{}.obj").to_str().unwrap(),
    ]);
    assert!(run.status.success());
    assert!(out.join("assoc-0.obj").is_file() && out.join("assoc-90.obj").is_file());
}

#[test]
fn convergence_pde_experiments_write_tables_and_plots() {
    let listed = ok(&["convergence", "list"]);
    for name in ["dirichlet", "geodesics", "hodge"] {
        assert!(listed.contains(name), "{listed}");
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    ok(&["convergence", "hodge", "--levels", "1,2,3", "--out", out]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("hodge.json")).unwrap())
            .unwrap();
    let checks = json["checks"].as_array().unwrap();
    assert!(!checks.is_empty() && checks.iter().all(|c| c["passed"] == true));
    let csv = std::fs::read_to_string(dir.path().join("hodge.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    for f in ["hodge.md", "hodge-1.png", "hodge-2.png"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    // An out-of-range level is an error (exit 2), not a panic.
    let bad = plateau(&["convergence", "geodesics", "--levels", "9", "--out", out]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn convergence_measures_given_meshes_against_the_smooth_catenoid() {
    let dir = tempfile::tempdir().unwrap();
    let solved = dir.path().join("solved");
    ok(&[
        "solve",
        "--out",
        solved.to_str().unwrap(),
        "--format",
        "obj",
    ]);
    let surface = solved.join("surface.obj");
    let out = dir.path().join("conv");
    ok(&[
        "convergence",
        "catenoid",
        "--mesh",
        surface.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(out.join("catenoid.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    assert!(lines[0].starts_with("m,n_vertices,h,area_error,hausdorff"));
    // The default solution (64 × 16 quads) is within 2e-3 of the smooth catenoid.
    let hausdorff: f64 = lines[1].split(',').nth(4).unwrap().parse().unwrap();
    assert!(hausdorff > 0.0 && hausdorff < 2e-3, "{hausdorff}");
    for f in ["catenoid.md", "catenoid.json", "catenoid.png"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // An experiment with a fixed family refuses mesh files (exit 2, naming the experiment).
    let r = plateau(&[
        "convergence",
        "lantern",
        "--mesh",
        surface.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("lantern"));
    let list = ok(&["convergence", "list"]);
    for name in ["cylinder-4-8", "lantern", "catenoid"] {
        assert!(list.contains(name), "{list}");
    }
}

#[test]
fn schwarz_d_problem_runs_its_refinement_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems/schwarz-d.toml");
    let out = dir.path().join("o");
    ok(&[
        "solve",
        root.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["converged"], true);
    assert!(r["gradient_ratio"].as_f64().unwrap() <= 1e-10);
    // levels = 2: the 25-vertex patch, then 81 and 289 vertices (V' = V + E).
    let levels: Vec<u64> = r["levels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["vertices"].as_u64().unwrap())
        .collect();
    assert_eq!(levels, [25, 81, 289]);
    assert_eq!(r["vertices"], 289);
    assert!(r["flips"].as_u64().is_some());
}

#[test]
fn index_of_a_flat_disk_is_zero_with_the_dirichlet_spectrum_of_the_disk() {
    // A planar disk with its boundary fixed is a stable minimal surface: Morse index 0, and the
    // normal Hessian is the cotan Laplacian, whose lowest eigenvalues approximate those of the
    // unit disk: j₀,₁² = 5.7832 and the double j₁,₁² = 14.682.
    let dir = tempfile::tempdir().unwrap();
    let disk = dir.path().join("disk.obj");
    ok(&[
        "generate",
        "disk",
        "--rings",
        "6",
        "-o",
        disk.to_str().unwrap(),
    ]);
    let r: serde_json::Value =
        serde_json::from_str(&ok(&["index", disk.to_str().unwrap(), "--json"])).unwrap();
    assert_eq!(r["index"], 0, "{r}");
    let lowest: Vec<f64> = r["lowest"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((lowest[0] - 5.7832).abs() < 0.03 * 5.7832, "{lowest:?}");
    assert!(
        (lowest[1] - lowest[2]).abs() < 1e-9 * lowest[1],
        "{lowest:?}"
    );
    assert!((lowest[1] - 14.682).abs() < 0.05 * 14.682, "{lowest:?}");
    assert_eq!(r["free_vertices"], 91);
}

fn lowest_of(r: &serde_json::Value) -> Vec<f64> {
    r["lowest"]
        .as_array()
        .unwrap_or_else(|| panic!("no eigenvalues: {r}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn index_under_a_mirror_plane_is_the_even_half_of_the_reflected_surface() {
    // The half catenoid of the examples, free on its mirror plane z = 0. Its solution reflected
    // in z = 0 (`plateau extend`) is exactly symmetric, and its spectrum with the boundary fixed
    // splits into the even eigenvalues (the half free in the plane: Neumann) and the odd ones
    // (the half fixed on the plane: Dirichlet). `solve --index` and `index --plane` agree.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("half");
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/problems/half-catenoid.toml"
    );
    let o = out.to_str().unwrap();
    let stderr = ok_stderr(&["solve", example, "--out", o, "--index=10"]);
    assert!(
        stderr.contains("Morse index 0 (512 varied vertices, 0 held, 0 translations excluded)"),
        "{stderr}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let solved = &report["morse_index"];
    assert_eq!(solved["index"], 0, "{solved}");
    assert!(report["timings"]["index"].as_f64().is_some());
    let half = out.join("surface.obj");
    let h = half.to_str().unwrap();
    let json = |args: &[&str]| -> serde_json::Value {
        serde_json::from_str(&ok(&[&["index", "--json", "--k", "10"], args].concat())).unwrap()
    };
    let even = json(&[h, "--plane", "0,0,1,0"]);
    assert_eq!(lowest_of(&even), lowest_of(solved));
    assert_eq!(
        (&even["free_vertices"], &even["held_vertices"]),
        (&512.into(), &0.into())
    );
    let odd = json(&[h]);
    assert_eq!(odd["free_vertices"], 448);
    let whole = dir.path().join("whole.obj");
    ok(&[
        "extend",
        h,
        "--reflect",
        "0,0,1,0",
        "-o",
        whole.to_str().unwrap(),
    ]);
    let full = lowest_of(&json(&[whole.to_str().unwrap()]));
    let mut both: Vec<f64> = lowest_of(&even)
        .into_iter()
        .chain(lowest_of(&odd))
        .collect();
    both.sort_by(f64::total_cmp);
    for (a, b) in both.iter().zip(&full) {
        assert!((a - b).abs() <= 1e-8 * b, "halves {both:?}, whole {full:?}");
    }
    // The first odd eigenvalue is among the whole's lowest ten: both halves contribute.
    assert!(lowest_of(&odd)[0] <= full[9] * (1.0 + 1e-8), "{full:?}");
    // Bad planes and volume constraints are refused.
    let e = plateau(&["index", h, "--plane", "0,0,1"]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("--plane 0,0,1: needs 4 numbers, got 3"));
    let e = plateau(&["index", h, "--plane", "0,0,1,5"]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("no boundary vertex lies within"));
}

#[test]
fn index_holds_a_line_in_the_surface_and_frees_a_transverse_mirror() {
    // The unit square in z = 0: its side x = 0 sliding along that line admits only tangential
    // motion (held: the spectrum of the fixed boundary); free in the mirror plane x = 0 it is
    // the Neumann condition there, which lowers every eigenvalue (−Δ: 2π² → 5π²/4).
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g.obj");
    ok(&[
        "generate",
        "grid",
        "--nx",
        "16",
        "--ny",
        "16",
        "-o",
        g.to_str().unwrap(),
    ]);
    let json = |extra: &[&str]| -> serde_json::Value {
        serde_json::from_str(&ok(
            &[&["index", g.to_str().unwrap(), "--json"], extra].concat()
        ))
        .unwrap()
    };
    let fixed = json(&[]);
    let line = json(&["--line", "0,0,0,0,1,0"]);
    assert_eq!(lowest_of(&line), lowest_of(&fixed));
    assert_eq!(line["held_vertices"], 17, "{line}");
    let mirror = json(&["--plane", "1,0,0,0"]);
    assert_eq!(mirror["held_vertices"], 0, "{mirror}");
    let (d, n) = (lowest_of(&fixed)[0], lowest_of(&mirror)[0]);
    let pi2 = std::f64::consts::PI.powi(2);
    assert!(
        (d - 2.0 * pi2).abs() < 0.02 * d && (n - 1.25 * pi2).abs() < 0.02 * n,
        "{d} {n}"
    );
}

#[test]
fn the_relaxed_cube_is_a_stable_bubble_among_volume_preserving_variations() {
    // The unit cube relaxed at volume 1: index 0 once the volume is kept and the three
    // translations are excluded; the lowest eigenvalues approximate 4/R² of the round sphere
    // (R = (3/4π)^⅓), split 2 + 3 by the cube's symmetry. `index --volume` agrees.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bubble");
    let o = out.to_str().unwrap();
    let bubble = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/problems/cmc-bubble.toml"
    );
    let stderr = ok_stderr(&["solve", bubble, "--out", o, "--index"]);
    assert!(stderr.contains("Morse index 0"), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let m = &report["morse_index"];
    assert_eq!(
        (&m["index"], &m["excluded_translations"]),
        (&0.into(), &3.into()),
        "{m}"
    );
    assert_eq!(m["multiplier"], report["lagrange_multiplier"]);
    let lowest = lowest_of(m);
    let r = (3.0 / (4.0 * std::f64::consts::PI)).cbrt();
    assert!(
        lowest[..5].iter().all(|l| (l * r * r - 4.0).abs() < 0.3),
        "{lowest:?}"
    );
    assert!(
        (lowest[0] - lowest[1]).abs() < 1e-9 * lowest[0],
        "{lowest:?}"
    );
    assert!(
        (lowest[2] - lowest[4]).abs() < 1e-9 * lowest[2],
        "{lowest:?}"
    );
    let surface = out.join("surface.obj");
    let again: serde_json::Value = serde_json::from_str(&ok(&[
        "index",
        surface.to_str().unwrap(),
        "--volume",
        "--json",
    ]))
    .unwrap();
    for (a, b) in lowest_of(&again).iter().zip(&lowest) {
        assert!((a - b).abs() < 1e-9 * b, "{a} vs {b}");
    }
}

#[test]
fn solve_warns_about_a_near_degenerate_triangle_in_its_result() {
    // A planar unit square on a 2 × 2 grid with the centre vertex pushed to (0.5, 1e-3), next
    // to the bottom edge: already a minimal surface (planar, boundary fixed), so the result keeps
    // the triangle (0, 0), (0.5, 0), (0.5, 1e-3), whose angle at the origin is atan(1e-3 / 0.5)
    // ≈ 0.1146°, and the summary says so.
    let dir = tempfile::tempdir().unwrap();
    let mut obj = String::new();
    for j in 0..3 {
        for i in 0..3 {
            let (x, y) = if (i, j) == (1, 1) {
                (0.5, 1e-3)
            } else {
                (0.5 * i as f64, 0.5 * j as f64)
            };
            obj += &format!("v {x} {y} 0\n");
        }
    }
    // Vertex (i, j) is 3j + i + 1; every cell split along its diagonal (i, j)–(i+1, j+1).
    for j in 0..2 {
        for i in 0..2 {
            let v = |a: usize, b: usize| 3 * b + a + 1;
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            obj += &format!("f {a} {b} {c}\nf {a} {c} {d}\n");
        }
    }
    std::fs::write(dir.path().join("square.obj"), obj).unwrap();
    let problem = dir.path().join("square.toml");
    std::fs::write(
        &problem,
        "name = \"square\"\n[surface]\nmesh = \"square.obj\"\n[[boundary]]\n\
         curve = { type = \"polyline\", points = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], \
         closed = true }\ncondition = \"fixed\"\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let err = ok_stderr(&[
        "solve",
        problem.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let warning = err
        .lines()
        .find(|l| l.starts_with("warning: the smallest triangle angle is"))
        .unwrap_or_else(|| panic!("no warning in {err}"));
    let degrees: f64 = warning
        .trim_start_matches("warning: the smallest triangle angle is ")
        .split('°')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let expected = (1e-3f64 / 0.5).atan().to_degrees();
    assert!(
        (degrees - expected).abs() < 1e-4,
        "{warning}, expected {expected:.4}°"
    );
    // The default problem's surface has no such triangle.
    let err = ok_stderr(&[
        "solve",
        "--out",
        dir.path().join("default").to_str().unwrap(),
    ]);
    assert!(
        err.contains("converged") && !err.contains("warning"),
        "{err}"
    );
}
