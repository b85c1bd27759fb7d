// lfdem dashboard: the sweep page (#/sweeps/ID).
//
// Reads GET /v1/sweeps/{id} (axes, points, progress) and GET /v1/sweeps/{id}/table?format=json
// (one row per point: axis values, state, and q_mean, q_std_error, q_drift for every quantity
// of /result; with replicas, one aggregated row per point, which is what the plots use). The
// x axis is the measured stress (shear_stress_mean, σ0) under stress or rate control alike;
// every axis but the imposed one (control.stress or control.rate) splits the points into
// curves. The collapse asks the daemon for φ_J at each imposed value (POST
// /v1/analysis/jamming-fit with that value's [φ, η_r, se] points, weighted) and draws every
// point at φ/φ_J with the law η_r = (1 − φ/φ_J)^−2. Once every point has stopped, the
// Wyart–Cates fit of the whole sweep (POST /v1/analysis/wyart-cates {"sweep"}) is drawn as a
// dashed curve per φ over the flow curves (canvas data-fitted = their number). N1, N2, the
// particle pressure and the contact numbers (all and frictional) against σ/σ0 beside them.
// Points of jobs not yet completed are provisional: hollow markers, a dataset of their own
// (canvas data-provisional). The bar counts a closed point (completed, converged early,
// failed, cancelled) as done. Polls every 3 s until every point stops.
"use strict";

(() => {
  const { api, el, num, bar, panel, chart, color, every, ready, pages, route, stops, specKey,
          redraw, isFinal, isClosed } = lfdem;
  // Spec keys by their dotted path, each checked against the contract's spec_keys when a sweep
  // page opens (the contract is not read yet when this file loads).
  let STRESS, RATE, PHI, SHORT;
  function keys() {
    STRESS = specKey("control.stress");
    RATE = specKey("control.rate");
    PHI = specKey("configuration.generate.phi");
    SHORT = { [STRESS]: "σ/σ0", [specKey("control.rate")]: "γ̇/γ̇0", [PHI]: "φ",
              [specKey("configuration.generate.size_ratio")]: "δ",
              [specKey("configuration.generate.large_fraction")]: "ζ",
              [specKey("model.friction")]: "μ" };
  }
  const short = (axis) => SHORT[axis] || axis.split(".").pop();

  const SIGMA = "shear_stress_mean";
  const finite = (v) => v !== null && v !== undefined && Number.isFinite(Number(v));
  // The rows the plots use: the aggregated ones when the sweep has replicas.
  const plotted = (rows) => (rows.some((r) => finite(r.replicas)) ? rows.filter((r) => finite(r.replicas))
                                                                 : rows);
  // The imposed axis of a sweep, if any.
  const control = (axes) => axes.find((a) => a === STRESS || a === RATE);

  // Rows grouped into curves along the measured stress: {label, phi, points: [{x, y, xerr,
  // yerr}]} sorted by x.
  function curves(rows, axes, quantity) {
    const others = axes.filter((a) => a !== STRESS && a !== RATE);
    const groups = new Map();
    for (const r of rows) {
      const m = r[quantity + "_mean"];
      if (!finite(m) || !finite(r[SIGMA]) || Number(r[SIGMA]) <= 0) continue;
      const label = others.map((a) => short(a) + " = " + r[a]).join(", ") || quantity;
      if (!groups.has(label)) groups.set(label, { label, phi: Number(r[PHI]), points: [] });
      groups.get(label).points.push({
        x: Number(r[SIGMA]), y: Number(m), xerr: Number(r.shear_stress_std_error) || 0,
        yerr: Number(r[quantity + "_std_error"]) || 0, final: isFinal(r.state) });
    }
    const out = [...groups.values()];
    out.forEach((c) => c.points.sort((a, b) => a.x - b.x));
    return out;
  }

  // Each curve's final points (jobs that completed) as filled markers on a line; the
  // provisional ones (a job still running, queued, paused or cancelled: its estimate may move)
  // as hollow markers off the line, in a dataset of their own that the legend names. The
  // canvas's data-provisional counts them.
  function datasets(cs, dashed, offset = 0) {
    const out = [];
    cs.forEach((c, n) => {
      const i = n + offset;
      const pick = (final) => c.points.filter((p) => p.final === final)
                                      .map(({ x, y, yerr }) => ({ x, y, yerr }));
      out.push({ label: c.label, data: pick(true), borderColor: color(i), backgroundColor: color(i),
                 pointRadius: 3, borderDash: dashed ? [4, 3] : undefined });
      const provisional = pick(false);
      if (provisional.length)
        out.push({ label: c.label + " (provisional)", data: provisional, provisional: true,
                   showLine: false, borderColor: color(i), backgroundColor: "#fff",
                   pointRadius: 4, pointBorderWidth: 1.5, borderDash: [2, 2] });
    });
    return out;
  }
  const provisionalCount = (rows) => rows.filter((r) => finite(r.eta_r_mean) && !isFinal(r.state)).length;
  function markProvisional(c) {
    c.canvas.dataset.provisional = String(c.data.datasets.filter((d) => d.provisional)
                                           .reduce((n, d) => n + d.data.length, 0));
  }
  // The sweep's progress: a stopped point (closed: completed, converged early by until.rel_error
  // included, failed or cancelled) is done; any other counts its strain against its target.
  function progress(points) {
    if (!points.length) return 0;
    let sum = 0;
    for (const p of points) {
      if (isClosed(p.state)) sum += 1;
      else if (finite(p.strain) && finite(p.target_strain) && p.target_strain > 0)
        sum += Math.min(1, p.strain / p.target_strain);
    }
    return sum / points.length;
  }

  // One φ_J per imposed value that has three or more φ with a value: the daemon fits that
  // value's [φ, η_r, se] points (POST /v1/analysis/jamming-fit, {"points": ...}, weighted).
  async function jammingFits(rows, axis) {
    const byValue = new Map();
    for (const r of rows) {
      if (!finite(r.eta_r_mean)) continue;
      const v = Number(r[axis]);
      if (!byValue.has(v)) byValue.set(v, []);
      byValue.get(v).push(r);
    }
    const fits = [];
    for (const [v, rs] of [...byValue.entries()].sort((a, b) => a[0] - b[0])) {
      if (new Set(rs.map((r) => Number(r[PHI]))).size < 3) continue;
      const withSe = rs.every((r) => finite(r.eta_r_std_error) && Number(r.eta_r_std_error) > 0);
      const points = rs.map((r) => withSe ? [Number(r[PHI]), Number(r.eta_r_mean),
                                             Number(r.eta_r_std_error)]
                                          : [Number(r[PHI]), Number(r.eta_r_mean)]);
      try {
        const fit = await api.post(route("fitJamming"), { points });
        if (Number.isFinite(fit.phi_j)) fits.push({ value: v, fit });
      } catch (e) {
        fits.push({ value: v, error: e.message });
      }
    }
    return fits;
  }

  // The Wyart–Cates law of the fit for one φ along σ (null where the law has jammed).
  function wyartCatesCurve(wc, phi, lo, hi, quantity) {
    const data = [];
    for (let k = 0; k <= 48; k++) {
      const sigma = lo * Math.pow(hi / lo, k / 48);
      const f = Math.exp(-Math.pow(wc.sigma_star / sigma, wc.beta));
      const x = 1 - phi / (f * wc.phi_jmu + (1 - f) * wc.phi_j0);
      const eta = x > 0 ? Math.pow(x, -2) : null;
      data.push({ x: sigma, y: eta === null ? null : quantity === "eta_r" ? eta : sigma / eta });
    }
    return data;
  }

  function fittedSets(wc, cs, quantity) {
    return cs.filter((c) => Number.isFinite(c.phi) && c.points.length).map((c, i) => {
      const lo = c.points[0].x / 2, hi = c.points[c.points.length - 1].x * 2;
      return { label: "Wyart–Cates, " + c.label, data: wyartCatesCurve(wc, c.phi, lo, hi, quantity),
               borderColor: color(i), backgroundColor: color(i), pointRadius: 0,
               borderDash: [5, 4], borderWidth: 1, spanGaps: false, uncounted: true };
    });
  }

  function collapseSets(rows, fits, axis) {
    const sets = [];
    let lo = Infinity, hi = -Infinity;
    fits.filter((f) => f.fit).forEach((f, i) => {
      const data = rows.filter((r) => Number(r[axis]) === f.value &&
                                      Number.isFinite(Number(r.eta_r_mean)))
        .map((r) => ({ x: Number(r[PHI]) / f.fit.phi_j, y: Number(r.eta_r_mean),
                       yerr: Number(r.eta_r_std_error) || 0 }))
        .sort((a, b) => a.x - b.x);
      data.forEach((p) => { lo = Math.min(lo, p.x); hi = Math.max(hi, p.x); });
      sets.push({ label: short(axis) + " = " + f.value + " (φ_J = " + num(f.fit.phi_j, 3) + ")", data,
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
    // An aggregated row shows "mean of k" in the replica cell.
    const replica = (r) => (finite(r.replicas) ? "mean of " + r.replicas : r.replica);
    return el("table", { id: "points" }, el("tr", {}, head.map((h) => el("th", { text: h }))),
      rows.map((r) => el("tr", {},
        el("td", { class: "num", text: r.point }),
        axes.map((a) => el("td", { class: "num", text: r[a] })),
        el("td", { class: "num", text: replica(r) }),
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
    const flow = panel("chart-flow", "Flow curves: η_r against the measured σ/σ0");
    const rate = panel("chart-rate", "γ̇/γ̇0 against the measured σ/σ0");
    const n1 = panel("chart-n1", "N1 against σ/σ0");
    const n2 = panel("chart-n2", "N2 against σ/σ0");
    const pressure = panel("chart-pressure", "Particle pressure against σ/σ0");
    const contacts = panel("chart-contacts", "Contacts per particle against σ/σ0");
    const collapse = panel("chart-collapse", "Collapse: η_r against φ/φ_J");
    const tableBox = el("div");
    view.append(title, meta, el("div", { class: "grid" }, flow.panel, rate.panel,
                n1.panel, n2.panel, pressure.panel, contacts.panel, collapse.panel),
                el("h2", { text: "Points" }), tableBox);
    n1.note.textContent = n2.note.textContent = "in units of η0 γ̇ (divided by the measured rate)";
    pressure.note.textContent = "−tr(Σ)/3 of the particles, in σ0";
    contacts.note.textContent = "all contacts (solid) and the frictional ones (dashed)";
    const logBoth = (y) => ({ x: { title: "σ/σ0", log: true }, y: { title: y, log: true } });
    const charts = {
      flow: chart(flow.canvas, [], logBoth("η_r")),
      rate: chart(rate.canvas, [], logBoth("γ̇/γ̇0")),
      n1: chart(n1.canvas, [], { x: { title: "σ/σ0", log: true }, y: { title: "N1 / (η0 γ̇)" } }),
      n2: chart(n2.canvas, [], { x: { title: "σ/σ0", log: true }, y: { title: "N2 / (η0 γ̇)" } }),
      pressure: chart(pressure.canvas, [], { x: { title: "σ/σ0", log: true },
                                             y: { title: "Π / σ0" } }),
      contacts: chart(contacts.canvas, [], { x: { title: "σ/σ0", log: true },
                                             y: { title: "contacts per particle" } }),
      collapse: chart(collapse.canvas, [], { x: { title: "φ/φ_J" }, y: { title: "η_r", log: true } }),
    };
    let fitted = false, wc = null, wcNote = "";
    async function refresh() {
      const sweep = await api.get(path);
      const all = api.records(await api.get(route("getSweepTable", { id }) + "?format=json"));
      const rows = plotted(all);
      const axes = Object.keys(sweep.axes || {});
      const axis = control(axes);
      title.textContent = "Sweep " + id + (sweep.name ? " — " + sweep.name : "");
      const fraction = progress(sweep.points || []);
      const meter = bar(fraction);
      meter.id = "sweep-bar";
      meter.dataset.fraction = String(fraction);
      meta.replaceChildren(meter, " ",
        axes.map((a) => short(a) + " ∈ {" + sweep.axes[a].join(", ") + "}").join(" · "),
        " · " + rows.length + " points",
        provisionalCount(rows) ? " · " + provisionalCount(rows) +
          " provisional (hollow markers: their jobs have not completed)" : "");
      const finished = all.every((r) => r.state === null || stops(r.state));
      if (finished && !fitted) {
        fitted = true;
        try {
          wc = await api.post(route("fitWyartCates"), { sweep: id });
          wcNote = "Wyart–Cates (dashed): φ_J⁰ = " + num(wc.phi_j0, 4) + ", φ_Jμ = " +
                   num(wc.phi_jmu, 4) + ", σ*/σ0 = " + num(wc.sigma_star, 3) + ", β = " +
                   num(wc.beta, 3) + ", χ²/dof = " + num(wc.chi2_per_dof, 3);
        } catch (e) {
          wcNote = "Wyart–Cates: " + e.message;
        }
        if (!axes.includes(PHI)) {
          collapse.note.textContent = "the collapse needs a " + PHI + " axis";
        } else if (!axis) {
          collapse.note.textContent = "the collapse needs a control.stress or control.rate axis";
        } else {
          const fits = await jammingFits(rows, axis);
          charts.collapse.data.datasets = collapseSets(rows, fits, axis);
          const failed = fits.filter((f) => f.error).map((f) => short(axis) + " = " + f.value +
                                                                ": " + f.error);
          collapse.note.textContent = fits.length === 0
            ? "no " + short(axis) + " has three φ values to fit" : failed.join("; ");
        }
      } else if (!finished) {
        collapse.note.textContent = "fitted once every point has stopped";
      }
      const flowCurves = curves(rows, axes, "eta_r"), rateCurves = curves(rows, axes, "shear_rate");
      const wcFlow = wc ? fittedSets(wc, flowCurves, "eta_r") : [];
      charts.flow.data.datasets = [...datasets(flowCurves), ...wcFlow];
      charts.rate.data.datasets = [...datasets(rateCurves),
                                   ...(wc ? fittedSets(wc, rateCurves, "shear_rate") : [])];
      charts.n1.data.datasets = datasets(curves(rows, axes, "N1"));
      charts.n2.data.datasets = datasets(curves(rows, axes, "N2"));
      charts.pressure.data.datasets = datasets(curves(rows, axes, "pressure"));
      const all_c = curves(rows, axes, "contacts_per_particle");
      const fric = curves(rows, axes, "frictional_contacts_per_particle");
      fric.forEach((c) => { c.label += ", frictional"; });
      charts.contacts.data.datasets = [...datasets(all_c), ...datasets(fric, true)];
      flow.canvas.dataset.fitted = wcFlow.length;
      flow.note.textContent = axis ? wcNote : "this sweep has no control.stress or control.rate axis";
      Object.values(charts).forEach((c) => { redraw(c); markProvisional(c); });
      tableBox.replaceChildren(pointTable(sweep, all));
      return !finished;
    }
    let live = await refresh();
    ready();
    every(3000, async () => { if (live) live = await refresh(); });
  };
})();
