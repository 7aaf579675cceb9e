//! `plateau solve --method NAME` and volume-constrained (constant mean curvature) problems, run
//! through the real binary.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::plateau;

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems")
}

/// The catenoid problem of the default, on a coarse 16 × 4 cylinder.
const COARSE_CATENOID: &str = r#"
name = "coarse-catenoid"
[surface]
generator = "cylinder"
params = { radius = 1.0, z0 = -0.5, z1 = 0.5, m = 16, n = 4 }
[[boundary]]
curve = { type = "circle", center = [0, 0, -0.5], normal = [0, 0, 1], radius = 1.0 }
condition = "fixed"
[[boundary]]
curve = { type = "circle", center = [0, 0, 0.5], normal = [0, 0, 1], radius = 1.0 }
condition = "fixed"
[solver]
max_iterations = 20000
tolerance = 1e-6
"#;

fn solve(problem: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "solve",
        problem.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ];
    args.extend_from_slice(extra);
    plateau(&args)
}

/// `solve` with `--method method`, which must succeed and converge; its report.
fn converged_with(problem: &Path, out: &Path, method: &str) -> serde_json::Value {
    let run = solve(problem, out, &["--method", method]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{method}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r = report(out);
    assert_eq!(r["method"], method);
    assert_eq!(r["converged"], true);
    r
}

#[test]
fn every_method_solves_the_coarse_catenoid_to_the_same_area() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("catenoid.toml");
    std::fs::write(&file, COARSE_CATENOID).unwrap();
    let newton_out = dir.path().join("newton");
    let run = solve(&file, &newton_out, &["--tolerance", "1e-10"]);
    assert_eq!(run.status.code(), Some(0));
    let reference = report(&newton_out)["area"].as_f64().unwrap();
    for (method, phase) in [
        ("gradient-descent", "gradient-descent"),
        ("ncg", "ncg"),
        ("mcf", "mcf"),
    ] {
        let r = converged_with(&file, &dir.path().join(method), method);
        assert!(r["gradient_ratio"].as_f64().unwrap() <= 1e-6);
        let area = r["area"].as_f64().unwrap();
        assert!(
            (area - reference).abs() <= 1e-8 * reference,
            "{method}: {area} vs {reference}"
        );
        let history = r["history"].as_array().unwrap();
        assert!(!history.is_empty() && history.iter().all(|h| h["phase"] == phase));
        assert_eq!(r["time_step"].is_null(), method != "mcf");
    }
}

#[test]
fn the_bubble_problem_reports_volume_and_mean_curvature() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bubble");
    let run = solve(&examples().join("cmc-bubble.toml"), &out, &[]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r = report(&out);
    assert_eq!(r["method"], "newton");
    assert_eq!(r["converged"], true);
    let (area, volume) = (r["area"].as_f64().unwrap(), r["volume"].as_f64().unwrap());
    assert!((volume - 1.0).abs() <= 1e-12, "volume {volume}");
    assert!(r["volume_constraint"]["error"].as_f64().unwrap().abs() <= 1e-12);
    // Below the cube's 6, above the round sphere's (36π)^{1/3}.
    assert!(
        area < 6.0 && area > (36.0 * std::f64::consts::PI).cbrt(),
        "area {area}"
    );
    let lambda = r["lagrange_multiplier"].as_f64().unwrap();
    let h = r["mean_curvature"].as_f64().unwrap();
    assert_eq!(h, 0.5 * lambda);
    // At a critical point of a closed surface λ = 2A/(3V) (Euler's relation).
    assert!((lambda - 2.0 * area / (3.0 * volume)).abs() < 1e-6 * lambda);
    // Near the sphere's 2/R, R = (3/(4π))^{1/3}, on this 4 × 4-per-face cube.
    let sphere = 2.0 / (3.0 / (4.0 * std::f64::consts::PI)).cbrt();
    assert!(
        (lambda - sphere).abs() < 0.02 * sphere,
        "λ {lambda} vs {sphere}"
    );
    for key in ["volume", "lagrange_multiplier", "mean_curvature"] {
        assert!(r["conventions"][key].is_string(), "conventions lack {key}");
    }
}

/// The unit disk with its boundary circle fixed in the plane z = 0, at the prescribed cone
/// volume `constraint` (a `[constraint]` table's body).
fn disk_at_volume(constraint: &str) -> String {
    format!(
        r#"
name = "cap"
[surface]
generator = "disk"
params = {{ rings = 8 }}
[[boundary]]
curve = {{ type = "circle", center = [0, 0, 0], normal = [0, 0, 1], radius = 1.0 }}
condition = "fixed"
[solver]
tolerance = 1e-8
[constraint]
{constraint}
"#
    )
}

/// The heights of the vertices of an OBJ file.
fn heights(obj: &Path) -> Vec<f64> {
    std::fs::read_to_string(obj)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| l.split_whitespace().nth(2).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_negative_volume_and_a_reference_point_reach_the_hemispheres() {
    // The disk's faces are oriented towards +z. Below the plane the hemisphere's cone over the
    // origin has volume −2π/3 and bulges away from its normals: λ = −2/R = −2. Above it, the
    // cone over c = (0, 0, 1) loses the cone ⟨c, a⟩/3 from c over the boundary (a the vector
    // area of the boundary polygon, ≈ π): 2π/3 − π/3 = π/3 there gives the upper hemisphere,
    // λ = 2. Both are stable among volume-preserving variations (every spherical cap is): with
    // the boundary fixed the Jacobi operator −Δ − 2 has the eigenvalue 0 on z, which the volume
    // constraint excludes, and then 4 twice (xz, yz).
    use std::f64::consts::PI;
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("below", format!("volume = {:?}", -2.0 * PI / 3.0), -1.0),
        (
            "above",
            format!("volume = {:?}\nreference = [0, 0, 1]", PI / 3.0),
            1.0,
        ),
    ];
    for (name, constraint, side) in cases {
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, disk_at_volume(&constraint)).unwrap();
        let out = dir.path().join(name);
        let run = solve(&file, &out, &["--index=3"]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let r = report(&out);
        assert_eq!(r["converged"], true, "{name}");
        let m = &r["morse_index"];
        assert_eq!(
            (&m["index"], &m["excluded_translations"]),
            (&0.into(), &0.into()),
            "{m}"
        );
        let lowest: Vec<f64> = m["lowest"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(
            lowest[..2].iter().all(|l| (l - 4.0).abs() < 0.2),
            "{name}: {lowest:?}"
        );
        let c = &r["volume_constraint"];
        assert!(c["error"].as_f64().unwrap().abs() <= 1e-12, "{name}: {c}");
        let reference = if side > 0.0 { 1.0 } else { 0.0 };
        assert_eq!(
            c["reference_point"],
            serde_json::json!([0.0, 0.0, reference])
        );
        let lambda = r["lagrange_multiplier"].as_f64().unwrap();
        assert!((lambda - 2.0 * side).abs() < 0.03, "{name}: λ {lambda}");
        let z = heights(&out.join("surface.obj"));
        let pole = z.iter().map(|z| z * side).fold(f64::MIN, f64::max);
        assert!((pole - 1.0).abs() < 0.03, "{name}: pole {pole}");
        assert!(
            z.iter().all(|z| z * side >= -1e-12),
            "{name}: one side only"
        );
        let area = r["area"].as_f64().unwrap();
        assert!(
            (area - 2.0 * PI).abs() < 0.02 * 2.0 * PI,
            "{name}: area {area}"
        );
    }
}

#[test]
fn the_bubble_problem_under_newton_reaches_the_same_surface_as_ncg() {
    let dir = tempfile::tempdir().unwrap();
    let bubble = examples().join("cmc-bubble.toml");
    let mut reports = Vec::new();
    for method in ["ncg", "newton"] {
        let r = converged_with(&bubble, &dir.path().join(method), method);
        assert!((r["volume"].as_f64().unwrap() - 1.0).abs() <= 1e-12);
        let history = r["history"].as_array().unwrap();
        assert!(history.iter().all(|h| h["phase"] == method));
        reports.push(r);
    }
    // The same critical surface (both to a ratio of 1e-8): equal areas and multipliers.
    let (a0, a1) = (
        reports[0]["area"].as_f64().unwrap(),
        reports[1]["area"].as_f64().unwrap(),
    );
    assert!((a0 - a1).abs() < 1e-9 * a1, "areas {a0} vs {a1}");
    let key = "lagrange_multiplier";
    let (l0, l1) = (
        reports[0][key].as_f64().unwrap(),
        reports[1][key].as_f64().unwrap(),
    );
    assert!((l0 - l1).abs() < 1e-6 * l1, "λ {l0} vs {l1}");
}

#[test]
fn bad_method_flags_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("catenoid.toml");
    std::fs::write(&file, COARSE_CATENOID).unwrap();
    let out = dir.path().join("out");
    let code = |extra: &[&str]| solve(&file, &out, extra).status.code();
    assert_eq!(code(&["--method", "simulated-annealing"]), Some(2));
    assert_eq!(code(&["--method", "mcf", "--time-step", "0"]), Some(2));
    assert_eq!(code(&["--method", "ncg", "--time-step", "1"]), Some(2));
    let bubble = solve(
        &examples().join("cmc-bubble.toml"),
        &out,
        &["--method", "mcf"],
    );
    assert_eq!(bubble.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bubble.stderr).contains("--method ncg"));
    // Exit status 1: the iteration limit came first, outputs written.
    let limited = solve(
        &file,
        &out,
        &["--method", "gradient-descent", "--max-iterations", "5"],
    );
    assert_eq!(limited.status.code(), Some(1));
    assert_eq!(report(&out)["iterations"], 5);
    // Gradient descent does not resume from a checkpoint: the hint is a larger limit instead.
    let stderr = String::from_utf8_lossy(&limited.stderr);
    assert!(!stderr.contains("plateau solve … --resume"), "{stderr}");
    assert!(stderr.contains("a larger --max-iterations"), "{stderr}");
}

#[test]
fn a_closed_surface_without_a_volume_is_refused_for_every_method() {
    // Every vertex free: the area has no critical point (it scales by s² under scaling), so
    // each method refuses before its first step, says why, and writes nothing.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sphere.toml");
    std::fs::write(
        &file,
        "name = \"sphere\"\n[surface]\ngenerator = \"icosphere\"\n",
    )
    .unwrap();
    for method in [
        "pinkall-polthier",
        "newton",
        "gradient-descent",
        "ncg",
        "mcf",
    ] {
        let out = dir.path().join(method);
        let run = solve(&file, &out, &["--method", method]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{method}: {stderr}");
        assert!(
            stderr.contains("no critical point") && stderr.contains("prescribe a volume"),
            "{method}: {stderr}"
        );
        assert!(!out.join("report.json").exists(), "{method}");
    }
}
