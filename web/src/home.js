// The sessions: filters (device, subject, status, dates), one page at a time from the server
// (newest first, keyset paging), and uploads by drag and drop.
import { getJson } from './api.js';
import { esc, distance, duration, dateTime } from './format.js';
import { setUpUpload } from './upload.js';

const STATUSES = ['live', 'queued', 'processing', 'done', 'failed'];
const PAGE_SIZES = [25, 50, 100];

function filtersFromUrl() {
  const q = new URLSearchParams(location.search);
  return {
    device: q.get('device') || '',
    subject: q.get('subject') || '',
    status: q.get('status') || '',
    from: q.get('from') || '',
    to: q.get('to') || '',
    limit: PAGE_SIZES.includes(Number(q.get('limit'))) ? Number(q.get('limit')) : 50,
    after: q.get('after') || '',
  };
}

function urlOf(f) {
  const q = new URLSearchParams();
  for (const k of ['device', 'subject', 'status', 'from', 'to']) if (f[k]) q.set(k, f[k]);
  if (f.limit !== 50) q.set('limit', String(f.limit));
  if (f.after) q.set('after', f.after);
  const s = q.toString();
  return s ? `/?${s}` : '/';
}

// The dates are local days: from their first to their last second.
function apiQuery(f) {
  const q = new URLSearchParams();
  if (f.device) q.set('device', f.device);
  if (f.subject) q.set('subject', f.subject);
  if (f.status) q.set('status', f.status);
  if (f.from) q.set('from', new Date(`${f.from}T00:00:00`).toISOString());
  if (f.to) q.set('to', new Date(`${f.to}T23:59:59.999`).toISOString());
  q.set('limit', String(f.limit));
  if (f.after) q.set('after', f.after);
  return `/api/v1/sessions?${q}`;
}

function statusCell(s) {
  const label = s.status === 'failed' ? 'failed' : s.status;
  // A queued session may carry why it waits (the server's disk was full when its job ran).
  const shown = s.error && (s.status === 'failed' || s.status === 'queued');
  const error = shown ? `<div class="session-error">${esc(s.error)}</div>` : '';
  return `<span class="status status-${esc(s.status)}">${esc(label)}</span>${error}`;
}

function row(s) {
  const href = `/sessions/${encodeURIComponent(s.id)}`;
  const when = s.start_time || s.created_at;
  return `<tr data-id="${esc(s.id)}">
    <td><a href="${href}" data-link>${esc(dateTime(when))}</a>${
      s.start_time ? '' : ' <span class="muted">(uploaded)</span>'
    }</td>
    <td>${esc(s.device_id || '—')}</td>
    <td>${esc(s.subject_id || '—')}</td>
    <td class="n">${esc(duration(s.duration_s))}</td>
    <td class="n">${esc(distance(s.distance_m))}</td>
    <td class="n">${s.steps ?? '—'}</td>
    <td>${statusCell(s)}</td>
  </tr>`;
}

// Pages seen before this one, for "Newer": the cursors are only known going forward.
const cursorStack = [];

export function renderHome(root, config, navigate) {
  const f = filtersFromUrl();
  root.innerHTML = `
    <h1 class="page-title">Sessions</h1>
    <section class="upload" aria-labelledby="upload-title">
      <h2 id="upload-title" class="visually-hidden">Upload</h2>
      <div class="drop-zone" id="drop-zone" tabindex="0" role="button"
           aria-describedby="drop-hint">
        <strong>Drop session files here</strong> or <span class="linkish">choose files</span>
        <span id="drop-hint" class="hint">native JSON, GetSensorData log, Sensor Logger zip or JSON export</span>
        <input type="file" id="file-input" multiple hidden aria-label="Session files to upload" />
      </div>
      <ul id="upload-list" class="upload-list" aria-live="polite"></ul>
    </section>
    <form id="filters" class="filters" role="search" aria-label="Filter the sessions">
      <div class="field"><label for="f-device">Device</label>
        <input id="f-device" name="device" value="${esc(f.device)}" placeholder="device id" /></div>
      <div class="field"><label for="f-subject">Subject</label>
        <input id="f-subject" name="subject" value="${esc(f.subject)}" placeholder="subject id" /></div>
      <div class="field"><label for="f-status">Status</label>
        <select id="f-status" name="status"><option value="">any</option>${STATUSES.map(
          (s) => `<option ${s === f.status ? 'selected' : ''}>${s}</option>`,
        ).join('')}</select></div>
      <div class="field"><label for="f-from">From</label>
        <input id="f-from" name="from" type="date" value="${esc(f.from)}" /></div>
      <div class="field"><label for="f-to">To</label>
        <input id="f-to" name="to" type="date" value="${esc(f.to)}" /></div>
      <div class="field"><label for="f-limit">Per page</label>
        <select id="f-limit" name="limit">${PAGE_SIZES.map(
          (n) => `<option ${n === f.limit ? 'selected' : ''}>${n}</option>`,
        ).join('')}</select></div>
      <div class="field buttons">
        <button type="submit">Search</button>
        <button type="button" id="f-reset" class="secondary">Clear</button>
      </div>
    </form>
    <div id="list-status" class="list-status" role="status" aria-live="polite">Loading…</div>
    <div class="table-wrap">
      <table class="sessions" id="sessions-table">
        <caption class="visually-hidden">Sessions, newest first</caption>
        <thead><tr>
          <th scope="col">Start</th><th scope="col">Device</th><th scope="col">Subject</th>
          <th scope="col" class="n">Duration</th><th scope="col" class="n">Distance</th>
          <th scope="col" class="n">Steps</th><th scope="col">Status</th>
        </tr></thead>
        <tbody id="sessions-body"></tbody>
      </table>
    </div>
    <nav class="pager" aria-label="Pages">
      <button type="button" id="page-first" class="secondary">Newest</button>
      <button type="button" id="page-prev" class="secondary">Newer</button>
      <button type="button" id="page-next" class="secondary">Older</button>
    </nav>`;

  const body = root.querySelector('#sessions-body');
  const status = root.querySelector('#list-status');
  const next = root.querySelector('#page-next');
  const prev = root.querySelector('#page-prev');
  const first = root.querySelector('#page-first');
  let nextCursor = '';
  let timer = 0;
  let disposed = false;
  let controller = null;

  if (!f.after) cursorStack.length = 0;
  prev.disabled = !f.after;
  first.disabled = !f.after;

  async function load(quiet) {
    if (controller) controller.abort();
    controller = new AbortController();
    const t0 = performance.now();
    if (!quiet) status.textContent = 'Loading…';
    try {
      const page = await getJson(apiQuery(f), { signal: controller.signal });
      if (disposed) return;
      body.innerHTML = page.sessions.length
        ? page.sessions.map(row).join('')
        : `<tr><td colspan="7" class="empty">No sessions${
            f.device || f.subject || f.status || f.from || f.to ? ' match these filters' : ' yet: drop a file above'
          }.</td></tr>`;
      nextCursor = page.next ? new URL(page.next, location.href).searchParams.get('after') || '' : '';
      next.disabled = !nextCursor;
      status.textContent = `${page.sessions.length} session${page.sessions.length === 1 ? '' : 's'} on this page${
        f.after ? ` (page ${cursorStack.length + 1})` : ''
      }${nextCursor ? ', more on the next' : ''}.`;
      root.dataset.loadedMs = String(Math.round(performance.now() - t0));
      document.body.dataset.ready = 'home';
      // Sessions still on their way refresh the page by themselves.
      clearTimeout(timer);
      if (page.sessions.some((s) => ['live', 'queued', 'processing'].includes(s.status)))
        timer = setTimeout(() => load(true), 2000);
    } catch (err) {
      if (err.name === 'AbortError' || disposed) return;
      status.textContent = `Could not load the sessions: ${err.message}`;
      status.classList.add('error');
    }
  }

  root.querySelector('#filters').addEventListener('submit', (e) => {
    e.preventDefault();
    const d = new FormData(e.target);
    cursorStack.length = 0;
    navigate(
      urlOf({
        device: d.get('device').trim(),
        subject: d.get('subject').trim(),
        status: d.get('status'),
        from: d.get('from'),
        to: d.get('to'),
        limit: Number(d.get('limit')),
        after: '',
      }),
    );
  });
  root.querySelector('#f-reset').addEventListener('click', () => {
    cursorStack.length = 0;
    navigate('/');
  });
  next.addEventListener('click', () => {
    cursorStack.push(f.after);
    navigate(urlOf({ ...f, after: nextCursor }));
  });
  prev.addEventListener('click', () => navigate(urlOf({ ...f, after: cursorStack.pop() || '' })));
  first.addEventListener('click', () => {
    cursorStack.length = 0;
    navigate(urlOf({ ...f, after: '' }));
  });

  const upload = setUpUpload(root, config, () => {
    if (!f.after) load(true);
  });
  load(false);
  return {
    dispose() {
      disposed = true;
      clearTimeout(timer);
      if (controller) controller.abort();
      upload.dispose();
    },
  };
}
