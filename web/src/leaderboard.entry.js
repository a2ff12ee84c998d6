// The leaderboard page (`/`): GET /api/v1/leaderboard?split=val|test as a sortable table with
// the summary metrics, one e_f(0.15) column per challenge filter, links to the method page,
// the paper and the code. The split is in the page URL (?split=val), test by default.
import { formatCell } from './format.js';
import { api, element, externalLink, formatTime, main, problem, renderHeader, start } from './site.js';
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

function filterValue(entry, name) {
  if (!Array.isArray(entry.filters)) return null;
  const found = entry.filters.find((f) => f && f.name === name);
  return found && typeof found['e_f_0.15'] === 'number' ? found['e_f_0.15'] : null;
}

// Column: {key, label, title?, value(entry) -> number|string|null, cell(entry) -> Node|string,
// numeric, descFirst}.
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
    list.push({
      key: `metric:${metric.key}`,
      label: String(metric.label ?? metric.key),
      title: `${metric.key} (${metric.higher_is_better ? 'higher' : 'lower'} is better)`,
      numeric: true,
      descFirst: metric.higher_is_better === true,
      value: (e) => (e.metrics && typeof e.metrics[metric.key] === 'number' ? e.metrics[metric.key] : null),
    });
  }
  for (const name of filterNames(board.entries)) {
    list.push({
      key: `filter:${name}`,
      label: name,
      title: `e_f(0.15) over the frames of the "${name}" challenge filter (higher is better)`,
      numeric: true,
      descFirst: true,
      value: (e) => filterValue(e, name),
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
    const button = element('button', '', column.label);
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
          td.textContent = c.numeric ? formatCell(value) : String(value ?? '');
          if (typeof value === 'number' && td.textContent !== String(value)) td.title = String(value);
          if (value === null || value === undefined) td.classList.add('na');
        }
        if (c.numeric) td.classList.add('num');
        if (c.wrap) td.classList.add('wrap');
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
        'submission per user and method, ranked by e_a(0.05m,5deg). Columns after the metrics: ' +
        'e_f(0.15) over the frames of each challenge filter (thresholds: docs/METRICS.md of the rio10 repository). Click a column ' +
        'header to sort.',
    ),
  );
  if (count === 0) {
    container.appendChild(element('p', '', 'No public scored submissions yet.'));
    return;
  }
  renderTable(board, container);
}

start(async () => {
  const root = main();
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
