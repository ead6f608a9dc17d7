// The result of a calibrate job (calibration.json): the coefficient table, one curve per
// coefficient (replicates, fit, measured band, root and interval), the validation table, a
// run's silhouette with its flank fits and the process time series of the validation runs.
//
// The measured band is target ± z·se with z = settings.z_interval of the result (the two-sided
// quantile of settings.confidence); the runs are labelled by the `varied` coefficient their
// evaluation records name. A renderer is render(view, result) (job_view.js, "Renderers").

import { api, variedLabel, variedValue } from './api.js';
import { chartBox, xyChart } from './charts.js';
import { errorBox, fmt, fmtDuration, h, isNum, num, parseCsv, table } from './dom.js';
import { silhouette, timeSeries } from './run_figures.js';

export async function render(view, c) {
  const z = c.settings?.z_interval;
  const confPct = Math.round(100 * (c.settings?.confidence ?? NaN));
  const summary = h('p', { class: 'summary' },
    `${c.method ?? ''} method, ${c.solver ?? ''} solver (${c.settings?.fit ?? ''} fit), ${c.simulator ?? ''} simulator; `,
    `${c.requests ?? '?'} evaluations, ${c.simulations ?? '?'} simulations run, wall ${fmtDuration(c.wall_s)}`);
  const tableRows = Object.entries(c.table || {}).map(([pair, v]) => [pair, num(v)]);
  const coefRows = c.coefficients.map((k) => [k.pair, k.experiment, num(k.value),
    `[${fmt(k.interval?.[0])}, ${fmt(k.interval?.[1])}]`,
    h('span', { class: k.identifiable && !k.one_sided ? 'ok-text' : 'warn-text' }, k.status || (k.identifiable ? 'determined' : 'not determined')),
    `${fmt(k.target_deg)} ± ${fmt(k.target_std_error_deg, 2)}`, num(k.slope_deg, 3), k.fit || '',
    k.note ? h('details', { class: 'note' }, h('summary', null, 'note'), k.note) : '']);
  const curves = h('div', { class: 'grid' });
  view.result.replaceChildren(
    h('h2', null, 'Calibration'), summary,
    h('div', { class: 'cols' },
      h('div', null, h('h3', null, 'Rolling friction table'), table(['pair', 'μr'], tableRows, { 'data-testid': 'coefficient-table' })),
      h('div', { class: 'grow' }, h('h3', null, 'Coefficients'), h('div', { class: 'scroll' },
        table(['pair', 'experiment', 'value', `${fmt(confPct)} % interval`, 'status', 'target (deg)', 'slope (deg/unit)', 'fit', ''], coefRows)))),
    h('h3', null, 'Simulated angle against each coefficient'), curves);
  for (const k of c.coefficients) curves.append(curveChart(view, k, z, confPct));
  if (c.notes?.length) view.result.append(h('ul', { class: 'notes' }, c.notes.map((n) => h('li', null, n))));

  if (c.validation?.length) {
    view.result.append(h('h3', null, 'Validation (held-out experiments)'), table(
      ['experiment', 'measured (deg)', 'simulated (deg)', 'relative error (%)', `paper's relative error (%)`, 'replicates'],
      c.validation.map((v) => [v.experiment, num(v.measured_deg), `${fmt(v.simulated_deg)} ± ${fmt(v.simulated_std_deg, 2)}`,
        num(v.relative_error_pct, 3), num(v.paper_relative_error_pct, 3), v.replicates ?? '']),
      { 'data-testid': 'validation-table' }));
  }

  await runPicker(view, c);
  if (view.hasArtifact('process.csv')) {
    const sec = h('div', { class: 'block' }, h('h3', null, 'Process of the validation runs (plate contacts, rotational kinetic and potential energy)'));
    view.result.append(sec);
    try {
      const csv = parseCsv(await api.artifactText(view.id, 'process.csv'));
      if (!view.alive) return;
      const groups = new Map();
      for (const r of csv.rows) {
        if (!groups.has(r.experiment)) groups.set(r.experiment, []);
        groups.get(r.experiment).push(r);
      }
      timeSeries(sec, view.charts, [...groups.entries()].map(([label, rows]) => ({ label, rows })));
    } catch (e) {
      sec.append(errorBox(e, 'process.csv'));
    }
  }
}

/// One coefficient's sweep: replicates, means, the fit (or the joined means), the confirming
/// run, the measured band, the interval and the root.
function curveChart(view, k, z, confPct) {
  const fig = chartBox(`chart-curve-${k.pair}`, `${k.pair} on ${k.experiment}`);
  const sweep = k.sweep || [];
  const [lo, hi] = k.interval || [NaN, NaN];
  const mus = sweep.map((s) => s.mu).filter(isNum);
  const a = Math.min(...mus, ...(isNum(lo) ? [lo] : [])), b = Math.max(...mus, ...(isNum(hi) ? [hi] : []));
  const fitPts = [];
  // A polynomial fit (its description starts with its kind, as calibration_report.cpp reads
  // it) is drawn from its coefficients of mu^0, mu^1, ...
  const polyKind = /^(linear|quadratic)\b/.exec(k.fit || '')?.[1];
  const poly = polyKind && k.fit_coefficients?.length;
  if (poly && isNum(a) && isNum(b)) {
    for (let i = 0; i <= 60; i++) {
      const mu = a + ((b - a) * i) / 60;
      fitPts.push([mu, k.fit_coefficients.reduce((acc, co, p) => acc + co * mu ** p, 0)]);
    }
  }
  // A multi-fidelity step (k.fidelity): its sweep ran at the cheap fidelity; with a constant
  // shift the fit is the cheap runs + shift, so they are drawn shifted, beside the reference runs.
  const fid = k.fidelity;
  const shift = fid?.constant ? fid.shift_deg : 0;
  const series = [
    { label: fid?.constant ? `cheap runs + shift ${fmt(shift, 3)}` : 'replicates', color: '#7f7f7f',
      points: sweep.flatMap((s) => (s.values || []).map((v) => [s.mu, v + shift])), size: 6 },
    { label: 'mean', color: '#1f77b4', points: sweep.map((s) => [s.mu, s.mean + shift]), size: 9 },
    poly ? { label: `fit (${polyKind})`, color: '#ff7f0e', line: true, points: fitPts }
      : { label: 'means (joined)', color: '#ff7f0e', line: true, dash: [6, 4], dots: false, points: sweep.map((s) => [s.mu, s.mean]) },
  ];
  if (fid?.constant) {
    series.push({ label: 'reference runs', color: '#9467bd', size: 8,
      points: (fid.points || []).flatMap((p) => (p.reference || []).map((v) => [p.mu, v])) });
  }
  if (isNum(k.confirm_deg) && isNum(k.value)) series.push({ label: 'confirming run', color: '#2ca02c', points: [[k.value, k.confirm_deg]], size: 11, fill: '#2ca02c' });
  const t = k.target_deg, se = k.target_std_error_deg;
  const banded = isNum(t) && isNum(se) && isNum(z);
  const note = [
    isNum(t) ? `red: measured ${fmt(t)} deg${banded ? ` ± ${fmt(z * se, 2)} (${fmt(confPct)} %, z = ${fmt(z, 3)})` : ''}` : null,
    isNum(lo) && isNum(hi) ? `green span: interval [${fmt(lo)}, ${fmt(hi)}]` : null,
    isNum(k.value) ? `${!k.identifiable ? 'grey dashed line: value kept (not determined)'
      : k.one_sided ? 'green line: nearest the target (no root in bounds)' : 'green line: root'} μr = ${fmt(k.value)}` : null,
    fid ? `multi-fidelity (sweep at stiffness × ${fmt(fid.low_stiffness_scale)}): ${fid.verdict}; shift reference − cheap `
      + (fid.points || []).map((p) => `${fmt(p.shift_deg, 3)} ± ${fmt(p.se_deg, 2)} at ${fmt(p.mu)}`).join(', ')
      + `; ${fid.low_runs} cheap and ${fid.reference_runs} reference runs` : null,
  ].filter(Boolean).join('; ');
  view.charts.add(xyChart(fig, {
    xLabel: `μr ${k.pair} (–)`, yLabel: 'angle of repose (deg)', series, note,
    hbands: banded ? [{ lo: t - z * se, hi: t + z * se, color: 'rgba(214,39,40,0.15)' }] : [],
    hlines: isNum(t) ? [{ y: t, color: '#d62728', dash: [4, 3] }] : [],
    xspans: isNum(lo) && isNum(hi) ? [{ lo, hi, color: 'rgba(44,160,44,0.10)' }] : [],
    vlines: isNum(k.value) ? [{ x: k.value, color: k.identifiable ? '#2ca02c' : '#7f7f7f', dash: k.identifiable ? [] : [6, 4] }] : [],
  }));
  return fig;
}

/// The runs that have a silhouette: from the evaluations (artifact "runs/<key>"), else from
/// the artifact names. The default is the confirming run of the first determined coefficient:
/// the last run of its experiment whose evaluation varies its pair at its value.
async function runPicker(view, c) {
  const names = new Set((view.artifactList || []).map((a) => a.name));
  const runs = [];
  const seen = new Set();
  for (const e of view.evaluations || []) {
    if (!e.artifact || seen.has(e.artifact) || e.ok === false) continue;
    if (names.size && !names.has(`${e.artifact}/silhouette.csv`)) continue;
    seen.add(e.artifact);
    const at = e.varied ? ` ${variedLabel(e.varied)} = ${fmt(variedValue(e))}` : ' (final table)';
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
    const hit = runs.filter((r) => r.eval && r.eval.experiment === k.experiment && r.eval.varied === k.pair
      && Math.abs((variedValue(r.eval) ?? NaN) - k.value) < 1e-9 * Math.max(1, Math.abs(k.value)));
    if (hit.length) { pick = hit[hit.length - 1]; break; }
  }
  const select = h('select', { 'data-testid': 'run-picker' }, runs.map((r, i) => h('option', { value: String(i), selected: r === pick }, r.label)));
  const holder = h('div');
  view.result.append(h('div', { class: 'block' }, h('div', { class: 'row-head' }, h('h3', null, 'Pile silhouette and flank fits of one run'), h('label', null, 'run ', select)), holder));
  let shown = [];
  const show = async (run) => {
    for (const ch of shown) view.charts.remove(ch);
    holder.replaceChildren(h('p', { class: 'hint' }, 'Loading…'));
    try {
      const [csv, res] = await Promise.all([
        api.artifactText(view.id, `${run.dir}/silhouette.csv`),
        names.has(`${run.dir}/result.json`) || !names.size ? api.artifactJson(view.id, `${run.dir}/result.json`) : null,
      ]);
      if (!view.alive) return;
      holder.replaceChildren();
      shown = silhouette(holder, view.charts, parseCsv(csv), res);
    } catch (e) {
      holder.replaceChildren(errorBox(e, `the silhouette of ${run.dir}`));
    }
  };
  select.addEventListener('change', () => show(runs[Number(select.value)]));
  await show(pick);
}
