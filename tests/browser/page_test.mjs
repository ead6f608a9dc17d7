// Browser test of the status page against a running `demcal serve`.
//
//   DEMCAL_URL=http://127.0.0.1:18080 DEMCAL_JOB_FILE=job.json DEMCAL_SCREENSHOT=page.png \
//     node tests/browser/page_test.mjs
//
// Submits DEMCAL_JOB_FILE (a small calibrate job; a data set it names by a path relative to itself
// is chosen with it and sent inline) through the page's form, follows its job page
// until it succeeds (DEMCAL_TIMEOUT_S, default 300), and checks: every module of web/ is served
// as JavaScript and loads in the page; a refused document shows the field and rule; the progress
// bar took at least two increasing values while the job ran; the charts are drawn (non-blank
// canvases); no error is shown; the list shows the job succeeded. Then it opens a study job
// whose API answers are the hand-written fixtures/study.json (served by intercepting the page's
// requests; the study backend is not needed) and checks its tables and tornado charts. No
// console error but the refused submission's 400. Takes a full-page screenshot of the job page
// (and of the study page, next to it). Exit code 0 when every check passes.
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const BASE = (process.env.DEMCAL_URL || 'http://127.0.0.1:18080').replace(/\/$/, '');
const JOB_FILE = process.env.DEMCAL_JOB_FILE;
const SHOT = process.env.DEMCAL_SCREENSHOT || 'page.png';
const TIMEOUT_S = Number(process.env.DEMCAL_TIMEOUT_S || 300);
const CHROMIUM = process.env.DEMCAL_CHROMIUM || '/usr/bin/chromium';
const WEB = new URL('../../web/', import.meta.url);
const STUDY = JSON.parse(fs.readFileSync(new URL('./fixtures/study.json', import.meta.url), 'utf8'));
const STUDY_JOB_ID = 990001;  // far above the ids of this fresh server's jobs

const checks = [];
function check(ok, what, detail = '') {
  checks.push({ ok: !!ok, what });
  console.log(`${ok ? 'PASS' : 'FAIL'} ${what}${detail ? ` — ${detail}` : ''}`);
  return !!ok;
}
const log = (...a) => console.log('     ', ...a);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function api(p) {
  const r = await fetch(`${BASE}/api/v1/${p}`);
  if (!r.ok) throw new Error(`GET /api/v1/${p} → ${r.status}: ${(await r.text()).slice(0, 300)}`);
  return r.json();
}

/// For every uPlot canvas under `selector`: its size, how many pixels are not transparent (axes
/// included) and how many are coloured (series, bands: the axes and grid are grey).
async function canvasInk(page, selector) {
  return page.evaluate((sel) => [...document.querySelectorAll(sel)].map((c) => {
    const ctx = c.getContext('2d');
    const { data } = ctx.getImageData(0, 0, c.width, c.height);
    let ink = 0, coloured = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3] === 0) continue;
      ink++;
      const mx = Math.max(data[i], data[i + 1], data[i + 2]), mn = Math.min(data[i], data[i + 1], data[i + 2]);
      if (data[i + 3] > 40 && mx - mn > 50) coloured++;
    }
    const fig = c.closest('[data-testid]');
    return { testid: fig ? fig.dataset.testid : '', width: c.width, height: c.height, ink, coloured };
  }), selector);
}

/// Opens a study job whose API answers (job, evaluations, artifacts, result) are the fixture,
/// and checks the study view: its tables hold the fixture's rows, one tornado chart per
/// (experiment, observable) is drawn, and no error is shown.
async function studyView(page) {
  const job = {
    id: STUDY_JOB_ID, kind: 'study', name: STUDY.name, state: 'succeeded', attempts: 1, cancel_requested: false, error: null,
    created_at: new Date().toISOString(), started_at: new Date().toISOString(), finished_at: new Date().toISOString(), elapsed_s: STUDY.wall_s,
    progress: { phase: 'done', done: STUDY.simulations + STUDY.cached, planned: STUDY.simulations + STUDY.cached, fraction: 1,
      simulations: STUDY.simulations, cached: STUDY.cached },
    job: { kind: 'study', name: STUDY.name },
  };
  const body = JSON.stringify(STUDY);
  const answers = {
    '': job,
    '/evaluations': { job: STUDY_JOB_ID, evaluations: [] },
    '/artifacts': { job: STUDY_JOB_ID, artifacts: [{ name: 'study.json', size: body.length }] },
    '/result': STUDY,
  };
  const prefix = `/api/v1/jobs/${STUDY_JOB_ID}`;
  await page.route((url) => url.pathname === prefix || url.pathname.startsWith(`${prefix}/`), (route) => {
    const rest = new URL(route.request().url()).pathname.slice(prefix.length);
    const answer = rest === '/artifacts/study.json' ? STUDY : answers[rest];
    if (answer === undefined) return route.fulfill({ status: 404, contentType: 'application/json', body: '{"error": {"message": "not in the fixture"}}' });
    return route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(answer) });
  });
  await page.goto(`${BASE}/#/jobs/${STUDY_JOB_ID}`);
  const shown = await page.waitForSelector('[data-testid=study-summary]', { timeout: 15000 }).then(() => true, () => false);
  if (!check(shown, 'the study view renders the fixture')) return;
  await page.waitForSelector('[data-testid^=chart-tornado-] .uplot canvas', { timeout: 15000 }).catch(() => {});
  await sleep(300);
  const rowsOf = (testid) => page.$$eval(`[data-testid=${testid}] tbody tr`, (trs) => trs.length);
  const nEffects = STUDY.terms.reduce((n, t) => n + t.points.reduce((m, p) => m + p.effects.length, 0), 0);
  check(await rowsOf('study-baseline') === STUDY.baseline.length, 'the baseline table has a row per baseline entry');
  check(await rowsOf('study-terms') === STUDY.terms.length, 'the terms table has a row per term');
  check(await rowsOf('study-effects') === nEffects, 'the effects table has a row per effect', `${nEffects} effects`);
  const ink = (await canvasInk(page, '[data-testid^=chart-tornado-] .uplot canvas'));
  for (const c of ink) log(`chart ${c.testid}: ${c.width}×${c.height}, ${c.ink} drawn pixels, ${c.coloured} coloured`);
  const panels = await page.$$eval('[data-testid^=chart-tornado-]', (figs) => figs.map((f) => `${f.dataset.experiment}/${f.dataset.observable}`));
  check(JSON.stringify(panels) === JSON.stringify(STUDY.baseline.map((b) => `${b.experiment}/${b.observable}`)),
    'one tornado chart per (experiment, observable), in the baseline\'s order', panels.join(', '));
  check(ink.length === STUDY.baseline.length && ink.every((c) => c.coloured > 100), 'every tornado chart is drawn (coloured bars)');
  const errors = await page.$$eval('main .error', (els) => els.filter((e) => e.offsetParent !== null).map((e) => e.textContent.trim()));
  check(errors.length === 0, 'the study page shows no error', errors.join(' | '));
  const shot = SHOT.replace(/(\.png)?$/, '-study.png');
  await page.screenshot({ path: shot, fullPage: true });
  log(`screenshot ${path.resolve(shot)}`);
}

async function main() {
  if (!JOB_FILE) throw new Error('DEMCAL_JOB_FILE is not set');
  const jobDoc = JSON.parse(fs.readFileSync(JOB_FILE, 'utf8'));
  // A calibrate job that names its data set by a path relative to the job file: choose both
  // files in the form, which sends the data set inline (the server resolves paths against its
  // own working directory, not the browser's).
  const files = [JOB_FILE];
  if (jobDoc.kind === 'calibrate' && typeof jobDoc.data === 'string') {
    const dataFile = path.resolve(path.dirname(JOB_FILE), jobDoc.data);
    if (fs.existsSync(dataFile)) files.push(dataFile);
  }
  const health = await api('health');
  check(health.status === 'ok', 'GET /api/v1/health answers ok', JSON.stringify(health));
  // 0. Every module of the page is served, as JavaScript (a browser runs a module only then).
  const modules = fs.readdirSync(WEB).filter((f) => f.endsWith('.js')).sort();
  const served = await Promise.all(modules.map(async (f) => {
    const r = await fetch(`${BASE}/${f}`);
    return { f, status: r.status, type: r.headers.get('content-type') || '' };
  }));
  const badModules = served.filter((m) => m.status !== 200 || !m.type.startsWith('text/javascript'));
  check(modules.length >= 9 && badModules.length === 0, `the ${modules.length} modules of web/ are served as text/javascript`,
    badModules.map((m) => `${m.f}: ${m.status} ${m.type}`).join(', '));

  const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'] });
  let exitCode = 1;
  try {
    const page = await browser.newPage({ viewport: { width: 1360, height: 900 } });
    const pageErrors = [];
    const consoleErrors = [];
    page.on('pageerror', (e) => { pageErrors.push(e.message); console.log(`page error: ${e.message}`); });
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      console.log(`console error: ${m.text()}`);
      consoleErrors.push(m.text());
    });

    // 1. The list page loads, every module imports without an error, and a refused document
    // shows its field and rule.
    await page.goto(`${BASE}/#/`);
    await page.waitForSelector('[data-testid=job-list]', { timeout: 15000 });
    check(true, 'the job list renders');
    const imported = await page.evaluate(async (files) => Promise.all(files.map((f) => import(`/${f}`)
      .then((m) => ({ f, exports: Object.keys(m).length }), (e) => ({ f, error: String(e) })))), modules);
    const notImported = imported.filter((m) => m.error);
    check(notImported.length === 0 && consoleErrors.length === 0, 'every module loads in the page without a console error',
      [...notImported.map((m) => `${m.f}: ${m.error}`), ...consoleErrors].join(' | '));
    const refusedAt = consoleErrors.length;
    await page.fill('[data-testid=submit-json]', JSON.stringify({ kind: 'simulate', time: { max_s: -1 } }));
    await page.click('[data-testid=submit-button]');
    const refused = await page.waitForSelector('[data-testid=submit-error].error', { timeout: 15000 }).then(() => true, () => false);
    const refusedText = refused ? (await page.innerText('[data-testid=submit-error]')).trim().replace(/\s*\n\s*/g, ' | ') : '';
    const field = refused ? await page.$('[data-testid=submit-error-field]') : null;
    check(refused && refusedText.length > 0, 'a refused job shows the server\'s message', refusedText);
    check(field, 'the refusal names the field and the rule', field ? `${await field.textContent()} / ${await page.textContent('[data-testid=submit-error-rule]')}` : 'no field in the answer');

    // 2. Submit the real job through the form's file input.
    await page.setInputFiles('[data-testid=submit-file]', files);
    log(`chose ${files.join(' and ')}`);
    await page.waitForFunction(() => document.querySelector('[data-testid=submit-json]').value.trim().length > 0, null, { timeout: 5000 });
    await page.click('[data-testid=submit-button]');
    await page.waitForFunction(() => /^#\/jobs\/\d+/.test(location.hash), null, { timeout: 20000 });
    const id = Number((await page.evaluate(() => location.hash)).match(/\d+/)[0]);
    check(id > 0, 'the form submitted the job and opened its page', `job ${id}`);

    // 3. Follow the progress bar while the job runs.
    const seen = [];
    const t0 = Date.now();
    let state = '';
    while (Date.now() - t0 < TIMEOUT_S * 1000) {
      const s = await page.evaluate(() => {
        const bar = document.querySelector('[data-testid=job-progress]');
        const st = document.querySelector('[data-testid=job-state]');
        return { value: bar ? Number(bar.getAttribute('aria-valuenow')) : NaN, state: st ? st.textContent.trim() : '',
          phase: document.querySelector('[data-testid=job-phase]')?.textContent || '' };
      });
      if (s.state !== state) log(`state ${s.state} at ${((Date.now() - t0) / 1000).toFixed(1)} s`);
      state = s.state;
      if (state === 'running' && Number.isFinite(s.value) && (!seen.length || seen[seen.length - 1].value !== s.value)) {
        seen.push({ value: s.value, t: (Date.now() - t0) / 1000 });
        log(`progress ${s.value} % at ${seen[seen.length - 1].t.toFixed(1)} s (${s.phase})`);
      }
      if (['succeeded', 'failed', 'cancelled'].includes(state)) break;
      await sleep(250);
    }
    const increased = seen.some((a, i) => i > 0 && a.value > seen[i - 1].value);
    check(seen.length >= 2 && increased, 'the progress bar rose while the job ran', seen.map((s) => s.value).join(' → '));
    if (!check(state === 'succeeded', `the job succeeded within ${TIMEOUT_S} s`, `state ${state || 'unknown'}`)) {
      const err = await page.$('[data-testid=job-error]');
      if (err) log(`job error: ${await err.textContent()}`);
    }

    // 4. The result: charts drawn, no error shown.
    if (state === 'succeeded') {
      await page.waitForSelector('[data-testid^=chart-curve-] .uplot canvas, [data-testid=chart-silhouette] .uplot canvas', { timeout: 30000 }).catch(() => {});
      const arts = (await api(`jobs/${id}/artifacts`)).artifacts.map((a) => a.name);
      const needSil = arts.some((n) => n.endsWith('silhouette.csv'));
      const needTs = arts.includes('process.csv') || arts.includes('timeseries.csv');
      if (needSil) await page.waitForSelector('[data-testid=chart-silhouette] .uplot canvas', { timeout: 30000 }).catch(() => {});
      if (needTs) await page.waitForSelector('[data-testid=chart-timeseries] .uplot canvas', { timeout: 30000 }).catch(() => {});
      await sleep(500);
      const ink = await canvasInk(page, '.uplot canvas');
      for (const c of ink) log(`chart ${c.testid}: ${c.width}×${c.height}, ${c.ink} drawn pixels, ${c.coloured} coloured`);
      check(ink.some((c) => c.coloured > 200), 'at least one uPlot canvas has drawn data (coloured pixels)', `${ink.length} canvases`);
      const drawn = (prefix) => ink.some((c) => c.testid.startsWith(prefix) && c.coloured > 100);
      check(drawn('chart-evaluations'), 'the evaluations chart is drawn');
      check(drawn('chart-curve-'), 'a coefficient curve chart is drawn');
      if (needSil) check(drawn('chart-silhouette'), 'the silhouette chart is drawn');
      if (needTs) check(drawn('chart-timeseries'), 'the time series charts are drawn');
      const valueNow = await page.getAttribute('[data-testid=job-progress]', 'aria-valuenow');
      check(Number(valueNow) === 100, 'the progress bar reads 100 % after success', valueNow);
      const errors = await page.$$eval('main .error', (els) => els.filter((e) => e.offsetParent !== null).map((e) => e.textContent.trim()));
      check(errors.length === 0, 'the job page shows no error', errors.join(' | '));
    }
    await page.screenshot({ path: SHOT, fullPage: true });
    log(`screenshot ${path.resolve(SHOT)}`);

    // 4b. What the page draws comes from the API: every evaluation names what it varies, and
    // the calibration gives the z of its interval bands.
    if (state === 'succeeded') {
      const evals = (await api(`jobs/${id}/evaluations`)).evaluations;
      check(evals.length > 0 && evals.every((e) => typeof e.varied === 'string'), 'every evaluation names what it varies',
        [...new Set(evals.map((e) => JSON.stringify(e.varied)))].join(', '));
      const res = await api(`jobs/${id}/result`);
      check(typeof res.settings?.z_interval === 'number' && res.settings.z_interval > 0, 'the calibration result gives its interval z',
        `z_interval ${res.settings?.z_interval} at confidence ${res.settings?.confidence}`);
    }

    // 4c. A study job, its API answers served from the fixture.
    await studyView(page);

    // 5. The list shows the job and its final state.
    await page.goto(`${BASE}/#/`);
    const row = await page.waitForSelector(`[data-testid=job-row-${id}]`, { timeout: 15000 }).catch(() => null);
    const rowState = row ? await row.getAttribute('data-state') : '';
    const fraction = row ? await page.getAttribute(`[data-testid=progress-${id}]`, 'data-fraction') : '';
    check(row && rowState === 'succeeded', 'the list shows the job as succeeded', `state ${rowState}, fraction ${fraction}`);
    check(pageErrors.length === 0, 'no uncaught error in the page', pageErrors.join(' | '));
    // The refused submission's 400 is the one console error expected.
    const unexpected = consoleErrors.slice(refusedAt).filter((t) => !/status of 400/.test(t));
    check(unexpected.length === 0, 'no console error but the refused submission\'s', unexpected.join(' | '));
    exitCode = checks.every((c) => c.ok) ? 0 : 1;
  } finally {
    await browser.close();
  }
  const failed = checks.filter((c) => !c.ok);
  console.log(failed.length ? `${failed.length} of ${checks.length} checks failed` : `all ${checks.length} checks passed`);
  return exitCode;
}

main().then((code) => process.exit(code), (e) => { console.log(`FAIL ${e.stack || e.message}`); process.exit(1); });
