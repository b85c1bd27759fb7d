#!/usr/bin/env bash
# The runs behind validation/step_size/README.md (issue 19, item 4), in DIR:
#   validation/step_size/run.sh LFDEM DIR
# Six N = 200 runs of 7 strains (sigma/sigma0 = 0.1 and 10, integrator.disp_max = 1e-3, 2e-3,
# 5e-3), the step-count runs at sigma/sigma0 = 0.01 and 1 (1.5 strains) and 100 (0.8), and one at
# sigma/sigma0 = 10 with model.contact_relaxation_time = 5e-4; then the tables.
set -euo pipefail
lfdem=$1 dir=$2
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
mkdir -p "$dir"
cp "$here"/specs/*.json "$dir"/
cd "$dir"
[ -f N200.dat ] || "$lfdem" generate --particles 200 --phi 0.57 --size-ratio 3 --large-fraction 0.5 \
    --seed 1 -o N200.dat
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
for spec in *.json; do  # N200_s100 ran to strain 0.8 only (see README)
  c=${spec%.json}
  [ -f "out_$c/timeseries.csv" ] && continue
  /usr/bin/time -f "%e s wall %U s user %M KiB" -o "time_$c.txt" nice -n 5 "$lfdem" run "$spec" --out "out_$c"
done
"$src/build/lfdem_steady" out_s{0.1,10}_d{1e-3,2e-3,5e-3}/timeseries.csv --discard 2 \
    --columns eta_r,N2,contacts_per_particle
python3 "$src/engine/bench/steps_per_strain.py" --from 2 out_s{0.1,10}_d*
python3 "$src/engine/bench/steps_per_strain.py" --from 0.5 out_N200_s0.01 out_N200_s1 out_N200_s100
python3 "$src/engine/bench/steps_per_strain.py" --from 0 --to 0.1 out_s0.1_d1e-3 out_s10_d1e-3
python3 "$src/engine/bench/steps_per_strain.py" --from 0.3 --to 0.69 out_s10_tau5e-4 out_s10_d1e-3
for t in time_*.txt; do echo "$t: $(cat "$t")"; done
