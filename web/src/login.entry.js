// The sign-in page (`/login`): POST /api/v1/login with the user name, password and the
// pre-login CSRF token (GET /api/v1/session sets it as a cookie and returns it; the server
// compares both), then goes to `?next=` (a local path only) or /mine.
import { api, element, main, problem, renderHeader, safeLocalPath, start } from './site.js';
import './site.css';

start(async () => {
  const session = await renderHeader('/login');
  const form = document.getElementById('login-form');
  const message = document.getElementById('login-message');
  if (!form || !message) {
    main().appendChild(problem('The sign-in form is missing from this page.'));
    return;
  }
  const next = safeLocalPath(new URLSearchParams(window.location.search).get('next'), '/mine');
  if (session && typeof session.user === 'string') {
    const go = element('a', '', next);
    go.href = next;
    message.replaceChildren(`Signed in as ${session.user}. Continue to `, go, '.');
  }
  const csrf = session && typeof session.csrf_token === 'string' ? session.csrf_token : '';
  document.getElementById('login-csrf').value = csrf;
  const button = document.getElementById('login-submit');
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    button.disabled = true;
    message.className = '';
    message.textContent = 'Signing in...';
    try {
      await api('POST', '/api/v1/login', {
        name: document.getElementById('login-name').value,
        password: document.getElementById('login-password').value,
        csrf_token: csrf,
      });
      window.location.assign(next);
    } catch (error) {
      message.className = 'rio10-problem';
      message.textContent = `Sign-in failed: ${error.message}`;
      button.disabled = false;
    }
  });
});
