// `colorsmooth copc IN OUT` (issue 42's COPC writer), checked by the
// field's reader: laspy's CopcReader opens every output, its whole-cube
// query finds every point, each node's points lie in its cube, no leaf holds
// more than 100,000 points, and every point of the input is there once,
// every dimension (scripts/check_copc_build.py). The package's openCopc
// reads a region of a written COPC as the CLI's --region does.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, test } from 'node:test';
import * as cs from '../../www/lib/node.mjs';
import { cliFlags, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const check = fileURLToPath(new URL('scripts/check_copc_build.py', root));
const fixtures = fileURLToPath(new URL('tests/fixtures/', root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-copc-build-'));
after(() => rmSync(dir, { recursive: true, force: true }));

/** A PLY's or PCD's points as the checker compares them: x y z of the valid points (f64) and their levels. */
function givenPoints(path) {
  // A CloudFile's getters copy out of wasm memory: each is read once.
  const { positions, colors, origin } = cs.parseCloud(readFileSync(path));
  const xyz = [];
  const rgb = [];
  for (let i = 0; i < positions.length / 3; i++) {
    const p = positions.subarray(3 * i, 3 * i + 3);
    if (!p.every(Number.isFinite)) continue;
    xyz.push(origin[0] + p[0], origin[1] + p[1], origin[2] + p[2]);
    rgb.push(colors[3 * i], colors[3 * i + 1], colors[3 * i + 2]);
  }
  return JSON.stringify({ xyz, rgb });
}

test('every fixture written as a COPC is one laspy\'s CopcReader reads whole, node by node, with every point once', () => {
  for (const name of [
    'las/scan_1_2_format2.las', 'las/scan_1_2_format3.laz', 'las/scan_1_4_format7.las', 'las/scan_1_4_format8.laz',
    'lidar/pdal-extrabytes.las', 'lidar/las-rs-extrabytes.laz', 'lidar/pdal-sample_c_thin.las', 'lidar/pdal-1.2-with-color.copc.laz',
    'las/scan.ply', 'pcl/frame_binary.pcd', 'pcl/frame_ascii.pcd',
  ]) {
    const input = join(fixtures, name);
    const output = join(dir, `${name.replace('/', '-')}.copc.laz`);
    const report = JSON.parse(execFileSync(cli, ['copc', input, output, '--json'], { encoding: 'utf8' }));
    assert.ok(report.points > 0 && report.nodes >= 1, name);
    const stdin = /\.(las|laz)$/.test(name) ? '' : givenPoints(input);
    const said = execFileSync('python3', [check, input, output], { encoding: 'utf8', input: stdin });
    assert.match(said, new RegExp(`a COPC of ${report.points} points in ${report.nodes} nodes`), name);
  }
});

test('a 300,000-point scene becomes a COPC of several levels whose regions openCopc reads as the CLI\'s --region', async () => {
  const scene = join(dir, 'scene.ply');
  const copc = join(dir, 'scene.copc.laz');
  execFileSync(cli, ['scene', scene, '--width', '600', '--height', '500']);
  const report = JSON.parse(execFileSync(cli, ['copc', scene, copc, '--json'], { encoding: 'utf8' }));
  assert.ok(report.depth >= 1 && report.nodes > 2, JSON.stringify(report));
  const said = execFileSync('python3', [check, scene, copc], { encoding: 'utf8', input: givenPoints(scene) });
  assert.match(said, /every point of .* once/);
  const reader = await cs.openCopc(copc);
  const { min, max } = reader.bounds;
  const box = [min[0] + 0.1 * (max[0] - min[0]), min[1] + 0.1 * (max[1] - min[1]), min[2], min[0] + 0.3 * (max[0] - min[0]), min[1] + 0.35 * (max[1] - min[1]), max[2]];
  const options = { filter: 'bilateral', radius: 0.02, sigmaC: 20 };
  const region = join(dir, 'scene-region.laz');
  execFileSync(cli, ['smooth', copc, region, ...cliFlags(options), '--region', box.join(','), '--color-convention', 'x257']);
  const framed = reader.bytesRead;
  const result = await reader.smoothRegion(box, options, { colorConvention: 'x257', laz: true });
  assert.deepEqual(Buffer.from(result.laz), readFileSync(region));
  assert.ok(result.nodesRead < reader.nodes.length, `${result.nodesRead} of ${reader.nodes.length} nodes`);
  const size = readFileSync(copc).length;
  assert.ok(reader.bytesRead - framed < size / 2, `${reader.bytesRead - framed} of ${size} bytes for the region`);
  reader.free();
});
