// Refuses a web/package-lock.json that pins a package which does not run on the oldest Node the
// review page is built with: the floor in package.json's engines.node, Debian 12's nodejs (the
// README's `make test` and the Docker build use it). The development machines carry a newer Node,
// so without this a lock needing one builds there and fails only on a clean Debian 12.
// Run by web/web.cmake before `npm ci`; reads the two files, no network. Node's engines ranges
// are npm semver ranges; this reads the forms they use (||, >=, >, <, <=, =, ^, ~, x, a - b).
import { readFileSync } from 'node:fs';

const read = (name) => JSON.parse(readFileSync(new URL(name, import.meta.url), 'utf8'));

// "18.19" → [18, 19, null]; "x", "*" or "" → [null, null, null]; a prerelease tag is ignored.
function partial(text) {
  const m = /^v?(\d+|[xX*])?(?:\.(\d+|[xX*]))?(?:\.(\d+|[xX*]))?(?:[-+].*)?$/.exec(text);
  if (!m) throw new Error(`not a version: "${text}"`);
  const part = (s) => (s === undefined || /^[xX*]$/.test(s) ? null : Number(s));
  const v = [part(m[1]), part(m[2]), part(m[3])];
  // "1.x.3" means "1.x": nothing after a wildcard counts
  for (let i = 1; i < 3; ++i) if (v[i - 1] === null) v[i] = null;
  return v;
}

const compare = (a, b) => a[0] - b[0] || a[1] - b[1] || a[2] - b[2];
const filled = (v) => v.map((n) => n ?? 0);
// The smallest version above every version that `v` (a partial one) stands for.
function next(v) {
  if (v[1] === null) return [v[0] + 1, 0, 0];
  if (v[2] === null) return [v[0], v[1] + 1, 0];
  return null;
}

// Whether the full version `have` satisfies one comparator such as ">=18.0.0", "^20.19" or "1.x".
function comparator(have, op, v) {
  if (v[0] === null) return op !== '<' && op !== '>';
  const lo = filled(v);
  const up = next(v);
  switch (op) {
    case '':
    case '=':
      return compare(have, lo) >= 0 && (up ? compare(have, up) < 0 : compare(have, lo) === 0);
    case '>=':
      return compare(have, lo) >= 0;
    case '>':
      return up ? compare(have, up) >= 0 : compare(have, lo) > 0;
    case '<':
      return compare(have, lo) < 0;
    case '<=':
      return up ? compare(have, up) < 0 : compare(have, lo) <= 0;
    case '~':
    case '~>':
      return compare(have, lo) >= 0 && compare(have, v[1] === null ? [v[0] + 1, 0, 0] : [v[0], v[1] + 1, 0]) < 0;
    case '^': {
      let ceil;
      if (v[0] > 0 || v[1] === null) ceil = [v[0] + 1, 0, 0];
      else if (v[1] > 0 || v[2] === null) ceil = [0, v[1] + 1, 0];
      else ceil = [0, 0, v[2] + 1];
      return compare(have, lo) >= 0 && compare(have, ceil) < 0;
    }
    default:
      throw new Error(`unknown operator "${op}"`);
  }
}

export function satisfies(have, range) {
  return range.split('||').some((set) => {
    set = set.trim();
    const hyphen = /^(\S+)\s+-\s+(\S+)$/.exec(set);
    if (hyphen) return comparator(have, '>=', partial(hyphen[1])) && comparator(have, '<=', partial(hyphen[2]));
    const terms = set.replace(/(<=|>=|~>|[<>=^~])\s+/g, '$1').split(/\s+/).filter(Boolean);
    return terms.every((term) => {
      const [, op, version] = /^(<=|>=|~>|[<>=^~]?)(.*)$/.exec(term);
      return comparator(have, op, partial(version));
    });
  });
}

function main() {
  const pkg = read('package.json');
  const lock = read('package-lock.json');
  const floorText = pkg.engines && pkg.engines.node;
  const m = /^>=\s*(v?\d+\.\d+(?:\.\d+)?)$/.exec(floorText || '');
  if (!m) throw new Error(`web/package.json: engines.node should read ">=MAJOR.MINOR", not ${JSON.stringify(floorText)}`);
  const floor = filled(partial(m[1]));
  const bad = [];
  for (const [where, entry] of Object.entries(lock.packages || {})) {
    const range = where && entry.engines && entry.engines.node;
    if (typeof range !== 'string') continue;
    let ok;
    try {
      ok = satisfies(floor, range);
    } catch (e) {
      bad.push(`${where.replace(/^.*node_modules\//, '')} ${entry.version}: engines.node "${range}" unreadable (${e.message})`);
      continue;
    }
    if (!ok) bad.push(`${where.replace(/^.*node_modules\//, '')} ${entry.version} needs node "${range}"`);
  }
  if (bad.length) {
    console.error(`web/package-lock.json pins packages that do not run on Node ${floor.join('.')}, the oldest this page ` +
      `is built with (package.json engines.node "${floorText}", Debian 12's nodejs):\n  ${bad.join('\n  ')}\n` +
      `Pick versions whose engines accept it (npm view <package>@<version> engines) and regenerate the lock.`);
    process.exit(1);
  }
}

main();
