#!/usr/bin/env bash
# The paper's study, small: submits validation/paper-small/study.json as one sweep to a running
# lfdemd, follows it to the end, then writes next to this script
#   table.csv            the sweep table (one row per grid point, /result's means, errors, drift)
#   jamming.json         phi_J^0 (0.1 <= sigma/sigma0 <= 0.3) and phi_J^mu (sigma/sigma0 >= 70)
#   flow_curve.png       eta_r(sigma/sigma0), one curve per phi (examples/flow_curve.py)
# Usage: validation/paper-small/run.sh [BUILD_DIR]    (server: $LFDEM_SERVER or 127.0.0.1:8080)
# Re-running it is safe: the sweep is submitted with a fixed Idempotency-Key, so a second run
# follows the first sweep instead of starting another.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
TOP="$(cd "$HERE/../.." && pwd)"
BUILD="${1:-$TOP/build}"
SERVER="${LFDEM_SERVER:-http://127.0.0.1:8080}"
CTL=("$BUILD/lfdemctl" --server "$SERVER")

ID=$("${CTL[@]}" --json sweep submit "$HERE/study.json" --idempotency-key paper-small-v2 |
     /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
echo "sweep $ID on $SERVER"
"${CTL[@]}" sweep watch "$ID" || true   # exits 1 if a point failed; the table shows which
"${CTL[@]}" sweep table "$ID" --csv "$HERE/table.csv"

fit() {  # stress window -> the jamming-fit reply
  curl -fsS -X POST -H 'Content-Type: application/json' \
       -d "{\"sweep\": \"$ID\", \"stress_min\": $1, \"stress_max\": $2}" \
       "$SERVER/v1/analysis/jamming-fit"
}
{
  printf '{"sweep": "%s",\n "phi_J0": ' "$ID"; fit 0.1 0.3
  printf ',\n "phi_Jmu": '; fit 70 1000
  printf '}\n'
} > "$HERE/jamming.json"
/usr/bin/python3 - "$HERE/jamming.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for k in ("phi_J0", "phi_Jmu"):
    print(f"{k} = {d[k]['phi_j']:.4f} +- {d[k]['std_error']:.4f}")
PY
RESULTS="$("${CTL[@]}" --json sweep status "$ID" | /usr/bin/python3 -c '
import json, sys
pts = json.load(sys.stdin)["points"]
print(next(p["job_id"] for p in pts if p["state"] == "completed"))')"
"${CTL[@]}" download "$RESULTS" results.h5 -o "$HERE/example-results.h5" >/dev/null
/usr/bin/python3 "$TOP/examples/flow_curve.py" "$HERE/table.csv" \
    --results "$HERE/example-results.h5" --out "$HERE/flow_curve.png"
rm -f "$HERE/example-results.h5"
