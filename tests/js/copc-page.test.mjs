// The COPC viewer (www/examples/copc.html) in headless chromium, against
// the repository's server answering range requests: a generated COPC opens
// by ?url=, its nodes are drawn level by level, only part of the file is
// fetched, and "smooth what you see" gives, in a worker, the CLI's --region
// bytes for the box the view shows; a dropped File works the same.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import { serve } from '../../scripts/serve.mjs';
import { launch } from './browser.mjs';
import { cliFlags, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
// Generated into target/ (ignored by git): the server serves the repository.
const dir = fileURLToPath(new URL('target/copc-page/', root));
const copc = join(dir, 'scene.copc.laz');
let server;
let browser;

before(async () => {
  mkdirSync(dir, { recursive: true });
  const scene = join(dir, 'scene.ply');
  execFileSync(cli, ['scene', scene, '--width', '1280', '--height', '960']);
  execFileSync(cli, ['copc', scene, copc]);
  server = await serve(fileURLToPath(root));
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await server?.close();
});

/** Zooms the view in (the mouse wheel, as a user does) and waits for the nodes it then needs. */
async function zoomIn(page) {
  await page.mouse.move(450, 330);
  for (let i = 0; i < 6; i++) await page.mouse.wheel(0, -400);
  await page.waitForTimeout(500);
  await page.waitForSelector('body[data-settled=true]', { timeout: 60000 });
}

/** A checksum of the region's colors as shown. */
const shownSum = (page) => page.evaluate(() => window.example.regionPoints.geometry.getAttribute('color').array.reduce((s, v) => (s * 31 + v) >>> 0, 7));

async function smoothWhatIsSeen(page) {
  await zoomIn(page);
  await page.selectOption('#filter', 'bilateral');
  await page.fill('#radius', '0.02');
  await page.click('#smooth-view');
  await page.waitForSelector('body[data-smoothed="1"]', { timeout: 60000 });
  const { box, laz, points } = await page.evaluate(() => ({ box: window.example.box, laz: Array.from(window.example.region.laz), points: window.example.region.points }));
  const region = join(dir, 'region.laz');
  execFileSync(cli, ['smooth', copc, region, ...cliFlags({ filter: 'bilateral', radius: 0.02 }), '--region', box.join(',')]);
  assert.deepEqual(Buffer.from(laz), readFileSync(region), 'the CLI\'s --region bytes');
  return points;
}

test('the COPC viewer streams a COPC by range requests and smooths what it shows as the CLI\'s --region', async () => {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${server.url}www/examples/copc.html?url=/target/copc-page/scene.copc.laz`);
  await page.waitForSelector('body[data-opened=true]', { timeout: 30000 });
  await page.waitForSelector('body[data-settled=true]', { timeout: 60000 });
  const view = await page.evaluate(() => ({ drawn: window.example.points, nodes: window.example.drawn.size, all: window.example.reader.nodes.length, bytes: window.example.bytes, total: window.example.reader.points }));
  assert.ok(view.drawn > 0 && view.nodes >= 1, JSON.stringify(view));
  assert.ok(view.bytes < statSync(copc).size, `${view.bytes} bytes fetched`);
  assert.match(await page.textContent('#stats'), /points drawn, .* nodes; .* MB fetched/);
  const points = await smoothWhatIsSeen(page);
  assert.ok(points > 1000, `${points} points smoothed`);
  // Zoomed in, the view drew deeper nodes; before and after toggle.
  const zoomed = await page.evaluate(() => window.example.drawn.size);
  assert.ok(zoomed > view.nodes, `${zoomed} nodes drawn zoomed in, ${view.nodes} before`);
  const after = await shownSum(page);
  await page.uncheck('#after');
  assert.notEqual(await shownSum(page), after);
  await page.check('#after');
  assert.equal(await shownSum(page), after);
  await page.screenshot({ path: join(dir, 'copc.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('a COPC chosen as a File opens and smooths in the viewer too', async () => {
  const page = await browser.newPage({ viewport: { width: 900, height: 600 } });
  await page.goto(`${server.url}www/examples/copc.html`);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  await page.setInputFiles('#copc-file', copc);
  await page.waitForSelector('body[data-opened=true]', { timeout: 30000 });
  await page.waitForSelector('body[data-settled=true]', { timeout: 60000 });
  assert.ok((await smoothWhatIsSeen(page)) > 0);
  // A URL that is not there is named.
  await page.fill('#url', '/target/copc-page/missing.copc.laz');
  await page.click('#open');
  await page.waitForFunction(() => document.getElementById('status').className === 'error');
  assert.match(await page.textContent('#status'), /missing\.copc\.laz: .*404/);
  await page.close();
});

test('a COPC on another origin is named when its server refuses the page or hides Content-Range', async (t) => {
  const bytes = readFileSync(copc);
  // Another origin: /plain answers range requests without CORS headers,
  // /hidden allows the page's origin but does not expose Content-Range,
  // /open allows it and exposes what the reader needs.
  const other = createServer((request, response) => {
    const mode = request.url.split('/')[1];
    const cors = mode === 'plain' ? {} : { 'Access-Control-Allow-Origin': '*', ...(mode === 'open' ? { 'Access-Control-Expose-Headers': 'Content-Range, ETag' } : {}) };
    const range = /^bytes=(\d+)-(\d+)$/.exec(request.headers.range ?? '');
    if (request.method === 'OPTIONS') {
      response.writeHead(204, { ...cors, 'Access-Control-Allow-Headers': 'Range' }).end();
      return;
    }
    const [start, end] = range ? [Number(range[1]), Math.min(Number(range[2]), bytes.length - 1)] : [0, bytes.length - 1];
    response.writeHead(range ? 206 : 200, { ...cors, ETag: '"1"', 'Content-Range': `bytes ${start}-${end}/${bytes.length}` }).end(bytes.subarray(start, end + 1));
  });
  await new Promise((resolve) => other.listen(0, '127.0.0.1', resolve));
  other.unref(); // a failed assertion must not leave the test's process running
  t.after(() => other.close());
  // "localhost" is another origin than the page's 127.0.0.1.
  const base = `http://localhost:${other.address().port}`;
  const page = await browser.newPage();
  t.after(() => page.close());
  await page.goto(`${server.url}www/examples/copc.html`);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  const opened = (url) => page.evaluate(async (url) => {
    const { openCopc } = await import('/www/lib/index.js');
    try {
      const reader = await openCopc(url, { retries: 0 });
      return `${reader.points} points`;
    } catch (error) {
      return error.message;
    }
  }, url);
  assert.match(await opened(`${base}/plain/scene.copc.laz`), /could not be fetched .*cross-origin request the server refused/);
  assert.match(await opened(`${base}/hidden/scene.copc.laz`), /no Content-Range the page can read.*Access-Control-Expose-Headers/);
  assert.match(await opened(`${base}/open/scene.copc.laz`), /^\d+ points$/);
});
