// lfdem dashboard: the job list (#/) and the job page (#/jobs/ID).
//
// The list polls GET /v1/jobs (and GET /v1/sweeps) every 2 s while anything is queued or
// running. The job page draws eta_r, N1, N2 and the per-species MSD against strain from
// GET /v1/jobs/{id}/timeseries and, while the job runs, polls it with from_strain= the last
// strain it has, appending only the new rows. The steady-state table (/result) and the MSD
// slopes (/msd) are read once at the start and again when the job stops. Below them, the
// particles of the job's snapshots and psi against strain (particles.js), refreshed with the
// same poll.
"use strict";

(() => {
  const { api, el, num, bar, panel, chart, color, every, ready, pages, route, stops, column } = lfdem;

  function jobRow(job) {
    const p = job.progress || {};
    return el("tr", { "data-job-id": job.id },
      el("td", {}, el("a", { href: "#/jobs/" + encodeURIComponent(job.id), text: job.id })),
      el("td", { text: job.name || "" }),
      el("td", { class: "state-" + job.state, text: job.state }),
      el("td", {}, bar(p.fraction)),
      el("td", { class: "num", text: num(p.strain, 3) + " / " + num(p.target_strain, 3) }),
      el("td", { class: "num", text: num(p.eta_r) }),
      el("td", { class: "num", text: p.seconds_left == null ? "–" : Math.round(p.seconds_left) + " s" }),
      el("td", { text: job.error || "" }));
  }

  function sweepRow(s) {
    const counts = s.states || s.state_counts || s.counts || {};
    const summary = Object.entries(counts).filter(([, n]) => n > 0)
                          .map(([k, n]) => n + " " + k).join(", ");
    return el("tr", { "data-sweep-id": s.id },
      el("td", {}, el("a", { href: "#/sweeps/" + encodeURIComponent(s.id), text: s.id })),
      el("td", { text: s.name || "" }),
      el("td", { class: "state-" + s.state, text: s.state || "" }),
      el("td", { text: summary }),
      el("td", {}, bar(s.progress && s.progress.fraction)));
  }

  pages.list = async (view) => {
    const sweepsBox = el("div");
    const jobsBox = el("div");
    view.append(sweepsBox, el("h1", { text: "Jobs" }), jobsBox);
    async function refresh() {
      const page = await api.get(route("listJobs") + "?limit=200");
      let sweeps = null;
      try { sweeps = (await api.get(route("listSweeps"))).sweeps; } catch (e) { if (e.status !== 404) throw e; }
      const head = ["id", "name", "state", "progress", "strain", "η_r", "left", "error"];
      jobsBox.replaceChildren(page.jobs.length === 0 ? el("p", { text: "No jobs yet." }) :
        el("table", { id: "jobs" }, el("tr", {}, head.map((h) => el("th", { text: h }))),
           page.jobs.map(jobRow)));
      sweepsBox.replaceChildren();
      if (sweeps && sweeps.length) {
        sweepsBox.append(el("h1", { text: "Sweeps" }),
          el("table", { id: "sweeps" },
             el("tr", {}, ["id", "name", "state", "points", "progress"].map((h) => el("th", { text: h }))),
             sweeps.map(sweepRow)));
      }
      return page.jobs.some((j) => !stops(j.state));
    }
    let live = await refresh();
    ready();
    every(2000, async () => { if (live) live = await refresh(); });
  };

  // --- one job ---------------------------------------------------------------------------
  // The columns drawn, checked against the contract's when a job page opens.
  const MSD = [["msd_y_small", "y, small"], ["msd_z_small", "z, small"],
               ["msd_y_large", "y, large"], ["msd_z_large", "z, large"]];
  const series = () => [column("eta_r"), column("N1"), column("N2"), column("msd_y_small"),
                        column("msd_z_small"), column("msd_y_large"), column("msd_z_large")];

  function line(label, i, dash) {
    return { label, data: [], borderColor: color(i), backgroundColor: color(i),
             borderDash: dash ? [5, 3] : undefined };
  }

  function header(job) {
    const p = job.progress || {};
    const spec = job.spec || {};
    const gen = (spec.configuration || {}).generate || {};
    const control = spec.control || {};
    const facts = [
      "state " + job.state,
      "strain " + num(p.strain, 3) + " of " + num(p.target_strain, 3),
      gen.phi !== undefined ? "φ = " + gen.phi : null,
      gen.particles !== undefined ? "N = " + gen.particles : null,
      control.stress !== undefined ? "σ/σ0 = " + control.stress : null,
      control.rate !== undefined ? "γ̇/γ̇0 = " + control.rate : null,
      job.error ? "error: " + job.error : null,
    ].filter(Boolean);
    return el("div", { class: "meta" }, bar(p.fraction), " ", facts.join(" · "));
  }

  function actions(id, after) {
    const act = (what) => el("button", { text: what, onclick: async () => {
      try { await api.post(route(what + "Job", { id })); after(); }
      catch (e) { alert(e.message); }
    } });
    return el("div", { class: "actions" }, act("pause"), act("resume"), act("cancel"));
  }

  function resultTable(result) {
    const q = result.quantities || {};
    return el("table", { id: "result" },
      el("tr", {}, ["quantity", "mean", "std error", "blocks", "drift"].map((h) => el("th", { text: h }))),
      Object.entries(q).map(([name, e]) => el("tr", {},
        el("td", { text: name }), el("td", { class: "num", text: num(e.mean) }),
        el("td", { class: "num", text: num(e.std_error, 2) }),
        el("td", { class: "num", text: e.blocks ?? e.batches ?? "–" }),
        el("td", { class: e.drift ? "state-failed" : "", text: e.drift ? "drift" : "" }))));
  }

  pages.job = async (view, id) => {
    const path = route("getJob", { id });
    const SERIES = series();
    let job = await api.get(path);
    const title = el("h1", { text: "Job " + id + (job.name ? " — " + job.name : "") });
    const meta = el("div");
    const eta = panel("chart-eta", "η_r against strain");
    const normal = panel("chart-normal", "N1 and N2 against strain");
    const msd = panel("chart-msd", "Mean-square displacement against strain");
    const resultBox = el("div");
    const particlesBox = el("div");
    view.append(title, meta, actions(id, () => poll()), el("div", { class: "grid" },
                eta.panel, normal.panel, msd.panel), el("h2", { text: "Steady state" }), resultBox,
                el("h2", { text: "Microstructure" }), particlesBox);

    const etaChart = chart(eta.canvas, [line("η_r", 0)], { x: { title: "strain" }, y: { title: "η_r" } });
    const nChart = chart(normal.canvas, [line("N1", 1), line("N2", 2)],
                         { x: { title: "strain" }, y: { title: "N / (η0 γ̇)" } });
    const msdChart = chart(msd.canvas, MSD.map(([, label], i) => line(label, i, i % 2 === 1)),
                           { x: { title: "strain" }, y: { title: "MSD (a_s²)" } });
    msd.note.textContent = "per species, y (vorticity) and z (velocity gradient) directions";

    let last = -Infinity;
    async function pullRows() {
      const q = "?columns=" + SERIES.join(",") +
                (Number.isFinite(last) ? "&from_strain=" + last : "");
      const rows = api.records(await api.get(route("getJobTimeseries", { id }) + q))
                      .filter((r) => r.strain > last);
      for (const r of rows) {
        const at = (k) => ({ x: r.strain, y: r[k] });
        etaChart.data.datasets[0].data.push(at("eta_r"));
        nChart.data.datasets[0].data.push(at("N1"));
        nChart.data.datasets[1].data.push(at("N2"));
        MSD.forEach(([k], i) => msdChart.data.datasets[i].data.push(at(k)));
        last = r.strain;
      }
      if (rows.length) [etaChart, nChart, msdChart].forEach((c) => c.update("none"));
      eta.note.textContent = etaChart.data.datasets[0].data.length + " rows";
    }
    async function pullResult() {
      try { resultBox.replaceChildren(resultTable(await api.get(route("getJobResult", { id })))); }
      catch (e) { resultBox.replaceChildren(el("p", { class: "note", text: e.message })); }
      // The steady-window MSD slopes (GET /msd): zero in y is the paper's sign of layering.
      const m = await api.get(route("getJobMsd", { id }));
      const slope = (sp, ax) => {
        const e = ((m.slopes || {})[sp] || {})[ax] || {};
        return num(e.slope, 3) + (e.std_error == null ? "" : " ± " + num(e.std_error, 2));
      };
      msd.note.textContent = "slope per unit strain over strain ≥ " + num(m.discard_strain, 3) +
        ": small y " + slope("small", "y") + ", z " + slope("small", "z") +
        "; large y " + slope("large", "y") + ", z " + slope("large", "z");
    }
    let done = false;
    let particles = null;  // the particle view (particles.js), once mounted
    async function poll() {
      job = await api.get(path);
      meta.replaceChildren(header(job));
      await pullRows();
      if (particles) await particles.refresh(job);
      if (stops(job.state) && !done) { done = true; await pullResult(); }
      else if (!stops(job.state)) done = false;
    }
    await poll();
    if (!done) await pullResult();
    particles = await lfdem.particles.mount(particlesBox, id);
    // What the first draw saw, so a test can tell that later polls added rows.
    document.body.dataset.firstRows = String(etaChart.data.datasets[0].data.length);
    document.body.dataset.firstState = job.state;
    ready();
    every(1000, async () => { if (!done) await poll(); });
  };
})();
