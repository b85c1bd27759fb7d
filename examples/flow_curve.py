#!/usr/bin/python3
"""Flow curve of an lfdem sweep, outside lfdem: a worked example for rheologists.

Reads a sweep table (CSV from GET /v1/sweeps/{id}/table?format=csv or
`lfdemctl sweep table ID --csv F`) and, optionally, one job's results.h5
(GET /v1/jobs/{id}/files/results.h5), and writes a PNG with

  * eta_r against the measured sigma/sigma0 on log axes, one curve per value of the other
    axes (phi, delta, zeta, ...), with the standard errors of both as error bars;
  * the measured shear rate against sigma/sigma0, the same curves;
  * eta_r against strain from the job's results.h5 (its time series).

A stress-controlled sweep (a control.stress axis) and a rate-controlled one (control.rate)
plot alike: every row has the measured stress (shear_stress_mean) and rate
(shear_rate_mean) with their errors, whichever was imposed.

    /usr/bin/python3 examples/flow_curve.py table.csv --results results.h5 --out flow.png

The table has the columns point, <axis paths in order>, replica, replicas, job_id, state,
strain, stopped, error, then q_mean, q_std_error, q_drift for every quantity q of /result.
A sweep with replicas has one aggregated row per point (replicas = the count pooled, the
daemon's mean and error); those rows are plotted and the replicas' own rows are not. Rows
without an eta_r mean (a failed or unstarted point) are left out and counted. results.h5 holds one 1-D float64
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

CONTROLS = ("control.stress", "control.rate")  # the imposed axis, one of these
FIXED = ("point", "replica", "replicas", "job_id", "state", "strain", "stopped", "error")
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
    """The rows to plot as dicts and the axis columns (those between 'point' and 'replica')."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        columns = reader.fieldnames or []
        rows = list(reader)
    for need in ("point", "replica", "eta_r_mean", "eta_r_std_error", "shear_stress_mean",
                 "shear_rate_mean"):
        if need not in columns:
            raise BadInput(f"{path}: no column {need!r} (is this a sweep table?)")
    axes = columns[columns.index("point") + 1:columns.index("replica")]
    if not any(a in axes for a in CONTROLS):
        raise BadInput(f"{path}: no control.stress or control.rate axis: nothing to draw a "
                       "flow curve along")
    if "replicas" in columns and any(r["replicas"] for r in rows):
        rows = [r for r in rows if r["replicas"]]
    return rows, axes


def curves(rows, axes, quantity="eta_r"):
    """{label: [(sigma, sigma_se, mean, error)]} along the measured stress; and the rows
    skipped."""
    others = [a for a in axes if a not in CONTROLS]
    groups = defaultdict(list)
    skipped = 0
    for r in rows:
        mean, se = number(r[quantity + "_mean"]), number(r[quantity + "_std_error"])
        sigma, sigma_se = number(r["shear_stress_mean"]), number(r["shear_stress_std_error"])
        if mean is None or sigma is None or sigma <= 0:
            skipped += 1
            continue
        label = ", ".join(f"{SHORT.get(a, a)} = {r[a]}" for a in others) or quantity
        groups[label].append((sigma, sigma_se or 0.0, mean, se or 0.0))
    return {label: sorted(pts) for label, pts in groups.items()}, skipped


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
        rate, _ = curves(rows, axes, "shear_rate")
        if not flow:
            raise BadInput(f"{args.table}: no row has an eta_r_mean to plot")
        series = read_series(args.results) if args.results else None
    except (BadInput, OSError) as e:
        print(f"flow_curve.py: {e}", file=sys.stderr)
        return 2

    panels = 3 if series else 2
    fig, axs = plt.subplots(1, panels, figsize=(6.0 * panels, 4.5), squeeze=False)
    for ax, data, ylabel, title in ((axs[0][0], flow, "η_r", "Flow curves"),
                                    (axs[0][1], rate, "γ̇/γ̇0", "Shear rate")):
        for label, pts in data.items():
            xs, xes, ys, es = zip(*pts)
            ax.errorbar(xs, ys, xerr=xes, yerr=es, marker="o", ms=4, capsize=3, label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("σ/σ0 (measured)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(fontsize="small")
    rows_plotted = 0
    if series:
        strain, eta, title = series
        rows_plotted = len(strain)
        ax2 = axs[0][2]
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
