//! The researcher's commands on the real binary: `curvature`, `harmonic`, and `solve`'s
//! checkpoints, Ctrl-C and `--resume`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{ok, plateau};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json_of(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

fn read_json(p: &Path) -> serde_json::Value {
    json_of(&std::fs::read_to_string(p).unwrap())
}

fn curvature(mesh: &Path, mass: &str) -> serde_json::Value {
    json_of(&ok(&["curvature", s(mesh), "--mass", mass, "--json"]))
}

#[test]
fn curvature_of_icospheres_tends_to_minus_one_over_r_at_second_order() {
    // Outward-oriented sphere of radius R: H = ½⟨H_dis, N⟩ → −1/R (the mean of the principal
    // curvatures, not 2H), |H_dis| → 2/R, and the integrated vector points outwards.
    let dir = tempfile::tempdir().unwrap();
    let r = 2.0;
    let mut errors = Vec::new();
    for level in [2, 3, 4] {
        let f = dir.path().join(format!("s{level}.ply"));
        ok(&[
            "generate",
            "icosphere",
            "--level",
            &level.to_string(),
            "--radius",
            "2",
            "-o",
            s(&f),
        ]);
        let j = curvature(&f, "voronoi");
        let h = &j["summary"]["scalar_mean_curvature"];
        let worst = (h["min"].as_f64().unwrap() * r + 1.0)
            .abs()
            .max((h["max"].as_f64().unwrap() * r + 1.0).abs());
        errors.push(worst);
        let n = j["vertices"].as_u64().unwrap() as usize;
        assert_eq!(
            h["count"], n,
            "every vertex of a closed surface is interior"
        );
        let fnorm = &j["summary"]["mean_curvature_function_norm"];
        assert!((fnorm["mean"].as_f64().unwrap() * r / 2.0 - 1.0).abs() < 2.0 * worst + 1e-12);
        // Per-vertex arrays, one entry per vertex, with the documented signs.
        let pv = &j["per_vertex"];
        let vec0 = pv["mean_curvature_vector"][0].as_array().unwrap();
        let fun0 = pv["mean_curvature_function"][0].as_array().unwrap();
        let dot: f64 = vec0
            .iter()
            .zip(fun0)
            .map(|(a, b)| a.as_f64().unwrap() * b.as_f64().unwrap())
            .sum();
        assert!(dot < 0.0, "∇area and H_dis point opposite ways");
        for key in [
            "mean_curvature_vector",
            "mean_curvature_function",
            "scalar_mean_curvature",
            "boundary",
        ] {
            assert_eq!(pv[key].as_array().unwrap().len(), n, "{key}");
        }
        for key in [
            "mean_curvature_vector",
            "mean_curvature_function",
            "scalar_mean_curvature",
        ] {
            let c = j["conventions"][key].as_str().unwrap();
            assert!(!c.is_empty());
        }
        assert!(j["conventions"]["scalar_mean_curvature"]
            .as_str()
            .unwrap()
            .contains("-1/r"));
        assert_eq!(j["mass"], "voronoi");
    }
    for w in errors.windows(2) {
        let rate = (w[0] / w[1]).log2();
        assert!(rate > 1.8, "observed order {rate} from {errors:?}");
    }
    assert!(errors[2] < 1e-4, "{errors:?}");

    // The full mass matrix converges in L² only; its mean over vertices is still close.
    let f = dir.path().join("s4.ply");
    let full = curvature(&f, "full");
    let mean = full["summary"]["scalar_mean_curvature"]["mean"]
        .as_f64()
        .unwrap();
    assert!((mean * r + 1.0).abs() < 0.02, "full-mass mean H = {mean}");
    assert_eq!(full["mass"], "full");
}

#[test]
fn curvature_of_a_plane_is_zero_and_the_ply_and_csv_carry_it() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("grid.obj");
    ok(&[
        "generate",
        "grid",
        "--nx",
        "6",
        "--ny",
        "5",
        "--diagonals",
        "random",
        "-o",
        s(&g),
    ]);
    let ply = dir.path().join("h.ply");
    for mass in ["full", "lumped", "voronoi"] {
        let j = curvature(&g, mass);
        let sum = &j["summary"];
        assert!(sum["mean_curvature_vector_norm"]["max"].as_f64().unwrap() < 1e-14);
        assert!(sum["scalar_mean_curvature"]["rms"].as_f64().unwrap() < 1e-12);
        assert_eq!(sum["interior_vertices"], 5 * 4);
        // Boundary vertices: the scalar is undefined (null).
        let pv = &j["per_vertex"];
        let b = pv["boundary"].as_array().unwrap();
        for (i, is_b) in b.iter().enumerate() {
            assert_eq!(
                pv["scalar_mean_curvature"][i].is_null(),
                is_b.as_bool().unwrap()
            );
        }
    }
    let csv = ok(&["curvature", s(&g), "--csv", "-o", s(&ply), "--ascii"]);
    let mut lines = csv.lines().skip_while(|l| l.starts_with('#'));
    assert_eq!(
        lines.next().unwrap(),
        "vertex,boundary,hx,hy,hz,h_dis_x,h_dis_y,h_dis_z,H"
    );
    assert_eq!(lines.count(), 7 * 6);
    assert!(csv.starts_with("# plateau curvature"));
    assert!(csv.contains("# scalar_mean_curvature: H = 1/2 <H_dis, N>"));
    let text = std::fs::read_to_string(&ply).unwrap();
    assert!(text.contains("property double mean_curvature\n"));
    assert!(text.contains("comment mean_curvature: H = 1/2"));
    // The PLY still reads as the same mesh.
    let info = json_of(&ok(&["info", s(&ply), "--json"]));
    assert_eq!(info["vertices"], 42);
}

/// Texture coordinates of an OBJ as written by `plateau harmonic`: positions, vt, and per face
/// the (vertex, vt) index pairs.
type Obj = (Vec<[f64; 3]>, Vec<[f64; 2]>, Vec<[(usize, usize); 3]>);

fn read_textured_obj(p: &Path) -> Obj {
    let (mut v, mut vt, mut f) = (Vec::new(), Vec::new(), Vec::new());
    for line in std::fs::read_to_string(p).unwrap().lines() {
        let mut t = line.split_whitespace();
        match t.next() {
            Some("v") => {
                let x: Vec<f64> = t.map(|x| x.parse().unwrap()).collect();
                v.push([x[0], x[1], x[2]]);
            }
            Some("vt") => {
                let x: Vec<f64> = t.map(|x| x.parse().unwrap()).collect();
                vt.push([x[0], x[1]]);
            }
            Some("f") => {
                let c: Vec<(usize, usize)> = t
                    .map(|c| {
                        let (a, b) = c.split_once('/').unwrap();
                        (
                            a.parse::<usize>().unwrap() - 1,
                            b.parse::<usize>().unwrap() - 1,
                        )
                    })
                    .collect();
                f.push([c[0], c[1], c[2]]);
            }
            _ => {}
        }
    }
    (v, vt, f)
}

#[test]
fn harmonic_map_of_a_round_disk_reproduces_the_similarity_to_the_unit_disk() {
    // The disk's boundary is a regular polygon, so the arc-length circle map is the restriction
    // of a similarity; the cotangent Laplacian reproduces linear functions, so the harmonic map
    // is that similarity at every vertex, to round-off.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("disk.obj");
    ok(&[
        "generate",
        "disk",
        "--rings",
        "7",
        "--radius",
        "3",
        "-o",
        s(&d),
    ]);
    let out = dir.path().join("uv.obj");
    let j = json_of(&ok(&["harmonic", s(&d), "-o", s(&out), "--json"]));
    assert_eq!(j["flipped_triangles"], 0);
    assert_eq!(j["texture_coordinates"], "per-vertex");
    let (v, vt, f) = read_textured_obj(&out);
    assert_eq!(vt.len(), v.len());
    // Distances scale by exactly 1/3 between every pair of vertices.
    let mut worst = 0.0f64;
    for i in (0..v.len()).step_by(7) {
        for k in 0..v.len() {
            let d3 = ((0..3).map(|c| (v[i][c] - v[k][c]).powi(2)).sum::<f64>()).sqrt();
            let d2 = ((0..2).map(|c| (vt[i][c] - vt[k][c]).powi(2)).sum::<f64>()).sqrt();
            worst = worst.max((d2 - d3 / 3.0).abs());
        }
    }
    assert!(worst < 1e-12, "not a similarity: {worst}");
    for t in &f {
        assert!(t.iter().all(|(a, b)| a == b), "per-vertex vt indices");
    }
    // E_D of the two components: 2 · ½ · (1/3)² · area.
    let area = j["area"].as_f64().unwrap();
    assert!((j["dirichlet_energy"].as_f64().unwrap() - area / 9.0).abs() < 1e-12);
    assert!((j["image_area"].as_f64().unwrap() - area / 9.0).abs() < 1e-12);
}

#[test]
fn conformal_map_keeps_every_angle_and_writes_per_corner_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    // A curved disk: the solved half of Enneper-like saddle is not needed; a lifted grid will do.
    let g = dir.path().join("grid.obj");
    ok(&[
        "generate",
        "grid",
        "--nx",
        "8",
        "--ny",
        "8",
        "--diagonals",
        "random",
        "-o",
        s(&g),
    ]);
    // Lift it to the saddle z = x² − y² (scaled) by rewriting the OBJ positions.
    let lifted = dir.path().join("saddle.obj");
    let text: String = std::fs::read_to_string(&g)
        .unwrap()
        .lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("v ") {
                let x: Vec<f64> = rest
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect();
                let (a, b) = (x[0] - 0.5, x[1] - 0.5);
                format!("v {} {} {}\n", x[0], x[1], 0.8 * (a * a - b * b))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(&lifted, text).unwrap();
    for boundary in ["circle", "square"] {
        let out = dir.path().join(format!("conformal-{boundary}.obj"));
        let j = json_of(&ok(&[
            "harmonic",
            s(&lifted),
            "--conformal",
            "--boundary",
            boundary,
            "-o",
            s(&out),
            "--json",
        ]));
        assert_eq!(j["texture_coordinates"], "per-corner");
        assert!(
            j["max_angle_error_degrees"].as_f64().unwrap() < 1e-9,
            "{boundary}: {j}"
        );
        assert_eq!(j["flipped_triangles"], 0, "{boundary}");
        assert!(j["conformal"]["closedness_defect"].as_f64().unwrap() < 1e-12);
        // u* is non-conforming on a curved surface: its corner values at a vertex disagree.
        assert!(
            j["conformal"]["max_vertex_spread_of_u_star"]
                .as_f64()
                .unwrap()
                > 1e-6
        );
        let (v, vt, f) = read_textured_obj(&out);
        assert_eq!(vt.len(), 3 * f.len());
        // Recompute one angle per corner from the file itself.
        for t in f.iter().step_by(5) {
            for k in 0..3 {
                let ang3 = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
                    let a: Vec<f64> = (0..3).map(|c| q[c] - p[c]).collect();
                    let b: Vec<f64> = (0..3).map(|c| r[c] - p[c]).collect();
                    let dot: f64 = (0..3).map(|c| a[c] * b[c]).sum();
                    let na = dot_self(&a).sqrt();
                    let nb = dot_self(&b).sqrt();
                    (dot / (na * nb)).clamp(-1.0, 1.0).acos()
                };
                let c3 = |i: usize| v[t[i].0];
                let c2 = |i: usize| {
                    let x = vt[t[i].1];
                    [x[0], x[1], 0.0]
                };
                let (a, b, c) = (k, (k + 1) % 3, (k + 2) % 3);
                let e = (ang3(c3(a), c3(b), c3(c)) - ang3(c2(a), c2(b), c2(c))).abs();
                assert!(e < 1e-9, "{boundary}: corner angle differs by {e}");
            }
        }
    }
    // Not a disk: an error naming the topology, exit status 2.
    let sphere = dir.path().join("sphere.obj");
    ok(&["generate", "icosphere", "--level", "1", "-o", s(&sphere)]);
    let out = plateau(&["harmonic", s(&sphere), "-o", s(&dir.path().join("x.obj"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a disk"));
}

fn dot_self(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum()
}

fn report(dir: &Path) -> serde_json::Value {
    read_json(&dir.join("report.json"))
}

/// `examples/problems/NAME.toml` with `from` replaced by `to`, written into `dir`.
fn example_variant(dir: &Path, name: &str, from: &str, to: &str) -> std::path::PathBuf {
    let src = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../examples/problems/{name}.toml")),
    )
    .unwrap();
    assert!(src.contains(from), "{name}.toml changed");
    let problem = dir.join(format!("{name}-variant.toml"));
    std::fs::write(&problem, src.replace(from, to)).unwrap();
    problem
}

#[test]
fn an_interrupted_run_resumes_to_the_area_of_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    ok(&["solve", "--out", s(&full), "-q"]);
    let r_full = report(&full);
    let k = r_full["iterations"].as_u64().unwrap() as usize;
    assert!(k >= 4, "{k} iterations");

    // Stop half-way through the iteration limit, with a checkpoint every 2 iterations.
    let part = dir.path().join("part");
    let half = (k / 2).to_string();
    let out = plateau(&[
        "solve",
        "--out",
        s(&part),
        "--max-iterations",
        &half,
        "--checkpoint-every",
        "2",
        "-q",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let r_part = report(&part);
    assert_eq!(r_part["iterations"].as_u64().unwrap() as usize, k / 2);
    assert_eq!(r_part["converged"], false);

    // Resume: iteration numbers continue, the area is the uninterrupted run's.
    let out = plateau(&["solve", "--resume", s(&part), "--out", s(&part), "-q"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&part);
    let (a, b) = (
        r["area"].as_f64().unwrap(),
        r_full["area"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-12, "resumed {a} vs uninterrupted {b}");
    assert_eq!(r["converged"], true);
    let hist = r["history"].as_array().unwrap();
    assert_eq!(hist.len(), r["iterations"].as_u64().unwrap() as usize);
    for (i, h) in hist.iter().enumerate() {
        assert_eq!(h["iteration"].as_u64().unwrap() as usize, i + 1);
    }
    // The gradient ratio is measured against the first run's initial gradient.
    assert_eq!(
        r["initial_max_area_gradient"],
        r_full["initial_max_area_gradient"]
    );
    assert!(r["gradient_ratio"].as_f64().unwrap() <= 1e-10);
    assert_eq!(r["resumed_from"], s(&part));
    assert_eq!(r["state"], "final");

    // A directory written for another problem is refused.
    let other = dir.path().join("half.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems/half-catenoid.toml"),
        &other,
    )
    .unwrap();
    let out = plateau(&["solve", s(&other), "--resume", s(&part), "--out", s(&part)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("different problem"));
}

#[test]
fn a_run_resumes_after_opening_a_collapsed_boundary_triangle() {
    // The helicoid example on a 39 × 4 grid presses interior vertices onto fixed boundary edges;
    // the solver opens those triangles (one face fewer each, the vertex on the boundary). A run
    // stopped after that resumes from its checkpoint, with the opened vertices kept fixed.
    let dir = tempfile::tempdir().unwrap();
    let problem = example_variant(dir.path(), "helicoid", "ns = 8, nt = 32", "ns = 4, nt = 39");
    let full = dir.path().join("full");
    let out = plateau(&["solve", s(&problem), "--out", s(&full)]);
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("note: opened 2 boundary triangle(s)"));
    let r_full = report(&full);
    assert_eq!(r_full["opened_boundary_triangles"], 2);
    // Newton converged on a connectivity with a few edges that are not Delaunay (the report
    // counts them; no flip is done after convergence unless a triangle is a sliver).
    assert!(r_full["non_delaunay_edges"].as_u64().is_some());
    assert_eq!(r_full["faces"], 39 * 4 * 2 - 2);
    let k = r_full["iterations"].as_u64().unwrap();

    // Stopped a few iterations before the end, after the opening.
    let part = dir.path().join("part");
    let stop = (k - 2).to_string();
    let out = plateau(&[
        "solve",
        s(&problem),
        "--out",
        s(&part),
        "--max-iterations",
        &stop,
        "--checkpoint-every",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    let r_part = report(&part);
    assert_eq!(
        r_part["opened_boundary_triangles"], 2,
        "stopped before the opening"
    );
    assert_eq!(r_part["converged"], false);
    let checkpoint = plateau::io::load(&part.join("surface.obj"), None).unwrap();

    let out = plateau(&[
        "solve",
        s(&problem),
        "--resume",
        s(&part),
        "--out",
        s(&part),
        "-q",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = report(&part);
    assert_eq!(r["converged"], true);
    assert!(r["gradient_ratio"].as_f64().unwrap() <= 1e-10);
    assert_eq!(
        r["initial_max_area_gradient"],
        r_full["initial_max_area_gradient"]
    );
    assert_eq!(r["opened_boundary_triangles"], 2);
    assert_eq!(r["faces"], r_full["faces"]);
    // The opened apexes kept the condition the opening gave them: fixed, they have not moved.
    let grid = plateau::problem::Problem::from_file(&problem)
        .unwrap()
        .initial_surface(dir.path())
        .unwrap()
        .mesh;
    let end = plateau::io::load(&part.join("surface.obj"), None).unwrap();
    let apexes: Vec<_> = end
        .mesh
        .vertices()
        .filter(|&v| end.mesh.is_boundary_vertex(v) && !grid.is_boundary_vertex(v))
        .collect();
    assert_eq!(apexes.len(), 2);
    for v in apexes {
        assert_eq!(end.positions[v], checkpoint.positions[v], "apex {v} moved");
    }
    // The resumed run flips edges at its start, so it may reach a different critical point
    // of the same problem than the uninterrupted run; it stays close.
    let (a, b) = (
        r["area"].as_f64().unwrap(),
        r_full["area"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-4 * b, "resumed {a} vs uninterrupted {b}");
}

#[test]
fn circles_too_far_apart_for_a_catenoid_end_not_converged_with_the_neck_pinched() {
    // Two unit circles at z = ±0.7: a·cosh(0.7/a) = 1 has no solution (the catenoid exists up to
    // a half-distance of 0.6627), so the annulus has no minimal surface to converge to. The
    // neck collapses towards the two disks (Goldschmidt's solution), and the run must say so
    // instead of reporting convergence: not converged, the smallest angle warned about, the
    // area close to that of the two inscribed 64-gons, 64·sin(2π/64).
    let dir = tempfile::tempdir().unwrap();
    // Every 0.5 of the example is a circle's or the cylinder's height.
    let problem = example_variant(dir.path(), "catenoid", "0.5", "0.7");
    let out_dir = dir.path().join("out");
    let out = plateau(&["solve", s(&problem), "--out", s(&out_dir)]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("NOT converged"), "{stderr}");
    assert!(
        stderr.contains("warning: the smallest triangle angle"),
        "{stderr}"
    );
    let r = report(&out_dir);
    assert_eq!(r["converged"], false);
    let disks = 64.0 * (2.0 * std::f64::consts::PI / 64.0).sin();
    let area = r["area"].as_f64().unwrap();
    assert!(
        area > disks && area < disks + 0.05,
        "{area} vs two disks {disks}"
    );
    // The gradient grew while the neck pinched, and the area reached the least area of one disc
    // per boundary circle, Σ|a_k| (a_k the loop's vector area, here exactly the 64-gons'):
    // the summary says that the surface pinched into the two discs.
    assert!(r["gradient_ratio"].as_f64().unwrap() > 1.0);
    assert!(stderr.contains("grew to"), "{stderr}");
    let discs = r["separate_discs_area"].as_f64().unwrap();
    assert!((discs - disks).abs() < 1e-13, "{discs} vs {disks}");
    assert!(area < discs * (1.0 + 1e-6), "{area} vs {discs}");
    assert!(
        stderr.contains("pinched into one disc per boundary loop")
            && stderr.contains("Goldschmidt"),
        "{stderr}"
    );
    // At the example's distance 1 the catenoid exists and has less area than the discs: no
    // such hint.
    let near = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems/catenoid.toml");
    let near_dir = dir.path().join("near");
    let out = plateau(&["solve", s(&near), "--out", s(&near_dir), "-q"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("pinched"));
    let r = report(&near_dir);
    assert!(r["area"].as_f64().unwrap() < r["separate_discs_area"].as_f64().unwrap());
}

/// The helicoid example on an `nt` × 4 grid, solved by Newton at the given volume about the
/// origin without edge flips (a constant-mean-curvature problem whose triangles then collapse
/// against the boundary).
fn helicoid_at_volume(dir: &Path, nt: usize, volume: f64) -> std::path::PathBuf {
    let grid = format!("ns = 4, nt = {nt}");
    let problem = example_variant(dir, "helicoid", "ns = 8, nt = 32", &grid);
    let src = std::fs::read_to_string(&problem).unwrap();
    let src = src.replace("method = \"pinkall-polthier\"", "method = \"newton\"");
    let extra =
        format!("[constraint]\nvolume = {volume}\n\n[refinement]\ndelaunay_flips = false\n");
    std::fs::write(&problem, format!("{src}\n{extra}")).unwrap();
    problem
}

#[test]
fn a_volume_constrained_run_that_stays_indefinite_writes_its_surface_and_says_why() {
    // The 39 × 4 helicoid at volume 0.05 without flips: a triangle collapses against the
    // boundary and no damping makes Newton's system definite. The run must not be lost: exit 1, the surface,
    // picture and report written, the reason named, and no `--resume` hint (it would end alike).
    let dir = tempfile::tempdir().unwrap();
    let problem = helicoid_at_volume(dir.path(), 39, 0.05);
    let out_dir = dir.path().join("out");
    let out = plateau(&["solve", s(&problem), "--out", s(&out_dir)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("NOT converged"), "{stderr}");
    assert!(stderr.contains("indefinite at every damping"), "{stderr}");
    assert!(!stderr.contains("--resume"), "{stderr}");
    for f in ["surface.obj", "surface.png", "report.json"] {
        assert!(out_dir.join(f).is_file(), "{f} missing");
    }
    let r = report(&out_dir);
    assert_eq!(r["converged"], false);
    assert_eq!(r["stop_reason"], "Indefinite");
    assert!(
        (r["volume"].as_f64().unwrap() - 0.05).abs() < 1e-12,
        "{}",
        r["volume"]
    );
}

#[test]
fn a_volume_constrained_run_removes_flattened_stars_says_so_and_writes_them_as_isolated_points() {
    // The 37 × 4 helicoid at volume 0.1, with flips: two interior vertices of valence three are
    // pulled onto the line through their neighbours; each star becomes one triangle and the run
    // converges (it went to the iteration limit before). The output keeps every vertex: the two
    // are isolated points of the OBJ, which `plateau info` counts and `plateau index` leaves out.
    let dir = tempfile::tempdir().unwrap();
    let problem = helicoid_at_volume(dir.path(), 37, 0.1);
    let src = std::fs::read_to_string(&problem).unwrap();
    std::fs::write(&problem, src.replace("delaunay_flips = false", "")).unwrap();
    let out_dir = dir.path().join("out");
    let out = plateau(&["solve", s(&problem), "--out", s(&out_dir), "--index"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("note: removed 2 interior vertex(es) of valence three"),
        "{stderr}"
    );
    let r = report(&out_dir);
    assert_eq!(r["converged"], true);
    assert_eq!(r["removed_flat_vertices"], 2);
    assert_eq!(r["vertices"], 190);
    assert_eq!(r["faces"], 37 * 4 * 2 - 4);
    assert!((r["volume"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    let mesh = out_dir.join("surface.obj");
    let info = plateau(&["info", s(&mesh)]);
    assert!(String::from_utf8_lossy(&info.stdout).contains("190 (2 unreferenced)"));
    // The index of the run (its λ) varies the interior vertices that are left.
    let index = &r["morse_index"];
    assert_eq!(index["free_vertices"], 38 * 5 - 82 - 2, "{index}");
}

#[test]
fn the_pinching_hint_of_a_volume_constrained_run_speaks_of_its_volume() {
    // The 41 × 4 helicoid at volume 0.2 without flips crawls on a collapsed triangle to the
    // iteration limit with its gradient grown: the hint may not send a CMC user to minimal surfaces and catenoids.
    let dir = tempfile::tempdir().unwrap();
    let problem = helicoid_at_volume(dir.path(), 41, 0.2);
    let out = plateau(&["solve", s(&problem), "--out", s(&dir.path().join("out"))]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("pinching off"), "{stderr}");
    assert!(stderr.contains("with this boundary and volume"), "{stderr}");
    assert!(!stderr.contains("catenoid"), "{stderr}");
}

#[test]
fn ctrl_c_writes_the_surface_and_report_and_says_interrupted() {
    // A finer catenoid problem (16k vertices, a few seconds), stopped by SIGINT after its first
    // checkpoint.
    let dir = tempfile::tempdir().unwrap();
    let problem = example_variant(dir.path(), "catenoid", "m = 64, n = 16", "m = 256, n = 64");
    let out = dir.path().join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_plateau"))
        .args([
            "solve",
            s(&problem),
            "--out",
            s(&out),
            "--checkpoint-every",
            "1",
            "-q",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while !out.join("report.json").exists() {
        assert!(t.elapsed() < Duration::from_secs(120), "no checkpoint");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the checkpoint"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let checkpoint = report(&out);
    assert_eq!(checkpoint["state"], "checkpoint");
    assert!(out.join("surface.obj").exists());
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let r = report(&out);
    assert_eq!(r["stop_reason"], "Interrupted");
    let n = r["iterations"].as_u64().unwrap();
    assert!((1..20).contains(&n), "{n} iterations");
    assert!(
        stderr.contains(&format!("after {n} iterations")),
        "{stderr}"
    );
    assert!(out.join("surface.png").exists() && out.join("convergence.png").exists());

    // Resume to convergence, and compare with the uninterrupted run.
    let resumed = plateau(&[
        "solve",
        s(&problem),
        "--resume",
        s(&out),
        "--out",
        s(&out),
        "-q",
    ]);
    assert_eq!(
        resumed.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let full = dir.path().join("full");
    ok(&["solve", s(&problem), "--out", s(&full), "-q"]);
    let (a, b) = (
        report(&out)["area"].as_f64().unwrap(),
        report(&full)["area"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-12, "resumed {a} vs uninterrupted {b}");
}

#[test]
fn every_command_and_every_shape_has_an_example_in_its_help() {
    let top = ok(&["--help"]);
    let commands: Vec<&str> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("    "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() >= 14, "{commands:?}");
    for c in ["curvature", "harmonic", "solve"] {
        assert!(commands.contains(&c), "{c} missing from {commands:?}");
    }
    for c in &commands {
        let help = ok(&[c, "--help"]);
        assert!(
            help.contains("Example"),
            "`plateau {c} --help` has no example"
        );
    }
    for spec in plateau::shapes::catalog() {
        let help = ok(&["generate", spec.name, "--help"]);
        assert!(
            help.contains(&format!("plateau generate {}", spec.name)),
            "`plateau generate {} --help` has no example",
            spec.name
        );
    }
}
