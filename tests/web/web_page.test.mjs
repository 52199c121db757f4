// The browser page in Debian's chromium (playwright-core drives it; no browser download). Starts the real
// millkin-server with a token on a free port, then through the page: the jobs list, submitting the example
// pbm and a tiny study (and the small dem-impact), a validation error at its pointer, cancel. Every chart is
// read back from the page (the uPlot instance's data) and compared with the job's numbers fetched apart
// from the page: the JSON results over HTTP, the HDF5 arrays with h5dump (the HDF5 C library).
// Screenshots of each view go to --screenshots. Exit 0 only when every check passed.
//   node web_page.test.mjs --server BIN --chromium /usr/bin/chromium --h5dump BIN --examples DIR --screenshots DIR
import { chromium } from 'playwright-core';
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { randomBytes } from 'node:crypto';
import net from 'node:net';

const arg = (name) => {
  const k = process.argv.indexOf(`--${name}`);
  if (k < 0 || !process.argv[k + 1]) throw new Error(`missing --${name}`);
  return process.argv[k + 1];
};
const serverBin = arg('server'), chromiumBin = arg('chromium'), h5dumpBin = arg('h5dump');
const examples = arg('examples'), shots = arg('screenshots');
mkdirSync(shots, { recursive: true });

const started = Date.now();
const elapsed = () => `${((Date.now() - started) / 1000).toFixed(1)} s`;
let passed = 0, failed = 0;
function check(cond, what) {
  if (cond) { ++passed; console.log(`ok   ${what} [${elapsed()}]`); } else { ++failed; console.log(`FAIL ${what} [${elapsed()}]`); }
  return cond;
}
const close = (a, b, rel = 1e-12) => a === b || (Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b), 1e-300));
// Two lists of [x, y] points, equal to `rel`.
function samePoints(got, want, rel = 1e-12) {
  if (!got || got.length !== want.length) return false;
  return got.every(([x, y], k) => close(x, want[k][0], rel) && close(y, want[k][1], rel));
}
const pairs = (xs, ys) => xs.map((x, k) => [x, ys[k]]).filter(([x, y]) => x !== null && y !== null && y !== undefined).sort((a, b) => a[0] - b[0]);

// ---- the server ------------------------------------------------------------------------------------
const dataDir = mkdtempSync(join(tmpdir(), 'millkin-web-test-'));
const TOKEN = `web-test-${randomBytes(8).toString('hex')}`;
const server = spawn(serverBin, ['--port', '0', '--data-dir', dataDir, '--token', TOKEN, '--workers', '2'],
  { stdio: ['ignore', 'pipe', 'inherit'] });
const base = await new Promise((resolve, reject) => {
  let out = '';
  server.stdout.on('data', (d) => {
    out += d;
    const m = out.match(/listening on (http:\/\/127\.0\.0\.1:\d+)/);
    if (m) resolve(m[1]);
  });
  server.on('exit', (code) => reject(new Error(`millkin-server exited (${code}) before listening: ${out}`)));
  setTimeout(() => reject(new Error(`millkin-server did not start in 20 s: ${out}`)), 20000);
});
console.log(`server ${base} (data ${dataDir}) after ${elapsed()}`);

const api = async (path, init = {}) => {
  const res = await fetch(base + path, init);
  const type = res.headers.get('content-type') || '';
  return { status: res.status, body: type.includes('json') ? await res.json() : await res.arrayBuffer() };
};
const authed = (method, body) => ({ method, body, headers: { Authorization: `Bearer ${TOKEN}`, 'Content-Type': 'application/json' } });
async function waitJob(id, done, seconds) {
  const deadline = Date.now() + seconds * 1000;
  for (;;) {
    const { body } = await api(`/jobs/${id}`);
    if (done(body)) return body;
    if (Date.now() > deadline) throw new Error(`job ${id} not done in ${seconds} s: ${JSON.stringify(body)}`);
    await new Promise((r) => setTimeout(r, 250));
  }
}
const finished = (j) => ['successful', 'failed', 'dismissed'].includes(j.status);

// The job's HDF5 file through the API, each array read by h5dump (not by the page's reader).
async function h5(id) {
  const { status, body } = await api(`/jobs/${id}/results.h5`);
  if (status !== 200) throw new Error(`results.h5 of ${id}: ${status}`);
  const file = join(dataDir, `check-${id}.h5`);
  writeFileSync(file, Buffer.from(body));
  return (name) => {
    const out = join(dataDir, 'h5dump.txt');
    execFileSync(h5dumpBin, ['-d', `/${name}`, '-y', '-m', '%.17g', '-o', out, file], { stdio: ['ignore', 'ignore', 'inherit'] });
    return readFileSync(out, 'utf8').split(/[\s,]+/).filter(Boolean).map(Number);
  };
}
const rowsOf = (values, cols) => Array.from({ length: values.length / cols }, (_, r) => values.slice(r * cols, (r + 1) * cols));

// A raw request (no client to normalise the path), for the traversal check on the real server.
function rawGet(target) {
  return new Promise((resolve) => {
    const { port } = new URL(base);
    const sock = net.connect(Number(port), '127.0.0.1', () => sock.write(`GET ${target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n`));
    let out = '';
    sock.on('data', (d) => { out += d; });
    sock.on('end', () => resolve(out));
    sock.on('error', () => resolve(out));
  });
}

// ---- the browser -----------------------------------------------------------------------------------
// However this script ends, the server goes with it; and it never runs past its own deadline.
process.on('exit', () => server.kill('SIGKILL'));
const watchdog = setTimeout(() => { console.log('FAIL the test ran past 500 s'); process.exit(1); }, 500000);
const profile = mkdtempSync(join(tmpdir(), 'millkin-web-chromium-'));  // a fresh --user-data-dir
let context = null, page = null;
const consoleErrors = [];

// What a chart drew: its uPlot series as [x, y] points, the canvas size and how many pixels are inked.
async function drawn(name) {
  return page.evaluate((name) => {
    const p = window.millkinPlots && window.millkinPlots[name];
    if (!p) return null;
    const u = p.uplot;
    const canvas = u.root.querySelector('canvas');
    const px = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    let inked = 0;
    for (let k = 3; k < px.length; k += 4) if (px[k] > 0) ++inked;
    return {
      width: canvas.width, height: canvas.height, inked,
      series: u.series.slice(1).map((s, i) => ({
        label: s.label,
        points: u.data[0].map((x, k) => [x, u.data[i + 1][k]]).filter(([, y]) => y !== null && y !== undefined),
      })),
      spec: p.series.map((s) => ({ label: s.label, x: s.x, y: s.y, se: s.se || null })),
    };
  }, name);
}
const seriesByLabel = (plot, label) => plot && plot.series.find((s) => s.label === label);
async function chartDrawn(name) {
  const p = await drawn(name);
  check(p && p.width > 100 && p.height > 100 && p.inked > 1000, `${name}: a chart was drawn (${p ? `${p.width}x${p.height}, ${p.inked} inked pixels` : 'none'})`);
  return p;
}
async function openJob(id) {
  await page.goto(`${base}/ui/#/job/${id}`);
  await page.waitForSelector('#job-body[data-rendered="true"]', { timeout: 120000 });
}
async function submitThroughPage(process, specText) {
  await page.goto(`${base}/ui/#/submit?process=${process}`);
  await page.waitForFunction(() => document.querySelector('#spec') && document.querySelector('#spec').value.length > 2);
  if (specText !== undefined) await page.fill('#spec', specText);
  await page.click('#submit');
  await page.waitForFunction(() => location.hash.startsWith('#/job/') || document.querySelector('#errors .problem'), null, { timeout: 20000 });
  const hash = await page.evaluate(() => location.hash);
  return hash.startsWith('#/job/') ? hash.slice('#/job/'.length) : null;
}

try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumBin,
    headless: true,
    viewport: { width: 1400, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  page = context.pages()[0] || await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  // ---- static serving on the real server ----
  const index = await fetch(`${base}/ui/`);
  check(index.status === 200 && (index.headers.get('content-type') || '').startsWith('text/html'), 'GET /ui/ serves the page');
  for (const t of ['/ui/../api/openapi.yaml', '/ui/%2e%2e/%2e%2e/etc/passwd', '/ui/..%2f..%2fjobs.sqlite', '/ui/npm/package.json']) {
    const r = await rawGet(t);
    check(!r.startsWith('HTTP/1.1 200') && !r.includes('root:') && !r.includes('openapi:'), `${t} is not served (${r.split('\r\n')[0]})`);
  }

  // ---- jobs list, and the token ----
  await page.goto(`${base}/ui/`);
  await page.waitForSelector('#jobs');
  check(await page.textContent('#token-state') === 'no token (reads only)', 'no token at first');
  const refused = await submitThroughPage('pbm');
  check(refused === null && /Unauthorized/.test(await page.textContent('#errors')), `without the token the submit is refused and the page says so: "${(await page.textContent('#errors')).slice(0, 90)}"`);
  await page.fill('#token', TOKEN);
  await page.click('#token-form button');
  check(await page.evaluate(() => sessionStorage.getItem('millkin.token')) === TOKEN, 'the token is kept in sessionStorage');

  // ---- the example pbm, from the submit view's example ----
  await page.goto(`${base}/ui/#/submit?process=pbm`);
  await page.waitForFunction(() => document.querySelector('#spec').value.length > 2);
  const exampleText = readFileSync(join(examples, 'pbm-nonlinear.json'), 'utf8');
  check(JSON.stringify(JSON.parse(await page.inputValue('#spec'))) === JSON.stringify(JSON.parse(exampleText)), 'the pbm editor starts from examples/pbm-nonlinear.json');
  await page.screenshot({ path: join(shots, 'submit.png'), fullPage: true });
  const pbmId = await submitThroughPage('pbm');
  check(pbmId !== null, `the example pbm was submitted through the page (job ${pbmId})`);

  // ---- submit the tiny study and the small dem-impact now: they run while the pbm is checked ----
  const studyText = readFileSync('study-tiny.json', 'utf8');
  const studyId = await submitThroughPage('study', studyText);
  check(studyId !== null, `the tiny study was submitted through the page (job ${studyId})`);
  const demId = await submitThroughPage('dem-impact');
  check(demId !== null, `the example dem-impact was submitted through the page (job ${demId})`);
  // A third job waits behind them (2 workers): cancelled from the jobs list below.
  const waitingSpec = JSON.parse(studyText);
  waitingSpec.dem.seed = 99;
  const waitingId = await submitThroughPage('study', JSON.stringify(waitingSpec, null, 2));

  // ---- cancel from the jobs list, live progress ----
  await page.goto(`${base}/ui/#/jobs`);
  await page.waitForSelector(`tr[data-job="${waitingId}"]`);
  const before = (await api(`/jobs/${waitingId}`)).body.status;
  await page.click(`tr[data-job="${waitingId}"] button.cancel`);
  const cancelled = await waitJob(waitingId, finished, 30);
  check(cancelled.status === 'dismissed', `cancel from the jobs list: job ${waitingId} was ${before}, is ${cancelled.status}`);
  await page.waitForSelector(`tr[data-job="${waitingId}"][data-status="dismissed"]`, { timeout: 5000 });
  check(true, 'the jobs list shows the cancelled job as dismissed');
  // Live progress: while the study runs, the row's bar shows what GET /jobs/{id} says.
  const seen = [];
  for (let k = 0; k < 240; ++k) {
    const shown = await page.evaluate((id) => {
      const row = document.querySelector(`tr[data-job="${id}"]`);
      return row ? { status: row.dataset.status, progress: Number(row.querySelector('progress').value) } : null;
    }, studyId);
    const now = (await api(`/jobs/${studyId}`)).body;
    if (shown) seen.push(`${shown.status} ${shown.progress}`);
    if (shown && shown.status === 'running' && now.status === 'running' && shown.progress > 0 && Math.abs(shown.progress - now.progress) <= 10) break;
    if (finished(now)) break;
    await page.waitForTimeout(250);
  }
  const last = seen.at(-1) || '';
  check(/^running [1-9]/.test(last), `the jobs list shows the study running with its progress (seen: ${[...new Set(seen)].join(', ')})`);
  await page.screenshot({ path: join(shots, 'jobs.png'), fullPage: true });

  await openJob(pbmId);
  const pbm = (await api(`/jobs/${pbmId}/results`)).body.summary;
  const pbmH5 = await h5(pbmId);
  const times = pbmH5('pbm/times'), upper = pbmH5('pbm/upper_sizes'), reps = pbmH5('pbm/representative_sizes');
  const passing = rowsOf(pbmH5('pbm/cumulative_passing'), upper.length);
  const F = rowsOf(pbmH5('pbm/effectiveness_factor'), upper.length);
  let p = await chartDrawn('pbm-passing');
  check(times.every((t, k) => samePoints(seriesByLabel(p, `non-linear t=${t}`)?.points, pairs(upper.map((u) => u * 1e3), passing[k]))),
    `pbm-passing: one curve per output time (${times.length}), each equal to the job's pbm/cumulative_passing row at pbm/upper_sizes`);
  check(samePoints(seriesByLabel(p, `non-linear t=${times.at(-1)}`).points, pairs(pbm.final.upper_size.map((u) => u * 1e3), pbm.final.passing)),
    'pbm-passing: the last curve equals the JSON summary\'s final passing');
  p = await chartDrawn('pbm-x');
  check(['x10', 'x50', 'x90'].every((q) => samePoints(seriesByLabel(p, q).points, pairs(pbm.times, pbm[q].map((v) => (v === null ? null : v * 1e3))))),
    'pbm-x: x10, x50, x90 vs time equal the JSON summary');
  p = await chartDrawn('pbm-F');
  check(reps.every((x, i) => samePoints(p.series[i].points, pairs(times, F.map((row) => row[i])))) && p.series.length === reps.length,
    `pbm-F: F_i(t) of every class (${reps.length}) equals pbm/effectiveness_factor`);
  check(F.at(-1).every((f, i) => close(f, pbm.final.F[i])), 'pbm/effectiveness_factor\'s last row equals the JSON summary\'s final F');
  await page.click('#run-ltinv');
  await page.waitForSelector('#ltinv[data-job]', { timeout: 60000 });
  await page.waitForFunction(() => window.millkinPlots['pbm-x50-ltinv']);
  const twinId = await page.getAttribute('#ltinv', 'data-job');
  const twin = (await api(`/jobs/${twinId}/results`)).body.summary;
  const twinH5 = await h5(twinId);
  const twinPassing = rowsOf(twinH5('pbm/cumulative_passing'), upper.length);
  check(twin.model.linear === true && twin.solver.method.startsWith('exact'), `the LTINV twin job ${twinId} is linear (${twin.solver.method})`);
  p = await chartDrawn('pbm-passing');
  check(times.every((t, k) => samePoints(seriesByLabel(p, `LTINV t=${t}`)?.points, pairs(upper.map((u) => u * 1e3), twinPassing[k]))),
    'pbm-passing: the dashed LTINV curves equal the twin job\'s pbm/cumulative_passing');
  p = await chartDrawn('pbm-x50-ltinv');
  check(samePoints(seriesByLabel(p, 'LTINV').points, pairs(twin.times, twin.x50.map((v) => (v === null ? null : v * 1e3)))), 'pbm-x50-ltinv: LTINV x50 equals the twin\'s JSON');
  await page.screenshot({ path: join(shots, 'pbm-job.png'), fullPage: true });

  // ---- a validation error at its pointer ----
  const bad = JSON.parse(exampleText);
  bad.grid.ratio = 0.9;
  const badText = JSON.stringify(bad, null, 2);
  check(await submitThroughPage('pbm', badText) === null, 'a pbm with grid.ratio 0.9 is refused');
  const shown = await page.$$eval('#errors li.field-error', (lis) => lis.map((li) => ({ pointer: li.dataset.pointer, text: li.textContent })));
  const direct = await api('/processes/pbm/execution', authed('POST', badText));
  check(direct.status === 400 && JSON.stringify(shown.map((e) => e.pointer)) === JSON.stringify(direct.body.errors.map((e) => e.pointer)),
    `the page lists the server's errors at their pointers: ${JSON.stringify(shown)}`);
  check(shown.some((e) => e.pointer === '/grid/ratio' && e.text.includes(direct.body.errors.find((d) => d.pointer === '/grid/ratio').reason)), 'the /grid/ratio error is shown with the server\'s reason');
  const { selected, visible } = await page.evaluate(() => {
    const t = document.querySelector('#spec');
    const line = t.value.slice(0, t.selectionStart).split('\n').length - 1;
    const y = line * (parseFloat(getComputedStyle(t).lineHeight) || 15);
    return { selected: t.value.slice(t.selectionStart, t.selectionEnd), visible: y >= t.scrollTop && y < t.scrollTop + t.clientHeight };
  });
  check(selected === '"ratio"' && visible, `the editor selects the field at the pointer, in view (${selected}, visible ${visible})`);
  await page.screenshot({ path: join(shots, 'validation-error.png'), fullPage: true });

  // ---- the dem-impact job ----
  const demJob = await waitJob(demId, finished, 300);
  check(demJob.status === 'successful', `dem-impact job ${demId}: ${demJob.status} ${demJob.message}`);
  await openJob(demId);
  const dem = (await api(`/jobs/${demId}/results`)).body.summary;
  p = await chartDrawn('dem-history');
  const tms = dem.history.t.map((t) => t * 1e3);
  check(samePoints(seriesByLabel(p, 'ball height (mm)').points, pairs(tms, dem.history.ball_z.map((z) => z * 1e3))) &&
        samePoints(seriesByLabel(p, 'bed KE (J)').points, pairs(tms, dem.history.ke)), `dem-history: ball height and bed KE (${tms.length} samples) equal the JSON history`);
  p = await chartDrawn('dem-energy-balance');
  const eb = dem.energy_balance;
  check(samePoints(p.series[0].points, [eb.collision_energy_J, ...Object.values(eb.attributed_energy_J)].map((v, k) => [k, v])), 'dem-energy-balance: Σ E_c and its shares equal the JSON energy balance');
  const demH5 = await h5(demId);
  const edges = demH5('dem/spectra/impact_energy_edges'), counts = demH5('dem/spectra/impact_energy');
  const centres = edges.slice(1).map((e, k) => Math.sqrt(e * edges[k]));
  p = await chartDrawn('dem-energy-spectrum');
  check(samePoints(p.series[0].points, pairs(centres, counts.slice(0, centres.length)).filter(([, n]) => n > 0)) && counts.reduce((a, b) => a + b, 0) > 0,
    'dem-energy-spectrum: counts per bin equal dem/spectra/impact_energy');
  await chartDrawn('dem-force-spectrum');
  await page.screenshot({ path: join(shots, 'dem-impact-job.png'), fullPage: true });

  // ---- the tiny study ----
  const studyJob = await waitJob(studyId, finished, 400);
  check(studyJob.status === 'successful', `study job ${studyId}: ${studyJob.status} ${studyJob.message}`);
  await openJob(studyId);
  const study = (await api(`/jobs/${studyId}/results`)).body.summary;
  const binary = study.beds.filter((b) => b.family === 'binary');
  const fines = binary.map((b) => b.mass_fractions[1]);
  for (const field of ['F', 'lnF']) {
    const key = field === 'F' ? 'F' : 'ln_F';
    p = await chartDrawn(`study-${field}-0-1`);
    for (const [name, cls] of [['coarse', 0], ['fine', 1]]) {
      const s = p.spec.find((q) => q.label.startsWith(`${key} ${name} (`));
      const points = seriesByLabel(p, s.label).points;
      check(samePoints(points, pairs(fines, binary.map((b) => b[key][cls].mean))) && s.se.every((v, k) => close(v, binary[k][key][cls].se)),
        `study-${field}: ${key} ${name} ± SE at fines ${fines.join(', ')} equal the job's beds`);
    }
    // The fitted curve, read at the DEM's fines fractions, reproduces the job's own fit residuals.
    if (field === 'F') {
      const residuals = [];
      for (const [name, cls] of [['coarse', 0], ['fine', 1]]) {
        const curve = seriesByLabel(p, `F ${name}, fitted ${study.fit.form}`).points;
        binary.forEach((b, k) => residuals.push(curve.find(([x]) => x === fines[k])[1] - b.F[cls].mean));
      }
      const rmse = Math.sqrt(residuals.reduce((a, r) => a + r * r, 0) / residuals.length);
      check(close(rmse, study.fit.rmse, 1e-6), `study-F: the fitted curve at the DEM points gives the job's fit RMSE (${rmse} against ${study.fit.rmse})`);
    }
  }
  p = await chartDrawn('study-mixtures');
  check(samePoints(seriesByLabel(p, 'DEM ± SE').points, pairs(study.prediction.points.map((q) => q.F_model), study.prediction.points.map((q) => q.F_dem))) && study.prediction.points.length > 0,
    `study-mixtures: ${study.prediction.points.length} mixture predictions against DEM equal the job's prediction points`);
  p = await chartDrawn('study-collisions');
  const kinds = [...new Set(study.beds.flatMap((b) => Object.keys(b.analysis.collisions_per_impact)))];
  check(kinds.every((k) => samePoints(seriesByLabel(p, k).points, pairs(study.beds.map((_, i) => i), study.beds.map((b) => b.analysis.collisions_per_impact[k] ?? null)))),
    `study-collisions: collisions per impact of ${kinds.length} kinds equal the beds' analysis`);
  p = await chartDrawn('study-specific-energy');
  check(study.classes.every((_, c) => samePoints(p.series[c].points, pairs(study.beds.map((_, i) => i), study.beds.map((b) => b.analysis.specific_energy_J_per_kg[c]?.mean ?? null)))),
    'study-specific-energy: mass-specific energy per class equals the beds\' analysis');
  await chartDrawn('study-energy-rate');
  await chartDrawn('study-dissipated');
  p = await chartDrawn('study-pbm-x');
  check(['ltinv', 'nonlinear', 'bounded'].every((m) => samePoints(seriesByLabel(p, `x50 ${m}`).points, pairs(study.pbm.times, study.pbm[m].x50.map((v) => (v === null ? null : v * 1e3))))),
    'study-pbm-x: x50 of LTINV, non-linear and bounded equal the job\'s PBM comparison');
  const studyH5 = await h5(studyId);
  const sizes = studyH5('pbm/sizes'), nl = rowsOf(studyH5('pbm/nonlinear_mass_fraction'), sizes.length);
  p = await chartDrawn('study-pbm-psd');
  check(study.pbm.times.every((t, k) => samePoints(seriesByLabel(p, `nonlinear t=${t}`).points,
    pairs(sizes.map((x) => x * 1e3), sizes.map((_, i) => nl[k].slice(i).reduce((a, b) => a + b, 0))), 1e-9)),
  'study-pbm-psd: the non-linear curves equal the cumulative sums of pbm/nonlinear_mass_fraction');

  // Per bed: the energy spectrum and the normal-force distribution of each class (mean stressings per impact
  // ± SE over packings at the bins' geometric centres, first to last occupied bin), against the HDF5 arrays
  // (h5dump) and the JSON; the JSON names the accounting the job's breakage settings give.
  check(JSON.stringify(study.spectra.impact_energy.accounting) === JSON.stringify(study.settings.energy),
    `study spectra: W under the study's energy accounting ${JSON.stringify(study.settings.energy)}`);
  const nanOrNull = (v) => v === null || Number.isNaN(v);
  const sameCell = (a, b) => (nanOrNull(a) && nanOrNull(b)) || close(a, b);
  for (const [kind, name, field] of [['energy', 'impact_energy', 'impact_energy_spectrum'], ['force', 'normal_force', 'normal_force_distribution']]) {
    const edgesH5 = studyH5(`study/spectra/${name}_edges`), meanH5 = studyH5(`study/spectra/${name}_mean`), seH5 = studyH5(`study/spectra/${name}_se`);
    const nc = study.classes.length, bins = edgesH5.length - 1;
    check(edgesH5.length === study.spectra[name].edges.length && edgesH5.every((e, k) => close(e, study.spectra[name].edges[k])) &&
      meanH5.length === study.beds.length * nc * bins, `study/spectra/${name}: ${bins} bins, edges equal the JSON's, [bed][class][bin]`);
    const centres = edgesH5.slice(1).map((e, k) => Math.sqrt(e * edgesH5[k]));
    let cells = 0, points = 0;
    for (const [b, bed] of study.beds.entries()) {
      p = await chartDrawn(`study-${kind}-spectrum-${b}`);
      for (const [c, x] of study.classes.entries()) {
        const label = `${(x * 1e3).toPrecision(3)} mm`, cell = bed.analysis[field][c];
        const at = (b * nc + c) * bins, mean = meanH5.slice(at, at + bins), se = seH5.slice(at, at + bins);
        if (!cell) {
          check(!seriesByLabel(p, label) && mean.every(Number.isNaN), `study-${kind}-spectrum-${b}: no series for ${label}, absent from ${bed.name} (NaN in HDF5)`);
          continue;
        }
        const occupied = mean.map((n, k) => (n > 0 ? k : -1)).filter((k) => k >= 0);
        const keep = occupied.length ? Array.from({ length: occupied.at(-1) - occupied[0] + 1 }, (_, j) => occupied[0] + j) : [];
        const spec = p.spec.find((q) => q.label === label);
        const ok = cell.counts_per_impact.every((v, k) => sameCell(v, mean[k])) && cell.se.every((v, k) => sameCell(v, se[k])) &&
          keep.length > 0 && samePoints(seriesByLabel(p, label)?.points, keep.map((k) => [centres[k], mean[k]])) &&
          spec && spec.se.length === keep.length && keep.every((k, j) => sameCell(spec.se[j], se[k]));
        check(ok, `study-${kind}-spectrum-${b}: ${bed.name} ${label}, ${keep.length} bins, mean ± SE equal study/spectra/${name}_{mean,se} and the JSON`);
        cells += 1;
        points += keep.length;
      }
    }
    check(cells >= study.beds.length, `study ${kind} spectra: ${cells} bed-class curves, ${points} points checked`);
  }
  await page.screenshot({ path: join(shots, 'study-job.png'), fullPage: true });

  // ---- cancel a running job from its own view ----
  const demSpec = JSON.parse(readFileSync(join(examples, 'dem-impact-small.json'), 'utf8'));
  demSpec.bed.seed = 8;  // a bed not settled yet: the job runs for seconds
  const runningId = await submitThroughPage('dem-impact', JSON.stringify(demSpec, null, 2));
  await page.waitForSelector('#job-head[data-status="running"]', { timeout: 60000 });
  await page.click('#job-head button.cancel');
  const stopped = await waitJob(runningId, finished, 30);
  await page.waitForSelector('#job-head[data-status="dismissed"]', { timeout: 10000 });
  check(stopped.status === 'dismissed' && stopped.started !== undefined && stopped.progress < 100,
    `cancel from the job view: running job ${runningId} is ${stopped.status} at ${stopped.progress} % (${stopped.message})`);

  // The refused submits (401 without the token, 400 for the bad grid) are logged by chromium as failed loads.
  const unexpected = consoleErrors.filter((m) => !/Failed to load resource.*status of (400|401)/.test(m));
  check(unexpected.length === 0, `no unexpected errors in the browser console${unexpected.length ? `: ${unexpected.join(' | ')}` : ''}`);
} catch (e) {
  ++failed;
  console.log(`FAIL ${e.stack || e}`);
  if (page) await page.screenshot({ path: join(shots, 'failure.png'), fullPage: true }).catch(() => {});
} finally {
  clearTimeout(watchdog);
  if (context) await context.close().catch(() => {});
  server.kill('SIGTERM');
  await new Promise((r) => server.on('exit', r));
  rmSync(profile, { recursive: true, force: true });
  rmSync(dataDir, { recursive: true, force: true });
}
console.log(`web_page: ${elapsed()}; screenshots in ${shots}`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
