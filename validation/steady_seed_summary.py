#!/usr/bin/python3
"""Per-seed differences new - old of lfdem_steady's means, in combined standard errors, and the
seed-averaged difference with its error, from `lfdem_steady` output on stdin."""
import math
import re
import sys

rows = {}
for line in sys.stdin:
    f = line.split()
    if len(f) < 5 or not f[0].endswith(".csv"):
        continue
    m = re.match(r"(old|new)-seed(\d+)/", f[0])
    if not m:
        continue
    rows[(m.group(1), int(m.group(2)), f[1])] = (float(f[3]), float(f[4]))
seeds = sorted({s for (_, s, _) in rows if ("old", s, "eta_r") in rows and ("new", s, "eta_r") in rows})
for col in ("eta_r", "N2", "contacts_per_particle"):
    diffs, vars_ = [], []
    for s in seeds:
        (mo, eo), (mn, en) = rows[("old", s, col)], rows[("new", s, col)]
        d, c = mn - mo, math.hypot(eo, en)
        diffs.append(d)
        vars_.append(c * c)
        print(f"seed {s}  {col:22s} old {mo:9.4g} +- {eo:7.3g}  new {mn:9.4g} +- {en:7.3g}  "
              f"diff {d:+9.3g} = {d / c:+5.2f} combined SE")
    md = sum(diffs) / len(diffs)
    se = math.sqrt(sum(vars_)) / len(diffs)
    print(f"mean over {len(seeds)} seeds {col:22s} diff {md:+9.3g} +- {se:7.3g} = {md / se:+5.2f} SE")
