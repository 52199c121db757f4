// Charts with uPlot. Each chart is registered in window.millkinPlots[name] with its uPlot instance, so
// what was drawn (uplot.data, uplot.series) can be read back from the page (tests/web/web_page.test.mjs).
import uPlot from '../vendor/uPlot.esm.js';

window.millkinPlots = window.millkinPlots || {};
const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#7f7f7f',
  '#bcbd22', '#17becf', '#393b79', '#637939', '#8c6d31', '#843c39', '#7b4173', '#3182bd'];
export const color = (k) => palette[k % palette.length];

// uPlot draws every series over one x array: the union of the series' x, each series null elsewhere.
function unionData(series) {
  const xs = [...new Set(series.flatMap((s) => s.x))].filter((v) => v !== null && Number.isFinite(v)).sort((a, b) => a - b);
  const at = new Map(xs.map((v, k) => [v, k]));
  const column = (s, field) => {
    const col = new Array(xs.length).fill(null);
    s.x.forEach((x, k) => { if (at.has(x)) col[at.get(x)] = s[field][k] ?? null; });
    return col;
  };
  return { xs, ys: series.map((s) => column(s, 'y')), ses: series.map((s) => (s.se ? column(s, 'se') : null)) };
}

// ± SE bars of the series that carry `se`, drawn after the series.
function errorBars(ses, strokes) {
  return {
    hooks: {
      draw: (u) => {
        const { ctx } = u;
        ctx.save();
        ctx.lineWidth = Math.max(1, devicePixelRatio);
        u.series.forEach((s, i) => {
          const se = ses[i - 1];
          if (i === 0 || !se || !s.show) return;
          ctx.strokeStyle = strokes[i - 1];
          u.data[i].forEach((y, k) => {
            if (y === null || se[k] === null) return;
            const x = u.valToPos(u.data[0][k], 'x', true);
            const top = u.valToPos(y + se[k], s.scale, true), bottom = u.valToPos(y - se[k], s.scale, true);
            const w = 4 * devicePixelRatio;
            ctx.beginPath();
            ctx.moveTo(x, top); ctx.lineTo(x, bottom);
            ctx.moveTo(x - w, top); ctx.lineTo(x + w, top);
            ctx.moveTo(x - w, bottom); ctx.lineTo(x + w, bottom);
            ctx.stroke();
          });
        });
        ctx.restore();
      },
    },
  };
}

// Tick labels with enough digits for small energies (1e-4 J) and no float noise.
function ticks(u, splits) {
  return splits.map((v) => {
    if (v === null) return '';
    if (v !== 0 && (Math.abs(v) < 1e-2 || Math.abs(v) >= 1e5)) return v.toExponential(1);
    return String(Number(v.toPrecision(4)));
  });
}

// spec: { name, title, note, xLabel, yLabel, y2Label, logX, logY, categories (x labels for 0..n-1),
//   series: [{ label, x: [..], y: [..], se?: [..], style: 'line' | 'points' | 'dash' | 'bars', color, y2 }] }
export function plot(parent, spec) {
  const box = document.createElement('div');
  box.className = 'chart';
  box.dataset.plot = spec.name;
  box.innerHTML = '<h3></h3>';
  box.querySelector('h3').textContent = spec.title;
  parent.appendChild(box);

  const { xs, ys, ses } = unionData(spec.series);
  const series = [{ label: spec.xLabel }];
  spec.series.forEach((s, k) => {
    const stroke = s.color || color(k);
    const entry = { label: s.label, stroke, width: 1.5, scale: s.y2 ? 'y2' : 'y', spanGaps: true };
    if (s.style === 'points') Object.assign(entry, { paths: () => null, points: { show: true, size: 7, fill: stroke } });
    if (s.style === 'dash') entry.dash = [6, 4];
    if (s.style === 'bars') Object.assign(entry, { paths: uPlot.paths.bars({ size: [0.6, 60] }), fill: stroke + '99', points: { show: false } });
    series.push(entry);
  });
  const axes = [{ label: spec.xLabel, values: ticks }, { label: spec.yLabel, scale: 'y', values: ticks, size: 60 }];
  const scales = { x: { time: false, distr: spec.logX ? 3 : 1 }, y: { distr: spec.logY ? 3 : 1 } };
  if (spec.categories) {
    scales.x.range = () => [-0.5, spec.categories.length - 0.5];
    axes[0].values = (u, splits) => splits.map((v) => (Number.isInteger(v) ? spec.categories[v] ?? '' : ''));
    axes[0].splits = () => spec.categories.map((_, k) => k);
  }
  if (spec.series.some((s) => s.y2)) {
    scales.y2 = {};
    axes.push({ label: spec.y2Label, scale: 'y2', side: 1, grid: { show: false }, values: ticks, size: 60 });
  }
  const u = new uPlot({ width: spec.width || 560, height: spec.height || 320, series, axes, scales,
    plugins: [errorBars(ses, spec.series.map((s, k) => s.color || color(k)))], legend: { live: false } }, [xs, ...ys], box);
  if (spec.note) {
    const p = document.createElement('p');
    p.className = 'note';
    p.textContent = spec.note;
    box.appendChild(p);
  }
  window.millkinPlots[spec.name] = { title: spec.title, uplot: u, series: spec.series };
  return u;
}

// Clears the registry when a view is left, so a test never reads a chart of another job.
export function clearPlots() { window.millkinPlots = {}; }

export const mm = (m) => (m === null || m === undefined ? null : m * 1e3);
