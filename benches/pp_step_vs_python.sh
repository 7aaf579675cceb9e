#!/usr/bin/env bash
# One Pinkall–Polthier step: plateau (example `pp_step`) vs a plain Python implementation
# (benches/pp_step_python.py: libigl cotmatrix + scikit-sparse CHOLMOD + numpy) on the same
# catenoid-problem cylinder, in one run. Idempotent: makes the venv and installs the Python peers
# if missing (CHOLMOD needs Debian's libsuitesparse-dev, installed here if missing).
#
# Usage: benches/pp_step_vs_python.sh [MxN ...]   (default 632x157: 99,856 vertices)
#   REPS=5 (timed steps per variant and round), ROUNDS=3 (alternations of plateau and Python),
#   OUT=benches/results/<date>-pp-step.md
set -euo pipefail
cd "$(dirname "$0")/.."
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(632x157)
REPS=${REPS:-5}
ROUNDS=${ROUNDS:-3}
OUT=${OUT:-benches/results/$(date -u +%F)-pp-step.md}
VENV=target/bench-venv
WORK=target/bench-data/pp-step
mkdir -p "$WORK"

if [ ! -e /usr/include/suitesparse/cholmod.h ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libsuitesparse-dev libopenblas-dev >/dev/null
fi
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
if ! "$VENV/bin/python" -c "import igl, numpy, scipy, sksparse.cholmod" >/dev/null 2>&1; then
  "$VENV/bin/pip" install -q numpy scipy libigl
  "$VENV/bin/pip" install -q scikit-sparse==0.4.16
fi
cargo build -q --release -p plateau-cli
cargo build -q --release -p plateau --example pp_step
PLATEAU=target/release/plateau
STEP=target/release/examples/pp_step

tmp=$(mktemp)
{
  echo "# One Pinkall–Polthier step: plateau vs plain Python (libigl + CHOLMOD) — $(date -u +%F)"
  echo
  echo "Written by \`benches/pp_step_vs_python.sh ${SIZES[*]}\` (REPS=$REPS, ROUNDS=$ROUNDS)."
  echo
  echo "- Machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(free -h | awk '/Mem:/{print $2}') RAM; load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "- Commit: \`$(git rev-parse --short HEAD)\`$(git diff --quiet HEAD -- crates || echo ' (with uncommitted changes under crates/)')"
  echo "- BLAS behind CHOLMOD: $(readlink -f /etc/alternatives/libblas.so.3-x86_64-linux-gnu 2>/dev/null || echo '?'); OPENBLAS_NUM_THREADS=$(nproc) or 1; plateau: faer Par::Seq, with the reduced system split across a separator into two halves on two threads (default) or factored whole on one (PP_STEP_SPLIT_MIN=never)"
  echo
  : > "$WORK/runs.jsonl"
  for s in "${SIZES[@]}"; do
    m=${s%x*}; n=${s#*x}
    mesh="$WORK/cylinder-$s.obj"
    [ -f "$mesh" ] || "$PLATEAU" generate cylinder --m "$m" --n "$n" -o "$mesh" 2>/dev/null
    # ROUNDS alternations of the two, so that a change of machine load hits both alike
    for _ in $(seq "$ROUNDS"); do
      # plateau as `plateau solve` runs (both cores), then on one; the peer with BLAS on every
      # core (its best on this machine), then on one.
      "$STEP" "$mesh" 3 "$REPS" >> "$WORK/runs.jsonl"
      PP_STEP_SPLIT_MIN=never "$STEP" "$mesh" 3 "$REPS" >> "$WORK/runs.jsonl"
      OPENBLAS_NUM_THREADS=$(nproc) "$VENV/bin/python" benches/pp_step_python.py "$mesh" 3 "$REPS" >> "$WORK/runs.jsonl"
      OPENBLAS_NUM_THREADS=1 "$VENV/bin/python" benches/pp_step_python.py "$mesh" 3 "$REPS" >> "$WORK/runs.jsonl"
    done
  done
  "$VENV/bin/python" - "$WORK/runs.jsonl" <<'PY'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
rounds = list(zip(runs[0::4], runs[1::4], runs[2::4], runs[3::4]))
med = statistics.median
print("Per size: medians over the rounds of each round's median step time; the ratios are medians of the per-round ratios.")
print()
def table(title, mine, peer):
    print(title)
    print()
    print("| \\|V\\| | rounds | plateau step | Python step, analysis reused (assemble / factor / solve) | Python step, full factorisation | Python/plateau (reused) | Python/plateau (full) | per-round ratios (reused) | max relative area difference after 3 steps |")
    print("|---|---|---|---|---|---|---|---|---|")
    for nv in dict.fromkeys(r[0]["vertices"] for r in rounds):
        ps = [(r[mine], r[peer]) for r in rounds if r[0]["vertices"] == nv]
        assert all(q["vertices"] == nv for _, q in ps)
        da = max(abs(float(a) - float(b)) / float(b) for p, q in ps for a, b in zip(p["areas"], q["areas"]))
        pl = med(p["step_s"] for p, _ in ps)
        ms = lambda k: med(q[k] for _, q in ps) * 1e3
        rr = [q["reuse_step_s"] / p["step_s"] for p, q in ps]
        rf = [q["full_step_s"] / p["step_s"] for p, q in ps]
        print(f"| {nv} | {len(ps)} | {pl*1e3:.1f} ms | {ms('reuse_step_s'):.0f} ms ({ms('reuse_assemble_s'):.0f} / {ms('reuse_factor_s'):.0f} / {ms('reuse_solve_s'):.0f}) | "
              f"{ms('full_step_s'):.0f} ms | {med(rr):.1f}× | {med(rf):.1f}× | {', '.join(f'{r:.1f}' for r in rr)} | {da:.1e} |")
    print()
table("Both on both cores (plateau's split solve; OpenBLAS threads = cores):", 0, 2)
table("plateau on both cores against the peer on one (OPENBLAS_NUM_THREADS=1):", 0, 3)
table("Both on one core (plateau PP_STEP_SPLIT_MIN=never; OPENBLAS_NUM_THREADS=1):", 1, 3)
print("Raw:")
print()
print("```")
for r in runs:
    print(json.dumps(r))
print("```")
PY
  echo
  echo "- Load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$tmp"
mv "$tmp" "$OUT"
echo "wrote $OUT"
