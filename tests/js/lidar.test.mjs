// Real lidar files (tests/fixtures/lidar: PDAL's and las-rs's test data)
// through the package and the CLI, read back by the field's own reader:
// laspy opens every smoothed LAS/LAZ with its points and dimensions, and its
// CopcReader finds every point of a smoothed COPC, whole cube and node by
// node (scripts/check_copc.py).
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, test } from 'node:test';
import * as cs from '../../www/lib/node.mjs';
import { root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const fixtures = fileURLToPath(new URL('tests/fixtures/lidar/', root));
const checkCopc = fileURLToPath(new URL('scripts/check_copc.py', root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-lidar-'));
after(() => rmSync(dir, { recursive: true, force: true }));

// Radii that give the points about ten neighbours (feet or metres, as the files are).
const radius = (name) => (name.includes('sample_c') ? 3 : name.includes('clip') ? 20 : name.startsWith('las-rs-autzen') ? 400 : 150);
const colored = readdirSync(fixtures).filter((f) => /\.(las|laz)$/.test(f) && f !== 'las-rs-autzen.las');

/** Every point and dimension of `smoothed` as laspy reads it equals `input`'s but for red, green, blue. */
const LASPY_SAME = `
import sys, laspy, numpy as np
a, b = laspy.read(sys.argv[1]), laspy.read(sys.argv[2])
assert len(a.points) == len(b.points) == a.header.point_count, (len(a.points), len(b.points))
for d in a.point_format.dimension_names:
    if d not in ('red', 'green', 'blue'):
        assert np.array_equal(np.asarray(a[d]), np.asarray(b[d])), d
assert [v.record_id for v in a.header.vlrs] == [v.record_id for v in b.header.vlrs]
print(int(sum((a[c] != b[c]).sum() for c in ('red', 'green', 'blue'))))
`;

test('every colored real LAS, LAZ and COPC smooths in the package as in the CLI, and laspy reads it back', () => {
  assert.ok(colored.length >= 10, colored.join(' '));
  for (const name of colored) {
    const input = join(fixtures, name);
    const out = join(dir, name);
    const options = { filter: 'bilateral', radius: radius(name), sigmaC: 25 };
    execFileSync(cli, ['smooth', input, out, '--radius', String(options.radius), '--sigma-c', '25']);
    // The package: parseCloud, smooth, writeCloud give the CLI's bytes.
    const file = cs.parseCloud(readFileSync(input));
    const result = cs.smooth(file.positions, file.colors, options);
    const bytes = cs.writeCloud(file, result.colors, undefined, result.smoothed);
    assert.ok(Buffer.from(bytes).equals(readFileSync(out)), `${name}: package and CLI agree`);
    assert.equal(file.copc, name.includes('.copc.'), `${name}: copc`);
    const changed = Number(execFileSync('python3', ['-c', LASPY_SAME, input, out], { encoding: 'utf8' }));
    assert.ok(changed > 0, `${name}: laspy sees new colors`);
    if (file.copc) {
      const said = execFileSync('python3', [checkCopc, input, out], { encoding: 'utf8' });
      assert.match(said, /points found by the whole cube and node by node/);
    }
    file.free();
  }
});

test("PDAL's PCD reads and writes back through the package", () => {
  const input = readFileSync(join(fixtures, 'pdal-autzen-utm.pcd'));
  const file = cs.parseCloud(input);
  assert.deepEqual([file.container, file.format, file.length], ['PCD', 'binary', 1065]);
  assert.deepEqual(file.elements[0].properties.slice(0, 3), ['X', 'Y', 'Z']);
  assert.ok(Buffer.from(cs.writeCloud(file, file.colors)).equals(input), 'unchanged, byte for byte');
  const result = cs.smooth(file.positions, file.colors, { radius: 150, sigmaC: 25 });
  const again = cs.parseCloud(cs.writeCloud(file, result.colors, 'ascii', result.smoothed));
  assert.deepEqual(Buffer.from(again.colors), Buffer.from(result.colors));
  file.free();
  again.free();
});

test('a real LAS without colors is refused with what is missing', () => {
  assert.throws(() => cs.parseCloud(readFileSync(join(fixtures, 'las-rs-autzen.las'))), /LAS file has no colors/);
});
