// The pure code of the pages under node (no browser): the change-correlation average over
// frames, the fixed decimals per column, and the CSV of the leaderboard download.
// Run by CTest as web/page_code_test (`node --test`).
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { sourceDir } from './chromium.mjs';

const load = (name) => import(pathToFileURL(join(sourceDir, 'web', 'src', name)).href);
const { frameWeightedAverage } = await load('binning.js');
const { columnDecimals, formatCell, formatFixed } = await load('format.js');
const { boardCsv } = await load('board_download.js');

test('the change-correlation line averages over frames, not over empty bins', () => {
  // 12 bins, frames only in bins 0 (10 frames, all good) and 3 (30 frames, a third good).
  const bins = Array.from({ length: 12 }, (_, i) => ({ lo: i, hi: i + 1, frames: 0, value: null }));
  bins[0] = { lo: 0, hi: 1, frames: 10, value: 1 };
  bins[3] = { lo: 3, hi: 4, frames: 30, value: 1 / 3 };
  const average = frameWeightedAverage(bins, 10);
  // Window of bin i: bins i-5 .. i+4 (numpy.convolve 'same'). Bins 0..5 see both: 20 / 40.
  for (let i = 0; i <= 5; ++i) assert.ok(Math.abs(average[i] - 0.5) < 1e-12, `bin ${i}: ${average[i]}`);
  // Bins 6..8 see only bin 3: its own value, not diluted by the empty bins (numpy: 0.1 * 1/3).
  for (let i = 6; i <= 8; ++i) assert.ok(Math.abs(average[i] - 1 / 3) < 1e-12, `bin ${i}: ${average[i]}`);
  // Beyond the reach of any frame: no value (a gap), never 0.
  for (let i = 9; i <= 11; ++i) assert.equal(average[i], null, `bin ${i}`);
  // A withheld bin (frames but no value) adds nothing.
  bins[3] = { lo: 3, hi: 4, frames: 30, value: null };
  assert.equal(frameWeightedAverage(bins, 10)[4], 1);
});

test('numbers get fixed decimals per column', () => {
  assert.equal(columnDecimals([0.3038039104766013, 0.5, null]), 4);
  assert.equal(formatCell(0.3038039104766013, 4), '0.3038');
  assert.equal(formatCell(0, 4), '0.0000');
  assert.equal(formatCell(null, 4), 'N/A');
  assert.equal(columnDecimals([12, 165744]), 0);
  assert.equal(columnDecimals([1.5, 12.25]), 2);
  assert.equal(columnDecimals([0.0001234, 2.5e-5]), 4);
  assert.equal(columnDecimals([1234.5]), 1);
  assert.equal(formatFixed(Number.NaN, 2), 'NaN');
});

test('the CSV of the board: one row per entry, quoted text, no formulas, empty where withheld', () => {
  const board = {
    metrics: [{ key: 'e_a_0.05m_5deg' }, { key: 'median_dt_m' }],
    entries: [
      {
        rank: 1, id: 7, method: 'A, "quoted"\nname', user: 'ann', created_at: 0,
        metrics: { 'e_a_0.05m_5deg': 0.3038039104766013, median_dt_m: null, withheld: { median_dt_m: 'fewer than 100 predicted frames' } },
        filters: [{ name: 'well-textured', frames: 3, 'e_f_0.15': 0.5 }],
        paper_url: 'https://example.org/p', code_url: null,
      },
      { rank: 2, id: 9, method: '=HYPERLINK("x")', user: '@bob', metrics: null, filters: null },
    ],
  };
  const lines = boardCsv(board).split('\r\n');
  assert.equal(lines[0], 'rank,id,method,user,e_a_0.05m_5deg,median_dt_m,e_f_0.15:well-textured,paper_url,code_url,created_at');
  assert.equal(lines[1], '1,7,"A, ""quoted""\nname",ann,0.3038039104766013,,0.5,https://example.org/p,,1970-01-01T00:00:00.000Z');
  assert.equal(lines[2], `2,9,"'=HYPERLINK(""x"")",'@bob,,,,,,`);
  assert.equal(lines[3], '');
  assert.equal(lines.length, 4);
});
