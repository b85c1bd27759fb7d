#!/usr/bin/env bash
# Makes docs/dashboard-*.png: runs a real lfdemd on loopback with a fresh data directory and
# photographs its pages with headless Chromium:
#   jobs, job, sweep       a small real sweep (3 phi x 4 stresses, N = 60, 2 strain units): the
#                          job list, one job's page and the sweep's page;
#   job-log                a job continued from that sweep's last job (configuration.from_job,
#                          0.5 strain units): its page with the eta_r axis logarithmic (?log=1),
#                          the discard window shaded, the link to its parent and its downloads;
#   particles-layered      a job's page with its particle view on a constructed layered start
#                          (configuration.inline: 48 large and 48 small particles on square
#                          grids in alternating planes normal to z, spacing 4 a_s; phi 0.44)
#                          after 0.2 strain units at sigma/sigma0 = 1;
#   particles-disordered   the same for a generated random start (N = 200, phi 0.55) after 1
#                          strain unit.
#
#   docs/make-screenshots.sh [BUILD_DIR] [all|particles]   # default: build all; all takes
#                                                          # about 15 minutes on 2 busy cores
#
# Needs curl, chromium and /usr/bin/python3 (deploy/install-deps.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../build}" && pwd)
parts=${2:-all}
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

shoot() {  # URL-fragment output-name height
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --hide-scrollbars --user-data-dir="$tmp/profile-$2" --virtual-time-budget=10000 \
    --window-size=1400,"$3" --screenshot="$here/$2.png" "$url/$1" 2> "$tmp/chromium-$2.log"
  echo "wrote docs/$2.png" >&2
}
submit_wait() {  # spec-file; prints the job id once the job has ended
  local id
  id=$(curl -sf -X POST -H 'Content-Type: application/json' --data @"$1" "$url/v1/jobs" |
       json 'd["id"]')
  while :; do
    state=$(curl -sf "$url/v1/jobs/$id" | json 'd["state"]')
    case "$state" in queued|running) sleep 2 ;; *) break ;; esac
  done
  echo "job $id $state" >&2
  echo "$id"
}

if [ "$parts" = all ]; then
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
shoot "#/" dashboard-jobs 900
shoot "#/jobs/$job" dashboard-job 1100
shoot "#/sweeps/$sweep" dashboard-sweep 2000
cat > "$tmp/child.json" <<SPEC
{"name": "continued", "configuration": {"from_job": "$job"}, "control": {"stress": 10.0},
 "strain": 0.5, "output": {"every_strain": 0.01, "checkpoint_every_strain": 0.5},
 "analysis": {"discard_strain": 0.2}}
SPEC
child=$(submit_wait "$tmp/child.json")
shoot "#/jobs/$child?log=1" dashboard-job-log 1000
fi

# The layered start: large particles (a = 1.4) at z = 2, 6, 10 and small ones (a = 1) at
# z = 0, 4, 8, each plane a 4 x 4 grid of spacing 3 in x and y, the large grid offset by 1.5
# in x: the closest small-large pair is sqrt(1.5^2 + 2^2) = 2.5 > 2.4 apart. Rows of both
# species lie at y = 6 = Ly/2, the slab the dashboard draws.
/usr/bin/python3 - "$tmp/layered.json" <<'PY'
import json, math, sys
L, small, large = 12.0, [], []
for plane in range(3):
    for i in range(4):
        for j in range(4):
            large.append((1.5 + 3 * i, 3.0 * j, 2.0 + 4 * plane))
            small.append((3.0 * i, 3.0 * j, 4.0 * plane))
vf1 = len(small) * 4 / 3 * math.pi / L**3
vf2 = len(large) * 4 / 3 * math.pi * 1.4**3 / L**3
lines = ["# np1 np2 vf lx ly lz vf1 vf2 disp",
         "# %d %d %.6f %g %g %g %.6f %.6f 0" % (len(small), len(large), vf1 + vf2, L, L, L, vf1, vf2)]
lines += ["%g %g %g 1" % p for p in small] + ["%g %g %g 1.4" % p for p in large]
spec = {"name": "layered start", "configuration": {"inline": "\n".join(lines) + "\n"},
        "control": {"stress": 1.0}, "strain": 0.2,
        "output": {"every_strain": 0.01, "checkpoint_every_strain": 0.2,
                   "snapshot_every_strain": 0.02},
        "analysis": {"discard_strain": 0.1}}
json.dump(spec, open(sys.argv[1], "w"))
PY
cat > "$tmp/disordered.json" <<'SPEC'
{"name": "random start",
 "configuration": {"generate": {"particles": 200, "phi": 0.55, "size_ratio": 1.4,
                                "large_fraction": 0.5, "seed": 3}},
 "control": {"stress": 1.0}, "strain": 1.0,
 "output": {"every_strain": 0.01, "checkpoint_every_strain": 0.5, "snapshot_every_strain": 0.05},
 "analysis": {"discard_strain": 0.5}}
SPEC
layered=$(submit_wait "$tmp/layered.json")
disordered=$(submit_wait "$tmp/disordered.json")
shoot "#/jobs/$layered" dashboard-particles-layered 2000
shoot "#/jobs/$disordered" dashboard-particles-disordered 2000
