// The uPlot wrappers: every chart of the page is an xyChart (scatter points and lines over any
// x values, with bands, spans and reference lines) or a tornadoChart (one horizontal bar per
// term with error whiskers). uPlot is the global `uPlot` of /vendor/uPlot.iife.min.js, loaded
// by index.html before the modules; a chart reports its absence instead of failing.
//
// xyChart: every point of every series is a row of uPlot's aligned data (sorted by x,
// duplicates allowed), with null in the other series; lines span the nulls. Horizontal bands,
// x spans and vertical lines are drawn by hooks, clipped to the plot area.

import { errorBox, fmt, fmtAxis, h, isNum } from './dom.js';

/// The charts of one view: resized with the window, destroyed with the view.
export class Charts {
  constructor() { this.list = []; this.onResize = () => this.resize(); window.addEventListener('resize', this.onResize); }
  add(c) { if (c) this.list.push(c); return c; }
  remove(c) { this.list = this.list.filter((x) => x !== c); c?.destroy(); }
  resize() { for (const c of this.list) c.resize(); }
  destroy() { window.removeEventListener('resize', this.onResize); for (const c of this.list) c.destroy(); this.list = []; }
}

export function chartBox(testid, title) {
  return h('figure', { class: 'chart', 'data-testid': testid }, h('figcaption', null, title));
}

/// [lo, hi] around the finite values, padded by `pad` of the span (or ± fallbackHalfWidth
/// around a single value).
export function range(values, pad, fallbackHalfWidth) {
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

const libraryMissing = (figure) => {
  if (typeof globalThis.uPlot === 'function') return false;
  figure.append(errorBox('the chart library (/vendor/uPlot.iife.min.js) did not load'));
  return true;
};

const plotWidth = (figure) => Math.max(280, (figure.clientWidth || 600) - 2);

/// Runs fn(ctx, left, top, width, height) with the canvas clipped to the plot area.
function clipToPlot(u, fn) {
  const { ctx } = u, { left, top, width, height } = u.bbox;
  ctx.save();
  ctx.beginPath();
  ctx.rect(left, top, width, height);
  ctx.clip();
  fn(ctx, left, top, width, height);
  ctx.restore();
}

function stroke(ctx, color, width, dash) {
  const dpr = globalThis.devicePixelRatio || 1;
  ctx.strokeStyle = color;
  ctx.lineWidth = width * dpr;
  ctx.setLineDash((dash || []).map((d) => d * dpr));
}

/// The uPlot instance in `figure`, with its note, as a chart of Charts.
function mount(figure, opts, data, note) {
  const holder = h('div', { class: 'plot' });
  figure.append(holder);
  if (note) figure.append(h('p', { class: 'chart-note' }, note));
  const u = new globalThis.uPlot(opts, data, holder);
  return {
    u,
    figure,
    resize() { u.setSize({ width: plotWidth(figure), height: opts.height }); },
    destroy() { u.destroy(); },
  };
}

/// spec: {xLabel, yLabel, series: [{label, color, points: [[x, y]], line, dots, dash, width, size}],
///        hbands: [{lo, hi, color}], hlines: [{y, color, dash}], xspans: [{lo, hi, color}],
///        vlines: [{x, color, dash}], height, xRange, xExtra (values the x range must include),
///        yRange, yMin0, bars: {labels}, note}
export function xyChart(figure, spec) {
  if (libraryMissing(figure)) return null;
  const { uPlot } = globalThis;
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

  const opts = {
    width: plotWidth(figure),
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
        for (const l of hlines) {
          const y = u.valToPos(l.y, 'y', true);
          stroke(ctx, l.color, 1.5, l.dash);
          ctx.beginPath(); ctx.moveTo(left, y); ctx.lineTo(left + w, y); ctx.stroke();
        }
        for (const l of vlines) {
          const x = u.valToPos(l.x, 'x', true);
          stroke(ctx, l.color, 2, l.dash);
          ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, top + hh); ctx.stroke();
        }
      })],
    },
  };
  return mount(figure, opts, data, spec.note);
}

/// spec: {xLabel, bars: [{label, lo: {x, se}, hi: {x, se}, color}] (drawn top to bottom),
///        vlines: [{x, color, dash, label}], note, height}. Each bar spans lo.x … hi.x with a
/// whisker of ± se at each end; the x range holds every bar, whisker, line and 0.
export function tornadoChart(figure, spec) {
  if (libraryMissing(figure)) return null;
  const bars = spec.bars || [];
  const vlines = spec.vlines || [];
  const n = Math.max(1, bars.length);
  const ends = bars.flatMap((b) => [b.lo, b.hi]);
  const xr = range([0, ...ends.flatMap((e) => [e.x - (e.se || 0), e.x + (e.se || 0)]), ...vlines.map((l) => l.x)], 0.08, 1);
  // Bar i (from the top) sits at y = n − 1 − i, so that the first bar is the top one.
  const yOf = (i) => n - 1 - i;
  const longest = Math.max(4, ...bars.map((b) => String(b.label).length));
  const opts = {
    width: plotWidth(figure),
    height: spec.height || Math.max(140, 60 + 34 * n),
    legend: { show: false },
    cursor: { show: false },
    scales: { x: { time: false, auto: false, range: xr }, y: { auto: false, range: [-0.6, n - 0.4] } },
    axes: [
      { label: spec.xLabel, values: (u, splits) => splits.map(fmtAxis), size: 46 },
      { values: (u, splits) => splits.map((v) => bars[n - 1 - v]?.label ?? ''), splits: () => bars.map((_, i) => yOf(i)),
        size: Math.min(240, 16 + 7 * longest), grid: { show: false } },
    ],
    series: [{}, { label: 'bars', show: true, points: { show: false }, paths: () => null }],
    hooks: {
      draw: [(u) => clipToPlot(u, (ctx, left, top, w, hh) => {
        const px = (x) => u.valToPos(x, 'x', true);
        const band = Math.abs(u.valToPos(0, 'y', true) - u.valToPos(1, 'y', true));
        stroke(ctx, '#999', 1, []);
        ctx.beginPath(); ctx.moveTo(px(0), top); ctx.lineTo(px(0), top + hh); ctx.stroke();
        bars.forEach((b, i) => {
          const y = u.valToPos(yOf(i), 'y', true);
          const x0 = px(Math.min(b.lo.x, b.hi.x)), x1 = px(Math.max(b.lo.x, b.hi.x));
          ctx.fillStyle = b.color || '#1f77b4';
          ctx.fillRect(x0, y - 0.25 * band, Math.max(x1 - x0, 2), 0.5 * band);
          for (const e of [b.lo, b.hi]) {
            if (!(e.se > 0)) continue;
            const a = px(e.x - e.se), c = px(e.x + e.se), cap = 0.18 * band;
            stroke(ctx, '#333', 1.5, []);
            ctx.beginPath();
            ctx.moveTo(a, y); ctx.lineTo(c, y);
            ctx.moveTo(a, y - cap); ctx.lineTo(a, y + cap);
            ctx.moveTo(c, y - cap); ctx.lineTo(c, y + cap);
            ctx.stroke();
          }
        });
        for (const l of vlines) {
          stroke(ctx, l.color, 2, l.dash);
          ctx.beginPath(); ctx.moveTo(px(l.x), top); ctx.lineTo(px(l.x), top + hh); ctx.stroke();
        }
      })],
    },
  };
  const note = [spec.note, ...vlines.filter((l) => l.label).map((l) => `${l.label} ${fmt(l.x)}`)].filter(Boolean).join('; ');
  return mount(figure, opts, [xr, [null, null]], note);
}
