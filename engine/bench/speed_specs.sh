#!/usr/bin/env bash
# Writes the benchmark cases of compare.sh into DIR: one generated configuration per N
# (phi = 0.57, size ratio 3, large fraction 0.5, seed 1) and one spec per (N, sigma/sigma0).
#
#   engine/bench/speed_specs.sh LFDEM DIR [N:STRAIN ...]
#
# Default cases: 200:0.05 500:0.03 1000:0.02 2000:0.01, each at sigma/sigma0 = 0.1, 1, 10
# (STRESSES overrides the list). Output every 0.01 strain or at the end of a shorter run.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 LFDEM DIR [N:STRAIN ...]" >&2
  exit 2
fi
lfdem=$1 dir=$2
shift 2
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(200:0.05 500:0.03 1000:0.02 2000:0.01)
mkdir -p "$dir"
for c in "${cases[@]}"; do
  n=${c%%:*} strain=${c#*:}
  [ -f "$dir/N$n.dat" ] || "$lfdem" generate --particles "$n" --phi 0.57 --size-ratio 3 \
      --large-fraction 0.5 --seed 1 -o "$dir/N$n.dat" >/dev/null
  every=$(awk -v s="$strain" 'BEGIN { print (s < 0.01) ? s : 0.01 }')
  for stress in ${STRESSES:-0.1 1 10}; do
    cat >"$dir/N${n}_s${stress}.json" <<JSON
{
  "configuration": {"file": "N$n.dat"},
  "control": {"stress": $stress},
  "strain": $strain,
  "output": {"every_strain": $every}
}
JSON
  done
done
ls "$dir"
