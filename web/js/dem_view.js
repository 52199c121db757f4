// A dem-impact job: ball height and bed kinetic energy vs time (the summary's history), the energy
// balance, collisions by kind, and the per-class spectra of impact energy and normal force (HDF5).
import { plot, color } from './charts.js';
import { resultArrays } from './hdf5.js';
import { el, fmt } from './util.js';

// Counts per log bin, at the bins' geometric centres (bins with no collision are left out).
function spectrum(arrays, name, classes) {
  const edges = arrays.get(`${name}_edges`).values;
  const centres = edges.slice(1).map((e, k) => Math.sqrt(e * edges[k]));
  return arrays.rows(name).map((row, c) => {
    const keep = row.map((n, k) => (n > 0 ? k : -1)).filter((k) => k >= 0);
    return { label: classes[c], x: keep.map((k) => centres[k]), y: keep.map((k) => row[k]), color: color(c) };
  });
}

export async function demView(body, job, results) {
  const s = results.summary;
  const charts = el('div', { class: 'charts' });
  const eb = s.energy_balance;
  body.append(el('p', {}, `${s.particles} particles, ${s.steps} steps of ${fmt(s.dt * 1e6, 3)} µs, ${fmt(s.simulated_time * 1e3, 3)} ms simulated (${s.end_reason}); ${s.events} contact events`), charts);

  const h = s.history;
  plot(charts, { name: 'dem-history', title: 'Ball height and bed kinetic energy vs time', xLabel: 'time (ms)', yLabel: 'ball centre height (mm)',
    y2Label: 'bed kinetic energy (J)', width: 640,
    series: [{ label: 'ball height (mm)', x: h.t.map((t) => t * 1e3), y: h.ball_z.map((z) => z * 1e3) },
      { label: 'bed KE (J)', x: h.t.map((t) => t * 1e3), y: h.ke, y2: true }] });

  if (eb) {
    const parts = Object.keys(eb.attributed_energy_J);
    const names = ['collisions Σ E_c', ...parts.map((p) => `to ${p}`)];
    plot(charts, { name: 'dem-energy-balance', title: 'Energy balance: Σ E_c and its shares', xLabel: '', yLabel: 'J', categories: names,
      series: [{ label: 'energy (J)', x: names.map((_, k) => k), y: [eb.collision_energy_J, ...parts.map((p) => eb.attributed_energy_J[p])], style: 'bars' }],
      note: `attributed ÷ Σ E_c = ${fmt(eb.attributed_over_collision, 6)}; contacts existing before the ball arrived: ${fmt(100 * eb.pre_existing_contacts.elastic_work_share, 3)} % of the elastic work (${eb.accounting ? `${eb.accounting.definition}, ${eb.accounting.partition}` : ''})` });
  }
  if (s.aggregates) {
    const kinds = Object.keys(s.aggregates.collisions);
    plot(charts, { name: 'dem-collisions', title: 'Collisions by kind', xLabel: '', yLabel: 'collisions', categories: kinds,
      series: [{ label: 'collisions', x: kinds.map((_, k) => k), y: kinds.map((k) => s.aggregates.collisions[k]), style: 'bars' }],
      note: `energy dissipated ${fmt(s.aggregates.energy_dissipated_J)} J, energy rate ${fmt(s.aggregates.energy_rate_W)} W` });
  }
  const arrays = await resultArrays(job.jobID);
  if (arrays.has('dem/spectra/impact_energy')) {
    const classes = (s.aggregates?.classes || []).map((_, c) => `class ${c}`);
    const names = classes.length ? classes : arrays.rows('dem/spectra/impact_energy').map((_, c) => `class ${c}`);
    const cls = s.aggregates?.classes || [];
    const outside = (field) => cls.filter((c) => c[field]).map((c, k) => `${names[k]}: ${c[field].below} below, ${c[field].above} above`).join('; ');
    plot(charts, { name: 'dem-energy-spectrum', title: 'Mass-specific impact energy spectrum per class', xLabel: 'W = share_p E_c / m_p (J/kg)',
      yLabel: 'stressings per bin', logX: true, series: spectrum(arrays, 'dem/spectra/impact_energy', names),
      note: `${s.aggregates?.impact_energy?.quantity ?? ''}; outside the bins: ${outside('impact_energy_outside')}` });
    plot(charts, { name: 'dem-force-spectrum', title: 'Maximum normal force distribution per class', xLabel: 'normal force (N)', yLabel: 'stressings per bin',
      logX: true, series: spectrum(arrays, 'dem/spectra/normal_force', names), note: `outside the bins: ${outside('normal_force_outside')}` });
  }
}
