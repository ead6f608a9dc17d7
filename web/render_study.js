// The result of a study job (study.json): the effect of each modelling term on each
// observable, with error bars — a tornado chart per (experiment, observable).
//
// study.json (the study job's shared spec): settings {experiments, observables, replicates,
// seed}; baseline rows {experiment, observable, mean, std, se, n, measured, measured_se, unit};
// terms {name, description, parameter, unit, base_value, points: [{label, value, effects:
// [{experiment, observable, mean, delta, se, z}]}]}, where delta is the point's mean minus the
// baseline mean (paired over the replicates), se its standard error and z = delta / se, all
// from the study. A switch term has one point ("on").
//
// The tornado chart: one horizontal bar per term spanning its points' deltas (low … high, or
// 0 … on for a switch), a ± se whisker at each end, the terms sorted by the bar's length, and
// the measured-minus-baseline gap as a vertical line (how far a term would have to move the
// observable to reach the measurement). tornadoPanels() shapes the data and touches no DOM
// (tests/browser/study_shape_test.mjs runs it in node); render(view, result) draws it.

import { chartBox, tornadoChart } from './charts.js';
import { fmt, fmtDuration, h, isNum, num, table } from './dom.js';

const SIGNIFICANT_Z = 2;  // a bar with |z| at or above this at an end is drawn dark, else light
const panelKey = (experiment, observable) => `${experiment}\u0000${observable}`;

/// One panel per (experiment, observable): the baseline rows' order, then any pair only the
/// terms' effects name. Each panel: {experiment, observable, unit, baseline (row or null),
/// gap (measured − baseline mean, NaN when either is missing), bars (longest first), missing
/// (names of the terms without an effect there)}. A bar: {term, description, lo, hi, length,
/// significant}; lo and hi are the ends with the smallest and largest delta, each {label,
/// value, delta, se, z} (a switch's other end is the baseline: delta 0, se 0).
export function tornadoPanels(study) {
  const panels = new Map();
  const panel = (experiment, observable) => {
    const k = panelKey(experiment, observable);
    if (!panels.has(k)) panels.set(k, { experiment, observable, unit: '', baseline: null, gap: NaN, bars: [], missing: [] });
    return panels.get(k);
  };
  for (const b of study?.baseline || []) {
    const p = panel(b.experiment, b.observable);
    p.baseline = b;
    p.unit = b.unit || '';
    p.gap = isNum(b.measured) && isNum(b.mean) ? b.measured - b.mean : NaN;
  }
  const terms = study?.terms || [];
  for (const t of terms) for (const pt of t.points || []) for (const e of pt.effects || []) panel(e.experiment, e.observable);
  terms.forEach((t, order) => {
    for (const p of panels.values()) {
      const ends = [];
      for (const pt of t.points || []) {
        const e = (pt.effects || []).find((x) => x.experiment === p.experiment && x.observable === p.observable);
        if (e && isNum(e.delta)) ends.push({ label: pt.label ?? '', value: pt.value, delta: e.delta, se: isNum(e.se) ? e.se : 0, z: e.z });
      }
      if (!ends.length) { p.missing.push(t.name); continue; }
      if (ends.length === 1) ends.unshift({ label: 'base', value: t.base_value, delta: 0, se: 0, z: 0 });
      const lo = ends.reduce((a, b) => (b.delta < a.delta ? b : a));
      const hi = ends.reduce((a, b) => (b.delta > a.delta ? b : a));
      const significant = ends.some((x) => isNum(x.z) && Math.abs(x.z) >= SIGNIFICANT_Z);
      p.bars.push({ term: t.name, description: t.description || '', lo, hi, length: hi.delta - lo.delta, significant, order });
    }
  });
  for (const p of panels.values()) p.bars.sort((a, b) => b.length - a.length || a.order - b.order);
  return [...panels.values()];
}

const withUnit = (v, unit, digits) => `${fmt(v, digits)}${unit && isNum(v) ? ` ${unit}` : ''}`;
/// "low = 0", or "on" for a point without a value (a switch).
const pointName = (p) => (isNum(p.value) ? `${p.label ?? ''} = ${fmt(p.value)}` : p.label ?? '');

export function render(view, s) {
  const st = s.settings || {};
  const terms = s.terms || [];
  const panels = tornadoPanels(s);
  view.result.replaceChildren(h('h2', null, 'Study'), h('p', { class: 'summary', 'data-testid': 'study-summary' },
    `${s.name ?? ''}: ${terms.length} term${terms.length === 1 ? '' : 's'} on ${(st.experiments || []).length} experiments × `,
    `${(st.observables || []).length} observables, ${st.replicates ?? '?'} replicates per point (common random numbers from seed ${st.seed ?? '?'}); `,
    `${s.simulations ?? '?'} simulations, ${s.cached ?? 0} from the cache, wall ${fmtDuration(s.wall_s)}`));

  view.result.append(h('h3', null, 'Baseline'), h('div', { class: 'scroll' }, table(
    ['experiment', 'observable', 'simulated', 'se', 'std (n)', 'measured', 'measured − simulated'],
    (s.baseline || []).map((b) => [b.experiment, `${b.observable}${b.unit ? ` (${b.unit})` : ''}`, num(b.mean), num(b.se, 2),
      `${fmt(b.std, 2)} (${b.n ?? '?'})`, isNum(b.measured) ? `${fmt(b.measured)} ± ${fmt(b.measured_se, 2)}` : '—',
      num(isNum(b.measured) && isNum(b.mean) ? b.measured - b.mean : NaN, 3)]),
    { 'data-testid': 'study-baseline' })));

  view.result.append(h('h3', null, 'Terms'), h('div', { class: 'scroll' }, table(
    ['term', 'what it changes', 'parameter', 'base value', 'points'],
    terms.map((t) => [t.name, t.description || '', t.parameter ? `${t.parameter}${t.unit ? ` (${t.unit})` : ''}` : '(switch)',
      withUnit(t.base_value, t.unit), (t.points || []).map(pointName).join(', ')]),
    { 'data-testid': 'study-terms' })));

  const grid = h('div', { class: 'grid' });
  view.result.append(h('h3', null, 'Effect of each term (tornado charts)'),
    h('p', { class: 'hint' }, 'Each bar spans the change of the observable from the baseline over the term\'s points (low … high, or 0 … on); ',
      `whiskers ± se of the paired differences; dark bars have |z| ≥ ${SIGNIFICANT_Z} at an end. `,
      'The red dashed line is the gap from the baseline to the measurement.'), grid);
  panels.forEach((p, i) => {
    const fig = chartBox(`chart-tornado-${i}`, `${p.experiment} · ${p.observable}${p.unit ? ` (${p.unit})` : ''}`);
    fig.dataset.experiment = p.experiment;
    fig.dataset.observable = p.observable;
    grid.append(fig);
    const notes = [];
    if (p.missing.length) notes.push(`no effect reported for ${p.missing.join(', ')}`);
    if (!p.bars.length) { fig.append(h('p', { class: 'hint' }, 'no term has an effect here')); return; }
    view.charts.add(tornadoChart(fig, {
      xLabel: `change from the baseline${p.unit ? ` (${p.unit})` : ''}`,
      bars: p.bars.map((b) => ({ label: b.term, lo: { x: b.lo.delta, se: b.lo.se }, hi: { x: b.hi.delta, se: b.hi.se }, color: b.significant ? '#1f77b4' : '#9ec5e8' })),
      vlines: isNum(p.gap) ? [{ x: p.gap, color: '#d62728', dash: [6, 4], label: 'red: measured − baseline' }] : [],
      note: notes.join('; '),
    }));
  });

  const rows = terms.flatMap((t) => (t.points || []).flatMap((pt) => (pt.effects || []).map((e) => [t.name, pointName(pt), e.experiment, e.observable,
    num(e.mean), num(e.delta, 3), num(e.se, 2), num(e.z, 3)])));
  view.result.append(h('details', null, h('summary', null, 'Every effect'), h('div', { class: 'scroll' },
    table(['term', 'point', 'experiment', 'observable', 'mean', 'delta', 'se', 'z'], rows, { 'data-testid': 'study-effects' }))));
}
