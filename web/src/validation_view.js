// The validation report of a pose file (schemas/validation_report.schema.json, what `rio10
// validate` prints) as page elements: the counts, the line-level problems (errors and
// warnings), the coverage per sequence and the text report. Used by the upload page (422 and
// 202 answers) and by the method page (the owner's submission).
import { element, simpleTable } from './site.js';

function text(value) {
  return value === null || value === undefined ? '' : String(value);
}

// The validation report (schemas/validation_report.schema.json) as tables plus its text form.
export function renderValidation(report, reportText, container) {
  if (!report || typeof report !== 'object') return;
  const counts = report.counts && typeof report.counts === 'object' ? report.counts : {};
  container.appendChild(
    element(
      'p',
      'rio10-validation-summary',
      `${text(report.file)}: ${text(report.errors)} error(s), ${text(report.warnings)} warning(s); ` +
        `${text(counts.lines)} lines, ${text(counts.pose_lines)} pose lines, ` +
        `${text(counts.predicted)} of ${text(counts.expected)} frames of the ${text(report.split)} split predicted, ` +
        `${text(counts.missing)} missing (scored as failures)`,
    ),
  );
  const problems = Array.isArray(report.problems) ? report.problems : [];
  if (problems.length > 0) {
    const rows = problems.map((p) => {
      const severity = element('span', `severity-${text(p.severity)}`, text(p.severity));
      const line = p.line > 0 ? String(p.line) + (p.other_line > 0 ? ` (and ${p.other_line})` : '') : 'file';
      return [line, severity, text(p.code), text(p.message), text(p.hint), text(p.text)];
    });
    const table = simpleTable(['line', 'severity', 'code', 'problem', 'hint', 'text of the line'], rows, Infinity);
    table.querySelector('table').classList.add('rio10-problems');
    for (const row of table.querySelectorAll('tbody tr')) {
      for (const c of [3, 4, 5]) row.cells[c].classList.add('wrap');
    }
    container.appendChild(table);
    if (report.problems_dropped > 0) {
      container.appendChild(element('p', 'rio10-note', `${report.problems_dropped} more problems not listed.`));
    }
  }
  const coverage = Array.isArray(report.coverage) ? report.coverage : [];
  if (coverage.length > 0) {
    container.appendChild(element('h3', '', 'Coverage per sequence'));
    container.appendChild(
      simpleTable(
        ['sequence', 'expected', 'predicted', 'non-finite', 'missing'],
        coverage.map((c) => [text(c.sequence), text(c.expected), text(c.predicted), text(c.non_finite), text(c.missing)]),
      ),
    );
  }
  if (typeof reportText === 'string' && reportText !== '') {
    const details = element('details', 'rio10-report-details');
    details.appendChild(element('summary', '', 'The report as `rio10 validate` prints it'));
    details.appendChild(element('pre', 'rio10-report-text', reportText));
    container.appendChild(details);
  }
}

