// Shared code of the leaderboard pages (served by `rio10 serve`, docs/WEB.md): DOM building
// with textContent only, the JSON API client (same origin, session cookie, CSRF header on
// state-changing requests), the page header with the signed-in user, and URL checks.
// Every string from the API is user-supplied and goes into the page as text, never as markup.

export function element(tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined && text !== null) node.textContent = String(text);
  return node;
}

export function problem(message) {
  return element('p', 'rio10-problem', message);
}

// `url` if it is an absolute http(s) URL, else null: javascript:, data:, relative or malformed
// URLs never become links (the server checks this too; the page does not rely on it).
export function safeHttpUrl(url) {
  if (typeof url !== 'string' || url === '') return null;
  let parsed;
  try {
    parsed = new URL(url);
  } catch {
    return null;
  }
  if (parsed.protocol !== 'https:' && parsed.protocol !== 'http:') return null;
  return parsed.href;
}

// A link to an external page when the URL is safe, else the URL as plain text (or nothing).
export function externalLink(url, label) {
  const href = safeHttpUrl(url);
  if (href === null) {
    return typeof url === 'string' && url !== '' ? element('span', 'rio10-unsafe-url', url) : null;
  }
  const link = element('a', '', label ?? url);
  link.href = href;
  link.rel = 'noopener noreferrer nofollow';
  link.target = '_blank';
  return link;
}

// A same-site page path for redirects after sign-in ("/mine", not "//evil" or "https://...").
export function safeLocalPath(path, fallback) {
  if (typeof path !== 'string' || !/^\/(?![/\\])[A-Za-z0-9/_?=&.%-]*$/.test(path)) return fallback;
  return path;
}

export function formatTime(seconds) {
  if (typeof seconds !== 'number' || !Number.isFinite(seconds)) return '';
  return new Date(seconds * 1000).toISOString().replace('T', ' ').slice(0, 16) + ' UTC';
}

export class ApiError extends Error {
  constructor(status, body) {
    const error = body && typeof body === 'object' ? body.error : undefined;
    super(error && typeof error.message === 'string' ? error.message : `HTTP ${status}`);
    this.status = status;
    this.code = error && typeof error.code === 'string' ? error.code : 'http_error';
    this.body = body;
  }
}

let session = null;  // {user, csrf_token} once loaded

// GET /api/v1/session: the signed-in user (or null) and the CSRF token of the session (or the
// pre-login token, also set as a cookie for the double-submit check of POST /api/v1/login).
export async function loadSession() {
  if (session === null) session = await api('GET', '/api/v1/session');
  return session;
}

// One API call. `body`: an object (sent as JSON) or FormData. Resolves to the parsed JSON (or
// null for 204); rejects with ApiError carrying the status and the JSON error body.
export async function api(method, path, body) {
  const headers = { Accept: 'application/json' };
  let payload;
  if (body instanceof FormData) {
    payload = body;
  } else if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    payload = JSON.stringify(body);
  }
  if (method !== 'GET' && session !== null && typeof session.csrf_token === 'string') {
    headers['X-CSRF-Token'] = session.csrf_token;
  }
  const response = await fetch(path, {
    method,
    headers,
    body: payload,
    credentials: 'same-origin',
    cache: 'no-store',
  });
  let parsed = null;
  if (response.status !== 204) {
    const text = await response.text();
    try {
      parsed = text === '' ? null : JSON.parse(text);
    } catch {
      parsed = { error: { code: 'bad_response', message: `HTTP ${response.status}: ${text.slice(0, 200)}` } };
    }
  }
  if (!response.ok) throw new ApiError(response.status, parsed);
  return parsed;
}

function navLink(href, text, current) {
  const link = element('a', href === current ? 'current' : '', text);
  link.href = href;
  return link;
}

// The page header: title, navigation, the signed-in user with a sign-out button.
export async function renderHeader(current) {
  const header = document.getElementById('rio10-header');
  if (!header) return null;
  header.replaceChildren();
  const brand = element('a', 'rio10-brand', 'RIO10 leaderboard');
  brand.href = '/';
  header.appendChild(brand);
  const nav = element('nav', 'rio10-nav');
  nav.append(
    navLink('/', 'Leaderboard', current),
    navLink('/upload', 'Upload', current),
    navLink('/mine', 'My submissions', current),
  );
  header.appendChild(nav);
  const who = element('span', 'rio10-who');
  header.appendChild(who);
  let info = null;
  try {
    info = await loadSession();
  } catch (error) {
    who.textContent = `session unknown: ${error.message}`;
    return null;
  }
  if (info && typeof info.user === 'string') {
    who.append(element('span', 'rio10-user', info.user), ' ');
    const out = element('button', 'rio10-link-button', 'Sign out');
    out.type = 'button';
    out.addEventListener('click', async () => {
      try {
        await api('POST', '/api/v1/logout', {});
      } finally {
        window.location.assign('/');
      }
    });
    who.appendChild(out);
  } else {
    const here = window.location.pathname + window.location.search;
    who.appendChild(navLink(`/login?next=${encodeURIComponent(here)}`, 'Sign in', ''));
  }
  return info;
}

export function main() {
  return document.getElementById('rio10-main') ?? document.body;
}

// Runs the page's start function once the DOM is ready; marks <html data-rio10-rendered> when
// done (tests wait for it) and shows a failure instead of a blank page.
export function start(run) {
  const go = async () => {
    try {
      await run();
    } catch (error) {
      main().appendChild(problem(`This page failed: ${error.message}`));
    }
    document.documentElement.dataset.rio10Rendered = 'true';
  };
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', go);
  else go();
}

export function statusBadge(status) {
  const known = ['queued', 'running', 'finished', 'failed'];
  return element('span', `rio10-status ${known.includes(status) ? status : 'unknown'}`, status);
}

// Table with a header row; `rows` are arrays of strings or Nodes.
export function simpleTable(columns, rows, numericFrom = 1) {
  const wrapper = element('div', 'rio10-table-wrapper');
  const table = element('table', 'rio10-table');
  const head = table.createTHead().insertRow();
  columns.forEach((name, c) => {
    const th = element('th', c >= numericFrom ? 'num' : '', name);
    th.scope = 'col';
    head.appendChild(th);
  });
  const body = table.createTBody();
  for (const row of rows) {
    const tr = body.insertRow();
    row.forEach((value, c) => {
      const td = tr.insertCell();
      if (value instanceof Node) td.appendChild(value);
      else td.textContent = value === null || value === undefined ? '' : String(value);
      if (c >= numericFrom) td.className = 'num';
    });
  }
  wrapper.appendChild(table);
  return wrapper;
}

// The summary metrics of summary.json "metrics" (docs/METRICS.md), in leaderboard order:
// `label` is the name people know from the thesis and the RIO10 leaderboard, `symbol` the
// summary's own, `decimals` the fixed decimals of its column.
export const METRICS = [
  { key: 'e_a_0.05m_5deg', label: 'Pose(0.05 m, 5 deg)', symbol: 'e_a', decimals: 4, higherIsBetter: true },
  { key: 'e_f_0.05', label: 'DCRE(0.05)', symbol: 'e_f(0.05)', decimals: 4, higherIsBetter: true },
  { key: 'e_f_0.15', label: 'DCRE(0.15)', symbol: 'e_f(0.15)', decimals: 4, higherIsBetter: true },
  { key: 'median_dt_m', label: 'median dt (m)', symbol: 'dt', decimals: 3, higherIsBetter: false },
  { key: 'median_dr_deg', label: 'median dr (deg)', symbol: 'dr', decimals: 2, higherIsBetter: false },
  { key: 'na', label: 'N/A', symbol: 'na', decimals: 4, higherIsBetter: false },
  { key: 'outlier_a_0.5m_25deg', label: 'Outlier(0.5 m, 25 deg)', symbol: 'outlier_a', decimals: 4, higherIsBetter: false },
  { key: 'outlier_f_0.5', label: 'Outlier(0.5)', symbol: 'outlier_f', decimals: 4, higherIsBetter: false },
];

// Where the metrics are defined, for the pages' notes.
export const METRICS_DOC = 'docs/METRICS.md of the rio10 repository';

// A header cell's content: the known name and, smaller below, the summary's symbol.
export function metricHeading(label, symbol) {
  const box = document.createDocumentFragment();
  box.append(element('span', 'rio10-head-name', label));
  if (symbol && symbol !== label) box.append(element('span', 'rio10-head-symbol', symbol));
  return box;
}

// The reason a null value is withheld (a public release), or null.
export function withheldReason(container, key) {
  const reasons = container && typeof container === 'object' ? container.withheld : undefined;
  if (typeof reasons === 'string') return reasons;
  if (reasons && typeof reasons === 'object' && typeof reasons[key] === 'string') return reasons[key];
  return null;
}
