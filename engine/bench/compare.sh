#!/usr/bin/env bash
# Side-by-side wall time of two lfdem binaries on the same run specs.
#
#   engine/bench/compare.sh OLD_LFDEM NEW_LFDEM SPEC.json...
#
# For each spec, runs `OLD run SPEC` and `NEW run SPEC` alternately (the order flips every
# round so neither always runs on a warmer machine), REPS times each (default 3), one core each
# (OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1), and prints the wall seconds of every run, the
# ratio NEW/OLD of each round, and their median and min-max. On a shared machine only these
# paired ratios mean anything. Also checks that both binaries wrote the same number of rows.
# MEASURE=cpu reports the CPU seconds (user + system) of each run instead of its wall time: on
# an oversubscribed machine (load average above the core count) the steadier figure.
# THREADS=K runs both with `--threads K` (default 1): two binaries' two-thread times, paired.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 OLD_LFDEM NEW_LFDEM SPEC.json... (REPS=3 by default)" >&2
  exit 2
fi
old=$1 new=$2
shift 2
reps=${REPS:-3}
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run_once() {  # BINARY SPEC OUTDIR -> wall (or CPU) seconds on stdout
  local t0 t1
  rm -rf "$3"
  t0=$(date +%s.%N)
  if ! /usr/bin/time -f "%U %S" -o "$3.time" "$1" run "$2" --out "$3" --threads "${THREADS:-1}" >"$3.log" 2>&1; then
    echo "run failed: $1 run $2 (log below)" >&2
    cat "$3.log" >&2
    exit 1
  fi
  t1=$(date +%s.%N)
  if [ "${MEASURE:-wall}" = cpu ]; then
    awk '{ printf "%.3f", $1 + $2 }' "$3.time"
  else
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
  fi
}

stats() {  # ratios... -> "median min max"
  printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END {
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "%.3f %.3f %.3f", m, v[1], v[NR] }'
}

printf '%-28s %5s %10s %10s %8s\n' spec round old_s new_s new/old
all=()
for spec in "$@"; do
  ratios=()
  for ((r = 1; r <= reps; r++)); do
    if ((r % 2)); then
      to=$(run_once "$old" "$spec" "$tmp/old")
      tn=$(run_once "$new" "$spec" "$tmp/new")
    else
      tn=$(run_once "$new" "$spec" "$tmp/new")
      to=$(run_once "$old" "$spec" "$tmp/old")
    fi
    ro=$(wc -l <"$tmp/old/timeseries.csv") rn=$(wc -l <"$tmp/new/timeseries.csv")
    if [ "$ro" != "$rn" ]; then
      echo "row counts differ for $spec: old $ro, new $rn" >&2
      exit 1
    fi
    ratio=$(awk -v a="$to" -v b="$tn" 'BEGIN { printf "%.3f", b / a }')
    ratios+=("$ratio")
    all+=("$ratio")
    printf '%-28s %5d %10s %10s %8s\n' "$(basename "$spec")" "$r" "$to" "$tn" "$ratio"
  done
  read -r med lo hi <<<"$(stats "${ratios[@]}")"
  printf '%-28s median new/old %s  (min %s, max %s, %d rounds)\n' "$(basename "$spec")" "$med" "$lo" "$hi" "$reps"
done
read -r med lo hi <<<"$(stats "${all[@]}")"
printf 'all specs: median new/old %s  (min %s, max %s)\n' "$med" "$lo" "$hi"
