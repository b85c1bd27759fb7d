// lfdem dashboard: the job list (#/) and the job page (#/jobs/ID).
//
// The list polls GET /v1/jobs (and GET /v1/sweeps) every 2 s while anything is queued or
// running; a sweep's bar is full once every point is closed. The job page draws eta_r (linear
// or log, #/jobs/ID?log=1 keeps the choice; the rows before analysis.discard_strain shaded),
// the stress split (eta_hydro, eta_contact, eta_repulsion, eta_dashpot), N1, N2 and the
// per-species MSD against strain from GET /v1/jobs/{id}/timeseries and, while the job runs,
// polls it with from_strain= the last strain it has, appending only the new rows. Above the
// plots: pause/resume/cancel, each enabled only where the contract's job_states let a user
// make it; the job's parent (from_job), the jobs continued from it and the sweeps holding it;
// download links (CSV, results.h5, the newest checkpoint and snapshot frame). The
// steady-state table (/result) and the MSD
// slopes (/msd) are read once at the start and again when the job stops. Below them, the
// particles of the job's snapshots and psi against strain (particles.js), refreshed with the
// same poll.
"use strict";

(() => {
  const { api, el, num, bar, panel, chart, color, every, ready, pages, route, stops, column,
          redraw, setLog, hashParams, setHashParam, userActions } = lfdem;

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

  // Every point stopped for good (closed states only): the bar is full, though a point that
  // converged early (until.rel_error) ran less strain than it planned.
  const allStopped = (counts) => Object.keys(counts).length > 0 &&
    Object.entries(counts).every(([state, n]) => n === 0 || lfdem.isClosed(state));
  function meter(s, fraction) {
    const b = bar(fraction);
    b.id = "sweep-bar-" + s.id;
    b.dataset.fraction = String(fraction || 0);
    return b;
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
      el("td", {}, meter(s, allStopped(counts) ? 1 : s.progress && s.progress.fraction)));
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
  // The stress split: the parts of eta_r by interaction (sample.hpp's columns).
  const SPLIT = [["eta_hydro", "hydrodynamic"], ["eta_contact", "contact"],
                 ["eta_repulsion", "repulsion"], ["eta_dashpot", "dashpot"]];
  const series = () => [column("eta_r"), column("N1"), column("N2"), column("msd_y_small"),
                        column("msd_z_small"), column("msd_y_large"), column("msd_z_large"),
                        ...SPLIT.map(([k]) => column(k))];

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

  // Pause, resume and cancel, each enabled exactly in the states where the contract's
  // transitions let a user make it; update(state) re-reads them after every poll.
  function actions(id, after) {
    const box = el("div", { class: "actions", id: "actions" });
    const buttons = ["pause", "resume", "cancel"].map((what) => el("button", {
      id: "action-" + what, text: what, onclick: async () => {
        try { await api.post(route(what + "Job", { id })); await after(); }
        catch (e) { alert(e.message); }
      } }));
    box.append(...buttons);
    box.update = (state) => {
      const allowed = userActions(state);
      for (const b of buttons) b.disabled = !allowed.includes(b.id.slice("action-".length));
      box.dataset.state = state;
      box.dataset.enabled = buttons.filter((b) => !b.disabled).map((b) => b.textContent).join(",");
    };
    return box;
  }

  // Downloads: the time series as CSV, results.h5, snapshots.h5, the newest checkpoint, the
  // newest snapshot frame (extended XYZ). With a token set, a click fetches with it and saves the answer: a
  // plain link would be refused by a daemon that wants a token.
  function download(href, text, name) {
    return el("a", { href, text, download: name, class: "download", onclick: async (e) => {
      const token = lfdem.token();
      if (!token) return;
      e.preventDefault();
      const res = await fetch(href, { headers: { Authorization: "Bearer " + token } });
      if (!res.ok) return alert(href + ": " + res.status + " " + res.statusText);
      const url = URL.createObjectURL(await res.blob());
      const a = el("a", { href: url, download: name });
      document.body.append(a); a.click(); a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
    } });
  }
  function downloads(job, frames) {
    const id = job.id;
    const links = [download(route("getJobTimeseries", { id }) + "?format=csv", "time series (CSV)",
                            id + "-timeseries.csv"),
                   download(route("getJobFile", { id, name: "results.h5" }), "results.h5 (HDF5)",
                            id + "-results.h5")];
    if (frames > 0) links.push(download(route("getJobFile", { id, name: "snapshots.h5" }),
                                        "snapshots.h5 (HDF5, every frame)", id + "-snapshots.h5"));
    const ckpt = (job.checkpoints || []).slice(-1)[0];
    if (ckpt) links.push(download(route("getJobFile", { id, name: ckpt.file }),
                                  "checkpoint at strain " + num(ckpt.strain, 3) + " (HDF5)",
                                  id + "-" + ckpt.file));
    if (frames > 0) {
      const k = frames - 1;
      links.push(download(route("getJobSnapshot", { id, k }) + "?format=extxyz",
                          "snapshot " + k + " (extended XYZ)", id + "-frame" + k + ".xyz"),
                 download(route("getJobSnapshot", { id, k }) + "?format=lammps-dump",
                          "snapshot " + k + " (LAMMPS dump)", id + "-frame" + k + ".dump"));
    }
    return el("div", { id: "downloads", class: "links", "data-count": links.length },
              "Download: ", links.flatMap((a, i) => (i ? [" · ", a] : [a])));
  }

  // The job's relatives: the parent it started from (configuration.from_job), the jobs that
  // started from it (among the newest 200), and the sweeps that hold it as a point.
  async function relatives(job) {
    const link = (kind, id, cls) => el("a", { href: "#/" + kind + "/" + encodeURIComponent(id),
                                              text: id, class: cls });
    const parts = [];
    const parent = ((job.spec || {}).configuration || {}).from_job;
    if (parent) parts.push(["started from ", link("jobs", parent, "parent-link")]);
    const list = (await api.get(route("listJobs") + "?limit=200")).jobs;
    const children = list.filter((j) => ((j.spec || {}).configuration || {}).from_job === job.id);
    if (children.length)
      parts.push(["continued by ", children.flatMap((c, i) => [i ? ", " : "", link("jobs", c.id, "child-link")])]);
    let sweeps = [];
    try { sweeps = (await api.get(route("listSweeps"))).sweeps; } catch (e) { if (e.status !== 404) throw e; }
    const holding = [];
    for (const s of sweeps) {
      const doc = await api.get(route("getSweep", { id: s.id }));
      const pt = (doc.points || []).find((p) => p.job_id === job.id);
      if (pt) holding.push([s.id, pt.index ?? pt.point]);
    }
    if (holding.length)
      parts.push(["point of sweep ", holding.flatMap(([sid, k], i) =>
        [i ? ", " : "", link("sweeps", sid, "sweep-link"), k === undefined ? "" : " (point " + k + ")"])]);
    return el("div", { id: "relatives", class: "links" },
              parts.length ? parts.flatMap((p, i) => (i ? [" · ", ...p] : p)).flat(Infinity)
                           : "no parent, child or sweep");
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
    const split = panel("chart-split", "Stress split: η_r by interaction");
    const normal = panel("chart-normal", "N1 and N2 against strain");
    const msd = panel("chart-msd", "Mean-square displacement against strain");
    const resultBox = el("div");
    const particlesBox = el("div");
    const downloadBox = el("div");
    const buttons = actions(id, () => poll());
    const rel = await relatives(job);
    view.append(title, meta, buttons, rel, downloadBox, el("div", { class: "grid" },
                eta.panel, split.panel, normal.panel, msd.panel), el("h2", { text: "Steady state" }),
                resultBox, el("h2", { text: "Microstructure" }), particlesBox);

    // The steady window starts at analysis.discard_strain (the daemon's value, from /result):
    // the rows before it are shaded, as the steady-state estimates leave them out.
    let discard = null;
    const discardWindow = {
      id: "discardWindow",
      beforeDatasetsDraw(c) {
        c.canvas.dataset.discard = discard === null ? "" : String(discard);
        if (discard === null || !(discard > 0)) return;
        const { ctx, chartArea: a, scales: { x } } = c;
        const right = Math.min(a.right, Math.max(a.left, x.getPixelForValue(discard)));
        ctx.save();
        ctx.fillStyle = "rgba(102, 112, 133, 0.13)";
        ctx.fillRect(a.left, a.top, right - a.left, a.bottom - a.top);
        ctx.fillStyle = "#667085";
        ctx.font = "11px system-ui, sans-serif";
        if (right - a.left > 60) ctx.fillText("discarded", a.left + 4, a.top + 12);
        ctx.restore();
      },
    };
    const logEta = hashParams().get("log") === "1";
    const etaChart = chart(eta.canvas, [line("η_r", 0)],
                           { x: { title: "strain" }, y: { title: "η_r", log: logEta } }, {},
                           [discardWindow]);
    const toggle = el("input", { type: "checkbox", id: "eta-log" });
    toggle.checked = logEta;
    toggle.addEventListener("change", () => {
      setLog(etaChart, "y", toggle.checked);
      setHashParam("log", toggle.checked ? "1" : null);
    });
    eta.panel.querySelector("h2").append(" ", el("label", { class: "toggle" }, toggle, " log η_r"));
    const splitChart = chart(split.canvas, SPLIT.map(([, label], i) => line(label, i + 3)),
                             { x: { title: "strain" }, y: { title: "η / η0" } }, {}, [discardWindow]);
    split.note.textContent = "hydrodynamic (solvent included), contact (springs and dashpot), " +
                             "repulsion, and the dashpot's share of the contact part";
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
        SPLIT.forEach(([k], i) => splitChart.data.datasets[i].data.push(at(k)));
        last = r.strain;
      }
      if (rows.length) [etaChart, splitChart, nChart, msdChart].forEach(redraw);
      eta.note.textContent = etaChart.data.datasets[0].data.length + " rows";
    }
    async function pullResult() {
      try {
        const result = await api.get(route("getJobResult", { id }));
        resultBox.replaceChildren(resultTable(result));
        if (Number.isFinite(result.discard_strain)) {
          discard = result.discard_strain;
          [etaChart, splitChart].forEach(redraw);
        }
      }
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
      buttons.update(job.state);
      await pullRows();
      if (particles) await particles.refresh(job);
      const frames = (await api.get(route("listJobSnapshots", { id }))).snapshots.length;
      downloadBox.replaceChildren(downloads(job, frames));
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
