// The job API as the page uses it. Reads are open; submit and cancel send the token the user entered,
// kept in sessionStorage (this tab only, gone when it closes), as the 'Authorization: Bearer' header.
const TOKEN_KEY = 'millkin.token';

export function token() { return sessionStorage.getItem(TOKEN_KEY) || ''; }
export function setToken(t) {
  if (t) sessionStorage.setItem(TOKEN_KEY, t);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// An RFC 9457 problem from the server (or one made up for a network failure).
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem;
  }
}

async function request(method, path, body) {
  const headers = { Accept: 'application/json' };
  if (method !== 'GET' && token()) headers.Authorization = `Bearer ${token()}`;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  let res;
  try {
    res = await fetch(path, { method, headers, body });
  } catch (e) {
    throw new ApiError(0, { title: 'Server unreachable', detail: String(e) });
  }
  const text = await res.text();
  let json = null;
  try { json = JSON.parse(text); } catch { /* not JSON: kept as text below */ }
  if (!res.ok) throw new ApiError(res.status, json || { title: `HTTP ${res.status}`, detail: text });
  return json;
}

export const api = {
  processes: () => request('GET', '/processes'),
  process: (id) => request('GET', `/processes/${encodeURIComponent(id)}`),
  // Every job, oldest first: GET /jobs pages in submission order only, so the newest are on the last page.
  jobs: async () => {
    const all = [];
    for (let href = '/jobs?limit=1000'; href;) {
      const page = await request('GET', href);
      all.push(...page.jobs);
      href = (page.links.find((l) => l.rel === 'next') || {}).href;
    }
    return { jobs: all };
  },
  job: (id) => request('GET', `/jobs/${encodeURIComponent(id)}`),
  results: (id) => request('GET', `/jobs/${encodeURIComponent(id)}/results`),
  // The spec goes as the user typed it: the server's parser and validators give the errors.
  submit: (process, specText) => request('POST', `/processes/${encodeURIComponent(process)}/execution`, specText),
  cancel: (id) => request('DELETE', `/jobs/${encodeURIComponent(id)}`),
  examples: () => request('GET', '/ui/examples.json'),
  exampleText: async (file) => {
    const res = await fetch(`/ui/examples/${encodeURIComponent(file)}`);
    if (!res.ok) throw new ApiError(res.status, { title: `no example ${file}` });
    return res.text();
  },
};

export const resultsHref = (id) => `/jobs/${encodeURIComponent(id)}/results`;
export const hdf5Href = (id) => `/jobs/${encodeURIComponent(id)}/results.h5`;
export const isFinished = (job) => ["successful", "failed", "dismissed"].includes(job.status);
