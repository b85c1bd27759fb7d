#!/usr/bin/env bash
# Makes docs/dashboard-*.png: runs a real lfdemd on loopback with a fresh data directory,
# submits a small real sweep (3 phi x 4 stresses, N = 60, 2 strain units), waits for it, and
# photographs the job list, one job's page and the sweep's page with headless Chromium.
#
#   docs/make-screenshots.sh [BUILD_DIR]      # default: build; about 12 minutes on 2 busy cores
#
# Needs curl, chromium and /usr/bin/python3 (deploy/install-deps.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../build}" && pwd)
tmp=$(mktemp -d)
pid=""
cleanup() { if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi; rm -rf "$tmp"; }
trap cleanup EXIT

"$build/lfdemd" --data-dir "$tmp/data" --listen 127.0.0.1:0 --port-file "$tmp/port" \
  --workers 2 2> "$tmp/lfdemd.log" &
pid=$!
for _ in $(seq 100); do [ -s "$tmp/port" ] && break; sleep 0.1; done
url="http://127.0.0.1:$(cat "$tmp/port")"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"; }

cat > "$tmp/sweep.json" <<'SPEC'
{
  "name": "screenshot sweep",
  "base": {
    "configuration": {"generate": {"particles": 60, "phi": 0.5, "size_ratio": 1.4,
                                   "large_fraction": 0.5, "seed": 1}},
    "control": {"stress": 1.0},
    "strain": 2.0,
    "output": {"every_strain": 0.02, "checkpoint_every_strain": 1.0},
    "analysis": {"discard_strain": 0.5}
  },
  "axes": {"control.stress": [0.3, 1, 10, 50], "configuration.generate.phi": [0.48, 0.52, 0.55]},
  "replicas": 1
}
SPEC
sweep=$(curl -sf -X POST -H 'Content-Type: application/json' --data @"$tmp/sweep.json" \
        "$url/v1/sweeps" | json 'd["id"]')
echo "sweep $sweep at $url" >&2
while :; do
  left=$(curl -sf "$url/v1/sweeps/$sweep" |
         json 'sum(p["state"] in ("queued","running") for p in d["points"])')
  [ "$left" = 0 ] && break
  echo "  $left points to go" >&2
  sleep 5
done
job=$(curl -sf "$url/v1/sweeps/$sweep" | json 'd["points"][-1]["job_id"]')

shoot() {  # URL-fragment output-name height
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --hide-scrollbars --user-data-dir="$tmp/profile-$2" --virtual-time-budget=10000 \
    --window-size=1400,"$3" --screenshot="$here/$2.png" "$url/$1" 2> "$tmp/chromium-$2.log"
  echo "wrote docs/$2.png" >&2
}
shoot "#/" dashboard-jobs 900
shoot "#/jobs/$job" dashboard-job 1000
shoot "#/sweeps/$sweep" dashboard-sweep 1500
