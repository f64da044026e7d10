// One session: status, the map, the linked charts with the playback slider, the summary and
// calibration, the downloads, reprocessing. A session still on its way (queued, processing,
// live) refreshes by itself; a live one's trajectory grows on the map as the walk goes on.
import { getJson, getJsonWithProgress, postJson, download, ApiError } from './api.js';
import { esc, num, distance, duration, dateTime, clock } from './format.js';
import { COLOURINGS } from './palette.js';
import { createMap } from './map.js';
import { createCharts } from './charts.js';
import { renderSummary } from './summary.js';

const EXPORTS = [
  ['gpkg', 'GeoPackage', 'gpkg'],
  ['gpx', 'GPX', 'gpx'],
  ['kml', 'KML', 'kml'],
  ['geojson', 'GeoJSON', 'geojson'],
  ['csv', 'CSV', 'csv'],
  ['fgb', 'FlatGeobuf', 'fgb'],
  ['shp', 'Shapefile (zip)', 'zip'],
];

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

export async function renderSession(root, id, config) {
  const t0 = performance.now();
  root.innerHTML = `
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
        <section class="panel" aria-labelledby="dl-title">
          <h2 id="dl-title">Downloads</h2>
          <div class="downloads">
            ${EXPORTS.map(([f, label]) => `<button type="button" class="secondary" data-export="${f}">${esc(label)}</button>`).join('')}
            <button type="button" class="secondary" data-raw>Raw upload</button>
          </div>
          <p id="dl-status" class="hint" role="status" aria-live="polite"></p>
        </section>
        <section class="panel" aria-labelledby="rp-title">
          <h2 id="rp-title">Reprocess</h2>
          <form id="reprocess" class="reprocess">
            <p class="hint">Reconstructs the stored upload again with these subject parameters (admin token). Empty fields: the session's own.</p>
            <div class="field"><label for="rp-mode">Mode</label><select id="rp-mode" name="mode"><option value="post">post-processing</option><option value="realtime">real time</option></select></div>
            <div class="field"><label for="rp-height">Height (m)</label><input id="rp-height" name="height_m" type="number" step="0.01" min="0.5" max="2.5" /></div>
            <div class="field"><label for="rp-leg">Leg length (m)</label><input id="rp-leg" name="leg_length_m" type="number" step="0.01" min="0.25" max="1.4" /></div>
            <div class="field"><label for="rp-a">Step model a (m)</label><input id="rp-a" name="a_m" type="number" step="0.001" min="-2" max="2" /></div>
            <div class="field"><label for="rp-b">Step model b (m/Hz)</label><input id="rp-b" name="b_m_per_hz" type="number" step="0.001" min="-1" max="1" /></div>
            <div class="field"><label for="rp-decl">Declination (°)</label><input id="rp-decl" name="declination_deg" type="number" step="0.01" min="-180" max="180" /></div>
            <div class="field"><label for="rp-grid">Building grid azimuth (°)</label><input id="rp-grid" name="grid_azimuth_deg" type="number" step="0.1" min="-360" max="360" /></div>
            <div class="field check"><label><input id="rp-walls" name="learn_walls" type="checkbox" checked /> Learn the building's walls from stored sessions (when no grid azimuth is given)</label></div>
            <div class="field"><label for="rp-storey">Storey height (m)</label><input id="rp-storey" name="storey_height_m" type="number" step="0.01" min="1.5" max="10" /></div>
            <button type="submit">Reprocess</button>
            <p id="rp-status" class="hint" role="status" aria-live="polite"></p>
          </form>
        </section>
      </aside>
    </div>`;

  const $ = (s) => root.querySelector(s);
  const mapEl = $('#map');
  const slider = $('#slider');
  const sliderOut = $('#slider-out');
  const progress = $('#s-progress');
  const progressText = $('#s-progress-text');
  const progressBar = $('#s-progress-bar');
  const hoverOut = $('#hover-out');
  let model = null;
  let disposed = false;
  let pollTimer = 0;
  let playTimer = 0;
  let lastStatus = '';
  let loadedFor = '';  // updated_at of the detail whose trajectory is shown
  let interactiveMarked = false;
  let controlPoints = null;

  const map = createMap(mapEl, $('#legend'), {
    basemapUrl: config.basemap_url,
    onHover: (i) => {
      charts.highlight(i);
      describeHover(i);
    },
  });
  const charts = createCharts($('#charts'), {
    onHover: (i) => {
      map.highlight(i);
      describeHover(i);
    },
  });

  function describeHover(i) {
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

  function setPosition(i) {
    if (!model || !model.n) return;
    i = Math.max(0, Math.min(model.n - 1, i));
    slider.value = String(i);
    map.setMarker(i);
    charts.setPlayback(i);
    const p = model.props[i];
    sliderOut.textContent = `step ${i + 1} of ${model.n} · ${clock(p.t - model.t0)}`;
    slider.setAttribute('aria-valuetext', sliderOut.textContent);
  }

  slider.addEventListener('input', () => setPosition(Number(slider.value)));
  $('#play').addEventListener('click', () => {
    const button = $('#play');
    if (playTimer) {
      stopPlay();
      return;
    }
    if (!model || !model.n) return;
    if (Number(slider.value) >= model.n - 1) setPosition(0);
    button.textContent = '❚❚ Pause';
    button.setAttribute('aria-pressed', 'true');
    let last = performance.now();
    let simT = model.props[Number(slider.value)].t;
    const tick = (now) => {
      const speed = Number($('#speed').value);
      simT += ((now - last) / 1000) * speed;
      last = now;
      let i = Number(slider.value);
      while (i < model.n - 1 && model.props[i + 1].t <= simT) ++i;
      setPosition(i);
      if (i >= model.n - 1) stopPlay();
      else playTimer = requestAnimationFrame(tick);
    };
    playTimer = requestAnimationFrame(tick);
  });
  function stopPlay() {
    cancelAnimationFrame(playTimer);
    playTimer = 0;
    $('#play').textContent = '▶ Play';
    $('#play').setAttribute('aria-pressed', 'false');
  }

  root.querySelectorAll('input[name="colour-by"]').forEach((r) =>
    r.addEventListener('change', () => {
      if (r.checked) map.setColouring(r.value);
    }),
  );
  root.querySelectorAll('input[data-layer]').forEach((c) =>
    c.addEventListener('change', () => map.setLayerVisible(c.dataset.layer, c.checked)),
  );

  // Downloads carry the token, so they go through fetch.
  root.querySelectorAll('[data-export]').forEach((b) =>
    b.addEventListener('click', async () => {
      const [f, label, ext] = EXPORTS.find((e) => e[0] === b.dataset.export);
      await runDownload(`/api/v1/sessions/${encodeURIComponent(id)}/export?format=${f}`, `${id}.${ext}`, label);
    }),
  );
  $('[data-raw]').addEventListener('click', () => runDownload(`/api/v1/sessions/${encodeURIComponent(id)}/raw`, `${id}.raw`, 'raw upload'));
  async function runDownload(path, name, label) {
    const out = $('#dl-status');
    out.classList.remove('error');
    out.textContent = `Preparing the ${label}…`;
    try {
      const r = await download(path, name);
      out.textContent = `Downloaded ${r.name} (${(r.bytes / 1024).toFixed(1)} kB).`;
    } catch (err) {
      out.classList.add('error');
      out.textContent = `${label}: ${err.message}`;
    }
  }

  $('#reprocess').addEventListener('submit', async (e) => {
    e.preventDefault();
    const out = $('#rp-status');
    out.classList.remove('error');
    const d = new FormData(e.target);
    const body = { mode: d.get('mode'), learn_walls: d.get('learn_walls') === 'on' };
    for (const k of ['height_m', 'leg_length_m', 'declination_deg', 'grid_azimuth_deg', 'storey_height_m']) {
      const v = String(d.get(k) || '').trim();
      if (v !== '') body[k] = Number(v);
    }
    const a = String(d.get('a_m') || '').trim(), b = String(d.get('b_m_per_hz') || '').trim();
    if (a !== '' || b !== '') {
      if (a === '' || b === '') {
        out.classList.add('error');
        out.textContent = 'The step model needs both a and b.';
        return;
      }
      body.step_model = { a_m: Number(a), b_m_per_hz: Number(b) };
    }
    try {
      const s = await postJson(`/api/v1/sessions/${encodeURIComponent(id)}/reprocess`, body);
      out.textContent = `Queued (status ${s.status}); the map follows when it is done.`;
      refresh();
    } catch (err) {
      out.classList.add('error');
      out.textContent = err instanceof ApiError ? `${err.title}: ${err.detail}` : err.message;
    }
  });

  function fillReprocess(params) {
    if (!params || root.dataset.reprocessFilled) return;
    root.dataset.reprocessFilled = '1';
    const set = (name, v) => {
      const el = root.querySelector(`#reprocess [name="${name}"]`);
      if (el && v !== undefined && v !== null) el.value = String(v);
    };
    set('mode', params.mode);
    set('height_m', params.height_m);
    set('leg_length_m', params.leg_length_m);
    set('declination_deg', params.declination_deg);
    set('grid_azimuth_deg', params.grid_azimuth_deg);
    set('storey_height_m', params.storey_height_m);
    const walls = root.querySelector('#reprocess [name="learn_walls"]');
    if (walls) walls.checked = params.learn_walls !== false;
    if (params.step_model) {
      set('a_m', params.step_model.a_m);
      set('b_m_per_hz', params.step_model.b_m_per_hz);
    }
  }

  function showHead(s) {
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

  function fetchTrajectory() {
    return getJsonWithProgress(`/api/v1/sessions/${encodeURIComponent(id)}/trajectory`, (got, total) => {
      if (model) return;
      progress.hidden = false;
      if (total) {
        progressBar.max = total;
        progressBar.value = got;
      }
      progressText.textContent = `Loading the walk… ${(got / 1e6).toFixed(1)}${total ? ` of ${(total / 1e6).toFixed(1)}` : ''} MB`;
    });
  }
  // The first look asks for everything at once: the session, its trajectory, its control points.
  let early = fetchTrajectory();
  early.catch(() => {});
  const earlyControlPoints = controlPointsOf(id);

  async function loadTrajectory(s) {
    const live = s.status === 'live';
    if (!model) {
      progress.hidden = false;
      progressText.textContent = 'Loading the walk…';
    }
    let doc;
    try {
      const pending = early || fetchTrajectory();
      early = null;
      doc = await pending;
    } catch (err) {
      if (live && err.status === 404) {
        progressText.textContent = 'Live: waiting for the first steps…';
        progressBar.removeAttribute('value');
        return;
      }
      throw err;
    }
    if (disposed) return;
    performance.mark('traverse-trajectory');
    if (controlPoints === null) controlPoints = await earlyControlPoints;
    const fresh = !model;
    progressText.textContent = `Drawing ${doc.features ? doc.features.length - 1 : 0} steps…`;
    await nextFrame();
    if (disposed) return;
    const m = modelOf(doc, controlPoints);
    const keep = model ? Number(slider.value) : -1;
    const wasAtEnd = model && keep >= model.n - 1;
    model = m;
    map.setData(m, { fit: fresh });
    performance.mark('traverse-map');
    slider.max = String(Math.max(0, m.n - 1));
    slider.disabled = m.n === 0;
    progress.hidden = true;
    renderSummary($('#summary'), s, m.summary);
    document.body.dataset.ready = 'map';
    await nextFrame();
    if (disposed) return;
    performance.mark('traverse-map-drawn');
    charts.setData(m);
    performance.mark('traverse-charts');
    // A live walk's marker stays at its end while the walk grows.
    setPosition(live && (wasAtEnd || keep < 0) ? m.n - 1 : keep < 0 ? 0 : keep);
    if (live && $('#follow').checked && !fresh) map.follow(m.n - 1);
    if (!interactiveMarked) {
      interactiveMarked = true;
      root.dataset.interactiveMs = String(Math.round(performance.now() - t0));
      performance.mark('traverse-interactive');
    }
    document.body.dataset.ready = 'session';
  }

  async function refresh() {
    clearTimeout(pollTimer);
    if (disposed) return;
    try {
      const s = await getJson(`/api/v1/sessions/${encodeURIComponent(id)}`);
      if (disposed) return;
      performance.mark('traverse-detail');
      showHead(s);
      fillReprocess(s.params);
      if (!model) renderSummary($('#summary'), s, s.summary);
      if (s.status === 'done' && loadedFor !== s.updated_at) {
        loadedFor = s.updated_at;
        await loadTrajectory(s);
      } else if (s.status === 'live') {
        await loadTrajectory(s);
      } else if (s.status === 'queued' || s.status === 'processing') {
        early = null;  // asked before the reconstruction: ask again when it is done
        progress.hidden = false;
        progressText.textContent =
          s.status === 'processing'
            ? 'Reconstructing the walk…'
            : s.error
              ? 'Waiting for space on the server’s disk to reconstruct the walk…'
              : 'Waiting for a worker to reconstruct the walk…';
        progressBar.removeAttribute('value');
      } else if (s.status === 'failed') {
        early = null;
        progress.hidden = true;
      }
      lastStatus = s.status;
      if (['live', 'queued', 'processing'].includes(s.status)) pollTimer = setTimeout(refresh, s.status === 'live' ? 2000 : 1000);
    } catch (err) {
      if (disposed) return;
      progress.hidden = false;
      progressBar.remove();
      progressText.textContent = err instanceof ApiError && err.status === 404 ? `No session ${id} on this server.` : `Could not load the session: ${err.message}`;
      progress.classList.add('error');
      if (['live', 'queued', 'processing'].includes(lastStatus)) pollTimer = setTimeout(refresh, 3000);
    }
  }

  refresh();
  return {
    dispose() {
      disposed = true;
      clearTimeout(pollTimer);
      stopPlay();
      map.dispose();
      charts.dispose();
    },
  };
}
