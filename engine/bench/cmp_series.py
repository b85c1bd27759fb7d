"""Compares two timeseries.csv files value by value on the columns they share (parsed as
doubles, so a number written in another text form but the same value counts as equal):
    /usr/bin/python3 engine/bench/cmp_series.py OLD/timeseries.csv NEW/timeseries.csv
Prints the rows, the common columns and how many values differ (and the first few), then the
largest relative difference |a - b| / max(|a|, |b|) and the column and row where it is."""
import csv, sys
def load(p):
    with open(p) as f:
        rows = [r for r in csv.reader(l for l in f if not l.startswith('#'))]
    return rows[0], [[float(x) for x in r] for r in rows[1:]]
ha, a = load(sys.argv[1]); hb, b = load(sys.argv[2])
common = [c for c in ha if c in hb]
ia = [ha.index(c) for c in common]; ib = [hb.index(c) for c in common]
assert len(a) == len(b), (len(a), len(b))
diff = [(r, c) for r in range(len(a)) for c, i, j in zip(common, ia, ib) if a[r][i] != b[r][j]]
print("%d rows x %d common columns: %d values differ%s" % (len(a), len(common), len(diff), (" first " + str(diff[:3])) if diff else ""))
worst = (0.0, None, None)
for r in range(len(a)):
    for c, i, j in zip(common, ia, ib):
        x, y = a[r][i], b[r][j]
        scale = max(abs(x), abs(y))
        d = abs(x - y) / scale if scale > 0 else 0.0
        if d > worst[0]:
            worst = (d, c, r)
print("largest relative difference %.3g (column %s, row %s)" % worst)
