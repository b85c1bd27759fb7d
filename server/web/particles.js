// The particles of a job: the flow-gradient (x-z) plane of a slab in y, drawn to scale from
// the JSON frames of GET /v1/jobs/{id}/snapshots/{k}, coloured by species, with the contact
// network (line width by normal force) on a toggle, a slider through the frames, and psi of
// each species against strain (GET /v1/jobs/{id}/structure) beside it. Drawn on a canvas by
// this page; nothing is fetched from anywhere but the daemon.
(() => {
  "use strict";
  const { api, el, num, panel, chart, color, route, specKey, stops } = lfdem;
  const SPECIES = ["#2f6fde", "#d9480f"];  // small, large

  // The slab: particles whose centre lies within the large radius of the mid-plane in y.
  function slab(frame) {
    const p = frame.particles, y0 = frame.box.Ly / 2;
    const half = Math.max(...p.radius);
    const keep = [];
    for (let i = 0; i < p.radius.length; i++) if (Math.abs(p.position[i][1] - y0) <= half) keep.push(i);
    return keep;
  }

  function draw(canvas, frame, showContacts) {
    const ctx = canvas.getContext("2d");
    const { Lx, Lz } = frame.box;
    const scale = Math.min(canvas.width / Lx, canvas.height / Lz);
    const X = (x) => x * scale, Z = (z) => canvas.height - z * scale;  // gradient upwards
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = "#888";
    ctx.strokeRect(0, canvas.height - Lz * scale, Lx * scale, Lz * scale);
    const inSlab = slab(frame), p = frame.particles;
    // As seen along -y: the far side of the slab first, each disc outlined, so the nearer
    // particle covers the farther one instead of blending with it.
    const order = [...inSlab].sort((a, b) => p.position[b][1] - p.position[a][1]);
    ctx.strokeStyle = "#fff";
    ctx.lineWidth = 1;
    for (const i of order) {
      ctx.beginPath();
      ctx.arc(X(p.position[i][0]), Z(p.position[i][2]), p.radius[i] * scale, 0, 2 * Math.PI);
      ctx.fillStyle = SPECIES[p.species[i] ? 1 : 0];
      ctx.fill();
      ctx.stroke();
    }
    let drawn = 0;
    if (showContacts) {
      const q = frame.pairs, member = new Set(inSlab);
      const force = q.contact_normal.map((f) => Math.abs(f));
      const fmax = Math.max(1e-300, ...force);
      ctx.strokeStyle = "#111";
      for (let k = 0; k < q.i.length; k++) {
        if (!q.contact_state[k] || !member.has(q.i[k]) || !member.has(q.j[k])) continue;
        const a = p.position[q.i[k]], b = p.position[q.j[k]];
        // Pairs across a periodic boundary would cross the picture: left out.
        if (Math.abs(a[0] - b[0]) > Lx / 2 || Math.abs(a[2] - b[2]) > Lz / 2) continue;
        ctx.lineWidth = 0.5 + 4 * force[k] / fmax;
        ctx.beginPath();
        ctx.moveTo(X(a[0]), Z(a[2]));
        ctx.lineTo(X(b[0]), Z(b[2]));
        ctx.stroke();
        drawn++;
      }
    }
    return { particles: inSlab.length, contacts: drawn };
  }

  // The job's snapshot spacing in strain (0: none), from its canonical spec.
  function spacing(job) {
    const key = specKey("output.snapshot_every_strain").split(".");
    let v = job.spec;
    for (const k of key) v = v && v[k];
    return Number(v) || 0;
  }

  // Mounts the view into `container` for job `id`. Resolves once the first frame is drawn
  // (or the job has no snapshot yet). Returns {refresh(job)}: called with the job document on
  // each poll while the job runs, it reads the list and the structure anew once the job's
  // strain has passed the next snapshot (reading the list costs the daemon a read of the
  // whole snapshot log, so not every second), and moves the slider to the newest frame if it
  // was there.
  async function mount(container, id) {
    // Operation ids of the snapshot and structure routes (the contract gives their paths).
    const pic = el("canvas", { id: "particles", width: 480, height: 480 });
    const toggle = el("input", { type: "checkbox", id: "contacts-toggle", checked: "checked" });
    const slider = el("input", { type: "range", id: "frame-slider", min: 0, max: 0, value: 0 });
    const caption = el("p", { class: "note", id: "frame-caption" });
    const psi = panel("chart-psi", "Layering ψ against strain");
    psi.note.textContent = "dashed: ψ of a uniform random configuration of the same N_s";
    container.append(el("div", { class: "grid" },
      el("section", { class: "panel" }, el("h2", { text: "Particles: the x–z plane of a slab in y" }),
         pic, el("div", {}, slider), el("label", {}, toggle, " contact network (line width by normal force)"),
         caption),
      psi.panel));
    const series = (label, i, key, dash) => ({ label, data: [], borderColor: color(i),
      backgroundColor: color(i), pointRadius: 0, borderDash: dash ? [5, 3] : undefined,
      uncounted: dash, key });
    const psiChart = chart(psi.canvas, [
      series("ψ small", 0, ["psi", "small"]), series("ψ large", 1, ["psi", "large"]),
      series("random, small", 0, ["psi_baseline", "small"], true),
      series("random, large", 1, ["psi_baseline", "large"], true),
    ], { x: { title: "strain" }, y: { title: "ψ" } });

    let count = -1, rows = [], lastStrain = -Infinity;
    const cache = new Map();
    async function show(k) {
      if (!cache.has(k)) cache.set(k, await api.get(route("getJobSnapshot", { id, k }) + "?format=json"));
      const frame = cache.get(k);
      const n = draw(pic, frame, toggle.checked);
      pic.dataset.frame = String(k);
      pic.dataset.particles = String(n.particles);
      pic.dataset.contacts = String(n.contacts);
      const row = rows.find((r) => r.index === k);
      caption.textContent = "frame " + k + " of " + count + " at strain " + num(frame.strain, 4) + ": " +
        n.particles + " particles in the slab |y − L_y/2| ≤ a_large, " +
        (toggle.checked ? n.contacts + " contacts drawn" : "contacts hidden") +
        (row ? "; ψ small " + num(row.psi.small, 3) + " (N " + row.count.small + "), large " +
               num(row.psi.large, 3) + " (N " + row.count.large + ")" : "");
    }
    async function refresh(job) {
      if (job) {
        const every = spacing(job), strain = (job.progress || {}).strain;
        if (!(every > 0)) return;
        if (!stops(job.state) && strain < lastStrain + every * (1 - 1e-9)) return;
      }
      const list = await api.get(route("listJobSnapshots", { id }));
      const frames = list.snapshots || [];
      if (frames.length) lastStrain = frames[frames.length - 1].strain;
      if (frames.length === count) return;
      const atEnd = Number(slider.value) === count - 1 || count <= 0;
      count = frames.length;
      if (!count) {
        caption.textContent = "no snapshot yet (output.snapshot_every_strain)";
        return;
      }
      // Asked after the list, the structure may already hold frames the list did not: the
      // chart keeps to the frames the slider offers, so the two always show the same set.
      const structure = await api.get(route("getJobStructure", { id }));
      rows = (structure.frames || []).filter((r) => r.index < count);
      for (const ds of psiChart.data.datasets)
        ds.data = rows.map((r) => ({ x: r.strain, y: r[ds.key[0]][ds.key[1]] }));
      psiChart.update("none");
      slider.max = String(count - 1);
      if (atEnd) slider.value = String(count - 1);
      await show(Number(slider.value));
    }
    slider.addEventListener("input", () => show(Number(slider.value)).catch((e) => console.error(String(e.message || e))));
    toggle.addEventListener("change", () => show(Number(slider.value)).catch((e) => console.error(String(e.message || e))));
    await refresh();
    return { refresh };
  }

  lfdem.particles = { mount, draw };
})();
