#!/usr/bin/env python3
"""Alternating cold runs of two or more `plateau` binaries on one problem.

    python3 benches/ab_solve.py PROBLEM.toml ROUNDS BINARY_A BINARY_B [BINARY_C ...]

Each round runs every binary once (`plateau solve PROBLEM -o DIR -q`), in an order that rotates
and reverses from round to round, after IDLE seconds of sleep (default 2.5: on the benchmark VM
a run starts cold after that, see `results/2026-12-24-allocator-cold.md`). Prints, per binary,
the median and minimum of `timings.solve` from `report.json`, the pairs won against the first
binary, and every run; with `--json`, one JSON object instead.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problem")
    ap.add_argument("rounds", type=int)
    ap.add_argument("binaries", nargs="+")
    ap.add_argument("--idle", type=float, default=2.5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if len(a.binaries) < 2:
        ap.error("give at least two binaries")
    runs: dict[str, list[float]] = {b: [] for b in a.binaries}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        for i in range(a.rounds):
            k = i % len(a.binaries)
            order = a.binaries[k:] + a.binaries[:k]
            if (i // len(a.binaries)) % 2:
                order.reverse()
            for b in order:
                time.sleep(a.idle)
                r = subprocess.run(
                    [b, "solve", a.problem, "-o", str(out), "-q"],
                    capture_output=True,
                    text=True,
                )
                if r.returncode != 0:
                    print(f"{b} failed ({r.returncode}):\n{r.stderr}", file=sys.stderr)
                    return 1
                report = json.loads((out / "report.json").read_text())
                runs[b].append(report["timings"]["solve"])
    first = runs[a.binaries[0]]
    summary = {
        b: {
            "median_ms": 1e3 * statistics.median(t),
            "min_ms": 1e3 * min(t),
            "won_against_first": sum(1 for x, y in zip(first, t) if y < x),
            "runs_ms": [1e3 * x for x in t],
        }
        for b, t in runs.items()
    }
    if a.json:
        print(json.dumps({"problem": a.problem, "rounds": a.rounds, "binaries": summary}))
        return 0
    for b, s in summary.items():
        won = "" if b == a.binaries[0] else f", won {s['won_against_first']} / {a.rounds}"
        print(
            f"{b}: median {s['median_ms']:.1f} ms, min {s['min_ms']:.1f}{won}; "
            + " ".join(f"{x:.0f}" for x in s["runs_ms"])
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
