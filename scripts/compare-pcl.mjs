// `npm run compare-pcl -- --pcl PATH [--input PLY] [--reps N] [--pcl-reps N]
// [--filters …] [--methods …] [--radii …] [--json FILE]`: colorsmooth against
// the paper's stack (../shared/bench/pcl, PCL k-d tree + SPEC weights) in one
// sequential run on one input. For every filter × method × radius: PCL at
// 1 thread (median of --pcl-reps runs of its filter_ms), colorsmooth at 1 and
// all threads (`colorsmooth bench`, median of --reps), the speed-ups against
// the targets of issue 5, and whether the two outputs agree (band values
// that differ, and by how much). Markdown on stdout, everything in --json.
//
// With `--lattice [--clean PLY] [--sigma-c 10]` (radii 0.05,0.11 unless
// given): issue 24's table instead. For each radius, σs = r/3: PCL's
// bilateral per band and `rgb`, colorsmooth's exact bilateral per band and
// `rgb` and the lattice, each `smooth --threads 1` timed as index + filtering
// (median of --reps after an untimed run, the exact pair's and the
// lattice pair's repetitions interleaved), the lattice
// also on all threads; the speed-ups against the targets (the faster exact
// filter 4× at r = 0.05 and 30× at 0.11, the faster PCL bilateral 10× and
// 50×, 1.7× for two threads); the machine's own speed-up for that many
// one-thread lattice runs at once, which bounds the thread speed-up;
// UQI(lattice, exact rgb); with --clean, each one's UQI against the clean
// frame; peak RSS of each run (`/usr/bin/time`).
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
const lattice = args.includes('--lattice');
const radii = option('radii', lattice ? '0.05,0.11' : '0.01,0.03,0.05,0.11').split(',').map(Number);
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

/** GNU time, for the peak RSS of a run, where it is installed. */
const timeTool = ['/usr/bin/time', '/bin/time'].find((t) => spawnSync(t, ['-f', '%M', 'true']).status === 0);

/** UQI of `other` against `reference`, by the CLI. */
const uqi = (reference, other) => JSON.parse(execFileSync(colorsmooth, ['uqi', reference, other, '--json'], { encoding: 'utf8' })).uqi;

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

if (lattice) {
  compareLattice();
  process.exit(0);
}

// 1. The PCL baseline, one configuration after another.
const rows = [];
for (const filter of filters) {
  for (const method of methods) {
    for (const radius of radii) {
      const flags = ['--filter', filter, '--method', method, '--radius', String(radius)];
      const pclOut = join(scratch, 'pcl.ply');
      const times = timePcl(flags, pclOut);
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

/** PCL's filter_ms for one configuration, --pcl-reps runs; its output in `out`. */
function timePcl(flags, out) {
  const times = [];
  for (let k = 0; k < pclReps; k++) {
    const run = spawnSync(pcl, [input, out, ...flags, '--threads', '1'], { encoding: 'utf8' });
    const text = `${run.stdout}${run.stderr}`;
    if (run.status !== 0) throw new Error(`${pcl} ${flags.join(' ')} failed: ${text}`);
    const ms = /filter_ms=([0-9.]+)/.exec(text);
    if (!ms) throw new Error(`no filter_ms in the output of ${pcl} ${flags.join(' ')}: ${text}`);
    times.push(Number(ms[1]));
  }
  return times;
}

/**
 * colorsmooth `smooth` timed as index + filtering (median of --reps) and its
 * peak RSS in MB, for each of `runs` ({ flags, threads, out, copies }, its
 * output in `out`), after one untimed run of each: the k-th repetition of
 * every run before the (k + 1)-th of any, so that a slow spell of the
 * machine falls on all of them alike. A run with `copies` > 1 starts that
 * many at once (each writing its own output) and takes the slowest: what
 * the machine gives independent jobs side by side.
 */
function timeOursInterleaved(runs) {
  const times = runs.map(() => []);
  const peakMb = runs.map(() => null);
  for (let k = -1; k < reps; k++) {
    runs.forEach(({ flags, threads, out, copies = 1 }, j) => {
      const jobs = Array.from({ length: copies }, (_, c) => {
        const command = [colorsmooth, 'smooth', input, copies > 1 ? join(scratch, `copy-${c}.ply`) : out, ...flags, '--threads', String(threads), '--json'];
        return timeTool ? [timeTool, '-f', 'peak_kb=%M', ...command] : command;
      });
      const outputs = copies > 1 ? sideBySide(jobs) : [spawnSync(jobs[0][0], jobs[0].slice(1), { encoding: 'utf8' })];
      for (const run of outputs) {
        if (run.status !== 0) throw new Error(`colorsmooth ${flags.join(' ')} failed: ${run.stderr}`);
      }
      const ms = outputs.map(({ stdout }) => {
        const { timings_ms: t } = JSON.parse(stdout);
        return t.index + t.filter;
      });
      if (k >= 0) times[j].push(Math.max(...ms));
      for (const { stderr } of outputs) {
        const kb = /peak_kb=(\d+)/.exec(stderr);
        if (kb) peakMb[j] = Math.max(peakMb[j] ?? 0, Number(kb[1]) / 1024);
      }
    });
  }
  return runs.map((_, j) => ({ ms: median(times[j]), peakMb: peakMb[j] }));
}

/** `jobs` (argv each) started at once through the shell, each one's streams and status in files of its own. */
function sideBySide(jobs) {
  const quote = (a) => `'${String(a).replaceAll("'", "'\\''")}'`;
  const files = jobs.map((_, c) => ['out', 'err', 'status'].map((kind) => join(scratch, `job-${c}.${kind}`)));
  const line = jobs.map((argv, c) => `(${argv.map(quote).join(' ')} > ${quote(files[c][0])} 2> ${quote(files[c][1])}; echo $? > ${quote(files[c][2])}) &`);
  const shell = spawnSync('sh', ['-c', `${line.join(' ')} wait`], { encoding: 'utf8' });
  if (shell.status !== 0) throw new Error(`sh failed: ${shell.stderr}`);
  return files.map(([out, err, status]) => ({ stdout: readFileSync(out, 'utf8'), stderr: readFileSync(err, 'utf8'), status: Number(readFileSync(status, 'utf8')) }));
}

/** Issue 24's comparison: the lattice against the exact bilateral and PCL's, at σs = r/3. */
function compareLattice() {
  // Issue 24's targets against the faster exact bilateral and PCL's, where it sets them.
  const latticeTargets = { 0.05: { exact: 4, pcl: 10 }, 0.11: { exact: 30, pcl: 50 } };
  const sigmaC = option('sigma-c', '10');
  const clean = option('clean');
  const allThreads = Number(execFileSync('nproc', { encoding: 'utf8' }).trim());
  const out = (name) => join(scratch, `${name}.ply`);
  const results = [];
  for (const radius of radii) {
    const common = ['--radius', String(radius), '--sigma-s', String(radius / 3), '--sigma-c', sigmaC];
    const pclBand = median(timePcl(['--filter', 'bilateral', '--method', 'original', '--range', 'band', ...common], out('pcl-band')));
    const pclRgb = median(timePcl(['--filter', 'bilateral', '--method', 'original', '--range', 'rgb', ...common], out('pcl-rgb')));
    process.stderr.write(`pcl r = ${radius}: band ${pclBand.toFixed(0)} ms, rgb ${pclRgb.toFixed(0)} ms\n`);
    // The exact filters' runs, then the lattice's, each pair interleaved:
    // this VM hands freed memory back to its host during a long run, and a
    // lattice run right after one pays about 1.3× for its fresh pages.
    const [band, rgb] = timeOursInterleaved([
      { flags: ['--filter', 'bilateral', '--range', 'band', ...common], threads: 1, out: out('band') },
      { flags: ['--filter', 'bilateral', '--range', 'rgb', ...common], threads: 1, out: out('rgb') },
    ]);
    // With them, as many one-thread lattice runs at once as there are
    // threads: how much the machine itself gives that many threads, as the
    // ceiling of the thread speed-up.
    const [all, one, copies] = timeOursInterleaved([
      { flags: ['--filter', 'lattice', ...common], threads: allThreads, out: out('lattice') },
      { flags: ['--filter', 'lattice', ...common], threads: 1, out: out('lattice') },
      { flags: ['--filter', 'lattice', ...common], threads: 1, out: out('lattice'), copies: allThreads },
    ]);
    const row = {
      radius, sigmaS: radius / 3, sigmaC: Number(sigmaC), pclBandMs: pclBand, pclRgbMs: pclRgb,
      bandMs: band.ms, rgbMs: rgb.ms, latticeMs: one.ms, latticeAllMs: all.ms, threads: allThreads,
      peakMb: { band: band.peakMb, rgb: rgb.peakMb, lattice: one.peakMb },
      uqiLatticeVsRgb: uqi(out('rgb'), out('lattice')),
      uqiVsClean: clean ? { lattice: uqi(clean, out('lattice')), rgb: uqi(clean, out('rgb')), band: uqi(clean, out('band')) } : null,
    };
    row.vsExact = Math.min(row.bandMs, row.rgbMs) / row.latticeMs;
    row.vsPcl = Math.min(row.pclBandMs, row.pclRgbMs) / row.latticeMs;
    row.threadSpeedUp = row.latticeMs / row.latticeAllMs;
    row.latticeCopiesMs = copies.ms;
    row.machineSpeedUp = (allThreads * row.latticeMs) / copies.ms;
    results.push(row);
    process.stderr.write(`colorsmooth r = ${radius}: band ${band.ms.toFixed(0)}, rgb ${rgb.ms.toFixed(0)}, lattice ${one.ms.toFixed(0)} (${allThreads} threads ${all.ms.toFixed(0)}) ms\n`);
  }
  const x = (v, target) => `${v.toFixed(1)}×${target === undefined || v >= target ? '' : ' (not met)'}`;
  const mb = (v) => (v === null ? '—' : v.toFixed(0));
  console.log(`input: ${input}; σs = r/3, σc = ${sigmaC}; PCL median of ${pclReps}, colorsmooth median of ${reps} (index + filtering); 1 thread unless stated\n`);
  console.log('| r | PCL band / rgb ms | exact band / rgb ms | lattice ms | vs faster exact (≥ 4× at 0.05, 30× at 0.11) | vs faster PCL (≥ 10×, 50×) | lattice, ' + `${results[0]?.threads} threads ms | thread speed-up (≥ 1.7×) | ${results[0]?.threads} one-thread runs at once: slowest ms, the machine's speed-up | peak MB band / rgb / lattice | UQI(lattice, exact rgb) (≥ 0.98) |` + (clean ? ' UQI vs clean: lattice / rgb / band (lattice ≥ rgb − 0.005) |' : ''));
  console.log('|---|---|---|---|---|---|---|---|---|---|---|' + (clean ? '---|' : ''));
  for (const r of results) {
    const q = r.uqiVsClean;
    const cleanCell = q ? ` ${q.lattice.toFixed(5)} / ${q.rgb.toFixed(5)} / ${q.band.toFixed(5)}${q.lattice >= q.rgb - 0.005 ? '' : ' (not met)'} |` : '';
    console.log(`| ${r.radius} | ${r.pclBandMs.toFixed(0)} / ${r.pclRgbMs.toFixed(0)} | ${r.bandMs.toFixed(0)} / ${r.rgbMs.toFixed(0)} | ${r.latticeMs.toFixed(0)} | ${x(r.vsExact, latticeTargets[r.radius]?.exact)} | ${x(r.vsPcl, latticeTargets[r.radius]?.pcl)} | ${r.latticeAllMs.toFixed(0)} | ${x(r.threadSpeedUp, 1.7)} | ${r.latticeCopiesMs.toFixed(0)}, ${r.machineSpeedUp.toFixed(2)}× | ${mb(r.peakMb.band)} / ${mb(r.peakMb.rgb)} / ${mb(r.peakMb.lattice)} | ${r.uqiLatticeVsRgb.toFixed(5)}${r.uqiLatticeVsRgb >= 0.98 ? '' : ' (not met)'} |${cleanCell}`);
  }
  if (jsonPath) writeFileSync(jsonPath, JSON.stringify({ input, clean, pclReps, reps, rows: results }, null, 2));
}
