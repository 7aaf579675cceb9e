//! Problem files: every example under `examples/problems/` parses, validates and yields an
//! initial surface whose boundary lies on its curves with the declared conditions; a corpus of
//! malformed files is rejected with errors that name the key and the line.

use std::path::{Path, PathBuf};

use plateau::curves::CurveError;
use plateau::geometry::{enclosed_volume, DVec3};
use plateau::linalg::Condition;
use plateau::problem::{BoundaryCondition, Problem, ProblemError, DEFAULT_CATENOID_M};

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/problems")
}

fn example(name: &str) -> Problem {
    let path = examples_dir().join(name);
    Problem::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn fixed_count(c: &[Condition]) -> usize {
    c.iter()
        .filter(|c| matches!(c, Condition::Fixed(_)))
        .count()
}

#[test]
fn every_example_parses_validates_and_builds() {
    let mut n = 0;
    for entry in std::fs::read_dir(examples_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        n += 1;
        let p = Problem::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let s = p
            .initial_surface(&examples_dir())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let curves = p.curves();
        // Every boundary vertex is on its curve and constrained; every interior vertex is free.
        for a in &s.assignments {
            for bv in &a.vertices {
                let c = &curves[bv.curve];
                let (_, d) = c.closest_parameter(s.positions[bv.vertex]);
                assert!(
                    d < 1e-9,
                    "{}: vertex {:?} is {d} off",
                    path.display(),
                    bv.vertex
                );
                assert!(!matches!(s.conditions[bv.vertex.idx()], Condition::Free));
            }
        }
        for v in s.mesh.vertices() {
            if !s.mesh.is_boundary_vertex(v) {
                assert_eq!(s.conditions[v.idx()], Condition::Free);
            }
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("Fig.") || text.contains('§'),
            "{} cites no figure or section",
            path.display()
        );
    }
    assert!(n >= 8, "only {n} example problems");
}

#[test]
fn catenoid_example_is_the_default_problem() {
    assert_eq!(example("catenoid.toml"), Problem::default_catenoid());
}

#[test]
fn half_catenoid_slides_in_the_mirror_plane() {
    let (_, pos, cond) = example("half-catenoid.toml")
        .build_initial_surface(&examples_dir())
        .unwrap();
    let planar: Vec<usize> = (0..cond.len())
        .filter(|&i| matches!(cond[i], Condition::InPlane { .. }))
        .collect();
    assert_eq!(planar.len(), 64);
    for &i in &planar {
        assert_eq!(
            cond[i],
            Condition::InPlane {
                point: DVec3::ZERO,
                normal: DVec3::Z
            }
        );
        assert!(pos.as_slice()[i].z.abs() < 1e-15);
    }
    assert_eq!(fixed_count(&cond), 64);
}

#[test]
fn schwarz_d_quadrilateral_is_fixed_with_corners_on_two_edges() {
    let p = example("schwarz-d.toml");
    let s = p.initial_surface(&examples_dir()).unwrap();
    assert_eq!(s.assignments.len(), 1);
    assert_eq!(fixed_count(&s.conditions), 16);
    let corners = s.assignments[0]
        .vertices
        .iter()
        .filter(|v| !v.others.is_empty())
        .count();
    assert_eq!(corners, 4);
}

#[test]
fn spread_boundaries_land_on_the_corners_and_the_enneper_curve() {
    let s = example("skew-quadrilateral.toml")
        .initial_surface(&examples_dir())
        .unwrap();
    let corners = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.5),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.5),
    ];
    for c in corners {
        let hit = s.positions.as_slice().iter().any(|p| p.distance(c) < 1e-14);
        assert!(hit, "no vertex at corner {c}");
    }
    // Disk ring vertex k at angle 2 pi k / 48 goes to the Enneper image of that angle.
    let s = example("enneper.toml")
        .initial_surface(&examples_dir())
        .unwrap();
    let r: f64 = 0.8;
    let mut n = 0;
    for bv in &s.assignments[0].vertices {
        let t = bv.parameter;
        let want = DVec3::new(
            r * t.cos() - r.powi(3) / 3.0 * (3.0 * t).cos(),
            r * t.sin() + r.powi(3) / 3.0 * (3.0 * t).sin(),
            r * r * (2.0 * t).cos(),
        );
        assert!(s.positions[bv.vertex].distance(want) < 1e-12);
        n += 1;
    }
    assert_eq!(n, 48);
}

#[test]
fn a_volume_may_have_either_sign_about_a_reference_point() {
    // The oriented volume of the cone over c: negative for a surface turned inside out or one
    // below its reference, zero for a surface whose cone volume balances.
    for v in [-2.5, 0.0, 1e-3] {
        let p = Problem::from_toml_str(&format!("{BASE}[constraint]\nvolume = {v:?}\n")).unwrap();
        assert_eq!(p.constraint.volume, Some(v));
        assert_eq!(p.constraint.reference, DVec3::ZERO);
    }
    let p = Problem::from_toml_str(&format!(
        "{BASE}[constraint]\nvolume = -1\nreference = [0.5, -1, 2]\n"
    ))
    .unwrap();
    assert_eq!(p.constraint.volume, Some(-1.0));
    assert_eq!(p.constraint.reference, DVec3::new(0.5, -1.0, 2.0));
}

#[test]
fn closed_examples_need_no_curves() {
    let p = example("cmc-bubble.toml");
    assert_eq!(p.constraint.volume, Some(1.0));
    let (mesh, pos, cond) = p.build_initial_surface(&examples_dir()).unwrap();
    assert!(mesh.is_closed());
    assert!((enclosed_volume(&mesh, &pos).unwrap() - 1.0).abs() < 1e-12);
    assert!(cond.iter().all(|c| *c == Condition::Free));
}

#[test]
fn max_principle_example_fixes_the_six_link_points() {
    let (mesh, _, cond) = example("max-principle.toml")
        .build_initial_surface(&examples_dir())
        .unwrap();
    assert_eq!(mesh.n_vertices(), 7);
    assert_eq!(fixed_count(&cond), 6);
    assert_eq!(cond[6], Condition::Free);
}

#[test]
fn helicoid_example_fixes_its_whole_boundary() {
    let p = example("helicoid.toml");
    assert!(p
        .boundaries
        .iter()
        .all(|b| b.condition == BoundaryCondition::Fixed));
    let (mesh, _, cond) = p.build_initial_surface(&examples_dir()).unwrap();
    let nb = mesh
        .vertices()
        .filter(|&v| mesh.is_boundary_vertex(v))
        .count();
    assert_eq!(fixed_count(&cond), nb);
    assert_eq!(nb, 2 * (8 + 32));
}

// ----- the malformed corpus -----

const BASE: &str = "[surface]\ngenerator = \"cylinder\"\nparams = { m = 16, n = 4 }\n";

fn circles() -> String {
    "[[boundary]]\ncurve = { type = \"circle\", center = [0, 0, -0.5], normal = [0, 0, 1], radius = 1.0 }\n\
     [[boundary]]\ncurve = { type = \"circle\", center = [0, 0, 0.5], normal = [0, 0, 1], radius = 1.0 }\n"
        .to_string()
}

fn err(src: &str) -> ProblemError {
    match Problem::from_toml_str(src) {
        Ok(_) => panic!("accepted:\n{src}"),
        Err(e) => e,
    }
}

/// Asserts an `Invalid` error at `key` (and `line`, when given) whose message contains `says`.
#[track_caller]
fn assert_invalid(e: &ProblemError, key: &str, line: Option<usize>, says: &str) {
    match e {
        ProblemError::Invalid {
            key_path,
            line: l,
            message,
        } => {
            assert_eq!(key_path, key, "{e}");
            if line.is_some() {
                assert_eq!(*l, line, "{e}");
            }
            assert!(message.contains(says), "{e}");
        }
        e => panic!("expected Invalid at {key}, got {e:?}"),
    }
}

#[test]
fn unknown_key_names_the_key_and_line() {
    let src = format!(
        "{BASE}{}\n[solver]\nmethod = \"newton\"\nmax_iteratons = 10\n",
        circles()
    );
    let e = err(&src);
    match &e {
        ProblemError::Parse {
            line,
            key_path,
            message,
            ..
        } => {
            assert_eq!(*line, 11, "{e}");
            assert_eq!(key_path.as_deref(), Some("solver.max_iteratons"), "{e}");
            assert!(message.contains("max_iteratons"), "{e}");
        }
        e => panic!("{e:?}"),
    }
    assert!(e.to_string().contains("line 11"));
    // An unknown key inside an inline curve table.
    let src = format!(
        "{BASE}[[boundary]]\ncurve = {{ type = \"circle\", center = [0, 0, 0], normal = [0, 0, 1], radius = 1.0, colour = 3 }}\n"
    );
    match err(&src) {
        ProblemError::Parse { line, key_path, .. } => {
            assert_eq!(line, 5);
            assert_eq!(key_path.as_deref(), Some("boundary[0].curve.colour"));
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn wrong_type_names_the_key_and_line() {
    let src = format!(
        "{BASE}{}[[boundary]]\ncurve = {{ type = \"circle\", center = [0, 0, 0], normal = [0, 0, 1], radius = \"big\" }}\n",
        circles()
    );
    let e = err(&src);
    match &e {
        ProblemError::Parse { line, key_path, .. } => {
            assert_eq!(*line, 9, "{e}");
            assert_eq!(key_path.as_deref(), Some("boundary[2].curve.radius"), "{e}");
        }
        e => panic!("{e:?}"),
    }
    assert!(e.to_string().contains("radius"), "{e}");
    let e = err("[surface]\ngenerator = \"disk\"\n[solver]\ntolerance = \"small\"\n");
    assert!(
        matches!(&e, ProblemError::Parse { line: 4, key_path: Some(k), .. } if k == "solver.tolerance"),
        "{e:?}"
    );
}

#[test]
fn surface_needs_exactly_one_source() {
    let e = err("[surface]\nparams = { m = 4 }\n");
    assert_invalid(&e, "surface", Some(1), "exactly one");
    let e = err("[surface]\ngenerator = \"disk\"\nmesh = \"a.obj\"\n");
    assert_invalid(&e, "surface.mesh", Some(3), "not both");
    let e = err("name = \"x\"\n");
    assert_invalid(&e, "surface", None, "missing");
}

#[test]
fn unknown_generator_and_param() {
    let e = err("[surface]\ngenerator = \"dodecahedron\"\n");
    assert_invalid(
        &e,
        "surface.generator",
        Some(2),
        "unknown generator 'dodecahedron'",
    );
    let e = err("[surface]\ngenerator = \"cylinder\"\nparams = { m = 16, rows = 4 }\n");
    assert_invalid(&e, "surface.params.rows", Some(3), "no parameter 'rows'");
    let e = err("[surface]\ngenerator = \"cylinder\"\nparams = { m = 1.5 }\n");
    assert_invalid(&e, "surface.params.m", Some(3), "expected an integer");
    let e = err("[surface]\ngenerator = \"cylinder\"\nparams = { diagonals = \"up\" }\n");
    assert_invalid(&e, "surface.params.diagonals", Some(3), "not one of");
    // Parseable but out of range: reported when the surface is built.
    let p = Problem::from_toml_str("[surface]\ngenerator = \"cylinder\"\nparams = { m = 2 }\n")
        .unwrap();
    match p.build_initial_surface(Path::new(".")) {
        Err(ProblemError::Shape { key_path, .. }) => assert_eq!(key_path, "surface.params.m"),
        r => panic!("{:?}", r.err()),
    }
}

#[test]
fn bad_conditions() {
    let c = "curve = { type = \"circle\", center = [0, 0, 0.5], normal = [0, 0, 1], radius = 1.0 }";
    let e = err(&format!("{BASE}[[boundary]]\n{c}\ncondition = \"glued\"\n"));
    assert_invalid(
        &e,
        "boundary[0].condition",
        Some(6),
        "unknown condition 'glued'",
    );
    let e = err(&format!("{BASE}[[boundary]]\n{c}\ncondition = \"slide\"\n"));
    assert_invalid(&e, "boundary[0].condition", Some(6), "segment");
    let e = err(&format!("{BASE}[[boundary]]\n{c}\ncondition = \"plane\"\n"));
    assert_invalid(&e, "boundary[0].plane", Some(6), "needs plane");
    let e = err(&format!(
        "{BASE}[[boundary]]\n{c}\ncondition = \"plane\"\nplane = {{ point = [0, 0, 0], normal = [0, 0, 1] }}\n"
    ));
    assert_invalid(
        &e,
        "boundary[0].plane",
        Some(7),
        "does not lie in the plane",
    );
    let e = err(&format!(
        "{BASE}[[boundary]]\n{c}\ncondition = \"plane\"\nplane = {{ point = [0, 0, 0.5], normal = [0, 0, 0] }}\n"
    ));
    assert_invalid(&e, "boundary[0].plane.normal", Some(7), "nonzero");
    // slide on a segment is fine.
    Problem::from_toml_str(&format!(
        "{BASE}[[boundary]]\ncurve = {{ type = \"segment\", a = [0, 0, 0], b = [1, 0, 0] }}\ncondition = \"slide\"\n"
    ))
    .unwrap();
}

#[test]
fn bad_curve_parameters_name_their_key() {
    let bad = |curve: &str| err(&format!("{BASE}[[boundary]]\ncurve = {curve}\n"));
    let e = bad("{ type = \"circle\", center = [0, 0, 0], normal = [0, 0, 1], radius = -1 }");
    assert!(
        matches!(&e, ProblemError::Curve { key_path, line: Some(5), .. } if key_path == "boundary[0].curve.radius"),
        "{e:?}"
    );
    let e = bad("{ type = \"circle\", center = [0, 0, 0], normal = [0, 0, 0], radius = 1 }");
    assert!(
        matches!(&e, ProblemError::Curve { key_path, .. } if key_path == "boundary[0].curve.normal"),
        "{e:?}"
    );
    let e = bad("{ type = \"circle\", center = [0, 0, 0], radius = 1 }");
    assert_invalid(
        &e,
        "boundary[0].curve.normal",
        Some(5),
        "needs the key 'normal'",
    );
    let e = bad("{ type = \"segment\", a = [0, 0, 0], b = [1, 0, 0], radius = 1 }");
    assert_invalid(&e, "boundary[0].curve.radius", Some(5), "no key 'radius'");
    let e = bad("{ type = \"spiral\" }");
    assert_invalid(&e, "boundary[0].curve.type", Some(5), "unknown curve type");
    let e = bad("{ type = \"parametric\", x = \"cos(t\", y = \"0\", z = \"0\", t0 = 0, t1 = 1 }");
    assert!(
        matches!(&e, ProblemError::Curve { key_path, source: CurveError::Expression { expr, .. }, .. }
            if key_path == "boundary[0].curve.x" && expr == "cos(t"),
        "{e:?}"
    );
    let e = bad("{ type = \"parametric\", x = \"t\", y = \"a*t\", z = \"0\", t0 = 0, t1 = 1 }");
    assert!(
        matches!(&e, ProblemError::Curve { key_path, source: CurveError::UnknownVariable { name, .. }, .. }
            if key_path == "boundary[0].curve.y" && name == "a"),
        "{e:?}"
    );
    let e =
        bad("{ type = \"parametric\", x = \"t\", y = \"0\", z = \"ln(t - 0.5)\", t0 = 0, t1 = 1 }");
    assert!(
        matches!(&e, ProblemError::Curve { key_path, source: CurveError::NonFinite { .. }, .. }
            if key_path == "boundary[0].curve.z"),
        "{e:?}"
    );
    assert!(e.to_string().contains("ln(t - 0.5)"), "{e}");
}

#[test]
fn a_parametric_range_may_be_a_constant_expression() {
    let curve = |t1: &str| {
        let src = format!(
            "{BASE}[[boundary]]\ncurve = {{ type = \"parametric\", x = \"cos(t)\", y = \"sin(t)\", \
             z = \"0\", t0 = 0, t1 = {t1}, closed = true, params = {{ n = 1 }} }}\n"
        );
        Problem::from_toml_str(&src).map(|p| p.curves()[0].domain())
    };
    let tau = std::f64::consts::TAU;
    assert_eq!(curve("6.283185307179586").unwrap(), (0.0, tau));
    assert_eq!(curve("\"TAU\"").unwrap(), (0.0, tau));
    assert_eq!(curve("\"2*PI*n\"").unwrap(), (0.0, tau));
    let e = curve("\"2*t\"").unwrap_err();
    assert_invalid(&e, "boundary[0].curve.t1", Some(5), "uses 't'");
    let e = curve("\"2*(PI\"").unwrap_err();
    assert_invalid(&e, "boundary[0].curve.t1", Some(5), "is not an expression");
    let e = curve("\"1/0\"").unwrap_err();
    assert_invalid(&e, "boundary[0].curve.t1", Some(5), "finite number");
}

#[test]
fn solver_and_output_ranges() {
    let e = err(&format!("{BASE}[solver]\ntolerance = 1.5\n"));
    assert_invalid(&e, "solver.tolerance", Some(5), "(0, 1)");
    let e = err(&format!("{BASE}[solver]\nmax_iterations = 0\n"));
    assert_invalid(&e, "solver.max_iterations", Some(5), "at least 1");
    let e = err(&format!("{BASE}[solver]\nmethod = \"magic\"\n"));
    assert_invalid(&e, "solver.method", Some(5), "unknown method");
    let e = err(&format!("{BASE}[output]\nformats = [\"obj\", \"dxf\"]\n"));
    assert_invalid(
        &e,
        "output.formats[1]",
        Some(5),
        "unknown mesh format 'dxf'",
    );
    let e = err(&format!("{BASE}[constraint]\nvolume = nan\n"));
    assert_invalid(&e, "constraint.volume", Some(5), "finite");
    let e = err(&format!("{BASE}[constraint]\nreference = [0, 0, 1]\n"));
    assert_invalid(
        &e,
        "constraint.reference",
        Some(5),
        "needs constraint.volume",
    );
    let e = err(&format!(
        "{BASE}[constraint]\nvolume = 1\nreference = [0, inf, 1]\n"
    ));
    assert_invalid(&e, "constraint.reference", Some(6), "finite");
    let e = err(&format!("{BASE}[refinement]\nlevels = 20\n"));
    assert_invalid(&e, "refinement.levels", Some(5), "between 0");
    let e = err(&format!(
        "{BASE}[refinement]\ndelaunay_at_convergence = 1\n"
    ));
    assert!(e.to_string().contains("line 5"), "{e}");
    // The switch parses; it is off unless set.
    let on = Problem::from_toml_str(&format!(
        "{BASE}[refinement]\ndelaunay_at_convergence = true\n"
    ))
    .unwrap();
    assert!(on.refinement.delaunay_at_convergence);
    assert!(
        !Problem::from_toml_str(BASE)
            .unwrap()
            .refinement
            .delaunay_at_convergence
    );
}

#[test]
fn curve_matching_no_loop_names_the_loop_and_distance() {
    let src = format!(
        "{BASE}[[boundary]]\ncurve = {{ type = \"circle\", center = [0, 0, -0.5], normal = [0, 0, 1], radius = 1.0 }}\n\
         [[boundary]]\ncurve = {{ type = \"circle\", center = [0, 0, 2.0], normal = [0, 0, 1], radius = 1.0 }}\n"
    );
    let p = Problem::from_toml_str(&src).unwrap();
    let e = p.build_initial_surface(Path::new(".")).unwrap_err();
    match &e {
        ProblemError::Boundary {
            source:
                CurveError::Unmatched {
                    loop_index,
                    distance,
                    ..
                },
        } => {
            // The loop at z = 0.5 is 1 from the circle at z = -0.5 and 1.5 from the one at z = 2.
            assert!(*loop_index < 2);
            assert!((distance - 1.0).abs() < 1e-9, "{e}");
        }
        e => panic!("{e:?}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains("boundary loop") && msg.contains("is 1e0"),
        "{msg}"
    );
    // A third curve that no vertex lies on.
    let src = format!(
        "{BASE}{}[[boundary]]\ncurve = {{ type = \"segment\", a = [5, 5, 5], b = [6, 6, 6] }}\n",
        circles()
    );
    let e = Problem::from_toml_str(&src)
        .unwrap()
        .build_initial_surface(Path::new("."))
        .unwrap_err();
    assert!(
        matches!(&e, ProblemError::Invalid { key_path, .. } if key_path == "boundary[2].curve"),
        "{e:?}"
    );
    // A mesh with a boundary and no curves at all.
    let e = Problem::from_toml_str(BASE)
        .unwrap()
        .build_initial_surface(Path::new("."))
        .unwrap_err();
    assert!(matches!(e, ProblemError::Boundary { .. }), "{e:?}");
    let _ = DEFAULT_CATENOID_M;
}

#[test]
fn invalid_toml_reports_line_and_column() {
    let e = err("[surface]\ngenerator = \"disk\nname = 3\n");
    match e {
        ProblemError::Parse { line, column, .. } => {
            assert_eq!(line, 2);
            assert!(column >= 1);
        }
        e => panic!("{e:?}"),
    }
    let e = Problem::from_file(Path::new("/nonexistent/problem.toml")).unwrap_err();
    assert!(matches!(e, ProblemError::Read { .. }));
}
