// The job view's live evaluations card: the observable of every finished evaluation against the
// coefficient it varies (one series per experiment and varied coefficient, named by the
// records' `varied`), and the table of evaluations, newest first. Evaluations that vary
// nothing (the validation runs at the final table) are listed, not drawn.

import { TERMINAL, artifactUrl, variedLabel, variedValue } from './api.js';
import { chartBox, xyChart } from './charts.js';
import { COLOURS, fmt, h, isNum, num, table } from './dom.js';

/// Draws `evals` of job `job` (its document `doc`) into `card`; returns the chart (added to
/// `charts`) or null.
export function drawEvaluations(card, charts, { id, job, doc, evals }) {
  // A simulate job has no evaluations (nor has a kind without them): the card stays hidden.
  card.hidden = !evals.length && job?.kind !== 'calibrate';
  if (!evals.length) {
    const why = job?.kind === 'simulate' ? 'A simulate job runs one simulation; its results appear below when it is done.'
      : TERMINAL.has(job?.state) ? 'This job recorded no evaluations.' : 'No evaluation has finished yet.';
    card.replaceChildren(h('h2', null, 'Evaluations'), h('p', { class: 'hint' }, why));
    return null;
  }
  const groups = new Map();
  let unplotted = 0, failed = 0;
  for (const e of evals) {
    const x = variedValue(e);
    if (e.ok === false || !isNum(e.angle)) { failed++; continue; }
    if (!isNum(x)) { unplotted++; continue; }
    // Runs with effects switched on (a multi-fidelity step's cheap runs: stiffness_scale) are a
    // series of their own, so that they are not read as runs of the job's own model.
    const extra = Object.entries(e.effects || {}).map(([k, v]) => `${k} ${fmt(v)}`).join(', ');
    const key = `${e.experiment}\u0000${e.varied}\u0000${extra}`;
    if (!groups.has(key)) groups.set(key, { experiment: e.experiment, varied: e.varied, extra, points: [] });
    groups.get(key).points.push([x, e.angle]);
  }
  const series = [...groups.values()].map((g, i) => ({ label: `${g.experiment} (${variedLabel(g.varied)}${g.extra ? `; ${g.extra}` : ''})`, color: COLOURS[i % COLOURS.length], points: g.points }));
  const fig = chartBox('chart-evaluations', 'Angle of repose against the coefficient each experiment varies');
  const notes = [`${evals.length} evaluations finished`];
  if (failed) notes.push(`${failed} failed (not drawn)`);
  if (unplotted) notes.push(`${unplotted} vary no rolling-friction coefficient (runs at the final table; listed below)`);
  card.replaceChildren(h('div', { class: 'row-head' }, h('h2', null, 'Evaluations'), TERMINAL.has(job?.state) ? null : h('span', { class: 'live-dot' }, 'live')), fig);
  // The x range covers the job's sweep and default bounds, so that it does not jump as points come in.
  const xExtra = [...(Array.isArray(doc?.solver?.sweep) ? doc.solver.sweep : []),
    ...(Array.isArray(doc?.bounds?.default) ? doc.bounds.default : [])].filter(isNum);
  const chart = charts.add(xyChart(fig, {
    xLabel: 'rolling friction coefficient μr (–)', yLabel: 'angle of repose (deg)', series, xExtra, note: notes.join('; '),
  }));
  const rows = [...evals].reverse().map((e) => [e.index ?? '', e.experiment, e.replicate ?? '',
    e.varied ? `${variedLabel(e.varied)} = ${fmt(variedValue(e))}` : 'final table',
    num(e.angle), num(e.angle_x), num(e.angle_y), num(e.pile_height), num(e.pile_diameter),
    e.ok === false ? h('span', { class: 'error-text', title: e.error || '' }, e.error ? `failed: ${e.error}` : 'failed') : 'ok', e.cached ? 'cache' : '', num(e.wall_s, 3),
    e.artifact ? h('a', { href: artifactUrl(id, `${e.artifact}/result.json`), target: '_blank', rel: 'noopener' }, 'result') : '']);
  card.append(h('details', null, h('summary', null, 'Evaluation table (newest first)'),
    h('div', { class: 'scroll' }, table(['#', 'experiment', 'rep.', 'coefficient', 'angle (deg)', 'x view (deg)', 'y view (deg)', 'height (mm)', 'diameter (mm)', '', 'from', 'wall (s)', 'run'], rows, { 'data-testid': 'evaluations-table' }))));
  return chart;
}
