// The service's REST API (/api/v1, described by GET /api/v1/openapi.json) as the page uses it:
// one request function that turns every failure into an ApiError with the server's message,
// one function per endpoint, and the accessors of the records the API returns.
//
// The page computes nothing the API already knows: an evaluation names what it varies
// (`varied`), a calibration its interval quantile (`settings.z_interval`), a diagnosis its
// z per observable; the accessors below only read them.

export const API = '/api/v1';
export const STATES = ['queued', 'running', 'succeeded', 'failed', 'cancelled'];
export const TERMINAL = new Set(['succeeded', 'failed', 'cancelled']);

export class ApiError extends Error {
  constructor(message, status, field, rule) {
    super(message);
    this.status = status;
    this.field = field;
    this.rule = rule;
  }
}

/// One request to the API. `as` is 'json' or 'text'. Throws ApiError with the server's message
/// (and, for a refused job, the field and rule it names).
export async function request(path, { method = 'GET', body, as = 'json' } = {}) {
  const url = path.startsWith('/') ? path : `${API}/${path}`;
  let res;
  try {
    res = await fetch(url, {
      method,
      body,
      headers: body !== undefined ? { 'Content-Type': 'application/json' } : undefined,
    });
  } catch (e) {
    throw new ApiError(`${method} ${url}: the server did not answer (${e.message})`, 0);
  }
  const text = await res.text();
  if (!res.ok) {
    let data = null;
    try { data = JSON.parse(text); } catch { /* not JSON: the text itself is shown */ }
    const err = data && typeof data.error === 'object' && data.error ? data.error : null;
    let msg = err ? err.message || [err.field, err.rule].filter(Boolean).join(': ')
      : data && typeof data.error === 'string' ? data.error : text.trim().slice(0, 300);
    if (!msg) msg = res.statusText || 'no message';
    if (res.status === 413) msg = `the document is too large (${msg})`;
    throw new ApiError(`${method} ${url} → ${res.status}: ${msg}`, res.status, err?.field, err?.rule);
  }
  if (as === 'text') return text;
  if (!text) return null;
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new ApiError(`${method} ${url}: the answer is not JSON (${e.message})`, res.status);
  }
}

export const artifactUrl = (id, name) => `${API}/jobs/${id}/artifacts/${name.split('/').map(encodeURIComponent).join('/')}`;

/// The endpoints, one function each.
export const api = {
  health: () => request('health'),
  /// {jobs, total, offset}: newest first; `state` '' for all.
  jobs: ({ state = '', offset = 0, limit = 50 } = {}) => {
    const q = new URLSearchParams({ offset, limit });
    if (state) q.set('state', state);
    return request(`jobs?${q}`);
  },
  job: (id) => request(`jobs/${id}`),
  /// `body` is the job document's text (sent as it is).
  submit: (body) => request('jobs', { method: 'POST', body }),
  cancel: (id) => request(`jobs/${id}/cancel`, { method: 'POST', body: '' }),
  evaluations: async (id) => (await request(`jobs/${id}/evaluations`))?.evaluations || [],
  result: (id) => request(`jobs/${id}/result`),
  artifacts: async (id) => (await request(`jobs/${id}/artifacts`))?.artifacts || [],
  artifactText: (id, name) => request(artifactUrl(id, name), { as: 'text' }),
  artifactJson: (id, name) => request(artifactUrl(id, name)),
  /// The server-sent events of a job ('status' while it runs, then 'end').
  eventsUrl: (id) => `${API}/jobs/${id}/events`,
};

/// The value of the coefficient an evaluation varies (its `varied` entry of `params`; "all" is
/// one value for every pair), undefined when it varies none.
export function variedValue(e) {
  if (!e?.varied || !e.params) return undefined;
  return e.varied === 'all' ? Object.values(e.params)[0] : e.params[e.varied];
}

/// How an evaluation's varied coefficient is shown: "HT-SC", "all pairs", or '' for none.
export const variedLabel = (varied) => (varied === 'all' ? 'all pairs' : varied || '');
