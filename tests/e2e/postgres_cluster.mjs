// A PostgreSQL server for the node end-to-end tests, as tests/testing/postgres_cluster.cc
// starts one for the C++ tests: Debian's binaries (the newest /usr/lib/postgresql/N/bin, or
// RIO10_POSTGRES_BIN) run a cluster in a temporary folder, listening only on a Unix socket
// inside it, as `nobody` (through runuser) when the tests run as root, since initdb refuses
// root. stop() ends it; a watchdog process stops it too if this process dies first (a CTest
// timeout kills without running any hook). Without the binaries startPostgresCluster() answers
// { skipReason } and the caller skips, printing the reason.
import { execFileSync, spawn } from 'node:child_process';
import { chmodSync, chownSync, existsSync, mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { join } from 'node:path';

const kNoBinaries =
  'PostgreSQL server binaries not found (no /usr/lib/postgresql/N/bin/initdb; install ' +
  "Debian's postgresql package or set RIO10_POSTGRES_BIN): the PostgreSQL cases are skipped";

const hasServerBinaries = (bin) =>
  ['initdb', 'pg_ctl', 'postgres', 'createdb', 'psql'].every((b) => existsSync(join(bin, b)));

function findBinaries() {
  const chosen = process.env.RIO10_POSTGRES_BIN;
  if (chosen) return hasServerBinaries(chosen) ? chosen : null;
  const root = '/usr/lib/postgresql';
  if (!existsSync(root)) return null;
  const versions = readdirSync(root).filter((v) => hasServerBinaries(join(root, v, 'bin')))
    .sort((a, b) => Number(a) - Number(b));
  return versions.length > 0 ? join(root, versions.at(-1), 'bin') : null;
}

const asRoot = process.getuid?.() === 0;

// [command, args] running `program` as the server's user.
function asServerUser(program, args) {
  return asRoot ? ['runuser', ['-u', 'nobody', '--', program, ...args]] : [program, args];
}

function quote(text) {
  return `'${text.replaceAll("'", "'\\''")}'`;
}

export async function startPostgresCluster() {
  const bin = findBinaries();
  if (!bin) {
    const chosen = process.env.RIO10_POSTGRES_BIN;
    return { skipReason: chosen ? `${kNoBinaries} (RIO10_POSTGRES_BIN=${chosen})` : kNoBinaries };
  }
  const root = mkdtempSync('/tmp/rio10-pg-e2e-');
  const data = join(root, 'data');
  const log = join(root, 'server.log');
  if (asRoot) {
    const uid = Number(execFileSync('id', ['-u', 'nobody'], { encoding: 'utf8' }));
    const gid = Number(execFileSync('id', ['-g', 'nobody'], { encoding: 'utf8' }));
    chownSync(root, uid, gid);
  }
  chmodSync(root, 0o700);
  const run = (program, args) => {
    const [command, full] = asServerUser(program, args);
    return execFileSync(command, full, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  };
  const pgCtl = join(bin, 'pg_ctl');
  const stopArgs = ['-D', data, '-m', 'immediate', '-w', 'stop'];
  try {
    run(join(bin, 'initdb'), ['-D', data, '-U', 'rio10', '-A', 'trust', '-E', 'UTF8', '--locale=C',
      '--no-sync']);
    // Unix socket only (no TCP port to collide with); fsync off (nothing crashes the machine).
    run(pgCtl, ['-D', data, '-l', log, '-w', '-t', '60', '-o',
      `-k ${root} -c listen_addresses= -c fsync=off -c full_page_writes=off -c max_connections=200`,
      'start']);
  } catch (error) {
    const serverLog = existsSync(log) ? readFileSync(log, 'utf8') : '';
    rmSync(root, { recursive: true, force: true });
    throw new Error(`the PostgreSQL test server did not start: ${error.stderr ?? error}\n${serverLog}`);
  }
  const [stopCommand, stopFull] = asServerUser(pgCtl, stopArgs);
  const watchdog = spawn('sh', ['-c',
    `while kill -0 ${process.pid} 2>/dev/null; do sleep 1; done; ` +
    `${[stopCommand, ...stopFull].map(quote).join(' ')} >/dev/null 2>&1; rm -rf ${quote(root)}`],
  { detached: true, stdio: 'ignore' });
  watchdog.unref();
  let databases = 0;
  let running = true;
  const uriOf = (name) => `postgresql://rio10@/${name}?host=${root}`;
  return {
    socketDir: root,
    // A new, empty database: its libpq URI.
    newDatabase() {
      const name = `rio10_e2e_${process.pid}_${++databases}`;
      execFileSync(join(bin, 'createdb'), ['-h', root, '-U', 'rio10', name], { stdio: 'pipe' });
      return uriOf(name);
    },
    // The rows of `sql` as psql -At prints them (columns split by '|').
    query(uri, sql) {
      return execFileSync(join(bin, 'psql'), ['-X', '-At', '-v', 'ON_ERROR_STOP=1', '-d', uri, '-c', sql],
        { encoding: 'utf8' }).trim();
    },
    // Stops the server and removes its folder (synchronous: usable in an exit handler).
    stop() {
      if (!running) return;
      running = false;
      try {
        run(pgCtl, stopArgs);
      } finally {
        try { process.kill(watchdog.pid); } catch { /* already gone */ }
        rmSync(root, { recursive: true, force: true });
      }
    },
  };
}
