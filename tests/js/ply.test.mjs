// PLY through the package: parse, smooth, write back, byte for byte what the
// native CLI writes for the same file and options.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { test } from 'node:test';
import { makeScene, parsePly, smooth, writePly } from '../../www/lib/node.mjs';
import { root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));

/** A scene as PLY with normals, alpha, ushort/float colors, a face list element and comments. */
function richPly(format, colorType) {
  const w = 64;
  const h = 48;
  const scene = makeScene('depths', w, h, 5, { noise: { kind: 'gaussian', sigma: 15, seed: 9 } });
  const n = w * h;
  const header = [
    'ply',
    `format ${format} 1.0`,
    'comment written by the JS test',
    `obj_info num_cols ${w}`,
    `obj_info num_rows ${h}`,
    `element vertex ${n}`,
    'property float x', 'property float y', 'property float z',
    'property float nx', 'property float ny', 'property float nz',
    `property ${colorType} red`, `property ${colorType} green`, `property ${colorType} blue`,
    'property uchar alpha',
    'element face 2',
    'property list uchar int vertex_indices',
    'end_header',
    '',
  ].join('\n');
  const color = (v) => (colorType === 'uchar' ? v : colorType === 'ushort' ? v * 257 : v / 255);
  if (format === 'ascii') {
    const lines = [];
    for (let i = 0; i < n; i++) {
      const p = Array.from(scene.positions.subarray(3 * i, 3 * i + 3), (v) => (Number.isNaN(v) ? 'nan' : v));
      const c = Array.from(scene.colors.subarray(3 * i, 3 * i + 3), color);
      lines.push([...p, 0, 0, -1, ...c, 255].join(' '));
    }
    lines.push('3 0 1 2', '4 0 1 65 64');
    return new TextEncoder().encode(header + lines.join('\n') + '\n');
  }
  const size = colorType === 'uchar' ? 1 : colorType === 'ushort' ? 2 : 4;
  const stride = 24 + 3 * size + 1;
  const body = new DataView(new ArrayBuffer(n * stride + 13 + 17));
  const le = format === 'binary_little_endian';
  for (let i = 0; i < n; i++) {
    const o = i * stride;
    for (let k = 0; k < 3; k++) body.setFloat32(o + 4 * k, scene.positions[3 * i + k], le);
    body.setFloat32(o + 20, -1, le);
    for (let k = 0; k < 3; k++) {
      const v = color(scene.colors[3 * i + k]);
      const at = o + 24 + size * k;
      if (size === 1) body.setUint8(at, v);
      else if (size === 2) body.setUint16(at, v, le);
      else body.setFloat32(at, v, le);
    }
    body.setUint8(o + 24 + 3 * size, 255);
  }
  let o = n * stride;
  for (const face of [[0, 1, 2], [0, 1, 65, 64]]) {
    body.setUint8(o++, face.length);
    for (const v of face) {
      body.setInt32(o, v, le);
      o += 4;
    }
  }
  const bytes = new Uint8Array(header.length + body.byteLength);
  bytes.set(new TextEncoder().encode(header));
  bytes.set(new Uint8Array(body.buffer), header.length);
  return bytes;
}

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
      const input = richPly(format, colorType);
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
  const good = richPly('binary_little_endian', 'uchar');
  assert.throws(() => parsePly(good.subarray(0, good.length - 3)), /truncated at byte offset/);
  const cloud = parsePly(good);
  assert.throws(() => writePly(cloud, new Uint8Array(9)), /length mismatch/);
  assert.throws(() => writePly(cloud, cloud.colors, 'binary'), /unknown PLY format "binary"/);
  assert.throws(() => writePly(cloud, cloud.colors, undefined, new Uint8Array(2)), /smoothed has 2 flags/);
  // No mask: unchanged colors keep their bytes, the file comes back identical.
  assert.deepEqual(writePly(cloud, cloud.colors), good);
});
