// The three.js example page (www/examples/three.html) in headless chromium:
// three from its npm package through an import map, PLYLoader, ColorSmoother
// on the geometry's own color attribute; the colors it shows equal the CLI's.
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import { serve } from '../../scripts/serve.mjs';
import * as cs from '../../www/lib/node.mjs';
import { launch } from './browser.mjs';
import { richPly, root } from './helpers.mjs';
import { expectedLinearBytes, geometryOf } from './three-helpers.mjs';

let server;
let browser;
let dir;

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'colorsmooth-three-page-'));
  server = await serve(fileURLToPath(new URL('www/', root)));
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await server?.close();
  rmSync(dir, { recursive: true, force: true });
});

test('the three.js example smooths a PLY as the CLI does, and toggles before/after', async () => {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${server.url}examples/three.html`);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });

  const bytes = richPly(cs, 'binary_big_endian', 'uchar');
  const path = join(dir, 'scan.ply');
  writeFileSync(path, bytes);
  await page.setInputFiles('#file', path);
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('3,072 points'));
  assert.match(await page.textContent('#status'), /Uint8Array \(normalized\), linear-sRGB/);

  await page.selectOption('#filter', 'gaussian');
  await page.fill('#radius', '0.08');
  await page.click('#smooth');
  await page.waitForSelector('body[data-smoothed="1"]', { timeout: 30000 });
  const shown = () => page.evaluate(() => Array.from(window.example.points.geometry.getAttribute('color').array));

  const geometry = geometryOf(bytes);
  const linear = geometry.getAttribute('color').array;
  const expected = expectedLinearBytes(geometry.getAttribute('position').array, linear, { filter: 'gaussian', radius: 0.08 }, dir);
  assert.deepEqual(await shown(), Array.from(expected));
  await page.uncheck('#after');
  assert.deepEqual(await shown(), Array.from(linear));
  await page.check('#after');
  assert.deepEqual(await shown(), Array.from(expected));
  await page.screenshot({ path: join(dir, 'three.png') });
  assert.deepEqual(errors, []);
  await page.close();
});
