// smithpred designer, the on-demand panels: the VM map and the robustness verdict (smithpred
// analyze), identification of an uploaded CSV (smithpred identify), a quick tune (smithpred tune)
// and the digital controller (smithpred export), each with a progress indicator. Loaded before
// app.js, whose helpers (doc, post, fmt, withoutSweeps, renderControls, changed, ...) they call
// once the page runs; as there, every number comes from the API.
"use strict";

// ------------------------------------------------------------------ on demand (streamed)
async function streamAnalyze(d, label, where = "", url = "/api/analyze/stream") {
  const bar = document.getElementById(where ? `${where}-progress` : "progress");
  const text = document.getElementById(where ? `${where}-progress-label` : "progress-label");
  const err = document.getElementById(where ? `${where}-error` : "ondemand-error");
  err.textContent = "";
  bar.hidden = false;
  bar.value = 0;
  text.textContent = `${label}…`;
  const r = await fetch(url, { method: "POST",
    headers: { "Content-Type": "application/json" }, body: JSON.stringify({ arm: d }) });
  if (!r.ok) {
    const data = await r.json();
    bar.hidden = true;
    text.textContent = "";
    err.textContent = data.issues.map((i) => i.text).join("\n");
    return null;
  }
  const reader = r.body.getReader();
  const decoder = new TextDecoder();
  let buffer = "";
  let last = null;
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buffer += decoder.decode(value, { stream: true });
    let i;
    while ((i = buffer.indexOf("\n")) >= 0) {
      const line = JSON.parse(buffer.slice(0, i));
      buffer = buffer.slice(i + 1);
      if (line.progress !== undefined) {
        bar.value = line.done / line.total;
        text.textContent = `${line.progress}: ${line.done}/${line.total}`;
      } else {
        last = line;
      }
    }
  }
  bar.hidden = true;
  text.textContent = "";
  if (last && last.issues) { err.textContent = last.issues.map((i) => i.text).join("\n"); return null; }
  return last && last.result;
}
function numberOf(id) { return parseInput(document.getElementById(id).value); }
async function runVmMap() {
  const c = doc.controller || {};
  const Khat = c.K_hat ?? doc.plant.K;
  const That = c.Td_hat ?? doc.plant.Td;
  const n = numberOf("vm-n");
  const [klo, khi, tlo, thi] = ["vm-k-lo", "vm-k-hi", "vm-td-lo", "vm-td-hi"].map(numberOf);
  doc.analysis = doc.analysis || {};
  doc.analysis.vm_map = {
    K: { min: klo * Khat, max: khi * Khat, points: n },
    Td: { min: That + tlo, max: That + thi, points: n },
  };
  writeHash();
  const result = await streamAnalyze(withoutSweeps(doc, "vm_map"), "VM map");
  if (!result || !result.vm_map) return;
  const vm = result.vm_map;
  const tk = trueValue("K");
  const ttd = trueValue("Td");
  await Plotly.react("plot-vm", [
    { type: "heatmap", x: vm.Td.map((t) => t - That), y: vm.K.map((k) => k / Khat), z: vm.vm,
      colorscale: "Viridis", colorbar: { title: { text: "VM" } }, hoverongaps: false },
    { x: [ttd - That], y: [tk / Khat], mode: "markers", name: "true plant",
      marker: { symbol: "star", size: 14, color: "white", line: { color: "black", width: 1 } } },
  ], {
    title: { text: `vector margin over (K/K̂, Td − T̂d): ${vm.stable_points}/${vm.points} stable (blank: unstable)`,
      font: { size: 13 } },
    xaxis: { title: { text: "Td − T̂d [s]" } }, yaxis: { title: { text: "K/K̂" } },
    margin: { l: 50, r: 10, t: 30, b: 35 },
  }, PLOT_CONFIG);
  document.getElementById("plot-vm").dataset.points = String(vm.points);
}
async function runRobustness() {
  const rel = numberOf("rob-rel");
  const family = document.getElementById("rob-family").value;
  doc.plant.uncertainty = { relative: typeof rel === "number" ? rel / 100 : rel };
  doc.analysis = doc.analysis || {};
  doc.analysis.robustness = { ...(doc.analysis.robustness || {}), families: [family] };
  writeHash();
  const result = await streamAnalyze(withoutSweeps(doc, "robustness"), family);
  const box = document.getElementById("robustness");
  if (!result) { box.textContent = ""; return; }
  const rob = result.robustness[family];
  box.className = "verdict " + (rob.all_stable ? "ok" : "bad");
  box.dataset.allStable = String(rob.all_stable);
  box.textContent = `±${rel} % (${family}): ${rob.members} plants, ${rob.stable} stable (exact), ` +
    `${rob.small_gain} meet |Δm| < 1/|T0| (3.6); worst max|Δm·T0| = ${fmt(rob.worst_peak)}` +
    ` (${rob.worst_member}): ${rob.all_stable ? "all stable" : "NOT all stable"}`;
}

// ------------------------------------------------------------------ identification
let identified = null;
async function runIdentify() {
  const file = document.getElementById("id-file").files[0];
  const err = document.getElementById("id-error");
  const box = document.getElementById("id-result");
  err.textContent = "";
  box.innerHTML = "";
  identified = null;
  document.getElementById("id-use").hidden = true;
  if (!file) { err.textContent = "choose a measurement CSV first"; return; }
  const body = { csv: await file.text(), name: file.name,
    frequency_response: document.getElementById("id-kind").value === "frequency",
    n_modes: numberOf("id-modes") };
  const periods = numberOf("id-periods");
  if (periods !== undefined) body.periods = periods;
  const bar = document.getElementById("id-progress");
  const label = document.getElementById("id-progress-label");
  bar.hidden = false;
  label.textContent = "fitting the arm…";
  let r;
  try {
    r = await post("/api/identify", JSON.stringify(body));
  } finally {
    bar.hidden = true;
    label.textContent = "";
  }
  if (!r.ok) {
    err.textContent = r.data.issues ? r.data.issues.map((i) => i.text).join("\n")
      : `server error ${r.status}`;
    return;
  }
  identified = r.data;
  const p = identified.parameters;
  const head = document.createElement("div");
  head.className = "verdict " + (identified.quality === "good" ? "ok" : "bad");
  head.textContent = `fit ${identified.fit_percent.toFixed(2)} %, quality ${identified.quality}` +
    (identified.notes.length ? ` (${identified.notes.join("; ")})` : "");
  box.appendChild(head);
  const table = document.createElement("table");
  table.innerHTML = `<tr><th></th><th>value</th><th>${100 * identified.level} % interval</th></tr>`;
  for (const [name, v] of Object.entries(p)) {
    const tr = document.createElement("tr");
    tr.dataset.name = name;
    tr.dataset.value = JSON.stringify(v.value);
    tr.innerHTML = `<th>${name}</th><td>${fmt(v.value)}</td><td>[${fmt(v.ci[0])}, ${fmt(v.ci[1])}]</td>`;
    table.appendChild(tr);
  }
  box.appendChild(table);
  document.getElementById("id-use").hidden = false;
}
function useIdentified() {
  // the fit as [plant.true]: K, Td, the rigid mode and every flexible pair
  if (!identified) return;
  const v = (name) => identified.parameters[name].value;
  const modes = [];
  for (let k = 1; identified.parameters[`omega${k}`] !== undefined; k++) {
    modes.push({ omega_tilde: v(`omega_tilde${k}`), zeta_tilde: v(`zeta_tilde${k}`),
      omega: v(`omega${k}`), zeta: v(`zeta${k}`) });
  }
  doc.plant.true = { K: v("K"), Td: v("Td"), omega0: v("omega0"), zeta0: v("zeta0"), modes };
  renderControls();
  changed();
}

// ------------------------------------------------------------------ quick tune
let tuned = null;
async function runTune() {
  const vm = numberOf("tune-vm");
  const dm = numberOf("tune-dm");
  const constraints = {};
  if (vm !== undefined) constraints.vector_margin = vm;
  if (dm !== undefined) constraints.delay_margin_s = dm;
  // the [tune] table of the arm file: `smithpred tune` of the downloaded file does the same
  doc.tune = { ...(doc.tune || {}), objective: document.getElementById("tune-objective").value,
    maxiter: numberOf("tune-maxiter"), popsize: numberOf("tune-popsize"), constraints };
  if (doc.tune.kind === undefined || doc.tune.kind !== doc.design.kind) delete doc.tune.kind;
  writeHash();
  document.getElementById("tune-apply").hidden = true;
  const box = document.getElementById("tune-result");
  box.textContent = "";
  tuned = await streamAnalyze(withoutSweeps(doc), "tuning", "tune", "/api/tune/stream");
  if (!tuned) return;
  const p = tuned.parameters;
  const ok = tuned.constraints.every((c) => c.met);
  box.className = "verdict " + (ok ? "ok" : "bad");
  box.dataset.kind = tuned.kind;
  box.textContent = `${tuned.kind}: ` + Object.keys(p).map((k) => `${k} = ${fmt(p[k])}`).join(", ") +
    `; ${tuned.objective} = ${fmt(tuned.objective_value)}, VM ${fmt(tuned.margins.vector_margin)},` +
    ` DM ${fmt(tuned.margins.delay_margin_s)} s` +
    (tuned.omega_h !== null ? `, ω_h ${fmt(tuned.omega_h)}` : "") +
    ` (${tuned.evaluations} evaluations, ${tuned.time_s.toFixed(1)} s)`;
  document.getElementById("tune-apply").hidden = tuned.kind === "general";
}
function applyTune() {
  // the tuned [design] (and [filter] when ω_h was tuned) into the controls
  if (!tuned) return;
  doc.design = { kind: tuned.kind };
  for (const k of DESIGN_PARAMS[tuned.kind]) doc.design[k] = tuned.parameters[k];
  if (tuned.objective === "setpoint_settling" && tuned.omega_h !== null) {
    doc.filter = { omega_h: tuned.omega_h };
  }
  renderControls();
  document.getElementById("tune-apply").hidden = true;
  changed();
}

// ------------------------------------------------------------------ digital controller
function exportBody() {
  return JSON.stringify({ arm: withoutSweeps(doc), Ts: numberOf("dig-ts"),
    precision: document.getElementById("dig-precision").value });
}
async function exportRequest(url, label, read) {
  // `smithpred export` on the server (seconds); an indeterminate bar meanwhile
  const bar = document.getElementById("dig-progress");
  const text = document.getElementById("dig-progress-label");
  const msg = document.querySelector('.msg[data-for="Ts"]');
  const err = document.getElementById("dig-error");
  msg.textContent = "";
  err.textContent = "";
  document.getElementById("dig-ts").classList.remove("invalid");
  bar.hidden = false;
  text.textContent = `${label}…`;
  try {
    const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" },
      body: exportBody() });
    if (r.ok) return await read(r);
    const data = await r.json();
    for (const issue of data.issues || []) {
      if (issue.path === "Ts") {
        msg.textContent = issue.text;
        document.getElementById("dig-ts").classList.add("invalid");
      } else {
        err.textContent += issue.text + "\n";
      }
    }
    return null;
  } finally {
    bar.hidden = true;
    text.textContent = "";
  }
}
const DIGITAL_ROWS = [["gain_margin_lower", "GM lower"], ["gain_margin_upper", "GM upper"],
  ["phase_margin_deg", "PM [deg]"], ["delay_margin_s", "DM [s]"], ["vector_margin", "VM"],
  ["vector_margin_frequency", "  at ω [rad/s]"]];
async function runDigital() {
  const s = await exportRequest("/api/export", "verifying the sampled loop", (r) => r.json());
  const box = document.getElementById("digital");
  if (!s) { box.hidden = true; return; }
  const body = box.querySelector("tbody");
  body.innerHTML = "";
  box.querySelector("thead tr").innerHTML =
    `<th></th><th>sampled, Ts = ${s.Ts} s</th><th>continuous</th>`;
  for (const [key, title] of DIGITAL_ROWS) {
    const tr = document.createElement("tr");
    const th = document.createElement("th");
    th.textContent = title;
    tr.appendChild(th);
    for (const loop of ["sampled", "continuous"]) {
      const td = document.createElement("td");
      const v = s.margins[loop][key];
      td.dataset.key = key;
      td.dataset.loop = loop;
      td.dataset.value = JSON.stringify(v);
      td.textContent = fmt(v);
      tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  const verdict = document.getElementById("digital-verdict");
  verdict.className = "verdict " + (s.stable ? "ok" : "bad");
  verdict.dataset.stable = String(s.stable);
  const dev = s.step_deviation.max_abs;
  verdict.textContent = `sampled loop ${s.stable ? "stable" : "UNSTABLE"} (exact: spectral ` +
    `radius ${s.spectral_radius.toPrecision(9)}); window N = ${s.window.N} samples + ` +
    `f = ${fmt(s.window.f)}; step response within ${fmt(dev)} of the continuous loop` +
    (s.aliasing.warning ? `; WARNING: π/Ts = ${fmt(s.aliasing.nyquist_frequency)} rad/s is ` +
      `below the fastest mode of the inverse filter (${fmt(s.aliasing.fastest_inverse_mode)})`
      : "");
  box.dataset.state = "fresh";
  box.hidden = false;
}
async function downloadC() {
  const blob = await exportRequest("/api/export.zip", "writing the C controller", (r) => r.blob());
  if (!blob) return;
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = "smithpred_controller.zip";
  document.body.appendChild(a);
  a.click();
  a.remove();
}
