#!/usr/bin/env bash
# Growth of the cost per step and of the peak memory with N (issue 19, item 3).
#
#   [REPS=3] [STRESSES="1 10"] engine/bench/growth.sh LFDEM_BENCH [LFDEM_BENCH2 ...] [-- N:STRAIN ...]
#
# Default cases: 500:0.04 1000:0.04 2000:0.03 4000:0.02 8000:0.015, each at sigma/sigma0 = 1
# and 10 (STRESSES overrides the list), one process per case under /usr/bin/time -v, one
# BLAS/OpenMP thread. With several benchmarks they take turns on every case, REPS rounds
# (default 1), so that a change of the machine's load falls on all of them alike.
# Prints per run: CPU and wall ms per step of the advance loop, steps per strain,
# factorisations per step, CG iterations per solve, the shares of the step's wall time in
# factorisations (with analyses) and in solves, and the process's peak resident set
# (ru_maxrss) in MiB and in KiB per particle; at the end each benchmark's BLAS kernels (its
# "# BLAS:" line; OPENBLAS_CORETYPE in the environment decides them). Then per benchmark and
# stress the median CPU ms per step of each case over the rounds, and the least-squares
# exponent b of those medians ~ N^b (CPU time, the steadier figure on a shared machine) with
# the local exponents between sizes; with two or more benchmarks, the ratio of each one's
# medians to the first's, case by case.
# CPU ms per step = cpu_s/strain / steps/strain of lfdem_bench (the loop only: generation and
# the first analysis are outside it).
set -euo pipefail
benches=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  benches+=("$1")
  shift
done
[ $# -gt 0 ] && shift
cases=("$@")
if [ ${#benches[@]} -lt 1 ]; then
  echo "usage: $0 LFDEM_BENCH [LFDEM_BENCH2 ...] [-- N:STRAIN ...]" >&2
  exit 2
fi
[ ${#cases[@]} -gt 0 ] || cases=(500:0.04 1000:0.04 2000:0.03 4000:0.02 8000:0.015)
reps=${REPS:-1}
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "# $(date -u +%FT%TZ) $(uname -n), $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
for b in "${!benches[@]}"; do echo "# bench $b: ${benches[$b]}"; done
echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%5s %5s %6s %7s %8s %10s %11s %12s %10s %9s %7s %7s %9s %9s\n" round bench N stress strain \
  cpu_ms/st wall_ms/st steps/strain factor/st cg_it/sol fact% solve% peak_MiB KiB/part
rows=$tmp/rows
: >"$rows"
for round in $(seq 1 "$reps"); do
  for stress in ${STRESSES:-1 10}; do
    for c in "${cases[@]}"; do
      n=${c%%:*} strain=${c#*:}
      for b in "${!benches[@]}"; do
        /usr/bin/time -v -o "$tmp/time" "${benches[$b]}" --particles "$n" --strain "$strain" \
          --stress "$stress" >"$tmp/out"
        # First table: N strain wall_s/strain cpu_s/strain steps/strain ...; second table (after
        # "ms per step"): N pairs assembly factor solves stress other total | factor/st analys/st cg.
        read -r cpu steps < <(awk -v n="$n" '$1 == n && NF == 8 { print $4, $5; exit }' "$tmp/out")
        read -r wall fact cg pf ps < <(awk -v n="$n" '$1 == n && $9 == "|" {
          print $8, $10, $12, 100 * $4 / $8, 100 * $5 / $8; exit }' "$tmp/out")
        rss=$(awk -F: '/Maximum resident set size/ { gsub(/ /, "", $2); print $2 }' "$tmp/time")
        awk -v r="$round" -v b="$b" -v n="$n" -v s="$stress" -v e="$strain" -v cpu="$cpu" -v steps="$steps" \
            -v wall="$wall" -v f="$fact" -v cg="$cg" -v pf="$pf" -v ps="$ps" -v rss="$rss" 'BEGIN {
          printf "%5d %5d %6d %7g %8g %10.2f %11.2f %12.0f %10.3f %9.2f %7.1f %7.1f %9.1f %9.1f\n",
                 r, b, n, s, e, 1e3 * cpu / steps, wall, steps, f, cg, pf, ps, rss / 1024, rss / n }'
        echo "$b $stress $n $(awk -v cpu="$cpu" -v steps="$steps" 'BEGIN { print 1e3 * cpu / steps }')" >>"$rows"
        [ -e "$tmp/blas$b" ] || sed -n 's/^# BLAS: //p' "$tmp/out" >"$tmp/blas$b"
      done
    done
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
# The BLAS kernels change the factorisation's speed at large N (engine/README.md, "BLAS kernels").
for b in "${!benches[@]}"; do echo "# bench $b BLAS kernels: $(cat "$tmp/blas$b")"; done
echo "# per bench and stress: median CPU ms/step of each N over $reps round(s); least-squares exponent b"
echo "# of the medians ~ N^b, and the local exponents between sizes; then the ratio of the medians to bench 0"
sort -k1,1n -k2,2g -k3,3n -k4,4g "$rows" | awk '
  function median(arr, cnt,   i, j, t) {
    for (i = 2; i <= cnt; ++i) for (j = i; j > 1 && arr[j-1] > arr[j]; --j) { t = arr[j]; arr[j] = arr[j-1]; arr[j-1] = t }
    return cnt % 2 ? arr[(cnt + 1) / 2] : 0.5 * (arr[cnt / 2] + arr[cnt / 2 + 1])
  }
  { key = $1 SUBSEP $2 SUBSEP $3; if (!(key in cnt)) { order[++nk] = key }; v[key, ++cnt[key]] = $4 }
  END {
    for (k = 1; k <= nk; ++k) {
      key = order[k]; split(key, f, SUBSEP)
      delete a; for (i = 1; i <= cnt[key]; ++i) a[i] = v[key, i]
      med[key] = median(a, cnt[key])
      g = f[1] SUBSEP f[2]; if (!(g in gm)) { group[++ng] = g }; gm[g]++; gn[g, gm[g]] = f[3]
    }
    for (q = 1; q <= ng; ++q) {
      g = group[q]; split(g, f, SUBSEP); m = gm[g]
      sx = sy = sxx = sxy = 0; line = ""; local_b = ""; ratios = ""
      for (k = 1; k <= m; ++k) {
        n = gn[g, k]; y = med[f[1], f[2], n]
        x = log(n); ly = log(y); sx += x; sy += ly; sxx += x * x; sxy += x * ly
        line = line sprintf(" %d: %.2f", n, y)
        if (k > 1) local_b = local_b sprintf(" %d-%d: %.2f", pn, n, (ly - log(py)) / (x - log(pn)))
        if (f[1] > 0 && ((0, f[2], n) in med)) ratios = ratios sprintf(" %d: %.3f", n, y / med[0, f[2], n])
        pn = n; py = y
      }
      b = m > 1 ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : 0
      printf "bench %d stress %-6g b = %.3f  (%s )  ms/step%s\n", f[1], f[2], b, local_b, line
      if (ratios != "") printf "bench %d stress %-6g ratio to bench 0:%s\n", f[1], f[2], ratios
    }
  }'
