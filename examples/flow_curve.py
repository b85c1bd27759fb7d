#!/usr/bin/python3
"""Flow curve of an lfdem sweep, outside lfdem: a worked example for rheologists.

Reads a sweep table (CSV from GET /v1/sweeps/{id}/table?format=csv or
`lfdemctl sweep table ID --csv F`) and, optionally, one job's results.h5
(GET /v1/jobs/{id}/files/results.h5), and writes a PNG with

  * eta_r against sigma/sigma0 on log axes, one curve per value of the other axes
    (phi, delta, zeta, ...), with the standard errors as error bars;
  * eta_r against strain from the job's results.h5 (its time series).

    /usr/bin/python3 examples/flow_curve.py table.csv --results results.h5 --out flow.png

The table has the columns point, <axis paths in order>, replica, job_id, state, strain,
stopped, error, then q_mean, q_std_error, q_drift for every quantity q of /result. Replicas of
a point are averaged; their errors combine as sqrt(sum se^2)/k. Rows without an eta_r mean
(a failed or unstarted point) are left out and counted. results.h5 holds one 1-D float64
dataset per time-series column under /timeseries (strain, eta_r, N1, ...; the group's "rows"
attribute is the committed row count); the file's attributes hold the run spec (JSON text,
"spec"), the column list ("columns") and "format_version".

Needs Debian's python3-h5py and python3-matplotlib. Prints one summary line,
"curves=K points=P skipped=S series_rows=R", and exits 2 with a message on bad input.
"""
import argparse
import csv
import json
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STRESS = "control.stress"
FIXED = ("point", "replica", "job_id", "state", "strain", "stopped", "error")
SHORT = {"configuration.generate.phi": "φ", "configuration.generate.size_ratio": "δ",
         "configuration.generate.large_fraction": "ζ", "model.friction": "μ"}


class BadInput(Exception):
    pass


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def read_table(path):
    """The rows as dicts and the axis columns (those between 'point' and 'replica')."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        columns = reader.fieldnames or []
        rows = list(reader)
    for need in ("point", "replica", "eta_r_mean", "eta_r_std_error", STRESS):
        if need not in columns:
            raise BadInput(f"{path}: no column {need!r} (is this a sweep table with a "
                           f"{STRESS} axis?)")
    axes = columns[columns.index("point") + 1:columns.index("replica")]
    return rows, axes


def curves(rows, axes, quantity="eta_r"):
    """{label: [(sigma, mean, error)]} with replicas averaged; and the rows skipped."""
    others = [a for a in axes if a != STRESS]
    groups = defaultdict(lambda: defaultdict(list))
    skipped = 0
    for r in rows:
        mean, se, sigma = (number(r[quantity + "_mean"]), number(r[quantity + "_std_error"]),
                           number(r[STRESS]))
        if mean is None or sigma is None:
            skipped += 1
            continue
        label = ", ".join(f"{SHORT.get(a, a)} = {r[a]}" for a in others) or quantity
        groups[label][sigma].append((mean, se or 0.0))
    out = {}
    for label, by_sigma in groups.items():
        pts = []
        for sigma in sorted(by_sigma):
            vals = by_sigma[sigma]
            k = len(vals)
            pts.append((sigma, sum(m for m, _ in vals) / k,
                        math.sqrt(sum(s * s for _, s in vals)) / k))
        out[label] = pts
    return out, skipped


def read_series(path):
    """strain and eta_r from a job's results.h5, and a title made from its spec."""
    import h5py

    with h5py.File(path, "r") as f:
        if "timeseries" not in f:
            raise BadInput(f"{path}: no /timeseries group (not an lfdem results.h5?)")
        g = f["timeseries"]
        n = int(g.attrs.get("rows", len(g["strain"])))
        strain, eta = g["strain"][:n], g["eta_r"][:n]
        raw = f.attrs.get("spec", b"{}")
        text = raw.decode() if isinstance(raw, bytes) else str(raw)
        try:
            spec = json.loads(text)
        except ValueError:
            spec = {}
    gen = spec.get("configuration", {}).get("generate", {})
    control = spec.get("control", {})
    bits = [f"φ = {gen['phi']}" if "phi" in gen else "",
            f"σ/σ0 = {control['stress']}" if "stress" in control else "",
            f"N = {gen['particles']}" if "particles" in gen else ""]
    return strain, eta, ", ".join(b for b in bits if b)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("table", help="sweep table, CSV")
    ap.add_argument("--results", help="a job's results.h5 for the eta_r(strain) panel")
    ap.add_argument("--out", default="flow_curve.png", help="PNG to write")
    args = ap.parse_args(argv)
    try:
        rows, axes = read_table(args.table)
        flow, skipped = curves(rows, axes)
        if not flow:
            raise BadInput(f"{args.table}: no row has an eta_r_mean to plot")
        series = read_series(args.results) if args.results else None
    except (BadInput, OSError) as e:
        print(f"flow_curve.py: {e}", file=sys.stderr)
        return 2

    panels = 2 if series else 1
    fig, axs = plt.subplots(1, panels, figsize=(6.0 * panels, 4.5), squeeze=False)
    ax = axs[0][0]
    for label, pts in flow.items():
        xs, ys, es = zip(*pts)
        ax.errorbar(xs, ys, yerr=es, marker="o", ms=4, capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("σ/σ0")
    ax.set_ylabel("η_r")
    ax.set_title("Flow curves")
    ax.legend(fontsize="small")
    rows_plotted = 0
    if series:
        strain, eta, title = series
        rows_plotted = len(strain)
        ax2 = axs[0][1]
        ax2.plot(strain, eta, lw=1)
        ax2.set_xlabel("strain")
        ax2.set_ylabel("η_r")
        ax2.set_title("η_r against strain" + (f" ({title})" if title else ""))
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    points = sum(len(p) for p in flow.values())
    print(f"curves={len(flow)} points={points} skipped={skipped} series_rows={rows_plotted}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
