// `rio10 demo` end to end, as a new user runs it: a small synthetic world, both baselines,
// stats, offline reports (each opened in headless Chromium), scene retrieval, object scoring,
// the leaderboard with the baselines submitted; then a rerun that must reuse every output, and
// the leaderboard served again from the demo's database. Run by CTest as e2e/demo_test
// (SQLite: DIR/leaderboard.sqlite, uploads in DIR/uploads) and, with RIO10_E2E_DB=postgres, as
// e2e/demo_postgres_test: the same flow with `--db postgresql://...` on a PostgreSQL cluster
// started here (postgres_cluster.mjs), which holds the uploads; skipped, printing why, only
// without PostgreSQL's binaries.
import assert from 'node:assert/strict';
import { execFile, spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { pathToFileURL } from 'node:url';
import { promisify } from 'node:util';

import { inspectReportPage } from '../browser/check_report_page.mjs';
import { launchChromium, sourceDir, watchPage } from '../browser/chromium.mjs';
import { startPostgresCluster } from './postgres_cluster.mjs';

const rio10 = process.env.RIO10_EXE ?? join(sourceDir, 'build', 'rio10');
const run = promisify(execFile);

const onPostgres = process.env.RIO10_E2E_DB === 'postgres';
const cluster = onPostgres ? await startPostgresCluster() : null;
const skip = cluster?.skipReason ?? false;
if (skip) console.log(`# e2e/demo_postgres_test skipped: ${skip}`);
const flowTest = (name, fn) => test(name, { skip }, fn);
// The demo's database: its default SQLite file, or a fresh PostgreSQL database.
const dbUri = onPostgres && !skip ? cluster.newDatabase() : null;

function freePort() {
  return new Promise((resolvePort, reject) => {
    const server = createServer();
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolvePort(port));
    });
  });
}

async function demo(dir, port, db = dbUri) {
  const args = ['demo', '--dir', dir, '--scenes', '1', '--frames', '40', '--port', String(port),
    '--exit-after-submit', '--quiet', ...(db ? ['--db', db] : [])];
  return run(rio10, args, { maxBuffer: 64 << 20, timeout: 600_000 });
}

let work;
let port;
let first;

before(async () => {
  if (skip) return;
  work = mkdtempSync(join(tmpdir(), 'rio10-demo-test-'));
  port = await freePort();
  first = await demo(join(work, 'demo'), port);
});

after(() => {
  if (work) rmSync(work, { recursive: true, force: true });
  if (cluster && !skip) cluster.stop();
});

flowTest('the demo prints where to look: the leaderboard URL and every offline report', () => {
  const { stdout } = first;
  assert.match(stdout, new RegExp(`Leaderboard: http://127\\.0\\.0\\.1:${port}/`));
  const reports = [...stdout.matchAll(/file:\/\/(\S+report\.html)/g)].map((m) => m[1]);
  const expected = ['eval/retrieval_val', 'eval/pnp_val', 'compare', 'retrieval/rescans',
    'retrieval/frames', 'objects/static'];
  for (const folder of expected) {
    assert.ok(reports.some((r) => r.endsWith(`${folder}/report.html`)), `${folder} in ${stdout}`);
  }
  for (const report of reports) assert.ok(existsSync(report), report);
  assert.equal(stdout.split('Offline reports:').length, 2, 'the report list is printed once');
});

flowTest('the baselines side by side: rio10 compare reuses their eval summaries', () => {
  const dir = join(work, 'demo', 'compare');
  for (const method of ['retrieval', 'pnp']) {
    assert.equal(readFileSync(join(dir, 'methods', method, 'summary.json'), 'utf8'),
      readFileSync(join(work, 'demo', 'eval', `${method}_val`, 'summary.json'), 'utf8'), method);
  }
  const tex = readFileSync(join(dir, 'table.tex'), 'utf8');
  assert.match(tex, /\\midrule\nretrieval & .*\\\\\npnp & .*\\\\\n\\bottomrule/);
  assert.match(readFileSync(join(dir, 'filters.tex'), 'utf8'), /well-textured/);
});

flowTest('--exit-after-submit prints the leaderboard tables, and the log shows no API token', () => {
  const { stdout, stderr } = first;
  assert.match(stdout, /val leaderboard:\nrank +method +user .*\n1 +baseline-(pnp|retrieval) +baselines /);
  assert.match(stdout, /test leaderboard:\n/);
  // The token file belongs to the database: baselines-token.txt for the default one.
  const tokenFiles = readdirSync(join(work, 'demo')).filter((f) => f.startsWith('baselines-token'));
  assert.deepEqual(tokenFiles.map((f) => /^baselines-token(-[0-9a-f]{12})?\.txt$/.test(f) &&
    (f === 'baselines-token.txt') === !onPostgres), [true], tokenFiles.join());
  const token = readFileSync(join(work, 'demo', tokenFiles[0]), 'utf8').trim();
  assert.ok(token.length > 10);
  assert.ok(!stdout.includes(token) && !stderr.includes(token), 'the token is not in the log');
  assert.match(stderr, /--token <token>/);
});

flowTest('the challenge breakdown is computed from the regenerated stats', () => {
  const summary = JSON.parse(readFileSync(join(work, 'demo', 'eval', 'pnp_val', 'summary.json'), 'utf8'));
  const text = JSON.stringify(summary);
  for (const name of ['well-textured', 'high context', 'easy changes']) assert.ok(text.includes(name), name);
  const retrieval = JSON.parse(readFileSync(join(work, 'demo', 'eval', 'retrieval_val', 'summary.json'), 'utf8'));
  assert.ok(retrieval.confidence && retrieval.confidence.auc >= 0 && retrieval.confidence.auc <= 1,
    'the retrieval baseline writes a confidence column: precision/recall and its area');
  assert.equal(summary.confidence ?? null, null, 'pnp writes no confidence column');
  // Thesis Fig. 8.7: the demo scores each baseline over sequences of 10, 30 and 100 frames too.
  assert.deepEqual(summary.sequences.lengths.map((e) => e.length), [1, 10, 30, 100]);
  const stats = readFileSync(join(work, 'demo', 'stats.txt'), 'utf8').trim().split('\n');
  assert.equal(stats[0], 'frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity');
  assert.equal(stats.length - 1, 40 + 2 * 40, 'one row per val and test frame of the one scene');
  const hidden = readFileSync(join(work, 'demo', 'world.hidden', 'stats.txt'), 'utf8');
  assert.equal(hidden, stats.join('\n') + '\n', 'the scorer gets the same stats.txt');
});

flowTest('every camera re-localization report draws in headless Chromium without errors', async () => {
  const browser = await launchChromium();
  try {
    for (const method of ['retrieval', 'pnp']) {
      const page = await browser.context.newPage();
      const seen = await watchPage(page);
      await page.goto(pathToFileURL(join(work, 'demo', 'eval', `${method}_val`, 'report.html')).href);
      const found = await inspectReportPage(page);
      assert.deepEqual(seen.pageErrors, [], method);
      assert.deepEqual(seen.consoleErrors, [], method);
      assert.deepEqual(seen.foreignRequests, [], method);
      assert.deepEqual(found.problems, [], method);
      // Cumulative dt, dr, DCRE, filter bars, 4 change correlations; retrieval adds precision/recall.
      assert.ok(found.charts.length >= (method === 'retrieval' ? 9 : 8), `${method}: ${found.charts.length} charts`);
      for (const chart of found.charts) assert.ok(chart.drawnFraction > 0.01, `${method}: blank chart`);
      await page.close();
    }
  } finally {
    await browser.close();
  }
});

flowTest('a rerun reuses the world, the predictions and the submissions', async () => {
  const world = join(work, 'demo', 'world', 'metadata.json');
  const prediction = join(work, 'demo', 'predictions', 'pnp_test.txt');
  const before = [statSync(world).mtimeMs, statSync(prediction).mtimeMs];
  const second = await demo(join(work, 'demo'), port);
  assert.deepEqual([statSync(world).mtimeMs, statSync(prediction).mtimeMs], before);
  assert.doesNotMatch(second.stderr, /\[demo\] rio10 (synth|baseline|submit) /);
  assert.match(second.stderr, /reusing the world/);
});

flowTest('the uploads are kept where the backend keeps them, each scored once', () => {
  const dir = join(work, 'demo');
  if (!onPostgres) {
    const objects = join(dir, 'uploads', 'objects');
    const files = readdirSync(objects, { recursive: true }).filter((f) => statSync(join(objects, f)).isFile());
    assert.equal(files.length, 4, 'one stored file per baseline and split');
    return;
  }
  assert.ok(!existsSync(join(dir, 'uploads')), 'no upload folder with PostgreSQL');
  assert.ok(!existsSync(join(dir, 'leaderboard.sqlite')), 'no SQLite file with PostgreSQL');
  assert.equal(cluster.query(dbUri, 'SELECT COUNT(*) FROM uploads'), '4');
  assert.equal(cluster.query(dbUri,
    "SELECT split || ' ' || method || ' ' || status FROM submissions ORDER BY split, method"),
  ['test baseline-pnp finished', 'test baseline-retrieval finished',
    'val baseline-pnp finished', 'val baseline-retrieval finished'].join('\n'));
});

flowTest('the leaderboard holds both baselines on both splits, once each', async () => {
  const dir = join(work, 'demo');
  const db = dbUri ? ['--db', dbUri] : ['--db', join(dir, 'leaderboard.sqlite'), '--store', join(dir, 'uploads')];
  const server = spawn(rio10, ['serve', '--data', join(dir, 'world'), '--hidden-gt', join(dir, 'world.hidden'),
    ...db, '--port', String(port)],
  { stdio: 'ignore' });
  try {
    const url = `http://127.0.0.1:${port}`;
    for (let i = 0; i < 100; ++i) {
      const ok = await fetch(`${url}/healthz`).then((r) => r.ok, () => false);
      if (ok) break;
      await new Promise((r) => setTimeout(r, 100));
    }
    for (const split of ['val', 'test']) {
      const board = await (await fetch(`${url}/api/v1/leaderboard?split=${split}`)).json();
      const text = JSON.stringify(board);
      const entries = board.entries ?? board.rows ?? board.leaderboard ?? board;
      assert.ok(Array.isArray(entries), text);
      const methods = entries.map((e) => e.method).sort();
      assert.deepEqual(methods, ['baseline-pnp', 'baseline-retrieval'], text);
    }
  } finally {
    const exited = new Promise((resolveExit) => server.once('exit', resolveExit));
    if (server.exitCode === null && server.signalCode === null) {
      server.kill('SIGTERM');
      await exited;  // the port is free again for the next run
    }
  }
});

flowTest('a rerun with another --db makes a token there and submits the baselines again', async () => {
  const dir = join(work, 'demo');
  const other = onPostgres ? cluster.newDatabase() : join(work, 'other.sqlite');
  const rerun = await demo(dir, port, other);
  assert.equal([...rerun.stderr.matchAll(/\[demo\] rio10 submit /g)].length, 4, rerun.stderr);
  for (const split of ['val', 'test']) {
    const table = rerun.stdout.split(`${split} leaderboard:\n`)[1].split('\n\n')[0];
    for (const method of ['baseline-pnp', 'baseline-retrieval']) {
      assert.match(table, new RegExp(`^\\d+ +${method} +baselines `, 'm'), `${split}: ${table}`);
    }
  }
  if (onPostgres) {
    assert.equal(cluster.query(other, "SELECT COUNT(*) FROM submissions WHERE status = 'finished'"), '4');
    assert.equal(cluster.query(dbUri, 'SELECT COUNT(*) FROM submissions'), '4', 'the first database is unchanged');
  } else {
    assert.ok(existsSync(other));
  }
});
