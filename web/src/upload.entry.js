// The upload page (`/upload`): the form posts multipart/form-data to POST /api/v1/submissions
// with the session's CSRF token (form field and X-CSRF-Token header). A refused file (422)
// shows the line-level validation report; an accepted one (202) its id and status, followed
// until it is scored.
import { ApiError, api, element, main, problem, renderHeader, start, statusBadge } from './site.js';
import { renderValidation } from './validation_view.js';
import './site.css';

const POLL_MS = 1500;

function text(value) {
  return value === null || value === undefined ? '' : String(value);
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
