#!/usr/bin/env python3
"""Flip-heavy Plateau problems in bulk: one or more plateau binaries on variants of the helicoid
and Enneper examples, run problem by problem in turn (so that the machine's drift falls on all of
them alike), one line per run and a summary per binary.

On these problems Newton's method runs with Delaunay edge flips, and the path of flips changes with
any change of rounding: one mesh says little, so a change to the solver is judged on many. The
iteration and flip counts, the smallest angle and the area are deterministic; the times are not.

Usage:
  python3 benches/flip_heavy_sweep.py [--set small|refined|all] [--plateau BIN[:K=V,...]] ...
      [--out FILE]

  --set small    105 helicoids (nt 12..40 step 2 x ns 4..10), one level          (~5 s)
  --set refined  the same refined once (levels = 1)                              (~20 s)
  --set all      (default) 21 helicoids and 17 Enneper disks refined twice,
                 plus the examples and Enneper at levels = 3                     (~2 min)
  --set scan     42 Enneper disks (R 0.6..0.95 x rings 5..10) and 120 helicoids (odd nt 13..41
                 x ns 4..11), refined once; in two of them (h-39-4-l1, h-41-4-l1) interior
                 vertices are pressed onto boundary edges: an error until 2026-12-20, then
                 "not converged" (Newton's system indefinite at every damping), since
                 2026-12-20 converged after opening those triangles                (~1 min)
  --plateau      a binary, optionally with environment variables for its runs and, written
                 @key=value, keys added to the [refinement] table of its problems (e.g.
                 BIN:@delaunay_at_convergence=true; the examples are run as they are); repeat to
                 compare (default: target/release/plateau, built if missing).
  --out          also write the per-run lines there (tab-separated).
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "problems"
HELICOID_PARAMS = "ns = 8, nt = 32"
ENNEPER_PARAMS = ("rings = 8, radius = 0.8", "R = 0.8 }")


def helicoid(nt, ns, levels):
    src = (EXAMPLES / "helicoid.toml").read_text()
    assert HELICOID_PARAMS in src, "helicoid.toml changed: update HELICOID_PARAMS"
    src = src.replace(HELICOID_PARAMS, f"ns = {ns}, nt = {nt}")
    return src + f"\n[refinement]\nlevels = {levels}\n"


def enneper(radius, rings, levels):
    src = (EXAMPLES / "enneper.toml").read_text()
    for p in ENNEPER_PARAMS:
        assert p in src, "enneper.toml changed: update ENNEPER_PARAMS"
    src = src.replace(ENNEPER_PARAMS[0], f"rings = {rings}, radius = {radius}")
    src = src.replace(ENNEPER_PARAMS[1], f"R = {radius} }}")
    return src + f"\n[refinement]\nlevels = {levels}\n"


def problems(which):
    if which == "scan":
        out = [
            (f"enn-{r}-{rings}-l1", enneper(r, rings, 1))
            for r in ("0.6", "0.65", "0.7", "0.75", "0.85", "0.9", "0.95")
            for rings in range(5, 11)
        ]
        out += [
            (f"h-{nt}-{ns}-l1", helicoid(nt, ns, 1))
            for nt in range(13, 42, 2)
            for ns in range(4, 12)
        ]
        return out
    small = [(f"h-{nt}-{ns}", nt, ns) for nt in range(12, 41, 2) for ns in range(4, 11)]
    if which == "small":
        return [(name, helicoid(nt, ns, 0)) for name, nt, ns in small]
    if which == "refined":
        return [(name + "-l1", helicoid(nt, ns, 1)) for name, nt, ns in small]
    out = []
    for nt in (26, 28, 30, 32, 34, 36, 38, 40):
        for ns in (6, 7, 8, 9) if nt in (28, 32, 36) else (6, 7, 9):
            out.append((f"hel-{nt}-{ns}", helicoid(nt, ns, 2)))
    for r in ("0.76", "0.78", "0.8", "0.82"):
        for rings in (7, 8):
            out.append((f"enn-{r}-{rings}", enneper(r, rings, 2)))
    for r in ("0.77", "0.79", "0.81"):
        for rings in (6, 7, 9):
            out.append((f"enn-{r}-{rings}", enneper(r, rings, 2)))
    out.append(("enn-0.8-8-l3", enneper("0.8", 8, 3)))
    for name in ("enneper", "helicoid", "skew-quadrilateral", "schwarz-d"):
        out.append((name, EXAMPLES / f"{name}.toml"))
    return out


def run(binary, env, problem, work):
    out = work / "out"
    r = subprocess.run(
        [binary, "solve", str(problem), "--out", str(out), "-q"],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        timeout=600,
    )
    report = out / "report.json"
    if not report.exists():
        return {"error": (r.stderr.strip().splitlines() or ["no report"])[-1]}
    j = json.loads(report.read_text())
    report.unlink()
    return {
        "iterations": j["iterations"],
        "converged": j["converged"],
        "flips": j["flips"],
        "opened": j.get("opened_boundary_triangles", 0),
        "min_angle_degrees": j["min_angle_degrees"],
        "area": j["area"],
        "solve_seconds": j["timings"]["solve"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--set", default="all", choices=["small", "refined", "all", "scan"])
    ap.add_argument("--plateau", action="append", default=[])
    ap.add_argument("--out")
    a = ap.parse_args()
    binaries = []
    for spec in a.plateau or [str(ROOT / "target" / "release" / "plateau")]:
        path, _, envs = spec.partition(":")
        items = [kv for kv in envs.split(",") if kv]
        env = dict(kv.split("=", 1) for kv in items if not kv.startswith("@"))
        extra = "".join(
            f"{k} = {v}\n" for k, v in (kv[1:].split("=", 1) for kv in items if kv.startswith("@"))
        )
        binaries.append((spec, str(pathlib.Path(path).resolve()), env, extra))
    if not a.plateau and not pathlib.Path(binaries[0][1]).exists():
        subprocess.run(["cargo", "build", "-q", "--release", "-p", "plateau-cli"], cwd=ROOT, check=True)
    results = {spec: {} for spec, _, _, _ in binaries}
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        for name, src in problems(a.set):
            for spec, path, env, extra in binaries:
                if isinstance(src, pathlib.Path):
                    problem = src  # an example as it is (it may name a mesh beside it)
                else:
                    problem = work / f"{name}.toml"
                    # The generated problems end with their [refinement] table.
                    problem.write_text(src + extra)
                r = run(path, env, problem, work)
                results[spec][name] = r
                if "error" in r:
                    line = f"{spec}\t{name}\terror\t{r['error']}"
                else:
                    line = (
                        f"{spec}\t{name}\t{r['iterations']}\t{r['converged']}\t{r['flips']}\t"
                        f"{r['min_angle_degrees']:.3f}\t{r['area']:.13f}\t{r['solve_seconds']:.3f}\t{r['opened']}"
                    )
                print(line, flush=True)
                lines.append(line)
    if a.out:
        header = "binary\tproblem\titerations\tconverged\tflips\tmin_angle_deg\tarea\tsolve_s\topened"
        pathlib.Path(a.out).write_text(header + "\n" + "\n".join(lines) + "\n")
    first = binaries[0][0]
    print(f"\nsummary ({len(results[first])} problems; area compared with {first}):")
    for spec, _, _, _ in binaries:
        rs = results[spec]
        ok = {k: v for k, v in rs.items() if "error" not in v}
        angles = [v["min_angle_degrees"] for v in ok.values()]
        base = results[first]
        common = [k for k in ok if "error" not in base[k]]
        lower = sum(ok[k]["area"] < base[k]["area"] - 1e-12 for k in common)
        higher = sum(ok[k]["area"] > base[k]["area"] + 1e-12 for k in common)
        print(
            f"  {spec}: errors {len(rs) - len(ok)}, not converged "
            f"{sum(not v['converged'] for v in ok.values())}, iterations "
            f"{sum(v['iterations'] for v in ok.values())}, flips {sum(v['flips'] for v in ok.values())}, "
            f"solve {sum(v['solve_seconds'] for v in ok.values()):.2f} s, smallest angle "
            f"min {min(angles):.3f}° median {statistics.median(angles):.1f}°, below 5° "
            f"{sum(x < 5 for x in angles)}, area lower {lower} / higher {higher}, runs that opened "
            f"boundary triangles {sum(v['opened'] > 0 for v in ok.values())}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
