// The production setup (docs/SECURITY.md): a real `rio10 serve --http-threads 2` behind Debian's
// nginx running server/deploy/nginx/rio10.conf, attacked the way the review attacked the bare
// server: slow headers, header floods, many connections from one address, slow bodies, many
// clients at once. Each attack sent straight to rio10 stalls it (shown once per kind, cheaply
// with 2 HTTP threads); through nginx the other clients are served. The config is the
// repository's, with the ports and a 3 s header deadline substituted; nginx runs as the current
// user in a temporary prefix. Run by CTest as e2e/nginx_proxy_test; RIO10_EXE (default
// <source>/build/rio10), RIO10_NGINX (default /usr/sbin/nginx, installed by scripts/setup.sh).
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { connect, createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { after, before, test } from 'node:test';
import { fileURLToPath } from 'node:url';

const sourceDir = process.env.RIO10_SOURCE_DIR
  ? resolve(process.env.RIO10_SOURCE_DIR)
  : resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const rio10 = process.env.RIO10_EXE ?? join(sourceDir, 'build', 'rio10');
const nginx = process.env.RIO10_NGINX ?? '/usr/sbin/nginx';
const siteConf = join(sourceDir, 'server', 'deploy', 'nginx', 'rio10.conf');
const HEADER_DEADLINE_S = 3;
const HTTP_THREADS = 2;
// A test whose attack got through fails instead of waiting for the held connections.
const BOUNDED = { timeout: 30_000 };

let work;
let serve;
let rioPort;
let proxy;
let proxyPort;
let token;

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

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

// The repository's config with `from` replaced by `to`; each must occur exactly once, so a
// change of the shipped file that the test no longer covers fails here.
function substitute(text, replacements) {
  for (const [from, to] of replacements) {
    assert.equal(text.split(from).length - 1, 1, `${siteConf} must hold \`${from.trim()}\` once`);
    text = text.replace(from, to);
  }
  return text;
}

function startServe(args) {
  return new Promise((resolvePromise, reject) => {
    const child = spawn(rio10, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    const timer = setTimeout(() => reject(new Error(`rio10 serve did not start: ${err}`)), 30_000);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const match = /listening on http:\/\/127\.0\.0\.1:(\d+)\//.exec(out);
      if (match) {
        clearTimeout(timer);
        resolvePromise({ child, port: Number(match[1]) });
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

function stop(child) {
  if (!child || child.exitCode !== null || child.signalCode !== null) return Promise.resolve();
  return new Promise((r) => {
    child.once('exit', r);
    child.kill('SIGTERM');
  });
}

// One request on its own connection: {status, headers, body}, once the answer is whole (a peer
// still waiting for body bytes it refused is not waited for). `localAddress` (127.0.0.x) makes
// it come from another client address.
function request(port, { method = 'GET', path = '/healthz', headers = [], body = '', length, localAddress } = {}) {
  return new Promise((resolvePromise, reject) => {
    const socket = connect({ host: '127.0.0.1', port, localAddress });
    let text = '';
    let failure;
    const answer = () => {
      const end = text.indexOf('\r\n\r\n');
      const status = /^HTTP\/1\.[01] (\d{3})/.exec(text);
      if (!status || end < 0) return null;
      const fields = Object.fromEntries(text.slice(0, end).split('\r\n').slice(1).map((line) => {
        const colon = line.indexOf(':');
        return [line.slice(0, colon).toLowerCase(), line.slice(colon + 1).trim()];
      }));
      const size = Number(fields['content-length'] ?? NaN);
      return { status: Number(status[1]), headers: fields, body: text.slice(end + 4), whole: text.length - end - 4 === size };
    };
    socket.on('data', (chunk) => {
      text += chunk.toString('latin1');
      if (answer()?.whole) socket.destroy();
    });
    socket.on('error', (error) => {
      failure = error;
    });
    socket.on('close', () => {
      const got = answer();
      if (got) return resolvePromise(got);
      reject(failure ?? new Error(`no HTTP answer: ${JSON.stringify(text.slice(0, 200))}`));
    });
    const lines = [`${method} ${path} HTTP/1.1`, 'Host: rio10.test', 'Connection: close', ...headers];
    if (method === 'POST') lines.push(`Content-Length: ${length ?? Buffer.byteLength(body)}`);
    socket.write(`${lines.join('\r\n')}\r\n\r\n${body}`);
  });
}

const errorCode = (answer) => JSON.parse(answer.body).error.code;

// A client that sends `head`, then one `piece(i)` every `everyMs` until the peer closes or
// finish(rest) sends rest(piecesSent). `closed` resolves to {piecesSent, byUs, text};
// finish() to the answer's text.
function trickle(port, { head, piece, everyMs, localAddress }) {
  const socket = connect({ host: '127.0.0.1', port, localAddress });
  const state = { piecesSent: 0, byUs: false, text: '' };
  let timer;
  const connected = new Promise((r) => socket.once('connect', () => {
    socket.write(head);
    timer = setInterval(() => {
      if (socket.writable) socket.write(piece(state.piecesSent++));
    }, everyMs);
    r();
  }));
  socket.on('data', (chunk) => {
    state.text += chunk.toString('latin1');
  });
  socket.on('error', () => {});  // nginx resets a timed-out connection (reset_timedout_connection)
  const closed = new Promise((r) => socket.once('close', () => {
    clearInterval(timer);
    r(state);
  }));
  return {
    connected,
    closed,
    isOpen: () => !socket.destroyed,
    finish(rest) {
      clearInterval(timer);
      socket.write(rest(state.piecesSent));
      return closed.then(() => state.text);
    },
    stop() {
      clearInterval(timer);
      state.byUs = true;
      socket.destroy();
      return closed;
    },
  };
}

// A POST whose body of `length` bytes arrives one byte per 200 ms; finish() sends the rest.
function slowBody(port, path, localAddress, length = 4096) {
  const head = `POST ${path} HTTP/1.1\r\nHost: rio10.test\r\nConnection: close\r\n` +
    `Content-Type: application/x-www-form-urlencoded\r\nContent-Length: ${length}\r\n\r\n`;
  const client = trickle(port, { head, piece: () => 'a', everyMs: 200, localAddress });
  return { ...client, finish: () => client.finish((sent) => 'a'.repeat(length - sent)) };
}

// Resolves to 'pending' if `promise` has not settled within `ms`.
function stillPendingAfter(promise, ms) {
  return Promise.race([promise.then(() => 'answered', () => 'failed'), sleep(ms).then(() => 'pending')]);
}

// The bare server's weakness each proxied test relies on: `attackers` (HTTP_THREADS of them)
// hold every rio10 HTTP thread, so /healthz straight to rio10 waits until they leave.
async function assertDirectStall(attackers) {
  await Promise.all(attackers.map((a) => a.connected));
  await sleep(200);  // the pool takes them before the probe's connection
  const probe = request(rioPort);
  assert.equal(await stillPendingAfter(probe, 2000), 'pending', '/healthz answered although every rio10 thread was held');
  await Promise.all(attackers.map((a) => a.stop()));
  assert.equal((await probe).status, 200, 'rio10 answers once the slow clients leave');
}

function rio10PostCount(metricsText) {
  return [...metricsText.matchAll(/^rio10_http_requests_total\{method="POST",[^}]*\} (\d+)$/gm)]
    .reduce((sum, m) => sum + Number(m[1]), 0);
}

const rssKib = (pid) => Number(/^VmRSS:\s+(\d+) kB/m.exec(readFileSync(`/proc/${pid}/status`, 'utf8'))[1]);

before(async () => {
  if (!existsSync(nginx)) {
    throw new Error(`${nginx} not found: run scripts/setup.sh (it installs Debian's nginx)`);
  }
  work = mkdtempSync(join(tmpdir(), 'rio10-nginx-'));
  const world = join(work, 'world');
  const hidden = join(work, 'world.hidden');
  execFileSync(rio10, ['synth', '--out', world, '--hidden-gt', hidden, '--scenes', '1', '--rescans', '2',
    '--frames', '4', '--width', '64', '--quiet'], { stdio: 'pipe' });
  const db = join(work, 'board.sqlite');
  token = execFileSync(rio10, ['admin', '--db', db, 'add-user', 'alice'], { encoding: 'utf8', stdio: 'pipe' }).trim();
  serve = await startServe(['serve', '--data', world, '--hidden-gt', hidden, '--db', db,
    '--store', join(work, 'store'), '--port', '0', '--http-threads', String(HTTP_THREADS), '--workers', '0',
    '--no-web', '--quiet']);
  rioPort = serve.port;

  proxyPort = await freePort();
  const prefix = join(work, 'nginx');
  mkdirSync(prefix);
  writeFileSync(join(prefix, 'rio10.conf'), substitute(readFileSync(siteConf, 'utf8'), [
    ['server 127.0.0.1:8010;', `server 127.0.0.1:${rioPort};`],
    ['\n    listen 80 backlog=511;', `\n    listen 127.0.0.1:${proxyPort} backlog=511;`],
    ['client_header_timeout 10s;', `client_header_timeout ${HEADER_DEADLINE_S}s;`],
  ]));
  // Workers run as the user running the test (as root, `user` keeps them root).
  const user = process.getuid() === 0 ? 'user root;\n' : '';
  writeFileSync(join(prefix, 'nginx.conf'), `${user}worker_processes 1;
events { worker_connections 1024; }
http {
  access_log ${prefix}/access.log;
  client_body_temp_path ${prefix}/client_body;
  proxy_temp_path ${prefix}/proxy;
  fastcgi_temp_path ${prefix}/fastcgi;
  uwsgi_temp_path ${prefix}/uwsgi;
  scgi_temp_path ${prefix}/scgi;
  include ${prefix}/rio10.conf;
}
`);
  const errorLog = join(prefix, 'error.log');
  proxy = spawn(nginx, ['-p', prefix, '-c', join(prefix, 'nginx.conf'), '-e', errorLog,
    '-g', `daemon off; pid ${prefix}/nginx.pid;`], { stdio: 'ignore' });
  for (let i = 0; ; ++i) {
    const up = await request(proxyPort).then((r) => r.status === 200, () => false);
    if (up) break;
    if (proxy.exitCode !== null || i === 100) {
      const log = existsSync(errorLog) ? readFileSync(errorLog, 'utf8') : '';
      throw new Error(`nginx did not start (exit ${proxy.exitCode}): ${log}`);
    }
    await sleep(100);
  }
});

after(async () => {
  await stop(proxy);
  await stop(serve?.child);
  if (work) rmSync(work, { recursive: true, force: true });
});

const slowHeaders = (port, i) => trickle(port, {
  head: 'GET /healthz HTTP/1.1\r\nHost: rio10.test\r\n',
  piece: (n) => `X-Slow-${i}-${n}: 1\r\n`,
  everyMs: 500,
});

test('slow headers straight to rio10 hold its threads: /healthz waits', BOUNDED, async () => {
  await assertDirectStall(Array.from({ length: HTTP_THREADS }, (_, i) => slowHeaders(rioPort, i)));
});

test('through nginx, /healthz answers while 130 clients trickle header lines, and nginx closes them at the header deadline', BOUNDED, async () => {
  const attackers = Array.from({ length: 130 }, (_, i) => slowHeaders(proxyPort, i));
  await Promise.all(attackers.map((a) => a.connected));
  try {
    for (let i = 0; i < 3; ++i) {
      const answer = await request(proxyPort);
      assert.equal(answer.status, 200);
      assert.equal(attackers.filter((a) => a.isOpen()).length, 130, 'answered while every slow client is connected');
    }
  } catch (error) {
    await Promise.all(attackers.map((a) => a.stop()));
    throw error;
  }
  // A header line every 0.5 s would keep a per-read timeout from ever firing; nginx's deadline
  // covers the whole header.
  const ends = await Promise.all(attackers.map((a) => a.closed));
  for (const end of ends) {
    assert.equal(end.byUs, false, 'closed by nginx');
    assert.equal(end.text, '', 'no answer to an unfinished header');
    assert.ok(end.piecesSent >= 2, `still sending when closed (${end.piecesSent} lines)`);
  }
});

test('header floods get a 431 JSON answer from nginx and never reach rio10', BOUNDED, async () => {
  const metrics = async () => (await request(rioPort, { path: '/metrics' })).body;
  const postsBefore = rio10PostCount(await metrics());
  const rssBefore = rssKib(serve.child.pid);
  const floods = [
    Array.from({ length: 500_000 }, (_, i) => `X-Flood-${i}: 1`),  // the review's 500,000 headers
    Array.from({ length: 98 }, (_, i) => `X-H${i}: 1`),  // with Host, Connection, Content-Length: 101
    [`Cookie: ${'c'.repeat(64 << 10)}`],  // one line over 8 KiB
  ];
  for (const headers of floods) {
    const answer = await request(proxyPort, { method: 'POST', path: '/api/v1/login', headers });
    assert.equal(answer.status, 431, `${headers.length} headers`);
    assert.equal(errorCode(answer), 'header_too_large');
  }
  const longLine = await request(proxyPort, { path: `/${'a'.repeat(9000)}` });
  assert.equal(longLine.status, 414);
  assert.equal(errorCode(longLine), 'uri_too_long');
  const fine = await request(proxyPort, { headers: Array.from({ length: 98 }, (_, i) => `X-H${i}: 1`) });
  assert.equal(fine.status, 200, '100 headers (with Host, Connection) are within the limit');
  assert.equal(rio10PostCount(await metrics()), postsBefore, 'no flood reached rio10');
  const grownMib = (rssKib(serve.child.pid) - rssBefore) / 1024;
  assert.ok(grownMib < 32, `rio10's RSS grew by ${grownMib.toFixed(1)} MiB`);
});

test('body limits are rio10\'s (64 KiB, 64 MiB for the upload); nginx refuses larger bodies with JSON', BOUNDED, async () => {
  const post = (path, body, length) => request(proxyPort, { method: 'POST', path, body, length });
  assert.equal((await post('/api/v1/held', 'a'.repeat(64 << 10))).status, 404, 'reaches rio10');
  const small = await post('/api/v1/held', 'a'.repeat((64 << 10) + 1));
  assert.equal(small.status, 413);
  assert.match(small.body, /"payload_too_large".*over the limit/, 'from nginx');
  // With a token: rio10 answers an anonymous upload before reading its body (see
  // docs/SECURITY.md on that answer behind nginx).
  const upload = await request(proxyPort, { method: 'POST', path: '/api/v1/submissions?split=val&method=probe',
    headers: [`Authorization: Bearer ${token}`], body: `${'not a pose file '.repeat(1 << 10)}\n`.repeat(8) });  // few lines: within the line bound
  assert.equal(upload.status, 422, 'a 128 KiB upload reaches rio10');
  assert.equal(errorCode(upload), 'validation_failed');
  const huge = await post('/api/v1/submissions', '', (64 << 20) + 1);
  assert.equal(huge.status, 413, 'refused on its Content-Length, before any body byte');
  assert.match(huge.body, /"payload_too_large".*over the limit/);
});

test('slow bodies straight to rio10 hold its threads: /healthz waits', BOUNDED, async () => {
  await assertDirectStall(Array.from({ length: HTTP_THREADS }, () => slowBody(rioPort, '/api/v1/login')));
});

test('through nginx, slow bodies do not occupy rio10: another client is served, then the bodies reach rio10 whole', BOUNDED, async () => {
  const slow = Array.from({ length: HTTP_THREADS + 1 }, () => slowBody(proxyPort, '/api/v1/login', '127.0.0.6'));
  await Promise.all(slow.map((s) => s.connected));
  await sleep(500);
  const other = request(proxyPort, { path: '/api/v1/leaderboard?split=val', localAddress: '127.0.0.7' });
  if (await stillPendingAfter(other, 10_000) === 'pending') {
    await Promise.all(slow.map((s) => s.stop()));
    assert.fail('the slow bodies held every rio10 thread');
  }
  assert.equal((await other).status, 200);
  assert.ok(slow.every((s) => s.isOpen()), 'served while the slow bodies are still arriving');
  for (const text of await Promise.all(slow.map((s) => s.finish()))) {
    assert.match(text, /^HTTP\/1\.1 403 /, 'rio10 answered the completed body');
    assert.match(text, /"csrf_failed"/);
  }
});

test('more connections from one address than limit_conn allows get a 429; other addresses are served', BOUNDED, async () => {
  const limit = Number(/limit_conn rio10_per_address (\d+);/.exec(readFileSync(siteConf, 'utf8'))[1]);
  const held = Array.from({ length: limit }, () => slowBody(proxyPort, '/api/v1/held', '127.0.0.4'));
  await Promise.all(held.map((h) => h.connected));
  let refused;
  for (let i = 0; i < 30 && refused?.status !== 429; ++i) {
    if (i > 0) await sleep(100);  // until nginx has read the held requests' headers
    refused = await request(proxyPort, { localAddress: '127.0.0.4' });
  }
  if (refused.status !== 429) await Promise.all(held.map((h) => h.stop()));
  assert.equal(refused.status, 429, refused.body);
  assert.equal(errorCode(refused), 'too_many_requests');
  assert.ok(refused.headers['retry-after'], 'Retry-After');
  const other = await request(proxyPort, { localAddress: '127.0.0.5' });
  assert.equal(other.status, 200, 'another address is served meanwhile');
  assert.ok(held.every((h) => h.isOpen()));
  for (const text of await Promise.all(held.map((h) => h.finish()))) {
    assert.match(text, /^HTTP\/1\.1 404 /, 'each held request reached rio10 once its body was whole');
  }
});

test('sign-ins from one address are rate-limited by nginx (429 JSON), rio10 answers the rest', BOUNDED, async () => {
  const answers = await Promise.all(Array.from({ length: 12 }, () =>
    request(proxyPort, { method: 'POST', path: '/api/v1/login', body: 'name=a&password=b', localAddress: '127.0.0.8',
      headers: ['Content-Type: application/x-www-form-urlencoded'] })));
  const codes = answers.map(errorCode);
  assert.ok(codes.includes('csrf_failed'), `rio10 answered some: ${codes}`);
  assert.ok(codes.filter((c) => c === 'too_many_requests').length >= 4, `nginx refused the burst: ${codes}`);
  assert.deepEqual([...new Set(codes)].sort(), ['csrf_failed', 'too_many_requests']);
});

test('nginx listens with a backlog of 511 and serves 50 clients at once', BOUNDED, async () => {
  const somaxconn = Number(readFileSync('/proc/sys/net/core/somaxconn', 'utf8'));
  const listing = execFileSync('ss', ['-Hltn', `sport = :${proxyPort}`], { encoding: 'utf8' });
  const backlog = Number(listing.trim().split(/\s+/)[2]);
  assert.equal(backlog, Math.min(511, somaxconn), listing);
  const answers = await Promise.all(Array.from({ length: 50 }, (_, i) =>
    request(proxyPort, { localAddress: `127.0.0.${20 + (i % 5)}` })));
  assert.deepEqual([...new Set(answers.map((a) => a.status))], [200]);
});
