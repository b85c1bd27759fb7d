#!/usr/bin/python3
"""Plot cost per step against N (before and after) from run_scaling.sh's CSV, with the fitted
power law ms/step = c N^p for each binary; prints the fits and the peak memory per N.

    /usr/bin/python3 validation/scaling/plot_scaling.py scaling.csv scaling.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fit(ns, ts):
    """Least-squares line through (log N, log t): returns (exponent, prefactor)."""
    xs = [math.log(n) for n in ns]
    ys = [math.log(t) for t in ts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    p = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return p, math.exp(my - p * mx)


def main(src, png):
    rows = list(csv.DictReader(open(src)))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for which, label, mark in (("old", "before (d30bc6c)", "o"), ("new", "after", "s")):
        sel = sorted((int(r["N"]), float(r["ms_per_step_cpu"]), float(r["max_rss_mb"]))
                     for r in rows if r["binary"] == which)
        if len(sel) < 2:
            continue
        ns, ts, mem = zip(*sel)
        p, c = fit(ns, ts)
        print(f"{which}: ms/step = {c:.3g} N^{p:.2f}   " +
              "  ".join(f"N={n}: {t:.1f} ms, {m:.0f} MB" for n, t, m in sel))
        ax.loglog(ns, ts, mark, label=f"{label}: N^{p:.2f}")
        ax.loglog(ns, [c * n ** p for n in ns], "-", color=ax.lines[-1].get_color(), alpha=0.5)
    ax.set_xlabel("N (particles)")
    ax.set_ylabel("CPU ms per step (one core)")
    ax.set_title("lfdem cost per step, phi = 0.57, delta = 3, sigma/sigma0 = 10")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
