// The page of edwardsd (server/README.md, "Page"): polls the JSON API and draws with uPlot.
// Reads need no token; the one action here that changes anything (cancel) sends the token the
// user typed, as the API's own header. Text from jobs is set as text, never as HTML.
"use strict";

const POLL_MS = 2000;
const ANALYSIS_MS = 10000;
const MIN_ANALYSIS_TAPS = 50; // GetAnalysis refuses fewer (after discard)
const COLORS = [
  "#1f77b4",
  "#d62728",
  "#2ca02c",
  "#9467bd",
  "#ff7f0e",
  "#8c564b",
  "#e377c2",
  "#17becf",
];
const ENDED = new Set(["SUCCEEDED", "FAILED", "CANCELLED"]);

const $ = (id) => document.getElementById(id);
const state = {
  jobs: [], // the last GET /v1/jobs, all pages
  chosen: [], // ids shown in the charts, in the order chosen
  series: new Map(), // id -> {taps: [], phi: [], mean: [], lo: [], hi: [], sum, sum2}
  seen: new Map(), // id -> {t, taps}: first sight of a running job, for its rate
  analysisKey: "",
  analysisAt: 0,
  charts: {},
};

// ---- the API ------------------------------------------------------------------------------

function token() {
  return sessionStorage.getItem("edwards.token") || "";
}

async function api(path, options = {}) {
  const headers = {};
  if (token()) headers["Authorization"] = "Bearer " + token();
  const res = await fetch(path, { ...options, headers, cache: "no-store" });
  const text = await res.text();
  let body = null;
  try {
    body = JSON.parse(text);
  } catch (e) {
    body = null;
  }
  if (!res.ok) {
    const err = body && body.error ? body.error : { code: res.status, status: "", message: text };
    const e = new Error(err.message || res.statusText);
    e.code = err.code;
    e.status = err.status;
    e.field = err.field;
    throw e;
  }
  return body;
}

async function listJobs() {
  const jobs = [];
  let tokenParam = "";
  const label = $("label-filter").value.trim();
  for (let page = 0; page < 10; ++page) {
    let q = "/v1/jobs?page_size=1000";
    if (label) q += "&label=" + encodeURIComponent(label);
    if (tokenParam) q += "&page_token=" + encodeURIComponent(tokenParam);
    const r = await api(q);
    jobs.push(...r.jobs);
    tokenParam = r.next_page_token;
    if (!tokenParam) break;
  }
  $("jobs-note").textContent = tokenParam ? `first ${jobs.length} jobs` : "";
  return jobs;
}

// ---- formatting ---------------------------------------------------------------------------

function color(id) {
  const i = state.chosen.indexOf(id);
  return COLORS[(i < 0 ? 0 : i) % COLORS.length];
}

function duration(s) {
  if (!isFinite(s) || s < 0) return "";
  if (s < 90) return Math.round(s) + " s";
  if (s < 5400) return Math.round(s / 60) + " min";
  if (s < 172800) return (s / 3600).toFixed(1) + " h";
  return (s / 86400).toFixed(1) + " d";
}

// Remaining time of a running job: its rate seen by this page, else since its start.
function eta(job) {
  if (job.state === "QUEUED") return "queued";
  if (job.state !== "RUNNING") return "";
  const now = Date.now() / 1000;
  const left = job.taps_total - job.taps_done;
  const first = state.seen.get(job.id);
  if (!first) state.seen.set(job.id, { t: now, taps: job.taps_done });
  if (first && job.taps_done > first.taps) {
    return duration((left * (now - first.t)) / (job.taps_done - first.taps));
  }
  const start = job.start_time ? Date.parse(job.start_time) / 1000 : NaN;
  if (job.taps_done > 0 && isFinite(start)) {
    return "≈ " + duration((left * (now - start)) / job.taps_done);
  }
  return "";
}

function labelsText(labels) {
  return Object.entries(labels || {})
    .map(([k, v]) => (v ? k + "=" + v : k))
    .join(" ");
}

function cell(row, text, cls) {
  const td = row.insertCell();
  td.textContent = text;
  if (cls) td.className = cls;
  return td;
}

// ---- the jobs table -----------------------------------------------------------------------

function renderJobs() {
  const body = $("jobs").tBodies[0];
  body.replaceChildren();
  for (const job of state.jobs) {
    const row = body.insertRow();
    row.dataset.id = job.id;
    const pick = row.insertCell();
    const box = document.createElement("input");
    box.type = "checkbox";
    box.checked = state.chosen.includes(job.id);
    box.title = "show job " + job.id + " in the charts";
    box.addEventListener("change", () => toggle(job.id, box.checked));
    pick.append(box);
    if (box.checked) {
      const sw = document.createElement("span");
      sw.className = "swatch";
      sw.style.background = color(job.id);
      pick.append(sw);
    }
    cell(row, job.id, "num");
    cell(row, job.scene_name);
    cell(row, labelsText(job.labels));
    const st = cell(row, job.state, "state-" + job.state);
    if (job.error_message) st.title = job.error_message;
    cell(row, `${job.taps_done} / ${job.taps_total}`, "num");
    const bar = document.createElement("progress");
    bar.max = Math.max(1, job.taps_total);
    bar.value = job.taps_done;
    row.insertCell().append(bar);
    cell(row, eta(job));
    const s = job.summary;
    cell(
      row,
      s && s.n > 0
        ? `${s.mean.toFixed(5)} ± ${((s.mean_ci95.hi - s.mean_ci95.lo) / 2).toFixed(5)}`
        : "",
      "num",
    );
    const act = row.insertCell();
    if (!ENDED.has(job.state)) {
      const b = document.createElement("button");
      b.textContent = "cancel";
      b.addEventListener("click", () => cancel(job, b));
      act.append(b);
    }
  }
}

// Two clicks: the first arms the button for 4 s.
async function cancel(job, button) {
  if (!button.dataset.armed) {
    button.dataset.armed = "1";
    button.textContent = "cancel job " + job.id + "?";
    setTimeout(() => {
      delete button.dataset.armed;
      button.textContent = "cancel";
    }, 4000);
    return;
  }
  try {
    await api(`/v1/jobs/${encodeURIComponent(job.id)}:cancel`, { method: "POST" });
    message(`job ${job.id} cancelled`);
  } catch (e) {
    message(
      e.code === 401
        ? `cancel job ${job.id}: this server needs its token (type it in the token field): ${e.message}`
        : `cancel job ${job.id}: ${e.message}`,
    );
  }
  pollJobs();
}

function message(text) {
  $("action-message").textContent = text;
}

function toggle(id, on) {
  state.chosen = state.chosen.filter((x) => x !== id);
  if (on) state.chosen.push(id);
  writeHash();
  renderJobs();
  renderReference();
  drawTrace();
  state.analysisKey = "";
  pollJobs(); // the new job's taps now, not at the next tick
}

// ---- the chosen set, in the address (#jobs=1,2&reference=1&discard=0) ---------------------

function readHash() {
  const p = new URLSearchParams(location.hash.slice(1));
  state.chosen = (p.get("jobs") || "").split(",").filter((x) => x);
  if (p.get("discard")) $("discard").value = p.get("discard");
  state.reference = p.get("reference") || "";
}

function writeHash() {
  const p = new URLSearchParams();
  if (state.chosen.length) p.set("jobs", state.chosen.join(","));
  if (state.reference) p.set("reference", state.reference);
  if (Number($("discard").value) > 0) p.set("discard", $("discard").value);
  history.replaceState(null, "", "#" + p.toString().replace(/%2C/g, ","));
}

function renderReference() {
  const sel = $("reference");
  if (!state.chosen.includes(state.reference)) state.reference = state.chosen[0] || "";
  sel.replaceChildren(
    ...state.chosen.map((id) => new Option("job " + id, id, false, id === state.reference)),
  );
}

// ---- taps: each chosen job's new taps (page_token = the last tap held) ---------------------

async function pollTaps() {
  let grew = false;
  for (const id of state.chosen) {
    let s = state.series.get(id);
    if (!s) {
      s = { taps: [], phi: [], mean: [], lo: [], hi: [], sum: 0, sum2: 0 };
      state.series.set(id, s);
    }
    const job = state.jobs.find((j) => j.id === id);
    if (job && job.taps_done <= s.taps.length) continue;
    const after = s.taps.length ? s.taps[s.taps.length - 1] : 0;
    const r = await api(
      `/v1/jobs/${encodeURIComponent(id)}/taps` + (after ? `?page_token=${after}` : ""),
    );
    for (const t of r.taps) {
      if (s.taps.length && t.tap <= s.taps[s.taps.length - 1]) continue; // held already
      const n = s.taps.length + 1;
      s.taps.push(t.tap);
      s.phi.push(t.phi);
      s.sum += t.phi;
      s.sum2 += t.phi * t.phi;
      const m = s.sum / n;
      const sd = n > 1 ? Math.sqrt(Math.max(0, (s.sum2 - n * m * m) / (n - 1))) : NaN;
      const half = (1.96 * sd) / Math.sqrt(n);
      s.mean.push(m);
      s.lo.push(n > 1 ? m - half : null);
      s.hi.push(n > 1 ? m + half : null);
    }
    if (r.taps.length) grew = true;
  }
  if (grew) drawTrace();
}

// ---- charts -------------------------------------------------------------------------------

function width() {
  return Math.max(320, Math.min(1300, document.body.clientWidth - 20));
}
function smallWidth() {
  return Math.max(320, Math.min(440, Math.floor(document.body.clientWidth * 0.32)));
}

// uPlot needs one x array: join(tables) aligns each job's own, leaving nulls between. A chart
// whose series are the same as before only gets the new data (no flicker, zoom kept).
function chart(key, el, opts, tables) {
  const data = tables.length ? uPlot.join(tables) : [[]];
  const signature = JSON.stringify([
    opts.series.map((s) => s.label),
    opts.axes.map((a) => a.label),
  ]);
  const old = state.charts[key];
  if (old && old.signature === signature) return old.setData(data);
  if (old) old.destroy();
  el.replaceChildren();
  state.charts[key] = new uPlot(opts, data, el);
  state.charts[key].signature = signature;
}

// Tick labels with the digits that tell them apart (uPlot's own round 0.0025 to 0.003).
const ticks = (u, vals) => vals.map((v) => String(Number(v.toPrecision(4))));

const line = (stroke, width) => ({ stroke, width, points: { show: false } });
const dotsOnly = (stroke) => ({
  stroke,
  paths: () => null,
  points: { show: true, size: 4, fill: stroke },
});

function drawTrace() {
  const tables = [];
  const series = [{ label: "tap" }];
  let taps = 0;
  for (const id of state.chosen) {
    const s = state.series.get(id);
    if (!s || !s.taps.length) continue;
    taps += s.taps.length;
    const c = color(id);
    tables.push([s.taps, s.phi, s.mean, s.lo, s.hi]);
    series.push({ label: `φ job ${id}`, ...dotsOnly(c) });
    series.push({ label: `mean ${id}`, ...line(c, 2) });
    series.push({ label: `−95 % ${id}`, ...line(c, 1), dash: [4, 4] });
    series.push({ label: `+95 % ${id}`, ...line(c, 1), dash: [4, 4] });
  }
  $("trace-note").textContent = state.chosen.length ? `(${taps} taps)` : "(tick jobs to show)";
  $("trace").dataset.taps = String(taps);
  chart(
    "trace",
    $("trace"),
    {
      width: width(),
      height: 320,
      series,
      scales: { x: { time: false } },
      axes: [{ label: "tap" }, { label: "φ (area fraction)", size: 70 }],
      legend: { show: tables.length > 0, live: false },
    },
    tables,
  );
}

function analysisUrl() {
  const discard = Math.max(0, Math.floor(Number($("discard").value) || 0));
  return (
    `/v1/analysis?jobs=${state.chosen.map(encodeURIComponent).join(",")}` +
    `&reference=${encodeURIComponent(state.reference)}&curves=true&discard=${discard}`
  );
}

// The series of an analysis document by job: its name is the job's id or "jobs/ID".
const jobOf = (name) => String(name).replace(/^jobs\//, "");

function drawAnalysis(doc) {
  const opts = (label, ylabel) => ({
    width: smallWidth(),
    height: 280,
    scales: { x: { time: false } },
    axes: [
      { label, size: 50, values: ticks },
      { label: ylabel, size: 70, values: ticks },
    ],
    series: [{ label }],
    legend: { live: false },
  });
  // Densities
  const d = opts("φ", "P(φ)");
  const dt = [];
  for (const s of doc.series) {
    if (!s.density) continue;
    dt.push([s.density.phi, s.density.pdf]);
    d.series.push({
      label: "job " + jobOf(s.name),
      ...line(color(jobOf(s.name)), 2),
      spanGaps: true,
    });
  }
  chart("density", $("density"), d, dt);
  // Q-lines: the measured Q(V) and its fitted line over the fitted range
  const q = opts("V (m²)", "Q");
  const qt = [];
  for (const s of doc.series) {
    if (!s.q_curve || !s.overlap) continue;
    const c = color(jobOf(s.name));
    qt.push([s.q_curve.v, s.q_curve.q]);
    q.series.push({ label: "Q job " + jobOf(s.name), ...dotsOnly(c), spanGaps: true });
    const [v0, v1] = s.overlap.v_range;
    const fitted = (v) => s.overlap.slope * v + s.overlap.intercept;
    qt.push([
      [v0, v1],
      [fitted(v0), fitted(v1)],
    ]);
    q.series.push({ label: "fit", ...line(c, 2), spanGaps: true });
  }
  chart("qlines", $("qlines"), q, qt);
  // β(φ̄): β = β_rel + β0 with the ideal-quadron fit, else β_rel alone
  const iq = doc.ideal_quadron;
  const beta0 = iq ? iq.beta0 : 0;
  const pts = doc.series.map((s) => [s.phi_mean, s.beta_rel + beta0]);
  const b = opts("φ̄", iq ? "β (1/m²)" : "β − β_ref (1/m²)");
  const padded = (u, lo, hi) => {
    const d = (hi - lo) * 0.1 || Math.abs(hi) * 0.01 || 1;
    return [lo - d, hi + d];
  };
  b.scales = { x: { time: false, range: padded }, y: { range: padded } };
  const bt = doc.series.map((s, i) => [[pts[i][0]], [pts[i][1]]]);
  for (const s of doc.series) {
    const c = color(jobOf(s.name));
    b.series.push({
      label: "job " + jobOf(s.name),
      stroke: c,
      paths: () => null,
      points: { show: true, size: 9, fill: c },
    });
  }
  $("beta-note").textContent = iq
    ? ""
    : "β(φ̄): no ideal-quadron fit, so β − β_ref is drawn" +
      (doc.ideal_quadron_error ? ` (${doc.ideal_quadron_error})` : "");
  if (iq && pts.length) {
    const inv = 1 / iq.phi_rlp - 1 / iq.phi_rcp;
    const L = (x) => (Math.abs(x) < 1e-3 ? x / 3 : 1 / Math.tanh(x) - 1 / x);
    const lo = Math.min(...pts.map((p) => p[1])),
      hi = Math.max(...pts.map((p) => p[1]));
    const pad = Math.max(0.2 * (hi - lo), 0.05 * Math.abs(hi) + 1);
    const bx = [],
      by = [];
    for (let i = 0; i <= 60; ++i) {
      const beta = lo - pad + (i / 60) * (hi - lo + 2 * pad);
      const phi = 1 / (1 / iq.phi_rlp - inv * L((beta * inv) / iq.nz_over_vg));
      if (isFinite(phi) && phi > 0) {
        bx.push(phi);
        by.push(beta);
      }
    }
    bt.push([bx, by]);
    b.series.push({ label: "ideal quadron", ...line("#888", 1.5), spanGaps: true });
  }
  chart("beta", $("beta"), b, bt);
}

function clearAnalysis(note) {
  $("analysis-note").textContent = note;
  for (const key of ["density", "qlines", "beta"]) {
    if (state.charts[key]) {
      state.charts[key].destroy();
      delete state.charts[key];
    }
    $(key).replaceChildren();
  }
  $("beta-note").textContent = "";
}

// GET /v1/analysis for the chosen jobs, when each has the taps it needs and something changed
// (at most every ANALYSIS_MS while taps arrive; the server caches by its inputs).
async function pollAnalysis() {
  if (!state.chosen.length) return clearAnalysis("tick jobs to analyse");
  const discard = Math.max(0, Math.floor(Number($("discard").value) || 0));
  const counts = state.chosen.map((id) => (state.series.get(id) || { taps: [] }).taps.length);
  const short = state.chosen.filter((id, i) => counts[i] - discard < MIN_ANALYSIS_TAPS);
  if (short.length) {
    return clearAnalysis(
      `needs ${MIN_ANALYSIS_TAPS} taps after the discarded ${discard} ` +
        `(job ${short.join(", ")} ${short.length > 1 ? "have" : "has"} fewer)`,
    );
  }
  const key = analysisUrl() + "|" + counts.join(",");
  if (key === state.analysisKey) return;
  // Only more taps: at most every ANALYSIS_MS while some job still runs, at once when the last
  // has ended (its final taps).
  const sameRequest = state.analysisKey.startsWith(analysisUrl() + "|");
  const running = state.chosen.some((id) => {
    const job = state.jobs.find((j) => j.id === id);
    return job && !ENDED.has(job.state);
  });
  if (sameRequest && running && Date.now() - state.analysisAt < ANALYSIS_MS) return;
  state.analysisAt = Date.now();
  state.analysisKey = key;
  try {
    const doc = await api(analysisUrl());
    $("analysis-note").textContent =
      `${counts.reduce((a, b) => a + b, 0)} taps, reference job ${state.reference}`;
    drawAnalysis(doc);
  } catch (e) {
    clearAnalysis(`analysis: ${e.message}`);
  }
}

// ---- the loop -----------------------------------------------------------------------------

// One poll at a time: a click (cancel, a label) during one asks for another after it, so that
// two polls never fetch the same new taps twice.
let polling = null;
let pollAgain = false;
function pollJobs() {
  if (polling) {
    pollAgain = true;
    return polling;
  }
  polling = (async () => {
    do {
      pollAgain = false;
      await pollOnce();
    } while (pollAgain);
  })().finally(() => {
    polling = null;
  });
  return polling;
}

async function pollOnce() {
  try {
    state.jobs = await listJobs();
    $("server-status").textContent = "updated " + new Date().toLocaleTimeString();
    if (!state.defaulted && !state.chosen.length && state.jobs.length) {
      state.chosen = [state.jobs[state.jobs.length - 1].id]; // the newest job, once
      renderReference();
    }
    state.defaulted = true;
    renderJobs();
    await pollTaps();
    await pollAnalysis();
  } catch (e) {
    $("server-status").textContent = e.code
      ? `edwardsd answered ${e.code} ${e.status}: ${e.message} (retrying)`
      : `cannot reach edwardsd (${e.message}), retrying`;
  }
}

async function loop() {
  if (!document.hidden) await pollJobs();
  setTimeout(loop, POLL_MS);
}

function start() {
  const tok = $("token");
  tok.value = token();
  tok.addEventListener("change", () => {
    if (tok.value) sessionStorage.setItem("edwards.token", tok.value.trim());
    else sessionStorage.removeItem("edwards.token");
  });
  readHash();
  renderReference();
  $("reference").addEventListener("change", () => {
    state.reference = $("reference").value;
    writeHash();
    pollAnalysis();
  });
  $("discard").addEventListener("change", () => {
    writeHash();
    pollAnalysis();
  });
  $("label-filter").addEventListener("change", pollJobs);
  window.addEventListener("resize", () => {
    for (const [key, c] of Object.entries(state.charts)) {
      c.setSize({ width: key === "trace" ? width() : smallWidth(), height: c.height });
    }
  });
  drawTrace();
  loop();
}

document.addEventListener("DOMContentLoaded", start);
