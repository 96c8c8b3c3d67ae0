// smithpred designer: edits an arm document (the arm file's tables as JSON), asks the server's
// /api for everything it shows and draws it with Plotly.js (served locally). No number is
// computed here: responses, frequency data and margins all come from the API.
"use strict";

const LABELS = {
  "design.a": ["a", "double closed-loop pole at −a (rad/s)"],
  "design.e": ["e", "free pole(s): −e, or s² + e s + f"],
  "design.f": ["f", "free poles: roots of s² + e s + f"],
  "design.n": ["n", "free pole −n (2.3.4)"],
  "design.omega_d": ["ω_d", "load frequency to reject (rad/s)"],
  "controller.K_hat": ["K̂", "gain estimate"],
  "controller.Td_hat": ["T̂d", "dead-time estimate (s)"],
  "controller.eps": ["ε", "roll-off of the approximate inverse"],
  "filter.omega_h": ["ω_h", "reference filter cut-off (rad/s), or auto / none"],
  "plant.true.K": ["K", "true velocity gain"],
  "plant.true.Td": ["Td", "true dead time (s)"],
  "plant.true.omega0": ["ω0", "true rigid mode (rad/s)"],
  "plant.true.zeta0": ["ζ0", "true rigid-mode damping"],
  "plant.K": ["K", "model velocity gain"],
  "plant.Td": ["Td", "model dead time (s)"],
  "plant.omega0": ["ω0", "model rigid mode (rad/s)"],
  "plant.zeta0": ["ζ0", "model rigid-mode damping"],
  "controller.pade_order": ["Padé order", "rational implementation (2.4), 1..10"],
  "simulation.horizon": ["horizon", "time responses over [0, horizon] (s)"],
  "simulation.dt": ["dt", "output sample spacing (s)"],
  "design.system_type": ["system type", "poles of Cv at s = 0"],
  "design.sinusoids": ["sinusoids", 'JSON, e.g. [{"omega": 1.5, "multiplicity": 1}]'],
  "design.free_poles": ["free poles", 'JSON, e.g. [-2, {"re": -1, "im": 1}]'],
};
const JSON_FIELDS = new Set(["design.sinusoids", "design.free_poles"]);
const MODE_KEYS = [["omega_tilde", "ω̃"], ["zeta_tilde", "ζ̃"], ["omega", "ω"], ["zeta", "ζ"]];
const DESIGN_PARAMS = {
  constant: ["a"], constant_ramp: ["a", "e"], constant_sinusoid: ["a", "e", "f", "omega_d"],
  constant_ramp_sinusoid: ["a", "e", "f", "n", "omega_d"],
  general: ["a", "system_type", "sinusoids", "free_poles"],
};
const DESIGN_DEFAULTS = { a: 1.0, e: 2.0, f: 3.0, n: 1.0, omega_d: 1.5, system_type: 1,
  sinusoids: [], free_poles: [] };
const ROWS = [
  ["stable", "stable (exact)"], ["gain_margin_lower", "GM lower"],
  ["gain_margin_upper", "GM upper"], ["phase_margin_deg", "PM [deg]"],
  ["crossover_frequency", "  at ω [rad/s]"], ["delay_margin_s", "DM [s]"],
  ["vector_margin", "VM"], ["vector_margin_frequency", "  at ω [rad/s]"],
];
// every axis of the live plots is given its type: Plotly would otherwise scan the data for dates
// on each redraw
const PLOT_CONFIG = { displaylogo: false, responsive: true };

// what tests and the latency benchmark read
window.smithpred = { renders: [], margins: [], phases: [], marginsUpdates: 0, lastRenderMs: null };

let doc = null;
let vectorMargin = null;
let live = null;

// ------------------------------------------------------------------ document paths
function segments(path) {
  return path.split(".").flatMap((part) => {
    const m = part.match(/^(.+)\[(\d+)\]$/);
    return m ? [m[1], Number(m[2]) - 1] : [part];
  });
}
function getPath(obj, path) {
  return segments(path).reduce((o, k) => (o == null ? undefined : o[k]), obj);
}
function setPath(obj, path, value) {
  const keys = segments(path);
  let o = obj;
  keys.slice(0, -1).forEach((k, i) => {
    if (o[k] == null) o[k] = typeof keys[i + 1] === "number" ? [] : {};
    o = o[k];
  });
  const last = keys[keys.length - 1];
  if (value === undefined) delete o[last]; else o[last] = value;
}
function parseInput(text) {
  const t = text.trim();
  if (t === "") return undefined;
  const x = Number(t);
  return /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/.test(t) && Number.isFinite(x) ? x : t;
}
function trueValue(key) {
  const t = (doc.plant.true || {})[key];
  return t === undefined ? doc.plant[key] : t;
}
function trueModes() {
  const t = doc.plant.true || {};
  return t.modes !== undefined ? t.modes : (doc.plant.modes || []);
}
function modesOf(base) {
  return base === "plant" ? (doc.plant.modes || []) : trueModes();
}
function ensureModes(base) {
  if (base === "plant") { doc.plant.modes = doc.plant.modes || []; return doc.plant.modes; }
  doc.plant.true = doc.plant.true || {};
  if (doc.plant.true.modes === undefined) {
    doc.plant.true.modes = JSON.parse(JSON.stringify(doc.plant.modes || []));
  }
  return doc.plant.true.modes;
}

// ------------------------------------------------------------------ fields
function fieldValue(path) {
  if (path.startsWith("plant.true.modes")) return getPath({ plant: { true: { modes: trueModes() } } }, path);
  if (path.startsWith("plant.true.")) return trueValue(path.slice("plant.true.".length));
  return getPath(doc, path);
}
function makeField(container, path, label, title) {
  container.classList.add("field");
  container.innerHTML = "";
  const lab = document.createElement("label");
  lab.textContent = label;
  lab.title = title || "";
  const input = document.createElement("input");
  input.dataset.path = path;
  input.size = 8;
  const v = fieldValue(path);
  const json = JSON_FIELDS.has(path);
  if (json) input.size = 24;
  input.value = v === undefined ? "" : (json ? JSON.stringify(v) : String(v));
  input.addEventListener("input", () => {
    let value = parseInput(input.value);
    if (json) { try { value = JSON.parse(input.value); } catch (e) { value = input.value; } }
    if (path.startsWith("plant.true.modes")) ensureModes("plant.true");
    else if (path.startsWith("plant.true.")) doc.plant.true = doc.plant.true || {};
    setPath(doc, path, value);
    if (/^plant\.(K|Td|omega0|zeta0|modes)/.test(path)) refreshTrue();
    changed();
  });
  const msg = document.createElement("span");
  msg.className = "msg";
  msg.dataset.for = path;
  lab.appendChild(input);
  container.appendChild(lab);
  container.appendChild(msg);
}
function refreshTrue() {
  // true-plant keys left out of [plant.true] are the model's: show what they now are
  document.querySelectorAll('input[data-path^="plant.true."]').forEach((input) => {
    if (input === document.activeElement) return;
    const v = fieldValue(input.dataset.path);
    input.value = v === undefined ? "" : String(v);
  });
  if ((doc.plant.true || {}).modes === undefined) renderModes("plant.true");
}
function renderDesignParams() {
  const box = document.getElementById("design-params");
  box.innerHTML = "";
  for (const name of DESIGN_PARAMS[doc.design.kind] || []) {
    const div = document.createElement("div");
    box.appendChild(div);
    const [label, title] = LABELS[`design.${name}`];
    makeField(div, `design.${name}`, label, title);
  }
}
function renderModes(base) {
  const box = document.getElementById(base === "plant" ? "model-modes" : "modes");
  box.innerHTML = "";
  modesOf(base).forEach((mode, i) => {
    const fs = document.createElement("div");
    fs.className = "mode";
    const head = document.createElement("div");
    head.className = "mode-head";
    head.textContent = `mode ${i + 1}`;
    const rm = document.createElement("button");
    rm.type = "button";
    rm.textContent = "remove";
    rm.addEventListener("click", () => { ensureModes(base).splice(i, 1); renderModes(base); changed(); });
    head.appendChild(rm);
    fs.appendChild(head);
    for (const [key, label] of MODE_KEYS) {
      const div = document.createElement("div");
      fs.appendChild(div);
      makeField(div, `${base}.modes[${i + 1}].${key}`, label + (i + 1), "");
    }
    box.appendChild(fs);
  });
}
function addMode(base) {
  const modes = ensureModes(base);
  const last = modes[modes.length - 1];
  const w0 = base === "plant" ? doc.plant.omega0 : trueValue("omega0");
  const start = last ? last.omega * 1.3 : w0 * 1.2;
  modes.push({ omega_tilde: start, zeta_tilde: 0.2, omega: start * 1.1, zeta: 0.05 });
  renderModes(base);
  changed();
}
function renderR0() {
  const sel = document.getElementById("r0hat");
  const v = (doc.controller || {}).R0_hat;
  sel.querySelector("option[value=table]").hidden = typeof v !== "object" || v === null;
  sel.value = v === undefined ? "plant" : (typeof v === "object" ? "table" : v);
}
function renderControls() {
  document.getElementById("kind").value = doc.design.kind;
  renderDesignParams();
  document.querySelectorAll("[data-field]").forEach((div) => {
    const [label, title] = LABELS[div.dataset.field];
    makeField(div, div.dataset.field, label, title);
  });
  renderModes("plant.true");
  renderModes("plant");
  renderR0();
  const vm = (doc.analysis || {}).vm_map;
  const c = doc.controller || {};
  const Khat = c.K_hat ?? doc.plant.K;
  const That = c.Td_hat ?? doc.plant.Td;
  if (vm && vm.K && vm.K.min !== undefined && vm.Td && vm.Td.min !== undefined) {
    document.getElementById("vm-k-lo").value = +(vm.K.min / Khat).toPrecision(6);
    document.getElementById("vm-k-hi").value = +(vm.K.max / Khat).toPrecision(6);
    document.getElementById("vm-td-lo").value = +(vm.Td.min - That).toPrecision(6);
    document.getElementById("vm-td-hi").value = +(vm.Td.max - That).toPrecision(6);
  }
  const rel = ((doc.plant.uncertainty || {}).relative);
  if (typeof rel === "number") document.getElementById("rob-rel").value = +(100 * rel).toPrecision(6);
}

// ------------------------------------------------------------------ messages
function showIssues(issues) {
  clearIssues();
  const general = [];
  for (const issue of issues) {
    const el = document.querySelector(`.msg[data-for="${CSS.escape(issue.path)}"]`);
    if (el) {
      el.textContent = issue.text;
      el.parentElement.querySelector("input").classList.add("invalid");
    } else {
      general.push(issue.text);
    }
  }
  document.getElementById("general-error").textContent = general.join("\n");
}
function clearIssues() {
  document.querySelectorAll(".msg").forEach((el) => { el.textContent = ""; });
  document.querySelectorAll("input.invalid").forEach((el) => el.classList.remove("invalid"));
  document.getElementById("general-error").textContent = "";
}
function setStatus(text, cls) {
  const el = document.getElementById("status");
  el.textContent = text;
  el.className = "status " + (cls || "");
}

// ------------------------------------------------------------------ API
async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body });
  const data = (r.headers.get("content-type") || "").includes("json") ? await r.json() : await r.text();
  return { ok: r.ok, status: r.status, data };
}
function withoutSweeps(d, keep) {
  const copy = JSON.parse(JSON.stringify(d));
  if (copy.analysis) {
    for (const k of ["vm_map", "robustness"]) if (k !== keep) delete copy.analysis[k];
  }
  return copy;
}

// ------------------------------------------------------------------ updates
let inflight = false;
let pendingSince = null;
let marginsSeq = 0;

let lastChange = null;

let hashTimer = null;

function changed() {
  // the address bar follows the design once typing pauses: history.replaceState costs the
  // browser enough CPU to slow the /api/live request it would otherwise run beside
  clearTimeout(hashTimer);
  hashTimer = setTimeout(writeHash, 600);
  const now = performance.now();
  lastChange = now;
  document.getElementById("margins").dataset.state = "stale";
  document.getElementById("digital").dataset.state = "stale";
  if (inflight) { if (pendingSince === null) pendingSince = now; return; }
  update(now);
}
async function update(started) {
  inflight = true;
  const body = JSON.stringify({ arm: doc });
  try {
    const r = await post("/api/live", body);
    if (r.ok) {
      const fetched = performance.now();
      clearIssues();
      live = r.data;
      await drawLive();
      window.smithpred.phases.push({ fetch: fetched - started, draw: performance.now() - fetched });
      const ms = performance.now() - started;
      window.smithpred.renders.push(ms);
      window.smithpred.lastRenderMs = ms;
      setStatus(`plots in ${ms.toFixed(0)} ms`, "ok");
      showWarnings(live.warnings);
      if (pendingSince === null) updateMargins();  // after the plots: they need not share the CPU
    } else if (r.status === 422) {
      showIssues(r.data.issues);
      setStatus("invalid value: see the marked field", "bad");
    } else {
      setStatus(`server error ${r.status}`, "bad");
    }
  } finally {
    inflight = false;
    if (pendingSince !== null) {
      const since = pendingSince;
      pendingSince = null;
      update(since);
    }
  }
}
async function updateMargins() {
  const seq = ++marginsSeq;
  const since = lastChange;
  const r = await post("/api/margins", JSON.stringify({ arm: withoutSweeps(doc) }));
  if (seq !== marginsSeq) return;
  const table = document.getElementById("margins");
  if (!r.ok) { table.dataset.state = "invalid"; return; }
  drawMargins(r.data.margins, r.data.unstable);
  table.dataset.state = "fresh";
  window.smithpred.margins.push(performance.now() - since);
  window.smithpred.marginsUpdates += 1;
}
function showWarnings(list) {
  const ul = document.getElementById("warnings");
  ul.innerHTML = "";
  for (const w of list || []) {
    const li = document.createElement("li");
    li.textContent = w;
    ul.appendChild(li);
  }
}

// ------------------------------------------------------------------ drawing
function fmt(v) {
  if (v === null || v === undefined) return "none";
  if (typeof v === "boolean") return v ? "stable" : "UNSTABLE";
  return Number(v).toPrecision(4);
}
function drawMargins(margins, unstable) {
  // as `smithpred analyze`: the exact UNSTABLE verdict first, the margins of an unstable loop
  // marked "!" (they measure the distance to instability of a stable loop only)
  const loops = Object.keys(margins);
  const table = document.getElementById("margins");
  const verdicts = document.getElementById("unstable");
  verdicts.innerHTML = "";
  for (const [loop, message] of Object.entries(unstable || {})) {
    const li = document.createElement("li");
    li.dataset.loop = loop;
    li.textContent = `${loop} plant: ${message}`;
    verdicts.appendChild(li);
  }
  const meaningless = loops.filter((l) => !margins[l].meaningful);
  const note = document.getElementById("meaningless");
  note.textContent = meaningless.length ? `! meaningless: the loop with the ${meaningless.join(" and ")}` +
    " plant is UNSTABLE (margins measure the distance to instability of a stable loop)" : "";
  table.querySelector("thead tr").innerHTML =
    "<th></th>" + loops.map((l) => `<th>${l} plant</th>`).join("");
  const body = table.querySelector("tbody");
  body.innerHTML = "";
  for (const [key, title] of ROWS) {
    const tr = document.createElement("tr");
    const th = document.createElement("th");
    th.textContent = title;
    tr.appendChild(th);
    for (const loop of loops) {
      const td = document.createElement("td");
      const v = margins[loop][key];
      td.dataset.key = key;
      td.dataset.loop = loop;
      td.dataset.value = JSON.stringify(v);
      td.textContent = fmt(v);
      if (key === "stable") td.className = v ? "ok" : "bad";
      else if (!margins[loop].meaningful) { td.textContent += " !"; td.className = "meaningless"; }
      tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  vectorMargin = margins.true.vector_margin;
  const plot = document.getElementById("plot-live");
  if (plot.data) Plotly.relayout(plot, { shapes: nyquistShapes() });
}
function nyquistShapes() {
  const circle = { type: "circle", xref: "x4", yref: "y6" };
  const shapes = [{ ...circle, x0: -1, y0: -1, x1: 1, y1: 1,
    line: { color: "black", width: 1, dash: "dot" } }];
  if (vectorMargin !== null) {
    shapes.push({ ...circle, x0: -1 - vectorMargin, x1: -1 + vectorMargin,
      y0: -vectorMargin, y1: vectorMargin, line: { color: "red", width: 1.2, dash: "dash" } });
  }
  return shapes;
}
// The four live plots are one Plotly figure (a redraw costs Plotly about as much per figure as
// per subplot): setpoint step (x, y, y2) and load step (x2, y3, y4) above, |T_yd(jω)| (x3, y5)
// and the Nyquist curve (x4, y6) below. No legends: the axis and panel titles name the curves.
const LEFT = [0, 0.45];
const RIGHT = [0.55, 1];
const TOP = [[0.81, 1], [0.58, 0.76]];  // velocity, torque
const BOTTOM = [0, 0.39];
function panelTitle(text, x, y) {
  return { text, x, y, xref: "paper", yref: "paper", xanchor: "left", yanchor: "bottom",
    showarrow: false, font: { size: 13 } };
}
function liveLayout() {
  const lin = (extra) => ({ type: "linear", ...extra });
  return {
    showlegend: false, margin: { l: 55, r: 10, t: 24, b: 40 }, uirevision: "live",
    xaxis: lin({ domain: LEFT, anchor: "y2", title: { text: "t [s]" } }),
    yaxis: lin({ domain: TOP[0], anchor: "x", title: { text: "velocity y" } }),
    yaxis2: lin({ domain: TOP[1], anchor: "x", title: { text: "torque u" } }),
    xaxis2: lin({ domain: RIGHT, anchor: "y4", title: { text: "t [s]" } }),
    yaxis3: lin({ domain: TOP[0], anchor: "x2", title: { text: "velocity y" } }),
    yaxis4: lin({ domain: TOP[1], anchor: "x2", title: { text: "torque u" } }),
    xaxis3: { type: "log", domain: LEFT, anchor: "y5", title: { text: "ω [rad/s]" } },
    yaxis5: { type: "log", domain: BOTTOM, anchor: "x3" },
    xaxis4: lin({ domain: RIGHT, anchor: "y6", range: [-3, 1.5], title: { text: "Re" } }),
    yaxis6: lin({ domain: BOTTOM, anchor: "x4", range: [-2.5, 2.5], scaleanchor: "x4",
      title: { text: "Im" } }),
    shapes: nyquistShapes(),
    annotations: [
      panelTitle("setpoint step (dashed: the reference)", 0.02, 1),
      panelTitle("load step (torque at the plant input)", 0.57, 1),
      panelTitle("|T_yd(jω)|: load to velocity", 0.02, 0.42),
      panelTitle("Nyquist: G = P·Cv (true plant); red: vector-margin circle", 0.57, 0.42),
    ],
  };
}
async function drawLive() {
  const sp = live.responses.setpoint;
  const ld = live.responses.load;
  const re = live.nyquist.re.map((x, i) => {
    const y = live.nyquist.im[i];
    return x === null || y === null || Math.hypot(x, y) > 1e3 ? null : x;
  });
  const im = live.nyquist.im.map((y, i) => (re[i] === null ? null : y));
  const Y = { line: { width: 1.6, color: "#1f77b4" } };
  const U = { line: { width: 1.2, color: "#ff7f0e" } };
  await Plotly.react("plot-live", [
    { x: sp.t, y: sp.y, name: "velocity y", ...Y },
    { x: sp.t, y: sp.u, name: "torque u", yaxis: "y2", ...U },
    { x: [sp.t[0], sp.t[sp.t.length - 1]], y: [1, 1], name: "reference", mode: "lines",
      line: { dash: "dash", color: "gray", width: 1 } },
    { x: ld.t, y: ld.y, name: "velocity y", xaxis: "x2", yaxis: "y3", ...Y },
    { x: ld.t, y: ld.u, name: "torque u", xaxis: "x2", yaxis: "y4", ...U },
    { x: live.omega, y: live.disturbance, name: "|T_yd|", xaxis: "x3", yaxis: "y5",
      line: { width: 1.4, color: "#1f77b4" } },
    { x: re, y: im, name: "G(jω)", xaxis: "x4", yaxis: "y6", line: { width: 1.4, color: "#1f77b4" } },
    { x: re, y: im.map((y) => (y === null ? null : -y)), name: "G(−jω)", xaxis: "x4",
      yaxis: "y6", line: { width: 0.8, dash: "dot", color: "#1f77b4" } },
    { x: [-1], y: [0], mode: "markers", marker: { symbol: "cross", color: "red", size: 9 },
      name: "−1", xaxis: "x4", yaxis: "y6" },
  ], liveLayout(), PLOT_CONFIG);
  document.body.dataset.rendered = String(window.smithpred.renders.length + 1);
}

// ------------------------------------------------------------------ URL state, download
function encodeDoc(d) {
  const bytes = new TextEncoder().encode(JSON.stringify(d));
  let s = "";
  bytes.forEach((b) => { s += String.fromCharCode(b); });
  return btoa(s).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}
function decodeDoc(text) {
  const s = atob(text.replace(/-/g, "+").replace(/_/g, "/"));
  return JSON.parse(new TextDecoder().decode(Uint8Array.from(s, (c) => c.charCodeAt(0))));
}
function writeHash() {
  clearTimeout(hashTimer);
  history.replaceState(null, "", `#arm=${encodeDoc(doc)}`);
}
async function download() {
  const r = await post("/api/arm.toml", JSON.stringify({ arm: doc }));
  if (!r.ok) { showIssues(r.data.issues); setStatus("fix the marked field to download", "bad"); return; }
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([r.data], { type: "application/toml" }));
  a.download = "arm.toml";
  document.body.appendChild(a);
  a.click();
  a.remove();
}

async function start() {
  const m = location.hash.match(/^#arm=([A-Za-z0-9_-]+)$/);
  if (m) {
    try { doc = decodeDoc(m[1]); } catch (e) { doc = null; }
  }
  if (!doc) doc = (await (await fetch("/api/arm")).json()).arm;
  renderControls();
  document.getElementById("kind").addEventListener("change", (ev) => {
    doc.design.kind = ev.target.value;
    for (const k of Object.keys(doc.design)) {
      if (k !== "kind" && !DESIGN_PARAMS[doc.design.kind].includes(k)) delete doc.design[k];
    }
    for (const k of DESIGN_PARAMS[doc.design.kind]) {
      if (doc.design[k] === undefined) doc.design[k] = DESIGN_DEFAULTS[k];
    }
    renderDesignParams();
    changed();
  });
  document.getElementById("add-mode").addEventListener("click", () => addMode("plant.true"));
  document.getElementById("add-model-mode").addEventListener("click", () => addMode("plant"));
  let r0table = (doc.controller || {}).R0_hat;
  document.getElementById("r0hat").addEventListener("change", (ev) => {
    doc.controller = doc.controller || {};
    const cur = doc.controller.R0_hat;
    if (typeof cur === "object" && cur !== null) r0table = cur;
    doc.controller.R0_hat = ev.target.value === "table" ? r0table : ev.target.value;
    changed();
  });
  document.getElementById("download").addEventListener("click", download);
  document.getElementById("share").addEventListener("click", () => {
    writeHash();
    if (navigator.clipboard) navigator.clipboard.writeText(location.href).catch(() => {});
    setStatus("link with this design in the address bar (copied)", "ok");
  });
  Plotly.newPlot("plot-vm", [], {
    title: { text: "vector-margin map: press \u201cVM map\u201d", font: { size: 13 } },
    xaxis: { title: { text: "Td − T̂d [s]" } }, yaxis: { title: { text: "K/K̂" } },
    margin: { l: 50, r: 10, t: 30, b: 35 },
  }, PLOT_CONFIG);
  document.getElementById("vm-run").addEventListener("click", runVmMap);
  document.getElementById("rob-run").addEventListener("click", runRobustness);
  document.getElementById("dig-run").addEventListener("click", runDigital);
  document.getElementById("tune-run").addEventListener("click", runTune);
  document.getElementById("id-run").addEventListener("click", runIdentify);
  document.getElementById("id-use").addEventListener("click", useIdentified);
  document.getElementById("tune-apply").addEventListener("click", applyTune);
  document.getElementById("dig-zip").addEventListener("click", downloadC);
  changed();
}
start();
