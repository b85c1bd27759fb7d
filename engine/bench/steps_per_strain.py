"""Steps per strain of finished runs, and what the step rule makes of them (issue 19, item 4):
    /usr/bin/python3 engine/bench/steps_per_strain.py [--from S] [--to S] RUN_DIR ...
Each RUN_DIR holds the timeseries.csv and spec.json of `lfdem run`. Over the rows with
FROM <= strain <= TO: steps per strain (from the steps column), the mean of
max_velocity / shear_rate (the fastest non-affine speed in units of a_s times the shear rate,
at the output points), that mean divided by integrator.disp_max (what the steps per strain
would be if every step were set by dt = disp_max / v_max with v_max as sampled), the mean dt
(t0), the mean contact number Z and the mean eta_r."""
import csv, json, os, sys

args = sys.argv[1:]
lo, hi = 0.0, float("inf")
while args and args[0].startswith("--"):
    opt, val = args[0], float(args[1])
    args = args[2:]
    if opt == "--from": lo = val
    elif opt == "--to": hi = val
    else: sys.exit("unknown option " + opt)
print("%-28s %7s %9s %6s %6s %12s %8s %11s %9s %6s %7s" % (
    "run", "stress", "disp_max", "from", "to", "steps/strain", "v/rate", "v/rate/dm", "dt_t0",
    "Z", "eta_r"))
for d in args:
    spec = json.load(open(os.path.join(d, "spec.json")))
    dm = spec.get("integrator", {}).get("disp_max", 1e-3)
    stress = spec["control"].get("stress", float("nan"))
    rows = [r for r in csv.DictReader(open(os.path.join(d, "timeseries.csv")))
            if lo - 1e-9 <= float(r["strain"]) <= hi + 1e-9]
    if len(rows) < 3:
        print("%-28s too few rows in [%g, %g]" % (d, lo, hi))
        continue
    s0, s1 = float(rows[0]["strain"]), float(rows[-1]["strain"])
    steps = (float(rows[-1]["steps"]) - float(rows[0]["steps"])) / (s1 - s0)
    body = rows[1:]
    mean = lambda f: sum(f(r) for r in body) / len(body)
    vr = mean(lambda r: float(r["max_velocity"]) / float(r["shear_rate"]))
    dt = mean(lambda r: float(r["dt"]))
    z = mean(lambda r: float(r["contacts_per_particle"]))
    eta = mean(lambda r: float(r["eta_r"]))
    print("%-28s %7g %9g %6.2f %6.2f %12.0f %8.2f %11.0f %9.2e %6.2f %7.1f" % (
        os.path.basename(os.path.normpath(d))[:28], stress, dm, s0, s1, steps, vr, vr / dm, dt, z, eta))
