//! Checkpoints, Ctrl-C and `--resume` for `plateau solve`.
//!
//! A checkpoint is what a finished run writes, written every N iterations: the surface in the
//! chosen formats and a `report.json` holding the history so far (`"state": "checkpoint"`). A
//! resumed run starts from the surface in the directory with the same problem, and keeps the
//! convergence test of the first run: the area gradient is measured against the *first* run's
//! initial gradient, so the tolerance and the Pinkall–Polthier → Newton switch are rescaled by
//! g₀ / g(resumed surface). Iteration numbers, `--max-iterations` and the history continue.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{bail, Context};
use plateau::geometry::{self, Positions};
use plateau::io::{self, Format, WriteOptions};
use plateau::mesh::SurfaceMesh;
use plateau::minimal::{
    self, IterationRecord, MinimalProblem, MinimalResult, MinimalSettings, Phase,
};
use serde_json::json;

/// What a resumed run continues from.
pub struct Resumed {
    /// Iterations done by the earlier run(s).
    pub iterations: usize,
    /// The first run's initial free area-gradient norm g₀ and area.
    pub initial_gradient_norm: f64,
    pub initial_area: f64,
    /// The earlier history, iteration numbers 1..=iterations.
    pub history: Vec<IterationRecord>,
    /// Where it came from.
    pub dir: PathBuf,
    /// Boundary triangles the earlier run(s) opened (see
    /// `plateau::minimal::boundary_collapse`): faces fewer than the problem's.
    pub opened_triangles: usize,
}

/// The problem description without the file path, which may be spelt differently on resume.
fn comparable(problem: &serde_json::Value) -> serde_json::Value {
    let mut p = problem.clone();
    if let Some(o) = p.as_object_mut() {
        o.remove("file");
    }
    p
}

fn record_from_json(h: &serde_json::Value, k: usize) -> anyhow::Result<IterationRecord> {
    let num = |key: &str| -> anyhow::Result<f64> {
        h[key]
            .as_f64()
            .with_context(|| format!("history entry {k}: `{key}` is missing or not a number"))
    };
    let phase = match h["phase"].as_str() {
        Some("pinkall-polthier") => Phase::PinkallPolthier,
        Some("newton") => Phase::Newton,
        Some("normal-newton") => Phase::NormalNewton,
        other => bail!("history entry {k}: unknown phase {other:?}"),
    };
    let area = num("area")?;
    let conformal_energy = h["conformal_energy"].as_f64();
    Ok(IterationRecord {
        iteration: h["iteration"]
            .as_u64()
            .with_context(|| format!("history entry {k}: `iteration` is missing"))?
            as usize,
        phase,
        area,
        dirichlet_energy: conformal_energy.map(|e| e + area),
        conformal_energy,
        gradient_norm: num("gradient_norm")?,
        gradient_ratio: num("gradient_ratio")?,
        step: num("step")?,
        min_angle: h["min_angle"].as_f64().unwrap_or(f64::NAN),
        damping: h["damping"].as_f64(),
    })
}

/// Reads DIR's report and surface, checks that they belong to `description`'s problem on
/// `mesh`, and returns the surface and the state to continue from.
pub fn load(
    dir: &Path,
    description: &serde_json::Value,
    mesh: &SurfaceMesh,
) -> anyhow::Result<(SurfaceMesh, Positions, Resumed)> {
    let report_path = dir.join("report.json");
    let text = std::fs::read_to_string(&report_path)
        .with_context(|| format!("cannot resume: cannot read {}", report_path.display()))?;
    let report: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("cannot resume: {} is not JSON", report_path.display()))?;
    if comparable(&report["problem"]) != comparable(description) {
        bail!(
            "cannot resume from {}: it was written for a different problem ({})",
            dir.display(),
            report["problem"]["name"]
        );
    }
    let iterations = report["iterations"]
        .as_u64()
        .with_context(|| format!("{}: `iterations` is missing", report_path.display()))?
        as usize;
    let g0 = report["initial_max_area_gradient"]
        .as_f64()
        .with_context(|| {
            format!(
                "{}: `initial_max_area_gradient` is missing",
                report_path.display()
            )
        })?;
    let a0 = report["initial_area"]
        .as_f64()
        .with_context(|| format!("{}: `initial_area` is missing", report_path.display()))?;
    let history = report["history"]
        .as_array()
        .with_context(|| format!("{}: `history` is missing", report_path.display()))?
        .iter()
        .enumerate()
        .map(|(k, h)| record_from_json(h, k))
        .collect::<anyhow::Result<Vec<_>>>()
        .with_context(|| format!("cannot resume from {}", report_path.display()))?;
    if history.len() != iterations {
        bail!(
            "{}: {} history entries for {iterations} iterations",
            report_path.display(),
            history.len()
        );
    }
    // Lossless formats first (binary PLY and the shortest round-trip decimals of the text ones).
    let surface = [Format::Ply, Format::Obj, Format::Off, Format::Jvx]
        .iter()
        .map(|f| dir.join(format!("surface.{}", f.extension())))
        .find(|p| p.is_file())
        .with_context(|| {
            format!(
                "cannot resume: no surface.ply/obj/off/jvx in {}",
                dir.display()
            )
        })?;
    let loaded = io::load(&surface, None).context("cannot resume")?;
    // Edge flips during the first run may have changed the triangles, never the vertices, the
    // face count or the boundary. Opening a collapsed boundary triangle removes one face and
    // puts its interior vertex on the boundary.
    let same_vertices = loaded.mesh.n_vertices() == mesh.n_vertices();
    let kept_boundary = same_vertices
        && mesh
            .vertices()
            .all(|v| !mesh.is_boundary_vertex(v) || loaded.mesh.is_boundary_vertex(v));
    let opened = if same_vertices {
        loaded
            .mesh
            .vertices()
            .filter(|&v| loaded.mesh.is_boundary_vertex(v) && !mesh.is_boundary_vertex(v))
            .count()
    } else {
        0
    };
    if !kept_boundary || loaded.mesh.n_faces() + opened != mesh.n_faces() {
        bail!(
            "cannot resume: {} does not have the vertices, faces and boundary of the problem's initial surface",
            surface.display()
        );
    }
    Ok((
        loaded.mesh,
        loaded.positions,
        Resumed {
            iterations,
            initial_gradient_norm: g0,
            initial_area: a0,
            history,
            dir: dir.to_path_buf(),
            opened_triangles: opened,
        },
    ))
}

impl Resumed {
    /// Settings that continue the first run's convergence test from the resumed surface.
    pub fn settings(&self, problem: &MinimalProblem, s: &MinimalSettings) -> MinimalSettings {
        let g = minimal::free_gradient_norm(
            &problem.conditions,
            &geometry::area_gradient(&problem.mesh, &problem.initial),
        );
        let scale = if g > 0.0 && self.initial_gradient_norm > 0.0 {
            self.initial_gradient_norm / g
        } else {
            1.0
        };
        MinimalSettings {
            max_iterations: s.max_iterations.saturating_sub(self.iterations),
            tolerance: s.tolerance * scale,
            switch_ratio: s.switch_ratio * scale,
            ..s.clone()
        }
    }

    /// A record of the resumed run as the continuation of the first: iteration number and
    /// gradient ratio counted from the first run.
    pub fn continue_record(&self, h: &IterationRecord) -> IterationRecord {
        let mut h = h.clone();
        h.iteration += self.iterations;
        if self.initial_gradient_norm > 0.0 {
            h.gradient_ratio = h.gradient_norm / self.initial_gradient_norm;
        }
        h
    }

    /// The resumed run's result as the continuation of the first.
    pub fn merge(&self, mut r: MinimalResult) -> MinimalResult {
        let mut history = self.history.clone();
        history.extend(r.history.iter().map(|h| self.continue_record(h)));
        r.history = history;
        r.iterations += self.iterations;
        r.opened_triangles += self.opened_triangles;
        r.initial_gradient_norm = self.initial_gradient_norm;
        r.initial_area = self.initial_area;
        if self.initial_gradient_norm > 0.0 {
            r.gradient_ratio = r.final_gradient_norm / self.initial_gradient_norm;
        }
        for a in &mut r.area_increases {
            a.iteration += self.iterations;
        }
        r
    }
}

/// Sets a flag on the first Ctrl-C; a second one ends the process at once (status 130).
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // Without a handler (an unusual environment) Ctrl-C simply ends the process.
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    flag
}

/// Writes a checkpoint every `every` iterations and stops the run on Ctrl-C.
pub struct Checkpointer<'a> {
    pub every: Option<usize>,
    pub out: &'a Path,
    pub formats: &'a [Format],
    pub description: &'a serde_json::Value,
    /// The problem's conditions, on the vertices of `mesh`.
    pub conditions: &'a [plateau::linalg::Condition],
    /// The problem's connectivity (the checkpointed one may have opened boundary triangles).
    pub mesh: &'a SurfaceMesh,
    pub resumed: Option<&'a Resumed>,
    /// g₀ of the whole run: the resumed one's, or read off the first record (norm / ratio).
    pub initial_gradient_norm: f64,
    pub initial_area: f64,
    pub interrupted: Arc<AtomicBool>,
    /// The history so far, in the numbering of the whole run.
    pub history: Vec<IterationRecord>,
    /// The first write error, which ends the run.
    pub error: Option<anyhow::Error>,
}

impl Checkpointer<'_> {
    /// Called after every iteration with the resumed run's own record.
    pub fn observe(
        &mut self,
        h: &IterationRecord,
        mesh: &SurfaceMesh,
        pos: &Positions,
    ) -> ControlFlow<()> {
        let h = match self.resumed {
            Some(r) => r.continue_record(h),
            None => {
                if self.history.is_empty() && h.gradient_ratio > 0.0 {
                    self.initial_gradient_norm = h.gradient_norm / h.gradient_ratio;
                }
                h.clone()
            }
        };
        let i = h.iteration;
        self.history.push(h);
        if let Some(n) = self.every {
            if i % n == 0 {
                if let Err(e) = self.write(mesh, pos) {
                    self.error = Some(e);
                    return ControlFlow::Break(());
                }
            }
        }
        if self.interrupted.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    fn write(&self, mesh: &SurfaceMesh, pos: &Positions) -> anyhow::Result<()> {
        std::fs::create_dir_all(self.out).with_context(|| {
            format!("cannot create the output directory {}", self.out.display())
        })?;
        for f in self.formats {
            let path = self.out.join(format!("surface.{}", f.extension()));
            io::save(&path, Some(*f), mesh, pos, WriteOptions::default())
                .context("cannot write the checkpoint surface")?;
        }
        let last = self.history.last();
        let grad = geometry::area_gradient(mesh, pos);
        let history: Vec<serde_json::Value> = self.history.iter().map(history_json).collect();
        let report = json!({
            "state": "checkpoint",
            "problem": self.description,
            "vertices": mesh.n_vertices(),
            "faces": mesh.n_faces(),
            "iterations": self.history.len(),
            "converged": false,
            "area": last.map(|h| h.area),
            "initial_area": self.initial_area,
            "max_area_gradient": minimal::free_gradient_norm(
                &minimal::boundary_collapse::conditions_after_opening(
                    self.mesh,
                    self.conditions,
                    mesh,
                    pos
                ),
                &grad
            ),
            "initial_max_area_gradient": self.initial_gradient_norm,
            "gradient_ratio": last.map(|h| h.gradient_ratio),
            "history": history,
            "plateau_version": env!("CARGO_PKG_VERSION"),
        });
        io::write_atomic(
            &self.out.join("report.json"),
            (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
        )
        .context("cannot write the checkpoint report.json")?;
        Ok(())
    }
}

/// One history entry as `report.json` stores it (the fields [`load`] reads back).
pub fn history_json(h: &IterationRecord) -> serde_json::Value {
    json!({
        "iteration": h.iteration,
        "phase": super::solve::phase_name(h.phase),
        "area": h.area,
        "gradient_norm": h.gradient_norm,
        "gradient_ratio": h.gradient_ratio,
        "conformal_energy": h.conformal_energy,
        "step": h.step,
    })
}
