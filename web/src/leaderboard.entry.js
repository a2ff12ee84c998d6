// The leaderboard page (`/`): GET /api/v1/leaderboard?split=val|test as a sortable table with
// the summary metrics, one DCRE(0.15) column per challenge filter, links to the method page,
// the paper and the code, and the board as CSV or JSON. The split is in the page URL
// (?split=val), test by default. The table scrolls inside its box (both scroll bars in view)
// with the header row and the method column kept in view.
import { boardCsv, downloadButton } from './board_download.js';
import { formatCell } from './format.js';
import {
  METRICS,
  METRICS_DOC,
  api,
  element,
  externalLink,
  formatTime,
  main,
  metricHeading,
  problem,
  renderHeader,
  start,
  withheldReason,
} from './site.js';
import './site.css';

const SPLITS = ['test', 'val'];

function currentSplit() {
  const split = new URLSearchParams(window.location.search).get('split');
  return SPLITS.includes(split) ? split : 'test';
}

function filterNames(entries) {
  const names = [];
  for (const entry of entries) {
    if (!Array.isArray(entry.filters)) continue;
    for (const f of entry.filters) {
      if (f && typeof f.name === 'string' && !names.includes(f.name)) names.push(f.name);
    }
  }
  return names;
}

function filterOf(entry, name) {
  if (!Array.isArray(entry.filters)) return null;
  return entry.filters.find((f) => f && f.name === name) ?? null;
}

function filterValue(entry, name) {
  const found = filterOf(entry, name);
  return found && typeof found['e_f_0.15'] === 'number' ? found['e_f_0.15'] : null;
}

// Column: {key, label, symbol?, title?, value(entry) -> number|string|null, cell(entry) ->
// Node|string, withheld(entry) -> reason|null, decimals, numeric, descFirst}.
function columns(board) {
  const list = [
    { key: 'rank', label: '#', numeric: true, descFirst: false, value: (e) => e.rank },
    {
      key: 'method',
      label: 'Method',
      value: (e) => String(e.method ?? ''),
      cell: (e) => {
        const link = element('a', 'rio10-method', String(e.method ?? ''));
        link.href = `/method/${encodeURIComponent(e.id)}`;
        return link;
      },
      wrap: true,
    },
    { key: 'user', label: 'User', value: (e) => String(e.user ?? '') },
  ];
  for (const metric of Array.isArray(board.metrics) ? board.metrics : []) {
    const known = METRICS.find((m) => m.key === metric.key);
    list.push({
      key: `metric:${metric.key}`,
      label: known ? known.label : String(metric.label ?? metric.key),
      symbol: known ? known.symbol : undefined,
      title: `${metric.key} (${metric.higher_is_better ? 'higher' : 'lower'} is better)`,
      numeric: true,
      decimals: known ? known.decimals : undefined,
      descFirst: metric.higher_is_better === true,
      value: (e) => (e.metrics && typeof e.metrics[metric.key] === 'number' ? e.metrics[metric.key] : null),
      withheld: (e) => withheldReason(e.metrics, metric.key),
    });
  }
  for (const name of filterNames(board.entries)) {
    list.push({
      key: `filter:${name}`,
      label: name,
      symbol: 'DCRE(0.15)',
      title: `DCRE(0.15) (e_f(0.15)) over the frames of the "${name}" challenge filter (higher is better)`,
      numeric: true,
      decimals: 4,
      descFirst: true,
      value: (e) => filterValue(e, name),
      withheld: (e) => withheldReason(filterOf(e, name), undefined),
    });
  }
  list.push(
    { key: 'paper', label: 'Paper', value: (e) => String(e.paper_url ?? ''), cell: (e) => externalLink(e.paper_url, 'paper') ?? '' },
    { key: 'code', label: 'Code', value: (e) => String(e.code_url ?? ''), cell: (e) => externalLink(e.code_url, 'code') ?? '' },
    {
      key: 'submitted',
      label: 'Submitted',
      value: (e) => (typeof e.created_at === 'number' ? e.created_at : null),
      cell: (e) => formatTime(e.created_at),
      descFirst: true,
    },
  );
  return list;
}

// Missing values sort last in either direction.
function compareBy(column, direction) {
  return (a, b) => {
    const x = column.value(a);
    const y = column.value(b);
    const xMissing = x === null || x === undefined || x === '';
    const yMissing = y === null || y === undefined || y === '';
    if (xMissing || yMissing) return xMissing === yMissing ? a.rank - b.rank : xMissing ? 1 : -1;
    let order;
    if (typeof x === 'number' && typeof y === 'number') order = x - y;
    else order = String(x).localeCompare(String(y));
    return order === 0 ? a.rank - b.rank : direction === 'ascending' ? order : -order;
  };
}

function renderTable(board, container) {
  const cols = columns(board);
  const entries = Array.isArray(board.entries) ? board.entries.slice() : [];
  const state = { key: 'rank', direction: 'ascending' };
  const wrapper = element('div', 'rio10-table-wrapper');
  const table = element('table', 'rio10-table rio10-leaderboard');
  const headRow = table.createTHead().insertRow();
  const body = table.createTBody();
  const headers = cols.map((column) => {
    const th = element('th', column.numeric ? 'num' : '');
    th.scope = 'col';
    th.dataset.key = column.key;
    if (column.key === 'method') th.classList.add('rio10-sticky');
    const button = element('button');
    button.append(metricHeading(column.label, column.symbol));
    button.type = 'button';
    if (column.title) button.title = column.title;
    button.addEventListener('click', () => {
      if (state.key === column.key) {
        state.direction = state.direction === 'ascending' ? 'descending' : 'ascending';
      } else {
        state.key = column.key;
        state.direction = column.descFirst ? 'descending' : 'ascending';
      }
      draw();
    });
    th.appendChild(button);
    headRow.appendChild(th);
    return th;
  });
  function draw() {
    const column = cols.find((c) => c.key === state.key);
    entries.sort(compareBy(column, state.direction));
    headers.forEach((th, i) => {
      if (cols[i].key === state.key) th.setAttribute('aria-sort', state.direction);
      else th.removeAttribute('aria-sort');
    });
    body.replaceChildren();
    for (const entry of entries) {
      const tr = body.insertRow();
      tr.dataset.id = String(entry.id);
      for (const c of cols) {
        const td = tr.insertCell();
        if (c.cell) {
          const content = c.cell(entry);
          if (content instanceof Node) td.appendChild(content);
          else td.textContent = content;
        } else {
          const value = c.value(entry);
          const reason = value === null && c.withheld ? c.withheld(entry) : null;
          if (reason !== null) {
            td.textContent = 'withheld';
            td.title = `withheld (${reason})`;
            td.classList.add('withheld');
          } else {
            td.textContent = c.numeric ? formatCell(value, c.decimals) : String(value ?? '');
            if (typeof value === 'number' && td.textContent !== String(value)) td.title = String(value);
            if (value === null || value === undefined) td.classList.add('na');
          }
        }
        if (c.numeric) td.classList.add('num');
        if (c.wrap) td.classList.add('wrap');
        if (c.key === 'method') td.classList.add('rio10-sticky');
      }
    }
  }
  draw();
  wrapper.appendChild(table);
  container.appendChild(wrapper);
}

async function renderBoard(split, container) {
  container.replaceChildren(element('p', 'rio10-note', 'Loading...'));
  let board;
  try {
    board = await api('GET', `/api/v1/leaderboard?split=${encodeURIComponent(split)}`);
  } catch (error) {
    container.replaceChildren(problem(`The leaderboard could not be loaded: ${error.message}`));
    return;
  }
  container.replaceChildren();
  const count = Array.isArray(board.entries) ? board.entries.length : 0;
  container.appendChild(
    element(
      'p',
      'rio10-note',
      `${count} ${count === 1 ? 'entry' : 'entries'} on the ${split} split: the best public, scored ` +
        'submission per user and method, ranked by Pose(0.05 m, 5 deg) (e_a: the fraction of frames ' +
        'within 0.05 m and 5 deg). Columns after the metrics: DCRE(0.15) over the frames of each ' +
        `challenge filter (metrics and thresholds: ${METRICS_DOC}). "withheld": a test value over ` +
        'too few frames (hover for the reason). Click a column header to sort.',
    ),
  );
  if (count === 0) {
    container.appendChild(element('p', '', 'No public scored submissions yet.'));
    return;
  }
  const downloads = element('p', 'rio10-downloads', 'Download this board: ');
  downloads.append(
    downloadButton('CSV', `rio10-leaderboard-${split}.csv`, 'text/csv', () => boardCsv(board)),
    ', ',
    downloadButton('JSON', `rio10-leaderboard-${split}.json`, 'application/json', () => `${JSON.stringify(board, null, 1)}\n`),
    ' (the answer of ',
    element('code', '', `GET /api/v1/leaderboard?split=${split}`),
    ').',
  );
  container.appendChild(downloads);
  renderTable(board, container);
}

start(async () => {
  const root = main();
  root.classList.add('rio10-wide');
  const header = renderHeader('/');
  root.appendChild(element('h1', '', 'RIO10 camera re-localization leaderboard'));
  const switcher = element('div', 'rio10-switch');
  switcher.setAttribute('role', 'group');
  switcher.setAttribute('aria-label', 'split');
  const content = element('div', 'rio10-board');
  let split = currentSplit();
  const buttons = SPLITS.map((name) => {
    const button = element('button', '', name === 'test' ? 'test split' : 'val split');
    button.type = 'button';
    button.dataset.split = name;
    button.addEventListener('click', async () => {
      if (split === name) return;
      split = name;
      const url = new URL(window.location.href);
      url.searchParams.set('split', name);
      window.history.replaceState(null, '', url);
      buttons.forEach((b) => b.setAttribute('aria-pressed', String(b.dataset.split === split)));
      document.documentElement.dataset.rio10Rendered = 'false';
      await renderBoard(split, content);
      document.documentElement.dataset.rio10Rendered = 'true';
    });
    return button;
  });
  buttons.forEach((b) => b.setAttribute('aria-pressed', String(b.dataset.split === split)));
  switcher.append(...buttons);
  root.append(switcher, content);
  await Promise.all([header, renderBoard(split, content)]);
});
