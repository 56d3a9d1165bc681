// A 10-million-point binary PLY (150 MB) in the demo page, headless chromium:
// read in the file worker, drawn, smoothed with the mean filter by 2 workers,
// downloaded byte for byte as the CLI writes it, with the memory each part
// holds logged. A 20-million-point one (300 MB, 15 bytes a point: the
// smallest a PLY with colors holds), above the page's limit, opens to stream
// and smooths within the memory budget, 2 tiles at once, downloaded as the
// CLI's --memory run writes it. A header declaring more points than the
// page takes is refused from its first bytes.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { closeSync, mkdtempSync, openSync, readFileSync, readdirSync, rmSync, writeSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import { openDemoPage } from './browser.mjs';
import { root, sha256 } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
let demo;
let page;
let dir;
let crashed = false;

/**
 * A WIDTH×HEIGHT grid 1 mm apart on a gently curved sheet, colors a
 * gradient with deterministic speckle: x y z float, red green blue uchar
 * (15 bytes).
 */
function writeBigPly(path, WIDTH = 4000, HEIGHT = 2500) {
  const n = WIDTH * HEIGHT;
  const header = `ply\nformat binary_little_endian 1.0\ncomment ${n} points for the page test\nelement vertex ${n}\n` +
    'property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n';
  const fd = openSync(path, 'w');
  writeSync(fd, header);
  const rows = 100;
  const chunk = Buffer.alloc(15 * WIDTH * rows);
  let seed = 12345;
  for (let y0 = 0; y0 < HEIGHT; y0 += rows) {
    const end = Math.min(HEIGHT, y0 + rows);
    for (let y = y0; y < end; y++) {
      for (let x = 0; x < WIDTH; x++) {
        const at = 15 * ((y - y0) * WIDTH + x);
        const px = x * 0.001;
        const py = y * 0.001;
        chunk.writeFloatLE(px, at);
        chunk.writeFloatLE(py, at + 4);
        chunk.writeFloatLE(2 + 0.05 * Math.sin(px) * Math.cos(py), at + 8);
        seed = (seed * 1103515245 + 12345) >>> 0;
        const speckle = (seed >>> 24) - 128;
        chunk[at + 12] = Math.max(0, Math.min(255, (x * 255) / WIDTH + speckle / 4));
        chunk[at + 13] = Math.max(0, Math.min(255, (y * 255) / HEIGHT + speckle / 4));
        chunk[at + 14] = Math.max(0, Math.min(255, 128 + speckle / 2));
      }
    }
    writeSync(fd, chunk, 0, 15 * WIDTH * (end - y0));
  }
  closeSync(fd);
}

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'colorsmooth-big-'));
  demo = await openDemoPage({ width: 1200, height: 800 }, (p) => p.on('crash', () => (crashed = true)));
  page = demo.page;
});

after(async () => {
  await demo?.close();
  rmSync(dir, { recursive: true, force: true });
});

const mb = (bytes) => `${(bytes / 2 ** 20).toFixed(0)} MiB`;

/** Peak resident memory (VmHWM) of this machine's chromium processes of a type. */
function chromiumPeak(type) {
  let total = 0;
  for (const pid of readdirSync('/proc').filter((p) => /^\d+$/.test(p))) {
    try {
      const cmdline = readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!cmdline.includes('chromium') || !cmdline.includes(`--type=${type}`)) continue;
      const hwm = /VmHWM:\s+(\d+) kB/.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
      total += hwm ? Number(hwm[1]) * 1024 : 0;
    } catch {
      // The process ended while being read.
    }
  }
  return total;
}

test('a 10-million-point PLY opens, draws, smooths with 2 workers and downloads as the CLI writes it', async () => {
  const input = join(dir, 'big.ply');
  writeBigPly(input);
  let started = Date.now();
  await page.setInputFiles('#file-input', input);
  await page.waitForFunction(() => /^big\.ply: 10,000,000 points/.test(document.getElementById('cloud-info').textContent), null, { timeout: 120000 });
  const openMs = Date.now() - started;
  const fileWorker = Number(await page.getAttribute('#cloud-info', 'data-file-worker-bytes'));
  // Drawn: the 3D view shows the sheet, not just the background.
  const shades = await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => {
    const gl = document.getElementById('gl');
    const probe = document.createElement('canvas');
    probe.width = 64;
    probe.height = 64;
    const ctx = probe.getContext('2d');
    ctx.drawImage(gl, 0, 0, 64, 64);
    const data = ctx.getImageData(0, 0, 64, 64).data;
    const seen = new Set();
    for (let i = 0; i < data.length; i += 4) seen.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    resolve(seen.size);
  }))));
  assert.ok(shades > 50, `the view shows ${shades} distinct colors`);

  for (const [id, value] of Object.entries({ radius: '0.0015', workers: '2', maxPairs: '4e9' })) await page.fill(`#${id}`, value);
  await page.selectOption('#filter', 'mean');
  await page.selectOption('#method', 'original');
  started = Date.now();
  await page.click('#run');
  await page.waitForFunction(() => document.getElementById('run-info').dataset.runs === '1', null, { timeout: 600000 });
  const runMs = Date.now() - started;
  assert.equal(await page.textContent('#message'), '');
  assert.match(await page.textContent('#run-info'), /mean \/ original, r = 0\.0015: smoothed 10,000,000 of 10,000,000 valid points .* with 2 workers/);
  const workerBytes = Number(await page.getAttribute('#run-info', 'data-worker-memory-bytes'));

  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 120000 }), page.click('#download')]);
  const got = join(dir, 'page.ply');
  await download.saveAs(got);
  const want = join(dir, 'cli.ply');
  execFileSync(cli, ['smooth', input, want, '--filter', 'mean', '--radius', '0.0015']);
  assert.equal(sha256(readFileSync(got)), sha256(readFileSync(want)), 'the download equals the CLI output');
  assert.equal(crashed, false);
  console.log(`# 10,000,000 points: opened in ${openMs} ms, smoothed in ${runMs} ms; wasm memory: file worker ${mb(fileWorker)}, each smoothing worker ${mb(workerBytes)}; ` +
    `peak resident: renderer (page and its workers) ${mb(chromiumPeak('renderer'))}, GPU process ${mb(chromiumPeak('gpu-process'))}`);
});

test('a 20-million-point PLY, above the page\'s limit, opens to stream and smooths within the memory budget as the CLI\'s --memory run does', async () => {
  const input = join(dir, 'twenty-million.ply');
  writeBigPly(input, 5000, 4001);
  await page.reload();
  await page.waitForSelector('body[data-ready=true]');
  await page.setInputFiles('#file-input', input);
  await page.waitForFunction(() => /to stream it/.test(document.getElementById('message').textContent), null, { timeout: 60000 });
  assert.match(await page.textContent('#cloud-info'), /^twenty-million\.ply: 20,005,000 points, .* streamed/);
  for (const [id, value] of Object.entries({ radius: '0.0015', workers: '2', memory: '256' })) await page.fill(`#${id}`, value);
  await page.selectOption('#filter', 'mean');
  await page.selectOption('#method', 'original');
  const started = Date.now();
  await page.click('#run');
  await page.waitForFunction(() => document.getElementById('run-info').dataset.runs === '1', null, { timeout: 600000 });
  const runMs = Date.now() - started;
  assert.equal(await page.textContent('#message'), '');
  const info = await page.textContent('#run-info');
  assert.match(info, /mean \/ original, r = 0\.0015: smoothed 20,005,000 of 20,005,000 valid points in [\d,]+ tiles .*; 2 at once\), planned peak [\d.]+ MiB within 256\.0 MiB/);
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 120000 }), page.click('#download')]);
  const got = join(dir, 'twenty-million-page.ply');
  await download.saveAs(got);
  const want = join(dir, 'twenty-million-cli.ply');
  execFileSync(cli, ['smooth', input, want, '--filter', 'mean', '--radius', '0.0015', '--memory', '256MiB']);
  assert.equal(sha256(readFileSync(got)), sha256(readFileSync(want)), 'the download equals the CLI\'s --memory output');
  await page.click('#clear-stored');
  assert.equal(crashed, false);
  console.log(`# 20,005,000 points streamed in ${runMs} ms: ${info.match(/in [\d,]+ tiles[^)]*\)/)[0]}`);
});

test('a header declaring more points than the page draws opens to stream, from its first bytes, and the run names a short body', async () => {
  const path = join(dir, 'huge.ply');
  const fd = openSync(path, 'w');
  writeSync(fd, 'ply\nformat binary_little_endian 1.0\nelement vertex 30000000\nproperty float x\nproperty float y\nproperty float z\n' +
    'property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n');
  // 4 MB of body: the page must not read it to refuse the file.
  writeSync(fd, Buffer.alloc(4 << 20));
  closeSync(fd);
  await page.setInputFiles('#file-input', path);
  await page.waitForFunction(() => /Opened huge\.ply to stream it/.test(document.getElementById('message').textContent));
  assert.match(await page.textContent('#cloud-info'), /^huge\.ply: 30,000,000 points, 4\.0 MiB — more than this page holds/);
  const runs = await page.getAttribute('#run-info', 'data-runs');
  await page.click('#run');
  await page.waitForFunction((b) => document.getElementById('run-info').dataset.runs !== (b ?? undefined), runs);
  assert.match(await page.textContent('#message'), /declares 30000000 `vertex` records .* but the body holds only 4194304 bytes/);
  assert.equal(crashed, false);
});
