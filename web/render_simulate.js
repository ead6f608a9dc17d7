// The result of a simulate job (result.json): the summary numbers, the pile silhouette with
// its flank fits and the time series of the run.
//
// A renderer is render(view, result): `view` is the job view (job_view.js, "Renderers") whose
// result section it fills.

import { api } from './api.js';
import { errorBox, fmt, fmtDuration, h, isNum, parseCsv, table } from './dom.js';
import { silhouette, timeSeries } from './run_figures.js';

export async function render(view, r) {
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
  view.result.replaceChildren(h('h2', null, 'Simulation'), h('p', { class: 'summary' }, r.name ?? ''),
    table(['quantity', 'value'], rows, { class: 'kv', 'data-testid': 'simulation-summary' }));

  const sil = h('div', { class: 'block' }, h('h3', null, 'Pile silhouette and flank fits'));
  view.result.append(sil);
  if (view.mayHaveArtifact('silhouette.csv')) {
    try {
      const csv = parseCsv(await api.artifactText(view.id, 'silhouette.csv'));
      if (!view.alive) return;
      silhouette(sil, view.charts, csv, r);
    } catch (e) {
      sil.append(errorBox(e, 'silhouette.csv'));
    }
  } else sil.append(h('p', { class: 'hint' }, 'no silhouette.csv among the artifacts'));

  const ts = h('div', { class: 'block' }, h('h3', null, 'Time series'));
  view.result.append(ts);
  if (view.mayHaveArtifact('timeseries.csv')) {
    try {
      const csv = parseCsv(await api.artifactText(view.id, 'timeseries.csv'));
      if (!view.alive) return;
      const marks = [];
      if (isNum(r.settle_end_s)) marks.push({ x: r.settle_end_s, label: 'settled' });
      if (isNum(r.lift_end_s)) marks.push({ x: r.lift_end_s, label: 'lift done' });
      timeSeries(ts, view.charts, [{ label: r.name || 'run', rows: csv.rows }], { extra: true, marks });
    } catch (e) {
      ts.append(errorBox(e, 'timeseries.csv'));
    }
  } else ts.append(h('p', { class: 'hint' }, 'no timeseries.csv among the artifacts'));
}
