// The page: a hash router over three views (jobs, submit, one job) and the token field.
import { token, setToken } from './api.js';
import { clearPlots } from './charts.js';
import { jobsView } from './jobs_view.js';
import { submitView } from './submit_view.js';
import { jobView } from './job_view.js';

let leave = () => {};  // stops the current view's polling

function showTokenState() {
  document.getElementById('token-state').textContent = token() ? 'token set' : 'no token (reads only)';
}

async function route() {
  leave();
  clearPlots();
  const main = document.getElementById('view');
  main.innerHTML = '';
  const [path, query] = location.hash.replace(/^#/, '').split('?');
  const params = new URLSearchParams(query || '');
  const parts = path.split('/').filter(Boolean);
  document.body.dataset.view = parts[0] || 'jobs';
  if (parts[0] === 'submit') leave = await submitView(main, params);
  else if (parts[0] === 'job' && parts[1]) leave = await jobView(main, decodeURIComponent(parts[1]));
  else leave = await jobsView(main);
}

document.getElementById('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  const input = document.getElementById('token');
  setToken(input.value.trim());
  input.value = '';
  showTokenState();
});
showTokenState();
window.addEventListener('hashchange', route);
route();
