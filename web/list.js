// The job list (#/): the submit form (a job file, or pasted JSON; a data set the job names by
// path may be chosen with it and is then sent inline) and the jobs, newest first, filtered by
// state and paged, polled every LIST_POLL_MS.
//
// A view is constructed on a root element and released by destroy() (app.js, the router).

import { STATES, api } from './api.js';
import { append, badge, errorBox, fmtDuration, fmtTime, h, notice, progressBar } from './dom.js';

const LIST_POLL_MS = 2000;
const PAGE_SIZE = 50;

export class ListView {
  constructor(root, params) {
    this.alive = true;
    this.state = STATES.includes(params.get('state')) ? params.get('state') : '';
    this.offset = Math.max(0, Number(params.get('offset')) || 0);
    this.files = [];
    root.append(this.renderSubmit(), this.renderList());
    this.refresh();
  }

  destroy() { this.alive = false; clearTimeout(this.timer); }

  renderSubmit() {
    this.fileInput = h('input', { type: 'file', accept: '.json,application/json', multiple: true, 'data-testid': 'submit-file', onchange: () => this.readFiles() });
    this.text = h('textarea', { rows: 8, spellcheck: 'false', placeholder: '{"kind": "calibrate", …}', 'data-testid': 'submit-json' });
    this.submitMsg = h('div', { class: 'submit-msg', 'data-testid': 'submit-error', 'aria-live': 'polite' });
    this.submitBtn = h('button', { type: 'submit', 'data-testid': 'submit-button' }, 'Submit job');
    return h('form', { class: 'card submit', onsubmit: (e) => { e.preventDefault(); this.submit(); } },
      h('h2', null, 'Submit a job'),
      h('p', { class: 'hint' }, 'Choose a job file (kind "simulate", "calibrate", "diagnose" or "study") or paste its JSON. ',
        'A job that names its data set by path may be given that file too (choose both): it is sent inline.'),
      h('label', { class: 'file' }, 'Job file ', this.fileInput),
      this.text,
      h('div', { class: 'actions' }, this.submitBtn, this.submitMsg));
  }

  async readFiles() {
    this.setMsg(null);
    try {
      this.files = await Promise.all([...this.fileInput.files].map(async (f) => ({ name: f.name, text: await f.text() })));
      const parsed = this.files.map((f) => { try { return { ...f, json: JSON.parse(f.text) }; } catch (e) { return { ...f, error: e.message }; } });
      const jobFile = parsed.find((f) => f.json && typeof f.json.kind === 'string') || parsed[0];
      if (!jobFile) return;
      if (jobFile.error) return this.setMsg(`${jobFile.name} is not valid JSON: ${jobFile.error}`, true);
      this.text.value = jobFile.text;
      this.files = parsed;
    } catch (e) {
      this.setMsg(`could not read the chosen file: ${e.message}`, true);
    }
  }

  setMsg(content, isError) {
    this.submitMsg.replaceChildren();
    this.submitMsg.className = `submit-msg ${isError ? 'error' : content ? 'ok' : ''}`;
    if (content) append(this.submitMsg, [content]);
  }

  async submit() {
    let doc;
    try {
      doc = JSON.parse(this.text.value);
    } catch (e) {
      return this.setMsg(`not valid JSON: ${e.message}`, true);
    }
    if (!doc || typeof doc !== 'object' || Array.isArray(doc)) return this.setMsg('a job is a JSON object', true);
    let body = this.text.value;
    // A data set named by path, chosen with the job (a file without "kind"), goes inline.
    if (typeof doc.data === 'string') {
      const base = doc.data.split(/[\\/]/).pop();
      const dataFile = (this.files || []).find((f) => f.name === base && f.json && typeof f.json.kind !== 'string');
      if (dataFile) body = JSON.stringify({ ...doc, data: dataFile.json });
    }
    this.submitBtn.disabled = true;
    this.setMsg('submitting…');
    try {
      const r = await api.submit(body);
      this.setMsg(h('span', null, 'submitted: ', h('a', { href: `#/jobs/${r.id}` }, `job ${r.id}`), ` (${r.state})`));
      location.hash = `#/jobs/${r.id}`;
    } catch (e) {
      if (e.field || e.rule) {
        this.setMsg(h('span', null, 'refused: ', h('code', { class: 'field', 'data-testid': 'submit-error-field' }, e.field || '?'), ' ',
          h('span', { class: 'rule', 'data-testid': 'submit-error-rule' }, e.rule || ''), h('div', { class: 'small' }, e.message)), true);
      } else {
        this.setMsg(e.message, true);
      }
    } finally {
      this.submitBtn.disabled = false;
    }
  }

  renderList() {
    const filter = h('select', { 'data-testid': 'state-filter', onchange: (e) => { this.state = e.target.value; this.offset = 0; this.refresh(); } },
      h('option', { value: '' }, 'all states'), STATES.map((s) => h('option', { value: s, selected: s === this.state }, s)));
    this.tbody = h('tbody');
    this.listMsg = h('div');
    this.pager = h('div', { class: 'pager' });
    return h('section', { class: 'card jobs' },
      h('div', { class: 'row-head' }, h('h2', null, 'Jobs'), h('label', null, 'show ', filter)),
      this.listMsg,
      h('table', { class: 'jobs-table', 'data-testid': 'job-list' },
        h('thead', null, h('tr', null, ['id', 'kind', 'name', 'state', 'progress', 'phase', 'elapsed', 'created'].map((c) => h('th', null, c)))),
        this.tbody),
      this.pager);
  }

  async refresh() {
    clearTimeout(this.timer);
    try {
      const r = await api.jobs({ state: this.state, offset: this.offset, limit: PAGE_SIZE });
      if (!this.alive) return;
      this.listMsg.replaceChildren();
      notice.set('list', null);
      this.draw(r);
    } catch (e) {
      if (!this.alive) return;
      this.listMsg.replaceChildren(errorBox(e, 'the job list could not be loaded'));
      notice.set('list', `job list: ${e.message}`);
    }
    if (this.alive) this.timer = setTimeout(() => this.refresh(), LIST_POLL_MS);
  }

  draw(r) {
    const jobs = r.jobs || [];
    const go = (id) => { location.hash = `#/jobs/${id}`; };
    this.tbody.replaceChildren(...jobs.map((job) => {
      const bar = progressBar(`progress-${job.id}`);
      bar.set(job);
      const p = job.progress || {};
      return h('tr', { class: 'job-row', 'data-testid': `job-row-${job.id}`, 'data-state': job.state, onclick: () => go(job.id) },
        h('td', { class: 'num' }, h('a', { href: `#/jobs/${job.id}`, onclick: (e) => e.stopPropagation() }, String(job.id))),
        h('td', null, job.kind),
        h('td', { class: 'name' }, job.name || ''),
        h('td', null, badge(job.state)),
        h('td', { class: 'progress-cell' }, bar),
        h('td', { class: 'phase' }, job.state === 'failed' && job.error ? h('span', { class: 'error-text' }, job.error)
          : job.state === 'cancelled' ? (job.error && job.error !== 'cancelled' ? `cancelled: ${job.error}` : 'cancelled') : p.phase || ''),
        h('td', { class: 'num' }, fmtDuration(job.elapsed_s)),
        h('td', null, fmtTime(job.created_at)));
    }));
    if (!jobs.length) this.tbody.append(h('tr', null, h('td', { colspan: 8, class: 'empty' }, this.state ? `no ${this.state} jobs` : 'no jobs yet')));
    const total = r.total ?? jobs.length;
    const from = jobs.length ? (r.offset ?? this.offset) + 1 : 0;
    this.pager.replaceChildren(
      h('span', null, `${from}–${(r.offset ?? this.offset) + jobs.length} of ${total}`),
      h('button', { disabled: this.offset <= 0, onclick: () => { this.offset = Math.max(0, this.offset - PAGE_SIZE); this.refresh(); } }, '← newer'),
      h('button', { disabled: this.offset + PAGE_SIZE >= total, onclick: () => { this.offset += PAGE_SIZE; this.refresh(); } }, 'older →'));
  }
}
