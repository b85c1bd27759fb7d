#!/usr/bin/env bash
# Seeds 2 and 3 of validation/steady_h19 at sigma/sigma0 = 10 (one run at a time).
set -euo pipefail
# Usage: OLD=9c3518b/lfdem NEW=this/lfdem OUT=run.sh's OUT_DIR validation/steady_h19/seeds.sh (runs in the current directory)
: "${OLD:?}" "${NEW:?}"
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
for seed in 2 3; do
  "$NEW" generate --particles 200 --phi 0.57 --size-ratio 3 --large-fraction 0.5 --seed $seed -o N200_seed$seed.dat
  cat > s10_seed$seed.json <<JSON
{"configuration": {"file": "N200_seed$seed.dat"}, "control": {"stress": 10}, "strain": 6, "output": {"every_strain": 0.01}}
JSON
  "$OLD" run s10_seed$seed.json --out old_seed$seed > old_seed$seed.log 2>&1
  "$NEW" run s10_seed$seed.json --out new_seed$seed > new_seed$seed.log 2>&1
done
