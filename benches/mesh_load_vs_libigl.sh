#!/usr/bin/env bash
# Reading a ~1M-vertex binary PLY and building its connectivity: plateau against libigl's Python
# bindings, in one run on this machine. Writes benches/results/<date>-mesh-load.md.
#
#   bash benches/mesh_load_vs_libigl.sh
#
# The peer is installed here, never in the build: a venv under target/bench-venv (reused when
# present) gets `pip install libigl numpy`. The PLY files (target/bench-data/) are written by the
# criterion bench itself, which then times plateau; libigl reads the same files afterwards.
#
# Environment: PYTHON (interpreter for the venv, default python3), RESULTS (output path),
# LIBIGL_REPS (repetitions, default 10).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"
venv="$target/bench-venv"
data="$target/bench-data"
results="${RESULTS:-$root/benches/results/$(date +%F)-mesh-load.md}"
reps="${LIBIGL_REPS:-10}"
mkdir -p "$data" "$(dirname "$results")"

# The peer, in its own venv.
if [ ! -x "$venv/bin/python" ]; then
    "${PYTHON:-python3}" -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import igl, numpy" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --upgrade pip
    "$venv/bin/python" -m pip install --quiet libigl numpy
fi
# Some machines set these for old OpenBLAS builds; they only slow a current numpy.
unset OPENBLAS_CORETYPE OPENBLAS_L2_SIZE

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"

# plateau: the bench writes the files, then times read, from_triangles and load.
ply="$data/torus.ply"
rm -rf "$target/criterion/load_ply"
PLATEAU_BENCH_PLY="$ply" cargo bench -p plateau --bench load_ply 2>&1 | tee "$data/criterion.log"

load_between="$(cut -d' ' -f1-3 /proc/loadavg)"

# libigl on the same files (the ~100k one is written beside the 1M one).
"$venv/bin/python" "$root/benches/libigl_load.py" --reps "$reps" --json "$data/libigl.json" \
    "$data/torus-316x316.ply" "$ply"

load_after="$(cut -d' ' -f1-3 /proc/loadavg)"

commit="$(git rev-parse --short=12 HEAD)"
if ! git diff --quiet HEAD -- crates Cargo.toml Cargo.lock benches/*.sh benches/*.py; then
    commit="$commit (with uncommitted changes)"
fi
cpu="$(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
ram="$(awk '/^MemTotal/ { printf "%.1f GiB", $2 / 1048576 }' /proc/meminfo)"

"$venv/bin/python" - "$data/machine.json" <<EOF
import json, sys
json.dump({
    "date": "$(date -u '+%Y-%m-%d %H:%M UTC')",
    "commit": "$commit",
    "cpu": "$cpu",
    "nproc": "$(nproc)",
    "ram": "$ram",
    "kernel": "$(uname -sr)",
    "rustc": "$(rustc --version)",
    "load_before": "$load_before",
    "load_between": "$load_between",
    "load_after": "$load_after",
    "command": "bash benches/mesh_load_vs_libigl.sh",
}, open(sys.argv[1], "w"))
EOF

"$venv/bin/python" "$root/benches/mesh_load_report.py" \
    "$target/criterion/load_ply" "$data/libigl.json" "$data/machine.json" "$results"
echo "wrote $results"
