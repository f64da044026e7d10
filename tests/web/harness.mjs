// A real `traverse serve` (TRAVERSE_BIN) on an ephemeral port with a temporary data directory,
// and Debian's Chromium driven by playwright-core (from web/node_modules), for the review page's
// tests and benchmark. No mocks: the page talks to the server as a person's browser would.
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { existsSync, mkdtempSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const SOURCE_DIR = process.env.TRAVERSE_SOURCE_DIR || path.resolve(here, '..', '..');
export const BIN = process.env.TRAVERSE_BIN || path.join(SOURCE_DIR, 'build', 'release', 'traverse');
export const WEB_DIST = process.env.TRAVERSE_WEB_DIST || path.join(path.dirname(BIN), 'web-dist');
export const CHROMIUM = process.env.TRAVERSE_CHROMIUM || '/usr/bin/chromium';
export const ARTIFACTS = process.env.TRAVERSE_ARTIFACTS || path.join(path.dirname(BIN), 'test-artifacts');

export function chromiumMissing() {
  return existsSync(CHROMIUM) ? '' : `${CHROMIUM} is missing (apt-get install chromium)`;
}

export function playwright() {
  const require = createRequire(path.join(SOURCE_DIR, 'web', 'package.json'));
  return require('playwright-core');
}

export async function launchBrowser() {
  const { chromium } = playwright();
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-dev-shm-usage'],
  });
}

export function traverse(...args) {
  return execFileSync(BIN, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 1 << 26 });
}

export function tempDir(prefix = 'traverse-web-') {
  return mkdtempSync(path.join(tmpdir(), prefix));
}

// Writes a simulated walk and returns its bytes.
export function simulate(scenario, dir, ...extra) {
  const out = path.join(dir, `${scenario}${extra.includes('--as') ? '.' + extra[extra.indexOf('--as') + 1] : ''}.session`);
  traverse('simulate', scenario, '-o', out, ...extra);
  return readFileSync(out);
}

export class Server {
  constructor({ publicRead = false, extraArgs = [], workers = 2 } = {}) {
    this.root = tempDir();
    this.data = path.join(this.root, 'data');
    mkdirSync(this.data);
    this.publicRead = publicRead;
    this.extraArgs = extraArgs;
    this.workers = workers;
    this.tokens = {};
  }

  token(role, name = role) {
    const out = traverse('token', 'create', '--data', this.data, '--name', name, '--role', role).trim().split('\n');
    this.tokens[role] = out[out.length - 1].trim();
    return this.tokens[role];
  }

  async start() {
    const args = ['serve', '--data', this.data, '--listen', '127.0.0.1:0', '--web-dir', WEB_DIST, '--workers', String(this.workers), ...this.extraArgs];
    if (this.publicRead) args.push('--public-read');
    this.proc = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    this.log = '';
    this.proc.stderr.on('data', (d) => {
      this.log += d;
      if (this.log.length > 1 << 20) this.log = this.log.slice(-(1 << 19));
    });
    this.url = await new Promise((resolve, reject) => {
      let out = '';
      const timer = setTimeout(() => reject(new Error(`the server did not start: ${this.log}`)), 30_000);
      this.proc.stdout.on('data', (d) => {
        out += d;
        const m = /Traverse is listening on (\S+)/.exec(out);
        if (m) {
          clearTimeout(timer);
          resolve(m[1]);
        }
      });
      this.proc.on('exit', (code) => reject(new Error(`the server exited (${code}): ${this.log}`)));
    });
    return this;
  }

  async request(method, p, { body, token, headers = {} } = {}) {
    const h = { ...headers };
    if (token) h.Authorization = `Bearer ${token}`;
    const resp = await fetch(this.url + p, { method, body, headers: h });
    const text = await resp.text();
    let json = null;
    try {
      json = JSON.parse(text);
    } catch {
      json = null;
    }
    return { status: resp.status, headers: resp.headers, text, json };
  }

  async waitDone(id, token, timeoutMs = 120_000) {
    const deadline = Date.now() + timeoutMs;
    let last = null;
    while (Date.now() < deadline) {
      last = await this.request('GET', `/api/v1/sessions/${id}`, { token });
      if (last.json && ['done', 'failed'].includes(last.json.status)) return last.json;
      await new Promise((r) => setTimeout(r, 100));
    }
    throw new Error(`session ${id} not finished: ${last && last.text}`);
  }

  // Stops the server and keeps its data directory.
  async halt() {
    if (this.proc && this.proc.exitCode === null) {
      const exited = new Promise((r) => this.proc.once('exit', r));
      this.proc.kill('SIGTERM');
      await Promise.race([exited, new Promise((r) => setTimeout(r, 20_000))]);
      if (this.proc.exitCode === null) this.proc.kill('SIGKILL');
    }
  }

  async stop() {
    await this.halt();
    rmSync(this.root, { recursive: true, force: true });
  }
}
