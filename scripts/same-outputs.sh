#!/bin/bash
# Regenerate every bundled example with two binaries (same seed, fewer rays)
# and diff what they write: summary.json and the optimizer's/sweep's JSON
# without their timing keys, every CSV (less its timing columns), IES, LDT, EXR and PNG byte for byte.
# Use before and after a refactor that must not change results:
#   cp target/release/lightguide /tmp/old-lightguide   # before
#   scripts/same-outputs.sh /tmp/old-lightguide target/release/lightguide
# Exit status 0 when everything matches.  Needs python3.  Takes ~3 min on 2 cores.
set -u
OLD=$(realpath "$1"); NEW=$(realpath "$2")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${WORK:-$(mktemp -d)}; mkdir -p "$WORK"; WORK=$(realpath "$WORK")
RAYS=${RAYS:-60000}
fail=0
strip_cmp() {
  python3 - "$1" "$2" <<'PY'
import json, sys
TIMING = {'wall_s', 'rays_per_s', 'segments_per_s', 'backward_pass_thread_s',
          'backward_ns', 'elapsed_s', 'seconds', 'time_s'}
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
a, b = [strip(json.load(open(p))) for p in sys.argv[1:]]
sys.exit(0 if a == b else 1)
PY
}
csv_cmp() {  # byte for byte, but without the columns that hold timings
  python3 - "$1" "$2" <<'PY'
import sys
TIMING = {'wall_s', 'elapsed_s', 'rays_per_s', 'segments_per_s'}
def rows(p):
    lines = open(p).read().split('\n')
    # The header is the first line that is not a '#' comment; comment lines
    # are compared whole.
    head = next((l for l in lines if not l.startswith('#')), '').split(',')
    drop = {i for i, h in enumerate(head) if h in TIMING}
    return [l if l.startswith('#') else [c for i, c in enumerate(l.split(',')) if i not in drop]
            for l in lines]
sys.exit(0 if rows(sys.argv[1]) == rows(sys.argv[2]) else 1)
PY
}
compare_dirs() {
  local a=$1 b=$2 n=0
  while IFS= read -r f; do
    local rel=${f#$a/} g="$b/${f#$a/}"
    case "$rel" in
      *.html|*.pdf|*.log|*.lightguide*) continue ;;
    esac
    n=$((n + 1))
    if [ ! -e "$g" ]; then echo "MISSING $g"; fail=1; continue; fi
    case "$rel" in
      *.json) strip_cmp "$f" "$g" || { echo "DIFF $rel ($a)"; fail=1; } ;;
      *.csv) csv_cmp "$f" "$g" || { echo "DIFF $rel ($a)"; fail=1; } ;;
      *) cmp -s "$f" "$g" || { echo "DIFF $rel ($a)"; fail=1; } ;;
    esac
  done < <(find "$a" -type f | sort)
  echo "$(basename "$a" | sed 's/^old-//'): $n files compared"
}
run_both() {  # name, then the arguments after the binary (OUT is replaced)
  local name=$1; shift
  for which in old new; do
    local bin=$OLD; [ $which = new ] && bin=$NEW
    local args=("${@//OUT/$WORK/$which-$name}")
    (cd "$ROOT" && "$bin" "${args[@]}" >"$WORK/$which-$name.stdout" 2>&1) ||
      { echo "$which binary failed on $name (see $WORK/$which-$name.stdout)"; fail=1; }
  done
  compare_dirs "$WORK/old-$name" "$WORK/new-$name"
}
export SOURCE_DATE_EPOCH=0
for d in "$ROOT"/devices/*.json; do
  n=$(basename "$d" .json)
  run_both "$n" simulate "$d" --rays "$RAYS" --threads 2 -q --report --out OUT
done
run_both sweep sweep devices/edge-lit-panel.json --set 'media.diffuser.sigma_s=0.02..0.08:log:3' \
  --rays "$RAYS" --threads 2 -q --out OUT
run_both optimize-dots optimize devices/edge-lit-panel.json --face guide.-z --iterations 2 \
  --rays "$RAYS" --final-rays "$RAYS" --threads 2 -q --out OUT
run_both optimize-profile optimize devices/edge-lit-panel.json --medium diffuser --axis y \
  --iterations 2 --rays "$RAYS" --final-rays "$RAYS" --threads 2 -q --out OUT
[ $fail = 0 ] && echo "all outputs identical" || echo "outputs differ"
exit $fail
