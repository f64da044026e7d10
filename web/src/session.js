// One session: status, the map, the linked charts with the playback slider, the summary and
// calibration, the downloads and reprocessing (downloads.js, reprocess.js). A session still on
// its way (queued, processing, live) refreshes by itself; a live one's trajectory grows on the
// map as the walk goes on.
import { getJson, getJsonWithProgress, ApiError } from './api.js';
import { esc, num, distance, duration, dateTime, clock } from './format.js';
import { COLOURINGS } from './palette.js';
import { createMap } from './map.js';
import { createCharts } from './charts.js';
import { renderSummary } from './summary.js';
import { downloadsPanel, setUpDownloads } from './downloads.js';
import { reprocessPanel, setUpReprocess } from './reprocess.js';

const nextFrame = () => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));

// The trajectory document as columns the map and charts read quickly.
export function modelOf(doc, controlPoints) {
  const lonlat = [];
  const props = [];
  let line = null;
  for (const f of doc.features || []) {
    const g = f.geometry;
    if (!g) continue;
    if (g.type === 'Point') {
      lonlat.push(g.coordinates);
      props.push(f.properties || {});
    } else if (g.type === 'LineString') line = f;
  }
  const summary = (line && line.properties) || {};
  const cal = summary.calibration || {};
  const t0 = Number.isFinite(summary.t_start) ? summary.t_start : props.length ? props[0].t : 0;
  const fixes = ((cal.gnss && cal.gnss.fixes) || []).filter((f) => Number.isFinite(f.lat) && Number.isFinite(f.lon));
  const t = props.map((p) => p.t);
  const nearest = (time) => {
    if (!t.length) return null;
    let lo = 0, hi = t.length - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (t[mid] < time) lo = mid + 1;
      else hi = mid;
    }
    return lo > 0 && Math.abs(t[lo - 1] - time) < Math.abs(t[lo] - time) ? lo - 1 : lo;
  };
  const rides = ((cal.altitude && cal.altitude.elevator_rides) || []).map((r) => ({ ...r, i: nearest(r.t_start) }));
  let cps = controlPoints || [];
  if (!cps.length && summary.start && summary.start.kind === 'control_point')
    cps = [{ name: summary.start.name, lat: summary.start.lat, lon: summary.start.lon, sigma_m: summary.start.sigma_m }];
  const georeferenced = summary.georeferenced !== false && !doc.crs;
  const first = line && line.geometry.coordinates.length ? line.geometry.coordinates[0] : null;
  return {
    n: props.length,
    lonlat,
    props,
    t0,
    fixes: georeferenced ? fixes : [],
    controlPoints: georeferenced ? cps : [],
    rides,
    summary,
    georeferenced,
    startLonLat: first ? [first[0], first[1]] : null,
  };
}

async function controlPointsOf(id) {
  // The stored control points (OGC API – Features); the page does without them if it can't.
  try {
    const doc = await getJson(`/ogc/collections/control_points/items?session_id=${encodeURIComponent(id)}&limit=1000`);
    return (doc.features || [])
      .filter((f) => f.geometry && f.geometry.type === 'Point')
      .map((f) => ({ lon: f.geometry.coordinates[0], lat: f.geometry.coordinates[1], name: f.properties.name, sigma_m: f.properties.sigma_m }));
  } catch {
    return [];
  }
}

// The page's frame; the downloads and reprocess panels bring their own markup.
function layout(id, config) {
  return `
    <nav class="crumbs" aria-label="Breadcrumb"><a href="/" data-link>← All sessions</a></nav>
    <header class="session-head">
      <h1>Session <code>${esc(id)}</code> <span id="s-status" class="status"></span></h1>
      <p id="s-meta" class="muted"></p>
      <p id="s-error" class="error" role="alert"></p>
    </header>
    <div id="s-progress" class="progress" role="status" aria-live="polite">
      <span id="s-progress-text">Loading the session…</span>
      <progress id="s-progress-bar" aria-label="Loading the walk"></progress>
    </div>
    <div class="session-grid">
      <div class="map-col">
        <div class="map-tools">
          <fieldset class="colour-by" id="colour-by">
            <legend>Colour by</legend>
            ${Object.entries(COLOURINGS)
              .map(
                ([k, v], i) =>
                  `<label><input type="radio" name="colour-by" value="${k}" ${i === 0 ? 'checked' : ''}/> ${esc(v.label)}</label>`,
              )
              .join('')}
          </fieldset>
          <fieldset class="layers" id="layers">
            <legend>Show</legend>
            <label><input type="checkbox" data-layer="steps" checked /> step points</label>
            <label><input type="checkbox" data-layer="ellipses" checked /> error ellipses</label>
            <label><input type="checkbox" data-layer="fixes" checked /> GNSS fixes</label>
            <label><input type="checkbox" data-layer="controls" checked /> control points</label>
            <label><input type="checkbox" data-layer="graticule" checked /> graticule</label>
            ${config.basemap_url ? '<label><input type="checkbox" data-layer="basemap" checked /> base map</label>' : ''}
          </fieldset>
          <label id="follow-label" class="follow" hidden><input type="checkbox" id="follow" checked /> follow the walk</label>
        </div>
        <div class="map-wrap">
          <div id="map" class="map" tabindex="0" role="application" aria-label="Map of the walk: arrow keys pan, + and − zoom"></div>
          <div id="legend" class="legend" aria-label="Legend"></div>
        </div>
        <div class="playback" id="playback">
          <button type="button" id="play" aria-pressed="false">▶ Play</button>
          <label for="speed" class="visually-hidden">Playback speed</label>
          <select id="speed" aria-label="Playback speed"><option value="1">1×</option><option value="10" selected>10×</option><option value="60">60×</option></select>
          <label for="slider" class="visually-hidden">Playback position</label>
          <input type="range" id="slider" min="0" max="0" value="0" step="1" disabled aria-label="Playback position (step)" />
          <output id="slider-out" for="slider" aria-live="off">—</output>
        </div>
        <section id="charts" class="charts" aria-label="Charts over time"></section>
        <p id="hover-out" class="hover-out muted" aria-live="polite"></p>
      </div>
      <aside class="side" id="side" aria-label="Summary">
        <section id="summary" class="panel"></section>
        ${downloadsPanel()}
        ${reprocessPanel()}
      </aside>
    </div>`;
}

// The map and the charts, linked: a step hovered in one is highlighted in the other and
// described below the charts. current() is the model shown.
function linkedViews(root, config, current) {
  const hoverOut = root.querySelector('#hover-out');
  function describeHover(i) {
    const model = current();
    if (!model || i === null || i === undefined || i >= model.n) {
      hoverOut.textContent = '';
      return;
    }
    const p = model.props[i];
    hoverOut.textContent = `Step ${p.index ?? i} at ${clock(p.t - model.t0)}: ${p.motion || ''}, ${num(p.length_m, 2)} m, azimuth ${num(
      p.azimuth_deg,
      1,
    )}° (${p.azimuth_source || '?'}${p.disturbed ? ', disturbed' : ''})`;
  }

  const map = createMap(root.querySelector('#map'), root.querySelector('#legend'), {
    basemapUrl: config.basemap_url,
    onHover: (i) => {
      charts.highlight(i);
      describeHover(i);
    },
  });
  const charts = createCharts(root.querySelector('#charts'), {
    onHover: (i) => {
      map.highlight(i);
      describeHover(i);
    },
  });

  root.querySelectorAll('input[name="colour-by"]').forEach((r) =>
    r.addEventListener('change', () => {
      if (r.checked) map.setColouring(r.value);
    }),
  );
  root.querySelectorAll('input[data-layer]').forEach((c) =>
    c.addEventListener('change', () => map.setLayerVisible(c.dataset.layer, c.checked)),
  );
  return { map, charts };
}

// The slider and the play button: the step they point at moves the map's marker, the charts'
// cursor and the label. Playing runs the walk's own clock at the chosen speed.
function createPlayback(root, current, map, charts) {
  const $ = (s) => root.querySelector(s);
  const slider = $('#slider');
  const sliderOut = $('#slider-out');
  let playTimer = 0;

  function setPosition(i) {
    const model = current();
    if (!model || !model.n) return;
    i = Math.max(0, Math.min(model.n - 1, i));
    slider.value = String(i);
    map.setMarker(i);
    charts.setPlayback(i);
    const p = model.props[i];
    sliderOut.textContent = `step ${i + 1} of ${model.n} · ${clock(p.t - model.t0)}`;
    slider.setAttribute('aria-valuetext', sliderOut.textContent);
  }

  function stop() {
    cancelAnimationFrame(playTimer);
    playTimer = 0;
    $('#play').textContent = '▶ Play';
    $('#play').setAttribute('aria-pressed', 'false');
  }

  slider.addEventListener('input', () => setPosition(Number(slider.value)));
  $('#play').addEventListener('click', () => {
    const button = $('#play');
    if (playTimer) {
      stop();
      return;
    }
    const model = current();
    if (!model || !model.n) return;
    if (Number(slider.value) >= model.n - 1) setPosition(0);
    button.textContent = '❚❚ Pause';
    button.setAttribute('aria-pressed', 'true');
    let last = performance.now();
    let simT = model.props[Number(slider.value)].t;
    const tick = (now) => {
      const model = current();
      const speed = Number($('#speed').value);
      simT += ((now - last) / 1000) * speed;
      last = now;
      let i = Number(slider.value);
      while (i < model.n - 1 && model.props[i + 1].t <= simT) ++i;
      setPosition(i);
      if (i >= model.n - 1) stop();
      else playTimer = requestAnimationFrame(tick);
    };
    playTimer = requestAnimationFrame(tick);
  });
  return { slider, setPosition, stop };
}

function showHead(root, s) {
  const $ = (q) => root.querySelector(q);
  const st = $('#s-status');
  st.className = `status status-${s.status}`;
  st.textContent = s.status;
  $('#s-meta').textContent = [
    s.device_id ? `device ${s.device_id}` : null,
    s.subject_id ? `subject ${s.subject_id}` : null,
    s.start_time ? dateTime(s.start_time) : `uploaded ${dateTime(s.created_at)}`,
    s.status === 'done' || s.status === 'live' ? `${distance(s.distance_m)}, ${s.steps} steps, ${duration(s.duration_s)}` : null,
    s.format,
  ]
    .filter(Boolean)
    .join(' · ');
  $('#s-error').textContent =
    s.status === 'failed'
      ? `Reconstruction failed: ${s.error || 'no reason given'}`
      : s.status === 'queued' && s.error
        ? `Queued again: ${s.error}`
        : '';
  $('#follow-label').hidden = s.status !== 'live';
}

function fetchTrajectory(page) {
  const { id, progress, progressText, progressBar } = page;
  return getJsonWithProgress(`/api/v1/sessions/${encodeURIComponent(id)}/trajectory`, (got, total) => {
    if (page.model) return;
    progress.hidden = false;
    if (total) {
      progressBar.max = total;
      progressBar.value = got;
    }
    progressText.textContent = `Loading the walk… ${(got / 1e6).toFixed(1)}${total ? ` of ${(total / 1e6).toFixed(1)}` : ''} MB`;
  });
}

// The trajectory drawn: the map first, then the charts, each after a frame so the page paints.
async function loadTrajectory(page, s) {
  const { root, map, charts, playback, progress, progressText, progressBar } = page;
  const live = s.status === 'live';
  if (!page.model) {
    progress.hidden = false;
    progressText.textContent = 'Loading the walk…';
  }
  let doc;
  try {
    const pending = page.early || fetchTrajectory(page);
    page.early = null;
    doc = await pending;
  } catch (err) {
    if (live && err.status === 404) {
      progressText.textContent = 'Live: waiting for the first steps…';
      progressBar.removeAttribute('value');
      return;
    }
    throw err;
  }
  if (page.disposed) return;
  performance.mark('traverse-trajectory');
  if (page.controlPoints === null) page.controlPoints = await page.earlyControlPoints;
  const fresh = !page.model;
  progressText.textContent = `Drawing ${doc.features ? doc.features.length - 1 : 0} steps…`;
  await nextFrame();
  if (page.disposed) return;
  const m = modelOf(doc, page.controlPoints);
  const keep = page.model ? Number(playback.slider.value) : -1;
  const wasAtEnd = page.model && keep >= page.model.n - 1;
  page.model = m;
  map.setData(m, { fit: fresh });
  performance.mark('traverse-map');
  playback.slider.max = String(Math.max(0, m.n - 1));
  playback.slider.disabled = m.n === 0;
  progress.hidden = true;
  renderSummary(root.querySelector('#summary'), s, m.summary);
  document.body.dataset.ready = 'map';
  await nextFrame();
  if (page.disposed) return;
  performance.mark('traverse-map-drawn');
  charts.setData(m);
  performance.mark('traverse-charts');
  // A live walk's marker stays at its end while the walk grows.
  playback.setPosition(live && (wasAtEnd || keep < 0) ? m.n - 1 : keep < 0 ? 0 : keep);
  if (live && root.querySelector('#follow').checked && !fresh) map.follow(m.n - 1);
  if (!page.interactiveMarked) {
    page.interactiveMarked = true;
    root.dataset.interactiveMs = String(Math.round(performance.now() - page.t0));
    performance.mark('traverse-interactive');
  }
  document.body.dataset.ready = 'session';
}

// The session's detail, then what its status calls for; a session on its way asks again.
async function refresh(page) {
  const { root, id, progress, progressText, progressBar } = page;
  clearTimeout(page.pollTimer);
  if (page.disposed) return;
  try {
    const s = await getJson(`/api/v1/sessions/${encodeURIComponent(id)}`);
    if (page.disposed) return;
    performance.mark('traverse-detail');
    showHead(root, s);
    page.fillReprocess(s.params);
    if (!page.model) renderSummary(root.querySelector('#summary'), s, s.summary);
    if (s.status === 'done' && page.loadedFor !== s.updated_at) {
      page.loadedFor = s.updated_at;
      await loadTrajectory(page, s);
    } else if (s.status === 'live') {
      await loadTrajectory(page, s);
    } else if (s.status === 'queued' || s.status === 'processing') {
      page.early = null;  // asked before the reconstruction: ask again when it is done
      progress.hidden = false;
      progressText.textContent =
        s.status === 'processing'
          ? 'Reconstructing the walk…'
          : s.error
            ? 'Waiting for space on the server’s disk to reconstruct the walk…'
            : 'Waiting for a worker to reconstruct the walk…';
      progressBar.removeAttribute('value');
    } else if (s.status === 'failed') {
      page.early = null;
      progress.hidden = true;
    }
    page.lastStatus = s.status;
    if (['live', 'queued', 'processing'].includes(s.status))
      page.pollTimer = setTimeout(() => refresh(page), s.status === 'live' ? 2000 : 1000);
  } catch (err) {
    if (page.disposed) return;
    progress.hidden = false;
    progressBar.remove();
    progressText.textContent = err instanceof ApiError && err.status === 404 ? `No session ${id} on this server.` : `Could not load the session: ${err.message}`;
    progress.classList.add('error');
    if (['live', 'queued', 'processing'].includes(page.lastStatus)) page.pollTimer = setTimeout(() => refresh(page), 3000);
  }
}

export async function renderSession(root, id, config) {
  const t0 = performance.now();
  root.innerHTML = layout(id, config);
  const $ = (s) => root.querySelector(s);
  // What the loading steps share: the model shown, the requests in flight, the timers.
  const page = {
    root,
    id,
    t0,
    progress: $('#s-progress'),
    progressText: $('#s-progress-text'),
    progressBar: $('#s-progress-bar'),
    model: null,
    disposed: false,
    pollTimer: 0,
    lastStatus: '',
    loadedFor: '',  // updated_at of the detail whose trajectory is shown
    interactiveMarked: false,
    controlPoints: null,
    early: null,
    earlyControlPoints: null,
  };
  const current = () => page.model;
  const { map, charts } = linkedViews(root, config, current);
  Object.assign(page, { map, charts, playback: createPlayback(root, current, map, charts) });
  setUpDownloads(root, id);
  page.fillReprocess = setUpReprocess(root, id, () => refresh(page));

  // The first look asks for everything at once: the session, its trajectory, its control points.
  page.early = fetchTrajectory(page);
  page.early.catch(() => {});
  page.earlyControlPoints = controlPointsOf(id);
  refresh(page);
  return {
    dispose() {
      page.disposed = true;
      clearTimeout(page.pollTimer);
      page.playback.stop();
      map.dispose();
      charts.dispose();
    },
  };
}
