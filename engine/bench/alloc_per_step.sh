#!/usr/bin/env bash
# Heap allocations per step of `lfdem run`, by heaptrack (Debian package heaptrack): runs the
# same spec to two strains, prints the allocation calls and steps of each and their difference
# per step (start-up and per-run costs cancel), then the top allocation sites of the longer run.
#
#   engine/bench/alloc_per_step.sh LFDEM DIR [N] [STRESS] [STRAIN1] [STRAIN2]
#
# Defaults: N = 200, sigma/sigma0 = 10, strains 0.1 and 0.2 (about 400 and 2100 steps).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 LFDEM DIR [N] [STRESS] [STRAIN1] [STRAIN2]" >&2
  exit 2
fi
lfdem=$(realpath "$1") dir=$2 n=${3:-200} stress=${4:-10} s1=${5:-0.1} s2=${6:-0.2}
command -v heaptrack >/dev/null || { echo "heaptrack is not installed (apt-get install heaptrack)" >&2; exit 1; }
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
mkdir -p "$dir"
cd "$dir"
[ -f "N$n.dat" ] || "$lfdem" generate --particles "$n" --phi 0.57 --size-ratio 3 \
    --large-fraction 0.5 --seed 1 -o "N$n.dat" >/dev/null
declare -A calls steps
for s in "$s1" "$s2"; do
  printf '{"configuration": {"file": "N%s.dat"}, "control": {"stress": %s}, "strain": %s, "output": {"every_strain": 0.01}}\n' \
    "$n" "$stress" "$s" >"run-$s.json"
  rm -rf "out-$s" "heap-$s".*
  heaptrack -o "heap-$s" "$lfdem" run "run-$s.json" --out "out-$s" >/dev/null 2>&1
  calls[$s]=$(heaptrack_print "heap-$s".* 2>/dev/null | awk '/^calls to allocation functions:/ { print $5 }')
  col=$(head -1 "out-$s/timeseries.csv" | tr ',' '\n' | grep -n '^steps$' | cut -d: -f1)
  steps[$s]=$(tail -1 "out-$s/timeseries.csv" | cut -d, -f"$col")
  echo "strain $s: ${steps[$s]} steps, ${calls[$s]} allocation calls"
done
awk -v c1="${calls[$s1]}" -v c2="${calls[$s2]}" -v t1="${steps[$s1]}" -v t2="${steps[$s2]}" \
  'BEGIN { printf "allocation calls per step between the two: %.2f\n", (c2 - c1) / (t2 - t1) }'
echo "top allocation sites of the longer run (heaptrack_print):"
heaptrack_print "heap-$s2".* 2>/dev/null | sed -n '/MOST CALLS TO ALLOCATION FUNCTIONS/,/PEAK MEMORY/p' |
  grep -A2 'calls to allocation functions with' | grep -v '^--' | head -24
