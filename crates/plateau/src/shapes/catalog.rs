//! The table of generators behind `plateau generate SHAPE --PARAM VALUE ...`: every shape's
//! command-line name, a summary citing its source (Polthier, Wardetzky), and its parameters with
//! kinds, defaults and docs. [`generate`] parses string values into a generator's parameter struct,
//! starting from its [`Default`], and runs the generator.

use super::lattice::Diagonals;
use super::*;
use std::cell::RefCell;

/// One shape of the catalog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeSpec {
    /// Command-line name, kebab-case.
    pub name: &'static str,
    /// One line: what the shape is and where it comes from.
    pub summary: &'static str,
    /// Its parameters.
    pub params: &'static [ParamSpec],
}

/// One parameter of a catalog shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name as on the command line (kebab-case, without the leading `--`).
    pub name: &'static str,
    /// The value's kind.
    pub kind: ParamKind,
    /// The default, as text; parses to the generator struct's [`Default`] value.
    pub default: &'static str,
    /// One line of documentation.
    pub doc: &'static str,
}

/// The kind of a parameter value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParamKind {
    /// An integer (non-negative unless the doc says otherwise).
    Int,
    /// A floating-point number.
    Float,
    /// `true`/`false` (also `1`/`0`, `yes`/`no`).
    Bool,
    /// One of the listed names.
    Choice(&'static [&'static str]),
}

const fn p(
    name: &'static str,
    kind: ParamKind,
    default: &'static str,
    doc: &'static str,
) -> ParamSpec {
    ParamSpec {
        name,
        kind,
        default,
        doc,
    }
}

use ParamKind::{Bool, Choice, Float, Int};
const DIAG: ParamKind = Choice(&Diagonals::NAMES);
const DIAG_DOC: &str = "quad split: right (/), left (\\), alternating = 4-8 (checkerboard), random";
const SEED: ParamSpec = p("seed", Int, "0", "seed for --diagonals random");

static CATALOG: &[ShapeSpec] = &[
    ShapeSpec {
        name: "grid",
        summary: "planar rectangle [0,a]x[0,b] in nx x ny quads (4-8 pattern: Wardetzky Fig. 4)",
        params: &[
            p("width", Float, "1", "side a along x"),
            p("height", Float, "1", "side b along y"),
            p("nx", Int, "4", "quads along x"),
            p("ny", Int, "4", "quads along y"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "z-grid",
        summary: "integer lattice patch [-n,n]^2 with unit spacing (Polthier Example 23)",
        params: &[
            p("n", Int, "3", "half-width: 2n x 2n unit squares"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "disk",
        summary: "disk of radius rho: centre plus rings, ring i with 6i vertices",
        params: &[
            p("rings", Int, "4", "number of rings"),
            p("radius", Float, "1", "outer radius"),
        ],
    },
    ShapeSpec {
        name: "annulus",
        summary: "planar annulus r0 <= |x| <= r1, m angular by n radial segments",
        params: &[
            p("inner-radius", Float, "0.5", "inner radius r0 > 0"),
            p("outer-radius", Float, "1", "outer radius r1 > r0"),
            p("m", Int, "16", "angular segments (>= 3)"),
            p("n", Int, "4", "radial segments"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "cylinder",
        summary: "cylinder band between coaxial circles: the catenoid problem's initial surface",
        params: &[
            p("radius", Float, "1", "radius"),
            p("z0", Float, "-0.5", "height of the lower circle"),
            p("z1", Float, "0.5", "height of the upper circle"),
            p("m", Int, "16", "vertices per circle (>= 3)"),
            p("n", Int, "4", "rows of quads"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "torus",
        summary: "torus of revolution, m x n quads",
        params: &[
            p(
                "major-radius",
                Float,
                "1",
                "distance R of the tube centre from the axis",
            ),
            p("minor-radius", Float, "0.4", "tube radius r < R"),
            p("m", Int, "24", "segments around the axis (>= 3)"),
            p("n", Int, "12", "segments around the tube (>= 3)"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "octahedron",
        summary: "regular octahedron with vertices +-r e_k",
        params: &[p("radius", Float, "1", "circumradius")],
    },
    ShapeSpec {
        name: "cube",
        summary: "the cube surface [-s/2, s/2]^3, n x n squares per face split by a diagonal (V = 6n^2 + 2; the CMC bubble's start)",
        params: &[
            p("n", Int, "4", "squares along each edge (>= 1)"),
            p("size", Float, "1", "edge length s"),
        ],
    },
    ShapeSpec {
        name: "icosphere",
        summary: "icosahedron refined by 1-to-4 subdivision projected to the sphere (V = 10*4^k+2)",
        params: &[
            p("level", Int, "2", "subdivision level k in [0, 10]"),
            p("radius", Float, "1", "sphere radius"),
        ],
    },
    ShapeSpec {
        name: "catenoid",
        summary: "samples of the smooth catenoid x = a cosh(z/a) (not discrete minimal)",
        params: &[
            p("a", Float, "1", "waist radius"),
            p("z0", Float, "-1", "lowest height"),
            p("z1", Float, "1", "highest height"),
            p("m", Int, "16", "vertices per circle (>= 3)"),
            p("n", Int, "8", "rows of quads"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "helicoid",
        summary: "samples of the smooth helicoid (s cos t, s sin t, c t)",
        params: &[
            p("c", Float, "0.5", "pitch (height per radian), nonzero"),
            p("s0", Float, "-1", "lower bound of s"),
            p("s1", Float, "1", "upper bound of s"),
            p("t0", Float, "-3.141592653589793", "lower bound of t"),
            p("t1", Float, "3.141592653589793", "upper bound of t"),
            p("ns", Int, "8", "segments in s"),
            p("nt", Int, "16", "segments in t"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
        ],
    },
    ShapeSpec {
        name: "discrete-catenoid",
        summary: "explicit discrete minimal catenoid C(theta, delta, r, z0) (Polthier Thm 63)",
        params: &[
            p(
                "k",
                Int,
                "12",
                "number of meridians, theta = 2 pi / k (>= 3)",
            ),
            p("delta", Float, "0.25", "vertical vertex spacing"),
            p("r", Float, "1", "waist radius of the cosh curve"),
            p("z0", Float, "-0.75", "height of the lowest row"),
            p("rows", Int, "6", "rows of trapezoids"),
            p("diagonals", DIAG, "right", DIAG_DOC),
            SEED,
            p(
                "corollary64",
                Bool,
                "false",
                "use r = 1 and the delta of Polthier Cor. 64 (a = 1), ignoring --delta and --r",
            ),
        ],
    },
    ShapeSpec {
        name: "discrete-helicoid",
        summary: "explicit discrete minimal helicoid, 4-8 connectivity (Polthier Thm 66, Fig. 3.5)",
        params: &[
            p("theta", Float, "0.5", "angle step, in (0, pi/2)"),
            p(
                "r",
                Float,
                "0.25",
                "vertical distance between horizontal edge lines",
            ),
            p("delta", Float, "0.25", "horizontal spacing parameter"),
            p("x0", Float, "0", "offset from the z-axis"),
            p("i0", Int, "-6", "lowest index i (may be negative)"),
            p("i1", Int, "6", "highest index i"),
            p("j0", Int, "-4", "lowest index j (may be negative)"),
            p("j1", Int, "4", "highest index j"),
            p(
                "odd-centres",
                Bool,
                "false",
                "quad centres at i + j odd instead of even",
            ),
        ],
    },
    ShapeSpec {
        name: "schwarz-lantern",
        summary: "Schwarz lantern on a cylinder, alternate layers rotated by pi/m (Wardetzky §1)",
        params: &[
            p("m", Int, "8", "vertices per circle (>= 3)"),
            p("n", Int, "8", "layers"),
            p("radius", Float, "1", "cylinder radius"),
            p("height", Float, "1", "cylinder height"),
        ],
    },
    ShapeSpec {
        name: "four-eight-cylinder",
        summary: "Wardetzky's 4-8 tessellated cylinder M_n of height 2 pi (§3.4)",
        params: &[p(
            "n",
            Int,
            "4",
            "refinement index: 2n vertices per circle (>= 2)",
        )],
    },
    ShapeSpec {
        name: "max-principle",
        summary: "Polthier's counterexample to the maximum principle (§3.4), centre at h(u)",
        params: &[p(
            "u",
            Float,
            "5",
            "family parameter u > 0 (outside the hull for u > 2)",
        )],
    },
];

/// Every shape [`generate`] knows, with its parameters.
pub fn catalog() -> &'static [ShapeSpec] {
    CATALOG
}

/// Generates the catalog shape `name` from `(parameter, value)` pairs; parameters not given take
/// their defaults, and a parameter given twice takes its last value. Names may carry a leading
/// `--` and use `_` for `-`.
///
/// # Errors
/// [`ShapeError::UnknownShape`], [`ShapeError::UnknownParameter`] or [`ShapeError::ParseValue`]
/// for a request that does not fit the catalog (each lists the valid names), and the generator's
/// own [`ShapeError::InvalidParameter`] for values out of range.
pub fn generate(name: &str, args: &[(String, String)]) -> Result<Shape, ShapeError> {
    let spec = find(name)?;
    let a = Args::new(spec, args)?;
    let shape = match spec.name {
        "grid" => grid::grid(&a.grid()?),
        "z-grid" => grid::z_grid(&a.z_grid()?),
        "disk" => revolution::disk(&a.disk()?),
        "annulus" => revolution::annulus(&a.annulus()?),
        "cylinder" => revolution::cylinder(&a.cylinder()?),
        "torus" => revolution::torus(&a.torus()?),
        "octahedron" => platonic::octahedron(&a.octahedron()?),
        "cube" => cube::cube(&a.cube()?),
        "icosphere" => platonic::icosphere(&a.icosphere()?),
        "catenoid" => revolution::catenoid(&a.catenoid()?),
        "helicoid" => revolution::helicoid(&a.helicoid()?),
        "discrete-catenoid" => discrete_minimal::discrete_catenoid(&a.discrete_catenoid()?),
        "discrete-helicoid" => discrete_minimal::discrete_helicoid(&a.discrete_helicoid()?),
        "schwarz-lantern" => counterexamples::schwarz_lantern(&a.schwarz_lantern()?),
        "four-eight-cylinder" => counterexamples::four_eight_cylinder(&a.four_eight_cylinder()?),
        "max-principle" => counterexamples::max_principle_counterexample(&a.max_principle()?),
        _ => unreachable!("every catalog entry has a generator"),
    };
    a.debug_check_all_read();
    shape
}

fn find(name: &str) -> Result<&'static ShapeSpec, ShapeError> {
    CATALOG
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| ShapeError::UnknownShape {
            name: name.to_string(),
            known: CATALOG.iter().map(|s| s.name).collect(),
        })
}

/// Parameter values of one request, checked against a [`ShapeSpec`].
struct Args<'a> {
    spec: &'static ShapeSpec,
    /// `(spec parameter, value)`, last occurrence wins.
    values: Vec<(&'static ParamSpec, &'a str)>,
    read: RefCell<Vec<&'static str>>,
}

impl<'a> Args<'a> {
    fn new(spec: &'static ShapeSpec, args: &'a [(String, String)]) -> Result<Self, ShapeError> {
        let mut values = Vec::with_capacity(args.len());
        for (k, v) in args {
            let key = k.strip_prefix("--").unwrap_or(k).replace('_', "-");
            let ps = spec.params.iter().find(|p| p.name == key).ok_or_else(|| {
                ShapeError::UnknownParameter {
                    shape: spec.name,
                    name: k.clone(),
                    known: spec.params.iter().map(|p| p.name).collect(),
                }
            })?;
            values.push((ps, v.as_str()));
        }
        Ok(Args {
            spec,
            values,
            read: RefCell::new(Vec::new()),
        })
    }

    /// The text of parameter `name`: the last given value, else the catalog default.
    fn text(&self, name: &'static str) -> (&'static ParamSpec, &str) {
        self.read.borrow_mut().push(name);
        let ps = self
            .spec
            .params
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("catalog entry {} lacks parameter {name}", self.spec.name));
        let v = self
            .values
            .iter()
            .rev()
            .find(|(p, _)| p.name == name)
            .map_or(ps.default, |(_, v)| *v);
        (ps, v)
    }

    fn parse<T: std::str::FromStr>(&self, name: &'static str, what: &str) -> Result<T, ShapeError> {
        let (ps, v) = self.text(name);
        v.trim().parse().map_err(|_| ShapeError::ParseValue {
            name: ps.name,
            value: v.to_string(),
            expected: what.to_string(),
        })
    }

    fn float(&self, name: &'static str) -> Result<f64, ShapeError> {
        self.parse(name, "a number")
    }

    fn count(&self, name: &'static str) -> Result<usize, ShapeError> {
        self.parse(name, "a non-negative integer")
    }

    fn int(&self, name: &'static str) -> Result<i64, ShapeError> {
        self.parse(name, "an integer")
    }

    fn seed(&self) -> Result<u64, ShapeError> {
        self.parse("seed", "a non-negative integer")
    }

    fn flag(&self, name: &'static str) -> Result<bool, ShapeError> {
        let (ps, v) = self.text(name);
        match v.trim().to_ascii_lowercase().as_str() {
            "true" | "1" | "yes" => Ok(true),
            "false" | "0" | "no" => Ok(false),
            _ => Err(ShapeError::ParseValue {
                name: ps.name,
                value: v.to_string(),
                expected: "true or false".to_string(),
            }),
        }
    }

    fn diagonals(&self) -> Result<Diagonals, ShapeError> {
        let (ps, v) = self.text("diagonals");
        Diagonals::from_name(v.trim()).ok_or_else(|| ShapeError::ParseValue {
            name: ps.name,
            value: v.to_string(),
            expected: format!("one of {}", Diagonals::NAMES.join(", ")),
        })
    }

    /// Every parameter of the spec must have been read by its builder (a catalog bug otherwise).
    fn debug_check_all_read(&self) {
        if cfg!(debug_assertions) {
            let read = self.read.borrow();
            for p in self.spec.params {
                debug_assert!(
                    read.contains(&p.name),
                    "catalog entry {} never reads parameter {}",
                    self.spec.name,
                    p.name
                );
            }
        }
    }

    fn grid(&self) -> Result<Grid, ShapeError> {
        Ok(Grid {
            width: self.float("width")?,
            height: self.float("height")?,
            nx: self.count("nx")?,
            ny: self.count("ny")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn z_grid(&self) -> Result<ZGrid, ShapeError> {
        Ok(ZGrid {
            n: self.count("n")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn disk(&self) -> Result<Disk, ShapeError> {
        Ok(Disk {
            rings: self.count("rings")?,
            radius: self.float("radius")?,
        })
    }

    fn annulus(&self) -> Result<Annulus, ShapeError> {
        Ok(Annulus {
            inner_radius: self.float("inner-radius")?,
            outer_radius: self.float("outer-radius")?,
            m: self.count("m")?,
            n: self.count("n")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn cylinder(&self) -> Result<Cylinder, ShapeError> {
        Ok(Cylinder {
            radius: self.float("radius")?,
            z0: self.float("z0")?,
            z1: self.float("z1")?,
            m: self.count("m")?,
            n: self.count("n")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn torus(&self) -> Result<Torus, ShapeError> {
        Ok(Torus {
            major_radius: self.float("major-radius")?,
            minor_radius: self.float("minor-radius")?,
            m: self.count("m")?,
            n: self.count("n")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn octahedron(&self) -> Result<Octahedron, ShapeError> {
        Ok(Octahedron {
            radius: self.float("radius")?,
        })
    }

    fn cube(&self) -> Result<Cube, ShapeError> {
        Ok(Cube {
            n: self.count("n")?,
            size: self.float("size")?,
        })
    }

    fn icosphere(&self) -> Result<Icosphere, ShapeError> {
        Ok(Icosphere {
            level: self.count("level")?,
            radius: self.float("radius")?,
        })
    }

    fn catenoid(&self) -> Result<Catenoid, ShapeError> {
        Ok(Catenoid {
            a: self.float("a")?,
            z0: self.float("z0")?,
            z1: self.float("z1")?,
            m: self.count("m")?,
            n: self.count("n")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn helicoid(&self) -> Result<Helicoid, ShapeError> {
        Ok(Helicoid {
            c: self.float("c")?,
            s0: self.float("s0")?,
            s1: self.float("s1")?,
            t0: self.float("t0")?,
            t1: self.float("t1")?,
            ns: self.count("ns")?,
            nt: self.count("nt")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        })
    }

    fn discrete_catenoid(&self) -> Result<DiscreteCatenoid, ShapeError> {
        let mut p = DiscreteCatenoid {
            k: self.count("k")?,
            delta: self.float("delta")?,
            r: self.float("r")?,
            z0: self.float("z0")?,
            rows: self.count("rows")?,
            diagonals: self.diagonals()?,
            seed: self.seed()?,
        };
        if self.flag("corollary64")? {
            p.r = 1.0;
            p.delta = corollary64_delta(p.k)?;
        }
        Ok(p)
    }

    fn discrete_helicoid(&self) -> Result<DiscreteHelicoid, ShapeError> {
        Ok(DiscreteHelicoid {
            theta: self.float("theta")?,
            r: self.float("r")?,
            delta: self.float("delta")?,
            x0: self.float("x0")?,
            i0: self.int("i0")?,
            i1: self.int("i1")?,
            j0: self.int("j0")?,
            j1: self.int("j1")?,
            odd_centres: self.flag("odd-centres")?,
        })
    }

    fn schwarz_lantern(&self) -> Result<SchwarzLantern, ShapeError> {
        Ok(SchwarzLantern {
            m: self.count("m")?,
            n: self.count("n")?,
            radius: self.float("radius")?,
            height: self.float("height")?,
        })
    }

    fn four_eight_cylinder(&self) -> Result<FourEightCylinder, ShapeError> {
        Ok(FourEightCylinder {
            n: self.count("n")?,
        })
    }

    fn max_principle(&self) -> Result<MaxPrincipleCounterexample, ShapeError> {
        Ok(MaxPrincipleCounterexample {
            u: self.float("u")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_args(name: &'static str) -> Args<'static> {
        Args::new(find(name).unwrap(), &[]).unwrap()
    }

    #[test]
    fn every_entry_generates_with_defaults() {
        for s in catalog() {
            let shape = generate(s.name, &[]).unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert!(shape.mesh.n_faces() > 0, "{}", s.name);
        }
    }

    #[test]
    fn spec_defaults_match_struct_defaults() {
        assert_eq!(no_args("grid").grid().unwrap(), Grid::default());
        assert_eq!(no_args("z-grid").z_grid().unwrap(), ZGrid::default());
        assert_eq!(no_args("disk").disk().unwrap(), Disk::default());
        assert_eq!(no_args("annulus").annulus().unwrap(), Annulus::default());
        assert_eq!(no_args("cylinder").cylinder().unwrap(), Cylinder::default());
        assert_eq!(no_args("torus").torus().unwrap(), Torus::default());
        assert_eq!(
            no_args("octahedron").octahedron().unwrap(),
            Octahedron::default()
        );
        assert_eq!(no_args("cube").cube().unwrap(), Cube::default());
        assert_eq!(
            no_args("icosphere").icosphere().unwrap(),
            Icosphere::default()
        );
        assert_eq!(no_args("catenoid").catenoid().unwrap(), Catenoid::default());
        assert_eq!(no_args("helicoid").helicoid().unwrap(), Helicoid::default());
        assert_eq!(
            no_args("discrete-catenoid").discrete_catenoid().unwrap(),
            DiscreteCatenoid::default()
        );
        assert_eq!(
            no_args("discrete-helicoid").discrete_helicoid().unwrap(),
            DiscreteHelicoid::default()
        );
        assert_eq!(
            no_args("schwarz-lantern").schwarz_lantern().unwrap(),
            SchwarzLantern::default()
        );
        assert_eq!(
            no_args("four-eight-cylinder")
                .four_eight_cylinder()
                .unwrap(),
            FourEightCylinder::default()
        );
        assert_eq!(
            no_args("max-principle").max_principle().unwrap(),
            MaxPrincipleCounterexample::default()
        );
    }

    #[test]
    fn names_are_unique_and_kebab_case() {
        let kebab = |s: &str| {
            !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
        };
        for (k, s) in catalog().iter().enumerate() {
            assert!(kebab(s.name), "{}", s.name);
            assert!(
                catalog()[..k].iter().all(|t| t.name != s.name),
                "{}",
                s.name
            );
            for (l, q) in s.params.iter().enumerate() {
                assert!(kebab(q.name), "{}.{}", s.name, q.name);
                assert!(s.params[..l].iter().all(|r| r.name != q.name));
                if let Choice(names) = q.kind {
                    assert!(names.contains(&q.default), "{}.{}", s.name, q.name);
                }
            }
        }
    }

    fn args(kv: &[(&str, &str)]) -> Vec<(String, String)> {
        kv.iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn values_are_parsed_and_override_defaults() {
        let s = generate(
            "grid",
            &args(&[
                ("nx", "2"),
                ("--ny", "3"),
                ("diagonals", "4-8"),
                ("nx", "5"),
            ]),
        )
        .unwrap();
        assert_eq!(s.mesh.n_faces(), 2 * 5 * 3);
        let s = generate("discrete-catenoid", &args(&[("corollary64", "true")])).unwrap();
        assert_eq!(s.mesh.n_vertices(), 12 * 7);
    }

    #[test]
    fn bad_requests_are_named_errors() {
        match generate("dodecahedron", &[]) {
            Err(ShapeError::UnknownShape { name, known }) => {
                assert_eq!(name, "dodecahedron");
                assert!(known.contains(&"icosphere"));
            }
            other => panic!("{other:?}"),
        }
        match generate("torus", &args(&[("radius", "1")])) {
            Err(ShapeError::UnknownParameter { shape, name, known }) => {
                assert_eq!((shape, name.as_str()), ("torus", "radius"));
                assert!(known.contains(&"major-radius"));
            }
            other => panic!("{other:?}"),
        }
        for (k, v) in [
            ("m", "x"),
            ("m", "-3"),
            ("major-radius", "1,5"),
            ("diagonals", "up"),
        ] {
            match generate("torus", &args(&[(k, v)])) {
                Err(ShapeError::ParseValue { name, value, .. }) => {
                    assert_eq!((name, value.as_str()), (k, v));
                }
                other => panic!("{k}={v}: {other:?}"),
            }
        }
        let e = generate("torus", &args(&[("diagonals", "up")])).unwrap_err();
        assert!(
            e.to_string()
                .contains("right, left, alternating, 4-8, random"),
            "{e}"
        );
        assert!(matches!(
            generate("torus", &args(&[("m", "0")])),
            Err(ShapeError::InvalidParameter { name: "m", .. })
        ));
        assert!(matches!(
            generate("icosphere", &args(&[("radius", "NaN")])),
            Err(ShapeError::InvalidParameter { name: "radius", .. })
        ));
    }
}
