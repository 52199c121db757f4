// Contract test: starts the real server binary (over the test processes), drives every endpoint, and
// validates each response (status, media type, required headers, JSON body) against api/openapi.yaml
// with ajv. Fails on any undocumented status or media type, any body that does not match its schema,
// and any operation of the document that was never exercised.
//   node contract.mjs SERVER_BINARY API_DIR SCHEMA_DIR
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import Ajv from 'ajv';
import addFormats from 'ajv-formats';
import YAML from 'yaml';

const [serverBin, apiDir, schemaDir] = process.argv.slice(2);
if (!serverBin || !apiDir || !schemaDir) {
  console.error('usage: node contract.mjs SERVER_BINARY API_DIR SCHEMA_DIR');
  process.exit(2);
}
const TOKEN = 'contract-secret';
const doc = YAML.parse(readFileSync(path.join(apiDir, 'openapi.yaml'), 'utf8'));
const ajv = new Ajv({ strict: false, allErrors: true });
addFormats(ajv);
ajv.addSchema(doc, 'openapi');

const failures = [];
const exercised = new Map(); // "METHOD /template" -> Set of statuses
const fail = (msg) => { failures.push(msg); console.error('FAIL ' + msg); };

function deref(obj) {
  while (obj && obj.$ref) {
    const parts = obj.$ref.replace(/^#\//, '').split('/').map((p) => p.replace(/~1/g, '/').replace(/~0/g, '~'));
    obj = parts.reduce((o, p) => o[p], doc);
  }
  return obj;
}

const templates = Object.keys(doc.paths).map((t) => ({
  template: t,
  regex: new RegExp('^' + t.replace(/[.]/g, '\\.').replace(/\{[^}]+\}/g, '[^/]+') + '$'),
}));

const validators = new Map();
function validatorFor(pointer) {
  if (!validators.has(pointer)) validators.set(pointer, ajv.compile({ $ref: 'openapi#' + pointer }));
  return validators.get(pointer);
}
const escape = (s) => s.replace(/~/g, '~0').replace(/\//g, '~1');

function check(method, url, res, text) {
  const p = new URL(url).pathname;
  const match = templates.find((t) => t.regex.test(p));
  const where = `${method} ${p} -> ${res.status}`;
  if (!match) return fail(`${where}: path not in the OpenAPI document`);
  const op = doc.paths[match.template][method.toLowerCase()];
  if (!op) return fail(`${where}: method not documented for ${match.template}`);
  const key = `${method} ${match.template}`;
  if (!exercised.has(key)) exercised.set(key, new Set());
  exercised.get(key).add(res.status);
  const code = String(res.status);
  const response = deref(op.responses[code] ?? op.responses.default);
  if (!response) return fail(`${where}: status ${code} not documented`);
  for (const [name, h] of Object.entries(response.headers ?? {})) {
    if (deref(h).required && !res.headers.get(name)) fail(`${where}: required header ${name} missing`);
  }
  const contentType = (res.headers.get('content-type') ?? '').split(';')[0].trim();
  const media = response.content?.[contentType];
  if (!media) return fail(`${where}: media type '${contentType}' not documented (${Object.keys(response.content ?? {})})`);
  if (!contentType.endsWith('json')) return;
  // The schema's location in the document, so that its internal $refs resolve.
  const basePointer = op.responses[code]?.$ref
    ? op.responses[code].$ref.slice(1) + '/content/' + escape(contentType) + '/schema'
    : `/paths/${escape(match.template)}/${method.toLowerCase()}/responses/${code}/content/${escape(contentType)}/schema`;
  const validate = validatorFor(basePointer);
  let body;
  try { body = JSON.parse(text); } catch { return fail(`${where}: body is not JSON`); }
  if (!validate(body)) fail(`${where}: body does not match the schema: ${ajv.errorsText(validate.errors)}\n  ${text.slice(0, 300)}`);
}

let base;
async function call(method, p, { body, headers = {}, token = false } = {}) {
  const h = { ...headers };
  if (token) h.Authorization = `Bearer ${TOKEN}`;
  if (body !== undefined && !h['Content-Type']) h['Content-Type'] = 'application/json';
  const res = await fetch(base + p, { method, headers: h, body });
  const buf = Buffer.from(await res.arrayBuffer());
  const text = buf.toString('utf8');
  check(method, base + p, res, text);
  let json = null;
  try { json = JSON.parse(text); } catch { /* not JSON */ }
  return { status: res.status, headers: res.headers, json, text, bytes: buf.length };
}
const expectStatus = (r, status, what) => { if (r.status !== status) fail(`${what}: expected ${status}, got ${r.status} ${r.text.slice(0, 200)}`); return r; };

async function waitFor(id, pred, what) {
  const deadline = Date.now() + 20000;
  while (Date.now() < deadline) {
    const r = await call('GET', `/jobs/${id}`);
    if (r.json && pred(r.json)) return r.json;
    await new Promise((ok) => setTimeout(ok, 10));
  }
  throw new Error(`timed out waiting for ${what}`);
}

async function startServer(dataDir) {
  const child = spawn(serverBin, ['--port', '0', '--data-dir', dataDir, '--api-dir', apiDir, '--schema-dir', schemaDir,
    '--token', TOKEN, '--workers', '1', '--queue-limit', '2', '--max-body-bytes', '65536'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const port = await new Promise((ok, bad) => {
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)/);
      if (m) ok(Number(m[1]));
    });
    child.on('exit', (code) => bad(new Error(`server exited with ${code}: ${out}`)));
  });
  return { child, port };
}

const dataDir = mkdtempSync(path.join(tmpdir(), 'millkin-contract-'));
const { child, port } = await startServer(dataDir);
base = `http://127.0.0.1:${port}`;
try {
  for (const p of ['/', '/health', '/metrics', '/openapi.yaml', '/conformance', '/processes', '/processes/echo']) expectStatus(await call('GET', p), 200, p);
  expectStatus(await call('GET', '/processes/nope'), 404, 'unknown process');

  const spec = JSON.stringify({ values: [1, 2, 3], scale: 2 });
  expectStatus(await call('POST', '/processes/echo/execution', { body: spec }), 401, 'no token');
  expectStatus(await call('POST', '/processes/echo/estimate', { body: spec, token: true }), 200, 'estimate');
  expectStatus(await call('POST', '/processes/echo/estimate', { body: JSON.stringify({ values: [2, 1] }), token: true }), 400, 'invalid estimate');
  const created = expectStatus(await call('POST', '/processes/echo/execution', { body: spec, token: true }), 201, 'submit');
  const id = created.json.jobID;
  await waitFor(id, (j) => j.status === 'successful', 'echo job');
  expectStatus(await call('GET', `/jobs/${id}`), 200, 'status');
  const results = expectStatus(await call('GET', `/jobs/${id}/results`), 200, 'results');
  if (results.json?.summary?.sum !== 12) fail('results: summary.sum should be 12');
  const report = expectStatus(await call('GET', `/jobs/${id}/results?f=text`), 200, 'text report');
  if (!report.text.includes('"sum": 12')) fail('text report: the echo report should show the sum');
  expectStatus(await call('GET', `/jobs/${id}/results?f=xml`), 400, 'bad format');
  const file = expectStatus(await call('GET', `/jobs/${id}/results.h5`), 200, 'download');
  if (file.bytes < 100) fail('download: HDF5 file too small');
  expectStatus(await call('POST', '/processes/echo/execution?reuse=true', { body: spec, token: true }), 201, 'reuse');

  expectStatus(await call('POST', '/processes/echo/execution', { body: '{"values": [1,', token: true }), 400, 'malformed');
  const invalid = expectStatus(await call('POST', '/processes/echo/execution', { body: '{"values": ["a"], "x": 1}', token: true }), 400, 'invalid');
  if (!invalid.json?.errors?.some((e) => e.pointer === '/values/0')) fail('invalid: no error for /values/0');
  expectStatus(await call('POST', '/processes/echo/execution', { body: 'values=1', token: true, headers: { 'Content-Type': 'text/plain' } }), 415, 'media type');
  expectStatus(await call('POST', '/processes/nope/execution', { body: '{}', token: true }), 404, 'unknown process post');
  expectStatus(await call('POST', '/processes/echo/execution', { body: JSON.stringify({ note: 'x'.repeat(70000) }), token: true }), 413, 'huge');

  const key = { 'Idempotency-Key': 'contract-1' };
  const k1 = expectStatus(await call('POST', '/processes/echo/execution', { body: '{"values": [5]}', token: true, headers: key }), 201, 'key first');
  const k2 = expectStatus(await call('POST', '/processes/echo/execution', { body: '{"values": [5]}', token: true, headers: key }), 201, 'key replay');
  if (k1.json?.jobID !== k2.json?.jobID) fail('idempotency: replay gave another job');
  expectStatus(await call('POST', '/processes/echo/execution', { body: '{"values": [6]}', token: true, headers: key }), 422, 'key other body');

  const long = expectStatus(await call('POST', '/processes/steps/execution', { body: '{"steps": 4000, "step_ms": 5}', token: true }), 201, 'long job');
  const longId = long.json.jobID;
  await waitFor(longId, (j) => j.status === 'running', 'long job running');
  expectStatus(await call('POST', '/processes/steps/execution', { body: '{"steps": 1, "label": "a"}', token: true }), 201, 'queue 1');
  expectStatus(await call('POST', '/processes/steps/execution', { body: '{"steps": 1, "label": "b"}', token: true }), 201, 'queue 2');
  const full = expectStatus(await call('POST', '/processes/steps/execution', { body: '{"steps": 1, "label": "c"}', token: true }), 503, 'queue full');
  if (!full.headers.get('retry-after')) fail('503 without Retry-After');
  expectStatus(await call('GET', `/jobs/${longId}/results`), 404, 'not ready');
  expectStatus(await call('GET', `/jobs/${longId}/results.h5`), 404, 'file not ready');

  expectStatus(await call('GET', '/jobs?status=running'), 200, 'filter');
  const page = expectStatus(await call('GET', '/jobs?limit=1'), 200, 'page');
  const next = page.json?.links?.find((l) => l.rel === 'next');
  if (!next) fail('pagination: no next link');
  else expectStatus(await call('GET', next.href), 200, 'next page');
  expectStatus(await call('GET', '/jobs?status=bogus'), 400, 'bad filter');

  expectStatus(await call('DELETE', `/jobs/${longId}`), 401, 'delete without token');
  expectStatus(await call('DELETE', `/jobs/${longId}`, { token: true }), 200, 'cancel');
  await waitFor(longId, (j) => j.status === 'dismissed' && j.finished, 'cancel to land');
  expectStatus(await call('GET', `/jobs/${longId}/results`), 404, 'dismissed results');
  expectStatus(await call('GET', `/jobs/${longId}/results.h5`), 404, 'dismissed file');
  expectStatus(await call('GET', '/jobs/ffffffffffffffff'), 404, 'unknown job');
  expectStatus(await call('DELETE', '/jobs/ffffffffffffffff', { token: true }), 404, 'delete unknown job');
} catch (e) {
  fail(String(e.stack ?? e));
} finally {
  child.kill('SIGTERM');
  await new Promise((ok) => child.on('exit', ok));
  rmSync(dataDir, { recursive: true, force: true });
}

// Every documented operation must have been exercised.
for (const [template, item] of Object.entries(doc.paths)) {
  for (const method of ['get', 'post', 'delete', 'put', 'patch']) {
    if (!item[method]) continue;
    const key = `${method.toUpperCase()} ${template}`;
    if (!exercised.has(key)) fail(`${key}: documented but never exercised`);
    const documented = Object.keys(item[method].responses);
    const seen = exercised.get(key) ?? new Set();
    const unseen = documented.filter((c) => !seen.has(Number(c)));
    if (unseen.length) console.log(`note: ${key}: documented statuses not exercised here: ${unseen.join(', ')}`);
  }
}
// The request-body schemas the document references (written by the engine helpers).
for (const ref of ['pbm', 'dem-impact', 'study']) {
  const f = path.join(apiDir, 'schemas', `${ref}.schema.json`);
  if (!existsSync(f)) console.log(`note: ${f} is not present yet; its reference is not checked`);
  else {
    try { ajv.compile(JSON.parse(readFileSync(f, 'utf8'))); } catch (e) { fail(`${f} is not a valid JSON Schema: ${e.message}`); }
  }
}
const total = [...exercised.values()].reduce((n, s) => n + s.size, 0);
console.log(`contract: ${exercised.size} operations, ${total} (operation, status) pairs checked, ${failures.length} failure(s)`);
process.exit(failures.length ? 1 : 0);
