#!/usr/bin/env bash
# validation/paper-small's study (delta 3, zeta 0.5, N = 200) as an adaptive jamming study:
# submits it to a running lfdemd with `lfdemctl study jamming`, follows it until it stops, then
# writes next to this script
#   study.json   the study document (decisions with their reasons, both fits, core-hours)
#   table.csv    its sweep's table
# Usage: validation/paper-study/run.sh [BUILD_DIR] [BUDGET_CORE_HOURS]
#        (server: $LFDEM_SERVER or http://127.0.0.1:8080; budget default 0.8)
# The windows are paper-small's: frictionless 0.1..0.3 (runs at sigma/sigma0 = 0.173) and
# frictional 64..156.25 (runs at sigma/sigma0 = 100, the stress paper-small fitted phi_Jmu at).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
TOP="$(cd "$HERE/../.." && pwd)"
BUILD="${1:-$TOP/build}"
BUDGET="${2:-0.8}"
SERVER="${LFDEM_SERVER:-http://127.0.0.1:8080}"
CTL=("$BUILD/lfdemctl" --server "$SERVER")

ID=$("${CTL[@]}" --json study jamming --base "$HERE/base.json" --name "paper-study d3 z0.5" \
       --phi-range 0.5 0.66 --frictionless 0.1 0.3 --frictional 64 156.25 \
       --target-error 0.005 --budget-core-hours "$BUDGET" |
     /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
echo "study $ID on $SERVER"
while :; do
  "${CTL[@]}" --json study show "$ID" > "$HERE/study.json"
  state=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state"])' \
            "$HERE/study.json")
  [ "$state" = running ] || break
  sleep 30
done
SWEEP=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["sweep"])' \
          "$HERE/study.json")
"${CTL[@]}" sweep table "$SWEEP" --csv "$HERE/table.csv"
"${CTL[@]}" study show "$ID"
