// Browser test of the status page against a running `demcal serve`.
//
//   DEMCAL_URL=http://127.0.0.1:18080 DEMCAL_JOB_FILE=job.json DEMCAL_SCREENSHOT=page.png \
//     node tests/browser/page_test.mjs
//
// Submits DEMCAL_JOB_FILE (a small calibrate job; a data set it names by a path relative to itself
// is chosen with it and sent inline) through the page's form, follows its job page
// until it succeeds (DEMCAL_TIMEOUT_S, default 300), and checks: a refused document shows the
// field and rule; the progress bar took at least two increasing values while the job ran; the
// charts are drawn (non-blank canvases); no error is shown; the list shows the job succeeded.
// Takes a full-page screenshot of the job page. Exit code 0 when every check passes.
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const BASE = (process.env.DEMCAL_URL || 'http://127.0.0.1:18080').replace(/\/$/, '');
const JOB_FILE = process.env.DEMCAL_JOB_FILE;
const SHOT = process.env.DEMCAL_SCREENSHOT || 'page.png';
const TIMEOUT_S = Number(process.env.DEMCAL_TIMEOUT_S || 300);
const CHROMIUM = process.env.DEMCAL_CHROMIUM || '/usr/bin/chromium';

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

  const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'] });
  let exitCode = 1;
  try {
    const page = await browser.newPage({ viewport: { width: 1360, height: 900 } });
    const pageErrors = [];
    page.on('pageerror', (e) => { pageErrors.push(e.message); console.log(`page error: ${e.message}`); });
    page.on('console', (m) => { if (m.type() === 'error') console.log(`console error: ${m.text()}`); });

    // 1. The list page loads and a refused document shows its field and rule.
    await page.goto(`${BASE}/#/`);
    await page.waitForSelector('[data-testid=job-list]', { timeout: 15000 });
    check(true, 'the job list renders');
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

    // 5. The list shows the job and its final state.
    await page.goto(`${BASE}/#/`);
    const row = await page.waitForSelector(`[data-testid=job-row-${id}]`, { timeout: 15000 }).catch(() => null);
    const rowState = row ? await row.getAttribute('data-state') : '';
    const fraction = row ? await page.getAttribute(`[data-testid=progress-${id}]`, 'data-fraction') : '';
    check(row && rowState === 'succeeded', 'the list shows the job as succeeded', `state ${rowState}, fraction ${fraction}`);
    check(pageErrors.length === 0, 'no uncaught error in the page', pageErrors.join(' | '));
    exitCode = checks.every((c) => c.ok) ? 0 : 1;
  } finally {
    await browser.close();
  }
  const failed = checks.filter((c) => !c.ok);
  console.log(failed.length ? `${failed.length} of ${checks.length} checks failed` : `all ${checks.length} checks passed`);
  return exitCode;
}

main().then((code) => process.exit(code), (e) => { console.log(`FAIL ${e.stack || e.message}`); process.exit(1); });
