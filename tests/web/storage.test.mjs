// The review page when the server's disk is full, against a real `traverse serve` whose data
// directory is a small tmpfs filled up: a session whose result did not fit waits in the queue,
// and the page says why, in the list and on the session's page; once space is freed the job
// runs and the page follows it to done. Needs the right to mount (root, as in CI); skips saying
// so otherwise.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { closeSync, openSync, rmSync, statfsSync, writeSync } from 'node:fs';
import path from 'node:path';
import { Server, chromiumMissing, launchBrowser, simulate, tempDir } from './harness.mjs';

let server, browser, page, admin, device, work, filler, mounted = false;
let skip = chromiumMissing();

// Writes zeros to the filler until at most `leave` bytes are free.
function fill(leave) {
  const fd = openSync(filler, 'a');
  try {
    for (const chunk of [1 << 20, 1 << 16, 1 << 12]) {
      const zeros = Buffer.alloc(chunk);
      for (;;) {
        const st = statfsSync(server.data);
        if (st.bavail * st.bsize - chunk < leave) break;
        try {
          writeSync(fd, zeros);
        } catch {
          break;
        }
      }
    }
  } finally {
    closeSync(fd);
  }
}

before(async () => {
  if (skip) return;
  work = tempDir('traverse-web-storage-');
  server = new Server({ workers: 1 });
  try {
    execFileSync('mount', ['-t', 'tmpfs', '-o', 'size=24m', 'tmpfs', server.data], { stdio: 'pipe' });
    mounted = true;
  } catch (e) {
    skip = `cannot mount a small tmpfs to fill (needs root): ${String(e.stderr || e.message).trim()}`;
    return;
  }
  filler = path.join(server.data, 'filler');
  admin = server.token('admin');
  device = server.token('device', 'phone');
  await server.start();
  browser = await launchBrowser();
  page = await (await browser.newContext({ viewport: { width: 1400, height: 1000 } })).newPage();
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.halt();
  if (mounted) execFileSync('umount', ['-l', server.data]);
  if (server) await server.stop();
  if (work) rmSync(work, { recursive: true, force: true });
});

test('a session waiting for storage says why in the list and on its page, then runs once space is freed', async (t) => {
  if (skip) {
    t.skip(skip);
    return;
  }
  const body = simulate('straight', work);
  // Room for the raw bytes and the session's row, not for the reconstructed steps.
  fill(body.length + 160 * 1024);
  const up = await server.request('POST', '/api/v1/sessions', {
    body,
    token: device,
    headers: { 'Content-Type': 'application/json' },
  });
  assert.equal(up.status, 201, up.text);
  const id = up.json.id;
  const deadline = Date.now() + 60_000;
  let s = null;
  while (Date.now() < deadline) {
    s = (await server.request('GET', `/api/v1/sessions/${id}`, { token: admin })).json;
    if (/waiting for storage/.test(s.error || '')) break;
    assert.notEqual(s.status, 'failed', JSON.stringify(s));
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.match(s.error || '', /disk is full/);

  await page.goto(server.url + '/');
  await page.waitForSelector('#sign-in-dialog[open]');
  await page.fill('#token-input', admin);
  await page.click('#sign-in-submit');
  await page.waitForFunction(() => document.body.dataset.ready === 'home');
  const row = await page.waitForSelector(`#sessions-body tr[data-id="${id}"] .session-error`);
  assert.match(await row.textContent(), /waiting for storage/);

  await page.click(`tr[data-id="${id}"] a`);
  await page.waitForFunction(() => /^Queued again: waiting for storage/.test(document.querySelector('#s-error')?.textContent ?? ''));
  assert.match(await page.textContent('#s-error'), /disk is full/);
  assert.match(await page.textContent('#s-progress-text'), /Waiting for space on the server’s disk/);

  // Space freed: the job runs (the workers pause 10 s after a full disk) and the page follows.
  rmSync(filler);
  await page.waitForFunction(() => document.querySelector('#s-status')?.textContent === 'done', null, { timeout: 90_000 });
  assert.equal(await page.textContent('#s-error'), '');
});
