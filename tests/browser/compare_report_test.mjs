// report.html of `rio10 compare` in headless Chromium: three methods scored on a synthetic
// world with stats, each chart drawn with one series per method (its points counted by the
// chart code, its colour found in the canvas), the tables with a row per method. Run by CTest
// as browser/compare_report_test; leaves compare_report_page.png in the build folder.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { after, before, test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { launchChromium, sourceDir, watchPage } from './chromium.mjs';

const binaryDir = resolve(process.env.RIO10_BINARY_DIR ?? join(sourceDir, 'build'));
const rio10 = process.env.RIO10_EXE ?? join(binaryDir, 'rio10');
const outDir = join(binaryDir, 'tests', 'browser');
const METHODS = ['exact', 'near', 'far'];
// charts.js's PALETTE: method k is drawn in colour k.
const COLOURS = [[0x00, 0x72, 0xb2], [0xd5, 0x5e, 0x00], [0x00, 0x9e, 0x73]];

let work;
let browser;
let page;
let seen;

before(async () => {
  work = mkdtempSync(join(tmpdir(), 'rio10-compare-report-'));
  const world = join(work, 'world');
  const hidden = join(work, 'hidden');
  execFileSync(rio10, ['synth', '--out', world, '--hidden-gt', hidden, '--scenes', '1', '--frames', '40', '--width', '96', '--quiet']);
  const gt = readFileSync(join(hidden, 'val_gt.txt'), 'utf8')
    .split('\n')
    .filter((l) => l.trim() !== '' && !l.startsWith('#'));
  // exact: the ground truth with every 7th frame left out; near: 0 .. 8 cm and 0 .. 2 deg off;
  // far: 10 .. 40 cm and 3 .. 11 deg off (rotated about the camera's x axis: q * (cos, sin, 0, 0)).
  const shifted = (step, base, degStep, degBase) =>
    gt.map((line, i) => {
      const f = line.trim().split(/\s+/);
      const [w, x, y, z] = f.slice(1, 5).map(Number);
      const half = ((degBase + degStep * (i % 5)) * Math.PI) / 360;
      const [c, s] = [Math.cos(half), Math.sin(half)];
      f.splice(1, 4, ...[w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s].map((v) => v.toFixed(9)));
      f[5] = String(Number(f[5]) + base + step * (i % 5));
      return f.join(' ');
    });
  writeFileSync(join(work, 'exact.txt'), `${gt.filter((_, i) => i % 7 !== 3).join('\n')}\n`);
  writeFileSync(join(work, 'near.txt'), `${shifted(0.02, 0, 0.5, 0).join('\n')}\n`);
  writeFileSync(join(work, 'far.txt'), `${shifted(0.075, 0.1, 2, 3).join('\n')}\n`);
  const rows = gt.map((line, i) => {
    const frame = line.trim().split(/\s+/)[0];
    return [frame, 0.2 + 0.3 * (i % 3), 0.35 * (i % 4), 0.07 * (i % 5), 40 * (i % 3), 20 + (i % 2) * 30, 1.5, 100].join('\t');
  });
  writeFileSync(join(work, 'stats.txt'), `frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n${rows.join('\n')}\n`);
  execFileSync(rio10, [
    'compare', '--data', world, '--split', 'val', '--stats', join(work, 'stats.txt'), '--quiet',
    ...METHODS.map((m) => join(work, `${m}.txt`)), '--out', join(work, 'compare'),
  ]);
  browser = await launchChromium();
  page = await browser.context.newPage();
  seen = await watchPage(page);
  await page.setViewportSize({ width: 1100, height: 900 });
  await page.goto(pathToFileURL(join(work, 'compare', 'report.html')).href, { waitUntil: 'load' });
  await page.waitForSelector('html[data-rio10-rendered="true"]', { timeout: 20_000 });
});

after(async () => {
  await browser?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

test('the page renders without script errors, problems or network requests', async () => {
  assert.deepEqual(seen.pageErrors, []);
  assert.deepEqual(seen.consoleErrors, []);
  assert.deepEqual(seen.foreignRequests, []);
  assert.deepEqual(await page.$$eval('.rio10-problem', (n) => n.map((p) => p.textContent)), []);
});

// Each section's title and its chart's series as the chart code drew them, and per palette
// colour the pixels of (nearly) that colour in the canvas.
async function charts() {
  return page.$$eval(
    'section',
    (sections, colours) =>
      sections
        .filter((s) => s.querySelector('canvas'))
        .map((s) => {
          const canvas = s.querySelector('canvas');
          const { width, height } = canvas;
          const pixels = canvas.getContext('2d').getImageData(0, 0, width, height).data;
          const counts = colours.map(() => 0);
          for (let i = 0; i < pixels.length; i += 4) {
            if (pixels[i + 3] < 200) continue;
            colours.forEach(([r, g, b], k) => {
              if (Math.abs(pixels[i] - r) + Math.abs(pixels[i + 1] - g) + Math.abs(pixels[i + 2] - b) < 40) ++counts[k];
            });
          }
          return { title: s.querySelector('h2').textContent, series: JSON.parse(canvas.dataset.rio10Series), counts };
        }),
    COLOURS,
  );
}

test('the three cumulative curves have one drawn curve per method', async () => {
  const drawn = await charts();
  for (const title of ['Translation error', 'Rotation error', 'DCRE']) {
    const chart = drawn.find((c) => c.title === title);
    assert.ok(chart, `no chart "${title}" in ${drawn.map((c) => c.title)}`);
    assert.deepEqual(chart.series.map((s) => s.label), METHODS, title);
    for (const s of chart.series) assert.ok(s.points > 100, `${title}: ${s.label} has ${s.points} points`);
    // A curve is far more pixels of its colour than its legend box (~40 x 12).
    chart.counts.forEach((n, k) => assert.ok(n > 600, `${title}: ${METHODS[k]}'s colour in ${n} pixels`));
  }
});

test('filter bars, sequence bars and change correlation have a series per method', async () => {
  const drawn = await charts();
  const filters = drawn.find((c) => c.title === 'Challenge filters');
  assert.deepEqual(filters.series.map((s) => s.label), METHODS);
  // Filters without frames have no bar (the same ones for every method).
  const bars = filters.series.map((s) => s.points);
  assert.ok(bars[0] > 0 && bars[0] <= 9 && bars.every((n) => n === bars[0]), `${bars}`);
  const sequences = drawn.find((c) => c.title === 'Per sequence');
  assert.deepEqual(sequences.series.map((s) => s.label), METHODS);
  const correlation = drawn.filter((c) => c.title.startsWith('Change correlation'));
  assert.equal(correlation.length, 4);
  for (const c of correlation) {
    // Per method an average line (named in the legend) and its points per bin.
    assert.deepEqual(c.series.filter((s) => !s.label.endsWith(' per bin')).map((s) => s.label), METHODS);
    for (const s of c.series) assert.ok(s.points > 0, `${c.title}: ${s.label}`);
  }
});

test('the methods table has a row per method with its name first', async () => {
  const rows = await page.$$eval('#section-1 table tbody tr', (trs) => trs.map((tr) => tr.cells[0].textContent));
  assert.deepEqual(rows, METHODS);
  const perScene = await page.$$eval('#section-2 table tbody tr', (trs) => trs.map((tr) => tr.cells[1].textContent));
  assert.deepEqual(perScene, METHODS);
});

test('screenshot of the whole page', async () => {
  mkdirSync(outDir, { recursive: true });
  await page.screenshot({ path: join(outDir, 'compare_report_page.png'), fullPage: true });
});
