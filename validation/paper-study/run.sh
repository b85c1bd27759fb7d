#!/usr/bin/env bash
# validation/paper-small's study (N = 200) as an adaptive jamming study: submits it to a running
# lfdemd with `lfdemctl study jamming`, follows it until it stops, then writes into OUT
#   study.json   the study document (decisions with their reasons, both fits, core-hours)
#   table.csv    its sweep's table
# Usage: validation/paper-study/run.sh [BUILD_DIR] [BUDGET_CORE_HOURS]
#   server  $LFDEM_SERVER or http://127.0.0.1:8080; budget default 0.8
#   DELTA, ZETA   size ratio and large-particle fraction put into base.json (default 3 and 0.5)
#   OUT     output directory (default d${DELTA}_z${ZETA} next to this script)
#   BASE    the base spec to start from (default base.json here)
#   SEED    the generator's seed put into base.json (default 1)
#   TARGET  target error on each phi_J (default 0.005)
#   STUDY   follow this existing study instead of submitting a new one (after a daemon restart)
# The windows are paper-small's: frictionless 0.1..0.3 (runs at sigma/sigma0 = 0.173) and
# frictional 64..156.25 (runs at sigma/sigma0 = 100, the stress paper-small fitted phi_Jmu at).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
TOP="$(cd "$HERE/../.." && pwd)"
BUILD="${1:-$TOP/build}"
BUDGET="${2:-0.8}"
DELTA="${DELTA:-3}"
ZETA="${ZETA:-0.5}"
SEED="${SEED:-1}"
TARGET="${TARGET:-0.005}"
OUT="${OUT:-$HERE/d${DELTA}_z${ZETA}}"
SERVER="${LFDEM_SERVER:-http://127.0.0.1:8080}"
CTL=("$BUILD/lfdemctl" --server "$SERVER")
PY=/usr/bin/python3
mkdir -p "$OUT"

if [ -z "${STUDY:-}" ]; then
  "$PY" - "${BASE:-$HERE/base.json}" "$OUT/base.json" "$DELTA" "$ZETA" "$SEED" <<'PYEOF'
import json, sys
spec = json.load(open(sys.argv[1]))
gen = spec["configuration"]["generate"]
gen["size_ratio"] = float(sys.argv[3])
gen["large_fraction"] = float(sys.argv[4])
gen["seed"] = int(sys.argv[5])
json.dump(spec, open(sys.argv[2], "w"), indent=1)
PYEOF
  STUDY=$("${CTL[@]}" --json study jamming --base "$OUT/base.json" \
            --name "paper-study d$DELTA z$ZETA seed $SEED target $TARGET" \
            --phi-range 0.5 0.66 --frictionless 0.1 0.3 --frictional 64 156.25 \
            --target-error "$TARGET" --budget-core-hours "$BUDGET" |
          "$PY" -c 'import json,sys; print(json.load(sys.stdin)["id"])')
fi
echo "study $STUDY on $SERVER, output in $OUT"
while :; do
  "${CTL[@]}" --json study show "$STUDY" > "$OUT/study.json.part"
  mv "$OUT/study.json.part" "$OUT/study.json"
  state=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["state"])' "$OUT/study.json")
  [ "$state" = running ] || break
  sleep 30
done
SWEEP=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["sweep"])' "$OUT/study.json")
"${CTL[@]}" sweep table "$SWEEP" --csv "$OUT/table.csv"
"${CTL[@]}" study show "$STUDY"
