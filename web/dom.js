// DOM building and number formatting for every view of the status page, plus the page-wide
// notice bar and the job progress bar.
//
// Nothing here touches the document when imported (only when called), so the data-shaping
// modules that import it also load in node (tests/browser/study_shape_test.mjs).

export const COLOURS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#7f7f7f'];

/// h('div', {class: 'x', onclick: f, dataset: {...}}, child, ...) — strings become text nodes.
export function h(tag, attrs, ...children) {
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

export function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === undefined || c === null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

export const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

/// A number with `digits` significant digits ('—' when missing), like printf's %g.
export function fmt(v, digits = 4) {
  if (!isNum(v)) return '—';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e6 || a < 1e-4) return v.toExponential(digits - 1).replace(/\.?0+e/, 'e');
  return String(Number(v.toPrecision(digits)));
}

export function fmtAxis(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(1);
  return String(Number(v.toPrecision(4)));
}

export function fmtDuration(s) {
  if (!isNum(s)) return '—';
  if (s < 60) return `${s.toFixed(1)} s`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m} min ${String(Math.round(s - 60 * m)).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

export function fmtTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString();
}

export const fmtSize = (n) => (!isNum(n) ? '' : n < 1024 ? `${n} B` : n < 1048576 ? `${(n / 1024).toFixed(1)} KiB` : `${(n / 1048576).toFixed(1)} MiB`);

export function badge(state) {
  return h('span', { class: `badge state-${state}`, 'data-state': state }, state);
}

export function errorBox(err, what) {
  const msg = err instanceof Error ? err.message : String(err);
  return h('div', { class: 'error', role: 'alert' }, what ? `${what}: ` : '', msg);
}

export function table(headers, rows, attrs = {}) {
  return h('table', attrs,
    h('thead', null, h('tr', null, headers.map((c) => h('th', null, c)))),
    h('tbody', null, rows.map((r) => h('tr', null, r.map((c) => (c instanceof Node && c.tagName === 'TD' ? c : h('td', null, c)))))));
}

export const num = (v, digits) => h('td', { class: 'num' }, fmt(v, digits));

/// A CSV artifact (first line the column names) as rows of numbers where a cell is numeric.
export function parseCsv(text) {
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

/// The notice bar: background failures (polling, live updates) by key, never swallowed.
export const notice = {
  problems: new Map(),
  set(key, msg) {
    if (msg) this.problems.set(key, msg); else this.problems.delete(key);
    const el = document.getElementById('notice');
    el.hidden = this.problems.size === 0;
    el.textContent = [...this.problems.values()].join(' · ');
  },
  clear() { this.problems.clear(); this.set('', null); },
};

/// The fraction shown for a job: the server's progress.fraction; for a simulate job, the
/// simulated time over its end time when that says more; 1 once it succeeded.
export function fractionOf(job) {
  if (job.state === 'succeeded') return 1;
  const p = job.progress || {};
  let f = isNum(p.fraction) ? p.fraction : isNum(p.done) && p.planned > 0 ? p.done / p.planned : 0;
  if (job.kind === 'simulate' && isNum(p.sim_time_s) && p.sim_end_s > 0) f = Math.max(f, p.sim_time_s / p.sim_end_s);
  return Math.min(1, Math.max(0, f));
}

/// A progress bar: role=progressbar, aria-valuenow = percent, data-fraction = fraction (0..1).
export function progressBar(testid) {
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
