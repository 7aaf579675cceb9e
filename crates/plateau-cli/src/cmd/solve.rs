//! `plateau solve [PROBLEM.toml] [--out DIR]`: solve a Plateau problem and write the surface, a
//! report, a picture and a convergence plot.
//!
//! Without a problem file it solves the built-in default: the catenoid spanned by two coaxial
//! unit circles at z = ±0.5, starting from the cylinder between them (Polthier Fig. 3.3).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use plateau::geometry::{self, Positions};
use plateau::io::{self, Format, WriteOptions};
use plateau::mesh::SurfaceMesh;
use plateau::minimal::{
    self, CmcProblem, CmcResult, IterationRecord, MinimalProblem, MinimalResult, MinimalSettings,
    Phase,
};
use plateau::problem::{InitialSurface, Method, OutputSettings, Problem};
use plateau_cli::plot::{self, Panel, Series};
use plateau_cli::render::{self, RenderOptions};
use plateau_cli::viewer;
use serde::Serialize;
use serde_json::json;

use super::checkpoint;
use crate::args::SolveArgs;

/// A problem ready for the solver, with what the report says about it.
struct Setup {
    name: String,
    description: serde_json::Value,
    problem: MinimalProblem,
    /// The problem file (or built-in problem) and its initial surface, for refinement onto the
    /// boundary curves.
    spec: Problem,
    initial: InitialSurface,
    settings: MinimalSettings,
    method: Method,
    /// The time step of `mcf`.
    time_step: f64,
    /// The prescribed volume of a constant-mean-curvature problem.
    volume: Option<f64>,
    /// The apex of its volume cone.
    reference: geometry::DVec3,
    output: OutputSettings,
    /// A reference area to compare with, when the continuum answer is known.
    reference_area: Option<(f64, &'static str)>,
}

/// A run that did not converge and ended within this relative distance of the area of one flat
/// disc per boundary loop is reported as pinched into those discs. (A surface pinched into
/// discs has at least their area; a connected one may have less, as the catenoid has.)
const GOLDSCHMIDT_GAP: f64 = 1e-3;
/// The number of boundary loops and Σ_k |a_k| over them (`geometry::boundary_vector_areas`):
/// the least area of one disc per loop, reached by flat discs.
fn separate_discs(mesh: &SurfaceMesh, pos: &Positions) -> (usize, f64) {
    let loops = geometry::boundary_vector_areas(mesh, pos);
    (loops.len(), loops.iter().map(|a| a.length()).sum())
}

/// A final triangle angle below this (radians, 1°) is reported as a warning after the summary.
const NEAR_DEGENERATE_ANGLE: f64 = std::f64::consts::PI / 180.0;

/// Reads (or, without a file, builds the default) problem and its initial surface.
fn setup(a: &SolveArgs) -> anyhow::Result<Setup> {
    let (problem, base, file) = match &a.problem {
        None => (Problem::default_catenoid(), PathBuf::from("."), None),
        Some(path) => {
            let p = Problem::from_file(path)
                .with_context(|| format!("invalid problem file {}", path.display()))?;
            let base = path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
            (p, base, Some(path.display().to_string()))
        }
    };
    let method = match &a.method {
        Some(name) => Method::from_name(name).with_context(|| {
            format!(
                "unknown method {name} (known: {})",
                Method::NAMES.join(", ")
            )
        })?,
        None => problem.solver.method,
    };
    let newton_at_once = method == Method::Newton;
    if let (Some(v), false) = (
        problem.constraint.volume,
        matches!(method, Method::Newton | Method::Ncg),
    ) {
        anyhow::bail!(
            "constraint.volume = {v} with solver.method = {} (volume-constrained problems are \
             solved by `newton` or `ncg`: set it in the problem file or pass --method newton or \
             --method ncg)",
            method.name()
        );
    }
    if let Some(t) = a.time_step {
        if method != Method::Mcf {
            anyhow::bail!(
                "--time-step is the time step of --method mcf, not of {}",
                method.name()
            );
        }
        if !(t.is_finite() && t > 0.0) {
            anyhow::bail!("--time-step {t} must be a finite number > 0");
        }
    }
    let initial = problem
        .initial_surface(&base)
        .context("cannot build the initial surface")?;
    let is_default = problem == Problem::default_catenoid();
    let name = problem.name.clone().unwrap_or_else(|| "plateau".into());
    let minimal = MinimalProblem::new(
        initial.mesh.clone(),
        initial.positions.clone(),
        initial.conditions.clone(),
    )?;
    let time_step = a
        .time_step
        .unwrap_or_else(|| minimal::default_time_step(&minimal.mesh, &minimal.initial));
    let settings = MinimalSettings {
        max_iterations: a.max_iterations.unwrap_or(problem.solver.max_iterations),
        tolerance: a.tolerance.unwrap_or(problem.solver.tolerance),
        switch_ratio: if newton_at_once {
            1.0
        } else {
            MinimalSettings::default().switch_ratio
        },
        delaunay_flips: problem.refinement.delaunay_flips,
        delaunay_at_convergence: problem.refinement.delaunay_at_convergence,
        refinement_levels: problem.refinement.levels,
        ..MinimalSettings::default()
    };
    Ok(Setup {
        description: json!({
            "name": name,
            "file": file,
            "builtin": a.problem.is_none(),
            "method": method.name(),
            "boundaries": problem.boundaries.iter().map(|b| json!({
                "curve": b.curve.kind(),
                "condition": format!("{:?}", b.condition),
            })).collect::<Vec<_>>(),
            "initial_surface": format!("{:?}", problem.surface),
        }),
        name,
        problem: minimal,
        spec: problem.clone(),
        initial,
        settings,
        method,
        time_step,
        volume: problem.constraint.volume,
        reference: problem.constraint.reference,
        output: problem.output.clone(),
        // Two unit circles at z = ±0.5.
        reference_area: if is_default {
            plateau::shapes::spanning_catenoid(1.0, 0.5).map(|(_, a)| {
                (
                    a,
                    "smooth catenoid π·a·(2h + a·sinh(2h/a)), a·cosh(h/a) = r, larger root",
                )
            })
        } else {
            None
        },
    })
}

#[derive(Serialize)]
struct HistoryEntry {
    iteration: usize,
    phase: &'static str,
    area: f64,
    gradient_norm: f64,
    gradient_ratio: f64,
    conformal_energy: Option<f64>,
    step: f64,
}

pub(crate) fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::PinkallPolthier => "pinkall-polthier",
        Phase::Newton => "newton",
        Phase::NormalNewton => "normal-newton",
        Phase::GradientDescent => "gradient-descent",
        Phase::Ncg => "ncg",
        Phase::Mcf => "mcf",
    }
}

pub fn run(a: &SolveArgs) -> anyhow::Result<ExitCode> {
    let t0 = Instant::now();
    let mut setup = setup(a)?;
    let tolerance = setup.settings.tolerance;
    if setup.settings.refinement_levels > 0 && (a.checkpoint_every.is_some() || a.resume.is_some())
    {
        anyhow::bail!(
            "--checkpoint-every and --resume need a single level: the problem has refinement.levels = {}",
            setup.settings.refinement_levels
        );
    }
    let resumed = match &a.resume {
        Some(dir) => {
            // The checkpoint's connectivity may differ from the initial one by edge flips.
            let (m, pos, r) = checkpoint::load(dir, &setup.description, &setup.problem.mesh)?;
            // The apexes of triangles the first run opened keep the conditions it gave them.
            let conditions = minimal::boundary_collapse::conditions_after_opening(
                &setup.problem.mesh,
                &setup.problem.conditions,
                &m,
                &pos,
            );
            setup.problem = MinimalProblem::new(m, pos, conditions)?;
            setup.settings = r.settings(&setup.problem, &setup.settings);
            Some(r)
        }
        None => None,
    };
    let settings = &setup.settings;
    let mesh = &setup.problem.mesh;
    let out = &a.out;
    let formats = if a.format.is_empty() {
        setup.output.formats.clone()
    } else {
        a.format.clone()
    };
    let log = Logger::new(a.quiet, a.log_json);
    log.start(&setup.name, mesh);
    let t_setup = t0.elapsed().as_secs_f64();
    let mut cp = checkpoint::Checkpointer {
        every: a.checkpoint_every.map(|n| n.get()),
        out,
        formats: &formats,
        description: &setup.description,
        conditions: &setup.problem.conditions,
        mesh,
        resumed: resumed.as_ref(),
        initial_gradient_norm: resumed
            .as_ref()
            .map_or(f64::NAN, |r| r.initial_gradient_norm),
        initial_area: resumed.as_ref().map_or_else(
            || geometry::total_area(mesh, &setup.problem.initial),
            |r| r.initial_area,
        ),
        interrupted: checkpoint::interrupt_flag(),
        history: resumed
            .as_ref()
            .map(|r| r.history.clone())
            .unwrap_or_default(),
        error: None,
    };
    let mut cmc: Option<CmcResult> = None;
    let p = &setup.problem;
    let pp_or_newton =
        setup.volume.is_none() && matches!(setup.method, Method::PinkallPolthier | Method::Newton);
    if !pp_or_newton && (a.checkpoint_every.is_some() || a.resume.is_some()) {
        anyhow::bail!(
            "--checkpoint-every and --resume work with the pinkall-polthier and newton methods, \
             not with {}{}",
            setup.method.name(),
            if setup.volume.is_some() {
                " under a volume constraint"
            } else {
                ""
            }
        );
    }
    let observe = |h: &IterationRecord| log.iteration(h);
    let result = match (setup.volume, setup.method) {
        (Some(v), _) => {
            let problem = CmcProblem::new(p.clone(), v, setup.reference)?;
            let method = if setup.method == Method::Ncg {
                minimal::CmcMethod::Ncg
            } else {
                minimal::CmcMethod::Newton
            };
            minimal::solve_cmc_using(&problem, settings, method, observe).map(|r| {
                let out = r.result.clone();
                cmc = Some(r);
                out
            })
        }
        (None, Method::GradientDescent) => minimal::gradient_descent_observed(p, settings, observe),
        (None, Method::Ncg) => minimal::nonlinear_cg_observed(p, settings, observe),
        (None, Method::Mcf) => {
            minimal::mean_curvature_flow_observed(p, settings, setup.time_step, observe)
        }
        (None, _) => {
            // Coarse-to-fine: each refinement places the new boundary vertices on the true curves.
            // The last level's boundary assignments; the rest of the coarse surface is the
            // solver's result (nothing is copied for a single level: at 200k vertices a copy of
            // the surface cost 24 ms and freeing it as much again).
            let mut assignments: Option<Vec<_>> = None;
            minimal::solve_minimal_schedule(
                p,
                settings,
                |level, r| {
                    // Flips and opened boundary triangles change the connectivity; an opened
                    // triangle's apex also changes its condition.
                    let coarse = InitialSurface {
                        mesh: r.mesh.clone(),
                        positions: r.positions.clone(),
                        conditions: r.conditions.clone(),
                        assignments: assignments
                            .take()
                            .unwrap_or_else(|| setup.initial.assignments.clone()),
                    };
                    let surface =
                        setup
                            .spec
                            .refine_surface(&coarse, &r.positions)
                            .map_err(|e| minimal::MinimalError::Refine {
                                level,
                                reason: e.to_string(),
                            })?;
                    assignments = Some(surface.assignments);
                    MinimalProblem::new(surface.mesh, surface.positions, surface.conditions)
                },
                |h, m, pos| {
                    let flow = cp.observe(h, m, pos);
                    if let Some(h) = cp.history.last() {
                        log.iteration(h);
                    }
                    flow
                },
            )
        }
    }
    .with_context(|| format!("the {} problem could not be solved", setup.name))?;
    log.finish_progress();
    if let Some(e) = cp.error.take() {
        return Err(e);
    }
    let result = match &resumed {
        Some(r) => r.merge(result),
        None => result,
    };
    let t_solve = t0.elapsed().as_secs_f64() - t_setup;
    // Edge flips and refinement change the connectivity: write the final one.
    let mesh = &result.mesh;

    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create the output directory {}", out.display()))?;
    // The files do not depend on each other: render and write the picture and the plot on
    // their own threads while this one writes the mesh files (and the viewer page). Errors are
    // reported in this order: mesh files, picture, plot, viewer.
    let pos = &result.positions;
    let (meshes, picture, plot, page) = std::thread::scope(|s| {
        let picture = Task::start(s, || {
            write_png(&out.join("surface.png"), &surface_png(mesh, pos)?)
        });
        let plot = Task::start(s, || {
            write_png(&out.join("convergence.png"), &convergence_png(&result)?)
        });
        let meshes = formats.iter().try_for_each(|f| {
            let path = out.join(format!("surface.{}", f.extension()));
            io::save(&path, Some(*f), mesh, pos, WriteOptions::default())
                .context("cannot write the surface")
        });
        let page = (a.html || setup.output.html).then(|| {
            let tris: Vec<[u32; 3]> = mesh.triangles().iter().map(|t| t.map(|v| v.0)).collect();
            let page = viewer::viewer_html(&setup.name, pos.as_slice(), &tris)
                .map_err(|e| anyhow::anyhow!("cannot build the viewer page: {e:?}"))?;
            io::write_atomic(&out.join("viewer.html"), page.as_bytes())
                .context("cannot write viewer.html")
        });
        (meshes, picture.finish(), plot.finish(), page)
    });
    meshes?;
    picture?;
    plot?;
    page.transpose()?;
    let t_output = t0.elapsed().as_secs_f64() - t_setup - t_solve;
    let t_index = Instant::now();
    let volume = cmc.as_ref().map(|c| minimal::VolumeConstraint {
        multiplier: Some(c.multiplier),
        reference: setup.reference,
    });
    let index = a.index.map(|k| morse_index_of(&result, k, volume));
    let t_index = t_index.elapsed().as_secs_f64();

    let mut report = report(
        &setup,
        &result,
        cmc.as_ref(),
        &formats,
        tolerance,
        [t_setup, t_solve, t_output],
    );
    report["state"] = json!("final");
    if let Some(index) = &index {
        report["morse_index"] = match index {
            Ok(Some(m)) => serde_json::to_value(m)?,
            Ok(None) => {
                json!({ "skipped": "the run did not converge: the surface is not critical" })
            }
            Err(e) => json!({ "error": format!("{e:#}") }),
        };
        report["timings"]["index"] = json!(t_index);
    }
    report["resumed_from"] = json!(resumed.as_ref().map(|r| r.dir.display().to_string()));
    io::write_atomic(
        &out.join("report.json"),
        (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
    )
    .context("cannot write report.json")?;
    log.summary(
        &result,
        out,
        setup.reference_area.map(|r| r.0),
        setup.volume.is_some(),
        pp_or_newton && settings.refinement_levels == 0,
    );
    if let (Some(c), false) = (&cmc, a.quiet) {
        eprintln!(
            "volume {:.15} (target {}), mean curvature H = λ/2 = {:.12} (λ = {:.12})",
            c.volume,
            setup.volume.unwrap_or(f64::NAN),
            c.mean_curvature,
            c.multiplier
        );
    }
    match &index {
        Some(Ok(Some(m))) if !a.quiet => eprintln!("{}", index_summary(m)),
        Some(Ok(None)) if !a.quiet => {
            eprintln!("Morse index not computed: the run did not converge")
        }
        Some(Err(e)) => {
            eprintln!("plateau: the Morse index could not be computed: {e:#}");
            return Ok(ExitCode::from(2));
        }
        _ => {}
    }
    Ok(if result.converged {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The Morse index of a converged result under its final boundary conditions (which opened
/// boundary triangles may have changed), among volume-preserving variations for a
/// volume-constrained run; `None` if the run did not converge.
fn morse_index_of(
    r: &MinimalResult,
    k: usize,
    volume: Option<minimal::VolumeConstraint>,
) -> anyhow::Result<Option<minimal::MorseIndex>> {
    if !r.converged {
        return Ok(None);
    }
    let options = minimal::IndexOptions {
        k,
        conditions: Some(r.conditions.clone()),
        volume,
        ..Default::default()
    };
    Ok(Some(minimal::morse_index(&r.mesh, &r.positions, &options)?))
}

/// One line for stderr: the index and the lowest eigenvalues.
fn index_summary(m: &minimal::MorseIndex) -> String {
    let values: Vec<String> = m.lowest.iter().map(|v| format!("{v:.6e}")).collect();
    let constraint = if m.multiplier.is_some() {
        ", volume-preserving"
    } else {
        ""
    };
    format!(
        "Morse index {} ({} varied vertices, {} held, {} translations excluded{constraint}); \
         lowest eigenvalues (1/length²): {}",
        m.index,
        m.free_vertices,
        m.held_vertices,
        m.excluded_translations,
        values.join(", ")
    )
}

/// Work running on a scoped thread, or already done if no thread could be started.
enum Task<'s, T> {
    Running(std::thread::ScopedJoinHandle<'s, T>),
    Done(T),
}

impl<'s, T: Send + 's> Task<'s, T> {
    /// Runs `f` on a new thread of `scope`, or here if the thread cannot be started.
    fn start<F>(scope: &'s std::thread::Scope<'s, '_>, f: F) -> Task<'s, T>
    where
        F: FnOnce() -> T + Send + Copy + 's,
    {
        match std::thread::Builder::new().spawn_scoped(scope, f) {
            Ok(handle) => Task::Running(handle),
            Err(_) => Task::Done(f()),
        }
    }

    /// The result, re-raising a panic of the thread.
    fn finish(self) -> T {
        match self {
            Task::Running(handle) => handle
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p)),
            Task::Done(t) => t,
        }
    }
}

fn write_png(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    io::write_atomic(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

fn surface_png(mesh: &SurfaceMesh, pos: &Positions) -> anyhow::Result<Vec<u8>> {
    let tris: Vec<[u32; 3]> = mesh.triangles().iter().map(|t| t.map(|v| v.0)).collect();
    let img = render::render(
        pos.as_slice(),
        &tris,
        &RenderOptions {
            width: 800,
            height: 600,
            wireframe: true,
            ..RenderOptions::default()
        },
    )
    .map_err(|e| anyhow::anyhow!("cannot render the surface: {e:?}"))?;
    img.to_png().context("cannot encode surface.png")
}

fn convergence_png(r: &MinimalResult) -> anyhow::Result<Vec<u8>> {
    let it: Vec<f64> = r.history.iter().map(|h| h.iteration as f64).collect();
    let series = |label: &str, y: Vec<f64>| Series {
        label: label.into(),
        x: it.clone(),
        y,
    };
    let area_excess: Vec<f64> = r.history.iter().map(|h| h.area - r.final_area).collect();
    let panels = vec![
        Panel {
            title: "area".into(),
            log_y: false,
            series: vec![series("area", r.history.iter().map(|h| h.area).collect())],
        },
        Panel {
            title: "area above the final area".into(),
            log_y: true,
            series: vec![series("area − final", area_excess)],
        },
        Panel {
            title: "max |area gradient| over free vertices, relative".into(),
            log_y: true,
            series: vec![series(
                "gradient ratio",
                r.history.iter().map(|h| h.gradient_ratio).collect(),
            )],
        },
        Panel {
            title: "conformal energy E_D − area (Pinkall–Polthier steps)".into(),
            log_y: true,
            series: vec![series(
                "E_C",
                r.history
                    .iter()
                    .map(|h| h.conformal_energy.unwrap_or(f64::NAN))
                    .collect(),
            )],
        },
    ];
    plot::history_png(&panels, "iteration", "convergence", (800, 900))
        .map_err(|e| anyhow::anyhow!("cannot plot the convergence history: {e:?}"))
}

fn report(
    setup: &Setup,
    r: &MinimalResult,
    cmc: Option<&CmcResult>,
    formats: &[Format],
    tolerance: f64,
    [t_setup, t_solve, t_output]: [f64; 3],
) -> serde_json::Value {
    let mesh = &r.mesh;
    let grad = geometry::area_gradient(mesh, &r.positions);
    // The convergence measure: of the area gradient, or of the Lagrangian A − λ(V − V₀).
    let max_grad = match cmc {
        Some(_) => r.final_gradient_norm,
        None => minimal::free_gradient_norm(&r.conditions, &grad),
    };
    let history: Vec<HistoryEntry> = r
        .history
        .iter()
        .map(|h| HistoryEntry {
            iteration: h.iteration,
            phase: phase_name(h.phase),
            area: h.area,
            gradient_norm: h.gradient_norm,
            gradient_ratio: h.gradient_ratio,
            conformal_energy: h.conformal_energy,
            step: h.step,
        })
        .collect();
    let conformal = r.history.iter().rev().find_map(|h| h.conformal_energy);
    json!({
        "problem": setup.description,
        "vertices": mesh.n_vertices(),
        "edges": mesh.n_edges(),
        "faces": mesh.n_faces(),
        "iterations": r.iterations,
        "converged": r.converged,
        "stop_reason": format!("{:?}", r.stop),
        "tolerance": tolerance,
        "area": r.final_area,
        "initial_area": r.initial_area,
        "reference_area": setup.reference_area.map(|(a, what)| json!({ "value": a, "what": what, "difference": r.final_area - a })),
        "method": setup.method.name(),
        "time_step": (setup.method == Method::Mcf && cmc.is_none()).then_some(setup.time_step),
        "volume": match cmc {
            Some(c) => Some(c.volume),
            None => geometry::enclosed_volume(mesh, &r.positions),
        },
        "volume_constraint": cmc.map(|c| json!({
            "target": setup.volume,
            "initial_volume": c.initial_volume,
            "error": c.volume - setup.volume.unwrap_or(f64::NAN),
            "reference_point": setup.reference.to_array(),
        })),
        "mean_curvature": cmc.map(|c| c.mean_curvature),
        "lagrange_multiplier": cmc.map(|c| c.multiplier),
        "max_area_gradient": max_grad,
        "initial_max_area_gradient": r.initial_gradient_norm,
        "gradient_ratio": r.gradient_ratio,
        "conformal_energy": conformal,
        "area_increases": r.area_increases.len(),
        "flips": r.flips,
        "opened_boundary_triangles": r.opened_triangles,
        "removed_flat_vertices": r.removed_vertices,
        "levels": r.levels.iter().map(|l| json!({
            "level": l.level,
            "vertices": l.vertices,
            "faces": l.faces,
            "iterations": l.iterations,
            "flips": l.flips,
            "area": l.area,
            "gradient_ratio": l.gradient_ratio,
            "converged": l.converged,
            "seconds": l.seconds,
        })).collect::<Vec<_>>(),
        "min_angle_degrees": geometry::min_angle(mesh, &r.positions).map(f64::to_degrees),
        "non_delaunay_edges": geometry::non_delaunay_edges(mesh, &r.positions, geometry::NON_DELAUNAY_TOLERANCE).len(),
        "separate_discs_area": (!mesh.is_closed()).then(|| separate_discs(mesh, &r.positions).1),
        "conventions": {
            "area_gradient": "∇area at a vertex (Polthier eq. 3.3/3.8), the integrated mean curvature vector of Def. 46; it scales like length",
            "conformal_energy": "E_D(F_i) − area(M_{i+1}) of the last Pinkall–Polthier step (Def. 53), ≥ 0 by Cor. 54",
            "volume": "oriented volume of the cone over the reference point, (1/6) Σ_T ⟨p − c, (q − c) × (r − c)⟩ (Polthier §3.2); the enclosed volume of a closed surface",
            "lagrange_multiplier": "λ = ⟨P∇area, P∇vol⟩ / |P∇vol|² (Polthier eq. 3.3, 3.5; P the admissible projection), so ∇area = λ ∇vol at a critical point; λ = 2/R on a round sphere of radius R (= 2H)",
            "mean_curvature": "H = λ/2, the mean of the principal curvatures: 1/R on a round sphere of radius R, positive where the surface bulges towards its outward (face-orientation) normal",
            "max_area_gradient": "for a volume-constrained problem, max over vertices of |P(∇area − λ∇vol)|",
            "non_delaunay_edges": "interior edges whose two opposite angles sum to more than π + 1e-3 rad (a negative cotan weight, eq. 2.7): 0 on a Delaunay mesh",
            "separate_discs_area": "Σ_k |a_k| over the boundary loops, a_k = ½ Σ p × q the vector area of loop k: the least area of one disc per loop (equal for flat discs); an area at it means the surface pinched into such discs (the Goldschmidt solution)",
            "opened_boundary_triangles": "boundary triangles removed because their interior vertex had been pressed onto their boundary edge (angle there ≥ 175°); that vertex now lies on the boundary polygon, on the edge's chord under the edge's boundary condition (fixed between two fixed vertices)",
            "removed_flat_vertices": "interior vertices of valence three (volume-constrained runs) whose triangles had stayed flattened onto a line (smallest angle below 0.1°) through four flip rounds, each star replaced by the triangle of its three neighbours; the vertex stays in the output meshes, on no triangle",
        },
        "outputs": {
            "surface": formats.iter().map(|f| format!("surface.{}", f.extension())).collect::<Vec<_>>(),
            "picture": "surface.png",
            "plot": "convergence.png",
        },
        "history": history,
        "timings": {
            "setup": t_setup,
            "solve": t_solve,
            "pinkall_polthier": r.pinkall_polthier_seconds,
            "newton": r.newton_seconds,
            "output": t_output,
        },
        "plateau_version": env!("CARGO_PKG_VERSION"),
    })
}

/// Progress and summary on stderr: a live line on a terminal, nothing but the summary otherwise
/// or with `--quiet`, one JSON object per iteration with `--log-json`.
struct Logger {
    quiet: bool,
    json: bool,
    tty: bool,
    start: Instant,
}

impl Logger {
    fn new(quiet: bool, json: bool) -> Self {
        use std::io::IsTerminal;
        Logger {
            quiet,
            json,
            tty: std::io::stderr().is_terminal(),
            start: Instant::now(),
        }
    }

    fn start(&self, name: &str, mesh: &SurfaceMesh) {
        if !self.quiet && self.tty {
            eprintln!(
                "solving {name}: {} vertices, {} faces",
                mesh.n_vertices(),
                mesh.n_faces()
            );
        }
    }

    /// One iteration: a JSON line with `--log-json`, else a live line on a terminal.
    fn iteration(&self, h: &IterationRecord) {
        if self.json {
            let line = json!({
                "iteration": h.iteration,
                "phase": phase_name(h.phase),
                "area": h.area,
                "gradient_norm": h.gradient_norm,
                "gradient_ratio": h.gradient_ratio,
                "conformal_energy": h.conformal_energy,
                "step": h.step,
                "elapsed": self.start.elapsed().as_secs_f64(),
            });
            eprintln!("{line}");
        } else if !self.quiet && self.tty {
            eprint!(
                "\r\x1b[2K  iteration {:>4}  {:<16} area {:.12}  |∇area| ratio {:.3e}  {:.1} s",
                h.iteration,
                phase_name(h.phase),
                h.area,
                h.gradient_ratio,
                self.start.elapsed().as_secs_f64()
            );
        }
    }

    /// Ends the live line.
    fn finish_progress(&self) {
        if !self.json && !self.quiet && self.tty {
            eprintln!();
        }
    }

    /// The closing lines; `constrained` for a volume-constrained run.
    /// The closing lines on stderr. `resumable`: whether `--resume` can continue this run (the
    /// Pinkall–Polthier and Newton methods on one level, without a volume constraint).
    fn summary(
        &self,
        r: &MinimalResult,
        out: &Path,
        reference: Option<f64>,
        constrained: bool,
        resumable: bool,
    ) {
        let status = if r.converged {
            "converged".to_string()
        } else {
            let why = match r.stop {
                minimal::StopReason::MaxIterations => "the iteration limit was reached",
                minimal::StopReason::LineSearchFailed => {
                    "the line search found no further decrease"
                }
                minimal::StopReason::Interrupted => "interrupted",
                minimal::StopReason::Indefinite => {
                    "Newton's system stayed indefinite at every damping: a triangle has collapsed"
                }
                minimal::StopReason::BoundaryCollapse => {
                    "boundary triangles kept collapsing onto their boundary edges after three \
                     rounds of opening them"
                }
                minimal::StopReason::Stalled => {
                    "Newton's method stalled: 200 iterations without halving the gradient, \
                     typically a degenerating triangle (see the smallest angle); edge flips \
                     (`delaunay_flips`) may help"
                }
                _ => "the solver stopped",
            };
            let (verb, of) = if r.gradient_ratio < 1.0 {
                ("fell only to", "of")
            } else {
                ("grew to", "times")
            };
            format!(
                "NOT converged ({why}): the area gradient {verb} {:.3e} {of} its initial size",
                r.gradient_ratio
            )
        };
        let reference = reference
            .map(|a| format!(" (smooth catenoid {a:.10})"))
            .unwrap_or_default();
        eprintln!(
            "{status} after {} iterations in {:.2} s: area {:.12}{reference}, gradient ratio {:.2e}; wrote {}",
            r.iterations,
            self.start.elapsed().as_secs_f64(),
            r.final_area,
            r.gradient_ratio,
            out.display()
        );
        if r.opened_triangles > 0 {
            eprintln!(
                "note: opened {} boundary triangle(s) whose interior vertex had been pressed onto \
                 the boundary edge; each such vertex now lies on the boundary polygon, on the \
                 edge's chord",
                r.opened_triangles
            );
        }
        if r.removed_vertices > 0 {
            eprintln!(
                "note: removed {} interior vertex(es) of valence three whose triangles had \
                 flattened onto a line, each star replaced by the triangle of its three \
                 neighbours; the vertices stay in the output, on no triangle",
                r.removed_vertices
            );
        }
        // Resuming an indefinite system or a stalled Newton would end the same way.
        if !r.converged
            && !matches!(
                r.stop,
                minimal::StopReason::Indefinite | minimal::StopReason::Stalled
            )
        {
            if resumable {
                eprintln!("continue with: plateau solve … --resume {}", out.display());
            } else if r.stop == minimal::StopReason::MaxIterations {
                eprintln!(
                    "continue with: a larger --max-iterations (or [solver] max_iterations); \
                     --resume works with the pinkall-polthier and newton methods on one level \
                     without a volume constraint"
                );
            }
        }
        // One disc per boundary loop has at least Σ|a_k| of area (a_k the loop's vector area,
        // equality for flat discs): a run that ended there has pinched into them, whatever
        // stopped it.
        let (loops, discs) = separate_discs(&r.mesh, &r.positions);
        let pinched = !r.converged
            && !constrained
            && loops >= 2
            && (r.final_area - discs).abs() <= GOLDSCHMIDT_GAP * discs;
        if pinched {
            eprintln!(
                "hint: the surface has pinched into one disc per boundary loop: its area {:.9} \
                 is within {:.1e} of {discs:.9}, the least area of such discs (Σ|a_k|, a_k the \
                 vector area of loop k). The boundary spans no minimal surface of the initial \
                 surface's topology; the least area is that of the separate discs (the \
                 Goldschmidt solution; two coaxial unit circles more than 1.3255 apart span no \
                 catenoid)",
                r.final_area,
                (r.final_area - discs) / discs
            );
        }
        if let Some(angle) = geometry::min_angle(&r.mesh, &r.positions) {
            // (An indefinite Newton system already says that a triangle collapsed.)
            if !r.converged
                && !pinched
                && r.stop != minimal::StopReason::Indefinite
                && r.gradient_ratio > 1.0
                && angle < NEAR_DEGENERATE_ANGLE
            {
                if constrained {
                    eprintln!(
                        "hint: the area gradient grew while a triangle collapsed: the surface \
                         may be pinching off, and there may be no surface of the initial \
                         surface's topology with this boundary and volume"
                    );
                } else {
                    eprintln!(
                        "hint: the area gradient grew while a triangle collapsed: the surface \
                         may be pinching off, and the boundary may span no minimal surface of \
                         the initial surface's topology (two coaxial unit circles more than \
                         1.3255 apart span no catenoid)"
                    );
                }
            }
            if angle < NEAR_DEGENERATE_ANGLE {
                let degrees = angle.to_degrees();
                let shown = if degrees >= 1e-3 {
                    format!("{degrees:.4}")
                } else {
                    format!("{degrees:.1e}")
                };
                eprintln!(
                    "warning: the smallest triangle angle is {shown}°: the surface has a \
                     near-degenerate triangle"
                );
            }
        }
    }
}
