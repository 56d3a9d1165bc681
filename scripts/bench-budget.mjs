// `node scripts/bench-budget.mjs FILE [--memory MiB] [--tile-size T]
// [--workers N] [--reps R] [--filter F --method M --radius X]`: a file
// smoothed within a memory budget by the page's package
// (smoothBlobWithinBudget in headless chromium, the file picked as a File)
// and by the native CLI (`smooth --memory`, 2 threads and 1), taking turns;
// the time of each, the seconds from each pass's start to the next (the
// page's; the CLI's from its `--json` passes_ms), the browser's peak resident memory above idle (all its
// processes' VmRSS summed, sampled every 100 ms), whether the bytes agree,
// and the medians with their spread.
// The browser has a profile on disk, as a user's has: an incognito
// profile's private file system lives in memory and is far slower.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve } from './serve.mjs';
import { launchWithProfile } from '../tests/js/browser.mjs';

const args = process.argv.slice(2);
const flag = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const input = args[0];
const memoryMiB = Number(flag('--memory', 256));
const tileSize = flag('--tile-size', null);
const workers = Number(flag('--workers', 2));
const reps = Number(flag('--reps', 3));
// --cli-threads 2 skips the CLI's 1-thread run (the long measurements);
// --cli-threads 0 times the page alone (its bytes then not compared).
// (The page's passes are timed from their first progress, the scan's
// after its first 2²⁰ points.)
const cliThreads = flag('--cli-threads', '2,1').split(',').map(Number);
const options = { filter: flag('--filter', 'bilateral'), method: flag('--method', 'original'), radius: Number(flag('--radius', 0.5)) };

const cli = fileURLToPath(new URL('../target/release/colorsmooth', import.meta.url));
const dir = mkdtempSync(join(tmpdir(), 'bench-budget-'));
const sha = (bytes) => createHash('sha256').update(bytes).digest('hex');
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

function native(threads) {
  const out = join(dir, `native-${threads}`);
  const flags = ['--filter', options.filter, '--method', options.method, '--radius', String(options.radius),
    '--memory', `${memoryMiB}MiB`, '--threads', String(threads), ...(tileSize ? ['--tile-size', tileSize] : [])];
  const started = performance.now();
  const run = spawnSync(cli, ['smooth', input, out, ...flags, '--json'], { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`colorsmooth smooth failed: ${run.stderr}`);
  const s = (performance.now() - started) / 1000;
  const passes = Object.entries(JSON.parse(run.stdout).memory.passes_ms).map(([pass, ms]) => `${pass} ${(ms / 1000).toFixed(2)} s`);
  return { s, sha: sha(readFileSync(out)), passes: passes.join(', ') };
}

const server = await serve(fileURLToPath(new URL('../www/', import.meta.url)));
const browser = await launchWithProfile(join(dir, 'profile'));
const page = await browser.newPage();
await page.goto(server.url);
await page.waitForSelector('body[data-ready=true]', { timeout: 60000 });
await page.evaluate(() => {
  const picker = document.createElement('input');
  picker.type = 'file';
  picker.id = 'bench-file';
  document.body.append(picker);
});
await page.setInputFiles('#bench-file', input);

/** Resident bytes of this machine's chromium processes, summed. */
function chromiumResident() {
  let total = 0;
  for (const pid of readdirSync('/proc').filter((p) => /^\d+$/.test(p))) {
    try {
      if (!readFileSync(`/proc/${pid}/cmdline`, 'utf8').includes('chromium')) continue;
      const rss = /VmRSS:\s+(\d+) kB/.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
      total += rss ? Number(rss[1]) * 1024 : 0;
    } catch {
      // The process ended while being read.
    }
  }
  return total;
}

/** `run()` with the browser's peak resident memory above what it held before, sampled. */
async function withPeak(run) {
  const idle = chromiumResident();
  const started = performance.now();
  let [peak, peakAt] = [idle, 0];
  const sampler = setInterval(() => {
    const now = chromiumResident();
    if (now > peak) [peak, peakAt] = [now, (performance.now() - started) / 1000];
  }, 100);
  try {
    return { ...(await run()), peakAboveIdle: peak - idle, peakAt };
  } finally {
    clearInterval(sampler);
  }
}

/** The run in the page, its output kept for `outputDigest` (the peak is the run's, not the hash's). */
const inPage = () => page.evaluate(async ([options, budget]) => {
  const cs = await import('/lib/index.js');
  const blob = document.querySelector('#bench-file').files[0];
  const starts = {};
  const started = performance.now();
  const { report, file, remove } = await cs.smoothBlobWithinBudget(blob, options, budget, {
    onProgress: ({ pass }) => { starts[pass] ??= performance.now(); },
  });
  const done = performance.now();
  window.benchOutput = { file, remove };
  const passes = Object.entries(starts).map(([pass, at], k, all) => [pass, ((all[k + 1]?.[1] ?? done) - at) / 1000]);
  return { s: (done - started) / 1000, passes, tiles: report.tiles, tileSize: report.tileSize, planned: report.plannedBytes };
}, [options, { memory: memoryMiB * 2 ** 20, workers, ...(tileSize ? { tileSize: Number(tileSize) } : {}) }]);

/** The SHA-256 of the page's last output, which is then removed. */
const outputDigest = () => page.evaluate(async () => {
  const { file, remove } = window.benchOutput;
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', await file.arrayBuffer()));
  await remove();
  return Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join('');
});

const times = { cli2: [], cli1: [], page: [] };
for (let rep = 0; rep < reps; rep++) {
  const c2 = cliThreads.includes(2) ? native(2) : { s: NaN, sha: null };
  const c1 = cliThreads.includes(1) ? native(1) : c2;
  const p = await withPeak(inPage);
  p.sha = await outputDigest();
  times.cli2.push(c2.s);
  times.cli1.push(c1.s);
  times.page.push(p.s);
  console.log(`run ${rep + 1}: CLI 2 threads ${c2.s.toFixed(2)} s${c2.passes ? ` (${c2.passes})` : ''}, 1 thread ${cliThreads.includes(1) ? `${c1.s.toFixed(2)} s` : '(not run)'}, page ${p.s.toFixed(2)} s`
    + ` (${p.tiles} tiles of ${p.tileSize}; ${p.passes.map(([pass, s]) => `${pass} ${s.toFixed(2)} s`).join(', ')};`
    + ` browser peak ${(p.peakAboveIdle / 2 ** 20).toFixed(0)} MiB above idle, ${p.peakAt.toFixed(0)} s in)`
    + `; bytes ${c2.sha === null ? 'not compared' : p.sha === c2.sha && c1.sha === c2.sha ? 'the same' : 'DIFFER'}`);
}
const spread = (xs) => `${median(xs).toFixed(2)} s (${Math.min(...xs).toFixed(2)}–${Math.max(...xs).toFixed(2)})`;
console.log(`medians: CLI 2 threads ${spread(times.cli2)}, 1 thread ${cliThreads.includes(1) ? spread(times.cli1) : '(not run)'}, page ${workers} workers ${spread(times.page)};`
  + ` page / CLI 2 threads ${(median(times.page) / median(times.cli2)).toFixed(2)}×`);
await browser.close();
await server.close();
rmSync(dir, { recursive: true, force: true });
