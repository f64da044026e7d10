// Reprocessing a session: the stored upload reconstructed again with other subject parameters
// (admin token). The form starts from the session's own parameters; an empty field keeps them.
import { postJson, ApiError } from './api.js';

const NUMBERS = ['height_m', 'leg_length_m', 'declination_deg', 'grid_azimuth_deg', 'storey_height_m'];

// The panel's markup, indented for its place in the session page's side column.
export function reprocessPanel() {
  return `<section class="panel" aria-labelledby="rp-title">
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
        </section>`;
}

// The request body from the form, or a message when the step model is half given.
function bodyOf(form) {
  const d = new FormData(form);
  const body = { mode: d.get('mode'), learn_walls: d.get('learn_walls') === 'on' };
  for (const k of NUMBERS) {
    const v = String(d.get(k) || '').trim();
    if (v !== '') body[k] = Number(v);
  }
  const a = String(d.get('a_m') || '').trim(), b = String(d.get('b_m_per_hz') || '').trim();
  if (a !== '' || b !== '') {
    if (a === '' || b === '') return { error: 'The step model needs both a and b.' };
    body.step_model = { a_m: Number(a), b_m_per_hz: Number(b) };
  }
  return { body };
}

// Wires the form; onQueued runs once the server has queued the reconstruction. Returns fill,
// which puts the session's parameters into the form the first time they are known.
export function setUpReprocess(root, id, onQueued) {
  root.querySelector('#reprocess').addEventListener('submit', async (e) => {
    e.preventDefault();
    const out = root.querySelector('#rp-status');
    out.classList.remove('error');
    const { body, error } = bodyOf(e.target);
    if (error) {
      out.classList.add('error');
      out.textContent = error;
      return;
    }
    try {
      const s = await postJson(`/api/v1/sessions/${encodeURIComponent(id)}/reprocess`, body);
      out.textContent = `Queued (status ${s.status}); the map follows when it is done.`;
      onQueued();
    } catch (err) {
      out.classList.add('error');
      out.textContent = err instanceof ApiError ? `${err.title}: ${err.detail}` : err.message;
    }
  });

  return function fill(params) {
    if (!params || root.dataset.reprocessFilled) return;
    root.dataset.reprocessFilled = '1';
    const set = (name, v) => {
      const el = root.querySelector(`#reprocess [name="${name}"]`);
      if (el && v !== undefined && v !== null) el.value = String(v);
    };
    set('mode', params.mode);
    for (const k of NUMBERS) set(k, params[k]);
    const walls = root.querySelector('#reprocess [name="learn_walls"]');
    if (walls) walls.checked = params.learn_walls !== false;
    if (params.step_model) {
      set('a_m', params.step_model.a_m);
      set('b_m_per_hz', params.step_model.b_m_per_hz);
    }
  };
}
