#!/usr/bin/env bash
# Compares plateau's cotangent, mass (barycentric and Voronoi) and Crouzeix–Raviart matrices with
# libigl's on several meshes. libigl is installed into target/bench-venv, never into the build.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/target/bench-venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" >/dev/null 2>&1 || { echo "skipped: python3 -m venv failed (is python3-venv installed?)"; exit 0; }
fi
if ! "$venv/bin/python" -c "import igl, numpy, scipy" >/dev/null 2>&1; then
  "$venv/bin/pip" install -q libigl numpy scipy >/dev/null 2>&1 || { echo "skipped: pip could not install libigl numpy scipy"; exit 0; }
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
(cd "$root" && cargo run -q --release -p plateau --example export_operators -- "$out") >/dev/null || exit 1
"$venv/bin/python" "$root/benches/libigl_operators.py" "$out"
