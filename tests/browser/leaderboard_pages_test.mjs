// The leaderboard pages in headless Chromium against a real `rio10 serve` on a loopback port:
// a synthetic world (`rio10 synth`), a user from `rio10 admin`, submissions through the API
// whose method name, description and URLs try script injection, scored by the server's worker;
// then /, /method/ID, /login, /mine and /upload are loaded and checked: no script errors, no
// CSP violations, the injection stays literal text, javascript: URLs are never links, the
// charts are drawn, sorting, split switch, visibility, delete and the 422 report work.
// Run by CTest as browser/leaderboard_pages_test (`node --test`); screenshots land in
// <build>/tests/browser/. Environment: RIO10_BINARY_DIR (the build folder holding rio10 and
// web/), RIO10_EXE (default <build>/rio10), RIO10_WEB_DIR (optional --web), RIO10_CHROMIUM.
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { after, before, test } from 'node:test';

import { launchChromium, sourceDir } from './chromium.mjs';

const binaryDir = resolve(process.env.RIO10_BINARY_DIR ?? join(sourceDir, 'build'));
const rio10 = process.env.RIO10_EXE ?? join(binaryDir, 'rio10');
const shotDir = join(binaryDir, 'tests', 'browser');
const INJECTED = '<img src=x onerror=window.__pwned=1><script>window.__pwned=1</script>';
const DESCRIPTION = 'Tom & Jerry <b>not bold</b> <a href="javascript:window.__pwned=1">click</a>';
const JS_URL = 'javascript:window.__pwned=1//';
const PASSWORD = 'correct horse battery';
const FAIL_REASON = 'scoring failed: <script>window.__pwned=1</script> try again';

let work;
let server;
let base;
let token;
let browser;
const ids = {};

function run(args, input) {
  return execFileSync(rio10, args, { input, encoding: 'utf8', stdio: ['pipe', 'pipe', 'pipe'] });
}

// `rio10 serve --port 0`: resolves to the base URL from its "listening on" line.
function startServer(args) {
  return new Promise((resolvePromise, reject) => {
    const child = spawn(rio10, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    const timer = setTimeout(() => reject(new Error(`rio10 serve did not start: ${err}`)), 30_000);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const match = /listening on (http:\/\/[^/\s]+)\//.exec(out);
      if (match) {
        clearTimeout(timer);
        resolvePromise({ child, url: match[1], stderr: () => err });
      }
    });
    child.stderr.on('data', (chunk) => {
      err += chunk;
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`rio10 serve exited with ${code}: ${err}`));
    });
  });
}

async function apiCall(method, path, { body, bearer = token } = {}) {
  const headers = {};
  if (bearer) headers.Authorization = `Bearer ${bearer}`;
  const response = await fetch(base + path, { method, headers, body });
  const text = await response.text();
  return { status: response.status, json: text ? JSON.parse(text) : null, headers: response.headers };
}

function upload(fields, contents, name = 'pred.txt') {
  const form = new FormData();
  for (const [key, value] of Object.entries(fields)) form.append(key, value);
  form.append('file', new Blob([contents]), name);
  return apiCall('POST', '/api/v1/submissions', { body: form });
}

async function waitScored(id) {
  for (let i = 0; i < 600; ++i) {
    const { json } = await apiCall('GET', `/api/v1/submissions/${id}`);
    if (json.status === 'finished' || json.status === 'failed') return json;
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`submission ${id} was not scored in 60 s`);
}

// Val predictions: the hidden val ground truth with each camera centre moved by `offsetM`
// and the camera turned about its z axis by `offsetM` * 100 degrees, times a per-frame factor,
// so the cumulative curves rise over a range.
function valPrediction(gtText, offsetM) {
  const lines = gtText.split('\n').filter((l) => l.trim() !== '' && !l.startsWith('#'));
  return lines
    .map((line, i) => {
      const f = line.trim().split(/\s+/);
      const factor = 1 + (i % 7);
      const [w, x, y, z] = f.slice(1, 5).map(Number);
      const half = ((offsetM * 100 * factor) / 2) * (Math.PI / 180);
      const [c, s] = [Math.cos(half), Math.sin(half)];
      // q * (c, 0, 0, s)
      const q = [w * c - z * s, x * c + y * s, y * c - x * s, w * s + z * c];
      f.splice(1, 4, ...q.map(String));
      f[5] = String(Number(f[5]) + offsetM * factor);
      return f.join(' ');
    })
    .join('\n') + '\n';
}

// stats.txt for the val frames (docs/METRICS.md) with values that put frames into several
// challenge filters, so the server's results carry the per-filter breakdown.
function statsFor(gtText) {
  const frames = gtText
    .split('\n')
    .filter((l) => l.trim() !== '' && !l.startsWith('#'))
    .map((l) => l.trim().split(/\s+/)[0]);
  const rows = frames.map((frame, i) => {
    const vol = i % 2 === 0 ? 50.0 : 20.0;
    const context = [0.5, 1.5, 3.0][i % 3];
    const novelty = i % 5 === 0 ? 800.0 : 100.0;
    return [frame, 0.1, 0.8, 0.05 * (i % 4), 10.0 * (i % 6), vol, context, novelty].join('\t');
  });
  return `frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n${rows.join('\n')}\n`;
}

// A page that records what a test must see: uncaught errors, console errors, CSP violations,
// dialogs (dismissed), requests to other origins (aborted) and failed API answers.
async function openPage() {
  const page = await browser.context.newPage();
  const seen = { pageErrors: [], consoleErrors: [], dialogs: [], foreign: [], httpErrors: [] };
  page.on('pageerror', (error) => seen.pageErrors.push(String(error)));
  page.on('console', (message) => {
    if (message.type() !== 'error') return;
    // Chromium logs every 4xx/5xx answer as "Failed to load resource"; they are checked
    // separately (httpErrors) because some pages provoke them on purpose.
    if (/^Failed to load resource/.test(message.text())) return;
    seen.consoleErrors.push(message.text());
  });
  page.on('dialog', (dialog) => {
    seen.dialogs.push(dialog.message());
    dialog.dismiss().catch(() => {});
  });
  page.on('response', (response) => {
    // The browser's own favicon probe included: the server has one.
    if (response.status() >= 400) seen.httpErrors.push(`${response.status()} ${new URL(response.url()).pathname}`);
  });
  await page.addInitScript(() => {
    window.__cspViolations = [];
    document.addEventListener('securitypolicyviolation', (e) => {
      window.__cspViolations.push(`${e.violatedDirective} ${e.blockedURI}`);
    });
  });
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith(`${base}/`)) return route.continue();
    seen.foreign.push(url);
    return route.abort();
  });
  return { page, seen };
}

async function goto(page, path) {
  const response = await page.goto(base + path, { waitUntil: 'load' });
  await page.waitForSelector('html[data-rio10-rendered="true"]', { timeout: 20_000 });
  return response;
}

// Checks every page must pass; `expectedHttpErrors` lists answers the test provoked.
async function assertClean(page, seen, expectedHttpErrors = []) {
  const state = await page.evaluate(() => ({
    pwned: typeof window.__pwned,
    csp: window.__cspViolations,
    images: document.querySelectorAll('img').length,
    scripts: [...document.querySelectorAll('script')].map((s) => s.getAttribute('src')),
    scriptLinks: [...document.querySelectorAll('a[href]')]
      .map((a) => a.getAttribute('href'))
      .filter((href) => !/^(https?:\/\/|\/)/.test(href)),
    problems: [...document.querySelectorAll('.rio10-problem')].map((n) => n.textContent),
  }));
  assert.equal(state.pwned, 'undefined', 'an injected script ran');
  assert.deepEqual(state.csp, [], 'CSP violations');
  assert.equal(state.images, 0, 'an <img> was created from data');
  assert.equal(state.scripts.length, 1, `scripts: ${JSON.stringify(state.scripts)}`);
  assert.match(state.scripts[0], /^\/static\/[a-z]+\.js$/);
  assert.deepEqual(state.scriptLinks, [], 'links that are neither http(s) nor local');
  assert.deepEqual(seen.pageErrors, []);
  assert.deepEqual(seen.consoleErrors, []);
  assert.deepEqual(seen.dialogs, []);
  assert.deepEqual(seen.foreign, []);
  assert.deepEqual(seen.httpErrors, expectedHttpErrors);
  return state;
}

// Fraction of drawn pixels and distinct colours of each canvas on the page.
function canvasInk(page) {
  return page.$$eval('canvas', (canvases) =>
    canvases.map((canvas) => {
      const { width, height } = canvas;
      const pixels = canvas.getContext('2d').getImageData(0, 0, width, height).data;
      let drawn = 0;
      const colours = new Set();
      for (let i = 0; i < pixels.length; i += 4) {
        if (pixels[i + 3] > 0) {
          ++drawn;
          colours.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
        }
      }
      return { width, height, drawn: drawn / (width * height), colours: colours.size };
    }),
  );
}

function rowIds(page, selector = 'table.rio10-leaderboard tbody tr') {
  return page.$$eval(selector, (rows) => rows.map((r) => r.dataset.id));
}

before(async () => {
  mkdirSync(shotDir, { recursive: true });
  work = mkdtempSync(join(tmpdir(), 'rio10-pages-'));
  const world = join(work, 'world');
  const hidden = join(work, 'world.hidden');
  const db = join(work, 'board.sqlite');
  run(['synth', '--out', world, '--hidden-gt', hidden, '--scenes', '1', '--frames', '20', '--width', '96', '--quiet']);
  const valGt = readFileSync(join(hidden, 'val_gt.txt'), 'utf8');
  // Statistics for the val and the test frames: the small test split's filter scores are withheld.
  writeFileSync(join(hidden, 'stats.txt'), statsFor(valGt + readFileSync(join(hidden, 'test_gt.txt'), 'utf8')));
  token = run(['admin', '--db', db, 'add-user', 'alice']).trim();
  run(['admin', '--db', db, 'set-password', 'alice'], `${PASSWORD}\n`);
  // Without RIO10_WEB_DIR no --web: the default (web/ next to the executable, written by the
  // CMake build) is what is tested.
  const webArgs = process.env.RIO10_WEB_DIR ? ['--web', process.env.RIO10_WEB_DIR] : [];
  server = await startServer([
    'serve', '--data', world, '--hidden-gt', hidden, '--db', db, '--store', join(work, 'store'),
    '--port', '0', '--workers', '1', '--jobs-per-user', '8', '--quiet', ...webArgs,
  ]);
  base = server.url;

  // A javascript: URL is refused by the API itself.
  const refused = await upload({ method: 'x', split: 'val', paper_url: JS_URL }, valPrediction(valGt, 0.01));
  assert.equal(refused.status, 400, JSON.stringify(refused.json));
  assert.equal(refused.json.error.code, 'bad_field');

  const injected = await upload(
    { method: INJECTED, split: 'val', public: 'true', description: DESCRIPTION, code_url: 'https://example.org/code' },
    valPrediction(valGt, 0.01),
  );
  assert.equal(injected.status, 202, JSON.stringify(injected.json));
  ids.injected = injected.json.id;
  const worse = await upload(
    { method: 'Zeta baseline', split: 'val', public: 'true', paper_url: 'https://example.org/paper' },
    valPrediction(valGt, 0.05),
  );
  assert.equal(worse.status, 202, JSON.stringify(worse.json));
  ids.worse = worse.json.id;
  const failing = await upload({ method: 'Failing method', split: 'val' }, valPrediction(valGt, 0.02));
  assert.equal(failing.status, 202, JSON.stringify(failing.json));
  ids.failing = failing.json.id;
  for (const id of [ids.injected, ids.worse, ids.failing]) {
    const scored = await waitScored(id);
    assert.equal(scored.status, 'finished', JSON.stringify(scored.reason));
  }
  // Defence in depth: a javascript: URL that reached the database anyway (an older server,
  // a manual edit) must still not become a link.
  execFileSync('sqlite3', [db, `UPDATE submissions SET paper_url = '${JS_URL}' WHERE id = ${ids.injected}`]);
  // A failed job as /mine shows it, with a reason that tries injection too.
  execFileSync('sqlite3', [
    db,
    `UPDATE submissions SET status = 'failed', reason = '${FAIL_REASON}' WHERE id = ${ids.failing}`,
  ]);
  browser = await launchChromium();
});

after(async () => {
  await browser?.close();
  if (server) {
    server.child.kill('SIGTERM');
    await new Promise((r) => {
      if (server.child.exitCode !== null) r();
      else server.child.on('exit', r);
    });
  }
  if (work) rmSync(work, { recursive: true, force: true });
});

test('pages are sent with a strict Content-Security-Policy', async () => {
  for (const path of ['/', `/method/${ids.injected}`, '/upload', '/mine', '/login', '/static/leaderboard.js']) {
    const response = await fetch(base + path);
    assert.equal(response.status, 200, path);
    const csp = response.headers.get('content-security-policy') ?? '';
    assert.match(csp, /default-src 'none'/, path);
    assert.match(csp, /script-src 'self'(;|$)/, path);
    assert.match(csp, /style-src 'self'(;|$)/, path);
    assert.match(csp, /frame-ancestors 'none'/, path);
    assert.doesNotMatch(csp, /unsafe-inline|unsafe-eval|\*|http/, path);
    if (!path.startsWith('/static/')) {
      const html = await response.text();
      assert.doesNotMatch(html, /<script(?![^>]*\ssrc=)[^>]*>|<style|\sstyle=|\son[a-z]+=/i, path);
    }
  }
  const missing = await fetch(`${base}/static/nothere.js`);
  assert.equal(missing.status, 404);
});

test('the CSP is enforced: an inline script inserted into a page is blocked and reported', async () => {
  const { page, seen } = await openPage();
  await goto(page, '/login');
  const result = await page.evaluate(async () => {
    const script = document.createElement('script');
    script.textContent = 'window.__inline = 1';
    document.body.appendChild(script);
    await new Promise((r) => setTimeout(r, 100));
    return { ran: typeof window.__inline, violations: window.__cspViolations.slice() };
  });
  assert.equal(result.ran, 'undefined');
  assert.equal(result.violations.length, 1, JSON.stringify(result.violations));
  assert.match(result.violations[0], /^script-src/);
  assert.ok(seen.consoleErrors.some((m) => /Content Security Policy/.test(m)), JSON.stringify(seen.consoleErrors));
  await page.close();
});

test('leaderboard: literal method names, safe links, per-filter columns, sorting, split switch', async () => {
  const { page, seen } = await openPage();
  await goto(page, '/?split=val');
  await page.screenshot({ path: join(shotDir, 'leaderboard_page.png'), fullPage: true });
  await assertClean(page, seen);
  assert.deepEqual(await rowIds(page), [String(ids.injected), String(ids.worse)]);
  const names = await page.$$eval('a.rio10-method', (links) => links.map((a) => [a.textContent, a.getAttribute('href')]));
  assert.deepEqual(names, [
    [INJECTED, `/method/${ids.injected}`],
    ['Zeta baseline', `/method/${ids.worse}`],
  ]);
  // The javascript: paper URL is shown as text, the https: ones are links.
  const cells = await page.$$eval('table.rio10-leaderboard tbody tr', (rows) =>
    rows.map((r) => [...r.querySelectorAll('a[href^="http"]')].map((a) => a.getAttribute('href'))),
  );
  assert.deepEqual(cells, [['https://example.org/code'], ['https://example.org/paper']]);
  assert.ok((await page.textContent('table.rio10-leaderboard')).includes(JS_URL));
  const keys = await page.$$eval('table.rio10-leaderboard thead th', (ths) => ths.map((th) => th.dataset.key));
  assert.ok(keys.includes('metric:e_a_0.05m_5deg'), keys.join());
  assert.ok(keys.some((k) => k.startsWith('filter:')), `no per-filter column in ${keys.join()}`);

  // Sorting: median dt ascending puts the better entry first, a second click reverses.
  const dt = 'table.rio10-leaderboard thead th[data-key="metric:median_dt_m"] button';
  await page.click(dt);
  assert.equal(await page.getAttribute('th[data-key="metric:median_dt_m"]', 'aria-sort'), 'ascending');
  assert.deepEqual(await rowIds(page), [String(ids.injected), String(ids.worse)]);
  await page.click(dt);
  assert.equal(await page.getAttribute('th[data-key="metric:median_dt_m"]', 'aria-sort'), 'descending');
  assert.deepEqual(await rowIds(page), [String(ids.worse), String(ids.injected)]);
  // Text columns: method name ascending ('<' sorts before 'Z').
  await page.click('th[data-key="method"] button');
  assert.deepEqual(await rowIds(page), [String(ids.injected), String(ids.worse)]);
  await page.click('th[data-key="method"] button');
  assert.deepEqual(await rowIds(page), [String(ids.worse), String(ids.injected)]);

  await page.click('.rio10-switch button[data-split="test"]');
  await page.waitForSelector('html[data-rio10-rendered="true"]');
  assert.match(page.url(), /split=test/);
  assert.equal((await rowIds(page)).length, 0);
  assert.match(await page.textContent('.rio10-board'), /No public scored submissions/);
  await assertClean(page, seen);
  await page.close();
});

test('method page: literal texts, no javascript: link, drawn curves and filter bars', async () => {
  const { page, seen } = await openPage();
  await goto(page, `/method/${ids.injected}`);
  await page.screenshot({ path: join(shotDir, 'method_page.png'), fullPage: true });
  await assertClean(page, seen);
  assert.equal(await page.textContent('h1.rio10-method-name'), INJECTED);
  assert.equal(await page.title(), `${INJECTED} - RIO10 leaderboard`);
  assert.equal(await page.textContent('.rio10-description'), DESCRIPTION);
  assert.equal(await page.$$eval('b', (n) => n.length), 0);
  assert.deepEqual(
    await page.$$eval('.rio10-links a', (links) => links.map((a) => a.getAttribute('href'))),
    ['https://example.org/code'],
  );
  assert.equal(await page.textContent('.rio10-links .rio10-unsafe-url'), JS_URL);
  const headings = await page.$$eval('.rio10-chart-section h2', (h) => h.map((n) => n.textContent));
  assert.deepEqual(headings, [
    'Cumulative DCRE',
    'Cumulative Translation error',
    'Cumulative Rotation error',
    'Challenge filters: DCRE(0.15)',
    'Change correlation: SemanticChange',
    'Change correlation: GeometricChange',
    'Change correlation: NSSD',
    'Change correlation: NCCOEFF',
    'Cumulative DCRE by sequence length',
  ]);
  // Sequences (thesis Fig. 8.7): length 1 (the predictions) and the server's 10, 30, 100.
  assert.deepEqual(
    await page.$$eval('table.rio10-sequence-lengths tbody tr', (trs) => trs.map((tr) => tr.cells[0].textContent)),
    ['1', '10', '30', '100'],
  );
  // Summary table: the "all" row has formatted metrics.
  const first = await page.$$eval('table.rio10-metrics tbody tr:first-child td', (tds) => tds.map((t) => t.textContent));
  assert.equal(first[0], 'all');
  assert.ok(first.slice(2).every((t) => t === 'N/A' || /^-?[0-9.e-]+$/.test(t)), first.join('|'));
  const ink = await canvasInk(page);
  assert.equal(ink.length, 9);
  for (const chart of ink) {
    assert.ok(chart.width > 300 && chart.height > 200, JSON.stringify(chart));
    assert.ok(chart.drawn > 0.01 && chart.colours > 10, JSON.stringify(chart));
  }
  // The series colour (#0072B2) inside each plot area: the curves and the bars are drawn.
  const seriesPixels = await page.$$eval('canvas', (canvases) =>
    canvases.map((canvas) => {
      const { width, height } = canvas;
      const data = canvas.getContext('2d').getImageData(width * 0.1, height * 0.2, width * 0.85, height * 0.6).data;
      let n = 0;
      for (let i = 0; i < data.length; i += 4) {
        if (Math.abs(data[i] - 0x00) < 40 && Math.abs(data[i + 1] - 0x72) < 40 && Math.abs(data[i + 2] - 0xb2) < 40) ++n;
      }
      return n;
    }),
  );
  // The curves and the bars (the change-correlation charts have a few points only).
  for (const n of seriesPixels.slice(0, 4)) assert.ok(n > 50, `series pixels per chart: ${seriesPixels}`);
  // Per sequence: one row per sequence of the summary, the same columns as the summary table.
  const api = (await apiCall('GET', `/api/v1/submissions/${ids.injected}`)).json;
  const sequences = await page.$$eval('table.rio10-sequences tbody tr', (trs) => trs.map((tr) => tr.cells[0].textContent));
  assert.deepEqual(sequences, api.per_sequence.map((s) => s.sequence));
  assert.ok(sequences.length > 0);
  // Known names beside the symbols in the headers; fixed decimals (4 for fractions).
  const head = await page.$$eval('table.rio10-metrics thead th', (ths) => ths.map((th) => th.innerText.replace(/\s+/g, ' ')));
  assert.equal(head[2], 'Pose(0.05 m, 5 deg) e_a');
  assert.equal(head[4], 'DCRE(0.15) e_f(0.15)');
  assert.equal(head[8], 'Outlier(0.5 m, 25 deg) outlier_a');
  assert.match(first[2], /^[01]\.\d{4}$/);
  // Object-aligned failures (thesis Tbl. 8.2): the summary's figure, overall and per scene.
  const aligned = await page.$$eval('table.rio10-object-aligned-table tbody tr', (trs) =>
    trs.map((tr) => [...tr.cells].map((td) => td.textContent)),
  );
  const block = api.summary.object_aligned;
  assert.equal(typeof block.fraction, 'number', JSON.stringify(block));
  assert.deepEqual(aligned[0], ['all', String(block.frames), String(block.count), block.fraction.toFixed(4)]);
  assert.deepEqual(aligned.slice(1).map((r) => r[0]), block.per_scene.map((s) => s.scene));
  await page.close();
});

test('an unknown or private submission gives a message, not a broken page', async () => {
  const { page, seen } = await openPage();
  await goto(page, '/method/999999');
  const state = await page.evaluate(() => [...document.querySelectorAll('.rio10-problem')].map((n) => n.textContent));
  assert.equal(state.length, 1);
  assert.match(state[0], /Submission 999999 could not be loaded: no submission 999999/);
  assert.deepEqual(seen.pageErrors, []);
  assert.deepEqual(seen.httpErrors, ['404 /api/v1/submissions/999999']);
  await page.close();
});

test('sign in, my submissions: statuses, visibility switch, upload report and delete', async () => {
  const { page, seen } = await openPage();
  // Wrong password first: the message is shown, no redirect.
  await goto(page, '/login?next=/mine');
  await page.fill('#login-name', 'alice');
  await page.fill('#login-password', 'wrong password');
  await page.click('#login-submit');
  await page.waitForSelector('#login-message.rio10-problem');
  assert.match(await page.textContent('#login-message'), /wrong user name or password/);
  await page.fill('#login-password', PASSWORD);
  await Promise.all([page.waitForURL(`${base}/mine`), page.click('#login-submit')]);
  await page.waitForSelector('html[data-rio10-rendered="true"]');
  await assertClean(page, seen, ['401 /api/v1/login']);
  seen.httpErrors.length = 0;
  assert.equal(await page.textContent('.rio10-user'), 'alice');
  const rows = await page.$$eval('table.rio10-mine tbody tr', (trs) =>
    trs.map((tr) => ({
      id: tr.dataset.id,
      status: tr.querySelector('.rio10-status').textContent,
      reason: tr.querySelector('.rio10-reason')?.textContent ?? null,
      method: tr.cells[1].textContent,
    })),
  );
  assert.deepEqual(rows, [
    { id: String(ids.failing), status: 'failed', reason: FAIL_REASON, method: 'Failing method' },
    { id: String(ids.worse), status: 'finished', reason: null, method: 'Zeta baseline' },
    { id: String(ids.injected), status: 'finished', reason: null, method: INJECTED },
  ]);
  await page.screenshot({ path: join(shotDir, 'mine_page.png'), fullPage: true });

  // Visibility: make the worse one private through the page (PATCH with the CSRF header).
  await page.uncheck(`.rio10-visibility input[data-id="${ids.worse}"]`);
  await page.waitForSelector('.rio10-message.rio10-ok');
  assert.equal((await apiCall('GET', `/api/v1/submissions/${ids.worse}`)).json.public, false);
  const board = await apiCall('GET', '/api/v1/leaderboard?split=val', { bearer: null });
  assert.ok(board.json.entries.every((e) => e.id !== ids.worse));

  // Upload page: a bad file gets the line-level report (its text stays literal).
  await goto(page, '/upload');
  const bad = `# a comment\nseq01_02/frame-000000 1 0 0\n${INJECTED} 1 0 0 0 0 0 0\nseq01_02/frame-000001 nope 0 0 0 0 0 0\n`;
  await page.setInputFiles('#upload-file', { name: 'bad.txt', mimeType: 'text/plain', buffer: Buffer.from(bad) });
  await page.fill('#upload-method', INJECTED);
  await page.selectOption('#upload-split', 'val');
  await page.click('#upload-submit');
  await page.waitForSelector('html[data-rio10-upload="refused"]');
  await page.screenshot({ path: join(shotDir, 'upload_report.png'), fullPage: true });
  const problems = await page.$$eval('table.rio10-problems tbody tr', (trs) =>
    trs.map((tr) => [...tr.cells].map((c) => c.textContent)),
  );
  const lines = problems.map((p) => p[0]);
  for (const line of ['2', '3', '4']) assert.ok(lines.includes(line), `line ${line} not reported: ${JSON.stringify(problems)}`);
  assert.ok(problems.some((p) => p[5].includes(INJECTED)), JSON.stringify(problems));
  assert.match(await page.textContent('#upload-result .rio10-problem'), /bad\.txt cannot be scored/);
  assert.ok((await page.textContent('#upload-result pre')).includes('bad.txt:3'));
  await assertClean(page, seen, ['422 /api/v1/submissions']);
  seen.httpErrors.length = 0;

  // A good file: 202, then followed until scored.
  const hidden = join(work, 'world.hidden');
  const good = valPrediction(readFileSync(join(hidden, 'val_gt.txt'), 'utf8'), 0.02);
  await page.setInputFiles('#upload-file', { name: 'good.txt', mimeType: 'text/plain', buffer: Buffer.from(good) });
  await page.fill('#upload-method', 'to be deleted');
  await page.click('#upload-submit');
  await page.waitForSelector('html[data-rio10-upload="accepted"]');
  const accepted = await page.textContent('#upload-result .rio10-ok');
  const id = /submission #(\d+)/.exec(accepted)[1];
  await page.waitForSelector('#upload-result .rio10-status.finished', { timeout: 60_000 });
  await assertClean(page, seen);

  // Delete it from /mine: the first click only arms the button.
  await goto(page, '/mine');
  await page.click(`.rio10-delete[data-id="${id}"]`);
  assert.equal(await page.textContent(`.rio10-delete[data-id="${id}"]`), 'Really delete?');
  assert.equal((await apiCall('GET', `/api/v1/submissions/${id}`)).status, 200);
  await page.click(`.rio10-delete[data-id="${id}"]`);
  await page.waitForSelector(`table.rio10-mine tbody tr[data-id="${id}"]`, { state: 'detached' });
  assert.equal((await apiCall('GET', `/api/v1/submissions/${id}`)).status, 404);
  await assertClean(page, seen);
  await page.close();
});

test('state-changing calls without the CSRF token are refused for session users', async () => {
  const { page } = await openPage();
  await goto(page, '/mine');
  const status = await page.evaluate(async (id) => {
    const response = await fetch(`/api/v1/submissions/${id}`, {
      method: 'PATCH',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ public: true }),
    });
    return response.status;
  }, ids.worse);
  assert.equal(status, 403);
  await page.close();
});

test('--no-web serves only the API; --web without built pages is refused', async () => {
  const args = [
    'serve', '--data', join(work, 'world'), '--hidden-gt', join(work, 'world.hidden'),
    '--db', join(work, 'board.sqlite'), '--store', join(work, 'store'), '--port', '0', '--workers', '0',
  ];
  const apiOnly = await startServer([...args, '--quiet', '--no-web']);
  try {
    const page = await fetch(`${apiOnly.url}/`);
    assert.equal(page.status, 404);
    assert.equal((await page.json()).error.code, 'no_pages');
    assert.equal((await fetch(`${apiOnly.url}/static/leaderboard.js`)).status, 404);
    assert.equal((await fetch(`${apiOnly.url}/healthz`)).status, 200);
  } finally {
    apiOnly.child.kill('SIGTERM');
    await new Promise((r) => (apiOnly.child.exitCode !== null ? r() : apiOnly.child.on('exit', r)));
  }
  assert.throws(
    () => run([...args, '--web', join(work, 'world')]),
    (error) => error.status === 2 && /no pages\/leaderboard\.html/.test(error.stderr),
  );
});

test('method page of a test submission: what the public release withholds reads "withheld (...)"', async () => {
  // The synthetic test split is small (fewer than 100 frames): the scene row, the medians, the
  // curves and the precision/recall curve are all withheld; the overall fractions are the score.
  const testGt = readFileSync(join(work, 'world.hidden', 'test_gt.txt'), 'utf8');
  const withConfidence = valPrediction(testGt, 0.01)
    .trim()
    .split('\n')
    .map((line, i) => `${line} ${i + 1}`)
    .join('\n');
  const accepted = await upload({ method: 'Test release', split: 'test', public: 'true' }, `${withConfidence}\n`);
  assert.equal(accepted.status, 202, JSON.stringify(accepted.json));
  const scored = await waitScored(accepted.json.id);
  assert.equal(scored.status, 'finished', JSON.stringify(scored.reason));
  const anonymous = await apiCall('GET', `/api/v1/submissions/${accepted.json.id}`, { bearer: null });
  assert.equal(anonymous.json.summary.release.min_frames, 100);
  assert.equal(anonymous.json.summary.confidence.withheld, 'fewer than 100 frames with a confidence');

  const { page, seen } = await openPage();
  await goto(page, `/method/${accepted.json.id}`);
  await page.screenshot({ path: join(shotDir, 'method_page_test_release.png'), fullPage: true });
  await assertClean(page, seen);
  const rows = await page.$$eval('table.rio10-metrics tbody tr', (trs) =>
    trs.map((tr) => [...tr.cells].map((td) => [td.textContent, td.colSpan])),
  );
  assert.equal(rows.length, 2, JSON.stringify(rows));
  const [all, scene] = rows;
  assert.equal(all[0][0], 'all');
  assert.match(all[2][0], /^[0-9.]+$/, JSON.stringify(all));  // e_a(0.05m,5deg)
  assert.equal(all[5][0], 'withheld');  // median dt, its reason in the note below
  assert.equal(scene.length, 3, JSON.stringify(scene));
  assert.deepEqual(scene[2], ['withheld (fewer than 100 frames)', 8]);
  const notes = await page.$$eval('.rio10-withheld', (n) => n.map((p) => p.textContent));
  assert.deepEqual(notes.slice(0, 3), [
    'median dt (m), median dr (deg): withheld (fewer than 100 predicted frames).',
    'Cumulative curves withheld (fewer than 100 predicted frames).',
    'Precision / recall by confidence withheld (fewer than 100 frames with a confidence).',
  ]);
  // Withheld filters in one note per reason; change-correlation charts without a published
  // bin are not drawn, a note says why.
  assert.ok(notes.includes(`Challenge filters withheld (fewer than 100 frames): ${anonymous.json.filters.filter((f) => f.withheld).map((f) => f.name).join(', ')}.`), JSON.stringify(notes));
  assert.ok(notes.some((n) => /^Change correlation SemanticChange: \d+ bins? withheld \(fewer than 100 frames\), none published: no chart\.$/.test(n)), JSON.stringify(notes));
  const chartTitles = await page.$$eval('.rio10-chart-section h2', (h) => h.map((n) => n.textContent));
  assert.ok(!chartTitles.some((t) => t.startsWith('Change correlation')), JSON.stringify(chartTitles));
  // The per-sequence rows of a small test split are withheld too.
  const sequences = await page.$$eval('table.rio10-sequences tbody tr', (trs) => trs.map((tr) => tr.cells[2]?.textContent));
  assert.ok(sequences.length > 0 && sequences.every((t) => t === 'withheld (fewer than 100 frames)'), JSON.stringify(sequences));

  // The leaderboard says "withheld" (not N/A) for the withheld medians and filter scores.
  await goto(page, '/?split=test');
  await assertClean(page, seen);
  const board = await page.evaluate((id) => {
    const keys = [...document.querySelectorAll('table.rio10-leaderboard thead th')].map((th) => th.dataset.key);
    const row = document.querySelector(`table.rio10-leaderboard tbody tr[data-id="${id}"]`);
    return Object.fromEntries(keys.map((k, i) => [k, [row.cells[i].textContent, row.cells[i].title]]));
  }, String(accepted.json.id));
  assert.deepEqual(board['metric:median_dt_m'], ['withheld', 'withheld (fewer than 100 predicted frames)']);
  assert.deepEqual(board['metric:median_dr_deg'], ['withheld', 'withheld (fewer than 100 predicted frames)']);
  assert.match(board['metric:e_a_0.05m_5deg'][0], /^[01]\.\d{4}$/);
  // Filters over fewer than 100 frames are withheld; empty ones have no score (N/A).
  const filters = anonymous.json.filters;
  assert.ok(filters.some((f) => typeof f.withheld === 'string'), JSON.stringify(filters));
  for (const f of filters) {
    const [text, title] = board[`filter:${f.name}`];
    if (typeof f.withheld === 'string') assert.deepEqual([text, title], ['withheld', `withheld (${f.withheld})`], f.name);
    else assert.equal(text, 'N/A', f.name);
  }
  await page.screenshot({ path: join(shotDir, 'leaderboard_test_split.png'), fullPage: true });
  await page.close();
});

test('method page of a val submission with confidences draws precision / recall', async () => {
  const valGt = readFileSync(join(work, 'world.hidden', 'val_gt.txt'), 'utf8');
  // Two frames left out: the upload's validation report warns about them.
  const withConfidence = valPrediction(valGt, 0.02)
    .trim()
    .split('\n')
    .map((line, i) => `${line} ${i % 5}`)
    .slice(2)
    .join('\n');
  const accepted = await upload({ method: 'With confidence', split: 'val' }, `${withConfidence}\n`);
  assert.equal(accepted.status, 202, JSON.stringify(accepted.json));
  assert.equal((await waitScored(accepted.json.id)).status, 'finished');
  const { page, seen } = await openPage();
  await goto(page, `/method/${accepted.json.id}`);
  await assertClean(page, seen);
  const headings = await page.$$eval('.rio10-chart-section h2', (h) => h.map((n) => n.textContent));
  assert.ok(headings.includes('Precision / recall by confidence'), headings.join('|'));
  // The area under the curve with fixed decimals.
  const captions = await page.$$eval('.rio10-caption', (n) => n.map((p) => p.textContent));
  assert.ok(captions.some((c) => /^Precision \/ recall: area under the curve [01]\.\d{4} /.test(c)), JSON.stringify(captions));
  assert.equal(await page.$$eval('.rio10-withheld', (n) => n.length), 0);
  const ink = await canvasInk(page);
  assert.equal(ink.length, headings.length);
  for (const chart of ink) assert.ok(chart.drawn > 0.01, JSON.stringify(chart));
  // Signed in as its owner: the validation report of the upload with its warnings.
  assert.match(await page.textContent('.rio10-validation h2'), /^Validation of the upload: [1-9]\d* warnings?$/);
  const severities = await page.$$eval('.rio10-validation table.rio10-problems tbody tr', (trs) =>
    trs.map((tr) => tr.cells[1].textContent),
  );
  assert.ok(severities.length > 0 && severities.every((s) => s === 'warning'), JSON.stringify(severities));
  assert.match(await page.textContent('.rio10-validation .rio10-validation-summary'), /2 missing/);
  await page.screenshot({ path: join(shotDir, 'method_page_owner.png'), fullPage: true });
  await page.close();
});

test('leaderboard at 1280 px: every column reachable, the method column stays in view', async () => {
  const { page, seen } = await openPage();
  await page.setViewportSize({ width: 1280, height: 800 });
  await goto(page, '/?split=val');
  await assertClean(page, seen);
  const layout = await page.evaluate(() => {
    const wrapper = document.querySelector('.rio10-board .rio10-table-wrapper');
    const box = wrapper.getBoundingClientRect();
    const visible = (node) => {
      const r = node.getBoundingClientRect();
      const x = r.left + Math.min(r.width / 2, 20);
      const y = r.top + r.height / 2;
      const inside = r.left >= box.left - 1 && r.right <= box.right + 1 && r.right <= window.innerWidth && r.bottom <= window.innerHeight;
      const hit = document.elementFromPoint(x, y);
      return inside && hit !== null && node.contains(hit);
    };
    const unreachable = [];
    for (const th of wrapper.querySelectorAll('thead th')) {
      th.scrollIntoView({ block: 'nearest', inline: 'nearest' });
      if (!visible(th)) unreachable.push(th.dataset.key);
    }
    wrapper.scrollLeft = wrapper.scrollWidth;
    const methodCells = [...wrapper.querySelectorAll('tbody td.rio10-sticky')];
    return {
      overflows: wrapper.scrollWidth > wrapper.clientWidth,
      scrolled: wrapper.scrollLeft,
      columns: wrapper.querySelectorAll('thead th').length,
      unreachable,
      methodVisible: methodCells.map(visible),
      methodHeadVisible: visible(wrapper.querySelector('thead th[data-key="method"]')),
      scrollbarOnScreen: box.bottom <= window.innerHeight,
    };
  });
  assert.deepEqual(layout.unreachable, [], JSON.stringify(layout));
  assert.ok(layout.columns >= 3 + 8 + 9 + 3, JSON.stringify(layout));
  assert.ok(layout.overflows && layout.scrolled > 0, `the table fits at 1280 px: ${JSON.stringify(layout)}`);
  assert.ok(layout.methodVisible.length > 0 && layout.methodVisible.every((v) => v), JSON.stringify(layout));
  assert.ok(layout.methodHeadVisible && layout.scrollbarOnScreen, JSON.stringify(layout));
  await page.screenshot({ path: join(shotDir, 'leaderboard_1280_scrolled.png') });
  // Wide screens: the table is not capped at a reading width.
  await page.setViewportSize({ width: 2400, height: 900 });
  const width = await page.$eval('.rio10-board .rio10-table-wrapper', (w) => w.getBoundingClientRect().width);
  assert.ok(width > 2200, `table box ${width} px wide at 2400 px`);
  await page.close();
});

test('leaderboard downloads: CSV and JSON of the board shown', async () => {
  const { page, seen } = await openPage();
  await goto(page, '/?split=val');
  const board = (await apiCall('GET', '/api/v1/leaderboard?split=val', { bearer: null })).json;
  const fetchDownload = async (label) => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click(`button.rio10-download >> text="${label}"`)]);
    return { name: download.suggestedFilename(), text: readFileSync(await download.path(), 'utf8') };
  };
  const csv = await fetchDownload('CSV');
  assert.equal(csv.name, 'rio10-leaderboard-val.csv');
  const lines = csv.text.trimEnd().split('\r\n');
  assert.equal(lines.length, 1 + board.entries.length);
  const header = lines[0].split(',');
  assert.deepEqual(header.slice(0, 5), ['rank', 'id', 'method', 'user', 'e_a_0.05m_5deg']);
  assert.ok(header.includes('e_f_0.15:well-textured'), lines[0]);
  assert.equal(header.at(-1), 'created_at');
  assert.ok(lines[1].startsWith(`1,${board.entries[0].id},${INJECTED},alice,${board.entries[0].metrics['e_a_0.05m_5deg']},`), lines[1]);
  // The javascript: URL is data here, as the API has it.
  assert.ok(lines[1].includes(`,${JS_URL},https://example.org/code,`), lines[1]);
  const json = await fetchDownload('JSON');
  assert.equal(json.name, 'rio10-leaderboard-val.json');
  assert.deepEqual(JSON.parse(json.text).entries.map((e) => e.id), board.entries.map((e) => e.id));
  await assertClean(page, seen);
  await page.close();
});

test('an unknown address: a page for browsers, JSON for API clients; a favicon', async () => {
  const html = await fetch(`${base}/no/such/page`, { headers: { Accept: 'text/html,application/xhtml+xml' } });
  assert.equal(html.status, 404);
  assert.match(html.headers.get('content-type'), /^text\/html/);
  assert.match(html.headers.get('content-security-policy'), /default-src 'none'/);
  const api = await fetch(`${base}/api/v1/nothing`, { headers: { Accept: 'text/html' } });
  assert.equal(api.status, 404);
  assert.equal((await api.json()).error.code, 'not_found');
  const plain = await fetch(`${base}/no/such/page`);
  assert.equal(plain.status, 404);
  assert.equal((await plain.json()).error.code, 'not_found');
  for (const path of ['/favicon.ico', '/favicon.svg']) {
    const icon = await fetch(base + path);
    assert.equal(icon.status, 200, path);
    assert.equal(icon.headers.get('content-type'), 'image/svg+xml', path);
    assert.match(await icon.text(), /^<svg /, path);
  }

  const { page, seen } = await openPage();
  const response = await goto(page, '/no/such/page?x=<b>1</b>');
  assert.equal(response.status(), 404);
  assert.equal(await page.textContent('h1'), 'Page not found');
  assert.equal(await page.textContent('.rio10-asked'), '/no/such/page?x=%3Cb%3E1%3C/b%3E');
  assert.equal(await page.getAttribute('header .rio10-brand', 'href'), '/');
  await page.screenshot({ path: join(shotDir, 'not_found_page.png'), fullPage: true });
  await assertClean(page, seen, ['404 /no/such/page']);
  await page.close();
});
