// lfdem dashboard: what every page shares. Loaded first, so its error hook sees failures in the
// scripts after it (Chart.js, jobs.js, sweeps.js).
//
// - Errors (window.onerror, unhandled rejections, console.error) are counted in
//   body[data-errors] and listed in #errors: the browser test reads both.
// - Every chart, once drawn, carries data-points = the number of points Chart.js placed on the
//   canvas, so a test can tell "drawn with the daemon's data" from "empty" or "not drawn".
// - api.get/api.post speak the daemon's JSON API; both send the bearer token kept in
//   localStorage (the token box in the header): with --token-file every route needs it.
// - A tiny hash router: #/ (jobs and sweeps), #/jobs/ID, #/sweeps/ID. Timers and charts
//   belong to the current view and are dropped when it changes.
// - The API contract (GET /v1/contract, the one path written here) is read before the first
//   view: routes by operationId, where a follower stops, the time-series columns and the spec
//   keys come from the daemon's own tables. A name the contract does not know is an error
//   (recorded like any other), so a page that drifted from the daemon fails its browser test.
"use strict";

const lfdem = (() => {
  const body = document.body;

  function record(what) {
    body.dataset.errors = String(Number(body.dataset.errors || 0) + 1);
    const box = document.getElementById("errors");
    box.hidden = false;
    box.textContent += what + "\n";
  }
  window.addEventListener("error", (e) => record("error: " + e.message + " (" +
                                                 (e.filename || "") + ":" + (e.lineno || 0) + ")"));
  window.addEventListener("unhandledrejection", (e) => record("unhandled: " + String(e.reason)));
  const consoleError = console.error.bind(console);
  console.error = (...args) => { record("console.error: " + args.join(" ")); consoleError(...args); };

  // --- the API -----------------------------------------------------------------------------
  const TOKEN_KEY = "lfdem.token";
  async function parse(res, path) {
    const text = await res.text();
    let doc = null;
    try { doc = text ? JSON.parse(text) : null; } catch (_) { doc = null; }
    if (!res.ok) {
      const why = doc && doc.detail ? doc.detail : res.status + " " + res.statusText;
      const err = new Error(path + ": " + why);
      err.status = res.status;
      throw err;
    }
    return doc;
  }
  function auth(headers) {
    const token = localStorage.getItem(TOKEN_KEY);
    if (token) headers.Authorization = "Bearer " + token;
    return headers;
  }
  const api = {
    async get(path) {
      return parse(await fetch(path, { cache: "no-store", headers: auth({}) }), path);
    },
    async post(path, payload) {
      const headers = auth({ "Content-Type": "application/json" });
      const res = await fetch(path, { method: "POST", headers,
                                      body: payload === undefined ? "" : JSON.stringify(payload) });
      return parse(res, path);
    },
    // {"columns": [...], "rows": [[...]]} -> [{column: value}]
    records(table) {
      return table.rows.map((r) => Object.fromEntries(table.columns.map((c, i) => [c, r[i]])));
    },
  };

  // --- small DOM helpers ---------------------------------------------------------------------
  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null) continue;
      if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
      else if (k === "text") node.textContent = v;
      else node.setAttribute(k, v);
    }
    for (const c of children.flat()) {
      if (c !== null && c !== undefined) node.append(c instanceof Node ? c : String(c));
    }
    return node;
  }
  function num(x, digits = 4) {
    if (x === null || x === undefined || !Number.isFinite(Number(x))) return "–";
    const v = Number(x);
    return Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(digits - 1)
                                                                  : v.toPrecision(digits);
  }
  function bar(fraction) {
    const pct = Math.round(100 * Math.min(1, Math.max(0, fraction || 0)));
    return el("div", { class: "bar", title: pct + " %" }, el("span", { style: "width:" + pct + "%" }));
  }
  // --- the contract ------------------------------------------------------------------------
  const CONTRACT_PATH = "/v1/contract";
  let contract = null;
  async function loadContract() {
    if (!contract) contract = await api.get(CONTRACT_PATH);
    return contract;
  }
  function known(list, name, what) {
    if (!list.includes(name)) throw new Error("the daemon's contract has no " + what + " " + name);
    return name;
  }
  // route("getJob", {id: "j-000001"}) gives the job's path, its {id} filled in and encoded.
  function route(operationId, params = {}) {
    const r = contract.routes.find((x) => x.operation_id === operationId);
    if (!r) throw new Error("the daemon's contract has no route " + operationId);
    return r.path.replace(/\{(\w+)\}/g, (_, k) => encodeURIComponent(params[k]));
  }
  // A follower stops here: nothing happens to the job without a user's action.
  function stops(state) {
    const s = contract.job_states.find((x) => x.name === state);
    return Boolean(s && s.follower_stops);
  }
  const column = (name) => known(contract.columns.map((c) => c.name), name, "time-series column");
  const specKey = (path) => known(contract.spec_keys, path, "spec key");

  // --- charts -------------------------------------------------------------------------------
  const palette = ["#2f6fde", "#d9480f", "#2b8a3e", "#862e9c", "#e67700", "#0b7285", "#c2255c",
                   "#5c940d", "#364fc7", "#5f3dc4"];
  const color = (i) => palette[i % palette.length];

  // Vertical error bars: a point {x, y, yerr} gets a line from y - yerr to y + yerr with caps.
  // On a log axis a lower end at or below zero is drawn to the bottom of the plot.
  const errorBars = {
    id: "errorBars",
    afterDatasetsDraw(chart) {
      const { ctx, chartArea, scales } = chart;
      ctx.save();
      chart.data.datasets.forEach((ds, i) => {
        const meta = chart.getDatasetMeta(i);
        if (meta.hidden || !chart.isDatasetVisible(i)) return;
        const yScale = scales[meta.yAxisID];
        ctx.strokeStyle = ds.borderColor || "#333";
        ctx.lineWidth = 1.2;
        meta.data.forEach((pt, j) => {
          const d = ds.data[j];
          if (!d || !Number.isFinite(d.yerr) || d.yerr <= 0 || pt.skip) return;
          const lo = d.y - d.yerr;
          const yLo = yScale.type === "logarithmic" && lo <= 0 ? chartArea.bottom
                                                               : yScale.getPixelForValue(lo);
          const yHi = yScale.getPixelForValue(d.y + d.yerr);
          const top = Math.max(chartArea.top, Math.min(yHi, yLo));
          const bottom = Math.min(chartArea.bottom, Math.max(yHi, yLo));
          ctx.beginPath();
          ctx.moveTo(pt.x, top); ctx.lineTo(pt.x, bottom);
          ctx.moveTo(pt.x - 3, top); ctx.lineTo(pt.x + 3, top);
          ctx.moveTo(pt.x - 3, bottom); ctx.lineTo(pt.x + 3, bottom);
          ctx.stroke();
        });
      });
      ctx.restore();
    },
  };

  // Counts the points Chart.js actually placed (finite pixel position, not skipped) and writes
  // the count on the canvas: data-points, the browser test's evidence that a plot drew.
  const pointCount = {
    id: "pointCount",
    afterRender(chart) {
      let n = 0;
      chart.data.datasets.forEach((ds, i) => {
        if (ds.uncounted) return;  // drawn guides (a fitted law) are not data
        for (const pt of chart.getDatasetMeta(i).data)
          if (!pt.skip && Number.isFinite(pt.x) && Number.isFinite(pt.y)) n++;
      });
      chart.canvas.dataset.points = String(n);
    },
  };

  let charts = [];
  let timers = [];

  // A panel with a title, a canvas with the given id, and a note line; returns {panel, note}.
  function panel(id, title) {
    const canvas = el("canvas", { id });
    const note = el("p", { class: "note" });
    const p = el("div", { class: "panel" }, el("h2", { text: title }),
                 el("div", { class: "chart" }, canvas), note);
    return { panel: p, canvas, note };
  }

  // axes: {x: {title, log}, y: {title, log}}
  function chart(canvas, datasets, axes, extra = {}) {
    const scale = (a) => ({ type: a.log ? "logarithmic" : "linear",
                            title: { display: true, text: a.title } });
    const c = new Chart(canvas, {
      type: "scatter",
      data: { datasets },
      options: Object.assign({
        animation: false,
        maintainAspectRatio: false,
        parsing: false,
        normalized: true,
        showLine: true,
        elements: { point: { radius: 0 }, line: { borderWidth: 1.5 } },
        scales: { x: scale(axes.x), y: scale(axes.y) },
        plugins: { legend: { position: "bottom" } },
      }, extra),
      plugins: [errorBars, pointCount],
    });
    charts.push(c);
    return c;
  }

  // --- view lifecycle -----------------------------------------------------------------------
  // Runs fn every ms, but never two at once: a slow answer must not let two polls append the
  // same rows. An error stops nothing; it is reported like any other.
  function every(ms, fn) {
    let busy = false;
    timers.push(setInterval(async () => {
      if (busy) return;
      busy = true;
      try { await fn(); } catch (e) { console.error(String(e.message || e)); } finally { busy = false; }
    }, ms));
  }
  function ready() { body.dataset.ready = String(Number(body.dataset.ready || 0) + 1); }
  function fail(view, err) {
    view.append(el("p", { class: "state-failed", text: String(err.message || err) }));
    console.error(String(err.message || err));
  }

  const pages = {};
  function show() {
    timers.forEach(clearInterval);
    timers = [];
    charts.forEach((c) => c.destroy());
    charts = [];
    body.dataset.ready = "0";
    const view = document.getElementById("view");
    view.replaceChildren();
    const hash = location.hash.replace(/^#\/?/, "");
    const [kind, id] = hash.split("/");
    let page = "list";
    if (kind === "jobs" && id) page = "job";
    else if (kind === "sweeps" && id) page = "sweep";
    body.dataset.page = page;
    loadContract().then(() => {
      document.getElementById("api-link").href = route("getOpenApi");
      return pages[page](view, decodeURIComponent(id || ""));
    }).catch((e) => fail(view, e));
  }

  function start() {
    const box = document.getElementById("token");
    box.value = localStorage.getItem(TOKEN_KEY) || "";
    // A new token redraws the view: the collapse plot's fit is a POST and may have been refused.
    box.addEventListener("change", () => { localStorage.setItem(TOKEN_KEY, box.value.trim()); show(); });
    document.getElementById("token-form").addEventListener("submit", (e) => e.preventDefault());
    if (typeof Chart === "undefined") return record("Chart.js did not load");
    window.addEventListener("hashchange", show);
    show();
  }

  return { api, el, num, bar, color, panel, chart, every, ready, fail, pages, start, route, stops,
           column, specKey };
})();
// Started once every script has run (they are not deferred, so all have by this event); from
// here rather than an inline script, which the Content-Security-Policy (script-src 'self') blocks.
document.addEventListener("DOMContentLoaded", () => lfdem.start());
