// Viewers' figures (docs/viewers.md): a COPC served locally with range
// requests (scripts/serve.mjs), a region of 1/64 of its area (1/8 × 1/8 of
// x and y, every z) smoothed by openCopc — the bytes fetched against the
// file's size and the time to the smoothed region, `--reps` fresh opens —
// and smoothOwn on a node of about 100,000 points with its neighbours as
// halo, bilateral and lattice, p50 and p95 of `--reps` runs.
//
//   node scripts/bench-copc.mjs FILE.copc.laz [--radius R] [--reps N] [--at FX,FY] [--region-out OUT.laz]
import { writeFileSync } from 'node:fs';
import { basename, dirname, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import * as cs from '../www/lib/node.mjs';
import { serve } from './serve.mjs';

const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: { radius: { type: 'string', default: '0.5' }, reps: { type: 'string', default: '3' }, at: { type: 'string', default: '0.4,0.4' }, 'region-out': { type: 'string' } },
});
const file = resolve(positionals[0]);
const radius = Number(values.radius);
const reps = Number(values.reps);
const [fx, fy] = values.at.split(',').map(Number);
const server = await serve(dirname(file));
const url = `${server.url}${encodeURIComponent(basename(file))}`;
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const quantile = (v, q) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(q * v.length))];

const runs = [];
let box;
for (let r = 0; r < reps; r++) {
  const started = performance.now();
  const reader = await cs.openCopc(url);
  const opened = performance.now();
  const framed = reader.bytesRead;
  const { min, max } = reader.bounds;
  const span = [0, 1].map((k) => max[k] - min[k]);
  box = [min[0] + fx * span[0], min[1] + fy * span[1], min[2], min[0] + (fx + 1 / 8) * span[0], min[1] + (fy + 1 / 8) * span[1], max[2]];
  const region = await reader.smoothRegion(box, { filter: 'bilateral', radius }, { laz: Boolean(values['region-out']) });
  const done = performance.now();
  if (values['region-out'] && r === 0) writeFileSync(values['region-out'], region.laz);
  runs.push({ openMs: opened - started, regionMs: done - opened, framed, regionBytes: reader.bytesRead - framed, points: region.levels.length / 3, halo: region.haloPoints, nodesRead: region.nodesRead, nodes: reader.nodes.length, convention: region.convention });
  reader.free();
}
const { size } = await import('node:fs').then((fs) => fs.statSync(file));
const last = runs[runs.length - 1];
console.log(JSON.stringify({ file, size, box, radius, runs }, null, 1));
console.log(`region of 1/64 of the area: ${last.points} points (${last.halo} halo) from ${last.nodesRead} of ${last.nodes} nodes; fetched ${last.framed} bytes to open and ${last.regionBytes} for the region: ${((last.framed + last.regionBytes) / size * 100).toFixed(2)} % of the file (${size} bytes)`);
console.log(`time: open median ${median(runs.map((r) => r.openMs)).toFixed(0)} ms, region median ${median(runs.map((r) => r.regionMs)).toFixed(0)} ms (${Math.min(...runs.map((r) => r.regionMs)).toFixed(0)}–${Math.max(...runs.map((r) => r.regionMs)).toFixed(0)})`);

// smoothOwn: the node nearest 100,000 points, its neighbours at any depth as halo.
const reader = await cs.openCopc(url);
const nodes = reader.nodes;
const pick = nodes.reduce((best, n, k) => (Math.abs(n.points - 1e5) < Math.abs(nodes[best].points - 1e5) ? k : best), 0);
const own = await reader.nodePoints(pick);
const convention = own.convention;
for (const options of [{ filter: 'bilateral', radius }, { filter: 'lattice', radius }]) {
  const halo = cs.haloAlong(options);
  const node = nodes[pick];
  const o = reader.origin;
  const low = [0, 1, 2].map((k) => node.min[k] - o[k] - halo[k]);
  const high = [0, 1, 2].map((k) => node.max[k] - o[k] + halo[k]);
  const positions = [...own.positions];
  const colors = [...own.colors];
  for (const [k, n] of nodes.entries()) {
    if (k === pick || ![0, 1, 2].every((a) => n.min[a] - o[a] <= high[a] && low[a] <= n.max[a] - o[a])) continue;
    const p = await reader.nodePoints(k, { colorConvention: convention });
    for (let i = 0; i < p.positions.length / 3; i++) {
      const at = p.positions.subarray(3 * i, 3 * i + 3);
      if ([0, 1, 2].every((a) => at[a] >= low[a] && at[a] <= high[a])) {
        positions.push(at[0], at[1], at[2]);
        colors.push(p.colors[3 * i], p.colors[3 * i + 1], p.colors[3 * i + 2]);
      }
    }
  }
  const given = { positions: Float32Array.from(positions), colors: Uint8Array.from(colors) };
  const times = [];
  for (let r = 0; r < Math.max(reps, 5); r++) {
    const t = performance.now();
    cs.smoothOwn(given.positions, given.colors, node.points, options);
    times.push(performance.now() - t);
  }
  console.log(`smoothOwn ${options.filter}: node ${node.key} of ${node.points} points with ${positions.length / 3 - node.points} halo points: p50 ${quantile(times, 0.5).toFixed(0)} ms, p95 ${quantile(times, 0.95).toFixed(0)} ms over ${times.length} runs`);
}
reader.free();
await server.close();
