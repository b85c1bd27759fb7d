// The particles of a job: the flow-gradient (x-z) plane of a slab in y, drawn to scale from
// the JSON frames of GET /v1/jobs/{id}/snapshots/{k}, coloured by species, with the contact
// network (line width by normal force) on a toggle, a slider through the frames, and psi of
// each species against strain (GET /v1/jobs/{id}/structure) beside it. Drawn on a canvas by
// this page; nothing is fetched from anywhere but the daemon.
(() => {
  "use strict";
  const { api, el, num, panel, chart, color, route } = lfdem;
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
    ctx.globalAlpha = 0.75;
    for (const i of inSlab) {
      ctx.beginPath();
      ctx.arc(X(p.position[i][0]), Z(p.position[i][2]), p.radius[i] * scale, 0, 2 * Math.PI);
      ctx.fillStyle = SPECIES[p.species[i] ? 1 : 0];
      ctx.fill();
    }
    ctx.globalAlpha = 1;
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

  // Mounts the view into `container` for job `id`. Resolves once the first frame is drawn
  // (or the job has no snapshot yet).
  async function mount(container, id) {
    // Operation ids of the snapshot and structure routes (the contract gives their paths).
    const list = await api.get(route("listJobSnapshots", { id }));
    const frames = list.snapshots || [];
    const pic = el("canvas", { id: "particles", width: 480, height: 480 });
    const toggle = el("input", { type: "checkbox", id: "contacts-toggle", checked: "checked" });
    const slider = el("input", { type: "range", id: "frame-slider", min: 0, max: Math.max(0, frames.length - 1),
                                 value: Math.max(0, frames.length - 1) });
    const caption = el("p", { class: "note", id: "frame-caption" });
    const psi = panel("chart-psi", "Layering ψ against strain");
    container.append(el("div", { class: "grid" },
      el("section", { class: "panel" }, el("h3", { text: "Particles, x–z plane of a slab in y" }), pic,
         el("label", {}, toggle, " contact network (width by normal force)"), slider, caption),
      psi.panel));
    if (!frames.length) {
      caption.textContent = "no snapshot yet (output.snapshot_every_strain)";
      return;
    }
    const structure = await api.get(route("getJobStructure", { id }));
    const rows = structure.frames || [];
    const psiChart = chart(psi.canvas, [
      { label: "ψ small", data: rows.map((r) => ({ x: r.strain, y: r.psi.small })), borderColor: color(0), pointRadius: 0 },
      { label: "ψ large", data: rows.map((r) => ({ x: r.strain, y: r.psi.large })), borderColor: color(1), pointRadius: 0 },
    ], { x: { title: "strain" }, y: { title: "ψ" } });
    psiChart.update("none");
    const cache = new Map();
    async function show(k) {
      if (!cache.has(k)) cache.set(k, await api.get(route("getJobSnapshot", { id, k }) + "?format=json"));
      const frame = cache.get(k);
      const n = draw(pic, frame, toggle.checked);
      const row = rows.find((r) => r.index === k);
      caption.textContent = "frame " + k + " at strain " + num(frame.strain, 4) + ": " + n.particles +
        " particles in the slab, " + n.contacts + " contacts drawn" +
        (row ? "; ψ small " + num(row.psi.small, 3) + ", large " + num(row.psi.large, 3) : "");
      document.body.dataset.frame = String(k);
    }
    slider.addEventListener("input", () => show(Number(slider.value)));
    toggle.addEventListener("change", () => show(Number(slider.value)));
    await show(Number(slider.value));
  }

  lfdem.particles = { mount, draw };
})();
