// The result of a diagnose job (diagnosis.json, calibrate/diagnose/diagnosis_report.cpp):
// the misfit verdict of the declared model, what was added, the candidate effects ranked by
// ΔBIC and every observable before and after, with the z the diagnosis computed for it
// (before_z, after_z: z = (measured − simulated) / σ).
//
// A calibrate job may carry a diagnosis.json artifact too; the job view draws it with
// drawDiagnosis into its diagnosis section. A renderer is render(view, result) (job_view.js).

import { chartBox, xyChart } from './charts.js';
import { fmt, h, num, table } from './dom.js';

export function render(view, d) {
  view.result.hidden = true;
  drawDiagnosis(view.diagnosis, view.charts, d);
}

/// The diagnosis `d` into `sec` (shown), its chart added to `charts`.
export function drawDiagnosis(sec, charts, d) {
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
        a.parameter ? `: ${a.parameter} = ${fmt(a.value, 4)} ${a.unit || ''} [${fmt(a.interval?.[0], 4)}, ${fmt(a.interval?.[1], 4)}]` : ' (switch)',
        `; coefficient refitted to ${fmt(a.coefficient, 4)}. After: χ² = ${fmt(d.after?.chi2, 4)}, p = ${fmt(d.after?.p_value, 3)}; `
        + `every observable within noise (|z| ≤ ${fmt(d.threshold_z, 3)}): ${d.after?.within_noise ? 'yes' : 'no'}.`));
    } else if (d.misfit) {
      sec.append(h('p', null, 'No candidate explains the residual; nothing added.'));
    }
  }
  const ranking = Array.isArray(d?.ranking) ? d.ranking : [];
  if (ranking.length) {
    const fig = chartBox('chart-diagnosis', 'Effects ranked by ΔBIC (lower explains the data better)');
    sec.append(fig);
    const labels = ranking.map((r) => r.effect ?? '?');
    charts.add(xyChart(fig, {
      xLabel: 'effect', yLabel: 'ΔBIC (–)', bars: { labels }, yMin0: true,
      xRange: [-0.5, labels.length - 0.5],
      series: [{ label: 'ΔBIC', color: '#1f77b4', dots: false, points: ranking.map((r, i) => [i, r.delta_bic]) }],
    }));
    sec.append(table(['rank', 'effect', 'BIC', 'ΔBIC'], ranking.map((r, i) => [i + 1, r.effect ?? '', num(r.bic), num(r.delta_bic)]), { 'data-testid': 'diagnosis-ranking' }));
  }
  const obs = Array.isArray(d?.observables) ? d.observables : [];
  if (obs.length) {
    const set = (o) => (o.fitted === undefined ? '' : o.fitted ? 'fitted' : 'held out');
    sec.append(h('h3', null, 'Observables before and after (z = (measured − simulated) / σ)'), table(
      ['experiment', 'set', 'observable', 'measured', 'before', 'after', 'σ', 'z before', 'z after'],
      obs.map((o) => [o.experiment ?? '', set(o), `${o.observable ?? ''}${o.unit ? ` (${o.unit})` : ''}`, num(o.measured), num(o.before), num(o.after), num(o.sigma),
        num(o.before_z, 3), num(o.after_z, 3)]),
      { 'data-testid': 'diagnosis-observables' }));
  }
  if (!ranking.length && !obs.length) sec.append(h('pre', { class: 'json' }, JSON.stringify(d, null, 2)));
}
