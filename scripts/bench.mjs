// `npm run bench`: the wasm build timed in Node (1 thread, and ColorSmoother
// with 1 and 2 worker threads) and in headless chromium through the demo
// page's Web Workers (1 and 2, a tab each), on the 640×480 kinect frame with
// Gaussian noise σ = 10, and two 1-worker runs at once for what the machine
// gives two jobs; with the native CLI built (target/release/colorsmooth),
// the CLI on one thread over the same cloud (index + filtering, as its
// --json reports them), for the wasm / native ratio. Medians of N runs,
// the ways compared taking turns (the machine's speed drifts over
// minutes); Markdown on stdout, JSON with --json FILE; --filter NAME times
// only that filter's rows.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ColorSmoother, addNoise, makeScene, plyFromCloud, smooth, writePly } from '../www/lib/node.mjs';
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

// The same cloud for the CLI, when it is built, in a scratch folder.
const cli = fileURLToPath(new URL('../target/release/colorsmooth', import.meta.url));
const scratch = existsSync(cli) ? mkdtempSync(join(tmpdir(), 'bench-')) : null;
const cloudPath = scratch && join(scratch, 'kinect-noisy.ply');
if (scratch) writeFileSync(cloudPath, writePly(plyFromCloud(scene.positions, colors, 640, 480), colors));

/** The CLI's index + filtering time for `o` on one thread, in ms. */
function nativeMs(o) {
  const flags = ['--filter', o.filter, '--method', o.method, '--radius', String(o.radius), '--threads', '1', '--json'];
  const run = spawnSync(cli, ['smooth', cloudPath, join(scratch, 'out.ply'), ...flags], { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`colorsmooth smooth ${flags.join(' ')} failed: ${run.stderr}`);
  const { timings_ms: t } = JSON.parse(run.stdout);
  return t.index + t.filter;
}

async function took(fn) {
  const t = performance.now();
  await fn();
  return performance.now() - t;
}

/** Each of `ways` (name → async run) timed `reps` times, taking turns: medians by name. */
async function inTurn(ways) {
  const ts = Object.fromEntries(Object.keys(ways).map((name) => [name, []]));
  for (let k = 0; k < reps; k++) {
    for (const [name, run] of Object.entries(ways)) ts[name].push(await run());
  }
  return Object.fromEntries(Object.entries(ts).map(([name, xs]) => [name, median(xs)]));
}

for (const o of configs) {
  // A second one-worker pool runs beside the first: what the machine gives
  // two wasm runs at once, the bound of the second worker's speed-up.
  const pools = [1, 2, 1].map((workers) => new ColorSmoother({ workers }));
  for (const pool of pools) await pool.smooth(scene.positions, colors, o); // warm the workers
  const [one, two] = pools.map((pool) => () => took(() => pool.smooth(scene.positions, colors, o)));
  const direct = () => took(() => smooth(scene.positions, colors, o));
  const both = () => took(() => Promise.all([pools[0], pools[2]].map((pool) => pool.smooth(scene.positions, colors, o))));
  const native = scratch ? { native: async () => nativeMs(o) } : {};
  const m = await inTurn({ direct, one, two, both, ...native });
  rows.push({ ...o, nodeDirectMs: m.direct, nodeWorkers1Ms: m.one, nodeWorkers2Ms: m.two, nodeTwoAtOnceMs: m.both, nativeMs: m.native ?? null });
  for (const pool of pools) pool.terminate();
}

if (scratch) rmSync(scratch, { recursive: true, force: true });

// The page: a tab with 1 worker and one with 2, each with the 640×480 sample
// and its noise; a run is timed by the page's own elapsed time.
const server = await serve(fileURLToPath(new URL('../www/', import.meta.url)));
const browser = await launch();
try {
  const tabs = [];
  for (const workers of [1, 2]) {
    const page = await browser.newPage();
    await page.goto(server.url);
    await page.waitForSelector('body[data-ready=true]');
    await page.selectOption('#sample-name', 'kinect');
    await page.selectOption('#sample-size', '640x480');
    await page.click('#load-sample');
    await page.click('#add-noise');
    await page.fill('#workers', String(workers));
    tabs.push(page);
  }
  const runIn = async (page) => {
    await page.bringToFront();
    const before = await page.getAttribute('#run-info', 'data-runs');
    await page.click('#run');
    await page.waitForFunction((b) => document.getElementById('run-info').dataset.runs !== (b ?? undefined), before, { timeout: 120000 });
    return Number(await page.getAttribute('#run-info', 'data-elapsed-ms'));
  };
  for (const [k, o] of configs.entries()) {
    for (const page of tabs) {
      await page.selectOption('#filter', o.filter);
      await page.selectOption('#method', o.method);
      await page.fill('#radius', String(o.radius));
      await runIn(page); // warm the workers
    }
    const m = await inTurn({ one: () => runIn(tabs[0]), two: () => runIn(tabs[1]) });
    Object.assign(rows[k], { page1Ms: m.one, page2Ms: m.two });
  }
} finally {
  await browser.close();
  await server.close();
}

console.log(`wasm timings, 640×480 kinect + Gaussian noise σ = 10, median of ${reps} runs (ms)\n`);
console.log('| filter | method | r | Node, 1 thread | native CLI, 1 thread (wasm / native) | Node, 1 worker | Node, 2 workers | Node, two 1-worker runs at once (the machine) | page, 1 worker | page, 2 workers | page 1→2 speed-up |');
console.log('|---|---|---|---|---|---|---|---|---|---|---|');
for (const r of rows) {
  const machine = `${r.nodeTwoAtOnceMs.toFixed(0)} (${((2 * r.nodeWorkers1Ms) / r.nodeTwoAtOnceMs).toFixed(2)}×)`;
  const native = r.nativeMs === null ? '—' : `${r.nativeMs.toFixed(0)} (${(r.nodeDirectMs / r.nativeMs).toFixed(2)}×)`;
  console.log(`| ${r.filter} | ${r.method} | ${r.radius} | ${r.nodeDirectMs.toFixed(0)} | ${native} | ${r.nodeWorkers1Ms.toFixed(0)} | ${r.nodeWorkers2Ms.toFixed(0)} | ${machine} | ${r.page1Ms.toFixed(0)} | ${r.page2Ms.toFixed(0)} | ${(r.page1Ms / r.page2Ms).toFixed(2)}× |`);
}
if (jsonPath) writeFileSync(jsonPath, JSON.stringify({ reps, rows }, null, 2));
