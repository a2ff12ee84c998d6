// The 404 page a browser gets for an address that is no page (the API under /api/ keeps its
// JSON 404): the header and the address that was asked for, as text.
import { element, main, renderHeader, start } from './site.js';
import './site.css';

start(async () => {
  const root = main();
  const asked = element('p', 'rio10-note');
  asked.append('Address asked for: ', element('code', 'rio10-asked', window.location.pathname + window.location.search));
  root.appendChild(asked);
  await renderHeader('');
});
