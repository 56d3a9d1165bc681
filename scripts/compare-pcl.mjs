// `npm run compare-pcl -- --pcl PATH [--input PLY] [--reps N] [--pcl-reps N]
// [--filters …] [--methods …] [--radii …] [--json FILE]`: colorsmooth against
// the paper's stack (../shared/bench/pcl, PCL k-d tree + SPEC weights) in one
// sequential run on one input. For every filter × method × radius: PCL at
// 1 thread (median of --pcl-reps runs of its filter_ms), colorsmooth at 1 and
// all threads (`colorsmooth bench`, median of --reps), the speed-ups against
// the targets of issue 5, and whether the two outputs agree (band values
// that differ, and by how much). Markdown on stdout, everything in --json.
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parsePly } from '../www/lib/node.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const at = args.indexOf(`--${name}`);
  return at >= 0 && at + 1 < args.length ? args[at + 1] : fallback;
};
const pcl = option('pcl');
const input = option('input');
if (!pcl || !input) {
  console.error('usage: compare-pcl.mjs --pcl PATH/smooth_pcl --input FRAME.ply [--reps 5] [--pcl-reps 3] [--filters a,b] [--methods a,b] [--radii a,b] [--json FILE]');
  process.exit(2);
}
const reps = Number(option('reps', 5));
const pclReps = Number(option('pcl-reps', 3));
const filters = option('filters', 'mean,gaussian,bilateral,median').split(',');
const methods = option('methods', 'original,discrimination,variation,batch').split(',');
const radii = option('radii', '0.01,0.03,0.05,0.11').split(',').map(Number);
const jsonPath = option('json');
const root = fileURLToPath(new URL('..', import.meta.url));
const colorsmooth = join(root, 'target/release/colorsmooth');
const scratch = mkdtempSync(join(tmpdir(), 'compare-pcl-'));
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

/** Issue 5's targets: 25× for the bilateral original at r = 0.05 and 0.11, 10× elsewhere. */
const target = (f, m, r) => (f === 'bilateral' && m === 'original' && (r === 0.05 || r === 0.11) ? 25 : 10);

function colorsOf(path) {
  const cloud = parsePly(readFileSync(path));
  try {
    return cloud.colors.slice();
  } finally {
    cloud.free();
  }
}

/** Band values that differ between two outputs, and the largest difference. */
function compare(a, b) {
  let differ = 0;
  let largest = 0;
  for (let i = 0; i < a.length; i++) {
    const d = Math.abs(a[i] - b[i]);
    if (d) differ++;
    largest = Math.max(largest, d);
  }
  return { differ, largest };
}

// 1. The PCL baseline, one configuration after another.
const rows = [];
for (const filter of filters) {
  for (const method of methods) {
    for (const radius of radii) {
      const flags = ['--filter', filter, '--method', method, '--radius', String(radius)];
      const pclOut = join(scratch, 'pcl.ply');
      const times = [];
      for (let k = 0; k < pclReps; k++) {
        const run = spawnSync(pcl, [input, pclOut, ...flags, '--threads', '1'], { encoding: 'utf8' });
        const text = `${run.stdout}${run.stderr}`;
        if (run.status !== 0) throw new Error(`${pcl} ${flags.join(' ')} failed: ${text}`);
        const ms = /filter_ms=([0-9.]+)/.exec(text);
        if (!ms) throw new Error(`no filter_ms in the output of ${pcl} ${flags.join(' ')}: ${text}`);
        times.push(Number(ms[1]));
      }
      const oursOut = join(scratch, 'ours.ply');
      execFileSync(colorsmooth, ['smooth', input, oursOut, ...flags], { stdio: 'ignore' });
      rows.push({ filter, method, radius, pclMs: median(times), pclTimesMs: times, ...compare(colorsOf(pclOut), colorsOf(oursOut)) });
      process.stderr.write(`pcl ${filter} ${method} ${radius}: ${median(times).toFixed(1)} ms\n`);
    }
  }
}

// 2. colorsmooth's own benchmark of the same matrix, after PCL has finished.
const benchJson = join(scratch, 'bench.json');
execFileSync(colorsmooth, ['bench', '--input', input, '--filters', filters.join(','), '--methods', methods.join(','),
  '--radii', radii.join(','), '--reps', String(reps), '--json', benchJson], { stdio: ['ignore', 'ignore', 'inherit'] });
const bench = JSON.parse(readFileSync(benchJson, 'utf8')).rows;
const threads = Math.max(...bench.map((b) => b.threads));
for (const row of rows) {
  const at = (k) => bench.find((b) => b.filter === row.filter && b.method === row.method && b.radius === row.radius && b.threads === k);
  row.oursMs = at(1).median_ms;
  row.oursAllMs = at(threads).median_ms;
  row.meanNeighbors = at(1).neighbors_visited / at(1).valid;
  row.indexMs = at(1).index_ms;
  row.peakMb = Math.max(at(1).peak_mb ?? 0, at(threads).peak_mb ?? 0);
  row.speedUp = row.pclMs / row.oursMs;
  row.target = target(row.filter, row.method, row.radius);
  row.threadSpeedUp = row.oursMs / row.oursAllMs;
}

console.log(`input: ${input}; PCL median of ${pclReps}, colorsmooth median of ${reps}; 1 thread unless stated\n`);
console.log(`| filter | method | r | mean \\|S\\| | PCL ms | colorsmooth ms | speed-up | target | ${threads} threads ms | ${threads} vs 1 thread | band values differing (largest) |`);
console.log('|---|---|---|---|---|---|---|---|---|---|---|');
for (const r of rows) {
  const met = r.speedUp >= r.target ? '' : ' (not met)';
  console.log(`| ${r.filter} | ${r.method} | ${r.radius} | ${r.meanNeighbors.toFixed(0)} | ${r.pclMs.toFixed(1)} | ${r.oursMs.toFixed(1)} | ${r.speedUp.toFixed(2)}× | ${r.target}×${met} | ${r.oursAllMs.toFixed(1)} | ${r.threadSpeedUp.toFixed(2)}× | ${r.differ} (${r.largest}) |`);
}
if (jsonPath) writeFileSync(jsonPath, JSON.stringify({ input, pclReps, reps, threads, rows }, null, 2));
