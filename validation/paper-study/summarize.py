#!/usr/bin/python3
"""Table I at N = 200-300 from the adaptive jamming studies, beside the uniform grid.

Usage: summarize.py BUILD_DIR SERVER GRID_SWEEP_ID STUDY_DIR...
Reads each STUDY_DIR/study.json (written by run.sh), asks SERVER for the grid sweep's jobs
(their wall seconds, the same core-hour count a study uses) and table, fits the grid's table
with `lfdem fit-jamming` over the studies' windows, and prints one markdown table."""
import csv
import io
import json
import math
import subprocess
import sys
import urllib.request

# The paper's Table I, (delta, zeta) -> (phi_J0, phi_Jmu).
TABLE_I = {(3.0, 0.5): (0.723, 0.626), (3.0, 0.85): (0.785, 0.605), (4.0, 0.5): (0.741, 0.645)}
WINDOWS = {"frictionless": (0.1, 0.3), "frictional": (64.0, 156.25)}


def get(server, path):
    with urllib.request.urlopen(server + path) as r:
        return json.load(r)


def steering_error(fit):
    """The error a study stops on (analysis::study_error): std_error x max(1, sqrt(chi2/dof))."""
    chi2 = fit.get("chi2_per_dof")
    return fit["std_error"] * (math.sqrt(chi2) if chi2 is not None and chi2 > 1 else 1.0)


def fmt(fit):
    if not fit or fit.get("phi_j") is None:
        return "-"
    chi2 = fit.get("chi2_per_dof")
    return (f"{fit['phi_j']:.3f} ± {fit['std_error']:.4f} (χ²/dof {chi2:.2g}; "
            f"± {steering_error(fit):.4f}){' *' if fit.get('planner') else ''}")


def grid_row(server, sweep_id, build):
    sweep = get(server, f"/v1/sweeps/{sweep_id}")
    seconds = 0.0
    for p in sweep["points"]:
        seconds += get(server, f"/v1/jobs/{p['job_id']}")["progress"]["wall_seconds"]
    path = f"/tmp/paper-study-grid-{sweep_id}.csv"
    subprocess.run([f"{build}/lfdemctl", "--server", server, "sweep", "table", sweep_id, "--csv", path],
                   check=True, capture_output=True)
    table = open(path).read()
    fits = {}
    for name, (lo, hi) in WINDOWS.items():
        out = subprocess.run([f"{build}/lfdem", "fit-jamming", path, "--stress-min", str(lo), "--stress-max", str(hi)],
                             capture_output=True, text=True, check=True).stdout
        first = out.splitlines()[0]
        head = first.split()
        chi2 = float(first.split("chi2/dof ")[1].split(";")[0])
        fits[name] = {"phi_j": float(head[2]), "std_error": float(head[4]), "chi2_per_dof": chi2}
    runs = sum(1 for _ in csv.DictReader(io.StringIO(table)))
    base = sweep["base"]["configuration"]["generate"]
    return {"label": f"uniform grid (sweep {sweep_id})", "delta": base["size_ratio"],
            "zeta": base["large_fraction"], "N": base["particles"], "fits": fits,
            "core_hours": seconds / 3600, "stopped": sweep["state"], "runs": runs}


def study_row(path):
    d = json.load(open(path))
    base = d["request"]["base"]["configuration"]["generate"]
    runs = len({x["job_id"] for x in d["decisions"] if x.get("job_id")})
    fits = dict(d["fits"])
    for regime, fit in fits.items():
        if fit is None and d["decisions"]:
            # No reported fit (the route refused the sweep): the planner's last one, marked.
            last = (d["decisions"][-1].get("fits_before") or {}).get(regime)
            if last:
                fits[regime] = dict(last, planner=True)
    name = path.rstrip("/").split("/")[-2]
    return {"label": f"{name} ({d['id']})", "delta": base["size_ratio"], "zeta": base["large_fraction"],
            "N": base["particles"], "fits": fits, "core_hours": d["core_hours"],
            "stopped": f"{d['state']} ({d['stopped']}), target {d.get('target_error')}",
            "runs": f"{runs} runs, {len(d['decisions'])} decisions"}


def main():
    build, server, grid, dirs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    rows = [study_row(f"{d}/study.json") for d in dirs] + [grid_row(server, grid, build)]
    print("| run | δ | ζ | N | φ_J⁰ (σ/σ0 0.1–0.3) | φ_Jμ (σ/σ0 64–156) | Table I φ_J⁰ / φ_Jμ | core-hours | end | runs |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        paper = TABLE_I.get((float(r["delta"]), float(r["zeta"])), ("?", "?"))
        print(f"| {r['label']} | {r['delta']:g} | {r['zeta']:g} | {r['N']} | {fmt(r['fits'].get('frictionless'))} "
              f"| {fmt(r['fits'].get('frictional'))} | {paper[0]} / {paper[1]} | {r['core_hours']:.3f} "
              f"| {r['stopped']} | {r['runs']} |")


if __name__ == "__main__":
    main()
