// Files larger than memory from Node (SPEC §10): smoothFileWithinBudget runs
// the core's budget run in wasm over fs descriptors, and writes the bytes
// the native CLI's `smooth --memory` writes — for a real LAZ, a real COPC, a
// binary PLY and a Kinect frame's binary PCD, each in many tiles — leaving
// no temporary file; an input that cannot stream is refused by name.
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { hostname, tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, test } from 'node:test';
import { cliFlags, root, streamedCases } from './helpers.mjs';
import { ColorSmoother, smoothFileWithinBudget } from '../../www/lib/node.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-streamed-'));
after(() => rmSync(dir, { recursive: true, force: true }));


test('smoothFileWithinBudget writes the CLI\'s --memory bytes, in many tiles, leaving no temporary file', () => {
  const cases = streamedCases(cli, dir);
  for (const [k, [input, tileSize, options]] of cases.entries()) {
    const [native, wasm] = [join(dir, `native-${k}`), join(dir, `wasm-${k}`)];
    const memory = 64 << 20;
    execFileSync(cli, ['smooth', input, native, ...cliFlags(options), '--memory', '64MiB', '--tile-size', String(tileSize)]);
    const steps = new Set();
    const report = smoothFileWithinBudget(input, wasm, options, { memory, tileSize, onProgress: (pass) => steps.add(pass) });
    assert.ok(report.tiles > 1, `case ${k}: ${report.tiles} tiles`);
    assert.ok(report.stats.smoothed > 0, `case ${k}: ${JSON.stringify(report.stats)}`);
    assert.ok(readFileSync(wasm).equals(readFileSync(native)), `case ${k}: the CLI's bytes`);
    for (const pass of ['bucketing', 'smoothing', 'writing']) assert.ok(steps.has(pass), `case ${k}: ${pass} reported (${[...steps]})`);
  }
  assert.deepEqual(readdirSync(dir).filter((n) => n.startsWith('.')), [], 'no temporary file or folder left');
});

test('ColorSmoother.smoothFile is smoothFileWithinBudget over paths', async () => {
  const [input, tileSize, options] = streamedCases(cli, dir)[1];
  const [native, wasm] = [join(dir, 'native-smoother'), join(dir, 'wasm-smoother')];
  execFileSync(cli, ['smooth', input, native, ...cliFlags(options), '--memory', '64MiB', '--tile-size', String(tileSize)]);
  const report = await new ColorSmoother({ workers: 1 }).smoothFile(input, wasm, options, { memory: 64 << 20, tileSize });
  assert.ok(report.tiles > 1, `${report.tiles} tiles`);
  assert.ok(readFileSync(wasm).equals(readFileSync(native)), 'the CLI\'s bytes');
});

test('smoothFileWithinBudget scores against a reference file as the CLI\'s smooth --memory --reference does', () => {
  const [clean, noisy] = [join(dir, 'ref-clean.ply'), join(dir, 'ref-noisy.ply')];
  execFileSync(cli, ['scene', clean, '--width', '80', '--height', '60']);
  execFileSync(cli, ['noise', clean, noisy, '--kind', 'salt-pepper']);
  const other = join(dir, 'ref-other.ply');
  execFileSync(cli, ['scene', other, '--width', '100', '--height', '60']);
  const args = ['smooth', noisy, join(dir, 'ref-native.ply'), '--radius', '0.05', '--memory', '64MiB', '--reference', clean, '--json'];
  const native = JSON.parse(execFileSync(cli, args, { encoding: 'utf8' })).memory.against_reference;
  const report = smoothFileWithinBudget(noisy, join(dir, 'ref-wasm.ply'), { radius: 0.05 }, { memory: 64 << 20, reference: clean, sample: 100 });
  for (const [ours, theirs] of [[report.againstReference.input, native.input], [report.againstReference.output, native.output]]) {
    assert.deepEqual([ours.n, ours.mse, ours.uqi, ours.bands], [theirs.n, theirs.mse, theirs.uqi, theirs.bands], 'the same sums, the same figures on both targets');
  }
  assert.equal(report.sample.indices.length, report.sample.after.length / 3);
  assert.throws(() => smoothFileWithinBudget(noisy, join(dir, 'ref-bad.ply'), { radius: 0.05 }, { memory: 64 << 20, reference: other }),
    /the reference .*ref-other\.ply has 6000 points and the input 4800: a reference must match it point for point/);
  assert.deepEqual(readdirSync(dir).filter((n) => n.startsWith('.')), [], 'no temporary file or folder left');
});

test('smoothFileWithinBudget removes what a killed run of this host left, never a live one\'s', () => {
  const host = (hostname() || 'host').replace(/[^A-Za-z0-9._]/g, '_');
  const ended = spawnSync('true').pid;
  const [dead, deadPartial, live] = [`.t0.colorsmooth-tiles-${host}-${ended}`, `.t0.out.ply.partial-${host}-${ended}`, `.t0.colorsmooth-tiles-${host}-${process.ppid}`];
  const folder = mkdtempSync(join(dir, 'leftovers-'));
  for (const name of [dead, live]) mkdirSync(join(folder, name));
  writeFileSync(join(folder, deadPartial), 'partial');
  const input = join(folder, 'scene.ply');
  execFileSync(cli, ['scene', input, '--width', '40', '--height', '30']);
  smoothFileWithinBudget(input, join(folder, 'out.ply'), { radius: 0.05 }, { memory: 64 << 20 });
  assert.deepEqual(readdirSync(folder).filter((n) => n.startsWith('.')), [live], 'the ended run\'s folder and partial output are gone');
  // An ended run of this very pid (a restarted container's pid 1) left its folder: the next run goes on.
  mkdirSync(join(folder, `.t0.colorsmooth-tiles-${host}-${process.pid}`));
  smoothFileWithinBudget(input, join(folder, 'out.ply'), { radius: 0.05 }, { memory: 64 << 20 });
  assert.deepEqual(readdirSync(folder).filter((n) => n.startsWith('.')), [live]);
  rmSync(folder, { recursive: true });
});

test('smoothFileWithinBudget refuses an input that cannot stream, and leaves nothing', () => {
  const ascii = join(dir, 'ascii.ply');
  execFileSync(cli, ['scene', ascii, '--width', '20', '--height', '15', '--format', 'ascii']);
  const out = join(dir, 'ascii-out.ply');
  assert.throws(() => smoothFileWithinBudget(ascii, out, { radius: 0.05 }, { memory: 64 << 20 }), /ascii PLY/);
  assert.throws(() => smoothFileWithinBudget(ascii, out, { radius: 0.05 }, {}), /budget\.memory must be the memory budget in bytes/);
  assert.deepEqual(readdirSync(dir).filter((n) => n.startsWith('.') || n === 'ascii-out.ply'), []);
});
