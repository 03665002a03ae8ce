// matspline edit: the page. It draws what the server computes (exact Bézier segments, control
// polygons, matrices, analysis, basis-function samples, locality, sweeps) and edits the knot file;
// it holds no spline mathematics of its own. The attributes it sets are the contract of
// docs/editor.md.
"use strict";

const TOKEN = document.querySelector('meta[name="token"]').content;
const SVG = "http://www.w3.org/2000/svg";
const W = 800, H = 560, MARGIN = 40;
const COLOURS = ["#1f5fbf", "#c0392b", "#27ae60", "#8e44ad", "#d35400", "#16a085"];
// The memo's Figure 1 tells a sweep's curves apart by their dashes.
const DASHES = ["", "12 6", "4 4", "14 4 3 4", "2 6", "18 8", "8 3 2 3 2 3"];

const state = {
  doc: null,          // the knot file, {"curves": [...]}
  families: [],       // GET /api/families
  ends: [],
  result: null,       // the last POST /api/evaluate
  curve: 0,           // the selected curve
  knot: null,         // the selected knot
  view: null,         // world → screen: {sx, ox, oy}
  moved: null,        // the locality answer while a knot is dragged
  sweep: null,        // the last POST /api/sweep
  inFlight: false,
  again: false,
  good: null,         // the last document the server accepted, as JSON
};

const $ = (sel) => document.querySelector(sel);
const el = (name, attrs) => {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  return e;
};

function setStatus(text, error) {
  const s = $("[data-status]");
  s.textContent = text;
  s.classList.toggle("error", !!error);
}

async function api(method, path, body) {
  const response = await fetch(path, {
    method,
    headers: { "content-type": "application/json", "x-matspline-token": TOKEN },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const type = response.headers.get("content-type") || "";
  const data = type.includes("json") ? await response.json() : await response.text();
  if (!response.ok) throw new Error(data.error || data || response.statusText);
  return data;
}

function curves() { return state.doc.curves; }
function current() { return curves()[state.curve]; }

// ---- the view: a fixed world-to-screen mapping, so that a segment the server leaves as it was
// is drawn exactly as it was.
function fitView() {
  let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  for (const c of curves()) for (const k of c.knots) {
    lo = [Math.min(lo[0], k[0]), Math.min(lo[1], k[1])];
    hi = [Math.max(hi[0], k[0]), Math.max(hi[1], k[1])];
  }
  const dx = Math.max(hi[0] - lo[0], 1e-6), dy = Math.max(hi[1] - lo[1], 1e-6);
  const s = Math.min((W - 2 * MARGIN) / dx, (H - 2 * MARGIN) / dy);
  state.view = { s, ox: W / 2 - s * (lo[0] + hi[0]) / 2, oy: H / 2 + s * (lo[1] + hi[1]) / 2 };
}
const toScreen = (p) => [state.view.ox + state.view.s * p[0], state.view.oy - state.view.s * p[1]];
const num = (x) => x.toFixed(3);

function segmentPath(seg) {
  const [a, b, c, d] = seg.map(toScreen);
  return `M${num(a[0])} ${num(a[1])}C${num(b[0])} ${num(b[1])} ${num(c[0])} ${num(c[1])} ${num(d[0])} ${num(d[1])}`;
}

// ---- drawing
function draw() {
  const r = state.result;
  if (!r) return;
  const layers = {};
  for (const name of ["polygon", "curves", "segments", "handles", "sweep"]) {
    layers[name] = $(`[data-layer="${name}"]`);
    layers[name].replaceChildren();
  }
  r.curves.forEach((c, k) => {
    const colour = COLOURS[k % COLOURS.length];
    const poly = c.polygon.map(toScreen).map((p) => `${num(p[0])},${num(p[1])}`).join(" ");
    layers.polygon.append(el("polyline", { points: poly, fill: "none", stroke: "#bbb", "stroke-dasharray": "3 3", "data-polygon": k }));
    const d = c.segments.map(segmentPath).join("");
    layers.curves.append(el("path", { d, fill: "none", stroke: colour, "stroke-width": k === state.curve ? 2.5 : 1.5, "data-curve-path": k, "data-spec": c.spec }));
    c.segments.forEach((seg, j) => {
      let stroke = "none";
      if (state.moved && state.moved.curve === k) stroke = state.moved.segments.includes(j) ? "#ff9800" : "none";
      layers.segments.append(el("path", { d: segmentPath(seg), fill: "none", stroke, "stroke-width": 6, "stroke-opacity": 0.6, "data-curve": k, "data-segment": j, "data-moved": stroke === "none" ? "no" : "yes" }));
    });
  });
  curves().forEach((c, k) => c.knots.forEach((p, i) => {
    const [x, y] = toScreen(p);
    const selected = k === state.curve && i === state.knot;
    const handle = el("circle", { cx: num(x), cy: num(y), r: 6, fill: selected ? "#ff9800" : "#fff", stroke: COLOURS[k % COLOURS.length], "stroke-width": 2, "data-curve": k, "data-knot": i });
    handle.addEventListener("pointerdown", (e) => startDrag(e, k, i));
    layers.handles.append(handle);
  }));
  if (state.sweep) drawSweep(layers.sweep);
  drawPanel(r.curves[state.curve]);
}

function drawSweep(layer) {
  state.sweep.curves.forEach((c, s) => {
    layer.append(el("path", { d: c.segments.map(segmentPath).join(""), fill: "none", stroke: "#333", "stroke-width": 1.5, "stroke-dasharray": DASHES[s % DASHES.length], "data-sweep-step": s, "data-spec": c.spec }));
  });
}

function drawPanel(c) {
  if (!c) return;
  $("[data-analysis] [data-spec]").textContent = c.spec;
  $("[data-analysis]").dataset.spec = c.spec;
  const table = $("[data-matrix]");
  table.replaceChildren();
  for (const row of c.matrix) {
    const tr = document.createElement("tr");
    for (const x of row) { const td = document.createElement("td"); td.textContent = x.toPrecision(6).replace(/\.?0+$/, ""); tr.append(td); }
    table.append(tr);
  }
  $("[data-analysis-text]").textContent = c.analysis_text;
  $("[data-joints-text]").textContent = c.joints_text;
  const plot = $("[data-plot]");
  plot.replaceChildren(el("rect", { width: 320, height: 160, fill: "#fff", stroke: "#ccc" }));
  const lo = Math.min(0, ...c.functions.flatMap((f) => f.slice(1)));
  const hi = Math.max(1, ...c.functions.flatMap((f) => f.slice(1)));
  const px = (t) => 10 + 300 * t, py = (v) => 150 - 140 * (v - lo) / (hi - lo);
  plot.append(el("line", { x1: 10, x2: 310, y1: py(0), y2: py(0), stroke: "#ddd" }));
  for (let b = 0; b < 4; b++) {
    const pts = c.functions.map((f) => `${num(px(f[0]))},${num(py(f[b + 1]))}`).join(" ");
    plot.append(el("polyline", { points: pts, fill: "none", stroke: COLOURS[b], "stroke-width": 1.5, "data-basis-function": b }));
  }
}

// ---- the controls
function family(name) { return state.families.find((f) => f.name === name); }

function buildControls() {
  const r = state.result && state.result.curves[state.curve];
  $('select[name="curve"]').replaceChildren(...curves().map((c, k) => new Option(`curve ${k}`, k, false, k === state.curve)));
  $('select[name="ends"]').value = r ? r.ends : "open";
  const basis = $('select[name="basis"]');
  basis.value = r ? r.family : "catmull-rom";
  $("[data-matrix-editor]").hidden = !r || r.family !== "matrix";
  const box = $("[data-params]");
  box.replaceChildren();
  const sweepParam = $('select[name="sweep-param"]');
  sweepParam.replaceChildren();
  const f = r && family(r.family);
  for (const [name, value] of (r ? r.params : [])) {
    const meta = f.params.find((p) => p.name === name);
    const label = document.createElement("label");
    const input = document.createElement("input");
    Object.assign(input, { type: "range", min: Math.min(meta.min, value), max: Math.max(meta.max, value), step: 0.01, value });
    input.dataset.param = name;
    const shown = document.createElement("output");
    shown.textContent = value;
    input.addEventListener("input", () => { shown.textContent = input.value; setParam(name, Number(input.value)); });
    label.append(`${name} `, input, shown);
    box.append(label);
    sweepParam.append(new Option(name, name));
  }
  buildKnotParams(f);
}

// Per-knot parameters of the selected knot: the family's keys, for the families that vary per
// knot (Kochanek–Bartels and the M-spline families; the server refuses the others).
function buildKnotParams(f) {
  const box = $("[data-knot-params]");
  box.replaceChildren();
  if (!f || state.knot === null || !f.params.length) return;
  const c = current();
  box.append(`knot ${state.knot}: `);
  for (const p of f.params) {
    const label = document.createElement("label");
    const input = document.createElement("input");
    const own = c.params && c.params[state.knot] && c.params[state.knot][p.name];
    Object.assign(input, { type: "number", step: 0.05, value: own === undefined ? "" : own, placeholder: "curve's" });
    input.dataset.knotParam = p.name;
    input.addEventListener("change", () => setKnotParam(p.name, input.value));
    label.append(`${p.name} `, input);
    box.append(label);
  }
}

function specOf(name, values) {
  return values.length ? `${name}(${values.map(([k, v]) => `${k}=${v}`).join(", ")})` : name;
}

function setParam(name, value) {
  const r = state.result.curves[state.curve];
  const values = r.params.map(([k, v]) => [k, k === name ? value : v]);
  current().basis = specOf(r.family, values);
  r.params = values;
  refresh();
}

function setKnotParam(name, text) {
  const c = current();
  if (!c.params) c.params = c.knots.map(() => ({}));
  if (text === "") delete c.params[state.knot][name];
  else c.params[state.knot][name] = Number(text);
  if (c.params.every((p) => !Object.keys(p).length)) delete c.params;
  refresh(true);
}

// Knots are spliced with whatever the file gives per knot (widths, parameters, colours).
function spliceKnot(c, at, remove, knot) {
  const insert = knot ? [knot] : [];
  c.knots.splice(at, remove, ...insert);
  if (Array.isArray(c.widths)) c.widths.splice(at, remove, ...(knot ? [c.widths[Math.max(0, at - 1)] ?? 1] : []));
  if (Array.isArray(c.params)) c.params.splice(at, remove, ...(knot ? [{}] : []));
  if (Array.isArray(c.color) && Array.isArray(c.color[0])) c.color.splice(at, remove, ...(knot ? [c.color[Math.max(0, at - 1)]] : []));
}

function editKnots(action) {
  const c = current(), n = c.knots.length;
  const i = state.knot === null ? n - 1 : state.knot;
  if (action === "add") {
    const [a, b] = [c.knots[n - 2] || c.knots[n - 1], c.knots[n - 1]];
    spliceKnot(c, n, 0, [2 * b[0] - a[0], 2 * b[1] - a[1], ...b.slice(2)]);
    state.knot = n;
  } else if (action === "insert") {
    const j = Math.min(i + 1, n - 1), a = c.knots[i], b = c.knots[j];
    spliceKnot(c, i + 1, 0, a.map((x, d) => (x + (b[d] ?? x)) / 2));
    state.knot = i + 1;
  } else if (action === "delete" && state.knot !== null) {
    spliceKnot(c, state.knot, 1);
    state.knot = null;
  }
  refresh(true);
}

// ---- talking to the server: one evaluation in flight, the latest edit sent next.
async function refresh(rebuild) {
  if (state.inFlight) { state.again = true; state.rebuild ||= rebuild; return; }
  state.inFlight = true;
  document.body.dataset.pending = "1";
  const sent = JSON.stringify(state.doc);
  try {
    state.result = await api("POST", "/api/evaluate", { document: state.doc });
    state.good = sent;
    setStatus(`${curves().length} curve(s)`);
  } catch (e) {
    // An edit the server refuses (a Bézier of 6 knots, a parameter at a pole) is undone: the
    // page goes on from the last document it accepted, and says why.
    setStatus(`${e.message} (undone)`, true);
    if (state.good && !state.again) {
      state.doc = JSON.parse(state.good);
      state.curve = Math.min(state.curve, curves().length - 1);
      rebuild = true;
      state.sweep = null;
    }
  }
  state.inFlight = false;
  if (state.again) { state.again = false; return refresh(rebuild || state.rebuild); }
  state.rebuild = false;
  if (rebuild) buildControls();
  draw();
  document.body.dataset.pending = "0";
}

function startDrag(e, k, i) {
  e.preventDefault();
  const changed = k !== state.curve || i !== state.knot;
  state.curve = k; state.knot = i;
  if (changed) buildControls();
  if ($('input[name="locality"]').checked) {
    api("POST", "/api/locality", { document: state.doc, curve: k, knot: i })
      .then((m) => { state.moved = m; draw(); })
      .catch((err) => setStatus(err.message, true));
  }
  const canvas = $("[data-canvas]");
  // The knot follows the pointer's travel since it was pressed, in client pixels scaled to the
  // drawing's units: the controls above the drawing may change height as a knot is selected, and
  // a click without a move leaves the knot where it is.
  const [x0, y0] = current().knots[i], ctm = canvas.getScreenCTM();
  let moved = false;
  const move = (ev) => {
    if (!moved && ev.clientX === e.clientX && ev.clientY === e.clientY) return;
    moved = true;
    const knot = current().knots[i];
    knot[0] = x0 + (ev.clientX - e.clientX) / ctm.a / state.view.s;
    knot[1] = y0 - (ev.clientY - e.clientY) / ctm.d / state.view.s;
    refresh();
  };
  const up = (ev) => {
    move(ev);
    window.removeEventListener("pointermove", move);
    window.removeEventListener("pointerup", up);
    state.moved = null;
    if (moved) refresh(); else draw();
  };
  // On the window: the handle under the pointer is redrawn with every answer.
  window.addEventListener("pointermove", move);
  window.addEventListener("pointerup", up);
  draw();
}

async function download(path, name) {
  try {
    const response = await fetch(path, { method: "POST", headers: { "content-type": "application/json", "x-matspline-token": TOKEN }, body: JSON.stringify({ document: state.doc }) });
    if (!response.ok) throw new Error((await response.json()).error);
    const a = document.createElement("a");
    a.href = URL.createObjectURL(await response.blob());
    a.download = name;
    a.click();
  } catch (e) { setStatus(e.message, true); }
}

function wire() {
  $('select[name="basis"]').replaceChildren(...state.families.map((f) => new Option(f.name, f.name)), new Option("matrix (type one)", "matrix"));
  $('select[name="ends"]').replaceChildren(...state.ends.map((e) => new Option(e, e)));
  $('select[name="curve"]').addEventListener("change", (e) => { state.curve = Number(e.target.value); state.knot = null; buildControls(); draw(); });
  $('select[name="basis"]').addEventListener("change", (e) => {
    const c = current();
    if (e.target.value === "matrix") { $("[data-matrix-editor]").hidden = false; return; }
    c.basis = e.target.value;
    delete c.params; // a knot's keys are its family's: another family starts from its own defaults
    refresh(true);
  });
  $('select[name="ends"]').addEventListener("change", (e) => { current().ends = e.target.value; refresh(true); });
  $('[data-action="apply-matrix"]').addEventListener("click", () => {
    const c = current();
    c.basis = `matrix(${$('textarea[name="matrix"]').value.trim()})`;
    delete c.params;
    refresh(true);
  });
  for (const action of ["add", "insert", "delete"]) $(`[data-action="${action}"]`).addEventListener("click", () => editKnots(action));
  $('[data-action="add-curve"]').addEventListener("click", () => {
    const c = current();
    curves().push({ knots: c.knots.map((k) => [k[0], k[1] + 1, ...k.slice(2)]), basis: c.basis || "catmull-rom", ends: c.ends || "open" });
    state.curve = curves().length - 1; state.knot = null;
    refresh(true);
  });
  $('[data-action="save"]').addEventListener("click", async () => {
    try {
      const r = await api("POST", "/api/save", { document: state.doc });
      setStatus(`saved ${r.saved} (${r.bytes} bytes)`);
      document.body.dataset.saved = String(Number(document.body.dataset.saved || 0) + 1);
    } catch (e) { setStatus(e.message, true); }
  });
  $('[data-action="export-svg"]').addEventListener("click", () => download("/api/export/svg", "curves.svg"));
  $('[data-action="export-usd"]').addEventListener("click", () => download("/api/export/usd", "curves.usda"));
  $('[data-action="export-png"]').addEventListener("click", () => download("/api/export/png", "curves.png"));
  $('[data-action="sweep"]').addEventListener("click", async () => {
    const param = $('select[name="sweep-param"]').value;
    if (!param) { setStatus("this basis has no parameter to sweep", true); return; }
    document.body.dataset.pending = "1";
    try {
      state.sweep = await api("POST", "/api/sweep", { document: state.doc, curve: state.curve, param, steps: Number($('input[name="sweep-steps"]').value) });
      setStatus(`${param} swept over ${state.sweep.values.join(", ")}`);
    } catch (e) { setStatus(e.message, true); }
    draw();
    document.body.dataset.pending = "0";
  });
  $('[data-action="clear-sweep"]').addEventListener("click", () => { state.sweep = null; draw(); });
}

async function start() {
  try {
    const f = await api("GET", "/api/families");
    state.families = f.families; state.ends = f.ends;
    state.doc = await api("GET", "/api/document");
    fitView();
    wire();
    await refresh(true);
  } catch (e) {
    setStatus(e.message, true);
  }
}

// For tests and scripts: the state the page draws from.
window.matsplineEditor = state;
start();
