// lfdem dashboard: the studies (#/studies) and one study's page (#/studies/ID).
//
// Reads GET /v1/studies and GET /v1/studies/{id}: the state (and why it stopped), core-hours
// against the budget, the two fits converging — φ_J ± its standard error against the decision
// index, from each decision's fits_before (the planner's fit when it decided) and, at the last
// index, the study's current fits (the jamming-fit route's on its sweep) — the errors against
// the target on a log axis, and the decisions with their reasons, each linked to its job. The
// points themselves are the study's sweep (its page draws the flow curves). Polls every 3 s
// while the study runs.
"use strict";

(() => {
  const { api, el, num, chart, panel, color, every, ready, pages, route, redraw } = lfdem;
  const REGIMES = ["frictionless", "frictional"];

  // Per regime, {x: decision index, y, yerr} for φ_J and {x, y} for its error.
  function convergence(study) {
    const phi = { frictionless: [], frictional: [] };
    const err = { frictionless: [], frictional: [] };
    const add = (regime, x, fit) => {
      if (!fit || !Number.isFinite(fit.phi_j) || !Number.isFinite(fit.std_error)) return;
      phi[regime].push({ x, y: fit.phi_j, yerr: fit.std_error });
      err[regime].push({ x, y: fit.std_error });
    };
    for (const d of study.decisions || [])
      for (const r of REGIMES) add(r, d.index, d.fits_before && d.fits_before[r]);
    const last = (study.decisions || []).length;
    for (const r of REGIMES) add(r, last, study.fits && study.fits[r]);
    return { phi, err };
  }

  function decisionTable(study) {
    const head = el("tr", {}, ...["#", "action", "regime", "φ", "strain", "job", "reason"]
      .map((h) => el("th", { text: h })));
    const rows = (study.decisions || []).map((d) => el("tr", { class: "decision" },
      el("td", { text: String(d.index) }),
      el("td", { text: d.action }),
      el("td", { text: d.regime || "" }),
      el("td", { text: num(d.phi, 4) }),
      el("td", { text: num(d.strain, 3) }),
      el("td", {}, d.job_id ? el("a", { href: "#/jobs/" + d.job_id, text: d.job_id }) : "—"),
      el("td", { class: "reason", text: d.reason || "" })));
    const t = el("table", { id: "decisions" }, head, ...rows);
    t.dataset.decisions = String(rows.length);
    return t;
  }

  pages.studies = async (view) => {
    const box = el("div");
    view.append(el("h1", { text: "Studies" }), box);
    const doc = await api.get(route("listStudies"));
    const head = el("tr", {}, ...["study", "name", "state", "decisions", "core-hours", "sweep"]
      .map((h) => el("th", { text: h })));
    const rows = (doc.studies || []).map((s) => el("tr", {},
      el("td", {}, el("a", { href: "#/studies/" + s.id, text: s.id })),
      el("td", { text: s.name || "" }),
      el("td", { class: "state-" + s.state,
                 text: s.state + (s.stopped ? " (" + s.stopped + ")" : "") }),
      el("td", { text: String(s.decision_count) }),
      el("td", { text: num(s.core_hours, 3) + " / " + num(s.budget_core_hours, 3) }),
      el("td", {}, el("a", { href: "#/sweeps/" + s.sweep, text: s.sweep }))));
    box.append(rows.length ? el("table", { id: "studies" }, head, ...rows)
                           : el("p", { text: "No studies yet (POST /v1/studies/jamming, or "
                                              + "lfdemctl study jamming)." }));
    ready();
  };

  pages.study = async (view, id) => {
    const title = el("h1", { text: "Study " + id });
    const meta = el("div", { class: "meta", id: "study-meta" });
    const fits = panel("chart-study-phi", "φ_J ± error against the decision");
    const errs = panel("chart-study-error", "Standard error of φ_J against the decision");
    const tableBox = el("div");
    view.append(title, meta, el("div", { class: "grid" }, fits.panel, errs.panel),
                el("h2", { text: "Decisions" }), tableBox);
    fits.note.textContent = "each point: the planner's fit when it decided; the last: the "
                            + "study's fits now (the jamming-fit route on its sweep)";
    const charts = {
      phi: chart(fits.canvas, [], { x: { title: "decision" }, y: { title: "φ_J" } }),
      err: chart(errs.canvas, [], { x: { title: "decision" },
                                    y: { title: "std error of φ_J", log: true } }),
    };
    async function refresh() {
      const s = await api.get(route("getStudy", { id }));
      title.textContent = "Study " + id + (s.name ? " — " + s.name : "");
      meta.dataset.state = s.state;
      meta.dataset.stopped = s.stopped || "";
      const fitText = REGIMES.map((r) => {
        const f = s.fits && s.fits[r];
        return r + " φ_J = " + (f ? num(f.phi_j, 4) + " ± " + num(f.std_error, 2)
                                  : "— (" + ((s.fit_problems || {})[r] || "no fit") + ")");
      }).join(" · ");
      meta.replaceChildren(
        el("span", { class: "state-" + s.state,
                     text: s.state + (s.stopped ? " (" + s.stopped + ")" : "") }),
        " · core-hours " + num(s.core_hours, 3) + " of " + num(s.budget_core_hours, 3) +
          " · target error " + num(s.target_error, 2) + " · ",
        el("a", { href: "#/sweeps/" + s.sweep, text: "its sweep " + s.sweep }),
        el("br"), fitText, s.reason ? el("br") : "", s.reason || "");
      const { phi, err } = convergence(s);
      charts.phi.data.datasets = REGIMES.map((r, i) => ({
        label: r, data: phi[r], borderColor: color(i), backgroundColor: color(i), pointRadius: 3 }));
      const last = (s.decisions || []).length;
      charts.err.data.datasets = [
        ...REGIMES.map((r, i) => ({ label: r, data: err[r], borderColor: color(i),
                                    backgroundColor: color(i), pointRadius: 3 })),
        { label: "target", data: [{ x: 0, y: s.target_error }, { x: last, y: s.target_error }],
          borderColor: "#888", borderDash: [4, 3], uncounted: true }];
      fits.canvas.dataset.decisions = String(last);
      Object.values(charts).forEach((c) => redraw(c));
      tableBox.replaceChildren(decisionTable(s));
      // A closed study (stopped or failed) always says why; a running one has no reason yet.
      return !s.reason;
    }
    let live = await refresh();
    ready();
    every(3000, async () => { if (live) live = await refresh(); });
  };
})();
