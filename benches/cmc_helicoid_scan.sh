#!/bin/bash
# Volume-constrained helicoids in bulk: the helicoid example on nt x ns grids, solved by Newton
# at prescribed volume V about the origin, one line per run:
#   BIN nt ns V stop iterations flips opened smallest-angle(deg) area
# Usage: benches/cmc_helicoid_scan.sh BIN [OUTDIR] > lines.txt
# (nt 30 32 34..44, ns 4..6, V 0.02 0.05 0.1 0.15 0.2 0.3: 234 runs, about 5 minutes.)
set -euo pipefail
bin=$1
out=${2:-$(mktemp -d)}
root=$(cd "$(dirname "$0")/.." && pwd)
for nt in 30 32 34 35 36 37 38 39 40 41 42 43 44; do
  for ns in 4 5 6; do
    for vol in 0.02 0.05 0.1 0.15 0.2 0.3; do
      d=$out/$nt-$ns-$vol
      mkdir -p "$d"
      sed "s/ns = 8, nt = 32/ns = $ns, nt = $nt/; s/method = \"pinkall-polthier\"/method = \"newton\"/" \
        "$root/examples/problems/helicoid.toml" > "$d/v.toml"
      printf '\n[constraint]\nvolume = %s\n' "$vol" >> "$d/v.toml"
      timeout 120 "$bin" solve "$d/v.toml" --out "$d/o" -q > /dev/null 2> "$d/err.txt" || true
      python3 -c "import json; r = json.load(open('$d/o/report.json')); print('$bin $nt $ns $vol', r['stop_reason'], r['iterations'], r['flips'], r['opened_boundary_triangles'], round(r['min_angle_degrees'], 4), r['area'])" 2> /dev/null \
        || echo "$bin $nt $ns $vol ERROR $(head -c 200 "$d/err.txt")"
    done
  done
done
