// report.html in headless Chromium: written by the C++ code (write_report_fixture, which calls
// rio10::WriteReportHtml) from report_fixture.json, opened from file://; and the report of a
// real `rio10 eval --stats` on a synthetic world (change correlation, filters, confidence).
// Run by CTest as browser/report_page_test (`node --test`); leaves report_page.png and
// eval_report_page.png in the build folder.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { after, before, test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { launchChromium, sourceDir, watchPage } from './chromium.mjs';

const binaryDir = resolve(process.env.RIO10_BINARY_DIR ?? join(sourceDir, 'build'));
const writer = process.env.RIO10_WRITE_REPORT_FIXTURE ?? join(binaryDir, 'tests', 'write_report_fixture');
const rio10 = process.env.RIO10_EXE ?? join(binaryDir, 'rio10');
const fixturePath = join(sourceDir, 'tests', 'browser', 'report_fixture.json');
const outDir = join(binaryDir, 'tests', 'browser');
const reportPath = join(outDir, 'report.html');
const fixture = JSON.parse(readFileSync(fixturePath, 'utf8'));
const XSS = '<img src=x onerror=alert(1)>';
const BREAKOUT = '</script><script>alert(2)</script>';

let browser;
let page;
let seen;

before(async () => {
  mkdirSync(outDir, { recursive: true });
  execFileSync(writer, [fixturePath, reportPath], { stdio: 'inherit' });
  browser = await launchChromium();
  page = await browser.context.newPage();
  seen = await watchPage(page);
  await page.goto(pathToFileURL(reportPath).href, { waitUntil: 'load' });
  await page.waitForSelector('html[data-rio10-rendered="true"]', { timeout: 20_000 });
});

after(async () => {
  await browser?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

let work;

test('the page renders without script errors, dialogs or network requests', () => {
  assert.deepEqual(seen.pageErrors, []);
  assert.deepEqual(seen.consoleErrors, []);
  assert.deepEqual(seen.dialogs, []);
  assert.deepEqual(seen.foreignRequests, []);
});

test('the inline script is allowed by its CSP hash, and the CSP forbids the network', () => {
  const html = readFileSync(reportPath, 'utf8');
  const csp = /<meta http-equiv="Content-Security-Policy" content="([^"]*)">/.exec(html)[1];
  assert.match(csp, /default-src 'none'/);
  assert.doesNotMatch(csp, /unsafe-inline|unsafe-eval|http/);
  const scripts = [...html.matchAll(/<script>([\s\S]*?)<\/script>/g)].map((m) => m[1]);
  assert.equal(scripts.length, 1);
  const hash = createHash('sha256').update(scripts[0], 'utf8').digest('base64');
  assert.ok(csp.includes(`script-src 'sha256-${hash}'`), csp);
});

test('every chart section has a canvas with drawn pixels', async () => {
  const charts = await page.$$eval('section canvas', (canvases) =>
    canvases.map((canvas) => {
      const { width, height } = canvas;
      const pixels = canvas.getContext('2d').getImageData(0, 0, width, height).data;
      let opaque = 0;
      const colours = new Set();
      for (let i = 0; i < pixels.length; i += 4) {
        if (pixels[i + 3] > 0) {
          ++opaque;
          colours.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
        }
      }
      return { width, height, opaqueFraction: opaque / (width * height), colours: colours.size };
    }),
  );
  const drawable = fixture.sections.filter((s) => s.chart && ['line', 'bar'].includes(s.chart.kind));
  assert.equal(charts.length, drawable.length);
  for (const chart of charts) {
    assert.ok(chart.width > 300 && chart.height > 200, JSON.stringify(chart));
    assert.ok(chart.opaqueFraction > 0.01, JSON.stringify(chart));
    assert.ok(chart.colours > 10, JSON.stringify(chart));  // text, grid and series colours
  }
});

test('the line chart draws its series colours inside the plot area', async () => {
  // The first series is #0072B2: count its pixels in the lower right of the first chart, away
  // from the legend at the top.
  const count = await page.$eval('section canvas', (canvas) => {
    const { width, height } = canvas;
    const data = canvas.getContext('2d').getImageData(width / 2, height / 3, width / 2, height / 2).data;
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (Math.abs(data[i] - 0x00) < 40 && Math.abs(data[i + 1] - 0x72) < 40 && Math.abs(data[i + 2] - 0xb2) < 40) ++n;
    }
    return n;
  });
  assert.ok(count > 50, `only ${count} pixels of the first series colour`);
});

test('tables show every row, N/A for null, numbers formatted', async () => {
  const tables = await page.$$eval('table', (nodes) =>
    nodes.map((t) => [...t.tBodies[0].rows].map((r) => [...r.cells].map((c) => c.textContent))),
  );
  const expected = fixture.sections.filter((s) => s.table);
  assert.equal(tables.length, expected.length);
  tables.forEach((rows, i) => assert.equal(rows.length, expected[i].table.rows.length));
  // Fixed decimals per column: 4 in the fraction columns (1 reads 1.0000), integer columns as
  // they are.
  assert.deepEqual(tables[0][1], [XSS, '0.1235', 'N/A', '0.0001', '0.5000', '1', '12']);
  assert.equal(tables[0][0][6], '165744');
  assert.equal(tables[0][2][1], '1.0000');
  // A rounded number keeps its exact value in the cell's tooltip.
  const titles = await page.$$eval('table tbody tr:nth-child(2) td', (cells) => cells.map((c) => c.title));
  assert.deepEqual(titles, ['', '0.123456', '', '0.0001234', '0.5', '', '']);
});

test('script-like method names are literal text and create no elements', async () => {
  const result = await page.evaluate(() => ({
    images: document.querySelectorAll('img').length,
    scripts: document.querySelectorAll('script').length,
    bold: document.querySelectorAll('b').length,
    text: document.body.innerText,
    title: document.title,
  }));
  assert.equal(result.images, 0);
  assert.equal(result.scripts, 2);  // the JSON document and the bundle
  assert.equal(result.bold, 0);
  assert.ok(result.text.includes(XSS));
  assert.ok(result.text.includes(BREAKOUT));
  assert.ok(result.text.includes('Tom & Jerry <b>not bold</b>.'));
  assert.equal(result.title, fixture.title);
  assert.deepEqual(seen.dialogs, []);
});

test('a chart spec the page cannot draw is named, not fatal', async () => {
  const problems = await page.$$eval('.rio10-problem', (nodes) => nodes.map((n) => n.textContent));
  assert.deepEqual(problems, ['This chart could not be drawn: unknown chart kind "pie" (line, bar or binned)']);
});

test('screenshot of the whole page', async () => {
  const path = join(outDir, 'report_page.png');
  await page.screenshot({ path, fullPage: true });
  assert.ok(readFileSync(path).length > 10_000);
});

// A synthetic val split scored by `rio10 eval --stats` with a confidence column: its
// report.html as a user gets it.
async function evalReportPage() {
  work = mkdtempSync(join(tmpdir(), 'rio10-report-'));
  const world = join(work, 'world');
  const hidden = join(work, 'hidden');
  execFileSync(rio10, ['synth', '--out', world, '--hidden-gt', hidden, '--scenes', '1', '--frames', '60', '--width', '96', '--quiet']);
  const gt = readFileSync(join(hidden, 'val_gt.txt'), 'utf8')
    .split('\n')
    .filter((l) => l.trim() !== '' && !l.startsWith('#'));
  // Camera centres moved by 0 .. 20 cm (so DCRE spreads over the thresholds), every 11th frame
  // left out (N/A), a confidence that falls with the error.
  const pred = gt
    .map((line, i) => {
      const f = line.trim().split(/\s+/);
      f[5] = String(Number(f[5]) + 0.025 * (i % 9));
      f[6] = String(Number(f[6]) + 0.01 * (i % 4));
      return `${f.join(' ')} ${1 - (i % 9) / 9}`;
    })
    .filter((_, i) => i % 11 !== 5);
  writeFileSync(join(work, 'pred.txt'), `${pred.join('\n')}\n`);
  // Statistics in a few clusters, so most bins are empty; NCCOEFF up to 1.05 (< 1.1).
  const rows = gt.map((line, i) => {
    const frame = line.trim().split(/\s+/)[0];
    return [frame, 0.2 + 0.3 * (i % 3), 0.35 * (i % 4), 0.07 * (i % 5), 40 * (i % 3), 20 + (i % 2) * 30, 1.5, 100].join('\t');
  });
  writeFileSync(join(work, 'stats.txt'), `frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n${rows.join('\n')}\n`);
  const out = join(work, 'eval');
  execFileSync(rio10, [
    'eval', '--data', world, '--split', 'val', '--ground-truth', join(hidden, 'val_gt.txt'),
    '--stats', join(work, 'stats.txt'), '--out', out, '--quiet', join(work, 'pred.txt'),
  ]);
  const evalPage = await browser.context.newPage();
  const evalSeen = await watchPage(evalPage);
  await evalPage.goto(pathToFileURL(join(out, 'report.html')).href, { waitUntil: 'load' });
  await evalPage.waitForSelector('html[data-rio10-rendered="true"]', { timeout: 20_000 });
  return { evalPage, evalSeen, summary: JSON.parse(readFileSync(join(out, 'summary.json'), 'utf8')) };
}

test('the report of rio10 eval: fixed decimals, threshold markers, change correlation over frames', async () => {
  const { evalPage, evalSeen, summary } = await evalReportPage();
  await evalPage.screenshot({ path: join(outDir, 'eval_report_page.png'), fullPage: true });
  assert.deepEqual(evalSeen.pageErrors, []);
  assert.deepEqual(evalSeen.consoleErrors, []);
  assert.deepEqual(evalSeen.foreignRequests, []);
  assert.deepEqual(await evalPage.$$eval('.rio10-problem', (n) => n.map((p) => p.textContent)), []);
  // Summary table: the known names beside the symbols, 4 decimals in every fraction column.
  const table = await evalPage.$eval('#section-1 table', (t) => ({
    head: [...t.tHead.rows[0].cells].map((c) => c.innerText),
    all: [...t.tBodies[0].rows[0].cells].map((c) => c.textContent),
  }));
  assert.equal(table.head[2], 'Pose(0.05 m, 5 deg)\ne_a');
  assert.equal(table.head[9], 'Outlier(0.5)\noutlier_f');
  for (const c of [2, 5, 6, 7, 8, 9]) assert.match(table.all[c], /^[01]\.\d{4}$/, `column ${c}: ${table.all}`);
  assert.match(table.all[3], /^\d+\.\d{3}$/);  // median dt (m)
  assert.match(table.all[4], /^\d+\.\d{2}$/);  // median dr (deg)
  const texts = await evalPage.$$eval('section', (nodes) => nodes.map((n) => n.textContent));
  assert.ok(texts.some((t) => /Area under the curve: \d\.\d{4}\./.test(t)), 'AUC with 4 decimals');
  // Change correlation: one chart per statistic, the caption says how the line is averaged.
  const correlation = await evalPage.$$eval('section', (nodes) =>
    nodes
      .filter((n) => n.querySelector('h2')?.textContent.startsWith('Change correlation'))
      .map((n) => ({ text: n.querySelector('.rio10-text').textContent, canvas: n.querySelectorAll('canvas').length })),
  );
  assert.equal(correlation.length, summary.change_correlation.length);
  for (const c of correlation) {
    assert.equal(c.canvas, 1);
    assert.match(c.text, /average over the frames of 10 neighbouring bins/);
    assert.match(c.text, /counts empty bins as 0/);
  }
  // The DCRE curve carries the two threshold markers (their labels are drawn on the canvas:
  // the marker colour appears in the plot area at x = 0.05 and 0.15 of [0, 0.25]).
  const markerPixels = await evalPage.$$eval('section', (nodes) => {
    const section = nodes.find((n) => n.querySelector('h2')?.textContent === 'DCRE');
    const canvas = section.querySelector('canvas');
    const ctx = canvas.getContext('2d');
    const { width, height } = canvas;
    let grey = 0;
    const data = ctx.getImageData(0, Math.round(height * 0.4), width, Math.round(height * 0.2)).data;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3] > 0 && Math.abs(data[i] - 0x5f) < 20 && Math.abs(data[i + 1] - 0x63) < 20 && Math.abs(data[i + 2] - 0x68) < 20) ++grey;
    }
    return grey;
  });
  assert.ok(markerPixels >= 20, `marker pixels in the middle band of the DCRE chart: ${markerPixels}`);
  await evalPage.close();
});
