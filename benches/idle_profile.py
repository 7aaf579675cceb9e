#!/usr/bin/env python3
"""Where a solve leaves a core idle: one `plateau solve` under `perf record -a -g -e
sched:sched_switch`, then the time each CPU sat idle after a plateau thread went to sleep, summed
by the user-space stack it slept in.

    python3 benches/idle_profile.py [PROBLEM.toml] [--plateau BIN] [--depth N] [--top K]

PROBLEM defaults to the Evolver benchmark's 10k catenoid (`target/bench-data/evolver/200x49`,
written by `minimal_vs_evolver.sh`); BIN to `target/release/plateau` (build it with
`RUSTFLAGS="-C force-frame-pointers=yes"` for whole stacks). Needs `perf` and permission for
system-wide tracepoints (root, or `kernel.perf_event_paranoid` ≤ -1). The window is the whole
process; a stack in `rayon_core::sleep` is a worker with nothing to steal (a sequential part of
the solve), one in `join_context` a worker waiting for the other half of a join, and anything
else (a lock, a page fault, a file read) is what to look at first.
"""

import argparse
import collections
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_PROBLEM = HERE.parent / "target/bench-data/evolver/200x49/problem.toml"
SWITCH = re.compile(
    r"\s*(\S+)\s+(\d+)\s+\[(\d+)\]\s+([\d.]+):\s+sched:sched_switch:.*prev_state=(\S+) ==> "
    r"next_comm=(\S+) next_pid=(\d+)"
)


def frames(lines: list[str], depth: int) -> tuple[str, ...]:
    """The first `depth` user-space frames of a perf callchain, without addresses and hashes."""
    out = []
    for line in lines:
        parts = line.strip().split(None, 1)
        if len(parts) < 2 or "kernel.kallsyms" in parts[1]:
            continue
        sym = re.sub(r"\+0x[0-9a-f]+", "", parts[1])
        sym = re.sub(r" \(.*\)$", "", sym)
        sym = re.sub(r"::h[0-9a-f]{16}", "", sym)
        out.append(sym[:100])
        if len(out) == depth:
            break
    return tuple(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problem", nargs="?", default=str(DEFAULT_PROBLEM))
    ap.add_argument("--plateau", default=str(HERE.parent / "target/release/plateau"))
    ap.add_argument("--depth", type=int, default=5)
    ap.add_argument("--top", type=int, default=12)
    a = ap.parse_args()
    for path in (a.problem, a.plateau):
        if not Path(path).exists():
            print(f"idle_profile: {path} does not exist", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "perf.data"
        time.sleep(2.5)  # start cold, as a single run does
        rec = subprocess.run(
            ["perf", "record", "-q", "-a", "-g", "-e", "sched:sched_switch", "-o", str(data),
             a.plateau, "solve", a.problem, "-o", str(Path(tmp) / "out"), "-q"],
            capture_output=True, text=True)
        if rec.returncode not in (0, 1) or not data.exists():
            print(f"idle_profile: perf record failed ({rec.returncode}): {rec.stderr.strip()}",
                  file=sys.stderr)
            return 2
        script = subprocess.run(["perf", "script", "-i", str(data)], capture_output=True,
                                text=True)
    if script.returncode != 0:
        print(f"idle_profile: perf script failed: {script.stderr.strip()}", file=sys.stderr)
        return 2
    comm = Path(a.plateau).name[:15]
    last: dict[int, dict] = {}
    idle: collections.Counter = collections.Counter()
    busy = collections.Counter()
    first = end = None
    for block in script.stdout.split("\n\n"):
        lines = block.strip().splitlines()
        m = SWITCH.match(lines[0]) if lines else None
        if not m:
            continue
        ev = dict(comm=m[1], cpu=int(m[3]), t=float(m[4]), state=m[5], next=m[6],
                  npid=int(m[7]), frames=frames(lines[1:], a.depth))
        if ev["comm"] == comm or ev["next"] == comm:
            first = ev["t"] if first is None else first
            end = ev["t"]
        prev = last.get(ev["cpu"])
        if prev is not None:
            span = ev["t"] - prev["t"]
            if prev["next"] == comm:
                busy[ev["cpu"]] += span
            elif prev["npid"] == 0 and prev["comm"] == comm:
                idle[(prev["state"],) + prev["frames"]] += span
        last[ev["cpu"]] = ev
    if first is None:
        print("idle_profile: no scheduler events of the solve were recorded", file=sys.stderr)
        return 2
    total_idle = sum(idle.values())
    print(f"process {1e3 * (end - first):.1f} ms; plateau threads on a CPU "
          f"{1e3 * sum(busy.values()):.1f} ms; a CPU idle after a plateau thread slept "
          f"{1e3 * total_idle:.1f} ms")
    for key, seconds in idle.most_common(a.top):
        print(f"{1e3 * seconds:8.2f} ms  ({key[0]})")
        for f in key[1:]:
            print(f"             {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
