#!/usr/bin/env bash
# Issue 19, item 1, "the same answers" over a steady state: the same N = 200 specs (phi 0.57,
# delta 3, zeta 0.5, seed 1, kn = max(2000, 500 sigma/sigma0)) at sigma/sigma0 = 0.1 and 10, run
# for 6 strain units by an OLD and a NEW lfdem (the two runs of a stress side by side, one core
# each), then the steady-state means over strain >= 1 (5 strain units) by the project's
# estimator (build/lfdem_steady: automatic blocking) and each difference NEW - OLD in units of
# the combined standard error sqrt(SE_old^2 + SE_new^2).
#   validation/steady_h19/run.sh OLD_LFDEM NEW_LFDEM LFDEM_STEADY OUT_DIR
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: $0 OLD_LFDEM NEW_LFDEM LFDEM_STEADY OUT_DIR" >&2
  exit 2
fi
old=$1 new=$2 steady=$3 out=$4
here="$(cd "$(dirname "$0")" && pwd)"
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
mkdir -p "$out"
STRESSES="0.1 10" "$here/../../engine/bench/speed_specs.sh" "$new" "$out/cases" 200:6
# SEQUENTIAL=1 runs one at a time (when the other core is busy).
for s in 0.1 10; do
  for b in old new; do
    bin=$old; [ $b = new ] && bin=$new
    "$bin" run "$out/cases/N200_s$s.json" --out "$out/${b}_s$s" > "$out/${b}_s$s.log" 2>&1 &
    [ -n "${SEQUENTIAL:-}" ] && wait
  done
  wait
done
cols=eta_r,N2,pressure,contacts_per_particle
for s in 0.1 10; do
  echo "# sigma/sigma0 = $s"
  "$steady" --discard 1 --columns="$cols" -- "$out/old_s$s/timeseries.csv" "$out/new_s$s/timeseries.csv" |
    tee "$out/steady_s$s.txt"
  /usr/bin/python3 - "$out/steady_s$s.txt" <<'PY'
import sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) < 5 or f[0] == "file" or line.startswith("#"):
        continue
    rows[(f[0].split("/")[-2][:3], f[1])] = (float(f[3]), float(f[4]))
for col in ("eta_r", "N2", "pressure", "contacts_per_particle"):
    (mo, so), (mn, sn) = rows[("old", col)], rows[("new", col)]
    se = (so * so + sn * sn) ** 0.5
    diff = f"diff = {(mn - mo) / se:+.2f} combined SE" if se > 0 else (
        "equal" if mn == mo else f"diff = {mn - mo:+.3g} with no error")
    print(f"{col:24s} old {mo:10.4g} +- {so:8.3g}  new {mn:10.4g} +- {sn:8.3g}  {diff}")
PY
done
