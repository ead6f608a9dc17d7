// The study renderer's data shaping (web/render_study.js, tornadoPanels) on the hand-written
// fixture tests/browser/fixtures/study.json, in node (no browser):
//
//   node --test tests/browser/study_shape_test.mjs
//
// The expected values are derived here from the fixture's own numbers by the rules of the study
// spec (web/render_study.js, header): a bar spans the smallest to the largest delta of its
// term's points (a switch's single point against the baseline, delta 0 and se 0), the bars are
// sorted by length, the gap line is measured − baseline mean.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import test from 'node:test';

import { tornadoPanels } from '../../web/render_study.js';

const study = JSON.parse(fs.readFileSync(new URL('./fixtures/study.json', import.meta.url), 'utf8'));
const eps = (a, b) => 1e-12 * Math.max(1, Math.abs(a), Math.abs(b));
const close = (a, b, what) => assert.ok(Math.abs(a - b) <= eps(a, b), `${what}: ${a} ≠ ${b}`);

test('the fixture follows the spec: z = delta / se, delta = mean − baseline mean, se = std / sqrt(n)', () => {
  const base = new Map(study.baseline.map((b) => [`${b.experiment}/${b.observable}`, b]));
  for (const b of study.baseline) close(b.se, b.std / Math.sqrt(b.n), `se of ${b.experiment} ${b.observable}`);
  for (const t of study.terms) for (const p of t.points) for (const e of p.effects) {
    close(e.z, e.se > 0 ? e.delta / e.se : 0, `z of ${t.name} ${p.label}`);
    close(e.mean - base.get(`${e.experiment}/${e.observable}`).mean, e.delta, `delta of ${t.name} ${p.label}`);
    if (typeof p.value === 'number' && p.value === t.base_value) assert.ok(e.delta === 0 && e.se === 0, `${t.name} ${p.label} is the base value`);
  }
});

test('one panel per (experiment, observable), in the baseline order, with its unit and gap', () => {
  const panels = tornadoPanels(study);
  assert.deepEqual(panels.map((p) => [p.experiment, p.observable]), study.baseline.map((b) => [b.experiment, b.observable]));
  panels.forEach((p, i) => {
    const b = study.baseline[i];
    assert.equal(p.unit, b.unit);
    close(p.gap, b.measured - b.mean, `gap of ${b.experiment} ${b.observable}`);
    assert.deepEqual(p.missing, []);
  });
});

test('a bar per term spans its points\' deltas, whiskers the se at each end, longest first', () => {
  for (const p of tornadoPanels(study)) {
    assert.equal(p.bars.length, study.terms.length);
    for (let i = 1; i < p.bars.length; i++) assert.ok(p.bars[i - 1].length >= p.bars[i].length, `${p.experiment} ${p.observable}: sorted`);
    for (const t of study.terms) {
      const bar = p.bars.find((b) => b.term === t.name);
      const ends = t.points.map((pt) => pt.effects.find((e) => e.experiment === p.experiment && e.observable === p.observable));
      if (ends.length === 1) ends.push({ delta: 0, se: 0 });  // a switch: "0 … on"
      const lo = ends.reduce((a, b) => (b.delta < a.delta ? b : a)), hi = ends.reduce((a, b) => (b.delta > a.delta ? b : a));
      close(bar.lo.delta, lo.delta, `${t.name} low end`);
      close(bar.hi.delta, hi.delta, `${t.name} high end`);
      close(bar.lo.se, lo.se, `${t.name} low whisker`);
      close(bar.hi.se, hi.se, `${t.name} high whisker`);
      close(bar.length, hi.delta - lo.delta, `${t.name} length`);
      assert.equal(bar.significant, ends.some((e) => Math.abs(e.delta / (e.se || Infinity)) >= 2));
    }
  }
});

test('a term without an effect on a panel is named there, not drawn; an empty study has no panels', () => {
  const partial = structuredClone(study);
  partial.terms[0].points.forEach((pt) => { pt.effects = pt.effects.filter((e) => e.experiment !== study.baseline[0].experiment); });
  const p0 = tornadoPanels(partial)[0];
  assert.deepEqual(p0.missing, [study.terms[0].name]);
  assert.equal(p0.bars.length, study.terms.length - 1);
  assert.deepEqual(tornadoPanels({}), []);
});
