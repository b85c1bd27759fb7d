#!/usr/bin/env bash
# Calibration: 9c3518b against itself with disp_max 1e-3 -> 1.00001e-3 (a change far below any
# physical effect, which chaos grows into an independent trajectory), seeds 1-3, sigma 10.
set -euo pipefail
# Usage: OLD=9c3518b/lfdem NEW=this/lfdem OUT=run.sh's OUT_DIR validation/steady_h19/calibration.sh (runs in the current directory)
: "${OLD:?}" "${NEW:?}"
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
cp "$OUT/cases/N200.dat" N200_seed1.dat
for seed in 1 2 3; do
  cat > cal_seed$seed.json <<JSON
{"configuration": {"file": "N200_seed$seed.dat"}, "control": {"stress": 10}, "strain": 6, "output": {"every_strain": 0.01}, "integrator": {"disp_max": 0.00100001}}
JSON
  "$OLD" run cal_seed$seed.json --out oldcal_seed$seed > oldcal_seed$seed.log 2>&1
done
