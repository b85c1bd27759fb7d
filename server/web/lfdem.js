// lfdem dashboard: what every page shares. Loaded first, so its error hook sees failures in the
// scripts after it (Chart.js, jobs.js, sweeps.js).
//
// - Errors (window.onerror, unhandled rejections, console.error) are counted in
//   body[data-errors] and listed in #errors: the browser test reads both.
// - Every chart, once drawn, carries data-points = the number of points Chart.js placed on the
//   canvas, so a test can tell "drawn with the daemon's data" from "empty" or "not drawn";
//   data-clipped (markers or error bars cut by the frame: redraw() fits each axis to the data
//   with a margin, so 0), data-x-labels / data-y-labels (tick labels shown) and data-x-log /
//   data-y-log.
// - api.get/api.post speak the daemon's JSON API; both send the bearer token kept in
//   localStorage (the token box in the header): with --token-file every route needs it.
// - A tiny hash router: #/ (jobs and sweeps), #/jobs/ID, #/sweeps/ID, #/studies, #/studies/ID. Timers and charts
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
  // `digits` significant digits; an exponent only outside [1e-3, 1e4), so a column never has
  // "7.9e+2" beside "1269" (toPrecision writes 790 to two digits so).
  function num(x, digits = 4) {
    if (x === null || x === undefined || !Number.isFinite(Number(x))) return "–";
    const v = Number(x);
    if (Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3)) return v.toExponential(digits - 1);
    const s = v.toPrecision(digits);
    return s.includes("e") ? String(Number(s)) : s;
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
  // The actions a user may take on a job in this state, from the contract's transitions.
  function userActions(state) {
    const s = contract.job_states.find((x) => x.name === state);
    return s ? s.transitions.filter((t) => t.actor === "user").map((t) => t.action) : [];
  }
  // A point's numbers are final once its job is closed and ended well (the contract's closed and
  // follow "stop_ok"): anything else (running, queued, paused, cancelled) is provisional.
  function isFinal(state) {
    const s = contract.job_states.find((x) => x.name === state);
    return Boolean(s && s.closed && s.follow === "stop_ok");
  }
  function isClosed(state) {
    const s = contract.job_states.find((x) => x.name === state);
    return Boolean(s && s.closed);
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

  // The frame of a plot fitted to its data: each axis spans every counted point with its error
  // bar and a margin, so no marker or bar is cut by the plot's edge (a guide curve may be).
  // Called before each update; an axis with a fixed min/max in `axes` keeps it.
  function frame(c) {
    for (const id of ["x", "y"]) {
      const sc = c.options.scales[id];
      const log = sc.type === "logarithmic";
      let lo = Infinity, hi = -Infinity;
      c.data.datasets.forEach((ds) => {
        if (ds.uncounted || ds.hidden) return;
        for (const d of ds.data) {
          if (!d || !Number.isFinite(d[id])) continue;
          const e = id === "y" ? (Number.isFinite(d.yerr) ? d.yerr : 0)
                               : (Number.isFinite(d.xerr) ? d.xerr : 0);
          for (const v of [d[id] - e, d[id], d[id] + e])
            if (Number.isFinite(v) && (!log || v > 0)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
        }
      });
      sc.min = sc.max = sc.suggestedMin = sc.suggestedMax = undefined;
      // Only markers and error bars need room: a bare line (a time series) may touch the frame,
      // and its axes keep Chart.js's own bounds (strain from 0, not from -0.5).
      const room = c.data.datasets.some((ds) => !ds.uncounted && !ds.hidden &&
        (Number(ds.pointRadius) > 0 ||
         ds.data.some((d) => d && Number(id === "y" ? d.yerr : d.xerr) > 0)));
      if (!Number.isFinite(lo) || !room) continue;
      if (log) {
        const f = Math.max(1.15, Math.pow(hi / lo, 0.06));
        sc.min = lo / f; sc.max = hi * f;
      } else {
        // Suggested, not fixed: Chart.js widens a linear axis to its next round ticks, so the
        // ends are labelled 15, not 12.1.
        const pad = hi > lo ? 0.06 * (hi - lo) : Math.max(Math.abs(hi) * 0.1, 1e-3);
        sc.suggestedMin = lo - pad; sc.suggestedMax = hi + pad;
      }
    }
  }
  function redraw(c) { frame(c); c.update("none"); }

  // Log-axis tick labels: Chart.js labels only 1, 2 and 5 times a power of ten, which leaves a
  // range within one decade (η_r from 3 to 8) with one label or none. Label those when they
  // are three or more (only the powers of ten past twelve of them), else every tick at an
  // integer multiple of its power of ten, else all. Chart.js's own skipping is off on log axes:
  // it drops ticks by position and would as soon drop the labelled ones as the blank ones.
  function logTicks(value, index, ticks) {
    const sig = (v) => v / Math.pow(10, Math.floor(Math.log10(v)) );
    const near = (a, b) => Math.abs(a - b) < 1e-9 * Math.max(1, Math.abs(b));
    const oneTwoFive = ticks.filter((t) => [1, 2, 5].some((k) => near(sig(t.value), k))).length;
    const whole = ticks.filter((t) => near(sig(t.value), Math.round(sig(t.value)))).length;
    const powers = ticks.filter((t) => near(sig(t.value), 1)).length;
    const s = sig(value);
    const show = powers >= 3 && oneTwoFive > 12 ? near(s, 1)
               : oneTwoFive >= 3 ? [1, 2, 5].some((k) => near(s, k))
               : whole >= 3 ? near(s, Math.round(s)) : true;
    if (!show) return "";
    // Three significant digits without trailing zeros: 5, 20, 0.3, 2000, 1.5e+4.
    return num(value, 3).replace(/(\.\d*?)0+(e|$)/, "$1$2").replace(/\.(e|$)/, "$1");
  }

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
      // The evidence for "nothing clipped": counted markers and error-bar ends outside the
      // plot area (a bar running down to a log axis's floor is drawn to the edge on purpose).
      const { chartArea: a, scales } = chart;
      let clipped = 0;
      chart.data.datasets.forEach((ds, i) => {
        const meta = chart.getDatasetMeta(i);
        if (ds.uncounted || !chart.isDatasetVisible(i)) return;
        const ys = scales[meta.yAxisID];
        meta.data.forEach((pt, j) => {
          const d = ds.data[j];
          if (pt.skip || !d || !Number.isFinite(pt.x) || !Number.isFinite(pt.y)) return;
          const r = Number(ds.pointRadius) || 0;
          const ends = [pt.y - r, pt.y + r];
          if (Number.isFinite(d.yerr) && d.yerr > 0) {
            ends.push(ys.getPixelForValue(d.y + d.yerr));
            if (!(ys.type === "logarithmic" && d.y - d.yerr <= 0)) ends.push(ys.getPixelForValue(d.y - d.yerr));
          }
          const out = pt.x - r < a.left - 0.5 || pt.x + r > a.right + 0.5 ||
                      ends.some((y) => y < a.top - 0.5 || y > a.bottom + 0.5);
          clipped += out;
        });
      });
      chart.canvas.dataset.clipped = String(clipped);
      // How many tick labels each axis shows (after Chart.js's own skipping).
      for (const id of ["x", "y"]) {
        const sc = scales[id];
        if (!sc) continue;
        chart.canvas.dataset[id + "Labels"] =
          String(sc.ticks.filter((t) => t.label !== "" && t.label != null).length);
        chart.canvas.dataset[id + "Log"] = sc.type === "logarithmic" ? "1" : "0";
      }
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

  // axes: {x: {title, log}, y: {title, log}}; plugins: Chart.js plugins of this chart alone.
  function chart(canvas, datasets, axes, extra = {}, plugins = []) {
    const scale = (a) => ({ type: a.log ? "logarithmic" : "linear",
                            title: { display: true, text: a.title },
                            ticks: a.log ? { callback: logTicks, autoSkip: false } : {} });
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
      plugins: [errorBars, pointCount, ...plugins],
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
    const hash = location.hash.replace(/^#\/?/, "").split("?")[0];
    const [kind, id] = hash.split("/");
    let page = "list";
    if (kind === "jobs" && id) page = "job";
    else if (kind === "sweeps" && id) page = "sweep";
    else if (kind === "studies") page = id ? "study" : "studies";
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

  // Switches one axis of a chart between linear and logarithmic.
  function setLog(c, id, log) {
    const sc = c.options.scales[id];
    sc.type = log ? "logarithmic" : "linear";
    sc.ticks = log ? { callback: logTicks, autoSkip: false } : {};
    redraw(c);
  }
  // The hash's query (#/jobs/ID?log=1): view settings that a link keeps.
  function hashParams() {
    const q = location.hash.split("?")[1] || "";
    return new URLSearchParams(q);
  }
  function setHashParam(k, v) {
    const [path] = location.hash.split("?");
    const p = hashParams();
    if (v === null) p.delete(k); else p.set(k, v);
    const q = p.toString();
    history.replaceState(null, "", path + (q ? "?" + q : ""));
  }

  const token = () => localStorage.getItem(TOKEN_KEY);
  return { token, api, el, num, bar, color, panel, chart, every, ready, fail, pages, start, route, stops,
           column, specKey, redraw, setLog, hashParams, setHashParam, userActions, isFinal,
           isClosed };
})();
// Started once every script has run (they are not deferred, so all have by this event); from
// here rather than an inline script, which the Content-Security-Policy (script-src 'self') blocks.
document.addEventListener("DOMContentLoaded", () => lfdem.start());
