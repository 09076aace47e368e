#!/bin/bash
# Two binaries side by side in one run, alternating, REPS times each: forward
# rays/s of the bundled devices (2 threads) and, on the benchmark slab
# (bench/estimators.rs slab_json: 100 × 60 × 4 mm, σ_s 0.03/mm, 20 × 12 map,
# 8 queries, one thread), the forward pass and the point–point and
# point–beam deposit time as `lightguide bench` splits it. Prints medians.
#   scripts/ab-rates.sh /tmp/old-lightguide target/release/lightguide
set -eu
OLD=$(realpath "$1"); NEW=$(realpath "$2"); REPS=${REPS:-5}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d)
slab() {  # estimator, cone
  cat >"$W/slab-$1.json" <<JSON
{ "name": "bench-slab", "ambient": "vacuum",
  "materials": { "n149": { "type": "constant", "n": 1.49 } },
  "media": { "m": { "sigma_s": 0.03, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } } },
  "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }, "material": "n149", "medium": "m" } ],
  "sources": [ { "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ],
  "observers": [ { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [20, 12], "estimator": "$1",
                   "forward_cone_deg": $2, "queries_per_cell": 8, "radius_mm": 2.5 } ],
  "emitting_face": "slab.+z",
  "simulation": { "rays": 1000000, "batches": 20, "seed": 3, "threads": 1 } }
JSON
}
slab forward 10; slab point 0; slab beam 0
cases="panel:$ROOT/devices/edge-lit-panel.json:2 polar:$ROOT/devices/polarization-study.json:2 bare:$ROOT/devices/bare-slab.json:2 sfwd:$W/slab-forward.json:1 spoint:$W/slab-point.json:1 sbeam:$W/slab-beam.json:1"
for r in $(seq "$REPS"); do
  for c in $cases; do
    IFS=: read -r name dev th <<<"$c"
    for which in old new; do
      bin=$OLD; [ $which = new ] && bin=$NEW
      rays=1000000; [ $name = bare ] && rays=4000000
      "$bin" simulate "$dev" --rays $rays --threads "$th" -q --out "$W/o" >/dev/null
      python3 -c "import json;s=json.load(open('$W/o/summary.json'));r=s['run'] if 'run' in s else s;print('$which $name',s.get('wall_s',r.get('wall_s')),s.get('backward_pass_thread_s',r.get('backward_pass_thread_s',0)))" >>"$W/times"
      rm -rf "$W/o"
    done
  done
done
python3 - "$W/times" <<'PY'
import sys, statistics as st
t = {}
for line in open(sys.argv[1]):
    w, n, wall, back = line.split()
    t.setdefault((w, n), []).append((float(wall), float(back)))
med = lambda k, i=0: st.median(x[i] for x in t[k])
print("medians of", len(t[("old", "panel")]), "alternating runs each")
for n, rays in [("panel", 1e6), ("polar", 1e6), ("bare", 4e6), ("sfwd", 1e6)]:
    a, b = med(("old", n)), med(("new", n))
    print(f"{n:6s} forward rays/s  old {rays/a:10.0f}  new {rays/b:10.0f}  new/old {a/b:.3f}")
fo, fn = med(("old", "sfwd")), med(("new", "sfwd"))
for n in ["spoint", "sbeam"]:
    do = med(("old", n)) - med(("old", n), 1) - fo
    dn = med(("new", n)) - med(("new", n), 1) - fn
    print(f"{n:6s} deposit s (1e6 rays, 1 thread)  old {do:.3f}  new {dn:.3f}  new/old {dn/do:.3f}")
PY
rm -rf "$W"
