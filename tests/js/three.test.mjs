// three.js geometries through the package, checked with the real `three`
// package: PLYLoader's normalized Uint8 linear colors and Float32 linear
// colors made from 8-bit sRGB, smoothed through ColorSmoother and the plain
// smooth(), against the native CLI on the same sRGB values (SPEC §9).
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import * as THREE from 'three';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import * as cs from '../../www/lib/node.mjs';
import { richPly, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const options = { filter: 'bilateral', method: 'discrimination', radius: 0.1, threshold: 5 };
let dir;
let pool;

before(() => {
  dir = mkdtempSync(join(tmpdir(), 'colorsmooth-three-'));
  pool = new cs.ColorSmoother({ workers: 2 });
});
after(() => {
  pool.terminate();
  rmSync(dir, { recursive: true, force: true });
});

/** The CLI's output colors (sRGB levels) for a PLY file's bytes. */
function cliLevels(bytes) {
  const inPath = join(dir, 'in.ply');
  const outPath = join(dir, 'out.ply');
  writeFileSync(inPath, bytes);
  execFileSync(cli, ['smooth', inPath, outPath, '--filter', options.filter, '--method', options.method,
    '--radius', String(options.radius), '--threshold', String(options.threshold)]);
  const out = cs.parsePly(readFileSync(outPath));
  const levels = out.colors;
  out.free();
  return levels;
}

const color = new THREE.Color();
/** three.js's own conversions, value by value. */
const toSrgbLevel = (linear) => {
  color.setRGB(linear, linear, linear, THREE.LinearSRGBColorSpace);
  return Math.round(Math.min(Math.max(color.getRGB({}, THREE.SRGBColorSpace).r, 0), 1) * 255);
};
const toLinear = (level) => color.setRGB(level / 255, 0, 0, THREE.SRGBColorSpace).r;

const file = () => richPly(cs, 'binary_little_endian', 'uchar');
/** PLYLoader's geometry (its bounding-sphere warning about the frame's NaN holes silenced). */
function geometryOf(bytes) {
  const warn = console.error;
  console.error = () => {};
  try {
    return new PLYLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
  } finally {
    console.error = warn;
  }
}

test("PLYLoader's normalized Uint8 linear colors: the CLI's result on the same sRGB values", async () => {
  const geometry = geometryOf(file());
  const attribute = geometry.getAttribute('color');
  assert.ok(attribute.array instanceof Uint8Array && attribute.normalized, 'three 0.187 keeps uchar colors as a normalized Uint8 attribute');
  const linear = attribute.array;
  const positions = geometry.getAttribute('position').array;

  // The sRGB values colorsmooth sees, by three.js's conversion, through the CLI.
  const levels = Uint8Array.from(linear, (u) => toSrgbLevel(u / 255));
  const ply = cs.plyFromCloud(positions, levels);
  const smoothed = cliLevels(cs.writePly(ply, levels));
  ply.free();
  // Back as three.js would load the CLI's file; values whose level stayed keep their bytes.
  const expected = Uint8Array.from(linear, (u, i) => (smoothed[i] === levels[i] ? u : Math.round(toLinear(smoothed[i]) * 255)));
  assert.ok(expected.some((v, i) => v !== linear[i]), 'the filter changed some colors');

  const fromPool = await pool.smooth(positions, attribute, options);
  assert.ok(fromPool.colors instanceof Uint8Array);
  assert.deepEqual(fromPool.colors, expected);
  assert.deepEqual(cs.smooth(positions, attribute, options).colors, expected);
  // The same bytes as a plain array need the color space said.
  assert.deepEqual(cs.smooth(positions, linear, options, { colorSpace: 'srgb-linear' }).colors, expected);
  assert.notDeepEqual(cs.smooth(positions, linear, options).colors, expected);
});

test('Float32 linear colors made from 8-bit sRGB give back exactly the CLI bytes', async () => {
  const bytes = file();
  const source = geometryOf(bytes);
  const fileLevels = cs.parsePly(bytes).colors;
  const linear = Float32Array.from(fileLevels, (s) => toLinear(s));
  const positions = source.getAttribute('position').array;
  const expected = cliLevels(bytes);
  const back = (colors) => Uint8Array.from(colors, (v) => toSrgbLevel(v));

  const attribute = new THREE.Float32BufferAttribute(linear, 3);
  const fromPool = await pool.smooth(positions, attribute, options);
  assert.ok(fromPool.colors instanceof Float32Array);
  assert.deepEqual(back(fromPool.colors), expected);
  // Points whose color did not change keep their exact values.
  for (let i = 0; i < linear.length; i++) if (expected[i] === fileLevels[i]) assert.equal(fromPool.colors[i], linear[i]);
  assert.deepEqual(cs.smooth(positions, linear, options, { colorSpace: 'srgb-linear' }).colors, fromPool.colors);

  // Interleaved position + color, read through the attribute's layout.
  const n = positions.length / 3;
  const interleaved = new Float32Array(7 * n);
  for (let i = 0; i < n; i++) {
    interleaved.set(positions.subarray(3 * i, 3 * i + 3), 7 * i);
    interleaved.set(linear.subarray(3 * i, 3 * i + 3), 7 * i + 3);
    interleaved[7 * i + 6] = 1;
  }
  const buffer = new THREE.InterleavedBuffer(interleaved, 7);
  const rgba = new THREE.InterleavedBufferAttribute(buffer, 4, 3);
  const r = await pool.smooth(positions, rgba, options);
  assert.deepEqual(r.colors, fromPool.colors);
});

test('every level converts as three.js converts it, both ways', () => {
  const levels = Uint8Array.from({ length: 768 }, (_, i) => i % 256);
  const input = new cs.ColorInput(Float32Array.from(levels, (l) => toLinear(l)), { colorSpace: 'srgb-linear' });
  assert.deepEqual(input.levels, levels);
  input.free();
  const black = new cs.ColorInput(new Float32Array(768), { colorSpace: 'srgb-linear' });
  const decoded = black.finish(levels, new Uint8Array(256).fill(1));
  black.free();
  assert.deepEqual(Array.from(decoded), Array.from(levels, (l) => Math.fround(toLinear(l))));
});

test('colors that three.js cannot mean are refused with a message', () => {
  const positions = new Float32Array(9);
  assert.throws(() => cs.smooth(positions, new THREE.BufferAttribute(new Uint8Array(9), 3, false)), /not normalized/);
  assert.throws(() => cs.smooth(positions, new THREE.BufferAttribute(new Float32Array(6), 2)), /itemSize 2/);
  assert.throws(() => cs.smooth(positions, new Uint8Array(9), {}, { colorSpace: 'linear' }), /unknown color space "linear"; expected one of srgb, srgb-linear/);
  assert.throws(() => cs.smooth(positions, new Uint8Array(9), {}, { colour: 1 }), /unknown control key "colour"/);
  assert.throws(() => cs.smooth(positions, new Float32Array([0, NaN, 0, 0, 0, 0, 0, 0, 0])), /NaN at index 1/);
});
