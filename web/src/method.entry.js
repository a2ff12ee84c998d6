// The method page (`/method/ID`): one submission from GET /api/v1/submissions/ID: its
// metadata, status, summary, per-scene and per-sequence metrics, the cumulative DCRE, dt and
// dr curves, precision/recall by confidence, the per-filter DCRE(0.15) bars and the
// change-correlation charts, the sequence lengths (thesis Fig. 8.7), drawn with the chart code
// of report.html (charts.js), the object-aligned failures (object_aligned_view.js), and for its
// owner the validation report of the upload (warnings). A test submission is a public release:
// what it withholds (a null with a `withheld` reason, schemas/summary.schema.json) reads
// "withheld (REASON)".
import { renderChart } from './charts.js';
import { renderObjectAligned } from './object_aligned_view.js';
import { formatCell, formatFixed } from './format.js';
import { renderValidation } from './validation_view.js';
import {
  METRICS,
  METRICS_DOC,
  metricHeading,
  api,
  element,
  externalLink,
  formatTime,
  main,
  problem,
  renderHeader,
  start,
  statusBadge,
} from './site.js';
import './site.css';

// Same axes as the offline report (eval/scoring/evaluation_report.cc).
const CURVES = [
  {
    key: 'dcre',
    title: 'DCRE',
    x_label: 'DCRE',
    x_max: 0.25,
    x_markers: [
      { x: 0.05, label: 'DCRE(0.05)' },
      { x: 0.15, label: 'DCRE(0.15)' },
    ],
  },
  { key: 'dt_m', title: 'Translation error', x_label: 'dt (m)', x_max: 0.5 },
  { key: 'dr_deg', title: 'Rotation error', x_label: 'dr (deg)', x_max: 20 },
];

function submissionId() {
  const match = /^\/method\/(\d+)\/?$/.exec(window.location.pathname);
  return match ? match[1] : null;
}

function withheldText(reason) {
  return `withheld (${typeof reason === 'string' && reason !== '' ? reason : 'too few frames'})`;
}

// Cells of one table row: [text, colSpan, title]; a withheld row is one cell over every
// metric, a withheld metric reads "withheld" with its reason in the title and in `notes`
// (reason -> metric labels).
function metricsRow(name, frames, metrics, withheld, notes) {
  const row = [[name, 1], [frames === undefined || frames === null ? '' : String(frames), 1]];
  if (typeof withheld === 'string') {
    row.push([withheldText(withheld), METRICS.length]);
    return row;
  }
  const object = metrics && typeof metrics === 'object' ? metrics : {};
  const reasons = object.withheld && typeof object.withheld === 'object' ? object.withheld : {};
  for (const m of METRICS) {
    if (reasons[m.key] === undefined) {
      row.push([formatCell(object[m.key], m.decimals), 1, typeof object[m.key] === 'number' ? String(object[m.key]) : undefined]);
      continue;
    }
    const text = withheldText(reasons[m.key]);
    if (!notes.has(text)) notes.set(text, new Set());
    notes.get(text).add(m.label);
    row.push(['withheld', 1, text]);
  }
  return row;
}

// The summary table ("all" plus one row per scene) or the per-sequence table.
function metricsTable(submission, listKey) {
  const summary = submission.summary && typeof submission.summary === 'object' ? submission.summary : {};
  const notes = new Map();
  const nameKey = listKey === 'per_scene' ? 'scene' : 'sequence';
  const rows = [];
  if (listKey === 'per_scene') {
    rows.push(metricsRow('all', summary.frames ? summary.frames.ground_truth : null, submission.metrics, undefined, notes));
  }
  for (const item of Array.isArray(submission[listKey]) ? submission[listKey] : []) {
    if (item && typeof item === 'object') {
      rows.push(metricsRow(String(item[nameKey] ?? ''), item.frames, item.metrics, item.withheld, notes));
    }
  }
  return renderMetricsTable(nameKey, rows, notes, listKey === 'per_scene' ? 'rio10-metrics' : 'rio10-sequences');
}

// A table of metric rows (metricsRow) under a heading row `nameKey`, frames, the metrics.
function renderMetricsTable(nameKey, rows, notes, className) {
  const wrapper = element('div', 'rio10-table-wrapper');
  const table = element('table', `rio10-table ${className}`);
  const head = table.createTHead().insertRow();
  const headings = [[nameKey], ['frames'], ...METRICS.map((m) => [m.label, m.symbol])];
  headings.forEach(([label, symbol], c) => {
    const th = element('th', c > 0 ? 'num' : '');
    th.appendChild(metricHeading(label, symbol));
    th.scope = 'col';
    head.appendChild(th);
  });
  const body = table.createTBody();
  for (const row of rows) {
    const tr = body.insertRow();
    row.forEach(([text, span, title], c) => {
      const td = tr.insertCell();
      td.textContent = text;
      td.colSpan = span;
      if (title) td.title = title;
      if (text.startsWith('withheld')) td.className = 'withheld';
      else if (c > 0) td.className = text === 'N/A' ? 'num na' : 'num';
    });
  }
  wrapper.appendChild(table);
  for (const [text, labels] of notes) {
    wrapper.appendChild(element('p', 'rio10-note rio10-withheld', `${[...labels].join(', ')}: ${text}.`));
  }
  return wrapper;
}

function chartSection(title, spec, charts) {
  const section = element('section', `rio10-chart-section rio10-${spec.kind}`);
  section.appendChild(element('h2', '', title));
  try {
    renderChart(section, spec);
  } catch (error) {
    section.appendChild(problem(`This chart could not be drawn: ${error.message}`));
  }
  charts.appendChild(section);
}

function renderCharts(submission, container) {
  // The legend line is short: long method names are cut (the full name is the page title).
  const method = String(submission.method ?? 'submission');
  const name = method.length > 48 ? `${method.slice(0, 45)}...` : method;
  const curves = submission.curves && typeof submission.curves === 'object' ? submission.curves : {};
  // Attached before drawing: a responsive chart takes its size from the laid-out container.
  const charts = element('div', 'rio10-charts');
  container.appendChild(charts);
  const notes = [];
  const captions = [];
  if (typeof curves.withheld === 'string') notes.push(`Cumulative curves ${withheldText(curves.withheld)}.`);
  for (const c of CURVES) {
    const curve = curves[c.key];
    if (!curve || !Array.isArray(curve.x) || !Array.isArray(curve.y)) continue;
    chartSection(
      `Cumulative ${c.title}`,
      {
        kind: 'line',
        x_label: c.x_label,
        y_label: 'fraction of ground-truth frames below x',
        x_min: 0,
        x_max: c.x_max,
        y_min: 0,
        y_max: 1,
        x_markers: c.x_markers,
        series: [{ name, x: curve.x, y: curve.y }],
      },
      charts,
    );
  }
  const summary = submission.summary && typeof submission.summary === 'object' ? submission.summary : {};
  const confidence = summary.confidence && typeof summary.confidence === 'object' ? summary.confidence : null;
  if (confidence && Array.isArray(confidence.recall) && Array.isArray(confidence.precision)) {
    const step = Number.isInteger(confidence.min_frames_per_step)
      ? `, one point per bucket of at least ${confidence.min_frames_per_step} frames`
      : '';
    chartSection(
      `Precision / recall by confidence${step}`,
      {
        kind: 'line',
        x_label: 'recall',
        y_label: 'precision',
        x_min: 0,
        x_max: 1,
        y_min: 0,
        y_max: 1,
        series: [{ name, x: confidence.recall, y: confidence.precision }],
      },
      charts,
    );
    if (typeof confidence.auc === 'number') {
      captions.push(
        `Precision / recall: area under the curve ${formatFixed(confidence.auc, 4)} (predictions sorted by ` +
          'confidence; correct = dt < 0.05 m and dr < 5 deg; recall over all ground-truth frames).',
      );
    }
  } else if (confidence && typeof confidence.withheld === 'string') {
    notes.push(`Precision / recall by confidence ${withheldText(confidence.withheld)}.`);
  }
  if (Array.isArray(submission.filters) && submission.filters.length > 0) {
    const filters = submission.filters.filter((f) => f && typeof f === 'object');
    const byReason = new Map();
    for (const f of filters) {
      if (typeof f.withheld !== 'string') continue;
      if (!byReason.has(f.withheld)) byReason.set(f.withheld, []);
      byReason.get(f.withheld).push(String(f.name ?? ''));
    }
    for (const [reason, names] of byReason) notes.push(`Challenge filters ${withheldText(reason)}: ${names.join(', ')}.`);
    chartSection(
      'Challenge filters: DCRE(0.15)',
      {
        kind: 'bar',
        x_label: 'filter',
        y_label: 'DCRE(0.15) (e_f(0.15))',
        y_min: 0,
        y_max: 1,
        value_decimals: 3,
        categories: filters.map((f) => String(f.name ?? '')),
        series: [
          {
            name,
            values: filters.map((f) => (typeof f['e_f_0.15'] === 'number' ? f['e_f_0.15'] : null)),
            notes: filters.map((f) => (typeof f.withheld === 'string' ? 'withheld' : f.frames === 0 ? 'no frames' : null)),
          },
        ],
      },
      charts,
    );
  }
  const correlation = Array.isArray(summary.change_correlation) ? summary.change_correlation : [];
  for (const c of correlation) {
    if (!c || typeof c !== 'object' || !Array.isArray(c.bins)) continue;
    const statistic = String(c.statistic ?? '');
    const bins = c.bins.filter((b) => b && typeof b === 'object');
    const withheld = bins.filter((b) => typeof b.withheld === 'string');
    const published = bins.filter((b) => b.frames > 0 && typeof b['e_f_0.15'] === 'number').length;
    if (withheld.length > 0) {
      const reasons = [...new Set(withheld.map((b) => b.withheld))].join('; ');
      notes.push(
        `Change correlation ${statistic}: ${withheld.length} ${withheld.length === 1 ? 'bin' : 'bins'} withheld (${reasons})` +
          (published === 0 ? ', none published: no chart.' : '.'),
      );
    }
    if (published === 0) continue;
    chartSection(
      `Change correlation: ${statistic}`,
      {
        kind: 'binned',
        x_label: statistic === 'GeometricChange' ? 'GeometricChange (mm)' : statistic,
        y_label: 'DCRE(0.15) of the bin',
        y_min: 0,
        y_max: 1,
        window: 10,
        bins: bins.map((b) => ({ lo: b.lo, hi: b.hi, frames: b.frames, value: b['e_f_0.15'] })),
      },
      charts,
    );
  }
  if (charts.querySelector('.rio10-binned')) {
    captions.push(
      'Change correlation (thesis Fig. 8.5): frames binned by each statistic; a point per bin with ' +
        'frames (its DCRE(0.15)), the dashed line the average over the frames of 10 neighbouring ' +
        "bins (empty bins add nothing; summary.json's running_average is the official moving " +
        'average, which counts empty bins as 0).',
    );
  }
  for (const note of notes) container.insertBefore(element('p', 'rio10-note rio10-withheld', note), charts);
  for (const caption of captions) container.appendChild(element('p', 'rio10-note rio10-caption', caption));
  if (charts.childElementCount === 0) {
    charts.replaceWith(element('p', 'rio10-note', 'No curves in this result.'));
    return;
  }
  if (!Array.isArray(submission.filters)) {
    container.appendChild(
      element('p', 'rio10-note', 'No challenge-filter breakdown: the server has no stats.txt for this split.'),
    );
  }
}

// Thesis Fig. 8.7 (summary.sequences, computed by the server with the hidden ground truth as
// the tracking, lengths 10, 30, 100): the metrics and the cumulative DCRE curve per length.
function renderSequences(submission, root) {
  const summary = submission.summary && typeof submission.summary === 'object' ? submission.summary : {};
  const sequences = summary.sequences && typeof summary.sequences === 'object' ? summary.sequences : null;
  if (!sequences || !Array.isArray(sequences.lengths)) return;
  const lengths = sequences.lengths.filter((e) => e && typeof e === 'object');
  root.appendChild(element('h2', '', 'Sequences'));
  root.appendChild(
    element(
      'p',
      'rio10-note',
      "Each frame's pose refined with the poses of the last S frames of its sequence, moved into it " +
        'by the ground-truth camera motion, clustered (5 deg, 5 cm) and blended (dual quaternions; ' +
        `thesis Fig. 8.7, ${METRICS_DOC}). Length 1: the predictions as they are.`,
    ),
  );
  const notes = new Map();
  const rows = lengths.map((e) => metricsRow(String(e.length ?? ''), e.frames, e.metrics, undefined, notes));
  root.appendChild(renderMetricsTable('length', rows, notes, 'rio10-sequence-lengths'));
  const series = lengths
    .filter((e) => e.dcre && Array.isArray(e.dcre.x) && Array.isArray(e.dcre.y))
    .map((e) => ({ name: `length ${e.length}`, x: e.dcre.x, y: e.dcre.y }));
  if (series.length === 0) return;
  const charts = element('div', 'rio10-charts');
  root.appendChild(charts);
  chartSection(
    'Cumulative DCRE by sequence length',
    {
      kind: 'line',
      x_label: 'DCRE',
      y_label: 'fraction of ground-truth frames below x',
      x_min: 0,
      x_max: 0.25,
      y_min: 0,
      y_max: 1,
      x_markers: CURVES[0].x_markers,
      series,
    },
    charts,
  );
}

// The owner sees the validation report of the upload: its warnings (missing frames, which
// count as failures, normalised quaternions, ignored frames) are what to check first.
function renderOwnerValidation(submission, root) {
  const report = submission.validation;
  if (!report || typeof report !== 'object') return;
  const section = element('section', 'rio10-validation');
  const warnings = Number.isInteger(report.warnings) ? report.warnings : 0;
  section.appendChild(element('h2', '', `Validation of the upload: ${warnings} ${warnings === 1 ? 'warning' : 'warnings'}`));
  section.appendChild(element('p', 'rio10-note', 'Only you see this (the report of rio10 validate for the uploaded file).'));
  renderValidation(report, submission.validation_text, section);
  root.appendChild(section);
}

function renderSubmission(submission, root) {
  const title = String(submission.method ?? '');
  document.title = `${title} - RIO10 leaderboard`;
  root.appendChild(element('h1', 'rio10-method-name', title));
  const meta = element('p', 'rio10-meta');
  meta.append(
    `#${submission.id} by `,
    element('span', 'rio10-user', String(submission.user ?? '')),
    ` on the ${String(submission.split ?? '')} split, poses read as ` +
      `${String(submission.convention ?? 'camera-to-world')}, submitted ${formatTime(submission.created_at)} `,
    statusBadge(String(submission.status ?? '')),
  );
  if (submission.owner === true) meta.append(` (yours, ${submission.public ? 'public' : 'private'})`);
  root.appendChild(meta);
  if (typeof submission.description === 'string' && submission.description !== '') {
    root.appendChild(element('p', 'rio10-description', submission.description));
  }
  const links = element('p', 'rio10-links');
  for (const [label, url] of [
    ['Paper', submission.paper_url],
    ['Code', submission.code_url],
  ]) {
    const link = externalLink(url, url);
    if (link) links.append(`${label}: `, link, ' ');
  }
  if (links.childNodes.length > 0) root.appendChild(links);

  if (submission.status !== 'finished') {
    if (submission.status === 'failed') {
      root.appendChild(problem(`Scoring failed: ${String(submission.reason ?? 'no reason recorded')}`));
    } else {
      root.appendChild(
        element('p', 'rio10-note', `This submission is ${String(submission.status)}; the results appear once it is scored.`),
      );
    }
    return;
  }
  root.appendChild(element('h2', '', 'Summary'));
  root.appendChild(
    element(
      'p',
      'rio10-note',
      'Fractions over all ground-truth frames; medians over predicted frames. Pose(0.05 m, 5 deg): ' +
        'within 0.05 m and 5 deg; DCRE(x): dense correspondence re-projection error below x; ' +
        `Outlier: at least 0.5 m or 25 deg, DCRE at least 0.5 (${METRICS_DOC}).`,
    ),
  );
  root.appendChild(metricsTable(submission, 'per_scene'));
  if (Array.isArray(submission.per_sequence) && submission.per_sequence.length > 0) {
    root.appendChild(element('h2', '', 'Per sequence'));
    root.appendChild(metricsTable(submission, 'per_sequence'));
  }
  renderObjectAligned(submission.summary, root);
  renderCharts(submission, root);
  renderSequences(submission, root);
  renderOwnerValidation(submission, root);
  if (submission.errors_available === true) {
    const errors = element('a', '', 'per-frame errors (JSON)');
    errors.href = `/api/v1/submissions/${encodeURIComponent(submission.id)}/errors`;
    const p = element('p', 'rio10-note');
    p.append('Validation split: ', errors, '.');
    root.appendChild(p);
  }
}

start(async () => {
  const root = main();
  const header = renderHeader('/method');
  const id = submissionId();
  if (id === null) {
    root.appendChild(problem('No submission id in the address (/method/ID).'));
    await header;
    return;
  }
  let submission;
  try {
    submission = await api('GET', `/api/v1/submissions/${id}`);
  } catch (error) {
    root.appendChild(problem(`Submission ${id} could not be loaded: ${error.message}`));
    await header;
    return;
  }
  renderSubmission(submission, root);
  await header;
});
