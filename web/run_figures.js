// The figures of one DEM run, shared by the simulate and calibrate renderers: the pile
// silhouette with its fitted flank lines (silhouette.csv and result.json of the run) and the
// paper's Figures 19–21 time series (timeseries.csv, or process.csv of a calibration).

import { chartBox, xyChart } from './charts.js';
import { COLOURS, fmt, h, isNum } from './dom.js';

/// Both views of a pile outline with their fitted flank lines into `container`; returns the
/// charts (also added to `charts`).
export function silhouette(container, charts, csv, res) {
  const wrap = h('div', { class: 'grid two', 'data-testid': 'chart-silhouette' });
  if (res) {
    container.append(h('p', { class: 'summary' }, `${res.name ?? ''}: angle ${fmt(res.angle_deg)} ± ${fmt(res.angle_stderr_deg, 2)} deg `,
      `(x view ${fmt(res.angle_x_deg)}, y view ${fmt(res.angle_y_deg)}), height ${fmt(res.pile_height_mm)} mm, base diameter ${fmt(res.pile_diameter_mm)} mm`,
      res.angle_fallback_to_cone ? ' — flank fit failed, the cone angle is used' : ''));
  }
  container.append(wrap);
  const drawn = [];
  // A box (baffle) run's silhouettes are those of the pile that flowed out onto the plate; its
  // angle is the slope left in the box, reported as box_slope.
  const flanks = res?.flanks || res?.outflow_pile?.flanks || {};
  if (res?.box_slope) {
    const b = res.box_slope;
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
    drawn.push(charts.add(xyChart(fig, { xLabel: `${view} position s (mm)`, yLabel: 'height h (mm)', series, yMin0: true, height: 240, note: notes.join('; ') })));
  }
  if (!views.length) wrap.append(h('p', { class: 'hint' }, 'the silhouette file is empty'));
  return drawn;
}

/// The paper's Figures 19–21 (plate contacts, rotational kinetic energy, potential energy)
/// for several labelled runs, groups = [{label, rows}]; `extra` adds the simulate-only curves,
/// `marks` = [{x, label}] dashed vertical lines.
export function timeSeries(container, charts, groups, { extra = false, marks = [] } = {}) {
  const wrap = h('div', { class: 'grid', 'data-testid': 'chart-timeseries' });
  container.append(wrap);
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
    charts.add(xyChart(fig, {
      xLabel: 'time (s)', yLabel, yMin0: true,
      series: groups.map((g, i) => ({ label: g.label, color: COLOURS[i % COLOURS.length], line: true, width: 1.5, points: g.rows.map((r) => [r.t_s, r[col]]) })),
      vlines: marks.map((m) => ({ x: m.x, color: '#999', dash: [4, 4] })),
      note: marks.length ? marks.map((m) => `${m.label} at ${fmt(m.x, 3)} s`).join('; ') + ' (dashed)' : undefined,
    }));
  }
}
