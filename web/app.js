// demcal status page: the entry module (index.html loads it with <script type="module">).
//
// No framework and no build step: ES modules served as they are from web/, the DOM built with
// h() (dom.js), charts drawn by uPlot (loaded as the global `uPlot` from /vendor). The router
// shows the job list (#/, list.js) or one job (#/jobs/{id}, job_view.js); each view owns its
// timers, event sources and charts and releases them in destroy() when the route changes.
// Every failed request is shown where its data would have been (or in the notice bar for
// background polling), never swallowed. The module layout: docs/architecture.md, "The status
// page".

import { notice } from './dom.js';
import { pollHealth } from './health.js';
import { JobView } from './job_view.js';
import { ListView } from './list.js';

const HEALTH_POLL_MS = 5000;

let view = null;

function route() {
  view?.destroy();
  notice.clear();
  const root = document.getElementById('app');
  root.replaceChildren();
  const hash = location.hash || '#/';
  const m = /^#\/jobs\/(\d+)\/?$/.exec(hash);
  if (m) {
    view = new JobView(root, Number(m[1]));
  } else {
    document.title = 'demcal · jobs';
    const q = hash.indexOf('?');
    view = new ListView(root, new URLSearchParams(q >= 0 ? hash.slice(q + 1) : ''));
  }
}

window.addEventListener('hashchange', route);
route();
pollHealth();
setInterval(pollHealth, HEALTH_POLL_MS);
