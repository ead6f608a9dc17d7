// The header's health line (GET /api/v1/health): polled by the page, and refreshed by a job
// view when its job changes state.

import { api } from './api.js';

export async function pollHealth() {
  const el = document.getElementById('health');
  try {
    const hlt = await api.health();
    const j = hlt.jobs || {};
    el.className = `health ${hlt.status === 'ok' ? 'ok' : 'bad'}`;
    el.textContent = `${hlt.status} · v${hlt.version ?? '?'} · ${hlt.workers ?? '?'} worker${hlt.workers === 1 ? '' : 's'} · `
      + `${j.running ?? 0} running, ${j.queued ?? 0} queued, ${j.succeeded ?? 0} succeeded, ${j.failed ?? 0} failed`;
  } catch (e) {
    el.className = 'health bad';
    el.textContent = `server unreachable (${e.message})`;
  }
}
