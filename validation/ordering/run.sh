#!/usr/bin/env bash
# The paper's ordering finding (Figs. 7, 8, 11), small: submits study.json (delta 3, phi 0.57,
# N 500, 15 strain units; zeta 0.85 and 0.5 at sigma/sigma0 0.1) as one sweep to a running
# lfdemd, adds the point zeta 0.85 at sigma/sigma0 100 to the same sweep, follows it to the end,
# then analyze.py writes next to this script
#   summary.json       per point: psi_large and psi_small (first frame, steady mean, baseline,
#                      N_s), the relaxation fit of eta_r, <dz^2> of the large particles
#   ordering.png       psi_large, eta_r with its fit, and the large particles' <dz^2> against strain
#   frames.png         the x-z slab of the zeta 0.85, sigma 0.1 run at its first and last frame
# Usage: validation/ordering/run.sh [BUILD_DIR]   (server: $LFDEM_SERVER or 127.0.0.1:8080)
# Safe to re-run: the sweep is submitted with a fixed Idempotency-Key and the extra point is
# added only if missing.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
TOP="$(cd "$HERE/../.." && pwd)"
BUILD="${1:-$TOP/build}"
SERVER="${LFDEM_SERVER:-http://127.0.0.1:8080}"
CTL=("$BUILD/lfdemctl" --server "$SERVER")
ID=$("${CTL[@]}" --json sweep submit "$HERE/study.json" --idempotency-key ordering-v1 |
     /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
echo "sweep $ID on $SERVER"
# The third point (zeta 0.85 at sigma 100) is not on the 2 x 1 grid: add it as an explicit point
# (the route skips combinations the sweep already has).
curl -fsS -X POST -H 'Content-Type: application/json' \
     -d '{"points": [{"configuration.generate.large_fraction": 0.85, "control.stress": 100}]}' \
     "$SERVER/v1/sweeps/$ID/points" >/dev/null
"${CTL[@]}" sweep watch "$ID" || true
PYTHONPATH="$TOP/client/python" LFDEM_SERVER="$SERVER" /usr/bin/python3 "$HERE/analyze.py" "$ID" "$HERE"
