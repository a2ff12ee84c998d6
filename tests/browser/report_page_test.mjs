// report.html in headless Chromium: written by the C++ code (write_report_fixture, which calls
// rio10::WriteReportHtml) from report_fixture.json, opened from file://. Run by CTest as
// browser/report_page_test (`node --test`); leaves report_page.png in the build folder.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { mkdirSync, readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { after, before, test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { launchChromium, sourceDir, watchPage } from './chromium.mjs';

const binaryDir = resolve(process.env.RIO10_BINARY_DIR ?? join(sourceDir, 'build'));
const writer = process.env.RIO10_WRITE_REPORT_FIXTURE ?? join(binaryDir, 'tests', 'write_report_fixture');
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
});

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
  assert.deepEqual(tables[0][1], [XSS, '0.1235', 'N/A', '0.0001234', '0.5', '1', '12']);
  assert.equal(tables[0][0][6], '165744');
  // A rounded number keeps its exact value in the cell's tooltip.
  const titles = await page.$$eval('table tbody tr:nth-child(2) td', (cells) => cells.map((c) => c.title));
  assert.deepEqual(titles, ['', '0.123456', '', '', '', '', '']);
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
  assert.deepEqual(problems, ['This chart could not be drawn: unknown chart kind "pie" (line or bar)']);
});

test('screenshot of the whole page', async () => {
  const path = join(outDir, 'report_page.png');
  await page.screenshot({ path, fullPage: true });
  assert.ok(readFileSync(path).length > 10_000);
});
