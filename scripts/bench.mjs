// `npm run bench`: the wasm build timed in Node (1 thread, and ColorSmoother
// with 1 and 2 worker threads) and in headless chromium through the demo
// page's Web Workers (1 and 2), on the 640×480 kinect frame with Gaussian
// noise σ = 10. Medians of N runs; Markdown on stdout, JSON with --json FILE;
// --filter NAME times only that filter's rows.
import { writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { ColorSmoother, addNoise, makeScene, smooth } from '../www/lib/node.mjs';
import { serve } from './serve.mjs';
import { launch } from '../tests/js/browser.mjs';

const args = process.argv.slice(2);
const reps = Number(args[args.indexOf('--reps') + 1] ?? 0) || 3;
const jsonPath = args.includes('--json') ? args[args.indexOf('--json') + 1] : null;
const only = args.includes('--filter') ? args[args.indexOf('--filter') + 1] : null;
const configs = [
  { filter: 'bilateral', method: 'original', radius: 0.05 },
  { filter: 'gaussian', method: 'original', radius: 0.03 },
  { filter: 'mean', method: 'batch', radius: 0.05 },
  { filter: 'bilateral', method: 'variation', radius: 0.05 },
  { filter: 'lattice', method: 'original', radius: 0.05 },
  { filter: 'lattice', method: 'original', radius: 0.11 },
].filter((o) => !only || o.filter === only);

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const scene = makeScene('kinect', 640, 480, 0);
const colors = addNoise(scene.positions, scene.cleanColors, { kind: 'gaussian', sigma: 10, seed: 1, width: 640, height: 480 });
const rows = [];

async function time(fn) {
  const ts = [];
  for (let k = 0; k < reps; k++) {
    const t = performance.now();
    await fn();
    ts.push(performance.now() - t);
  }
  return median(ts);
}

for (const o of configs) {
  const direct = await time(() => smooth(scene.positions, colors, o));
  const row = { ...o, nodeDirectMs: direct };
  for (const workers of [1, 2]) {
    const pool = new ColorSmoother({ workers });
    await pool.smooth(scene.positions, colors, o); // warm the workers
    row[`nodeWorkers${workers}Ms`] = await time(() => pool.smooth(scene.positions, colors, o));
    pool.terminate();
  }
  rows.push(row);
}

// The page: load the 640×480 sample, add noise, run with 1 and 2 workers.
const server = await serve(fileURLToPath(new URL('../www/', import.meta.url)));
const browser = await launch();
try {
  const page = await browser.newPage();
  await page.goto(server.url);
  await page.waitForSelector('body[data-ready=true]');
  await page.selectOption('#sample-name', 'kinect');
  await page.selectOption('#sample-size', '640x480');
  await page.click('#load-sample');
  await page.click('#add-noise');
  for (const [k, o] of configs.entries()) {
    for (const workers of [1, 2]) {
      await page.fill('#workers', String(workers));
      await page.selectOption('#filter', o.filter);
      await page.selectOption('#method', o.method);
      await page.fill('#radius', String(o.radius));
      const ts = [];
      for (let r = 0; r < reps + 1; r++) {
        const before = await page.getAttribute('#run-info', 'data-runs');
        await page.click('#run');
        await page.waitForFunction((b) => document.getElementById('run-info').dataset.runs !== (b ?? undefined), before, { timeout: 120000 });
        if (r > 0) ts.push(Number(await page.getAttribute('#run-info', 'data-elapsed-ms')));
      }
      rows[k][`page${workers}Ms`] = median(ts);
    }
  }
} finally {
  await browser.close();
  await server.close();
}

console.log(`wasm timings, 640×480 kinect + Gaussian noise σ = 10, median of ${reps} runs (ms)\n`);
console.log('| filter | method | r | Node, 1 thread | Node, 1 worker | Node, 2 workers | page, 1 worker | page, 2 workers | page 1→2 speed-up |');
console.log('|---|---|---|---|---|---|---|---|---|');
for (const r of rows) {
  console.log(`| ${r.filter} | ${r.method} | ${r.radius} | ${r.nodeDirectMs.toFixed(0)} | ${r.nodeWorkers1Ms.toFixed(0)} | ${r.nodeWorkers2Ms.toFixed(0)} | ${r.page1Ms.toFixed(0)} | ${r.page2Ms.toFixed(0)} | ${(r.page1Ms / r.page2Ms).toFixed(2)}× |`);
}
if (jsonPath) writeFileSync(jsonPath, JSON.stringify({ reps, rows }, null, 2));
