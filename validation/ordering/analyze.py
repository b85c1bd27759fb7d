"""The ordering study's figures and numbers from a finished sweep (validation/ordering/run.sh).

Everything comes from the daemon's routes through lfdem_client: /structure (psi per species,
its random baseline, N_s), /timeseries (eta_r), /msd (<dz^2> of the large particles),
/analysis/relaxation-fit (eta_r = A exp(-B strain) + C) and /snapshots/{k} (the pictures).
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from lfdem_client import Client  # noqa: E402

ZETA = "configuration.generate.large_fraction"
SIGMA = "control.stress"


def label(values):
    return "zeta %.2f, sigma/sigma0 %g" % (values[ZETA], values[SIGMA])


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def point_summary(client, job, values, discard):
    structure = job.structure()
    frames = structure["frames"]
    strain = [f["strain"] for f in frames]
    steady = [f for f in frames if f["strain"] >= discard]
    psi = {}
    for s in ("small", "large"):
        psi[s] = {
            "first": frames[0]["psi"][s],
            "last": frames[-1]["psi"][s],
            "steady_mean": mean([f["psi"][s] for f in steady]),
            "baseline": frames[0]["psi_baseline"][s],
            "count": frames[0]["count"][s],
            "layer_spacing_last": frames[-1]["layer_spacing"][s],
        }
    rows = job.timeseries(["eta_r"], kind="lists")
    fit = client.relaxation_fit(job=job.id, column="eta_r", strain_min=0.0)
    msd = job.msd()
    dz2 = msd["species"]["large"]["z"]
    return {
        "job": job.id,
        "values": values,
        "frames": len(frames),
        "psi": psi,
        "relaxation_fit": {k: fit[k] for k in ("A", "B", "C", "std_errors", "rss", "points")},
        "eta_r_steady_mean": mean([v for g, v in zip(rows["strain"], rows["eta_r"]) if g >= discard]),
        "dz2_large_last": dz2[-1] if dz2 else None,
    }, {"strain": strain, "psi_large": [f["psi"]["large"] for f in frames],
        "psi_small": [f["psi"]["small"] for f in frames], "rows": rows, "fit": fit,
        "msd_strain": msd["strain"], "dz2_large": dz2}


def draw_frame(ax, frame, title):
    box = frame["box"]
    pos = frame["particles"]["position"]
    rad = frame["particles"]["radius"]
    a_large = max(rad)
    y_mid = box["Ly"] / 2
    circles, colours = [], []
    for p, a in zip(pos, rad):
        if abs(p[1] - y_mid) <= a_large:
            circles.append(Circle((p[0], p[2]), a))
            colours.append("#e08030" if a == a_large else "#3070c0")
    ax.add_collection(PatchCollection(circles, facecolors=colours, edgecolors="k", linewidths=0.3))
    ax.set_xlim(0, box["Lx"])
    ax.set_ylim(0, box["Lz"])
    ax.set_aspect("equal")
    ax.set_xlabel("x (flow) / a_s")
    ax.set_ylabel("z (gradient) / a_s")
    ax.set_title(title, fontsize=9)


def main():
    sweep_id, out = sys.argv[1], sys.argv[2]
    client = Client()
    sweep = client.sweep(sweep_id)
    doc = sweep.refresh()
    summaries, series = [], []
    for p in doc["points"]:
        if p["state"] != "completed":
            print("point %d (%s) is %s: left out" % (p["index"], p.get("values"), p["state"]))
            continue
        job = client.job(p["job_id"])
        values = p["values"] if isinstance(p["values"], dict) else json.loads(p["values"])
        spec = job.refresh()["spec"]
        spec = json.loads(spec) if isinstance(spec, str) else spec
        discard = spec["analysis"]["discard_strain"]
        s, data = point_summary(client, job, values, discard)
        summaries.append(s)
        series.append((values, data))
    with open(out + "/summary.json", "w") as f:
        json.dump({"sweep": sweep_id, "points": summaries}, f, indent=1)

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for values, d in series:
        lab = label(values)
        axes[0].plot(d["strain"], d["psi_large"], "o-", ms=3, label=lab)
        axes[1].plot(d["rows"]["strain"], d["rows"]["eta_r"], lw=0.6, label=lab)
        fit = d["fit"]
        g = d["rows"]["strain"]
        axes[1].plot(g, [fit["A"] * math.exp(-fit["B"] * x) + fit["C"] for x in g], "k--", lw=1)
        axes[2].plot(d["msd_strain"], d["dz2_large"], label=lab)
    for s, line in zip(summaries, axes[0].get_lines()):
        axes[0].axhline(s["psi"]["large"]["baseline"], color=line.get_color(), ls=":",
                        label="random baseline, N_l %d" % s["psi"]["large"]["count"])
    axes[0].set_xlabel("strain")
    axes[0].set_ylabel("psi_large")
    axes[1].set_xlabel("strain")
    axes[1].set_ylabel("eta_r (dashed: A exp(-B strain) + C)")
    axes[1].set_yscale("log")
    axes[2].set_xlabel("strain")
    axes[2].set_ylabel("<dz^2> large / a_s^2")
    axes[2].set_yscale("log")
    axes[2].set_xscale("log")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out + "/ordering.png", dpi=110)

    target = next((s for s in summaries if abs(s["values"][ZETA] - 0.85) < 1e-9
                   and abs(s["values"][SIGMA] - 0.1) < 1e-9), None)
    if target:
        job = client.job(target["job"])
        snaps = job.snapshots()
        first, last = snaps[0], snaps[-1]
        fig, axes = plt.subplots(1, 2, figsize=(11, 5.5))
        for ax, info in zip(axes, (first, last)):
            frame = job.snapshot(info["index"])
            draw_frame(ax, frame, "%s, strain %.1f (slab |y - Ly/2| <= a_l)" %
                       (label(target["values"]), frame["strain"]))
        fig.tight_layout()
        fig.savefig(out + "/frames.png", dpi=110)
    for s in summaries:
        fit = s["relaxation_fit"]
        print("%-32s psi_large first %.3f steady %.3f (baseline %.3f, N_l %d); "
              "fit A %.3g B %.3g +- %.2g C %.3g" %
              (label(s["values"]), s["psi"]["large"]["first"], s["psi"]["large"]["steady_mean"],
               s["psi"]["large"]["baseline"], s["psi"]["large"]["count"], fit["A"], fit["B"],
               fit["std_errors"]["B"] or float("nan"), fit["C"]))


if __name__ == "__main__":
    main()
