// report.html: reads the report document embedded as
// <script type="application/json" id="rio10-report"> and draws its sections (text, tables,
// charts). Every string from the document goes in through textContent, never as markup.
import { renderChart } from './charts.js';
import { columnDecimals, formatCell, isNumericCell } from './format.js';
import './report.css';

function element(tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  return node;
}

function asText(value) {
  return value === undefined || value === null ? '' : String(value);
}

function problem(message) {
  return element('p', 'rio10-problem', message);
}

function renderTable(table) {
  if (table === null || typeof table !== 'object' || !Array.isArray(table.rows)) {
    return problem('This table could not be shown: "rows" must be a list.');
  }
  const columns = Array.isArray(table.columns) ? table.columns.map(asText) : [];
  const width = Math.max(columns.length, ...table.rows.map((r) => (Array.isArray(r) ? r.length : 1)));
  const wrapper = element('div', 'rio10-table-wrapper');
  const node = element('table', 'rio10-table');
  if (columns.length > 0) {
    const head = node.createTHead().insertRow();
    for (let c = 0; c < width; ++c) {
      const th = element('th', c > 0 ? 'num' : '', columns[c] ?? '');
      th.scope = 'col';
      head.appendChild(th);
    }
  }
  // One number of decimals per column: table.decimals[c] when given, else from its numbers.
  const given = Array.isArray(table.decimals) ? table.decimals : [];
  const decimals = [];
  for (let c = 0; c < width; ++c) {
    const fixed = given[c];
    decimals.push(
      Number.isInteger(fixed) && fixed >= 0 && fixed <= 12
        ? fixed
        : columnDecimals(table.rows.map((r) => (Array.isArray(r) ? r[c] : c === 0 ? r : undefined))),
    );
  }
  const body = node.createTBody();
  for (const row of table.rows) {
    const cells = Array.isArray(row) ? row : [row];
    const tr = body.insertRow();
    for (let c = 0; c < width; ++c) {
      const value = cells[c];
      const td = tr.insertCell();
      td.textContent = c < cells.length ? formatCell(value, Number.isInteger(value) && decimals[c] === 0 ? undefined : decimals[c]) : '';
      if (typeof value === 'number' && td.textContent !== String(value)) td.title = String(value);
      if (c < cells.length && c > 0 && isNumericCell(value)) td.className = 'num';
      if (value === null) td.classList.add('na');
      if (value === 'withheld') td.classList.add('withheld');
    }
  }
  wrapper.appendChild(node);
  return wrapper;
}

function renderSection(section, index) {
  const node = element('section', 'rio10-section');
  node.id = `section-${index + 1}`;
  if (section === null || typeof section !== 'object') {
    node.appendChild(problem(`Section ${index + 1} is not an object.`));
    return node;
  }
  if (section.title !== undefined) node.appendChild(element('h2', '', asText(section.title)));
  if (section.text !== undefined && section.text !== null) {
    node.appendChild(element('p', 'rio10-text', asText(section.text)));
  }
  if (section.table !== undefined && section.table !== null) node.appendChild(renderTable(section.table));
  if (section.chart !== undefined && section.chart !== null) {
    try {
      renderChart(node, section.chart);
    } catch (error) {
      node.appendChild(problem(`This chart could not be drawn: ${error.message}`));
    }
  }
  return node;
}

function renderContents(sections, container) {
  const titled = sections
    .map((section, index) => ({ section, index }))
    .filter(({ section }) => section && typeof section === 'object' && section.title !== undefined);
  if (titled.length < 3) return;
  const nav = element('nav', 'rio10-contents');
  const list = element('ol');
  for (const { section, index } of titled) {
    const link = element('a', '', asText(section.title));
    link.href = `#section-${index + 1}`;
    list.appendChild(element('li')).appendChild(link);
  }
  nav.appendChild(list);
  container.appendChild(nav);
}

function renderReport(doc, container) {
  const header = element('header', 'rio10-header');
  header.appendChild(element('h1', '', asText(doc.title) || 'Report'));
  if (doc.subtitle !== undefined && doc.subtitle !== null) {
    header.appendChild(element('p', 'rio10-subtitle', asText(doc.subtitle)));
  }
  container.appendChild(header);
  if (!Array.isArray(doc.sections)) {
    container.appendChild(problem('This report has no "sections" list.'));
    return;
  }
  renderContents(doc.sections, container);
  doc.sections.forEach((section, index) => container.appendChild(renderSection(section, index)));
}

function main() {
  const container = document.getElementById('rio10-main') ?? document.body;
  const data = document.getElementById('rio10-report');
  if (!data) {
    container.appendChild(problem('This page holds no report document (#rio10-report).'));
    return;
  }
  let doc;
  try {
    doc = JSON.parse(data.textContent);
  } catch (error) {
    container.appendChild(problem(`The report document is not valid JSON: ${error.message}`));
    return;
  }
  if (doc === null || typeof doc !== 'object') {
    container.appendChild(problem('The report document is not a JSON object.'));
    return;
  }
  renderReport(doc, container);
  document.documentElement.dataset.rio10Rendered = 'true';  // for tests and print scripts
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', main);
else main();
