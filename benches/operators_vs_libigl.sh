#!/usr/bin/env bash
# Times igl.cotmatrix and igl.massmatrix on the benchmark tori of crates/plateau/benches/operators.rs
# (same generator and seed, written as OBJ by the export_operators example), in one run.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/target/bench-venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" >/dev/null 2>&1 || { echo "skipped: python3 -m venv failed (is python3-venv installed?)"; exit 0; }
fi
if ! "$venv/bin/python" -c "import igl, numpy, scipy" >/dev/null 2>&1; then
  "$venv/bin/pip" install -q libigl numpy scipy >/dev/null 2>&1 || { echo "skipped: pip could not install libigl numpy scipy"; exit 0; }
fi
meshes="$root/target/bench-meshes"
(cd "$root" && cargo run -q --release -p plateau --example export_operators -- --bench "$meshes") >/dev/null || exit 1
"$venv/bin/python" - "$meshes" <<'PY'
import statistics, sys, time
from pathlib import Path
import igl, numpy as np

def read_obj(path):
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line[0] == "v":
                v.append(line[2:].split())
            elif line[0] == "f":
                f.append(line[2:].split())
    return np.array(v, dtype=np.float64), np.array(f, dtype=np.int64) - 1

def median_time(fn, reps):
    ts = []
    for _ in range(reps):
        t = time.perf_counter(); fn(); ts.append(time.perf_counter() - t)
    return statistics.median(ts)

d = Path(sys.argv[1])
print(f"libigl {getattr(igl, '__version__', '?')}; medians in seconds")
print("mesh, |V|, cotmatrix, massmatrix(BARYCENTRIC), massmatrix(VORONOI), cotmatrix+massmatrix(BARYCENTRIC)")
for label in ["10k", "100k", "1M"]:
    V, F = read_obj(d / f"bench_{label}.obj")
    reps = 5 if len(V) > 500_000 else 11
    c = median_time(lambda: igl.cotmatrix(V, F), reps)
    mb = median_time(lambda: igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_BARYCENTRIC), reps)
    mv = median_time(lambda: igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI), reps)
    both = median_time(lambda: (igl.cotmatrix(V, F), igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_BARYCENTRIC)), reps)
    print(f"{label}, {len(V)}, {c:.4g}, {mb:.4g}, {mv:.4g}, {both:.4g}")
PY
