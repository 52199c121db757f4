// Jobs: every job with its status and live progress (polled once a second), cancel, downloads.
import { api, resultsHref, hdf5Href, isFinished } from './api.js';
import { el, poll, problemText } from './util.js';

export function cancelButton(job, after) {
  const label = isFinished(job) ? 'Dismiss' : 'Cancel';
  const b = el('button', { class: 'cancel', dataset: { job: job.jobID } }, label);
  if (job.status === 'dismissed') b.disabled = true;
  b.addEventListener('click', async () => {
    b.disabled = true;
    try { await api.cancel(job.jobID); } catch (e) { alertBox(b, e); }
    after();
  });
  return b;
}

function alertBox(near, e) {
  const msg = el('span', { class: 'errors' }, ` ${problemText(e)}`);
  near.after(msg);
}

export function downloads(job) {
  if (job.status !== 'successful') return el('span', { class: 'downloads' });
  return el('span', { class: 'downloads' },
    el('a', { href: resultsHref(job.jobID), class: 'json', target: '_blank' }, 'JSON'),
    el('a', { href: hdf5Href(job.jobID), class: 'hdf5', download: `${job.jobID}.h5` }, 'HDF5'));
}

const kShown = 200;  // the newest jobs shown

export async function jobsView(main) {
  const error = el('p', { class: 'errors' });
  const body = el('tbody');
  main.append(el('h2', {}, 'Jobs'), error,
    el('table', { id: 'jobs' }, el('thead', {}, el('tr', {}, ['job', 'process', 'status', 'progress', 'message', 'created', '', 'downloads'].map((h) => el('th', {}, h)))), body));
  const refresh = async () => {
    try {
      const { jobs } = await api.jobs();
      error.textContent = '';
      body.replaceChildren(...jobs.slice(-kShown).reverse().map((j) => el('tr', { dataset: { job: j.jobID, status: j.status } },
        el('td', {}, el('a', { href: `#/job/${j.jobID}` }, el('code', {}, j.jobID.slice(0, 12)))),
        el('td', {}, j.processID),
        el('td', { class: `status status-${j.status}` }, j.status),
        el('td', {}, el('progress', { max: 100, value: j.progress }), ` ${j.progress}%`),
        el('td', {}, j.message),
        el('td', {}, j.created),
        el('td', {}, cancelButton(j, refresh)),
        el('td', {}, downloads(j)))));
    } catch (e) {
      error.textContent = problemText(e);
    }
  };
  return poll(refresh, 1000);
}
