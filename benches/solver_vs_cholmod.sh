#!/usr/bin/env bash
# plateau's sparse Cholesky vs CHOLMOD (scikit-sparse 0.4.16, Debian libsuitesparse-dev + OpenBLAS)
# on the same matrices, in one run. Usage: benches/solver_vs_cholmod.sh [NX ...] (default 100 316 1000)
# Needs: apt-get install -y libsuitesparse-dev libopenblas-dev time
set -euo pipefail
cd "$(dirname "$0")/.."
SIZES=("${@:-100 316 1000}")
SIZES=(${SIZES[@]})
VENV=target/bench-venv
DATA=target/bench-data
mkdir -p "$DATA"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q numpy scipy
  "$VENV/bin/pip" install -q scikit-sparse==0.4.16
fi
EXE=$(cargo bench -p plateau --bench solver_peer --no-run --message-format=json 2>/dev/null \
  | "$VENV/bin/python" -c 'import sys,json
for l in sys.stdin:
    m=json.loads(l)
    if m.get("reason")=="compiler-artifact" and m.get("executable") and m["target"]["name"]=="solver_peer": print(m["executable"])' | tail -1)

echo "## machine"
echo "date: $(date -u +%F)"; echo "nproc: $(nproc)"
lscpu | grep -E "Model name" | sed 's/  */ /g'
free -h | awk '/Mem:/{print "RAM: "$2}'
echo "commit: $(git rev-parse --short HEAD)"
EXT=$(find "$VENV" -name 'cholmod*.so' | head -1)
echo "## BLAS seen by CHOLMOD"
ldd "$EXT" | grep -E 'cholmod|blas|lapack' | sed 's/(0x.*//'
ldd /lib/x86_64-linux-gnu/libcholmod.so.3 | grep -E 'metis' | sed 's/(0x.*//'
ls -l /etc/alternatives/libblas.so.3* | sed 's/.*alternatives/alternatives/'

for nx in "${SIZES[@]}"; do
  f="$DATA/lap-$nx.csc"
  [ -f "$f" ] || "$EXE" export "$DATA" "$nx"
  reps=5; [ "$nx" -ge 1000 ] && reps=3
  echo "## nx=$nx"
  "$EXE" solve "$f" amd "$reps"
  "$EXE" solve "$f" nd "$reps"
  for th in 1 2; do
    for ord in metis amd; do
      OPENBLAS_NUM_THREADS=$th "$VENV/bin/python" benches/cholmod_peer.py "$f" "$ord" "$reps" \
        | sed "s/}$/, \"openblas_threads\": $th}/"
    done
  done
done

big="${SIZES[-1]}"
echo "## peak memory, one solve (symbolic + numeric + 3 RHS) at nx=$big"
for ord in amd nd; do
  /usr/bin/time -v "$EXE" solve "$DATA/lap-$big.csc" "$ord" 1 2> "$DATA/time-plateau-$ord.txt" >/dev/null
  echo "plateau $ord: $(grep 'Maximum resident' "$DATA/time-plateau-$ord.txt")"
done
OPENBLAS_NUM_THREADS=1 /usr/bin/time -v "$VENV/bin/python" benches/cholmod_peer.py "$DATA/lap-$big.csc" metis 1 \
  2> "$DATA/time-cholmod.txt" >/dev/null
echo "cholmod metis: $(grep 'Maximum resident' "$DATA/time-cholmod.txt")"
"$VENV/bin/python" -c "import numpy, scipy.sparse, sksparse.cholmod" && \
  /usr/bin/time -v "$VENV/bin/python" -c "import numpy, scipy.sparse, sksparse.cholmod" 2> "$DATA/time-python.txt" && \
  echo "python + numpy + scipy + sksparse import alone: $(grep 'Maximum resident' "$DATA/time-python.txt")"
