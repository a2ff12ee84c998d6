// Opens a report.html (any, e.g. from `rio10 eval`) in headless Chromium and checks that it
// draws: no script errors, dialogs or network requests, every chart canvas has pixels, no
// section shows a problem message. Prints what it found as JSON; exit 1 when a check fails.
// Usage: node tests/browser/check_report_page.mjs REPORT.html [--screenshot OUT.png]
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

import { launchChromium, watchPage } from './chromium.mjs';

// Inspects a loaded report page: canvases (size, fraction of drawn pixels), table row counts,
// problem messages.
export async function inspectReportPage(page) {
  await page.waitForSelector('html[data-rio10-rendered="true"]', { timeout: 30_000 });
  return page.evaluate(() => ({
    charts: [...document.querySelectorAll('section canvas')].map((canvas) => {
      const { width, height } = canvas;
      const pixels = canvas.getContext('2d').getImageData(0, 0, width, height).data;
      let drawn = 0;
      for (let i = 3; i < pixels.length; i += 4) if (pixels[i] > 0) ++drawn;
      return { width, height, drawnFraction: drawn / (width * height) };
    }),
    tableRows: [...document.querySelectorAll('table')].map((t) => t.tBodies[0]?.rows.length ?? 0),
    problems: [...document.querySelectorAll('.rio10-problem')].map((n) => n.textContent),
  }));
}

async function main(argv) {
  const shotAt = argv.indexOf('--screenshot');
  const screenshot = shotAt === -1 ? undefined : argv[shotAt + 1];
  const files = argv.filter((arg, i) => !arg.startsWith('--') && (shotAt === -1 || i !== shotAt + 1));
  if (files.length !== 1 || (shotAt !== -1 && !screenshot)) {
    console.error('usage: check_report_page.mjs REPORT.html [--screenshot OUT.png]');
    return 2;
  }
  const browser = await launchChromium();
  try {
    const page = await browser.context.newPage();
    const seen = await watchPage(page);
    await page.goto(pathToFileURL(resolve(files[0])).href, { waitUntil: 'load' });
    const found = { ...(await inspectReportPage(page)), ...seen };
    if (screenshot) await page.screenshot({ path: screenshot, fullPage: true });
    console.log(JSON.stringify(found, null, 2));
    const failed =
      found.pageErrors.length + found.consoleErrors.length + found.dialogs.length +
        found.foreignRequests.length + found.problems.length > 0 ||
      found.charts.some((c) => c.drawnFraction < 0.01);
    return failed ? 1 : 0;
  } finally {
    await browser.close();
  }
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  process.exitCode = await main(process.argv.slice(2));
}
