// The object-aligned failures of a summary (summary.json `object_aligned`, docs/METRICS.md,
// thesis Tbl. 8.2) on the method page: the fraction of all ground-truth frames localized with
// respect to a moved object rather than the scene, overall and per scene, as report.html shows
// it (eval/scoring/object_aligned_summary.cc). Not available reads "N/A" with the reason;
// withheld scenes read "withheld (REASON)". Nothing when the summary predates the figure.
import { formatCell } from './format.js';
import { element } from './site.js';

function cellText(row, key, decimals) {
  if (typeof row.withheld === 'string') return `withheld (${row.withheld})`;
  return formatCell(row[key], decimals);
}

export function renderObjectAligned(summary, root) {
  const block = summary && typeof summary === 'object' ? summary.object_aligned : null;
  if (!block || typeof block !== 'object') return;
  const section = element('section', 'rio10-object-aligned');
  section.appendChild(element('h2', '', 'Object-aligned failures (thesis Tbl. 8.2)'));
  const definition = typeof block.definition === 'string' ? block.definition : 'see docs/METRICS.md';
  section.appendChild(
    element(
      'p',
      'rio10-note',
      `Fraction of all ground-truth frames localized with respect to a moved object rather than the scene: ${definition}.`,
    ),
  );
  if (typeof block.not_available === 'string') {
    section.appendChild(element('p', 'rio10-note rio10-na', `Not available: ${block.not_available}.`));
  }
  const wrapper = element('div', 'rio10-table-wrapper');
  const table = element('table', 'rio10-table rio10-object-aligned-table');
  const head = table.createTHead().insertRow();
  ['scene', 'frames', 'object-aligned frames', 'fraction'].forEach((label, c) => {
    const th = element('th', c > 0 ? 'num' : '', label);
    th.scope = 'col';
    head.appendChild(th);
  });
  const body = table.createTBody();
  const rows = [{ ...block, scene: 'all', withheld: undefined }];
  for (const s of Array.isArray(block.per_scene) ? block.per_scene : []) {
    if (s && typeof s === 'object') rows.push(s);
  }
  for (const row of rows) {
    const tr = body.insertRow();
    const cells = [String(row.scene ?? ''), formatCell(row.frames, 0), cellText(row, 'count', 0), cellText(row, 'fraction', 4)];
    cells.forEach((text, c) => {
      const td = tr.insertCell();
      td.textContent = text;
      if (typeof row.not_available === 'string' && c > 1) td.title = row.not_available;
      if (text.startsWith('withheld')) td.className = 'withheld';
      else if (c > 0) td.className = text === 'N/A' ? 'num na' : 'num';
    });
  }
  wrapper.appendChild(table);
  section.appendChild(wrapper);
  root.appendChild(section);
}
