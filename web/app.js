// demcal status page: the job list (#/) and one job (#/jobs/{id}), talking to /api/v1.
//
// No framework and no build step: DOM built with h(), charts drawn by uPlot (loaded as the
// global `uPlot` from /vendor). Each view owns its timers, event sources and charts, and
// releases them in destroy() when the route changes. Every failed request is shown where its
// data would have been (or in the notice bar for background polling), never swallowed.

const API = '/api/v1';
const STATES = ['queued', 'running', 'succeeded', 'failed', 'cancelled'];
const TERMINAL = new Set(['succeeded', 'failed', 'cancelled']);
const LIST_POLL_MS = 2000;
const HEALTH_POLL_MS = 5000;
const PAGE_SIZE = 50;
const COLOURS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#7f7f7f'];

// ---------------------------------------------------------------------------------------------
// Requests

class ApiError extends Error {
  constructor(message, status, field, rule) {
    super(message);
    this.status = status;
    this.field = field;
    this.rule = rule;
  }
}

/// One request to the API. `as` is 'json' or 'text'. Throws ApiError with the server's message
/// (and, for a refused job, the field and rule it names).
async function request(path, { method = 'GET', body, as = 'json' } = {}) {
  const url = path.startsWith('/') ? path : `${API}/${path}`;
  let res;
  try {
    res = await fetch(url, {
      method,
      body,
      headers: body !== undefined ? { 'Content-Type': 'application/json' } : undefined,
    });
  } catch (e) {
    throw new ApiError(`${method} ${url}: the server did not answer (${e.message})`, 0);
  }
  const text = await res.text();
  if (!res.ok) {
    let data = null;
    try { data = JSON.parse(text); } catch { /* not JSON: the text itself is shown */ }
    const err = data && typeof data.error === 'object' && data.error ? data.error : null;
    let msg = err ? err.message || [err.field, err.rule].filter(Boolean).join(': ')
      : data && typeof data.error === 'string' ? data.error : text.trim().slice(0, 300);
    if (!msg) msg = res.statusText || 'no message';
    if (res.status === 413) msg = `the document is too large (${msg})`;
    throw new ApiError(`${method} ${url} → ${res.status}: ${msg}`, res.status, err?.field, err?.rule);
  }
  if (as === 'text') return text;
  if (!text) return null;
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new ApiError(`${method} ${url}: the answer is not JSON (${e.message})`, res.status);
  }
}

const artifactUrl = (id, name) => `${API}/jobs/${id}/artifacts/${name.split('/').map(encodeURIComponent).join('/')}`;

// ---------------------------------------------------------------------------------------------
// DOM and formatting helpers

/// h('div', {class: 'x', onclick: f, dataset: {...}}, child, ...) — strings become text nodes.
function h(tag, attrs, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') el.className = v;
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
    else if (k === 'text') el.textContent = v;
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  append(el, children);
  return el;
}

function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === undefined || c === null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

/// A number with `digits` significant digits ('—' when missing), like printf's %g.
function fmt(v, digits = 4) {
  if (!isNum(v)) return '—';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e6 || a < 1e-4) return v.toExponential(digits - 1).replace(/\.?0+e/, 'e');
  return String(Number(v.toPrecision(digits)));
}

function fmtAxis(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(1);
  return String(Number(v.toPrecision(4)));
}

function fmtDuration(s) {
  if (!isNum(s)) return '—';
  if (s < 60) return `${s.toFixed(1)} s`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m} min ${String(Math.round(s - 60 * m)).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

function fmtTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString();
}

const fmtSize = (n) => (!isNum(n) ? '' : n < 1024 ? `${n} B` : n < 1048576 ? `${(n / 1024).toFixed(1)} KiB` : `${(n / 1048576).toFixed(1)} MiB`);

function badge(state) {
  return h('span', { class: `badge state-${state}`, 'data-state': state }, state);
}

function errorBox(err, what) {
  const msg = err instanceof Error ? err.message : String(err);
  return h('div', { class: 'error', role: 'alert' }, what ? `${what}: ` : '', msg);
}

/// The fraction shown for a job: the server's progress.fraction; for a simulate job, the
/// simulated time over its end time when that says more; 1 once it succeeded.
function fractionOf(job) {
  if (job.state === 'succeeded') return 1;
  const p = job.progress || {};
  let f = isNum(p.fraction) ? p.fraction : isNum(p.done) && p.planned > 0 ? p.done / p.planned : 0;
  if (job.kind === 'simulate' && isNum(p.sim_time_s) && p.sim_end_s > 0) f = Math.max(f, p.sim_time_s / p.sim_end_s);
  return Math.min(1, Math.max(0, f));
}

/// A progress bar: role=progressbar, aria-valuenow = percent, data-fraction = fraction (0..1).
function progressBar(testid) {
  const fill = h('div', { class: 'fill' });
  const label = h('span', { class: 'label' });
  const el = h('div', { class: 'bar', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 100, 'data-testid': testid }, fill, label);
  el.set = (job) => {
    const f = fractionOf(job);
    const pct = Math.round(f * 1000) / 10;
    el.setAttribute('aria-valuenow', String(pct));
    el.dataset.fraction = String(f);
    el.dataset.state = job.state;
    fill.style.width = `${pct}%`;
    label.textContent = `${pct.toFixed(pct < 10 ? 1 : 0)} %`;
  };
  return el;
}

function parseCsv(text) {
  const lines = text.split(/\r?\n/).filter((l) => l.trim() !== '');
  if (!lines.length) return { columns: [], rows: [] };
  const columns = lines[0].split(',').map((c) => c.trim());
  const rows = lines.slice(1).map((line) => {
    const cells = line.split(',');
    const row = {};
    columns.forEach((c, i) => {
      const s = (cells[i] ?? '').trim();
      const n = Number(s);
      row[c] = s !== '' && Number.isFinite(n) ? n : s;
    });
    return row;
  });
  return { columns, rows };
}

/// Two-sided standard normal quantile for a confidence level (0.95 → 1.96).
function zOf(confidence) {
  const p = 1 - (1 - (isNum(confidence) ? confidence : 0.95)) / 2;
  // Acklam's rational approximation of the normal quantile, central region and tail.
  const a = [-3.969683028665376e1, 2.209460984245205e2, -2.759285104469687e2, 1.38357751867269e2, -3.066479806614716e1, 2.506628277459239];
  const b = [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
  const c = [-7.784894002430293e-3, -3.223964580411365e-1, -2.400758277161838, -2.549732539343734, 4.374664141464968, 2.938163982698783];
  const d = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
  if (p > 0.97575) {
    const q = Math.sqrt(-2 * Math.log(1 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

function table(headers, rows, attrs = {}) {
  return h('table', attrs,
    h('thead', null, h('tr', null, headers.map((c) => h('th', null, c)))),
    h('tbody', null, rows.map((r) => h('tr', null, r.map((c) => (c instanceof Node && c.tagName === 'TD' ? c : h('td', null, c)))))));
}

const num = (v, digits) => h('td', { class: 'num' }, fmt(v, digits));

// ---------------------------------------------------------------------------------------------
// Charts (uPlot)
//
// xyChart draws scatter points and lines over any x values: every point of every series is a
// row of uPlot's aligned data (sorted by x, duplicates allowed), with null in the other series;
// lines span the nulls. Horizontal bands, x spans and vertical lines are drawn by hooks.

class Charts {
  constructor() { this.list = []; this.onResize = () => this.resize(); window.addEventListener('resize', this.onResize); }
  add(c) { if (c) this.list.push(c); return c; }
  remove(c) { this.list = this.list.filter((x) => x !== c); c?.destroy(); }
  resize() { for (const c of this.list) c.resize(); }
  destroy() { window.removeEventListener('resize', this.onResize); for (const c of this.list) c.destroy(); this.list = []; }
}

function chartBox(testid, title) {
  return h('figure', { class: 'chart', 'data-testid': testid }, h('figcaption', null, title));
}

function range(values, pad, fallbackHalfWidth) {
  const v = values.filter(isNum);
  if (!v.length) return [0, 1];
  let lo = Math.min(...v), hi = Math.max(...v);
  if (hi - lo < 1e-12) {
    const w = Math.abs(lo) * 0.1 || fallbackHalfWidth;
    return [lo - w, hi + w];
  }
  const p = (hi - lo) * pad;
  return [lo - p, hi + p];
}

/// spec: {xLabel, yLabel, series: [{label, color, points: [[x, y]], line, dots, dash, width, size}],
///        hbands: [{lo, hi, color}], hlines: [{y, color, dash}], xspans: [{lo, hi, color}],
///        vlines: [{x, color, dash}], height, xRange, xExtra (values the x range must include),
///        yRange, yMin0, bars: {labels}}
function xyChart(figure, spec) {
  if (typeof uPlot !== 'function') {
    figure.append(errorBox('the chart library (/vendor/uPlot.iife.min.js) did not load'));
    return null;
  }
  const series = spec.series.filter((s) => s.points.some(([x, y]) => isNum(x) && isNum(y)));
  const rows = [];
  series.forEach((s, si) => s.points.forEach(([x, y]) => { if (isNum(x) && isNum(y)) rows.push([x, si, y]); }));
  rows.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const xs = rows.map((r) => r[0]);
  const data = [xs, ...series.map(() => new Array(rows.length).fill(null))];
  rows.forEach(([, si, y], i) => { data[si + 1][i] = y; });

  const hbands = spec.hbands || [], hlines = spec.hlines || [], xspans = spec.xspans || [], vlines = spec.vlines || [];
  const xr = spec.xRange || range([...xs, ...(spec.xExtra || []), ...xspans.flatMap((s) => [s.lo, s.hi]), ...vlines.map((l) => l.x)], 0.04, 0.01);
  const yr = spec.yRange || range([...rows.map((r) => r[2]), ...hbands.flatMap((b) => [b.lo, b.hi]), ...hlines.map((l) => l.y), ...(spec.yMin0 ? [0] : [])], 0.08, 1);

  const width = () => Math.max(280, (figure.clientWidth || 600) - 2);
  const clipToPlot = (u, fn) => {
    const { ctx } = u, { left, top, width: w, height: hh } = u.bbox;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, w, hh);
    ctx.clip();
    fn(ctx, left, top, w, hh);
    ctx.restore();
  };
  const opts = {
    width: width(),
    height: spec.height || 260,
    legend: { show: true, live: false },
    cursor: { drag: { x: false, y: false } },
    scales: { x: { time: false, auto: false, range: xr }, y: { auto: false, range: yr } },
    axes: [
      { label: spec.xLabel, values: spec.bars ? (u, splits) => splits.map((v) => spec.bars.labels[v] ?? '') : (u, splits) => splits.map(fmtAxis),
        splits: spec.bars ? () => spec.bars.labels.map((_, i) => i) : undefined, size: 46 },
      { label: spec.yLabel, values: (u, splits) => splits.map(fmtAxis), size: 64 },
    ],
    series: [
      { label: spec.xLabel },
      ...series.map((s) => ({
        label: s.label,
        stroke: s.color,
        width: s.line ? (s.width || 2) : 0,
        dash: s.dash,
        fill: spec.bars ? s.color : undefined,
        spanGaps: true,
        paths: spec.bars ? uPlot.paths.bars({ size: [0.6, 80] }) : s.line ? undefined : () => null,
        points: s.dots === false || (s.line && !s.dots)
          ? { show: false }
          : { show: true, size: s.size || 7, width: 1.5, stroke: s.color, fill: s.fill || `${s.color}aa` },
      })),
    ],
    hooks: {
      drawClear: [(u) => clipToPlot(u, (ctx, left, top, w, hh) => {
        for (const b of hbands) {
          const y1 = u.valToPos(b.hi, 'y', true), y0 = u.valToPos(b.lo, 'y', true);
          ctx.fillStyle = b.color;
          ctx.fillRect(left, Math.min(y0, y1), w, Math.abs(y0 - y1) || 1);
        }
        for (const s of xspans) {
          const x0 = u.valToPos(s.lo, 'x', true), x1 = u.valToPos(s.hi, 'x', true);
          ctx.fillStyle = s.color;
          ctx.fillRect(Math.min(x0, x1), top, Math.abs(x1 - x0) || 1, hh);
        }
      })],
      draw: [(u) => clipToPlot(u, (ctx, left, top, w, hh) => {
        const dpr = devicePixelRatio || 1;
        for (const l of hlines) {
          const y = u.valToPos(l.y, 'y', true);
          ctx.strokeStyle = l.color; ctx.lineWidth = 1.5 * dpr; ctx.setLineDash((l.dash || []).map((d) => d * dpr));
          ctx.beginPath(); ctx.moveTo(left, y); ctx.lineTo(left + w, y); ctx.stroke();
        }
        for (const l of vlines) {
          const x = u.valToPos(l.x, 'x', true);
          ctx.strokeStyle = l.color; ctx.lineWidth = 2 * dpr; ctx.setLineDash((l.dash || []).map((d) => d * dpr));
          ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, top + hh); ctx.stroke();
        }
      })],
    },
  };
  const holder = h('div', { class: 'plot' });
  figure.append(holder);
  if (spec.note) figure.append(h('p', { class: 'chart-note' }, spec.note));
  const u = new uPlot(opts, data, holder);
  return {
    u,
    figure,
    resize() { u.setSize({ width: width(), height: opts.height }); },
    destroy() { u.destroy(); },
  };
}

// ---------------------------------------------------------------------------------------------
// Health (header, always on)

async function pollHealth() {
  const el = document.getElementById('health');
  try {
    const hlt = await request('health');
    const j = hlt.jobs || {};
    el.className = `health ${hlt.status === 'ok' ? 'ok' : 'bad'}`;
    el.textContent = `${hlt.status} · v${hlt.version ?? '?'} · ${hlt.workers ?? '?'} worker${hlt.workers === 1 ? '' : 's'} · `
      + `${j.running ?? 0} running, ${j.queued ?? 0} queued, ${j.succeeded ?? 0} succeeded, ${j.failed ?? 0} failed`;
  } catch (e) {
    el.className = 'health bad';
    el.textContent = `server unreachable (${e.message})`;
  }
}

const notice = {
  problems: new Map(),
  set(key, msg) {
    if (msg) this.problems.set(key, msg); else this.problems.delete(key);
    const el = document.getElementById('notice');
    el.hidden = this.problems.size === 0;
    el.textContent = [...this.problems.values()].join(' · ');
  },
  clear() { this.problems.clear(); this.set('', null); },
};

// ---------------------------------------------------------------------------------------------
// Job list (#/)

class ListView {
  constructor(root, params) {
    this.alive = true;
    this.state = STATES.includes(params.get('state')) ? params.get('state') : '';
    this.offset = Math.max(0, Number(params.get('offset')) || 0);
    this.files = [];
    root.append(this.renderSubmit(), this.renderList());
    this.refresh();
  }

  destroy() { this.alive = false; clearTimeout(this.timer); }

  renderSubmit() {
    this.fileInput = h('input', { type: 'file', accept: '.json,application/json', multiple: true, 'data-testid': 'submit-file', onchange: () => this.readFiles() });
    this.text = h('textarea', { rows: 8, spellcheck: 'false', placeholder: '{"kind": "calibrate", …}', 'data-testid': 'submit-json' });
    this.submitMsg = h('div', { class: 'submit-msg', 'data-testid': 'submit-error', 'aria-live': 'polite' });
    this.submitBtn = h('button', { type: 'submit', 'data-testid': 'submit-button' }, 'Submit job');
    const form = h('form', { class: 'card submit', onsubmit: (e) => { e.preventDefault(); this.submit(); } },
      h('h2', null, 'Submit a job'),
      h('p', { class: 'hint' }, 'Choose a job file (kind "simulate", "calibrate" or "diagnose") or paste its JSON. ',
        'A calibrate or diagnose job that names its data set by path may be given that file too (choose both): it is sent inline.'),
      h('label', { class: 'file' }, 'Job file ', this.fileInput),
      this.text,
      h('div', { class: 'actions' }, this.submitBtn, this.submitMsg));
    return form;
  }

  async readFiles() {
    this.setMsg(null);
    try {
      this.files = await Promise.all([...this.fileInput.files].map(async (f) => ({ name: f.name, text: await f.text() })));
      const parsed = this.files.map((f) => { try { return { ...f, json: JSON.parse(f.text) }; } catch (e) { return { ...f, error: e.message }; } });
      const jobFile = parsed.find((f) => f.json && typeof f.json.kind === 'string') || parsed[0];
      if (!jobFile) return;
      if (jobFile.error) return this.setMsg(`${jobFile.name} is not valid JSON: ${jobFile.error}`, true);
      this.text.value = jobFile.text;
      this.files = parsed;
    } catch (e) {
      this.setMsg(`could not read the chosen file: ${e.message}`, true);
    }
  }

  setMsg(content, isError) {
    this.submitMsg.replaceChildren();
    this.submitMsg.className = `submit-msg ${isError ? 'error' : content ? 'ok' : ''}`;
    if (content) append(this.submitMsg, [content]);
  }

  async submit() {
    let doc;
    try {
      doc = JSON.parse(this.text.value);
    } catch (e) {
      return this.setMsg(`not valid JSON: ${e.message}`, true);
    }
    if (!doc || typeof doc !== 'object' || Array.isArray(doc)) return this.setMsg('a job is a JSON object', true);
    let body = this.text.value;
    if ((doc.kind === 'calibrate' || doc.kind === 'diagnose') && typeof doc.data === 'string') {
      const base = doc.data.split(/[\\/]/).pop();
      const dataFile = (this.files || []).find((f) => f.name === base && f.json && typeof f.json.kind !== 'string');
      if (dataFile) body = JSON.stringify({ ...doc, data: dataFile.json });
    }
    this.submitBtn.disabled = true;
    this.setMsg('submitting…');
    try {
      const r = await request('jobs', { method: 'POST', body });
      this.setMsg(h('span', null, 'submitted: ', h('a', { href: `#/jobs/${r.id}` }, `job ${r.id}`), ` (${r.state})`));
      location.hash = `#/jobs/${r.id}`;
    } catch (e) {
      if (e.field || e.rule) {
        this.setMsg(h('span', null, 'refused: ', h('code', { class: 'field', 'data-testid': 'submit-error-field' }, e.field || '?'), ' ',
          h('span', { class: 'rule', 'data-testid': 'submit-error-rule' }, e.rule || ''), h('div', { class: 'small' }, e.message)), true);
      } else {
        this.setMsg(e.message, true);
      }
    } finally {
      this.submitBtn.disabled = false;
    }
  }

  renderList() {
    const filter = h('select', { 'data-testid': 'state-filter', onchange: (e) => { this.state = e.target.value; this.offset = 0; this.refresh(); } },
      h('option', { value: '' }, 'all states'), STATES.map((s) => h('option', { value: s, selected: s === this.state }, s)));
    this.tbody = h('tbody');
    this.listMsg = h('div');
    this.pager = h('div', { class: 'pager' });
    return h('section', { class: 'card jobs' },
      h('div', { class: 'row-head' }, h('h2', null, 'Jobs'), h('label', null, 'show ', filter)),
      this.listMsg,
      h('table', { class: 'jobs-table', 'data-testid': 'job-list' },
        h('thead', null, h('tr', null, ['id', 'kind', 'name', 'state', 'progress', 'phase', 'elapsed', 'created'].map((c) => h('th', null, c)))),
        this.tbody),
      this.pager);
  }

  async refresh() {
    clearTimeout(this.timer);
    const q = new URLSearchParams({ offset: this.offset, limit: PAGE_SIZE });
    if (this.state) q.set('state', this.state);
    try {
      const r = await request(`jobs?${q}`);
      if (!this.alive) return;
      this.listMsg.replaceChildren();
      notice.set('list', null);
      this.draw(r);
    } catch (e) {
      if (!this.alive) return;
      this.listMsg.replaceChildren(errorBox(e, 'the job list could not be loaded'));
      notice.set('list', `job list: ${e.message}`);
    }
    if (this.alive) this.timer = setTimeout(() => this.refresh(), LIST_POLL_MS);
  }

  draw(r) {
    const jobs = r.jobs || [];
    const go = (id) => { location.hash = `#/jobs/${id}`; };
    this.tbody.replaceChildren(...jobs.map((job) => {
      const bar = progressBar(`progress-${job.id}`);
      bar.set(job);
      const p = job.progress || {};
      return h('tr', { class: 'job-row', 'data-testid': `job-row-${job.id}`, 'data-state': job.state, onclick: () => go(job.id) },
        h('td', { class: 'num' }, h('a', { href: `#/jobs/${job.id}`, onclick: (e) => e.stopPropagation() }, String(job.id))),
        h('td', null, job.kind),
        h('td', { class: 'name' }, job.name || ''),
        h('td', null, badge(job.state)),
        h('td', { class: 'progress-cell' }, bar),
        h('td', { class: 'phase' }, job.state === 'failed' && job.error ? h('span', { class: 'error-text' }, job.error)
          : job.state === 'cancelled' ? (job.error && job.error !== 'cancelled' ? `cancelled: ${job.error}` : 'cancelled') : p.phase || ''),
        h('td', { class: 'num' }, fmtDuration(job.elapsed_s)),
        h('td', null, fmtTime(job.created_at)));
    }));
    if (!jobs.length) this.tbody.append(h('tr', null, h('td', { colspan: 8, class: 'empty' }, this.state ? `no ${this.state} jobs` : 'no jobs yet')));
    const total = r.total ?? jobs.length;
    const from = jobs.length ? (r.offset ?? this.offset) + 1 : 0;
    this.pager.replaceChildren(
      h('span', null, `${from}–${(r.offset ?? this.offset) + jobs.length} of ${total}`),
      h('button', { disabled: this.offset <= 0, onclick: () => { this.offset = Math.max(0, this.offset - PAGE_SIZE); this.refresh(); } }, '← newer'),
      h('button', { disabled: this.offset + PAGE_SIZE >= total, onclick: () => { this.offset += PAGE_SIZE; this.refresh(); } }, 'older →'));
  }
}

// ---------------------------------------------------------------------------------------------
// Evaluations: which coefficient an experiment's evaluations vary

/// The params key that an experiment's evaluations vary: the one with the widest spread; before
/// there is a spread, the common value when every pair has the same one (unified), the pair the
/// running phase names for it ("detailed: HT-SC on HT+SC-Al: sweep"), else the
/// pair its seed species make (HT-Al → HT-HT, HT+SC-Al → HT-SC). null when none applies (a
/// validation experiment run at the final table only).
function variedKey(evals, experiment, phasePairs) {
  const keys = Object.keys(evals[0]?.params || {});
  if (keys.length === 1) return keys[0];
  let best = null, bestSpread = 0;
  for (const k of keys) {
    const v = evals.map((e) => e.params?.[k]).filter(isNum);
    const spread = v.length ? Math.max(...v) - Math.min(...v) : 0;
    if (spread > bestSpread * (1 + 1e-9) + 1e-15) { best = k; bestSpread = spread; }
  }
  if (best) return best;
  if (allParamsEqual(evals)) return keys[0];  // one coefficient for all pairs (unified)
  const fromPhase = phasePairs.get(experiment);
  if (fromPhase && keys.includes(fromPhase)) return fromPhase;
  const species = experiment.replace(/-[^-]*$/, '').split('+');
  const cands = species.length === 1 ? [`${species[0]}-${species[0]}`]
    : species.length === 2 ? [`${species[0]}-${species[1]}`, `${species[1]}-${species[0]}`] : [];
  return cands.find((k) => keys.includes(k)) ?? null;
}

/// A pair's value in an evaluation's params, whichever way round the pair is named (SC-S, S-SC).
function paramOf(params, pair) {
  if (!params) return undefined;
  if (pair in params) return params[pair];
  if (pair === 'all') return Object.values(params)[0];
  const [a, b] = pair.split('-');
  return params[`${b}-${a}`];
}

const allParamsEqual = (evals) => evals.every((e) => {
  const v = Object.values(e.params || {});
  return v.length > 1 && v.every((x) => x === v[0]);
});

// ---------------------------------------------------------------------------------------------
// One job (#/jobs/{id})

class JobView {
  constructor(root, id) {
    this.id = id;
    this.alive = true;
    this.charts = new Charts();
    this.phasePairs = new Map();
    this.lastDone = -1;
    this.resultShown = false;
    this.root = root;
    this.build();
    this.start();
  }

  destroy() {
    this.alive = false;
    this.closeEvents();
    clearTimeout(this.pollTimer);
    this.charts.destroy();
    notice.set('events', null);
  }

  build() {
    this.title = h('h1', null, `Job ${this.id}`);
    this.stateEl = h('span', { class: 'badge', 'data-testid': 'job-state' }, '…');
    this.cancelBtn = h('button', { class: 'danger', 'data-testid': 'cancel', disabled: true, onclick: () => this.cancel() }, 'Cancel');
    this.meta = h('dl', { class: 'meta' });
    this.bar = progressBar('job-progress');
    this.phase = h('div', { class: 'phase-text', 'data-testid': 'job-phase' });
    this.counters = h('div', { class: 'counters', 'data-testid': 'job-counters' });
    this.headMsg = h('div');
    this.live = h('section', { class: 'card', id: 'evaluations' }, h('h2', null, 'Evaluations'), h('p', { class: 'hint' }, 'Loading…'));
    this.result = h('section', { class: 'card', id: 'result', hidden: true });
    // Diagnosis: drawn from a result (or a diagnosis.json artifact) with "ranking" and
    // "observables"; see renderDiagnosis().
    this.diagnosis = h('section', { class: 'card', id: 'diagnosis', 'data-testid': 'diagnosis', hidden: true });
    this.artifacts = h('section', { class: 'card', id: 'artifacts' }, h('h2', null, 'Artifacts'));
    this.document = h('section', { class: 'card', id: 'document' });
    append(this.root, [
      h('p', { class: 'crumbs' }, h('a', { href: '#/' }, '← all jobs')),
      h('section', { class: 'card job-head' },
        h('div', { class: 'row-head' }, this.title, this.stateEl, h('span', { class: 'spacer' }), this.cancelBtn),
        this.meta, this.bar, this.phase, this.counters, this.headMsg),
      this.live, this.result, this.diagnosis, this.artifacts, this.document]);
  }

  async start() {
    try {
      const job = await request(`jobs/${this.id}`);
      if (!this.alive) return;
      this.doc = job.job;
      this.showDocument(job.job);
      this.update(job);
      if (TERMINAL.has(job.state)) return this.finish(job);
      this.loadArtifacts();
      this.loadEvaluations();
      this.openEvents();
    } catch (e) {
      if (!this.alive) return;
      this.headMsg.replaceChildren(errorBox(e, `job ${this.id} could not be loaded`));
      this.stateEl.textContent = 'unknown';
    }
  }

  // Live updates: Server-Sent Events; if the stream is lost for good, poll the job every 2 s.
  openEvents() {
    if (typeof EventSource !== 'function') return this.poll();
    const es = new EventSource(`${API}/jobs/${this.id}/events`);
    this.es = es;
    const onJob = (ev, end) => {
      let job;
      try { job = JSON.parse(ev.data); } catch (e) {
        notice.set('events', `live updates: an event is not JSON (${e.message})`);
        return;
      }
      notice.set('events', null);
      this.update(job);
      if (end || TERMINAL.has(job.state)) {
        this.closeEvents();
        this.finish(job);
      }
    };
    es.addEventListener('status', (ev) => onJob(ev, false));
    es.addEventListener('end', (ev) => onJob(ev, true));
    es.onerror = () => {
      if (!this.alive || this.es !== es) return;
      if (es.readyState === EventSource.CLOSED) {
        notice.set('events', `live updates of job ${this.id} stopped; polling instead`);
        this.closeEvents();
        this.poll();
      } else {
        notice.set('events', `live updates of job ${this.id} interrupted; reconnecting…`);
      }
    };
  }

  closeEvents() { if (this.es) { this.es.close(); this.es = null; } }

  async poll() {
    clearTimeout(this.pollTimer);
    try {
      const job = await request(`jobs/${this.id}`);
      if (!this.alive) return;
      notice.set('events', null);
      this.update(job);
      if (TERMINAL.has(job.state)) return this.finish(job);
    } catch (e) {
      if (!this.alive) return;
      notice.set('events', `job ${this.id}: ${e.message}`);
    }
    this.pollTimer = setTimeout(() => this.poll(), LIST_POLL_MS);
  }

  update(job) {
    // A terminal state is final: a late answer (e.g. the cancel request's, sent while running)
    // must not bring the page back to "running".
    if (this.job && TERMINAL.has(this.job.state) && !TERMINAL.has(job.state)) return;
    if (this.job && this.job.state !== job.state) pollHealth();
    this.job = job;
    this.title.textContent = `Job ${job.id} · ${job.kind}${job.name ? ` · ${job.name}` : ''}`;
    document.title = `demcal · job ${job.id} · ${job.state}`;
    this.stateEl.textContent = job.state;
    this.stateEl.className = `badge state-${job.state}`;
    this.stateEl.dataset.state = job.state;
    this.cancelBtn.disabled = TERMINAL.has(job.state);
    this.bar.set(job);
    const p = job.progress || {};
    const m = /(\S+) on ([^\s:]+)/.exec(p.phase || '');
    if (m) this.phasePairs.set(m[2], m[1]);
    this.phase.textContent = p.phase || (job.state === 'queued' ? 'waiting for a worker' : '');
    const c = [];
    if (job.cancel_requested && !TERMINAL.has(job.state)) c.push('cancel requested');
    if (job.kind !== 'simulate') {
      if (p.planned > 1 || p.done > 0) c.push(`${p.done ?? 0} of ${p.planned ?? '?'} evaluations${TERMINAL.has(job.state) ? '' : ' planned so far'}`);
      if (p.simulations || p.cached) c.push(`${p.simulations ?? 0} simulated, ${p.cached ?? 0} from the cache`);
    }
    if (p.sim_end_s > 0) c.push(`simulated time ${fmt(p.sim_time_s, 3)} of ${fmt(p.sim_end_s, 3)} s`);
    this.counters.textContent = c.join(' · ');
    this.meta.replaceChildren(...[
      ['created', fmtTime(job.created_at)], ['started', fmtTime(job.started_at)], ['finished', fmtTime(job.finished_at)],
      ['elapsed', fmtDuration(job.elapsed_s)], ['attempts', job.attempts ?? '—'],
    ].flatMap(([k, v]) => [h('dt', null, k), h('dd', null, String(v))]));
    if (job.state === 'cancelled') {
      this.headMsg.replaceChildren(h('div', { class: 'info', 'data-testid': 'job-error' }, 'Cancelled',
        job.error && job.error !== 'cancelled' ? `: ${job.error}` : '', '. The files written so far are listed below.'));
    } else if (job.error) {
      this.headMsg.replaceChildren(h('div', { class: 'error job-error', 'data-testid': 'job-error' }, `${job.state}: ${job.error}`));
    }
    if (p.done !== this.lastDone && job.state === 'running') this.loadEvaluations();
  }

  async cancel() {
    this.cancelBtn.disabled = true;
    try {
      const job = await request(`jobs/${this.id}/cancel`, { method: 'POST', body: '' });
      if (job && job.state) this.update(job);
    } catch (e) {
      this.headMsg.replaceChildren(errorBox(e, 'cancel'));
      this.cancelBtn.disabled = TERMINAL.has(this.job?.state);
    }
  }

  async finish(job) {
    if (this.finished) return;
    this.finished = true;
    await Promise.all([this.loadEvaluations(), this.loadArtifacts()]);
    if (this.alive && job.state === 'succeeded') this.loadResult();
  }

  showDocument(doc) {
    this.document.replaceChildren(h('details', null, h('summary', null, 'Submitted job document'),
      h('pre', { class: 'json' }, JSON.stringify(doc ?? null, null, 2))));
  }

  // --- artifacts -------------------------------------------------------------------------------

  async loadArtifacts() {
    try {
      const r = await request(`jobs/${this.id}/artifacts`);
      if (!this.alive) return;
      this.artifactList = r.artifacts || [];
      this.drawArtifacts();
    } catch (e) {
      if (!this.alive) return;
      this.artifactList = null;
      this.artifacts.replaceChildren(h('h2', null, 'Artifacts'), errorBox(e, 'the artifacts could not be listed'));
    }
  }

  hasArtifact(name) { return (this.artifactList || []).some((a) => a.name === name); }

  drawArtifacts() {
    const list = this.artifactList || [];
    const link = (a) => h('li', null, h('a', { href: artifactUrl(this.id, a.name), target: '_blank', rel: 'noopener' }, a.name), ' ', h('span', { class: 'small' }, fmtSize(a.size)));
    const top = list.filter((a) => !a.name.includes('/'));
    const nested = list.filter((a) => a.name.includes('/'));
    const order = (a) => (/report\.md$/.test(a.name) ? 0 : /\.json$/.test(a.name) ? 1 : /\.csv$/.test(a.name) ? 2 : 3);
    top.sort((a, b) => order(a) - order(b) || a.name.localeCompare(b.name));
    const refresh = h('button', { class: 'link', onclick: () => this.loadArtifacts() }, 'refresh');
    this.artifacts.replaceChildren();
    append(this.artifacts, [h('div', { class: 'row-head' }, h('h2', null, 'Artifacts'), refresh),
      list.length ? h('ul', { class: 'artifacts', 'data-testid': 'artifacts' }, top.map(link)) : h('p', { class: 'hint' }, 'none yet'),
      nested.length ? h('details', null, h('summary', null, `${nested.length} files of the individual runs`), h('ul', { class: 'artifacts nested' }, nested.map(link))) : null]);
  }

  // --- evaluations (live) ----------------------------------------------------------------------

  /// Fetches the evaluations and redraws them; calls while a fetch is under way coalesce into
  /// one more fetch after it. The promise resolves once the newest list is drawn.
  loadEvaluations() {
    if (this.evalsQueued) return this.evalsQueued;
    const p = (this.evalsRunning || Promise.resolve()).then(async () => {
      this.evalsQueued = null;
      this.lastDone = this.job?.progress?.done;
      try {
        const r = await request(`jobs/${this.id}/evaluations`);
        if (!this.alive) return;
        this.evaluations = r.evaluations || [];
        this.drawEvaluations();
      } catch (e) {
        if (!this.alive) return;
        this.live.replaceChildren(h('h2', null, 'Evaluations'), errorBox(e, 'the evaluations could not be loaded'));
      }
    });
    this.evalsQueued = p;
    this.evalsRunning = p;
    return p;
  }

  drawEvaluations() {
    const evals = this.evaluations;
    if (this.evalChart) { this.charts.remove(this.evalChart); this.evalChart = null; }
    // A simulate job has no evaluations (nor has a kind without them): the card stays hidden.
    this.live.hidden = !evals.length && this.job?.kind !== 'calibrate';
    if (!evals.length) {
      const why = this.job?.kind === 'simulate' ? 'A simulate job runs one simulation; its results appear below when it is done.'
        : TERMINAL.has(this.job?.state) ? 'This job recorded no evaluations.' : 'No evaluation has finished yet.';
      this.live.replaceChildren(h('h2', null, 'Evaluations'), h('p', { class: 'hint' }, why));
      return;
    }
    const byExp = new Map();
    for (const e of evals) {
      if (!byExp.has(e.experiment)) byExp.set(e.experiment, []);
      byExp.get(e.experiment).push(e);
    }
    const series = [];
    const keyOf = new Map();
    let unplotted = 0, failed = 0;
    const unified = allParamsEqual(evals);
    [...byExp.entries()].forEach(([exp, list], i) => {
      const key = variedKey(list, exp, this.phasePairs);
      keyOf.set(exp, key);
      const ok = list.filter((e) => e.ok !== false && isNum(e.angle));
      failed += list.length - ok.length;
      if (!key) { unplotted += list.length; return; }
      series.push({ label: `${exp} (${unified ? 'all pairs' : key})`, color: COLOURS[i % COLOURS.length], points: ok.map((e) => [e.params[key], e.angle]) });
    });
    const fig = chartBox('chart-evaluations', 'Angle of repose against the coefficient each experiment varies');
    const notes = [`${evals.length} evaluations finished`];
    if (failed) notes.push(`${failed} failed (not drawn)`);
    if (unplotted) notes.push(`${unplotted} at the final table only (validation runs; listed below)`);
    this.live.replaceChildren(h('div', { class: 'row-head' }, h('h2', null, 'Evaluations'), TERMINAL.has(this.job?.state) ? null : h('span', { class: 'live-dot' }, 'live')), fig);
    // The x range covers the job's sweep and default bounds, so that it does not jump as points come in.
    const xExtra = [...(Array.isArray(this.doc?.solver?.sweep) ? this.doc.solver.sweep : []),
      ...(Array.isArray(this.doc?.bounds?.default) ? this.doc.bounds.default : [])].filter(isNum);
    this.evalChart = this.charts.add(xyChart(fig, {
      xLabel: 'rolling friction coefficient μr (–)', yLabel: 'angle of repose (deg)', series, xExtra, note: notes.join('; '),
    }));
    const rows = [...evals].reverse().map((e) => {
      const key = keyOf.get(e.experiment);
      return [e.index ?? '', e.experiment, e.replicate ?? '', key ? `${key} = ${fmt(e.params?.[key])}` : 'final table',
        num(e.angle), num(e.angle_x), num(e.angle_y), num(e.pile_height), num(e.pile_diameter),
        e.ok === false ? h('span', { class: 'error-text', title: e.error || '' }, e.error ? `failed: ${e.error}` : 'failed') : 'ok', e.cached ? 'cache' : '', num(e.wall_s, 3),
        e.artifact ? h('a', { href: artifactUrl(this.id, `${e.artifact}/result.json`), target: '_blank', rel: 'noopener' }, 'result') : ''];
    });
    this.live.append(h('details', null, h('summary', null, 'Evaluation table (newest first)'),
      h('div', { class: 'scroll' }, table(['#', 'experiment', 'rep.', 'coefficient', 'angle (deg)', 'x view (deg)', 'y view (deg)', 'height (mm)', 'diameter (mm)', '', 'from', 'wall (s)', 'run'], rows, { 'data-testid': 'evaluations-table' }))));
  }

  // --- results ---------------------------------------------------------------------------------

  async loadResult() {
    if (this.resultShown) return;
    this.resultShown = true;
    this.result.hidden = false;
    this.result.replaceChildren(h('h2', null, 'Result'), h('p', { class: 'hint' }, 'Loading…'));
    let res;
    try {
      res = await request(`jobs/${this.id}/result`);
    } catch (e) {
      if (!this.alive) return;
      this.result.replaceChildren(h('h2', null, 'Result'), errorBox(e, 'the result could not be loaded'));
      return;
    }
    if (!this.alive) return;
    try {
      if (res && Array.isArray(res.ranking)) {
        this.result.hidden = true;
        this.renderDiagnosis(res);
      } else if (res && Array.isArray(res.coefficients)) {
        await this.renderCalibration(res);
      } else if (res && (res.flanks || isNum(res.angle_deg))) {
        await this.renderSimulation(res);
      } else {
        this.result.replaceChildren(h('h2', null, 'Result'), h('pre', { class: 'json' }, JSON.stringify(res, null, 2)));
      }
      if (!(res && Array.isArray(res.ranking)) && this.hasArtifact('diagnosis.json')) {
        this.renderDiagnosis(await request(artifactUrl(this.id, 'diagnosis.json')));
      }
    } catch (e) {
      if (!this.alive) return;
      this.result.append(errorBox(e, 'the result could not be drawn'));
    }
  }

  // Calibrate: coefficient table, one curve per coefficient, validation, a run's silhouette and
  // the process time series.
  async renderCalibration(c) {
    const z = zOf(c.settings?.confidence);
    const confPct = Math.round(100 * (c.settings?.confidence ?? 0.95));
    const summary = h('p', { class: 'summary' },
      `${c.method ?? ''} method, ${c.solver ?? ''} solver (${c.settings?.fit ?? ''} fit), ${c.simulator ?? ''} simulator; `,
      `${c.requests ?? '?'} evaluations, ${c.simulations ?? '?'} simulations run, wall ${fmtDuration(c.wall_s)}`);
    const tableRows = Object.entries(c.table || {}).map(([pair, v]) => [pair, num(v)]);
    const coefRows = c.coefficients.map((k) => [k.pair, k.experiment, num(k.value),
      `[${fmt(k.interval?.[0])}, ${fmt(k.interval?.[1])}]`,
      h('span', { class: k.identifiable ? 'ok-text' : 'warn-text' }, k.status || (k.identifiable ? 'determined' : 'not determined')),
      `${fmt(k.target_deg)} ± ${fmt(k.target_std_error_deg, 2)}`, num(k.slope_deg, 3), k.fit || '',
      k.note ? h('details', { class: 'note' }, h('summary', null, 'note'), k.note) : '']);
    const curves = h('div', { class: 'grid' });
    this.result.replaceChildren(
      h('h2', null, 'Calibration'), summary,
      h('div', { class: 'cols' },
        h('div', null, h('h3', null, 'Rolling friction table'), table(['pair', 'μr'], tableRows, { 'data-testid': 'coefficient-table' })),
        h('div', { class: 'grow' }, h('h3', null, 'Coefficients'), h('div', { class: 'scroll' },
          table(['pair', 'experiment', 'value', `${confPct} % interval`, 'status', 'target (deg)', 'slope (deg/unit)', 'fit', ''], coefRows)))),
      h('h3', null, 'Simulated angle against each coefficient'), curves);
    for (const k of c.coefficients) curves.append(this.curveChart(k, z, confPct));
    if (c.notes?.length) this.result.append(h('ul', { class: 'notes' }, c.notes.map((n) => h('li', null, n))));

    if (c.validation?.length) {
      this.result.append(h('h3', null, 'Validation (held-out experiments)'), table(
        ['experiment', 'measured (deg)', 'simulated (deg)', 'relative error (%)', `paper's relative error (%)`, 'replicates'],
        c.validation.map((v) => [v.experiment, num(v.measured_deg), `${fmt(v.simulated_deg)} ± ${fmt(v.simulated_std_deg, 2)}`,
          num(v.relative_error_pct, 3), num(v.paper_relative_error_pct, 3), v.replicates ?? '']),
        { 'data-testid': 'validation-table' }));
    }

    await this.renderRunPicker(c);
    if (this.hasArtifact('process.csv')) {
      const sec = h('div', { class: 'block' }, h('h3', null, 'Process of the validation runs (plate contacts, rotational kinetic and potential energy)'));
      this.result.append(sec);
      try {
        const csv = parseCsv(await request(artifactUrl(this.id, 'process.csv'), { as: 'text' }));
        if (!this.alive) return;
        const groups = new Map();
        for (const r of csv.rows) {
          if (!groups.has(r.experiment)) groups.set(r.experiment, []);
          groups.get(r.experiment).push(r);
        }
        this.timeSeries(sec, [...groups.entries()].map(([label, rows]) => ({ label, rows })), {});
      } catch (e) {
        sec.append(errorBox(e, 'process.csv'));
      }
    }
  }

  curveChart(k, z, confPct) {
    const fig = chartBox(`chart-curve-${k.pair}`, `${k.pair} on ${k.experiment}`);
    const sweep = k.sweep || [];
    const [lo, hi] = k.interval || [NaN, NaN];
    const mus = sweep.map((s) => s.mu).filter(isNum);
    const a = Math.min(...mus, ...(isNum(lo) ? [lo] : [])), b = Math.max(...mus, ...(isNum(hi) ? [hi] : []));
    let fitPts = [];
    const poly = /^(linear|quadratic)/.test(k.fit || '') && k.fit_coefficients?.length;
    if (poly && isNum(a) && isNum(b)) {
      for (let i = 0; i <= 60; i++) {
        const mu = a + ((b - a) * i) / 60;
        fitPts.push([mu, k.fit_coefficients.reduce((acc, co, p) => acc + co * mu ** p, 0)]);
      }
    }
    const series = [
      { label: 'replicates', color: '#7f7f7f', points: sweep.flatMap((s) => (s.values || []).map((v) => [s.mu, v])), size: 6 },
      { label: 'mean', color: '#1f77b4', points: sweep.map((s) => [s.mu, s.mean]), size: 9 },
      poly ? { label: `fit (${(k.fit || '').split(':')[0]})`, color: '#ff7f0e', line: true, points: fitPts }
        : { label: 'means (joined)', color: '#ff7f0e', line: true, dash: [6, 4], dots: false, points: sweep.map((s) => [s.mu, s.mean]) },
    ];
    if (isNum(k.confirm_deg) && isNum(k.value)) series.push({ label: 'confirming run', color: '#2ca02c', points: [[k.value, k.confirm_deg]], size: 11, fill: '#2ca02c' });
    const t = k.target_deg, se = k.target_std_error_deg;
    const band = isNum(t) && isNum(se) ? [{ lo: t - z * se, hi: t + z * se, color: 'rgba(214,39,40,0.15)' }] : [];
    const note = [
      isNum(t) ? `red: measured ${fmt(t)} deg${isNum(se) ? ` ± ${fmt(z * se, 2)} (${confPct} %)` : ''}` : null,
      isNum(lo) && isNum(hi) ? `green span: interval [${fmt(lo)}, ${fmt(hi)}]` : null,
      isNum(k.value) ? `${k.identifiable ? 'green line: root' : 'grey dashed line: value kept (not determined)'} μr = ${fmt(k.value)}` : null,
    ].filter(Boolean).join('; ');
    this.charts.add(xyChart(fig, {
      xLabel: `μr ${k.pair} (–)`, yLabel: 'angle of repose (deg)', series, note,
      hbands: band, hlines: isNum(t) ? [{ y: t, color: '#d62728', dash: [4, 3] }] : [],
      xspans: isNum(lo) && isNum(hi) ? [{ lo, hi, color: 'rgba(44,160,44,0.10)' }] : [],
      vlines: isNum(k.value) ? [{ x: k.value, color: k.identifiable ? '#2ca02c' : '#7f7f7f', dash: k.identifiable ? [] : [6, 4] }] : [],
    }));
    return fig;
  }

  /// The runs that have a silhouette: from the evaluations (artifact "runs/<key>"), else from
  /// the artifact names. The default is the confirming run of the first determined coefficient.
  async renderRunPicker(c) {
    const names = new Set((this.artifactList || []).map((a) => a.name));
    const runs = [];
    const seen = new Set();
    const unified = allParamsEqual(this.evaluations || []);
    for (const e of this.evaluations || []) {
      if (!e.artifact || seen.has(e.artifact) || e.ok === false) continue;
      if (names.size && !names.has(`${e.artifact}/silhouette.csv`)) continue;
      seen.add(e.artifact);
      const key = variedKey((this.evaluations || []).filter((x) => x.experiment === e.experiment), e.experiment, this.phasePairs);
      const at = !key ? ' (final table)' : ` ${unified ? 'all pairs' : key} = ${fmt(e.params?.[key])}`;
      runs.push({ dir: e.artifact, eval: e, label: `#${e.index} ${e.experiment}${at}, replicate ${e.replicate ?? 0}: ${fmt(e.angle)} deg` });
    }
    for (const n of names) {
      const m = /^(runs\/[^/]+)\/silhouette\.csv$/.exec(n);
      if (m && !seen.has(m[1])) { seen.add(m[1]); runs.push({ dir: m[1], label: m[1] }); }
    }
    if (!runs.length) return;
    let pick = runs[runs.length - 1];
    for (const k of c.coefficients || []) {
      if (!k.identifiable) continue;
      const hit = runs.filter((r) => r.eval && r.eval.experiment === k.experiment && Math.abs((paramOf(r.eval.params, k.pair) ?? NaN) - k.value) < 1e-9 * Math.max(1, Math.abs(k.value)));
      if (hit.length) { pick = hit[hit.length - 1]; break; }
    }
    const select = h('select', { 'data-testid': 'run-picker' }, runs.map((r, i) => h('option', { value: String(i), selected: r === pick }, r.label)));
    const holder = h('div');
    const sec = h('div', { class: 'block' }, h('div', { class: 'row-head' }, h('h3', null, 'Pile silhouette and flank fits of one run'), h('label', null, 'run ', select)), holder);
    this.result.append(sec);
    const show = async (run) => {
      for (const ch of this.silCharts || []) this.charts.remove(ch);
      holder.replaceChildren(h('p', { class: 'hint' }, 'Loading…'));
      try {
        const [csv, res] = await Promise.all([
          request(artifactUrl(this.id, `${run.dir}/silhouette.csv`), { as: 'text' }),
          names.has(`${run.dir}/result.json`) || !names.size ? request(artifactUrl(this.id, `${run.dir}/result.json`)) : null,
        ]);
        if (!this.alive) return;
        holder.replaceChildren();
        this.silCharts = this.silhouette(holder, parseCsv(csv), res);
      } catch (e) {
        holder.replaceChildren(errorBox(e, `the silhouette of ${run.dir}`));
      }
    };
    select.addEventListener('change', () => show(runs[Number(select.value)]));
    await show(pick);
  }

  /// Both views of a pile outline with their fitted flank lines; returns the charts.
  silhouette(container, csv, res) {
    const wrap = h('div', { class: 'grid two', 'data-testid': 'chart-silhouette' });
    if (res) {
      container.append(h('p', { class: 'summary' }, `${res.name ?? ''}: angle ${fmt(res.angle_deg)} ± ${fmt(res.angle_stderr_deg, 2)} deg `,
        `(x view ${fmt(res.angle_x_deg)}, y view ${fmt(res.angle_y_deg)}), height ${fmt(res.pile_height_mm)} mm, base diameter ${fmt(res.pile_diameter_mm)} mm`,
        res.angle_fallback_to_cone ? ' — flank fit failed, the cone angle is used' : ''));
    }
    container.append(wrap);
    const charts = [];
    // A box (baffle) run's silhouettes are those of the pile that flowed out onto the plate; its
    // angle is the slope left in the box, reported as box_slope.
    const box = res?.box_slope ? res : null;
    const flanks = res?.flanks || res?.outflow_pile?.flanks || {};
    if (box) {
      const b = box.box_slope;
      container.insertBefore(h('p', { class: 'hint' }, `Box: the slope left in the box is ${fmt(b.angle_deg, 3)} ± ${fmt(b.angle_stderr_deg, 2)} deg `,
        `(fitted over x = ${fmt(b.from_mm, 3)} … ${fmt(b.to_mm, 3)} mm, r² ${fmt(b.r2, 3)}); the outlines below are of the pile that flowed out onto the plate.`), wrap);
    }
    const views = [...new Set(csv.rows.map((r) => r.view))];
    for (const view of views) {
      const pts = csv.rows.filter((r) => r.view === view).map((r) => [r.s_mm, r.h_mm]);
      const series = [{ label: `${view} view outline`, color: '#1f77b4', line: true, dots: true, width: 1.5, size: 4, points: pts }];
      const notes = [];
      for (const side of ['left', 'right']) {
        const f = flanks[`${view}_view_${side}`];
        if (!f) continue;
        if (f.ok === false || !isNum(f.slope) || !isNum(f.intercept_mm)) {
          notes.push(`${side}: no flank fit${isNum(f.n_points) ? ` (${f.n_points} points)` : ''}`);
          continue;
        }
        const line = [f.from_mm, f.to_mm].filter(isNum).map((s) => [s, f.intercept_mm + f.slope * s]);
        series.push({ label: `${side} flank ${fmt(f.angle_deg, 3)}°`, color: side === 'left' ? '#d62728' : '#2ca02c', line: true, width: 3, points: line });
        notes.push(`${side}: ${fmt(f.angle_deg, 3)} ± ${fmt(f.angle_stderr_deg, 2)} deg, r² ${fmt(f.r2, 3)}, ${f.n_points ?? '?'} points`);
      }
      const fig = chartBox(`chart-silhouette-${view}`, `${view} view`);
      wrap.append(fig);
      charts.push(this.charts.add(xyChart(fig, { xLabel: `${view === 'x' ? 'x' : 'y'} position s (mm)`, yLabel: 'height h (mm)', series, yMin0: true, height: 240, note: notes.join('; ') })));
    }
    if (!views.length) wrap.append(h('p', { class: 'hint' }, 'the silhouette file is empty'));
    return charts;
  }

  /// The paper's Figures 19–21 (plate contacts, rotational kinetic energy, potential energy)
  /// for several labelled runs; `extra` adds the simulate-only curves.
  timeSeries(container, groups, { extra = false, marks = [] }) {
    const wrap = h('div', { class: 'grid', 'data-testid': 'chart-timeseries' });
    container.append(wrap);
    const tcol = (r) => r.t_s;
    const figs = [
      ['contacts', 'Seeds touching the bottom plate', 'seeds on the plate (count)', 'plate_contacts'],
      ['rotational', 'Rotational kinetic energy', 'energy (J)', 'ke_rotation_j'],
      ['potential', 'Potential energy', 'energy (J)', 'potential_j'],
    ];
    if (extra) figs.push(['translational', 'Translational kinetic energy', 'energy (J)', 'ke_translation_j'], ['lift', 'Cylinder (or baffle) lift', 'lift (mm)', 'lifted_wall_z_mm']);
    for (const [id, title, yLabel, col] of figs) {
      if (!groups.some((g) => g.rows.some((r) => isNum(r[col])))) continue;
      const fig = chartBox(`chart-timeseries-${id}`, title);
      wrap.append(fig);
      this.charts.add(xyChart(fig, {
        xLabel: 'time (s)', yLabel, yMin0: true,
        series: groups.map((g, i) => ({ label: g.label, color: COLOURS[i % COLOURS.length], line: true, width: 1.5, points: g.rows.map((r) => [tcol(r), r[col]]) })),
        vlines: marks.map((m) => ({ x: m.x, color: '#999', dash: [4, 4] })),
        note: marks.length ? marks.map((m) => `${m.label} at ${fmt(m.x, 3)} s`).join('; ') + ' (dashed)' : undefined,
      }));
    }
  }

  // Simulate: summary numbers, silhouette with flank fits, time series.
  async renderSimulation(r) {
    const rows = [
      ['angle of repose', `${fmt(r.angle_deg)} ± ${fmt(r.angle_stderr_deg, 2)} deg`],
      ['x view / y view', `${fmt(r.angle_x_deg)} / ${fmt(r.angle_y_deg)} deg`],
      ['cone angle', `${fmt(r.cone_angle_deg)} ± ${fmt(r.cone_angle_stderr_deg, 2)} deg`],
      ['pile height', `${fmt(r.pile_height_mm)} mm`],
      ['pile base diameter', `${fmt(r.pile_diameter_mm)} mm`],
      ['particles (sub-spheres)', `${r.n_particles ?? '—'} (${r.n_sub_spheres ?? '—'})`],
      ['scenario', r.scenario ?? '—'],
      ['settled', r.settled === undefined ? '—' : r.settled ? 'yes' : 'no'],
      ['simulated time', `${fmt(r.simulated_s)} s (settle end ${fmt(r.settle_end_s, 3)} s, lift end ${fmt(r.lift_end_s, 3)} s)`],
      ['time step', `${fmt(r.dt_s)} s, ${r.steps ?? '—'} steps, stiffness scale ${fmt(r.stiffness_scale)}`],
      ['wall time', `${fmtDuration(r.wall_s)} on ${r.threads ?? '?'} thread${r.threads === 1 ? '' : 's'} (${fmt(r.sub_sphere_steps_per_s, 3)} sub-sphere steps/s)`],
    ];
    if (r.angle_fallback_to_cone) rows.push(['note', 'the flank fit failed; the angle is the cone angle']);
    this.result.replaceChildren(h('h2', null, 'Simulation'), h('p', { class: 'summary' }, r.name ?? ''),
      table(['quantity', 'value'], rows, { class: 'kv', 'data-testid': 'simulation-summary' }));
    const sil = h('div', { class: 'block' }, h('h3', null, 'Pile silhouette and flank fits'));
    this.result.append(sil);
    if (this.hasArtifact('silhouette.csv') || !this.artifactList) {
      try {
        const csv = parseCsv(await request(artifactUrl(this.id, 'silhouette.csv'), { as: 'text' }));
        if (!this.alive) return;
        this.silhouette(sil, csv, r);
      } catch (e) {
        sil.append(errorBox(e, 'silhouette.csv'));
      }
    } else sil.append(h('p', { class: 'hint' }, 'no silhouette.csv among the artifacts'));
    const ts = h('div', { class: 'block' }, h('h3', null, 'Time series'));
    this.result.append(ts);
    if (this.hasArtifact('timeseries.csv') || !this.artifactList) {
      try {
        const csv = parseCsv(await request(artifactUrl(this.id, 'timeseries.csv'), { as: 'text' }));
        if (!this.alive) return;
        const marks = [];
        if (isNum(r.settle_end_s)) marks.push({ x: r.settle_end_s, label: 'settled' });
        if (isNum(r.lift_end_s)) marks.push({ x: r.lift_end_s, label: 'lift done' });
        this.timeSeries(ts, [{ label: r.name ? r.name.split(':')[0] : 'run', rows: csv.rows }], { extra: true, marks });
      } catch (e) {
        ts.append(errorBox(e, 'timeseries.csv'));
      }
    } else ts.append(h('p', { class: 'hint' }, 'no timeseries.csv among the artifacts'));
  }

  // Diagnosis: which model effect explains the misfit (ranking by BIC) and the observables
  // before and after adding it. Input: {"ranking": [{"effect", "bic", "delta_bic"}],
  // "observables": [{"experiment", "observable", "measured", "before", "after", "sigma"}]}.
  renderDiagnosis(d) {
    const sec = this.diagnosis;
    sec.hidden = false;
    sec.replaceChildren(h('h2', null, 'Diagnosis'));
    // The verdict: the misfit test, and what was added (with its value and interval).
    if (d?.declared) {
      const dec = d.declared;
      sec.append(h('p', { 'data-testid': 'diagnosis-verdict' },
        `Declared model (coefficient ${fmt(dec.coefficient, 4)}): χ² = ${fmt(dec.chi2, 4)} over ${dec.n_fitted + dec.n_held_out} observables `
        + `(fitted ${fmt(dec.chi2_fitted, 4)}, held out ${fmt(dec.chi2_held_out, 4)}), p = ${fmt(dec.p_value, 3)}: `
        + (d.misfit ? 'the misfit exceeds noise.' : 'within noise; nothing added.')));
      if (d.added) {
        const a = d.added;
        sec.append(h('p', { class: 'added' }, h('strong', null, `Added ${a.effect}`),
          a.parameter ? `: ${a.parameter} = ${fmt(a.value, 4)} ${a.unit || ''} [${fmt(a.interval[0], 4)}, ${fmt(a.interval[1], 4)}]` : ' (switch)',
          `; coefficient refitted to ${fmt(a.coefficient, 4)}. After: χ² = ${fmt(d.after.chi2, 4)}, p = ${fmt(d.after.p_value, 3)}; `
          + `every observable within noise (|z| ≤ ${fmt(d.threshold_z, 3)}): ${d.after.within_noise ? 'yes' : 'no'}.`));
      } else if (d.misfit) {
        sec.append(h('p', null, 'No candidate explains the residual; nothing added.'));
      }
    }
    const ranking = Array.isArray(d?.ranking) ? d.ranking : [];
    if (ranking.length) {
      const fig = chartBox('chart-diagnosis', 'Effects ranked by ΔBIC (lower explains the data better)');
      sec.append(fig);
      const labels = ranking.map((r) => r.effect ?? '?');
      this.charts.add(xyChart(fig, {
        xLabel: 'effect', yLabel: 'ΔBIC (–)', bars: { labels }, yMin0: true,
        xRange: [-0.5, labels.length - 0.5],
        series: [{ label: 'ΔBIC', color: '#1f77b4', dots: false, points: ranking.map((r, i) => [i, r.delta_bic]) }],
      }));
      sec.append(table(['rank', 'effect', 'BIC', 'ΔBIC'], ranking.map((r, i) => [i + 1, r.effect ?? '', num(r.bic), num(r.delta_bic)]), { 'data-testid': 'diagnosis-ranking' }));
    }
    const obs = Array.isArray(d?.observables) ? d.observables : [];
    if (obs.length) {
      // z = (measured − simulated) / σ, from the file when it gives them.
      const z = (v, o, given) => (isNum(given) ? given
        : isNum(v) && isNum(o.measured) && o.sigma > 0 ? (o.measured - v) / o.sigma : NaN);
      const set = (o) => (o.fitted === undefined ? '' : o.fitted ? 'fitted' : 'held out');
      sec.append(h('h3', null, 'Observables before and after (z = (measured − simulated) / σ)'), table(
        ['experiment', 'set', 'observable', 'measured', 'before', 'after', 'σ', 'z before', 'z after'],
        obs.map((o) => [o.experiment ?? '', set(o), `${o.observable ?? ''}${o.unit ? ` (${o.unit})` : ''}`, num(o.measured), num(o.before), num(o.after), num(o.sigma),
          num(z(o.before, o, o.before_z), 3), num(z(o.after, o, o.after_z), 3)]),
        { 'data-testid': 'diagnosis-observables' }));
    }
    if (!ranking.length && !obs.length) sec.append(h('pre', { class: 'json' }, JSON.stringify(d, null, 2)));
  }
}

// ---------------------------------------------------------------------------------------------
// Router

let view = null;

function route() {
  view?.destroy();
  notice.clear();
  const root = document.getElementById('app');
  root.replaceChildren();
  const hash = location.hash || '#/';
  const m = /^#\/jobs\/(\d+)\/?$/.exec(hash);
  if (m) {
    view = new JobView(root, Number(m[1]));
  } else {
    document.title = 'demcal · jobs';
    const q = hash.indexOf('?');
    view = new ListView(root, new URLSearchParams(q >= 0 ? hash.slice(q + 1) : ''));
  }
}

window.addEventListener('hashchange', route);
route();
pollHealth();
setInterval(pollHealth, HEALTH_POLL_MS);
