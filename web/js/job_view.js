// One job: status and progress (polled until it ends), cancel, downloads, then the process's plots.
import { api, isFinished } from './api.js';
import { el, poll, problemText } from './util.js';
import { cancelButton, downloads } from './jobs_view.js';
import { pbmView } from './pbm_view.js';
import { studyView } from './study_view.js';
import { demView } from './dem_view.js';

const views = { pbm: pbmView, study: studyView, 'dem-impact': demView };

export async function jobView(main, id) {
  const head = el('div', { id: 'job-head' });
  const body = el('div', { id: 'job-body' });
  main.append(el('h2', {}, 'Job ', el('code', {}, id)), head, body);
  let rendered = false, stop = () => {};
  const refresh = async () => {
    let job;
    try {
      job = await api.job(id);
    } catch (e) {
      head.replaceChildren(el('p', { class: 'errors' }, problemText(e)));
      return;
    }
    head.dataset.status = job.status;
    head.replaceChildren(el('p', {},
      el('span', { class: `status status-${job.status}`, id: 'job-status' }, job.status), ' ',
      el('progress', { max: 100, value: job.progress }), ` ${job.progress}% · ${job.processID} · ${job.message} `,
      cancelButton(job, refresh), ' ', downloads(job)));
    if (isFinished(job)) {
      stop();
      if (job.status === 'successful' && !rendered) {
        rendered = true;
        const results = await api.results(id);
        const view = views[job.processID];
        body.dataset.rendering = 'true';
        try {
          if (view) await view(body, job, results);
          else body.append(el('pre', {}, JSON.stringify(results.summary, null, 1)));
        } catch (e) {
          body.append(el('p', { class: 'errors' }, `could not draw this job: ${e.message || e}`));
          console.error(e);
        }
        body.dataset.rendering = 'false';
        body.dataset.rendered = 'true';
      }
    }
  };
  stop = poll(refresh, 1000);
  return () => stop();
}
