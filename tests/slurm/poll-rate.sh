#!/usr/bin/env bash
# How often lfdemd --executor slurm calls squeue with many Slurm jobs in flight while clients
# read the job documents: prints the squeue and sbatch calls per minute and the requests served.
#   tests/slurm/poll-rate.sh BUILD_DIR [JOBS=50] [SECONDS=60] [POLL_SECONDS=10]
# Starts its own one-node Slurm (start-slurm.sh, as root, ports 16857/16858) and daemon in a
# temporary directory and stops both at the end. The jobs are long (they stay pending or
# running for the whole window; the node has 2 CPUs), and are cancelled before the stop.
set -euo pipefail
BUILD="$(cd "${1:?usage: poll-rate.sh BUILD_DIR [JOBS] [SECONDS] [POLL_SECONDS]}" && pwd)"
JOBS="${2:-50}"
WINDOW="${3:-60}"
POLL="${4:-10}"
HERE="$(cd "$(dirname "$0")" && pwd)"
TMP="$(mktemp -d)"
DAEMON=""
cleanup() {
  [ -n "$DAEMON" ] && kill -TERM "$DAEMON" 2>/dev/null && wait "$DAEMON" 2>/dev/null || true
  [ -n "${SLURM_CONF:-}" ] && scancel --user="$(id -un)" 2>/dev/null || true
  "$HERE/stop-slurm.sh" "$TMP/slurm" >/dev/null 2>&1 || true
  rm -rf "$TMP"
}
trap cleanup EXIT
"$HERE/start-slurm.sh" "$TMP/slurm" 16857 16858 >/dev/null
# shellcheck disable=SC1091
source "$TMP/slurm/env.sh"

"$BUILD/lfdemd" --data-dir "$TMP/data" --listen 127.0.0.1:0 --port-file "$TMP/port" \
  --executor slurm --slurm-poll-seconds "$POLL" --slurm-max-jobs "$JOBS" \
  --slurm-worker "$BUILD/lfdem" >"$TMP/lfdemd.log" 2>&1 &
DAEMON=$!
for _ in $(seq 1 100); do [ -s "$TMP/port" ] && break; sleep 0.1; done
URL="http://127.0.0.1:$(cat "$TMP/port")"

in_slurm() { squeue --noheader --format=%j 2>/dev/null | grep -c '^lfdem-' || true; }
metric() { curl -fsS "$URL/metrics" | awk -v m="$1" '$1 == m {print $2}'; }
spec='{"configuration": {"generate": {"particles": 200, "phi": 0.55, "size_ratio": 1.4,
  "large_fraction": 0.5, "seed": SEED}}, "control": {"stress": 10}, "strain": 1000,
  "output": {"every_strain": 0.01, "checkpoint_every_strain": 1}}'
ids=()
for i in $(seq 1 "$JOBS"); do
  body="${spec/SEED/$i}"
  ids+=("$(curl -fsS -H 'Content-Type: application/json' -d "$body" "$URL/v1/jobs" |
           sed -n 's/.*"id":"\([^"]*\)".*/\1/p')")
done
# Wait until every job has been handed to Slurm, then measure a window.
for _ in $(seq 1 600); do
  [ "$(in_slurm)" -ge "$JOBS" ] && break
  sleep 0.2
done
q0=$(metric lfdem_slurm_squeue_calls_total)
s0=$(metric lfdem_slurm_sbatch_calls_total)
start=$(date +%s.%N)
requests=0
while awk -v s="$start" -v w="$WINDOW" -v n="$(date +%s.%N)" 'BEGIN {exit !(n - s < w)}'; do
  curl -fsS "$URL/v1/jobs" >/dev/null
  curl -fsS "$URL/v1/jobs/${ids[$((requests % JOBS))]}" >/dev/null
  requests=$((requests + 2))
done
elapsed=$(awk -v s="$start" -v n="$(date +%s.%N)" 'BEGIN {print n - s}')
q1=$(metric lfdem_slurm_squeue_calls_total)
s1=$(metric lfdem_slurm_sbatch_calls_total)
in_slurm=$(in_slurm)
awk -v q="$((q1 - q0))" -v s="$((s1 - s0))" -v t="$elapsed" -v r="$requests" -v j="$in_slurm" \
    -v p="$POLL" 'BEGIN {
  printf "jobs in Slurm %d, poll %g s, window %.1f s: squeue %.1f calls/min, sbatch %.1f calls/min, %d requests served (%.0f/min)\n",
         j, p, t, 60 * q / t, 60 * s / t, r, 60 * r / t }'
