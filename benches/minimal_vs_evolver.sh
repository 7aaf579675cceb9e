#!/usr/bin/env bash
# plateau vs Surface Evolver 2.70 (Debian evolver-nox) on the catenoid problem, same initial
# cylinder mesh, in one run. Idempotent: installs evolver-nox (and the venv with numpy) if missing.
#
# Usage: benches/minimal_vs_evolver.sh [SIZE ...]
#   SIZE = MxN (vertices per circle x rows of quads, M·(N+1) vertices), optionally :RUNS.
#   Default: 200x49 448x111 896x223:1  (10,000, 50,176 and 200,704 vertices).
#   REPS=3 (runs per size), OUT=benches/results/<date>-evolver.md, PLATEAU=path to a built binary.
set -euo pipefail
cd "$(dirname "$0")/.."
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(200x49 448x111 896x223:1)
REPS=${REPS:-3}
OUT=${OUT:-benches/results/$(date -u +%F)-evolver.md}
VENV=target/bench-venv
WORK=target/bench-data/evolver

if ! command -v evolver >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq evolver-nox >/dev/null
fi
if ! "$VENV/bin/python" -c "import numpy" >/dev/null 2>&1; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q numpy
fi
if [ -z "${PLATEAU:-}" ]; then
  cargo build -q --release -p plateau-cli
  PLATEAU=target/release/plateau
fi

tmp=$(mktemp)
{
  echo "# plateau vs Surface Evolver on the catenoid problem — $(date -u +%F)"
  echo
  echo "Written by \`benches/minimal_vs_evolver.sh ${SIZES[*]}\` (REPS=$REPS)."
  echo
  echo "- Machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(free -h | awk '/Mem:/{print $2}') RAM; load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "- Commit: \`$(git rev-parse --short HEAD)\`$(git diff --quiet HEAD -- crates || echo ' (with uncommitted changes under crates/)')"
  echo "- Evolver: $(evolver -V 2>/dev/null | head -1) ($(readlink -f "$(command -v evolver)"))"
  echo "- plateau: \`$PLATEAU\` ($("$PLATEAU" --version)), method \`${PLATEAU_METHOD:-newton}\`"
  echo
  "$VENV/bin/python" benches/minimal_vs_evolver.py "$PLATEAU" "$WORK" "$REPS" "${SIZES[@]}"
  echo
  echo "- Load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$tmp"
mv "$tmp" "$OUT"
echo "wrote $OUT"
