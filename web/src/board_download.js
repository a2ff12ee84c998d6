// The leaderboard as a file: CSV built from the board JSON the page already has (one row per
// entry, full precision, empty cells where a value is missing or withheld), and download
// buttons that save a Blob (no server round trip, allowed by the pages' CSP).
import { element } from './site.js';

// A CSV field: quoted when it holds a comma, quote or line break. Text that a spreadsheet would
// run as a formula (= + - @, tab, carriage return first) is prefixed with an apostrophe.
function csvField(value) {
  if (value === null || value === undefined) return '';
  if (typeof value === 'number') return Number.isFinite(value) ? String(value) : '';
  let text = String(value);
  if (/^[=+\-@\t\r]/.test(text)) text = `'${text}`;
  return /[",\r\n]/.test(text) ? `"${text.replaceAll('"', '""')}"` : text;
}

function isoTime(seconds) {
  return typeof seconds === 'number' && Number.isFinite(seconds) ? new Date(seconds * 1000).toISOString() : '';
}

// Columns: rank, id, method, user, every metric key of board.metrics, `e_f_0.15:FILTER` per
// challenge filter, paper_url, code_url, created_at (ISO 8601 UTC).
export function boardCsv(board) {
  const entries = Array.isArray(board.entries) ? board.entries : [];
  const metricKeys = (Array.isArray(board.metrics) ? board.metrics : []).map((m) => String(m.key));
  const filters = [];
  for (const entry of entries) {
    for (const f of Array.isArray(entry.filters) ? entry.filters : []) {
      if (f && typeof f.name === 'string' && !filters.includes(f.name)) filters.push(f.name);
    }
  }
  const header = [
    'rank', 'id', 'method', 'user', ...metricKeys, ...filters.map((name) => `e_f_0.15:${name}`),
    'paper_url', 'code_url', 'created_at',
  ];
  const rows = entries.map((e) => {
    const metrics = e.metrics && typeof e.metrics === 'object' ? e.metrics : {};
    const byName = new Map((Array.isArray(e.filters) ? e.filters : []).filter((f) => f).map((f) => [f.name, f]));
    return [
      e.rank, e.id, e.method, e.user,
      ...metricKeys.map((k) => (typeof metrics[k] === 'number' ? metrics[k] : null)),
      ...filters.map((name) => {
        const value = byName.get(name)?.['e_f_0.15'];
        return typeof value === 'number' ? value : null;
      }),
      e.paper_url, e.code_url, isoTime(e.created_at),
    ];
  });
  return [header, ...rows].map((row) => row.map(csvField).join(',')).join('\r\n') + '\r\n';
}

// A button that saves the text as NAME: a Blob URL made on click and handed to a temporary
// <a download> (no blob: link stays in the page), revoked once the download has started.
export function downloadButton(label, name, type, makeText) {
  const button = element('button', 'rio10-link-button rio10-download', label);
  button.type = 'button';
  button.addEventListener('click', () => {
    const url = URL.createObjectURL(new Blob([makeText()], { type: `${type};charset=utf-8` }));
    const link = element('a');
    link.href = url;
    link.download = name;
    document.body.appendChild(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
  });
  return button;
}
