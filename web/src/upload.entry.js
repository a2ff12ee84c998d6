// The upload page (`/upload`): the form posts multipart/form-data to POST /api/v1/submissions
// with the session's CSRF token (form field and X-CSRF-Token header). A refused file (422)
// shows the line-level validation report; an accepted one (202) its id and status, followed
// until it is scored.
import { ApiError, api, element, main, problem, renderHeader, simpleTable, start, statusBadge } from './site.js';
import './site.css';

const POLL_MS = 1500;

function text(value) {
  return value === null || value === undefined ? '' : String(value);
}

// The validation report (schemas/validation_report.schema.json) as tables plus its text form.
function renderValidation(report, reportText, container) {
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

async function follow(id, badge) {
  for (;;) {
    await new Promise((resolve) => setTimeout(resolve, POLL_MS));
    let submission;
    try {
      submission = await api('GET', `/api/v1/submissions/${id}`);
    } catch {
      return;
    }
    badge.replaceWith(statusBadge(text(submission.status)));
    badge = document.querySelector('#upload-result .rio10-status');
    if (submission.status === 'failed') {
      badge.after(' ', element('span', 'rio10-reason', text(submission.reason)));
      return;
    }
    if (submission.status === 'finished') return;
  }
}

function showAccepted(answer, result) {
  const ok = element('p', 'rio10-ok');
  const link = element('a', '', `submission #${answer.id}`);
  link.href = `/method/${encodeURIComponent(answer.id)}`;
  const badge = statusBadge(text(answer.status));
  const mine = element('a', '', 'My submissions');
  mine.href = '/mine';
  ok.append('Accepted as ', link, ': ', badge, ' (', mine, ' lists all of yours).');
  result.appendChild(ok);
  renderValidation(answer.validation, '', result);
  follow(answer.id, badge);
}

function showRefused(error, result) {
  result.appendChild(problem(error.message));
  const body = error.body && typeof error.body === 'object' ? error.body : {};
  if (body.validation) renderValidation(body.validation, body.validation_text, result);
  if (error.status === 401) {
    const login = element('a', '', 'Sign in');
    login.href = '/login?next=/upload';
    const p = element('p');
    p.append(login, ' to upload.');
    result.appendChild(p);
  }
}

start(async () => {
  const session = await renderHeader('/upload');
  const form = document.getElementById('upload-form');
  const result = document.getElementById('upload-result');
  if (!form || !result) {
    main().appendChild(problem('The upload form is missing from this page.'));
    return;
  }
  if (session && typeof session.csrf_token === 'string') {
    document.getElementById('upload-csrf').value = session.csrf_token;
  }
  if (!session || typeof session.user !== 'string') {
    const login = element('a', '', 'Sign in');
    login.href = '/login?next=/upload';
    const p = element('p', 'rio10-problem');
    p.append('You are not signed in. ', login, ' first: uploads belong to an account.');
    form.before(p);
  }
  const button = document.getElementById('upload-submit');
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    result.replaceChildren(element('p', 'rio10-note', 'Uploading and validating...'));
    button.disabled = true;
    document.documentElement.dataset.rio10Upload = 'pending';
    try {
      const answer = await api('POST', '/api/v1/submissions', new FormData(form));
      result.replaceChildren();
      showAccepted(answer, result);
      document.documentElement.dataset.rio10Upload = 'accepted';
    } catch (error) {
      result.replaceChildren();
      if (error instanceof ApiError) showRefused(error, result);
      else result.appendChild(problem(`The upload failed: ${error.message}`));
      document.documentElement.dataset.rio10Upload = 'refused';
    } finally {
      button.disabled = false;
    }
  });
});
