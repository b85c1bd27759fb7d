#!/usr/bin/env bash
# Wall time of one lfdem binary with one and with two engine threads on the same run specs.
#
#   engine/bench/threads_compare.sh LFDEM SPEC.json...
#
# For each spec, runs `LFDEM run SPEC --threads 1` and `--threads 2` alternately (the order
# flips every round), REPS times each (default 3), BLAS and OpenMP at one thread
# (OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1), and prints the wall seconds of every run, the
# speed-up (one-thread time / two-thread time) of each round, their median and min-max, and
# whether the two time series are identical (cmp). The load average is printed before and after:
# the figure means something only when a second core is free. Before and after the runs it
# prints whether CPUs 0 and 1 are two cores or two hardware threads of one core (lfdem_cores,
# if built beside LFDEM); first, OPENBLAS_CORETYPE.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 LFDEM SPEC.json... (REPS=3 by default)" >&2
  exit 2
fi
lfdem=$1
shift
reps=${REPS:-3}
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run_once() {  # THREADS SPEC OUTDIR -> wall seconds on stdout
  local t0 t1
  rm -rf "$3"
  t0=$(date +%s.%N)
  if ! "$lfdem" run "$2" --out "$3" --threads "$1" >"$3.log" 2>&1; then
    echo "run failed: $lfdem run $2 --threads $1 (log below)" >&2
    cat "$3.log" >&2
    exit 1
  fi
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}

stats() {  # values... -> "median min max"
  printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END {
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "%.3f %.3f %.3f", m, v[1], v[NR] }'
}

# Whether CPUs 0 and 1 are two cores or one core's two hardware threads (lfdem_cores, built
# beside lfdem): on one core, two threads gain only in the phases that wait on memory. A virtual
# machine's host may move its CPUs between the two from one hour to the next, so this is
# checked before and after the runs.
cores=$(dirname "$lfdem")/lfdem_cores
topology() {
  if [ -x "$cores" ]; then
    "$cores" | sed 's/^/# /'
  else
    echo "# (no $cores: CPU topology not checked)"
  fi
}
echo "# $(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-(unset: OpenBLAS chooses)}"
topology
printf '%-28s %5s %10s %10s %8s %10s\n' spec round t1_s t2_s speedup same
for spec in "$@"; do
  ups=()
  for ((r = 1; r <= reps; r++)); do
    if ((r % 2)); then
      a=$(run_once 1 "$spec" "$tmp/one")
      b=$(run_once 2 "$spec" "$tmp/two")
    else
      b=$(run_once 2 "$spec" "$tmp/two")
      a=$(run_once 1 "$spec" "$tmp/one")
    fi
    same=$(cmp -s "$tmp/one/timeseries.csv" "$tmp/two/timeseries.csv" && echo identical || echo DIFFERENT)
    up=$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", a / b }')
    ups+=("$up")
    printf '%-28s %5d %10s %10s %8s %10s\n' "$(basename "$spec")" "$r" "$a" "$b" "$up" "$same"
  done
  read -r med lo hi <<<"$(stats "${ups[@]}")"
  printf '%-28s median speed-up %s  (min %s, max %s, %d rounds)\n' "$(basename "$spec")" "$med" "$lo" "$hi" "$reps"
done
topology
echo "# $(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg)"
