// Headless Debian Chromium for the browser tests, driven by playwright-core from web/node_modules.
// Never downloads a browser: the executable is RIO10_CHROMIUM or /usr/bin/chromium. Each launch
// gets a fresh --user-data-dir, removed by close().
import { mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const sourceDir = process.env.RIO10_SOURCE_DIR
  ? resolve(process.env.RIO10_SOURCE_DIR)
  : resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');

// playwright-core lives in web/node_modules (installed by `npm ci` from web/package-lock.json).
const webRequire = createRequire(join(sourceDir, 'web', 'package.json'));

export const CHROMIUM_FLAGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

// Returns {context, close}: a persistent browser context on a fresh profile folder.
export async function launchChromium() {
  const { chromium } = webRequire('playwright-core');
  const userDataDir = mkdtempSync(join(tmpdir(), 'rio10-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.RIO10_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_FLAGS,
    viewport: { width: 1200, height: 900 },
    deviceScaleFactor: 1,
    timeout: 60_000,
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}

// Records what a page does that a test must see: console errors, uncaught exceptions, dialogs
// (dismissed), and every request that is not the file:// page itself (aborted).
export function watchPage(page) {
  const seen = { consoleErrors: [], pageErrors: [], dialogs: [], foreignRequests: [] };
  page.on('console', (message) => {
    if (message.type() === 'error') seen.consoleErrors.push(message.text());
  });
  page.on('pageerror', (error) => seen.pageErrors.push(String(error)));
  page.on('dialog', (dialog) => {
    seen.dialogs.push(`${dialog.type()}: ${dialog.message()}`);
    dialog.dismiss().catch(() => {});
  });
  return page
    .route('**/*', (route) => {
      const url = route.request().url();
      if (url.startsWith('file://')) return route.continue();
      seen.foreignRequests.push(url);
      return route.abort();
    })
    .then(() => seen);
}
