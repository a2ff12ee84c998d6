// Bundles every src/<name>.entry.js into <outdir>/<name>.js (IIFE, minified, ASCII only) and,
// for inline use under a Content-Security-Policy, writes <outdir>/<name>.js.sha256 holding
// 'sha256-<base64>' of the exact bytes. Every entry also gets <outdir>/<name>.css (empty when the
// entry imports no CSS) and its .sha256, so build systems can list the outputs up front.
// The leaderboard pages src/pages/<name>.html are copied to <outdir>/pages/, so <outdir> is
// the folder `rio10 serve --web` serves (pages/<name>.html and /static/<name>.js|css).
// Usage: node build.mjs [--outdir DIR]   (default: dist/ next to this file)
import { createHash } from 'node:crypto';
import {
  copyFileSync,
  existsSync,
  mkdirSync,
  readdirSync,
  readFileSync,
  rmSync,
  writeFileSync,
} from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as esbuild from 'esbuild';

const webDir = dirname(fileURLToPath(import.meta.url));

function parseOutdir(argv) {
  const at = argv.indexOf('--outdir');
  if (at === -1) return join(webDir, 'dist');
  if (at + 1 >= argv.length) throw new Error('--outdir needs a folder');
  return resolve(argv[at + 1]);
}

function cspHash(bytes) {
  return `'sha256-${createHash('sha256').update(bytes).digest('base64')}'`;
}

// The bundle goes inline into <script>/<style>: these sequences would end or confuse the element.
function checkInlineSafe(file, text) {
  const bad = [/<\/script/i, /<\/style/i, /<!--/, /[^\x00-\x7f]/];
  for (const pattern of bad) {
    const match = pattern.exec(text);
    if (match) {
      throw new Error(`${file}: cannot be inlined, contains ${JSON.stringify(match[0])} at byte ${match.index}`);
    }
  }
}

const outdir = parseOutdir(process.argv.slice(2));
const srcDir = join(webDir, 'src');
const entries = readdirSync(srcDir)
  .filter((name) => name.endsWith('.entry.js'))
  .sort();
if (entries.length === 0) throw new Error(`${srcDir}: no *.entry.js files`);

// Page code builds the DOM with createElement/textContent only: no HTML parsing of strings.
for (const name of readdirSync(srcDir).filter((n) => n.endsWith('.js'))) {
  const text = readFileSync(join(srcDir, name), 'utf8');
  const parsing = /\b(innerHTML|outerHTML|insertAdjacentHTML|document\.write|createContextualFragment)\b/.exec(text);
  if (parsing) throw new Error(`${join(srcDir, name)}: uses ${parsing[1]} (build the DOM with textContent)`);
}

mkdirSync(outdir, { recursive: true });
const entryPoints = Object.fromEntries(
  entries.map((name) => [name.slice(0, -'.entry.js'.length), join(srcDir, name)]),
);
// No stale CSS from an entry that no longer imports any.
for (const name of Object.keys(entryPoints)) rmSync(join(outdir, `${name}.css`), { force: true });
await esbuild.build({
  entryPoints,
  outdir,
  bundle: true,
  format: 'iife',
  minify: true,
  target: ['es2020'],
  charset: 'ascii',
  legalComments: 'eof', // keeps the MIT notices of the bundled packages
  logLevel: 'warning',
  // Chart.js checks process.env.NODE_ENV in a few places; fix it so dead branches drop out.
  define: { 'process.env.NODE_ENV': '"production"' },
});

for (const name of Object.keys(entryPoints)) {
  for (const ext of ['js', 'css']) {
    const file = join(outdir, `${name}.${ext}`);
    if (!existsSync(file)) writeFileSync(file, '');
    const bytes = readFileSync(file);
    checkInlineSafe(file, bytes.toString('latin1'));
    writeFileSync(`${file}.sha256`, cspHash(bytes));
  }
}
// The pages load their bundle from /static/ and hold no inline script or style (the server's
// Content-Security-Policy allows neither).
const pagesDir = join(srcDir, 'pages');
const pagesOut = join(outdir, 'pages');
mkdirSync(pagesOut, { recursive: true });
for (const name of readdirSync(pagesDir).filter((n) => n.endsWith('.html')).sort()) {
  const file = join(pagesDir, name);
  const html = readFileSync(file, 'utf8');
  const inline = /<script(?![^>]*\ssrc=)[^>]*>|<style|\sstyle=|\son[a-z]+=/i.exec(html);
  if (inline) throw new Error(`${file}: inline script or style ${JSON.stringify(inline[0])} (blocked by the CSP)`);
  const page = name.slice(0, -'.html'.length);
  if (!(page in entryPoints)) throw new Error(`${file}: no src/${page}.entry.js for its /static/${page}.js`);
  copyFileSync(file, join(pagesOut, name));
}
console.log(`built ${Object.keys(entryPoints).join(', ')} into ${outdir}`);
