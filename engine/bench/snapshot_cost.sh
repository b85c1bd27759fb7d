#!/usr/bin/env bash
# The cost of particle snapshots (issue 16): the same run with the default spacing
# (output.snapshot_every_strain 1.0, contacts on) and with snapshots off (0), side by side.
#
#   engine/bench/snapshot_cost.sh LFDEM [STRAIN] [ROUNDS]
#
# N = 1000 (N=... to change), phi 0.55, size ratio 1.4, half the volume large, stress 10
# (SIGMA=...), STRAIN strain units per run (default 2), ROUNDS rounds (default 3). Each round
# runs both, the order flipping every round so neither always meets a warmer or quieter
# machine, one core each. Prints per run the wall and CPU (user+sys) seconds per strain unit,
# per round the ratios with/without, their medians, and the bytes per frame of snapshots.h5
# and snapshots.log. A run of STRAIN units writes STRAIN+1 frames (strain 0 too) where a long
# run writes about one per unit, so the measured overhead is an upper bound. On a shared
# machine only the paired ratios mean anything, and the CPU ratio less noisy than the wall one.
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 LFDEM [STRAIN=2] [ROUNDS=3]   (env: N=1000 SIGMA=10)" >&2
  exit 2
fi
lfdem=$(readlink -f "$1")
strain=${2:-2}
rounds=${3:-3}
n=${N:-1000}
sigma=${SIGMA:-10}
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

"$lfdem" generate --particles "$n" --phi 0.55 --size-ratio 1.4 --large-fraction 0.5 --seed 1 \
  -o conf.dat >/dev/null 2>&1
for every in 1.0 0; do
  printf '{"configuration": {"file": "conf.dat"}, "control": {"stress": %s}, "strain": %s,
    "output": {"snapshot_every_strain": %s}}\n' "$sigma" "$strain" "$every" >"spec_$every.json"
done

run_once() {  # SPACING -> "wall_per_strain cpu_per_strain"
  rm -rf "out_$1"
  if ! /usr/bin/time -f '%e %U %S' -o "time_$1" "$lfdem" run "spec_$1.json" --out "out_$1" \
       >"log_$1" 2>&1; then
    echo "run failed: $lfdem run spec_$1.json (log below)" >&2
    cat "log_$1" >&2
    exit 1
  fi
  awk -v s="$strain" '{ printf "%.3f %.3f", $1 / s, ($2 + $3) / s }' "time_$1"
}

median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END {
  printf "%.4f", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "N=$n stress=$sigma strain=$strain per run, $rounds rounds; seconds per strain unit"
printf '%5s %12s %12s %12s %12s %9s %9s\n' round wall_with wall_without cpu_with cpu_without \
  wall_ratio cpu_ratio
wall_ratios=() cpu_ratios=()
for ((r = 1; r <= rounds; r++)); do
  if ((r % 2)); then
    read -r ww cw <<<"$(run_once 1.0)"
    read -r wo co <<<"$(run_once 0)"
  else
    read -r wo co <<<"$(run_once 0)"
    read -r ww cw <<<"$(run_once 1.0)"
  fi
  rw=$(awk -v a="$ww" -v b="$wo" 'BEGIN { printf "%.4f", a / b }')
  rc=$(awk -v a="$cw" -v b="$co" 'BEGIN { printf "%.4f", a / b }')
  wall_ratios+=("$rw") cpu_ratios+=("$rc")
  printf '%5d %12s %12s %12s %12s %9s %9s\n' "$r" "$ww" "$wo" "$cw" "$co" "$rw" "$rc"
done
rows_with=$(wc -l <out_1.0/timeseries.csv) rows_without=$(wc -l <out_0/timeseries.csv)
if [ "$rows_with" != "$rows_without" ]; then
  echo "row counts differ: $rows_with with snapshots, $rows_without without" >&2
  exit 1
fi
frames=$(/usr/bin/python3 -c 'import h5py, sys; print(int(h5py.File(sys.argv[1], "r")["frames"].attrs["count"]))' \
  out_1.0/snapshots.h5)
h5=$(stat -c %s out_1.0/snapshots.h5) log=$(stat -c %s out_1.0/snapshots.log)
echo "median with/without: wall $(median "${wall_ratios[@]}"), cpu $(median "${cpu_ratios[@]}")"
echo "frames $frames: snapshots.h5 $((h5 / frames)) bytes/frame, snapshots.log $((log / frames)) bytes/frame" \
  "(contacts on; $(ls out_0 | grep -c snapshots || true) snapshot files without)"
