// A study job: F (and ln F) vs fines fraction of each binary sweep with ± SE bars and the fitted form,
// mixture predictions against DEM, the collision analyses (with each bed's energy spectra and normal-force
// distributions per class), and the PBM comparison.
import { plot, color, mm } from './charts.js';
import { resultArrays } from './hdf5.js';
import { api } from './api.js';
import { fittedF, formsOfSchema, selectedFit } from './fit_forms.js';
import { el, fmt } from './util.js';

// Binary beds grouped by their (coarse, fine) class pair; the fines fraction is the fine class's mass.
export function binarySweeps(beds) {
  const sweeps = new Map();
  for (const b of beds.filter((b) => b.family === 'binary')) {
    const present = b.mass_fractions.map((m, k) => (m > 0 ? k : -1)).filter((k) => k >= 0);
    const [coarse, fine] = present;
    const key = `${coarse}-${fine}`;
    if (!sweeps.has(key)) sweeps.set(key, { coarse, fine, beds: [] });
    sweeps.get(key).beds.push(b);
  }
  for (const s of sweeps.values()) s.beds.sort((a, b) => a.mass_fractions[s.fine] - b.mass_fractions[s.fine]);
  return [...sweeps.values()];
}

const curveGrid = (points) => [...new Set([...Array.from({ length: 99 }, (_, k) => (k + 1) / 100), ...points])].sort((a, b) => a - b);

function sweepCharts(charts, s, sweep, fit) {
  const x = s.classes;
  const d = (k) => `${(x[k] * 1e3).toPrecision(3)} mm`;
  const fines = sweep.beds.map((b) => b.mass_fractions[sweep.fine]);
  const tag = `${sweep.coarse}-${sweep.fine}`;
  for (const log of [false, true]) {
    const field = log ? 'ln_F' : 'F';
    const series = [];
    [['coarse', sweep.coarse, 0], ['fine', sweep.fine, 1]].forEach(([name, cls, k]) => {
      series.push({ label: `${field} ${name} (${d(cls)}), DEM`, x: fines, y: sweep.beds.map((b) => b[field][cls]?.mean ?? null),
        se: sweep.beds.map((b) => b[field][cls]?.se ?? null), style: 'points', color: color(k) });
    });
    if (fit && fit.described) {
      const grid = curveGrid(fines);
      [['coarse', sweep.coarse, 0], ['fine', sweep.fine, 1]].forEach(([name, cls, k]) => {
        const y = grid.map((f) => {
          const m = x.map(() => 0);
          m[sweep.coarse] = 1 - f;
          m[sweep.fine] = f;
          const F = fittedF(fit.described, fit.parameters, x, m, cls);
          return log ? Math.log(F) : F;
        });
        series.push({ label: `${field} ${name}, fitted ${fit.form}`, x: grid, y, color: color(k) });
      });
    }
    plot(charts, { name: `study-${log ? 'lnF' : 'F'}-${tag}`, title: `${log ? 'ln F' : 'F'} vs fines fraction, binary ${d(sweep.coarse)} + ${d(sweep.fine)}`,
      xLabel: 'fines mass fraction', yLabel: log ? 'ln F' : 'F', series,
      note: `points: DEM, mean ± SE (per-packing means); lines: the fitted ${fit ? fit.form : '(no fit)'}${fit && !fit.described ? ' (not drawn: GET /processes/pbm gave no x-millkin-F for it)' : ''}` });
  }
}

// A class's spectrum as points at the bins' geometric centres, mean ± SE per impact, from its first to its
// last occupied bin (empty bins in between drawn at 0); none for a class the bed does not hold.
export function spectrumPoints(edges, cell) {
  if (!cell) return null;
  const occupied = cell.counts_per_impact.map((n, k) => (n > 0 ? k : -1)).filter((k) => k >= 0);
  if (!occupied.length) return { x: [], y: [], se: [] };
  const keep = [];
  for (let k = occupied[0]; k <= occupied.at(-1); ++k) keep.push(k);
  return { x: keep.map((k) => Math.sqrt(edges[k] * edges[k + 1])), y: keep.map((k) => cell.counts_per_impact[k]),
    se: keep.map((k) => cell.se[k]) };
}

// Per bed: the energy spectrum and the normal-force distribution of each class (method.md §3.4), log x.
function spectraCharts(body, s) {
  const box = el('div', { id: 'study-spectra' });
  const e = s.spectra.impact_energy, f = s.spectra.normal_force;
  body.append(el('h3', {}, 'Energy spectra and normal-force distributions per bed'),
    el('p', { class: 'note' }, `${e.quantity}; ${s.spectra.counts}. Every contact counts, each of its particles once.`), box);
  const outside = (cells) => cells.map((c, k) => (c ? `${(s.classes[k] * 1e3).toPrecision(3)} mm: ${fmt(c.below.mean, 3)} below, ${fmt(c.above.mean, 3)} above` : null))
    .filter(Boolean).join('; ');
  const meanW = (cells) => cells.map((c, k) => (c ? `${(s.classes[k] * 1e3).toPrecision(3)} mm ${fmt(c.mean_J_per_kg, 3)} J/kg` : null)).filter(Boolean).join(', ');
  s.beds.forEach((bed, b) => {
    const row = el('div', { class: 'charts' });  // one bed per row: its energy and force charts side by side
    box.append(row);
    for (const [kind, spectrum, field, xLabel] of [['energy', e, 'impact_energy_spectrum', `W (${e.units})`],
      ['force', f, 'normal_force_distribution', `maximum normal force (${f.units})`]]) {
      const cells = bed.analysis[field];
      const series = [];
      cells.forEach((cell, c) => {
        const pts = spectrumPoints(spectrum.edges, cell);
        if (pts) series.push({ label: `${(s.classes[c] * 1e3).toPrecision(3)} mm`, ...pts, style: 'line', color: color(c) });
      });
      plot(row, { name: `study-${kind}-spectrum-${b}`, title: `${bed.name}: ${kind === 'energy' ? 'mass-specific impact energy' : 'normal force'} per class`,
        xLabel, yLabel: 'stressings per impact per bin', logX: true, width: 440, height: 260, series,
        note: `mean ± SE over ${bed.packings} packings (${bed.impacts} impacts); outside the bins per impact: ${outside(cells)}${kind === 'energy' ? `; mean W: ${meanW(cells)}` : ''}` });
    }
  });
}

function bedTable(s) {
  const head = el('tr', {}, el('th', {}, 'bed'), el('th', {}, 'impacts / packings'), s.classes.map((x) => el('th', {}, `F ${(x * 1e3).toPrecision(3)} mm`)),
    el('th', {}, 'Σ E_c per impact (J)'), el('th', {}, 'particles / ball / plate'));
  const rows = s.beds.map((b) => {
    const eb = b.energy_balance;
    const a = eb.attributed_energy_J;
    return el('tr', {}, el('td', {}, b.name), el('td', { class: 'num' }, `${b.impacts} / ${b.packings}`),
      b.F.map((f) => el('td', { class: 'num' }, f ? `${fmt(f.mean, 3)} ± ${fmt(f.se, 2)}` : '—')),
      el('td', { class: 'num' }, fmt(eb.collision_energy_J)),
      el('td', { class: 'num' }, [a.particles, a.ball, a.plate].map((v) => fmt(v / eb.collision_energy_J, 3)).join(' / ')));
  });
  return el('table', { id: 'study-beds' }, el('thead', {}, head), el('tbody', {}, rows));
}

export async function studyView(body, job, results) {
  const s = results.summary;
  // The F forms as the pbm schema describes them; without them the fitted curves are left out.
  const forms = s.fit && s.fit.forms ? await api.process('pbm').then((p) => formsOfSchema(p.inputs), () => ({})) : {};
  const fit = selectedFit(s.fit, forms);
  const charts = el('div', { class: 'charts' });
  body.append(el('h3', {}, 'Beds'), bedTable(s),
    el('p', {}, fit ? `fit: ${fit.form}, ${Object.entries(fit.parameters).map(([k, v]) => `${k} = ${fmt(v)}`).join(', ')}, RMSE ${fmt(fit.rmse, 3)} (${s.fit.selected_by})` : 'no fit'),
    charts);
  for (const sweep of binarySweeps(s.beds)) sweepCharts(charts, s, sweep, fit);

  const points = (s.prediction && s.prediction.points) || [];
  if (points.length) {
    const lo = Math.min(...points.map((p) => Math.min(p.F_model, p.F_dem - p.se_dem)));
    const hi = Math.max(...points.map((p) => Math.max(p.F_model, p.F_dem + p.se_dem)));
    plot(charts, { name: 'study-mixtures', title: 'Mixture beds: DEM against the fitted form', xLabel: 'F predicted by the fit', yLabel: 'F from DEM',
      series: [{ label: 'DEM ± SE', x: points.map((p) => p.F_model), y: points.map((p) => p.F_dem), se: points.map((p) => p.se_dem), style: 'points' },
        { label: 'y = x', x: [lo, hi], y: [lo, hi], style: 'dash', color: '#777' }],
      note: `${points.map((p) => `${p.bed} class ${p.class}`).join('; ')}; RMSE ${fmt(s.prediction.rmse, 3)}, within 2 SE ${fmt(100 * s.prediction.within_2se, 3)} %` });
  } else {
    charts.append(el('p', { class: 'note' }, 'no ternary or polydisperse bed in this study: no mixture predictions'));
  }

  // Collision analyses (method.md §3.4), as far as the study summary carries them: per-impact means.
  const beds = s.beds.map((b) => b.name);
  const kinds = [...new Set(s.beds.flatMap((b) => Object.keys(b.analysis.collisions_per_impact)))];
  plot(charts, { name: 'study-collisions', title: 'Collisions per impact by kind', xLabel: 'bed', yLabel: 'collisions per impact', logY: true,
    categories: beds, width: 820,
    series: kinds.map((k) => ({ label: k, x: beds.map((_, i) => i), y: s.beds.map((b) => b.analysis.collisions_per_impact[k] ?? null), style: 'points' })) });
  const perClass = (field, title, unit, name) => plot(charts, { name, title, xLabel: 'bed', yLabel: unit, categories: beds, width: 820,
    series: s.classes.map((x, c) => ({ label: `${(x * 1e3).toPrecision(3)} mm`, x: beds.map((_, i) => i),
      y: s.beds.map((b) => b.analysis[field][c]?.mean ?? null), se: s.beds.map((b) => b.analysis[field][c]?.se ?? null), style: 'points' })) });
  perClass('specific_energy_J_per_kg', 'Mass-specific collision energy per class (mean per impact ± SE)', 'J/kg', 'study-specific-energy');
  perClass('energy_rate_W', 'Energy rate per class (± SE)', 'W', 'study-energy-rate');
  const dissipation = [...new Set(s.beds.flatMap((b) => Object.keys(b.analysis.dissipated_per_impact_J)))];
  plot(charts, { name: 'study-dissipated', title: 'Energy dissipated per impact by contact kind', xLabel: 'bed', yLabel: 'J', categories: beds, width: 820,
    series: dissipation.map((k) => ({ label: k, x: beds.map((_, i) => i), y: s.beds.map((b) => b.analysis.dissipated_per_impact_J[k] ?? null), style: 'points' })) });
  if (s.spectra) spectraCharts(body, s);

  // The PBM with the fitted F against LTINV (and F bounded to the DEM's range).
  if (s.pbm) {
    const models = ['ltinv', 'nonlinear', 'bounded'].filter((m) => s.pbm[m]);
    plot(charts, { name: 'study-pbm-x', title: 'PBM: x50 and x90 vs time, LTINV against the fitted F', xLabel: 'time', yLabel: 'size (mm)',
      series: models.flatMap((m, k) => ['x50', 'x90'].map((q) => ({ label: `${q} ${m}`, x: s.pbm.times, y: s.pbm[m][q].map(mm), color: color(k), style: q === 'x90' ? 'dash' : 'line' }))),
      note: s.pbm.bounded ? `bounded: F clipped to [${s.pbm.bounded.bounds.map((v) => fmt(v, 3)).join(', ')}]` : '' });
    const arrays = await resultArrays(job.jobID);
    if (arrays.has('pbm/nonlinear_mass_fraction')) {
      const sizes = arrays.get('pbm/sizes').values;
      const times = arrays.get('pbm/times').values;
      const order = sizes.map((_, i) => i).sort((a, b) => sizes[a] - sizes[b]);
      const series = [];
      [['nonlinear', 'line'], ['ltinv', 'dash']].forEach(([m, style]) => {
        arrays.rows(`pbm/${m}_mass_fraction`).forEach((row, k) => {
          // mass in the classes of size ≤ x_i: the class's own mass and every finer one
          const below = sizes.map((_, i) => row.slice(i).reduce((a, b) => a + b, 0));
          series.push({ label: `${m} t=${times[k]}`, x: order.map((i) => mm(sizes[i])), y: order.map((i) => below[i]), style, color: color(k) });
        });
      });
      plot(charts, { name: 'study-pbm-psd', title: 'PBM: cumulative mass vs size, every output time', xLabel: 'representative size x_i (mm)',
        yLabel: 'mass in classes ≤ x_i', logX: true, width: 640, height: 360, series, note: 'solid: non-linear with the fitted F; dashed: LTINV' });
    }
  }
}
