// A session's downloads: its trajectory in each export format, and the raw upload as it came.
// They carry the token, so they go through fetch rather than plain links.
import { download } from './api.js';
import { esc } from './format.js';

// format (the export's ?format=), label, file extension
const EXPORTS = [
  ['gpkg', 'GeoPackage', 'gpkg'],
  ['gpx', 'GPX', 'gpx'],
  ['kml', 'KML', 'kml'],
  ['geojson', 'GeoJSON', 'geojson'],
  ['csv', 'CSV', 'csv'],
  ['fgb', 'FlatGeobuf', 'fgb'],
  ['shp', 'Shapefile (zip)', 'zip'],
];

// The panel's markup, indented for its place in the session page's side column.
export function downloadsPanel() {
  return `<section class="panel" aria-labelledby="dl-title">
          <h2 id="dl-title">Downloads</h2>
          <div class="downloads">
            ${EXPORTS.map(([f, label]) => `<button type="button" class="secondary" data-export="${f}">${esc(label)}</button>`).join('')}
            <button type="button" class="secondary" data-raw>Raw upload</button>
          </div>
          <p id="dl-status" class="hint" role="status" aria-live="polite"></p>
        </section>`;
}

export function setUpDownloads(root, id) {
  async function run(path, name, label) {
    const out = root.querySelector('#dl-status');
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
  root.querySelectorAll('[data-export]').forEach((b) =>
    b.addEventListener('click', async () => {
      const [f, label, ext] = EXPORTS.find((e) => e[0] === b.dataset.export);
      await run(`/api/v1/sessions/${encodeURIComponent(id)}/export?format=${f}`, `${id}.${ext}`, label);
    }),
  );
  root
    .querySelector('[data-raw]')
    .addEventListener('click', () => run(`/api/v1/sessions/${encodeURIComponent(id)}/raw`, `${id}.raw`, 'raw upload'));
}
