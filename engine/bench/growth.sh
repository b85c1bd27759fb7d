#!/usr/bin/env bash
# Growth of the cost per step and of the peak memory with N (issue 19, item 3).
#
#   engine/bench/growth.sh LFDEM_BENCH [N:STRAIN ...]
#
# Default cases: 500:0.04 1000:0.04 2000:0.03 4000:0.02 8000:0.015, each at sigma/sigma0 = 1
# and 10 (STRESSES overrides the list), one process per case under /usr/bin/time -v, one
# BLAS/OpenMP thread. Prints per case: CPU and wall ms per step of the advance loop, steps per
# strain, factorisations per step, CG iterations per solve, the shares of the step's wall time
# in factorisations (with analyses) and in solves, and the process's peak resident
# set (ru_maxrss) in MiB and in KiB per particle; then, per stress, the least-squares exponent
# b of ms/step ~ N^b over the cases (CPU time, the steadier figure on a shared machine).
# CPU ms per step = cpu_s/strain / steps/strain of lfdem_bench (the loop only: generation and
# the first analysis are outside it).
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 LFDEM_BENCH [N:STRAIN ...]" >&2
  exit 2
fi
bench=$1
shift
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(500:0.04 1000:0.04 2000:0.03 4000:0.02 8000:0.015)
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "# $(date -u +%FT%TZ) $(uname -n), $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%6s %7s %8s %10s %11s %12s %10s %9s %7s %7s %9s %9s\n" N stress strain cpu_ms/st \
  wall_ms/st steps/strain factor/st cg_it/sol fact% solve% peak_MiB KiB/part
rows=$tmp/rows
: >"$rows"
for stress in ${STRESSES:-1 10}; do
  for c in "${cases[@]}"; do
    n=${c%%:*} strain=${c#*:}
    /usr/bin/time -v -o "$tmp/time" "$bench" --particles "$n" --strain "$strain" \
      --stress "$stress" >"$tmp/out"
    # First table: N strain wall_s/strain cpu_s/strain steps/strain ...; second table (after
    # "ms per step"): N pairs assembly factor solves stress other total | factor/st analys/st cg.
    read -r cpu steps < <(awk -v n="$n" '$1 == n && NF == 8 { print $4, $5; exit }' "$tmp/out")
    read -r wall fact cg pf ps < <(awk -v n="$n" '$1 == n && $9 == "|" {
      print $8, $10, $12, 100 * $4 / $8, 100 * $5 / $8; exit }' "$tmp/out")
    rss=$(awk -F: '/Maximum resident set size/ { gsub(/ /, "", $2); print $2 }' "$tmp/time")
    awk -v n="$n" -v s="$stress" -v e="$strain" -v cpu="$cpu" -v steps="$steps" -v wall="$wall" \
        -v f="$fact" -v cg="$cg" -v pf="$pf" -v ps="$ps" -v rss="$rss" 'BEGIN {
      printf "%6d %7g %8g %10.2f %11.2f %12.0f %10.3f %9.2f %7.1f %7.1f %9.1f %9.1f\n",
             n, s, e, 1e3 * cpu / steps, wall, steps, f, cg, pf, ps, rss / 1024, rss / n }'
    echo "$stress $n $(awk -v cpu="$cpu" -v steps="$steps" 'BEGIN { print 1e3 * cpu / steps }')" >>"$rows"
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# least-squares exponent b of CPU ms/step ~ N^b, and the local exponents between sizes"
awk '{ s = $1; k = ++m[s]; x[s, k] = log($2); y[s, k] = log($3); n[s, k] = $2 }
  END {
    for (s in m) {
      sx = sy = sxx = sxy = 0
      for (k = 1; k <= m[s]; ++k) { sx += x[s,k]; sy += y[s,k]; sxx += x[s,k]^2; sxy += x[s,k]*y[s,k] }
      b = (m[s] * sxy - sx * sy) / (m[s] * sxx - sx * sx)
      local_b = ""
      for (k = 2; k <= m[s]; ++k)
        local_b = local_b sprintf(" %d-%d: %.2f", n[s,k-1], n[s,k], (y[s,k] - y[s,k-1]) / (x[s,k] - x[s,k-1]))
      printf "stress %-6g b = %.3f  (%s )\n", s, b, local_b
    }
  }' "$rows"
