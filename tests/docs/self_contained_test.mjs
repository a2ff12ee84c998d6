// The repository stands on its own: no help text, page, report, schema, doc or comment points
// to a document it does not contain (the internal specification, or a folder outside the
// repository).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join, relative } from 'node:path';

const root = process.env.RIO10_SOURCE_DIR;
const kSkipDirs = new Set(['.git', 'node_modules', 'dist', 'corpus', 'crashes', 'known']);
const kExtensions = /\.(cc|h|md|js|mjs|html|css|json|py|sh|txt|cmake|conf|sql)$|CMakeLists\.txt$/;
// The specification's name as a word (not as part of a longer name), or a path that leaves the
// repository; spelled in parts so that this file does not match itself.
const kName = ['S', 'P', 'E', 'C'].join('');
const kForeign = new RegExp(`(^|[^A-Za-z_])${kName}([^A-Za-z_]|$)|\\.\\./${'shared'}\\b`);

function* files(dir) {
  for (const name of readdirSync(dir)) {
    const path = join(dir, name);
    if (statSync(path).isDirectory()) {
      if (!kSkipDirs.has(name) && !name.startsWith('build')) yield* files(path);
    } else if (kExtensions.test(name)) {
      yield path;
    }
  }
}

test('no text names a document the repository does not contain', () => {
  const found = [];
  for (const path of files(root)) {
    const rel = relative(root, path);
    if (rel === 'package-lock.json' || rel.endsWith('/package-lock.json')) continue;
    readFileSync(path, 'utf8').split('\n').forEach((line, i) => {
      if (kForeign.test(line)) found.push(`${rel}:${i + 1}: ${line.trim().slice(0, 120)}`);
    });
  }
  assert.deepEqual(found, [], `references to documents outside the repository:\n${found.join('\n')}`);
});
