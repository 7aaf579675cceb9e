#!/usr/bin/env python3
"""plateau vs Surface Evolver on the catenoid problem (two coaxial unit circles at z = ±0.5,
boundary fixed, initial surface the cylinder between them), from the same initial mesh.

For each size MxN (vertices per circle x rows of quads; the mesh has M·(N+1) vertices):
  1. `plateau generate cylinder --m M --n N` writes the initial mesh (OBJ); benches/obj_to_fe.py
     turns it into an Evolver datafile with the boundary vertices and edges fixed.
  2. plateau: `plateau solve` on a problem file whose initial surface is that mesh, run to the
     true discrete minimum (max free area gradient ≤ 1e-10 of its initial value), with
     `method = PLATEAU_METHOD` (default "newton").
  3. Evolver: `hessian_seek`, then `hessian` steps (normal motion, Evolver's default
     hessian_normal) with check_increase on, until a step lowers the area by less than 1e-15 of
     itself: Evolver's end point.
  4. Both final surfaces are re-measured here with one formula (numpy): area and the max norm of
     the area gradient over free vertices relative to the initial cylinder's, so the two
     programs' own reports are cross-checked.

  5. Evolver to the true minimum: from its end point, `hessian_normal off` and `hessian_seek`
     steps until the area stops decreasing or EVOLVER_FULL_CAP seconds of CPU (default 900; 0
     skips it); one run per size, CPU time to come within 1e-9 … 1e-12 of plateau's area.
  6. Evolver past its end point by conjugate gradients instead, until within 1e-12 of plateau's
     area, stalled, or EVOLVER_CG_CAP seconds of CPU (default 60), for meshes of at most
     EVOLVER_CG_MAX_V vertices (default 20000).

Times: wall time of the whole process (load, solve, write) and its CPU time (user + sys, from
wait4), plus each program's own solve time (plateau: wall clock of the solve; Evolver: its
`clock`, which is process CPU time). Medians over REPS runs.

Usage: minimal_vs_evolver.py PLATEAU_BIN WORKDIR REPS SIZE [SIZE ...]   (SIZE like 200x49 or
200x49:1 to force the number of runs for that size). Prints a markdown report on stdout.
"""
import json
import os
import re
import statistics
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CG_MAX_V = int(os.environ.get("EVOLVER_CG_MAX_V", "20000"))
CG_CAP = float(os.environ.get("EVOLVER_CG_CAP", "60"))
FULL_CAP = float(os.environ.get("EVOLVER_FULL_CAP", "900"))
# plateau's method: "newton" (normal and full Newton steps from the start, the fastest) or
# "pinkall-polthier" (Algorithm 55, then the Newton finish).
METHOD = os.environ.get("PLATEAU_METHOD", "newton")

PROBLEM = """# the catenoid problem of Problem::default_catenoid(), initial surface read from a file
name = "catenoid-{tag}"
[surface]
mesh = "{mesh}"
[[boundary]]
curve = {{ type = "circle", center = [0, 0, -0.5], normal = [0, 0, 1], radius = 1.0 }}
condition = "fixed"
[[boundary]]
curve = {{ type = "circle", center = [0, 0, 0.5], normal = [0, 0, 1], radius = 1.0 }}
condition = "fixed"
[solver]
method = "{method}"
max_iterations = 1000
tolerance = 1e-10
"""

EVOLVER_SCRIPT = """quiet on;
check_increase on;
ev_c0 := clock;
ev_a0 := total_area;
hessian_seek;
ev_steps := 1;
do {{ ev_prev := total_area; hessian; ev_steps += 1 }} while (ev_prev - total_area > 1e-15*total_area and ev_steps < {max_steps});
printf "EVRESULT %d %.17g %.17g %.6f %d\\n", ev_steps, ev_a0, total_area, clock - ev_c0, hessian_normal;
{dump}
quit 1;
"""

# Evolver to the true discrete minimum: after its end point, `hessian_normal off` and
# `hessian_seek` (Newton on all coordinates with a line search; plain `hessian` diverges there,
# the Hessian being singular along tangential motions) until a step lowers the area by less than
# 1e-15 of itself, or CAP seconds of CPU. Dumps the final vertices.
EVOLVER_FULL = """quiet on;
check_increase on;
ev_c0 := clock;
hessian_seek;
ev_steps := 1;
do {{ ev_prev := total_area; hessian; ev_steps += 1 }} while (ev_prev - total_area > 1e-15*total_area and ev_steps < 50);
printf "EVFULL 0 %.17g %.6f\\n", total_area, clock - ev_c0;
hessian_normal off;
ev_k := 0;
do {{ ev_prev := total_area; hessian_seek; ev_k += 1; printf "EVFULL %d %.17g %.6f\\n", ev_k, total_area, clock - ev_c0 }} while (ev_prev - total_area > 1e-15*total_area and ev_k < 30 and clock - ev_c0 < {cap});
{dump}
quit 1;
"""

# Evolver's other way past its Hessian end point: conjugate-gradient descent (`U`, `g`) on all vertex
# coordinates, with check_increase off (with it on the steps stall early), printing the area
# every 100 iterations, until it is within 1e-12 of plateau's minimum, stops improving for 1000
# iterations, or has used CAP seconds of CPU.
EVOLVER_CG = """quiet on;
check_increase on;
ev_c0 := clock;
hessian_seek; hessian; hessian; hessian;
printf "EVCG 0 %.17g %.6f\\n", total_area, clock - ev_c0;
check_increase off;
U;
ev_g := 0; ev_best := total_area; ev_stall := 0;
do {{ g 100; ev_g += 100; printf "EVCG %d %.17g %.6f\\n", ev_g, total_area, clock - ev_c0; if total_area < ev_best then {{ ev_best := total_area; ev_stall := 0 }} else ev_stall += 1 }} while (total_area > {target} and ev_stall < 10 and clock - ev_c0 < {cap});
quit 1;
"""

DUMP = """{{ foreach vertex vv do printf "%d %.17g %.17g %.17g\\n", vv.id, vv.x, vv.y, vv.z }} >>> "{path}";"""


def run(cmd, cwd=None):
    """Runs cmd; returns (stdout, stderr, wall seconds, child CPU seconds)."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    out, err = p.stdout.read(), p.stderr.read()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode not in (0, 1):
        sys.exit(f"{cmd[0]} failed ({p.returncode}):\n{err[-2000:]}\n{out[-2000:]}")
    return out, err, wall, ru.ru_utime + ru.ru_stime


def read_obj(path):
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                v.append(line.split()[1:4])
            elif line.startswith("f "):
                f.append([int(t.split("/")[0]) for t in line.split()[1:4]])
    return np.array(v, dtype=np.float64), np.array(f, dtype=np.int64) - 1


def area_and_gradient(V, F):
    """Area and per-vertex area gradient ∇_a A = ½ n̂ × (c − b) summed over faces (a, b, c)."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    cr = np.cross(b - a, c - a)
    dbl = np.linalg.norm(cr, axis=1)
    n = cr / dbl[:, None]
    G = np.zeros_like(V)
    for k, (p, q) in enumerate([(1, 2), (2, 0), (0, 1)]):
        np.add.at(G, F[:, k], 0.5 * np.cross(n, V[F[:, q]] - V[F[:, p]]))
    return 0.5 * dbl.sum(), G


def free_vertices(F, nv):
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    uniq, cnt = np.unique(e, axis=0, return_counts=True)
    free = np.ones(nv, dtype=bool)
    free[uniq[cnt == 1].ravel()] = False
    return free


def main():
    plateau, work, reps = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3])
    sizes = sys.argv[4:]
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for spec in sizes:
        size, _, r = spec.partition(":")
        m, n = (int(x) for x in size.split("x"))
        nrep = int(r) if r else reps
        tag = f"{m}x{n}"
        d = work / tag
        d.mkdir(exist_ok=True)
        mesh = d / "cylinder.obj"
        if not mesh.exists():
            run([plateau, "generate", "cylinder", "--m", str(m), "--n", str(n), "-o", str(mesh)])
        fe = d / "cylinder.fe"
        if not fe.exists():
            run([sys.executable, str(HERE / "obj_to_fe.py"), str(mesh), str(fe), "--fix-boundary"])
        (d / "problem.toml").write_text(PROBLEM.format(tag=tag, mesh="cylinder.obj", method=METHOD))
        V0, F = read_obj(mesh)
        free = free_vertices(F, len(V0))
        _, G0 = area_and_gradient(V0, F)
        g0 = np.linalg.norm(G0[free], axis=1).max()

        # The two programs alternate run by run, so that a change of the machine's speed during
        # the benchmark hits both alike.
        pl, ev = [], []
        for k in range(nrep):
            _, err, wall, cpu = run([plateau, "solve", str(d / "problem.toml"), "--out", str(d / "plateau"), "-q"])
            rep = json.loads((d / "plateau" / "report.json").read_text())
            pl.append(dict(wall=wall, cpu=cpu, solve=rep["timings"]["solve"], area=rep["area"],
                           ratio=rep["gradient_ratio"], iters=rep["iterations"],
                           phases=dict(Counter(h["phase"] for h in rep["history"])),
                           converged=rep["converged"]))
            print(f"  plateau {tag} run {k}: {pl[-1]}", file=sys.stderr)
            dump = d / "evolver-vertices.txt"
            script = d / "evolver.cmd"
            script.write_text(EVOLVER_SCRIPT.format(
                max_steps=50, dump=DUMP.format(path=dump) if k == nrep - 1 else ""))
            if dump.exists() and k == nrep - 1:
                dump.unlink()
            out, err, wall, cpu = run(["evolver", "-x", "-f", str(script), str(fe)])
            mt = re.search(r"EVRESULT (\d+) (\S+) (\S+) (\S+) (\d+)", out)
            if not mt:
                sys.exit(f"no EVRESULT from evolver:\n{out[-3000:]}\n{err[-2000:]}")
            # the datafile is the same surface: Evolver's initial area is the mesh's
            a0_np, _ = area_and_gradient(V0, F)
            if abs(float(mt[2]) - a0_np) > 1e-12 * a0_np:
                sys.exit(f"{fe}: Evolver's initial area {mt[2]} differs from the mesh's {a0_np:.17g}")
            ev.append(dict(wall=wall, cpu=cpu, solve=float(mt[4]), area=float(mt[3]), initial_area=float(mt[2]),
                           steps=int(mt[1]), hessian_normal=int(mt[5])))
            print(f"  evolver {tag} run {k}: {ev[-1]}", file=sys.stderr)
        Vp, _ = read_obj(d / "plateau" / "surface.obj")
        ap, Gp = area_and_gradient(Vp, F)
        rp = np.linalg.norm(Gp[free], axis=1).max() / g0

        Ve = np.loadtxt(d / "evolver-vertices.txt")
        order = np.argsort(Ve[:, 0])
        Ve = Ve[order, 1:]
        ae, Ge = area_and_gradient(Ve, F)
        re_ = np.linalg.norm(Ge[free], axis=1).max() / g0

        full = None
        if FULL_CAP > 0:
            dump = d / "evolver-full-vertices.txt"
            dump.unlink(missing_ok=True)
            script = d / "evolver-full.cmd"
            script.write_text(EVOLVER_FULL.format(cap=FULL_CAP, dump=DUMP.format(path=dump)))
            out, err, wall, cpu = run(["evolver", "-x", "-f", str(script), str(fe)])
            trace = [(int(a), float(b), float(c)) for a, b, c in re.findall(r"EVFULL (\d+) (\S+) (\S+)", out)]
            if not trace:
                sys.exit(f"no EVFULL from evolver:\n{out[-3000:]}\n{err[-2000:]}")
            first = lambda gap: next((t for _, a, t in trace if a - pl[-1]["area"] <= gap), None)
            Vf = np.loadtxt(dump)
            Vf = Vf[np.argsort(Vf[:, 0]), 1:]
            af, Gf = area_and_gradient(Vf, F)
            full = dict(seeks=trace[-1][0], area=trace[-1][1], final_gap=trace[-1][1] - pl[-1]["area"],
                        cpu=trace[-1][2], process_wall=wall, process_cpu=cpu, normal_end=trace[0][2],
                        t_1e9=first(1e-9), t_1e10=first(1e-10), t_1e11=first(1e-11), t_1e12=first(1e-12),
                        ratio=float(np.linalg.norm(Gf[free], axis=1).max() / g0), area_remeasured=float(af),
                        trace=trace)
            print(f"  evolver full {tag}: {full}", file=sys.stderr)

        cg = None
        if len(V0) <= CG_MAX_V:
            target = pl[-1]["area"] + 1e-12
            script = d / "evolver-cg.cmd"
            script.write_text(EVOLVER_CG.format(target=f"{target:.17g}", cap=CG_CAP))
            out, _, wall, cpu = run(["evolver", "-x", "-f", str(script), str(fe)])
            trace = [(int(a), float(b), float(c)) for a, b, c in re.findall(r"EVCG (\d+) (\S+) (\S+)", out)]
            first = lambda gap: next((t for _, a, t in trace if a - pl[-1]["area"] <= gap), None)
            cg = dict(iterations=trace[-1][0], final_gap=trace[-1][1] - pl[-1]["area"], cpu=trace[-1][2],
                      wall=wall, t_1e9=first(1e-9), t_1e10=first(1e-10), t_1e11=first(1e-11), t_1e12=first(1e-12))
            print(f"  evolver CG {tag}: {cg}", file=sys.stderr)

        med = lambda xs, key: statistics.median(x[key] for x in xs)
        rows.append(dict(tag=tag, nv=len(V0), reps=nrep, pl=pl, ev=ev,
                         pl_wall=med(pl, "wall"), pl_cpu=med(pl, "cpu"), pl_solve=med(pl, "solve"),
                         ev_wall=med(ev, "wall"), ev_cpu=med(ev, "cpu"), ev_solve=med(ev, "solve"),
                         pl_area=pl[-1]["area"], ev_area=ev[-1]["area"], ap=ap, ae=ae, rp=rp, re=re_,
                         pl_ratio=pl[-1]["ratio"], cg=cg, full=full,
                         pairs=[e["solve"] / q["solve"] for q, e in zip(pl, ev)]))

    print("| mesh (m×n) | \\|V\\| | runs | plateau solve (wall) | plateau process wall / CPU | plateau steps by phase | "
          "Evolver hessian CPU (`clock`) | Evolver process wall / CPU | Evolver steps | "
          "ratio Evolver/plateau (process wall) | ratio (process CPU) | ratio (solve) | per-run ratios (solve) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        p = r["pl"][-1]
        print(f"| {r['tag']} | {r['nv']} | {r['reps']} | {r['pl_solve']:.3f} s | {r['pl_wall']:.3f} / {r['pl_cpu']:.3f} s | "
              f"{' + '.join(f'{k} {v}' for k, v in p['phases'].items())} | {r['ev_solve']:.3f} s | {r['ev_wall']:.3f} / {r['ev_cpu']:.3f} s | "
              f"{r['ev'][-1]['steps']} | {r['ev_wall'] / r['pl_wall']:.2f} | {r['ev_cpu'] / r['pl_cpu']:.2f} | {r['ev_solve'] / r['pl_solve']:.2f} | "
              f"{', '.join(f'{x:.2f}' for x in r['pairs'])} |")
    print()
    print("| mesh | plateau area (report) | Evolver end area (its print) | Evolver − plateau | "
          "plateau gradient ratio (report / re-measured) | Evolver gradient ratio (re-measured) | "
          "areas re-measured: plateau, Evolver |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tag']} | {r['pl_area']:.15f} | {r['ev_area']:.15f} | {r['ev_area'] - r['pl_area']:.3e} | "
              f"{r['pl_ratio']:.2e} / {r['rp']:.2e} | {r['re']:.2e} | {r['ap']:.15f}, {r['ae']:.15f} |")
    print()
    print(f"Evolver to the true discrete minimum: after its end point, `hessian_normal off` and `hessian_seek` steps "
          f"until the area stops decreasing (cap {FULL_CAP:g} s of CPU); one run per size:")
    print()
    print("| mesh | full-Hessian seeks | Evolver CPU (`clock`) to within 1e-9 / 1e-10 / 1e-11 / 1e-12 of plateau's area | "
          "Evolver final area − plateau's (re-measured) | Evolver final gradient ratio (re-measured) | plateau solve (wall) | "
          "ratio Evolver/plateau to within 1e-12 |")
    print("|---|---|---|---|---|---|---|")
    fmt = lambda t: "never" if t is None else f"{t:.2f}"
    for r in rows:
        f = r["full"]
        if f:
            t12 = f["t_1e12"]
            speed = "—" if t12 is None else f"{t12 / r['pl_solve']:.2f}"
            print(f"| {r['tag']} | {f['seeks']} | {fmt(f['t_1e9'])} / {fmt(f['t_1e10'])} / {fmt(f['t_1e11'])} / {fmt(t12)} s | "
                  f"{f['final_gap']:.2e} ({f['area_remeasured'] - r['ap']:.2e}) | {f['ratio']:.2e} | {r['pl_solve']:.3f} s | "
                  f"{speed} |")
    print()
    print(f"Evolver past its end point: conjugate gradients (`U`, `g 100` at a time) after the Hessian steps, until within "
          f"1e-12 of plateau's area, 1000 iterations without progress, or {CG_CAP:g} s of CPU (sizes up to {CG_MAX_V} vertices):")
    print()
    print("| mesh | CG iterations | CPU s | final area − plateau's | CPU s to come within 1e-9 / 1e-10 / 1e-11 / 1e-12 of plateau's area | plateau solve (wall) |")
    print("|---|---|---|---|---|---|")
    fmt = lambda t: "never" if t is None else f"{t:.1f}"
    for r in rows:
        c = r["cg"]
        if c:
            print(f"| {r['tag']} | {c['iterations']} | {c['cpu']:.1f} | {c['final_gap']:.2e} | "
                  f"{fmt(c['t_1e9'])} / {fmt(c['t_1e10'])} / {fmt(c['t_1e11'])} / {fmt(c['t_1e12'])} | {r['pl_solve']:.3f} s |")
    print()
    print("Raw runs (JSON):")
    print()
    for r in rows:
        print(f"- {r['tag']}: plateau {json.dumps(r['pl'])}; Evolver {json.dumps(r['ev'])}; "
              f"Evolver full Hessian {json.dumps(r['full'])}; Evolver CG {json.dumps(r['cg'])}")


if __name__ == "__main__":
    main()
