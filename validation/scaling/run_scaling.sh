#!/usr/bin/env bash
# Cost per step against N for two lfdem binaries (before and after), one core each, and their
# peak memory: writes CSV rows to stdout.
#
#   validation/scaling/run_scaling.sh OLD_LFDEM NEW_LFDEM WORKDIR [N:STRAIN ...] > scaling.csv
#
# Cases (default 200:0.02 500:0.02 1000:0.01 2000:0.005 4000:0.003) are the paper's system
# (phi = 0.57, size ratio 3, large fraction 0.5, seed 1) at sigma/sigma0 = 10, written by
# engine/bench/speed_specs.sh. Each N runs old then new; cpu_s (user + system, from
# /usr/bin/time -v) is the figure that stands up on a shared machine, wall_s is given too.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
old=$1 new=$2 work=$3
shift 3
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(200:0.02 500:0.02 1000:0.01 2000:0.005 4000:0.003)
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
mkdir -p "$work"
STRESSES=10 "$here/../../engine/bench/speed_specs.sh" "$new" "$work" "${cases[@]}" >/dev/null 2>&1
echo "binary,N,strain,steps,wall_s,cpu_s,max_rss_mb,ms_per_step_cpu,ms_per_step_wall"
for c in "${cases[@]}"; do
  n=${c%%:*} strain=${c#*:}
  for which in old new; do
    bin=$old
    [ $which = new ] && bin=$new
    out="$work/out-$which-$n"
    rm -rf "$out"
    /usr/bin/time -v "$bin" run "$work/N${n}_s10.json" --out "$out" 2>"$out.time" >/dev/null
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0;
      for (i = 1; i <= n; i++) s = s * 60 + t[i]; print s }' "$out.time")
    cpu=$(awk -F': ' '/User time/ { u = $2 } /System time/ { s = $2 } END { print u + s }' "$out.time")
    rss=$(awk -F': ' '/Maximum resident/ { printf "%.1f", $2 / 1024 }' "$out.time")
    col=$(head -1 "$out/timeseries.csv" | tr ',' '\n' | grep -n '^steps$' | cut -d: -f1)
    steps=$(tail -1 "$out/timeseries.csv" | cut -d, -f"$col")
    awk -v w=$which -v n=$n -v s=$strain -v st=$steps -v wl=$wall -v c=$cpu -v r=$rss 'BEGIN {
      printf "%s,%d,%s,%d,%.2f,%.2f,%s,%.2f,%.2f\n", w, n, s, st, wl, c, r, 1e3 * c / st, 1e3 * wl / st }'
  done
done
