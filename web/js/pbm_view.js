// A pbm job: cumulative passing vs size at every output time (the HDF5 arrays), the same spec's LTINV
// solution beside it (a second job, submitted on request with "effectiveness": {"form": "none"}),
// x10/x50/x90 vs time (the JSON summary), F_i(t) per class (HDF5).
import { api, isFinished } from './api.js';
import { plot, color, mm } from './charts.js';
import { resultArrays } from './hdf5.js';
import { el, problemText } from './util.js';

// Passing vs upper size, ascending in size for the log axis; one series per output time.
export function passingSeries(arrays, prefix, style) {
  const sizes = arrays.get('pbm/upper_sizes').values.map(mm);
  const times = arrays.get('pbm/times').values;
  return arrays.rows('pbm/cumulative_passing').map((row, k) => {
    const order = sizes.map((_, i) => i).sort((a, b) => sizes[a] - sizes[b]);
    return { label: `${prefix} t=${times[k]}`, x: order.map((i) => sizes[i]), y: order.map((i) => row[i]), style, color: color(k) };
  });
}

export function specText(arrays) {
  const v = arrays.get('spec_json').values;
  return Array.isArray(v) ? v.join('') : String(v);
}

async function waitFor(id) {
  for (;;) {
    const job = await api.job(id);
    if (isFinished(job)) return job;
    await new Promise((r) => setTimeout(r, 500));
  }
}

export async function pbmView(body, job, results) {
  const s = results.summary;
  const arrays = await resultArrays(job.jobID);
  const charts = el('div', { class: 'charts' });
  const twin = el('div', { id: 'ltinv' });
  body.append(twin, charts);
  const linear = s.model && s.model.linear;

  const drawPassing = (twinArrays) => {
    const old = charts.querySelector('[data-plot="pbm-passing"]');
    const series = passingSeries(arrays, linear ? 'LTINV' : 'non-linear', 'line');
    if (twinArrays) series.push(...passingSeries(twinArrays, 'LTINV', 'dash'));
    const box = el('div');
    plot(box, { name: 'pbm-passing', title: 'Cumulative passing vs size, every output time', xLabel: 'size (mm)',
      yLabel: 'mass fraction finer', logX: true, width: 640, height: 360, series,
      note: twinArrays ? 'solid: this job; dashed: LTINV (same spec, F ≡ 1)' : (linear ? 'this job is linear (LTINV)' : 'solid: this job (non-linear)') });
    if (old) old.replaceWith(box.firstChild); else charts.prepend(box.firstChild);
  };
  drawPassing(null);

  const t = s.times;
  const xSeries = ['x10', 'x50', 'x90'].map((q, k) => ({ label: q, x: t, y: s[q].map(mm), color: color(k) }));
  plot(charts, { name: 'pbm-x', title: 'x10, x50, x90 vs time', xLabel: 'time', yLabel: 'size (mm)', series: xSeries,
    note: 'from the JSON summary; a gap is a quantile finer than the grid' });

  const sizes = arrays.get('pbm/representative_sizes').values;
  const F = arrays.rows('pbm/effectiveness_factor');
  const times = arrays.get('pbm/times').values;
  plot(charts, { name: 'pbm-F', title: 'Effectiveness factor F_i(t) per class', xLabel: 'time', yLabel: 'F',
    series: sizes.map((x, i) => ({ label: `${(x * 1e3).toPrecision(3)} mm`, x: times, y: F.map((row) => row[i]), color: color(i) })) });

  if (linear) return;
  const button = el('button', { id: 'run-ltinv' }, 'Compare with LTINV');
  const state = el('span', { id: 'ltinv-state' });
  twin.append(button, ' ', state);
  button.addEventListener('click', async () => {
    button.disabled = true;
    try {
      const spec = JSON.parse(specText(arrays));
      spec.effectiveness = { form: 'none' };
      const submitted = await api.submit('pbm', JSON.stringify(spec));
      state.textContent = `LTINV job ${submitted.jobID}…`;
      const done = await waitFor(submitted.jobID);
      if (done.status !== 'successful') throw new Error(`LTINV job ${done.jobID} ${done.status}: ${done.message}`);
      twin.dataset.job = done.jobID;
      drawPassing(await resultArrays(done.jobID));
      const ltinv = (await api.results(done.jobID)).summary;
      plot(charts, { name: 'pbm-x50-ltinv', title: 'x50 vs time: non-linear against LTINV', xLabel: 'time', yLabel: 'x50 (mm)',
        series: [{ label: 'non-linear', x: t, y: s.x50.map(mm) }, { label: 'LTINV', x: ltinv.times, y: ltinv.x50.map(mm), style: 'dash' }] });
      state.replaceChildren('LTINV: job ', el('a', { href: `#/job/${done.jobID}` }, done.jobID.slice(0, 12)));
    } catch (e) {
      state.textContent = problemText(e);
      button.disabled = false;
    }
  });
}
