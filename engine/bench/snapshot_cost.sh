#!/usr/bin/env bash
# The cost of particle snapshots (issue 16) at N = 1000, measured side by side.
#
#   engine/bench/snapshot_cost.sh LFDEM [STRAIN] [ROUNDS]
#
# Three versions of one run, alternating within every round (the order rotates each round, so
# none always meets a warmer or quieter machine), one core each:
#   default  output.snapshot_every_strain 1.0 (the default spacing, contacts on)
#   dense    output.snapshot_every_strain = output.every_strain (0.01: 100 frames per strain)
#   off      0 (no snapshots)
# The run: N (default 1000) particles, phi PHI (0.5), size ratio 1.4, half the volume large,
# stress SIGMA (10), STRAIN strain units (default 1), ROUNDS rounds (default 2).
#
# Printed: per run the wall and CPU (user+sys) seconds per strain unit; per round the ratios
# default/off and dense/off; the cost of one frame from the dense runs, (dense - off) / (frames
# dense - frames off), in wall and CPU seconds (100 times the signal of the default spacing,
# which on a shared machine drowns in the noise of a single frame); that cost as a share of a
# strain unit of the off run, i.e. the overhead of the default spacing (one frame per strain);
# and the bytes per frame of snapshots.h5 and snapshots.log. A STRAIN-unit run at the default
# spacing writes STRAIN+1 frames (strain 0 too), so its direct ratio overstates a long run's.
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 LFDEM [STRAIN=1] [ROUNDS=2]   (env: N=1000 PHI=0.5 SIGMA=10)" >&2
  exit 2
fi
lfdem=$(readlink -f "$1")
strain=${2:-1}
rounds=${3:-2}
n=${N:-1000}
phi=${PHI:-0.5}
sigma=${SIGMA:-10}
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

"$lfdem" generate --particles "$n" --phi "$phi" --size-ratio 1.4 --large-fraction 0.5 --seed 1 \
  -o conf.dat >/dev/null 2>&1
declare -A every=([default]=1.0 [dense]=0.01 [off]=0)
for v in default dense off; do
  printf '{"configuration": {"file": "conf.dat"}, "control": {"stress": %s}, "strain": %s,
    "output": {"every_strain": 0.01, "snapshot_every_strain": %s}}\n' \
    "$sigma" "$strain" "${every[$v]}" >"spec_$v.json"
done

frames_of() {  # DIR -> committed frames of DIR/snapshots.h5 (0 without one)
  if [ -f "$1/snapshots.h5" ]; then
    /usr/bin/python3 -c 'import h5py, sys; print(int(h5py.File(sys.argv[1], "r")["frames"].attrs["count"]))' \
      "$1/snapshots.h5"
  else
    echo 0
  fi
}

declare -A wall cpu
run_once() {  # VERSION ROUND: fills wall[V,R], cpu[V,R] (seconds per strain unit)
  rm -rf "out_$1"
  if ! /usr/bin/time -f '%e %U %S' -o "time_$1" "$lfdem" run "spec_$1.json" --out "out_$1" \
       >"log_$1" 2>&1; then
    echo "run failed: $lfdem run spec_$1.json (log below)" >&2
    tail -5 "log_$1" >&2
    exit 1
  fi
  read -r e u s <"time_$1"
  wall[$1,$2]=$(awk -v a="$e" -v k="$strain" 'BEGIN { printf "%.2f", a / k }')
  cpu[$1,$2]=$(awk -v a="$u" -v b="$s" -v k="$strain" 'BEGIN { printf "%.2f", (a + b) / k }')
}

median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END {
  printf "%.5f", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.4f", a / b }'; }

echo "N=$n phi=$phi stress=$sigma, $strain strain per run, $rounds rounds; seconds per strain unit"
printf '%5s %-8s %9s %9s\n' round version wall cpu
orders=("default dense off" "off default dense" "dense off default")
r_def_w=() r_def_c=() frame_w=() frame_c=() share_w=() share_c=()
for ((r = 1; r <= rounds; r++)); do
  for v in ${orders[$(((r - 1) % 3))]}; do
    run_once "$v" "$r"
    printf '%5d %-8s %9s %9s\n' "$r" "$v" "${wall[$v,$r]}" "${cpu[$v,$r]}"
  done
  rows_d=$(wc -l <out_default/timeseries.csv) rows_o=$(wc -l <out_off/timeseries.csv)
  if [ "$rows_d" != "$rows_o" ]; then
    echo "row counts differ: $rows_d with snapshots, $rows_o without" >&2
    exit 1
  fi
  fd=$(frames_of out_dense) fo=$(frames_of out_off)
  r_def_w+=("$(ratio "${wall[default,$r]}" "${wall[off,$r]}")")
  r_def_c+=("$(ratio "${cpu[default,$r]}" "${cpu[off,$r]}")")
  # Seconds per frame: the extra time of the dense run over its extra frames.
  fw=$(awk -v a="${wall[dense,$r]}" -v b="${wall[off,$r]}" -v k="$strain" -v f="$((fd - fo))" \
    'BEGIN { printf "%.5f", (a - b) * k / f }')
  fc=$(awk -v a="${cpu[dense,$r]}" -v b="${cpu[off,$r]}" -v k="$strain" -v f="$((fd - fo))" \
    'BEGIN { printf "%.5f", (a - b) * k / f }')
  frame_w+=("$fw") frame_c+=("$fc")
  share_w+=("$(ratio "$fw" "${wall[off,$r]}")") share_c+=("$(ratio "$fc" "${cpu[off,$r]}")")
  printf '      round %d: default/off wall %s cpu %s; dense/off wall %s cpu %s; one frame %s s wall, %s s cpu\n' \
    "$r" "${r_def_w[-1]}" "${r_def_c[-1]}" "$(ratio "${wall[dense,$r]}" "${wall[off,$r]}")" \
    "$(ratio "${cpu[dense,$r]}" "${cpu[off,$r]}")" "$fw" "$fc"
done
fdef=$(frames_of out_default) fd=$(frames_of out_dense)
h5=$(stat -c %s out_dense/snapshots.h5) log=$(stat -c %s out_dense/snapshots.log)
echo "median default/off (direct, $fdef frames in $strain strain): wall $(median "${r_def_w[@]}"), cpu $(median "${r_def_c[@]}")"
echo "median cost of one frame: wall $(median "${frame_w[@]}") s, cpu $(median "${frame_c[@]}") s"
echo "overhead of the default spacing (one frame per strain unit, from the dense runs):" \
  "wall $(awk -v x="$(median "${share_w[@]}")" 'BEGIN { printf "%.3f", 100 * x }') %," \
  "cpu $(awk -v x="$(median "${share_c[@]}")" 'BEGIN { printf "%.3f", 100 * x }') % of a strain unit"
echo "bytes per frame (contacts on, $fd frames): snapshots.h5 $((h5 / fd)), snapshots.log $((log / fd))"
