#!/usr/bin/env bash
# Load test of GET /v1/jobs/{id} with two jobs running, against loopback only.
#
#   server/tools/loadtest.sh [BUILD_DIR] [THREADS] [REQUESTS] [SECONDS]
#
# Starts lfdemd (2 workers) on a free 127.0.0.1 port with a temporary data directory, submits
# two runs long enough to stay running (N = 100, strain 50), waits until both run, then runs
# lfdemd_loadtest (bounded by REQUESTS and SECONDS), prints its JSON line, cancels the runs,
# stops the daemon with SIGTERM and removes the directory.
set -euo pipefail
build=${1:-build}
threads=${2:-4}
requests=${3:-20000}
seconds=${4:-15}
tmp=$(mktemp -d)
daemon_pid=""
cleanup() {
  if [ -n "$daemon_pid" ]; then kill -TERM "$daemon_pid" 2>/dev/null || true; wait "$daemon_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

"$build/lfdemd" --data-dir "$tmp/data" --listen 127.0.0.1:0 --port-file "$tmp/port" \
  --workers 2 2>"$tmp/lfdemd.log" &
daemon_pid=$!
for _ in $(seq 100); do [ -s "$tmp/port" ] && break; sleep 0.05; done
url="http://127.0.0.1:$(cat "$tmp/port")"
ctl() { "$build/lfdemctl" --server "$url" "$@"; }

ids=()
for seed in 1 2; do
  cat >"$tmp/spec$seed.json" <<JSON
{"configuration": {"generate": {"particles": 100, "phi": 0.5, "size_ratio": 1.4,
                                "large_fraction": 0.5, "seed": $seed}},
 "control": {"stress": 1.0}, "strain": 50, "output": {"every_strain": 0.01}}
JSON
  ids+=("$(ctl submit "$tmp/spec$seed.json" | awk '{print $3}')")
done
for _ in $(seq 200); do
  running=$(ctl --json list --state running | grep -c '"id"' || true)
  [ "$running" -ge 2 ] && break
  sleep 0.1
done
echo "jobs running: ${ids[*]} (lfdemd $url, 2 workers, $(nproc) cores)" >&2
"$build/lfdemd_loadtest" --server "$url" --job "${ids[0]}" --threads "$threads" \
  --requests "$requests" --seconds "$seconds"
for id in "${ids[@]}"; do ctl cancel "$id" >/dev/null; done
