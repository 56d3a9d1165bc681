// Many machines through Dask (scripts/dask_smooth.py, SPEC §10): the tiles
// as jobs of the CLI on a LocalCluster of two worker processes, one job
// failing once and retried, give the single process's file byte for byte —
// for a frame (variation, batch; binary and ascii), a real LAZ and a real
// COPC.
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, test } from 'node:test';
import { root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const driver = fileURLToPath(new URL('scripts/dask_smooth.py', root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-dask-'));
after(() => rmSync(dir, { recursive: true, force: true }));

test('the Dask driver gives the single-process bytes, retrying a job that fails', { timeout: 300000 }, () => {
  const frame = join(dir, 'frame.ply');
  execFileSync(cli, ['scene', frame, '--width', '160', '--height', '120', '--depth-noise']);
  execFileSync(cli, ['noise', frame, frame, '--kind', 'gaussian']);
  const ascii = join(dir, 'frame-ascii.ply');
  execFileSync(cli, ['noise', frame, ascii, '--kind', 'salt-pepper', '--format', 'ascii']);
  const laz = fileURLToPath(new URL('tests/fixtures/lidar/pdal-laszip-generated.laz', root));
  const copc = fileURLToPath(new URL('tests/fixtures/lidar/pdal-1.2-with-color.copc.laz', root));
  // The binary frame, the LAZ and the COPC are bucketed by the plan, each
  // job reading only its bucket; the ascii frame's jobs read it whole.
  const cases = [
    [frame, '0.5', ['--method', 'variation', '--radius', '0.05']],
    [frame, '0.5', ['--method', 'batch', '--radius', '0.05', '--seed', '3']],
    [ascii, '0.5', ['--filter', 'gaussian', '--radius', '0.05']],
    [laz, '400', ['--filter', 'gaussian', '--radius', '150']],
    [copc, '1000', ['--method', 'discrimination', '--radius', '300', '--threshold', '3']],
    // No side: the tiles are the largest a job smooths within --job-memory.
    [frame, null, ['--method', 'variation', '--radius', '0.05', '--job-memory', '2GiB']],
  ];
  for (const [k, [input, side, options]] of cases.entries()) {
    const single = join(dir, `single-${k}`);
    const batch = options.includes('batch') ? ['--tile-size', side] : [];
    const out = join(dir, `dask-${k}`);
    const work = join(dir, `work-${k}`);
    const size = side === null ? [] : ['--tile-size', side];
    const smoothOptions = options.filter((o, i) => o !== '--job-memory' && options[i - 1] !== '--job-memory');
    execFileSync(cli, ['smooth', input, single, ...smoothOptions, ...batch]);
    const said = execFileSync('python3', [driver, input, out, '--scheduler', 'local:2', '--bin', cli, '--work', work, '--keep-work', '--threads', '2', ...size, ...options], {
      encoding: 'utf8',
      env: { ...process.env, COLORSMOOTH_DASK_FAIL_ONCE: '1' },
    });
    const report = JSON.parse(said.trim().split('\n').at(-1));
    assert.ok(report.jobs >= 2, `${k}: ${report.jobs} jobs`);
    assert.ok(readFileSync(out).equals(readFileSync(single)), `case ${k}: Dask's file is the single run's`);
    assert.ok(readFileSync(join(work, 'failed-once-1')), 'job 1 failed once and was retried');
    const plan = JSON.parse(readFileSync(join(work, 'plan.json'), 'utf8'));
    assert.equal(typeof plan.buckets === 'string', input !== ascii, `case ${k}: bucketed unless ascii`);
  }
});

test('the Dask driver removes its work folder on every outcome, with a message, not a traceback', { timeout: 300000 }, () => {
  const frame = join(dir, 'outcomes.ply');
  execFileSync(cli, ['scene', frame, '--width', '80', '--height', '60']);
  const drive = (input, work, env, ...more) => spawnSync('python3', [driver, input, join(dir, 'outcome.ply'), '--scheduler', 'local:2', '--bin', cli,
    '--work', work, '--tile-size', '0.5', '--radius', '0.05', ...more], { encoding: 'utf8', env: { ...process.env, ...env } });
  // A plan that fails (no such input), a job failing past its retries, and a success.
  for (const [name, input, env, more, ok] of [
    ['plan fails', join(dir, 'no-such.ply'), {}, [], false],
    ['job fails past its retries', frame, { COLORSMOOTH_DASK_FAIL_ONCE: '0' }, ['--retries', '0'], false],
    ['success', frame, {}, [], true],
  ]) {
    const work = join(dir, `outcome-work-${name.replaceAll(' ', '-')}`);
    const done = drive(input, work, env, ...more);
    assert.equal(done.status === 0, ok, `${name}: ${done.stderr}`);
    if (!ok) {
      assert.match(done.stderr, /dask_smooth: /, name);
      assert.doesNotMatch(done.stderr, /Traceback \(most recent call last\)/, `${name}: ${done.stderr}`);
    }
    assert.ok(!existsSync(work), `${name}: the work folder is removed`);
  }
  assert.match(drive(join(dir, 'no-such.ply'), join(dir, 'w'), {}).stderr, /tiles plan failed/);
});

test('a survey on Dask: bucket, tile and write jobs give the bytes of smooth --out-dir, retrying a tile that fails', { timeout: 300000 }, () => {
  const tiles = join(dir, 'survey-tiles');
  const cutter = fileURLToPath(new URL('scripts/cut_tiles.py', root));
  const real = fileURLToPath(new URL('tests/fixtures/lidar/pdal-1.2-with-color.las', root));
  execFileSync('python3', [cutter, real, tiles, '--grid', '3', '--laz-every', '2']);
  for (const [k, options] of [['--filter', 'gaussian', '--method', 'variation', '--radius', '150'], ['--filter', 'lattice', '--radius', '150']].entries()) {
    const single = join(dir, `survey-single-${k}`);
    const out = join(dir, `survey-dask-${k}`);
    const work = join(dir, `survey-work-${k}`);
    const inputs = readdirSync(tiles).sort().map((f) => join(tiles, f));
    execFileSync(cli, ['smooth', ...inputs, '--out-dir', single, ...options]);
    // The inputs as a glob; tile job 1 fails once and is retried.
    const said = execFileSync('python3', [driver, join(tiles, '*'), '--out-dir', out, '--scheduler', 'local:2', '--bin', cli, '--work', work, '--keep-work', '--tile-size', '500', ...options], {
      encoding: 'utf8',
      env: { ...process.env, COLORSMOOTH_DASK_FAIL_ONCE: '1' },
    });
    const report = JSON.parse(said.trim().split('\n').at(-1));
    assert.equal(report.files, inputs.length);
    assert.ok(report.tiles > 4, `${report.tiles} tiles`);
    assert.ok(existsSync(join(work, 'failed-once-1')), 'tile job 1 failed once and was retried');
    for (const name of [...inputs.map((f) => f.split('/').pop()), 'index.vpc']) {
      assert.ok(readFileSync(join(out, name)).equals(readFileSync(join(single, name))), `${k}: ${name} is the single process's`);
    }
    const plan = JSON.parse(readFileSync(join(work, 'survey.json'), 'utf8'));
    assert.equal(plan.format, 'colorsmooth survey plan 1');
  }
});
