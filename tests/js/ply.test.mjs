// PLY through the package: parse, smooth, write back, byte for byte what the
// native CLI writes for the same file and options.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { test } from 'node:test';
import * as cs from '../../www/lib/node.mjs';
import { parsePly, smooth, writePly } from '../../www/lib/node.mjs';
import { richPly, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));

test('parse, smooth and write back equal the native CLI byte for byte', () => {
  assert.ok(existsSync(cli), `${cli} is built by the test script (cargo build --release)`);
  const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-js-'));
  try {
    const cases = [
      ['binary_little_endian', 'uchar', { filter: 'bilateral', method: 'discrimination', radius: 0.1, threshold: 5 }],
      ['binary_big_endian', 'ushort', { filter: 'median', method: 'batch', radius: 0.08, seed: 3 }],
      ['ascii', 'float', { filter: 'gaussian', method: 'variation', radius: 0.1, threshold: 4.5 }],
    ];
    for (const [format, colorType, options] of cases) {
      const input = richPly(cs, format, colorType);
      const cloud = parsePly(input);
      assert.equal(cloud.format, format);
      assert.equal(cloud.width, 64);
      assert.deepEqual(cloud.elements.map((e) => [e.name, e.count]), [['vertex', 3072], ['face', 2]]);
      const out = smooth(cloud.positions, cloud.colors, options);
      const written = writePly(cloud, out.colors, undefined, out.smoothed);
      const inPath = join(dir, `in-${format}.ply`);
      const outPath = join(dir, `out-${format}.ply`);
      writeFileSync(inPath, input);
      const args = ['smooth', inPath, outPath, '--filter', options.filter, '--method', options.method, '--radius', String(options.radius)];
      if (options.threshold) args.push('--threshold', String(options.threshold));
      if (options.seed) args.push('--seed', String(options.seed));
      execFileSync(cli, args);
      assert.deepEqual(Buffer.from(written), readFileSync(outPath), `${format} ${colorType}`);
      // Converting keeps the cloud.
      const ascii = parsePly(writePly(cloud, out.colors, 'ascii', out.smoothed));
      assert.deepEqual(ascii.colors, parsePly(written).colors);
      cloud.free();
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('a broken file and bad write arguments give clear errors', () => {
  const good = richPly(cs, 'binary_little_endian', 'uchar');
  assert.throws(() => parsePly(good.subarray(0, good.length - 3)), /truncated at byte offset/);
  // A count the native CLI can hold (and then finds the body too short for)
  // but a 32-bit wasm build cannot is named as such, not as a non-integer.
  const huge = new TextEncoder().encode('ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n');
  assert.throws(() => parsePly(huge), /PLY header line 3: element count "999999999999" is more than this build can address \(4294967295\)/);
  const cloud = parsePly(good);
  assert.throws(() => writePly(cloud, new Uint8Array(9)), /length mismatch/);
  assert.throws(() => writePly(cloud, cloud.colors, 'binary'), /PLY files are written as ascii, binary_little_endian or binary_big_endian; `binary` is not one of them/);
  assert.throws(() => writePly(cloud, cloud.colors, undefined, new Uint8Array(2)), /smoothed has 2 flags/);
  // No mask: unchanged colors keep their bytes, the file comes back identical.
  assert.deepEqual(writePly(cloud, cloud.colors), good);
});
