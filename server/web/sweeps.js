// lfdem dashboard: the sweep page (#/sweeps/ID).
//
// Reads GET /v1/sweeps/{id} (axes, points, progress) and GET /v1/sweeps/{id}/table?format=json
// (one row per point: axis values, state, and q_mean, q_std_error, q_drift for every quantity
// of /result). The stress axis (control.stress, in σ0) is the x axis; every other axis
// (φ, δ, ζ, ...) splits the points into curves. Replicas of a point are averaged, their
// standard errors combined as sqrt(Σ se²)/k. The collapse plot asks the daemon for φ_J at each
// stress (POST /v1/analysis/jamming-fit with that stress's [φ, η_r] points) and draws every point
// at φ/φ_J with the fitted law η_r = (1 − φ/φ_J)^−2. Polls every 3 s until every point stops.
"use strict";

(() => {
  const { api, el, num, bar, panel, chart, color, every, ready, pages, route, stops, specKey } =
    lfdem;
  // Spec keys by their dotted path, each checked against the contract's spec_keys when a sweep
  // page opens (the contract is not read yet when this file loads).
  let STRESS, PHI, SHORT;
  function keys() {
    STRESS = specKey("control.stress");
    PHI = specKey("configuration.generate.phi");
    SHORT = { [STRESS]: "σ/σ0", [specKey("control.rate")]: "γ̇/γ̇0", [PHI]: "φ",
              [specKey("configuration.generate.size_ratio")]: "δ",
              [specKey("configuration.generate.large_fraction")]: "ζ",
              [specKey("model.friction")]: "μ" };
  }
  const short = (axis) => SHORT[axis] || axis.split(".").pop();

  // Rows grouped into curves: {label, points: [{x, y, yerr, rows}]} sorted by x.
  function curves(rows, axes, quantity) {
    const others = axes.filter((a) => a !== STRESS);
    const groups = new Map();
    for (const r of rows) {
      const m = r[quantity + "_mean"];
      if (m === null || m === undefined || !Number.isFinite(Number(m))) continue;
      const label = others.map((a) => short(a) + " = " + r[a]).join(", ") || quantity;
      if (!groups.has(label)) groups.set(label, new Map());
      const byX = groups.get(label);
      const x = Number(r[STRESS]);
      if (!byX.has(x)) byX.set(x, []);
      byX.get(x).push(r);
    }
    return [...groups.entries()].map(([label, byX]) => ({
      label,
      points: [...byX.entries()].sort((a, b) => a[0] - b[0]).map(([x, rs]) => {
        const k = rs.length;
        const y = rs.reduce((s, r) => s + Number(r[quantity + "_mean"]), 0) / k;
        const se2 = rs.reduce((s, r) => s + Number(r[quantity + "_std_error"] || 0) ** 2, 0);
        return { x, y, yerr: Math.sqrt(se2) / k, rows: rs };
      }),
    }));
  }

  function datasets(cs, dashed) {
    return cs.map((c, i) => ({
      label: c.label, data: c.points.map(({ x, y, yerr }) => ({ x, y, yerr })),
      borderColor: color(i), backgroundColor: color(i), pointRadius: 3,
      borderDash: dashed ? [4, 3] : undefined,
    }));
  }

  // One φ_J per stress that has two or more φ with a value: the daemon fits the replica-averaged
  // [φ, η_r] points of that stress (POST /v1/analysis/jamming-fit, {"points": ...}).
  async function jammingFits(rows) {
    const byStress = new Map();
    for (const r of rows) {
      const eta = Number(r.eta_r_mean);
      if (r.eta_r_mean === null || !Number.isFinite(eta)) continue;
      const s = Number(r[STRESS]);
      if (!byStress.has(s)) byStress.set(s, new Map());
      const byPhi = byStress.get(s);
      const phi = Number(r[PHI]);
      if (!byPhi.has(phi)) byPhi.set(phi, []);
      byPhi.get(phi).push(eta);
    }
    const fits = [];
    for (const [s, byPhi] of [...byStress.entries()].sort((a, b) => a[0] - b[0])) {
      if (byPhi.size < 2) continue;
      const points = [...byPhi.entries()].map(([phi, etas]) =>
        [phi, etas.reduce((a, b) => a + b, 0) / etas.length]);
      try {
        const fit = await api.post(route("fitJamming"), { points });
        if (Number.isFinite(fit.phi_j)) fits.push({ stress: s, fit });
      } catch (e) {
        fits.push({ stress: s, error: e.message });
      }
    }
    return fits;
  }

  function collapseSets(rows, fits) {
    const sets = [];
    let lo = Infinity, hi = -Infinity;
    fits.filter((f) => f.fit).forEach((f, i) => {
      const data = rows.filter((r) => Number(r[STRESS]) === f.stress &&
                                      Number.isFinite(Number(r.eta_r_mean)))
        .map((r) => ({ x: Number(r[PHI]) / f.fit.phi_j, y: Number(r.eta_r_mean),
                       yerr: Number(r.eta_r_std_error) || 0 }))
        .sort((a, b) => a.x - b.x);
      data.forEach((p) => { lo = Math.min(lo, p.x); hi = Math.max(hi, p.x); });
      sets.push({ label: "σ/σ0 = " + f.stress + " (φ_J = " + num(f.fit.phi_j, 3) + ")", data,
                  showLine: false, pointRadius: 4, borderColor: color(i), backgroundColor: color(i) });
    });
    if (sets.length) {
      const law = [];
      const a = Math.max(0.05, lo - 0.05), b = Math.min(0.98, Math.max(hi + 0.02, a + 0.1));
      for (let k = 0; k <= 60; k++) {
        const x = a + (b - a) * k / 60;
        law.push({ x, y: Math.pow(1 - x, -2) });
      }
      sets.push({ label: "η_r = (1 − φ/φ_J)^−2", data: law, borderColor: "#111",
                  backgroundColor: "#111", pointRadius: 0, uncounted: true });
    }
    return sets;
  }

  function pointTable(sweep, rows) {
    const axes = Object.keys(sweep.axes || {});
    const head = ["point", ...axes.map(short), "replica", "job", "state", "strain",
                  "η_r", "± se", "drift", "error"];
    return el("table", { id: "points" }, el("tr", {}, head.map((h) => el("th", { text: h }))),
      rows.map((r) => el("tr", {},
        el("td", { class: "num", text: r.point }),
        axes.map((a) => el("td", { class: "num", text: r[a] })),
        el("td", { class: "num", text: r.replica }),
        el("td", {}, r.job_id ? el("a", { href: "#/jobs/" + r.job_id, text: r.job_id }) : ""),
        el("td", { class: "state-" + r.state, text: r.state }),
        el("td", { class: "num", text: num(r.strain, 3) }),
        el("td", { class: "num", text: num(r.eta_r_mean) }),
        el("td", { class: "num", text: num(r.eta_r_std_error, 2) }),
        el("td", { text: r.eta_r_drift ? "drift" : "" }),
        el("td", { text: r.error || "" }))));
  }

  pages.sweep = async (view, id) => {
    keys();
    const path = route("getSweep", { id });
    const title = el("h1", { text: "Sweep " + id });
    const meta = el("div", { class: "meta" });
    const flow = panel("chart-flow", "Flow curves: η_r against σ/σ0");
    const rate = panel("chart-rate", "γ̇/γ̇0 against σ/σ0");
    const n2 = panel("chart-n2", "N2 against σ/σ0");
    const collapse = panel("chart-collapse", "Collapse: η_r against φ/φ_J");
    const tableBox = el("div");
    view.append(title, meta, el("div", { class: "grid" }, flow.panel, rate.panel, n2.panel,
                collapse.panel), el("h2", { text: "Points" }), tableBox);
    const logBoth = (y) => ({ x: { title: "σ/σ0", log: true }, y: { title: y, log: true } });
    const charts = {
      flow: chart(flow.canvas, [], logBoth("η_r")),
      rate: chart(rate.canvas, [], logBoth("γ̇/γ̇0")),
      n2: chart(n2.canvas, [], { x: { title: "σ/σ0", log: true }, y: { title: "N2 / (η0 γ̇)" } }),
      collapse: chart(collapse.canvas, [], { x: { title: "φ/φ_J" }, y: { title: "η_r", log: true } }),
    };
    let fitted = false;
    async function refresh() {
      const sweep = await api.get(path);
      const rows = api.records(await api.get(route("getSweepTable", { id }) + "?format=json"));
      const axes = Object.keys(sweep.axes || {});
      title.textContent = "Sweep " + id + (sweep.name ? " — " + sweep.name : "");
      meta.replaceChildren(bar(sweep.progress && sweep.progress.fraction), " ",
        axes.map((a) => short(a) + " ∈ {" + sweep.axes[a].join(", ") + "}").join(" · "),
        " · " + rows.length + " points");
      charts.flow.data.datasets = datasets(curves(rows, axes, "eta_r"));
      charts.rate.data.datasets = datasets(curves(rows, axes, "shear_rate"));
      charts.n2.data.datasets = datasets(curves(rows, axes, "N2"));
      const finished = rows.every((r) => stops(r.state));
      if (!axes.includes(STRESS)) flow.note.textContent = "this sweep has no control.stress axis";
      if (!axes.includes(PHI)) {
        collapse.note.textContent = "the collapse needs a " + PHI + " axis";
      } else if (finished && !fitted) {
        fitted = true;
        const fits = await jammingFits(rows);
        charts.collapse.data.datasets = collapseSets(rows, fits);
        const failed = fits.filter((f) => f.error).map((f) => "σ/σ0 = " + f.stress + ": " + f.error);
        collapse.note.textContent = fits.length === 0 ? "no stress has two φ values to fit"
                                                      : failed.join("; ");
      } else if (!finished) {
        collapse.note.textContent = "fitted once every point has stopped";
      }
      Object.values(charts).forEach((c) => c.update("none"));
      tableBox.replaceChildren(pointTable(sweep, rows));
      return !finished;
    }
    let live = await refresh();
    ready();
    every(3000, async () => { if (live) live = await refresh(); });
  };
})();
