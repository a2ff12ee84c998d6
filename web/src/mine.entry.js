// "My submissions" (`/mine`): GET /api/v1/submissions of the signed-in user with status
// (queued, running, finished, failed with the reason), the main metric, a public/private
// switch (PATCH) and delete (DELETE, confirmed by a second click). Refreshes while any
// submission is queued or running.
import { formatCell } from './format.js';
import { api, element, formatTime, main, problem, renderHeader, start, statusBadge } from './site.js';
import './site.css';

const REFRESH_MS = 2000;
const CONFIRM_MS = 5000;

function text(value) {
  return value === null || value === undefined ? '' : String(value);
}

function visibilityControl(submission, notice) {
  const label = element('label', 'rio10-visibility');
  const box = element('input');
  box.type = 'checkbox';
  box.checked = submission.public === true;
  box.dataset.id = String(submission.id);
  box.addEventListener('change', async () => {
    box.disabled = true;
    try {
      const updated = await api('PATCH', `/api/v1/submissions/${submission.id}`, { public: box.checked });
      box.checked = updated.public === true;
      notice(`Submission #${submission.id} is now ${box.checked ? 'public' : 'private'}.`, false);
    } catch (error) {
      box.checked = !box.checked;
      notice(`Could not change #${submission.id}: ${error.message}`, true);
    } finally {
      box.disabled = false;
    }
  });
  label.append(box, ' public');
  return label;
}

function deleteControl(submission, notice, reload) {
  const button = element('button', 'rio10-delete', 'Delete');
  button.type = 'button';
  button.dataset.id = String(submission.id);
  let armed = null;
  button.addEventListener('click', async () => {
    if (armed === null) {
      button.textContent = 'Really delete?';
      armed = setTimeout(() => {
        armed = null;
        button.textContent = 'Delete';
      }, CONFIRM_MS);
      return;
    }
    clearTimeout(armed);
    armed = null;
    button.disabled = true;
    try {
      await api('DELETE', `/api/v1/submissions/${submission.id}`);
      notice(`Submission #${submission.id} deleted.`, false);
      await reload();
    } catch (error) {
      button.disabled = false;
      button.textContent = 'Delete';
      notice(`Could not delete #${submission.id}: ${error.message}`, true);
    }
  });
  return button;
}

function statusCell(submission) {
  const cell = element('span');
  cell.appendChild(statusBadge(text(submission.status)));
  if (submission.status === 'failed' && submission.reason) {
    cell.append(' ', element('span', 'rio10-reason', text(submission.reason)));
  } else if (submission.status === 'queued' && submission.attempts > 0) {
    cell.append(' ', element('span', 'rio10-note', `(attempt ${submission.attempts + 1})`));
  }
  return cell;
}

function renderList(list, container, notice, reload) {
  const submissions = Array.isArray(list.submissions) ? list.submissions : [];
  container.replaceChildren();
  if (submissions.length === 0) {
    const upload = element('a', '', 'Upload one');
    upload.href = '/upload';
    const p = element('p');
    p.append('No submissions yet. ', upload, '.');
    container.appendChild(p);
    return false;
  }
  const columns = ['#', 'method', 'split', 'file', 'submitted', 'status', 'Pose(0.05 m, 5 deg)', 'visibility', ''];
  const wrapper = element('div', 'rio10-table-wrapper');
  const table = element('table', 'rio10-table rio10-mine');
  const head = table.createTHead().insertRow();
  for (const name of columns) {
    const th = element('th', name === '#' || name.startsWith('Pose') ? 'num' : '', name);
    th.scope = 'col';
    head.appendChild(th);
  }
  const body = table.createTBody();
  let active = false;
  for (const s of submissions) {
    if (s.status === 'queued' || s.status === 'running') active = true;
    const tr = body.insertRow();
    tr.dataset.id = String(s.id);
    tr.dataset.status = text(s.status);
    const method = element('a', '', text(s.method));
    method.href = `/method/${encodeURIComponent(s.id)}`;
    const metric = s.metrics && typeof s.metrics === 'object' ? s.metrics['e_a_0.05m_5deg'] : null;
    const cells = [
      String(s.id),
      method,
      text(s.split),
      text(s.file_name),
      formatTime(s.created_at),
      statusCell(s),
      s.status === 'finished' ? formatCell(metric, 4) : '',
      visibilityControl(s, notice),
      deleteControl(s, notice, reload),
    ];
    cells.forEach((value, c) => {
      const td = tr.insertCell();
      if (value instanceof Node) td.appendChild(value);
      else td.textContent = value;
      if (c === 0 || c === 6) td.className = 'num';
      if (c === 1 || c === 3 || c === 5) td.classList.add('wrap');
    });
  }
  wrapper.appendChild(table);
  container.appendChild(wrapper);
  return active;
}

start(async () => {
  const root = main();
  const session = await renderHeader('/mine');
  root.appendChild(element('h1', '', 'My submissions'));
  if (!session || typeof session.user !== 'string') {
    const login = element('a', '', 'Sign in');
    login.href = '/login?next=/mine';
    const p = element('p');
    p.append(login, ' to see your submissions.');
    root.appendChild(p);
    return;
  }
  const message = element('p', 'rio10-message');
  message.setAttribute('aria-live', 'polite');
  const container = element('div', 'rio10-mine-list');
  root.append(message, container);
  const notice = (textValue, isProblem) => {
    message.className = isProblem ? 'rio10-message rio10-problem' : 'rio10-message rio10-ok';
    message.textContent = textValue;
  };
  let timer = null;
  const reload = async () => {
    clearTimeout(timer);
    let list;
    try {
      list = await api('GET', '/api/v1/submissions');
    } catch (error) {
      container.replaceChildren(problem(`Your submissions could not be loaded: ${error.message}`));
      return;
    }
    const active = renderList(list, container, notice, reload);
    if (active) timer = setTimeout(reload, REFRESH_MS);
  };
  await reload();
});
