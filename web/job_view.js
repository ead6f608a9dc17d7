// One job (#/jobs/{id}), whatever its kind: the state, progress bar, phase and counters (live
// over server-sent events, polling when the stream is lost), the cancel button, the live
// evaluations, the artifacts and the submitted document; once the job succeeded, its result
// drawn by the renderer of its kind.
//
// Renderers: one module per job kind (render_<kind>.js) exports render(view, result), which
// fills view.result (a diagnosis fills view.diagnosis). What a renderer may use of the view:
// id, charts (Charts: every chart it draws is added there, so that it is resized and released
// with the view), result and diagnosis (sections), alive (false once the route changed: stop
// after an await), artifactList ([{name, size}], null when it could not be listed),
// hasArtifact(name), mayHaveArtifact(name) (listed, or the list is unknown) and evaluations.

import { TERMINAL, api, artifactUrl } from './api.js';
import { Charts } from './charts.js';
import { append, errorBox, fmt, fmtDuration, fmtSize, fmtTime, h, notice, progressBar } from './dom.js';
import { drawEvaluations } from './evaluations.js';
import { pollHealth } from './health.js';
import * as calibrate from './render_calibrate.js';
import * as diagnose from './render_diagnose.js';
import * as simulate from './render_simulate.js';
import * as study from './render_study.js';

const POLL_MS = 2000;
const RENDERERS = { simulate: simulate.render, calibrate: calibrate.render, diagnose: diagnose.render, study: study.render };

export class JobView {
  constructor(root, id) {
    this.id = id;
    this.alive = true;
    this.charts = new Charts();
    this.lastDone = -1;
    this.resultShown = false;
    this.root = root;
    this.build();
    this.start();
  }

  destroy() {
    this.alive = false;
    this.closeEvents();
    clearTimeout(this.pollTimer);
    this.charts.destroy();
    notice.set('events', null);
  }

  build() {
    this.title = h('h1', null, `Job ${this.id}`);
    this.stateEl = h('span', { class: 'badge', 'data-testid': 'job-state' }, '…');
    this.cancelBtn = h('button', { class: 'danger', 'data-testid': 'cancel', disabled: true, onclick: () => this.cancel() }, 'Cancel');
    this.meta = h('dl', { class: 'meta' });
    this.bar = progressBar('job-progress');
    this.phase = h('div', { class: 'phase-text', 'data-testid': 'job-phase' });
    this.counters = h('div', { class: 'counters', 'data-testid': 'job-counters' });
    this.headMsg = h('div');
    this.live = h('section', { class: 'card', id: 'evaluations' }, h('h2', null, 'Evaluations'), h('p', { class: 'hint' }, 'Loading…'));
    this.result = h('section', { class: 'card', id: 'result', 'data-testid': 'result', hidden: true });
    this.diagnosis = h('section', { class: 'card', id: 'diagnosis', 'data-testid': 'diagnosis', hidden: true });
    this.artifacts = h('section', { class: 'card', id: 'artifacts' }, h('h2', null, 'Artifacts'));
    this.document = h('section', { class: 'card', id: 'document' });
    append(this.root, [
      h('p', { class: 'crumbs' }, h('a', { href: '#/' }, '← all jobs')),
      h('section', { class: 'card job-head' },
        h('div', { class: 'row-head' }, this.title, this.stateEl, h('span', { class: 'spacer' }), this.cancelBtn),
        this.meta, this.bar, this.phase, this.counters, this.headMsg),
      this.live, this.result, this.diagnosis, this.artifacts, this.document]);
  }

  async start() {
    try {
      const job = await api.job(this.id);
      if (!this.alive) return;
      this.doc = job.job;
      this.showDocument(job.job);
      this.update(job);
      if (TERMINAL.has(job.state)) return this.finish(job);
      this.loadArtifacts();
      this.loadEvaluations();
      this.openEvents();
    } catch (e) {
      if (!this.alive) return;
      this.headMsg.replaceChildren(errorBox(e, `job ${this.id} could not be loaded`));
      this.stateEl.textContent = 'unknown';
    }
  }

  // Live updates: Server-Sent Events; if the stream is lost for good, poll the job every 2 s.
  openEvents() {
    if (typeof EventSource !== 'function') return this.poll();
    const es = new EventSource(api.eventsUrl(this.id));
    this.es = es;
    const onJob = (ev, end) => {
      let job;
      try { job = JSON.parse(ev.data); } catch (e) {
        notice.set('events', `live updates: an event is not JSON (${e.message})`);
        return;
      }
      notice.set('events', null);
      this.update(job);
      if (end || TERMINAL.has(job.state)) {
        this.closeEvents();
        this.finish(job);
      }
    };
    es.addEventListener('status', (ev) => onJob(ev, false));
    es.addEventListener('end', (ev) => onJob(ev, true));
    es.onerror = () => {
      if (!this.alive || this.es !== es) return;
      if (es.readyState === EventSource.CLOSED) {
        notice.set('events', `live updates of job ${this.id} stopped; polling instead`);
        this.closeEvents();
        this.poll();
      } else {
        notice.set('events', `live updates of job ${this.id} interrupted; reconnecting…`);
      }
    };
  }

  closeEvents() { if (this.es) { this.es.close(); this.es = null; } }

  async poll() {
    clearTimeout(this.pollTimer);
    try {
      const job = await api.job(this.id);
      if (!this.alive) return;
      notice.set('events', null);
      this.update(job);
      if (TERMINAL.has(job.state)) return this.finish(job);
    } catch (e) {
      if (!this.alive) return;
      notice.set('events', `job ${this.id}: ${e.message}`);
    }
    this.pollTimer = setTimeout(() => this.poll(), POLL_MS);
  }

  update(job) {
    // A terminal state is final: a late answer (e.g. the cancel request's, sent while running)
    // must not bring the page back to "running".
    if (this.job && TERMINAL.has(this.job.state) && !TERMINAL.has(job.state)) return;
    if (this.job && this.job.state !== job.state) pollHealth();
    this.job = job;
    this.title.textContent = `Job ${job.id} · ${job.kind}${job.name ? ` · ${job.name}` : ''}`;
    document.title = `demcal · job ${job.id} · ${job.state}`;
    this.stateEl.textContent = job.state;
    this.stateEl.className = `badge state-${job.state}`;
    this.stateEl.dataset.state = job.state;
    this.cancelBtn.disabled = TERMINAL.has(job.state);
    this.bar.set(job);
    const p = job.progress || {};
    this.phase.textContent = p.phase || (job.state === 'queued' ? 'waiting for a worker' : '');
    const c = [];
    if (job.cancel_requested && !TERMINAL.has(job.state)) c.push('cancel requested');
    if (job.kind !== 'simulate') {
      if (p.planned > 1 || p.done > 0) c.push(`${p.done ?? 0} of ${p.planned ?? '?'} evaluations${TERMINAL.has(job.state) ? '' : ' planned so far'}`);
      if (p.simulations || p.cached) c.push(`${p.simulations ?? 0} simulated, ${p.cached ?? 0} from the cache`);
    }
    if (p.sim_end_s > 0) c.push(`simulated time ${fmt(p.sim_time_s, 3)} of ${fmt(p.sim_end_s, 3)} s`);
    this.counters.textContent = c.join(' · ');
    this.meta.replaceChildren(...[
      ['created', fmtTime(job.created_at)], ['started', fmtTime(job.started_at)], ['finished', fmtTime(job.finished_at)],
      ['elapsed', fmtDuration(job.elapsed_s)], ['attempts', job.attempts ?? '—'],
    ].flatMap(([k, v]) => [h('dt', null, k), h('dd', null, String(v))]));
    if (job.state === 'cancelled') {
      this.headMsg.replaceChildren(h('div', { class: 'info', 'data-testid': 'job-error' }, 'Cancelled',
        job.error && job.error !== 'cancelled' ? `: ${job.error}` : '', '. The files written so far are listed below.'));
    } else if (job.error) {
      this.headMsg.replaceChildren(h('div', { class: 'error job-error', 'data-testid': 'job-error' }, `${job.state}: ${job.error}`));
    }
    if (p.done !== this.lastDone && job.state === 'running') this.loadEvaluations();
  }

  async cancel() {
    this.cancelBtn.disabled = true;
    try {
      const job = await api.cancel(this.id);
      if (job && job.state) this.update(job);
    } catch (e) {
      this.headMsg.replaceChildren(errorBox(e, 'cancel'));
      this.cancelBtn.disabled = TERMINAL.has(this.job?.state);
    }
  }

  async finish(job) {
    if (this.finished) return;
    this.finished = true;
    await Promise.all([this.loadEvaluations(), this.loadArtifacts()]);
    if (this.alive && job.state === 'succeeded') this.loadResult();
  }

  showDocument(doc) {
    this.document.replaceChildren(h('details', null, h('summary', null, 'Submitted job document'),
      h('pre', { class: 'json' }, JSON.stringify(doc ?? null, null, 2))));
  }

  // --- artifacts -------------------------------------------------------------------------------

  async loadArtifacts() {
    try {
      const list = await api.artifacts(this.id);
      if (!this.alive) return;
      this.artifactList = list;
      this.drawArtifacts();
    } catch (e) {
      if (!this.alive) return;
      this.artifactList = null;
      this.artifacts.replaceChildren(h('h2', null, 'Artifacts'), errorBox(e, 'the artifacts could not be listed'));
    }
  }

  hasArtifact(name) { return (this.artifactList || []).some((a) => a.name === name); }

  mayHaveArtifact(name) { return !this.artifactList || this.hasArtifact(name); }

  drawArtifacts() {
    const list = this.artifactList || [];
    const link = (a) => h('li', null, h('a', { href: artifactUrl(this.id, a.name), target: '_blank', rel: 'noopener' }, a.name), ' ', h('span', { class: 'small' }, fmtSize(a.size)));
    const top = list.filter((a) => !a.name.includes('/'));
    const nested = list.filter((a) => a.name.includes('/'));
    const order = (a) => (/report\.md$/.test(a.name) ? 0 : /\.json$/.test(a.name) ? 1 : /\.csv$/.test(a.name) ? 2 : 3);
    top.sort((a, b) => order(a) - order(b) || a.name.localeCompare(b.name));
    const refresh = h('button', { class: 'link', onclick: () => this.loadArtifacts() }, 'refresh');
    this.artifacts.replaceChildren();
    append(this.artifacts, [h('div', { class: 'row-head' }, h('h2', null, 'Artifacts'), refresh),
      list.length ? h('ul', { class: 'artifacts', 'data-testid': 'artifacts' }, top.map(link)) : h('p', { class: 'hint' }, 'none yet'),
      nested.length ? h('details', null, h('summary', null, `${nested.length} files of the individual runs`), h('ul', { class: 'artifacts nested' }, nested.map(link))) : null]);
  }

  // --- evaluations (live) ----------------------------------------------------------------------

  /// Fetches the evaluations and redraws them; calls while a fetch is under way coalesce into
  /// one more fetch after it. The promise resolves once the newest list is drawn.
  loadEvaluations() {
    if (this.evalsQueued) return this.evalsQueued;
    const p = (this.evalsRunning || Promise.resolve()).then(async () => {
      this.evalsQueued = null;
      this.lastDone = this.job?.progress?.done;
      try {
        const evals = await api.evaluations(this.id);
        if (!this.alive) return;
        this.evaluations = evals;
        if (this.evalChart) this.charts.remove(this.evalChart);
        this.evalChart = drawEvaluations(this.live, this.charts, { id: this.id, job: this.job, doc: this.doc, evals });
      } catch (e) {
        if (!this.alive) return;
        this.live.replaceChildren(h('h2', null, 'Evaluations'), errorBox(e, 'the evaluations could not be loaded'));
      }
    });
    this.evalsQueued = p;
    this.evalsRunning = p;
    return p;
  }

  // --- result ----------------------------------------------------------------------------------

  /// The result drawn by the renderer of the job's kind; a diagnosis.json among another kind's
  /// artifacts is drawn as well.
  async loadResult() {
    if (this.resultShown) return;
    this.resultShown = true;
    this.result.hidden = false;
    this.result.replaceChildren(h('h2', null, 'Result'), h('p', { class: 'hint' }, 'Loading…'));
    let res;
    try {
      res = await api.result(this.id);
    } catch (e) {
      if (!this.alive) return;
      this.result.replaceChildren(h('h2', null, 'Result'), errorBox(e, 'the result could not be loaded'));
      return;
    }
    if (!this.alive) return;
    const kind = this.job?.kind;
    try {
      const render = RENDERERS[kind];
      if (render && res) await render(this, res);
      else this.result.replaceChildren(h('h2', null, 'Result'), h('pre', { class: 'json' }, JSON.stringify(res, null, 2)));
      if (this.alive && kind !== 'diagnose' && this.hasArtifact('diagnosis.json')) {
        diagnose.drawDiagnosis(this.diagnosis, this.charts, await api.artifactJson(this.id, 'diagnosis.json'));
      }
    } catch (e) {
      if (!this.alive) return;
      this.result.hidden = false;
      this.result.append(errorBox(e, 'the result could not be drawn'));
    }
  }
}
